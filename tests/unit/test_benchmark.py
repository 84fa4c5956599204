"""graspfactory benchmark: the metrics on analytic cases, hand-written predictions on a box with
known outcomes (held across its faces, the palm inside it, far away), a generator entry point, the
prior baseline, and the refusals (a dataset without its settings, another gripper, one seed)."""

from __future__ import annotations

import copy
import dataclasses
import itertools
import json
from pathlib import Path

import h5py
import numpy as np
import pytest
import trimesh
import yaml

import graspfactory
from conftest import face_grasp
from graspfactory.benchmark import baselines
from graspfactory.benchmark.metrics import collides, coverage, emd, wilson_interval
from graspfactory.benchmark.run import dataset_settings
from graspfactory.cli import main
from graspfactory.config import load_config
from graspfactory.dataset import merge, synthetic
from graspfactory.errors import InputError
from graspfactory.grasps.cluster import cross_distances, grasp_points_quats
from graspfactory.physics.labels import FAILURES
from graspfactory.store import read_arrays, store_digest

G = "franka_panda"
BOX = (0.05, 0.03, 0.04)
#: a half turn about the approach (gripper z): the same grasp for a symmetric hand
RZ_PI = np.diag([-1.0, -1.0, 1.0, 1.0])
#: the dataset's config: 2 trials per grasp (the robust label, at a third of the default's cost)
#: and a small sampler (the prior baseline runs it)
OVERRIDES = {"evaluate": {"robust": {"trials": 2}}, "sample": {"points": 60}}


def _turn_z(T: np.ndarray, degrees: float) -> np.ndarray:
    R = np.eye(4)
    R[:3, :3] = trimesh.transformations.rotation_matrix(np.radians(degrees), [0, 0, 1])[:3, :3]
    return T @ R


def _shift(T: np.ndarray, d) -> np.ndarray:
    T = T.copy()
    T[:3, 3] += d
    return T


def _far(gripper) -> np.ndarray:
    """Closing on nothing: 30 cm beside the box."""
    return face_grasp(gripper, 0.05, offset=(0.3, 0.0, 0.0))


def _pad_inside(gripper) -> np.ndarray:
    """The TCP 30 mm off the box's centre along the closing axis: a pad inside the box at any
    opening (a collision), and on its way in along the approach that pad lands on the box's face
    with nothing between the pads (an initial_collision). (A palm inside the box is no longer one:
    the hand stops on the box, with the box between its pads, and holds it.)"""
    return face_grasp(gripper, 0.05, offset=(0.03, 0.0, 0.0))


@pytest.fixture(scope="module")
def dataset(tmp_path_factory, panda) -> Path:
    """A box in the test split twice (``box``, ``box_b``) and once in train, each with two grasps
    labelled successful (across x at 50 mm and across y at 30 mm) and one failed (far away)."""
    tmp = tmp_path_factory.mktemp("benchmark")
    mesh = trimesh.creation.box(BOX)
    poses = np.stack([face_grasp(panda, 0.05), face_grasp(panda, 0.03, np.pi / 2), _far(panda)])
    widths = np.array([0.05, 0.03, 0.05])
    split = {"box": "test", "box_b": "test", "box_train": "train"}
    for oid in split:
        synthetic.write_given_object(tmp / "results", G, oid, mesh, poses, widths, np.array([True, True, False]))
    (tmp / "split.tsv").write_text("object_id\tsplit\tkey\n" + "".join(f"{o}\t{s}\t0.5\n" for o, s in split.items()))
    merge.merge(tmp / "results", G, list(split), tmp / "split.tsv", tmp / f"{G}.zarr", tmp / f"{G}.manifest.json",
                {"collision_negatives": True}, load_config(overrides=copy.deepcopy(OVERRIDES)))
    return tmp / f"{G}.zarr"


# --- the metrics ------------------------------------------------------------------------------------

def test_the_wilson_interval_is_the_known_one():
    # Newcombe (1998), "Two-sided confidence intervals for the single proportion", Table I, method 3
    # (the Wilson score interval without continuity correction), to its four decimals
    known = {(81, 263): (0.2553, 0.3662), (15, 148): (0.0624, 0.1605), (0, 20): (0.0, 0.1611), (1, 29): (0.0061, 0.1718)}
    for (k, n), interval in known.items():
        assert tuple(round(x, 4) for x in wilson_interval(k, n)) == interval, (k, n)
    assert wilson_interval(0, 10) == (0.0, pytest.approx(3.841459 / 13.841459, abs=1e-6))  # z^2 / (n + z^2)
    assert wilson_interval(10, 10) == (pytest.approx(10 / 13.841459, abs=1e-6), 1.0)
    assert wilson_interval(0, 0) is None
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def test_coverage_is_2cm_between_the_tcps_and_30_degrees_with_the_half_turn_of_a_symmetric_hand(panda):
    ref = face_grasp(panda, 0.05)
    w = np.array([0.05])

    def cov(*preds, gripper=panda):
        return coverage(ref[None], w, np.stack(preds) if preds else np.zeros((0, 4, 4)), np.full(len(preds), 0.05),
                        gripper)

    assert cov(ref) == (1.0, 1)
    assert cov(_shift(ref, [0, 0.019, 0]))[0] == 1.0 and cov(_shift(ref, [0, 0.021, 0]))[0] == 0.0
    # a turn about the approach keeps the TCP: only the angle counts
    assert cov(_turn_z(ref, 29))[0] == 1.0 and cov(_turn_z(ref, 31))[0] == 0.0
    assert cov(_far(panda), _turn_z(ref, 31), _turn_z(ref, 10)) == (1.0, 1)  # any one prediction is enough
    assert cov(ref @ RZ_PI)[0] == 1.0
    lopsided = dataclasses.replace(panda, spec={**panda.spec, "symmetric": False})
    assert cov(ref @ RZ_PI, gripper=lopsided)[0] == 0.0 and cov(ref, gripper=lopsided)[0] == 1.0
    assert cov() == (0.0, 0)
    assert coverage(np.zeros((0, 4, 4)), np.zeros(0), ref[None], w, panda) == (None, 0)
    two = np.stack([ref, face_grasp(panda, 0.03, np.pi / 2)])
    assert coverage(two, np.array([0.05, 0.03]), ref[None], w, panda) == (0.5, 1)


def _grasps(panda, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.random(n, random_state=rng).as_matrix()
    T[:, :3, 3] = rng.normal(0, 0.05, (n, 3))
    return T, rng.uniform(0.01, 0.07, n)


def test_the_emd_is_0_for_one_set_the_shift_for_a_translated_one_and_the_least_matching(panda):
    params = load_config()["cluster"]
    rng = np.random.default_rng(0)
    a, wa = _grasps(panda, 6, 1)
    # to 1e-8 m: arccos near 1 turns the quaternions' round-off into about 1e-8 rad (times rotation_scale)
    assert emd(a, wa, a[::-1], wa[::-1], panda, params, rng) == (pytest.approx(0.0, abs=1e-8), 6)
    # the same set shifted by d: the distance is |d| (a 1-Lipschitz potential bounds it below, the shift's own
    # matching attains it)
    d = np.array([0.01, 0.02, -0.005])
    b = a.copy()
    b[:, :3, 3] += d
    assert emd(a, wa, b, wa, panda, params, rng)[0] == pytest.approx(np.linalg.norm(d), abs=1e-8)
    # solved exactly: the least mean cost over every one-to-one matching
    x, wx = _grasps(panda, 4, 2)
    y, wy = _grasps(panda, 4, 3)
    tx, qx = grasp_points_quats(x, wx, panda, params["translation_point"])
    ty, qy = grasp_points_quats(y, wy, panda, params["translation_point"])
    cost = cross_distances(tx, qx, ty, qy, params["rotation_scale"], params["symmetric"])
    best = min(np.mean([cost[i, j] for i, j in enumerate(p)]) for p in itertools.permutations(range(4)))
    assert emd(x, wx, y, wy, panda, params, rng)[0] == pytest.approx(best, abs=1e-12)
    # sets of unequal size: equal random subsets, of the smaller one's size
    assert emd(a, wa, a[:3], wa[:3], panda, params, np.random.default_rng(5))[1] == 3
    assert emd(a, wa, a[:0], wa[:0], panda, params, rng) == (None, 0)


# --- scoring predictions ----------------------------------------------------------------------------

@pytest.mark.slow
def test_hand_written_predictions_score_their_known_outcomes(dataset, panda, tmp_path, capsys):
    """Seed 0 (npz, with widths): the dataset's first grasp, its second turned half a turn about the
    approach (both hold), a pad inside the box (collides; an initial_collision: on its way in the pad
    lands on the box), one far away (no_contact). Seed 1 (ACRONYM h5, no widths: fully open): far
    away, the pad inside. ``box_b``
    has no predictions: it fails with the reason, and ``box`` is scored."""
    preds = tmp_path / "preds"
    (preds / "0").mkdir(parents=True)
    (preds / "1").mkdir()
    seed0 = np.stack([face_grasp(panda, 0.05), face_grasp(panda, 0.03, np.pi / 2) @ RZ_PI, _pad_inside(panda),
                      _far(panda)])
    np.savez(preds / "0" / "box.npz", poses=seed0, widths=np.array([0.05, 0.03, 0.05, 0.05]))
    with h5py.File(preds / "1" / "box.h5", "w") as f:
        f["grasps/transforms"] = np.stack([_far(panda), _pad_inside(panda)])
    out = tmp_path / "out"
    rc = main(["benchmark", str(dataset), "--gripper", G, "--predictions", str(preds), "--grasps", "4",
               "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    assert "'box_b' not scored" in capsys.readouterr().err
    r = json.loads((out / "benchmark.json").read_text())
    assert list(r["objects"]) == ["box", "box_b"]  # the test split only
    box = r["objects"]["box"]
    s0, s1 = box["seeds"]["0"], box["seeds"]["1"]
    ev0, ev1 = read_arrays(out / s0["eval_store"]), read_arrays(out / s1["eval_store"])
    assert [FAILURES[c] for c in ev0["failure"]] == ["none", "none", "initial_collision", "no_contact"]
    assert [FAILURES[c] for c in ev1["failure"]] == ["no_contact", "initial_collision"]
    assert np.all(ev1["width"] == panda.max_width)  # no width: the hand closes from fully open
    assert (s0["grasps"], s0["successes"], s0["success_rate"], s0["collisions"]) == (4, 2, 0.5, 1)
    assert s0["failures"] == {"initial_collision": 1, "no_contact": 1}
    assert s0["wilson95"] == pytest.approx(wilson_interval(2, 4))
    assert (s0["coverage"], s0["covered"], s0["emd_pairs"]) == (1.0, 2, 2) and s0["emd"] == pytest.approx(0, abs=1e-8)
    assert (s1["grasps"], s1["success_rate"], s1["collision_rate"], s1["coverage"], s1["emd"]) == (2, 0.0, 0.5, 0.0, None)
    assert (box["grasps"], box["successes"], box["reference_grasps"]) == (6, 2, 2)
    assert box["success_rate"] == pytest.approx(2 / 6) and box["wilson95"] == pytest.approx(wilson_interval(2, 6))
    assert box["success_rate_by_seed"] == {"0": 0.5, "1": 0.0}
    assert box["collision_rate"] == pytest.approx(2 / 6) and box["coverage"] == 0.5
    assert box["emd"] == pytest.approx(0, abs=1e-8) and box["emd_seeds"] == 1
    assert (box["mass_kg"], box["friction"]) == (0.2, 1.0)  # the dataset's object, not the h5's or a default
    bad = r["objects"]["box_b"]
    assert bad["status"] == "failed" and bad["reason"].startswith("seed 0: InputError: no predictions file")
    assert str(preds / "0" / "box_b") in bad["reason"]
    o = r["overall"]
    assert (o["objects"], o["failed"], o["success_rate"], o["coverage"]) == (1, 1, box["success_rate"], 0.5)
    assert o["success_rate_by_seed"] == {"0": 0.5, "1": 0.0} and o["wilson95"] == box["wilson95"]
    # the dataset's settings, as it recorded them, are what was simulated
    ds = graspfactory.load(dataset)
    assert r["settings"] == {k: ds.meta["config"][k] for k in r["settings"]}
    assert yaml.safe_load((out / "config.yaml").read_text()) == r["settings"]
    assert r["settings"]["evaluate"]["robust"]["trials"] == 2 and ev0["trial_success"].shape == (4, 2)
    manifest = json.loads(dataset.with_name(f"{G}.manifest.json").read_text())
    assert r["dataset"]["store_sha256"] == manifest["store_sha256"]
    assert r["generator"] == {"kind": "predictions", "name": str(preds)} and r["seeds"] == [0, 1]
    assert "box: fewer than 4 predictions for seed 1" in r["warnings"]
    md = (out / "benchmark.md").read_text()
    assert "| box | 0.50 | 0.00 |" in md and "| **Mean** | 0.50 | 0.00 |" in md
    assert "| box | 0.33 [0.10, 0.70] | 0.33 | 0.50 | 0.0000 |" in md and "- `box_b`: seed 0:" in md


def test_a_generator_entry_point_gets_points_and_the_mesh_and_one_that_raises_fails_alone(dataset, panda, tmp_path):
    gen = tmp_path / "gen.py"
    gen.write_text(
        "import numpy as np\n"
        "def generate(points, n, seed, mesh, object_id):\n"
        "    if object_id == 'box_b':\n"
        "        raise RuntimeError('no grasps for box_b')\n"
        "    d = np.abs(mesh.nearest.signed_distance(points))\n"
        "    assert points.shape == (50, 3) and d.max() < 1e-9, d.max()\n"
        "    T = np.eye(4)\n"
        "    T[:3, 3] = [0.3 + 0.01 * seed, 0.0, -0.2]\n"
        "    return np.stack([T] * (n + 2)), None\n")
    out = tmp_path / "out"
    argv = ["benchmark", str(dataset), "--gripper", G, "--generator", f"{gen}:generate", "--grasps", "1",
            "--seeds", "3", "4", "--points", "50", "--objects", "box", "box_b", "box_train", "--out", str(out)]
    assert main(argv) == 0
    first = {p.relative_to(out): store_digest(p) for p in [*out.glob("*.*"), *out.glob("meshes/*"), *out.glob("*/*/*")]}
    assert main(argv) == 0  # run twice, identical: the JSON, the predictions, the eval stores
    assert {p.relative_to(out): store_digest(p) for p in [*out.glob("*.*"), *out.glob("meshes/*"), *out.glob("*/*/*")]} == first
    assert {Path("eval/3/box.zarr"), Path("predictions/4/box.npz"), Path("meshes/box.ply")} <= set(first)
    r = json.loads((out / "benchmark.json").read_text())
    assert r["generator"] == {"kind": "entry_point", "name": f"{gen}:generate"} and r["points"] == 50
    box = r["objects"]["box"]
    for seed in ("3", "4"):
        p = np.load(out / "predictions" / seed / "box.npz")
        assert set(p.files) == {"poses"} and len(p["poses"]) == 3  # all it returned; the first --grasps scored
        assert p["poses"][0, 0, 3] == pytest.approx(0.3 + 0.01 * int(seed))
        assert box["seeds"][seed]["grasps"] == 1 and box["seeds"][seed]["failures"] == {"no_contact": 1}
        assert np.all(read_arrays(out / box["seeds"][seed]["eval_store"], ["width"])["width"] == panda.max_width)
    assert r["objects"]["box_b"]["reason"] == "seed 3: RuntimeError: no grasps for box_b"
    assert r["objects"]["box_train"] == {"status": "failed", "split": "train", "reason": "in the train split, not test"}
    assert r["overall"]["objects"] == 1 and r["overall"]["success_rate"] == 0.0


def test_the_prior_draws_collision_free_sampled_candidates_seeded(dataset, panda):
    ds = graspfactory.load(dataset)
    obj = ds.object("box")
    mesh, config = obj.mesh(), ds.meta["config"]
    poses, widths = baselines.prior(np.zeros((0, 3)), 12, 0, mesh=mesh, gripper=panda, config=config, object_id="box")
    assert poses.shape == (12, 4, 4) and widths.shape == (12,)
    assert not collides(mesh, panda, poses, widths, config["collide"]).any()
    # antipodal across the box: the contact distance is a side, or leans from it within the 15 degree half cone
    side = np.array(BOX)[None]
    assert np.all(np.any((widths[:, None] >= side - 1e-9) & (widths[:, None] <= side / np.cos(np.radians(15))), axis=1))
    tcp = grasp_points_quats(poses, widths, panda, "tcp")[0]
    assert np.all(np.abs(tcp) <= np.array(BOX) / 2 + 1e-9)
    again = baselines.prior(None, 12, 0, mesh=mesh, gripper=panda, config=config, object_id="box")
    other = baselines.prior(None, 12, 1, mesh=mesh, gripper=panda, config=config, object_id="box")
    assert np.array_equal(again[0], poses) and not np.array_equal(other[0], poses)
    with pytest.raises(InputError, match="not recorded: sample"):
        baselines.prior(None, 2, 0, mesh=mesh, gripper=panda, config={k: v for k, v in config.items() if k != "sample"})


def test_the_prior_baseline_runs_as_a_generator(dataset, tmp_path):
    out = tmp_path / "out"
    rc = main(["benchmark", str(dataset), "--gripper", G, "--generator", "graspfactory.benchmark.baselines:prior",
               "--grasps", "1", "--objects", "box", "--out", str(out)])
    assert rc == 0
    r = json.loads((out / "benchmark.json").read_text())
    box = r["objects"]["box"]
    assert box["status"] == "ok" and box["grasps"] == 2 and box["collision_rate"] == 0.0
    assert r["generator"]["name"] == "graspfactory.benchmark.baselines:prior"
    assert "| box |" in (out / "benchmark.md").read_text()


def _box_turns() -> list[np.ndarray]:
    """The box's own turns (its frame's axes' signs, two at a time): a grasp turned by one is the
    same grasp on the box."""
    out = []
    for s in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)):
        T = np.eye(4)
        T[:3, :3] = np.diag(s)
        out.append(T)
    return out


def _same_grasp_up_to(poses: np.ndarray, reference: np.ndarray, turns: list[np.ndarray]) -> bool:
    """Each pose is one of ``reference`` turned by one of ``turns`` (or by that and the hand's
    half turn about its approach)."""
    candidates = [t @ r @ h for t in turns for r in reference for h in (np.eye(4), RZ_PI)]
    return all(any(np.allclose(p, c, atol=1e-6) for c in candidates) for p in poses)


def test_retrieval_carries_the_nearest_training_parts_grasps_over_aligned(dataset, panda):
    """The retrieval baseline on a test box finds the training box (the only training object), and
    returns its two successful grasps carried over by the box's own turns (its principal frame's
    sign ambiguity), none colliding, none of the failed one; on the box turned and moved, the same
    grasps turned and moved with it; seeded; and a dataset whose train split has no successful
    grasp is refused."""
    ds = graspfactory.load(dataset)
    train = ds.object("box_train")
    ok = train.success & train.evaluated
    reference = train.poses[ok]
    obj = ds.object("box")
    mesh, config = obj.mesh(), ds.meta["config"]
    poses, widths = baselines.retrieval(None, 5, 0, mesh=mesh, gripper=panda, config=config, dataset=ds, object_id="box")
    assert poses.shape == (2, 4, 4) and sorted(widths.tolist()) == sorted(train.grasps["width"][ok].tolist())
    assert not collides(mesh, panda, poses, widths, config["collide"]).any()
    assert _same_grasp_up_to(poses, reference, _box_turns())
    # the box turned and moved: the grasps come with it
    M = trimesh.transformations.random_rotation_matrix(np.random.default_rng(3).random(3))
    M[:3, 3] = [0.2, -0.1, 0.05]
    moved = mesh.copy().apply_transform(M)
    p2, w2 = baselines.retrieval(None, 2, 0, mesh=moved, gripper=panda, config=config, dataset=ds, object_id="box")
    assert len(p2) == 2 and not collides(moved, panda, p2, w2, config["collide"]).any()
    assert _same_grasp_up_to(p2, reference, [M @ t for t in _box_turns()])
    again = baselines.retrieval(None, 1, 0, mesh=mesh, gripper=panda, config=config, dataset=ds, object_id="box")
    assert np.array_equal(again[0], baselines.retrieval(None, 1, 0, mesh=mesh, gripper=panda, config=config,
                                                        dataset=ds, object_id="box")[0])

    class NoTrain:
        path = "none"

        def split(self, name):
            return []

    with pytest.raises(InputError, match="train split has no object with a successful"):
        baselines.retrieval(None, 1, 0, mesh=mesh, gripper=panda, config=config, dataset=NoTrain(), object_id="box")


def test_the_shape_descriptor_sees_size_and_shape_not_pose():
    """A box's descriptor is its own turned and moved (to sampling noise), farther from a box of
    other sides, and farther still from a cylinder of the same size."""
    box = trimesh.creation.box(BOX)
    M = trimesh.transformations.random_rotation_matrix(np.random.default_rng(1).random(3))
    M[:3, 3] = [1.0, 2.0, 3.0]
    rng = lambda: np.random.default_rng(0)  # noqa: E731
    a = baselines.shape(box, rng())
    b = baselines.shape(box.copy().apply_transform(M), rng())
    c = baselines.shape(trimesh.creation.box((0.06, 0.03, 0.04)), rng())
    d = baselines.shape(trimesh.creation.cylinder(0.02, 0.05), rng())
    assert baselines.shape_distance(a, b) < 0.05
    assert baselines.shape_distance(a, b) < baselines.shape_distance(a, c) < baselines.shape_distance(a, d)
    np.testing.assert_allclose(b.frame[:3, 3], M[:3, 3], atol=1e-9)


def test_the_retrieval_baseline_runs_as_a_generator(dataset, tmp_path):
    """Through the benchmark: the training box's successful grasps, carried over, hold the test box."""
    out = tmp_path / "out"
    rc = main(["benchmark", str(dataset), "--gripper", G, "--generator", "graspfactory.benchmark.baselines:retrieval",
               "--grasps", "2", "--objects", "box", "--out", str(out)])
    assert rc == 0
    box = json.loads((out / "benchmark.json").read_text())["objects"]["box"]
    assert box["status"] == "ok" and box["grasps"] == 4 and box["collision_rate"] == 0.0
    assert box["success_rate"] == 1.0  # across the box's faces, from whichever side its turn gives
    # benchmark-table: benchmarks side by side (the workflow's table of its baselines), each named
    table = tmp_path / "table.md"
    assert main(["benchmark-table", str(out), str(out), "--labels", "one", "two", "--out", str(table)]) == 0
    md = table.read_text()
    assert "| Object | Seed 0: one | Seed 0: two | Seed 1: one | Seed 1: two |" in md
    assert "| box | 1.00 | 1.00 | 1.00 | 1.00 |" in md and "| box | two | 1.00 [" in md
    assert main(["benchmark-table", str(out), "--labels", "one", "two"]) == 2
    assert main(["benchmark-table", str(out), str(tmp_path)]) == 2  # no benchmark.json there


# --- refusals ---------------------------------------------------------------------------------------

def test_a_dataset_without_a_setting_it_needs_is_refused_by_name(dataset):
    """Settings today's code reads and the dataset lacks are refused, each named; so are settings
    it no longer knows; but not those whose absence means what their default does."""
    config = graspfactory.load(dataset).meta["config"]
    assert dataset_settings(config, G)["evaluate"] == config["evaluate"]
    older = copy.deepcopy(config)
    del older["decompose"]["max_p99_mm"], older["cluster"]["rotation_scale"]
    older["evaluate"].pop("mujoco")
    with pytest.raises(InputError, match="not recorded: ") as e:
        dataset_settings(older, G)
    for key in ("decompose.max_p99_mm", "cluster.rotation_scale", "evaluate.mujoco"):
        assert key in str(e.value), key
    assert "evaluate.mujoco." not in str(e.value)  # a missing section once, not each of its keys
    gone = copy.deepcopy(config)
    gone["decompose"]["surface_statistic"] = "chamfer_mm"  # a setting of an older version
    with pytest.raises(InputError, match="decompose/surface_statistic: not a key"):
        dataset_settings(gone, G)
    with pytest.raises(InputError, match="records no config"):
        dataset_settings({}, G)
    with pytest.raises(InputError, match="no protocol for my_hand"):
        dataset_settings(config, "my_hand")
    assert dataset_settings({"sample": config["sample"]}, G, ("sample",)) == {"sample": config["sample"]}
    # a setting whose absence means its default (the pads as one box, as before it existed) is no refusal
    before_tiles = copy.deepcopy(config)
    del before_tiles["evaluate"]["pad_tiles"], before_tiles["evaluate"]["default_pad_tiles"]
    assert "pad_tiles" not in dataset_settings(before_tiles, G)["evaluate"]


def test_another_grippers_dataset_one_seed_or_a_missing_seed_folder_stops_with_one_line(dataset, tmp_path, capsys):
    (tmp_path / "preds" / "0").mkdir(parents=True)
    base = ["benchmark", str(dataset), "--predictions", str(tmp_path / "preds"), "--out", str(tmp_path / "out")]
    cases = {("--gripper", "robotiq_2f85"): "holds franka_panda grasps, not robotiq_2f85",
             ("--gripper", G, "--seeds", "0"): "two or more distinct generator seeds",
             ("--gripper", G): "has no folder for seed 1",
             ("--gripper", G, "--split", "val"): "the val split"}
    for args, message in cases.items():
        assert main(base + list(args)) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], (args, err)
    assert not (tmp_path / "out" / "benchmark.json").exists()
