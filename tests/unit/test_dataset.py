"""The dataset stages: merge, readers, split, diff, stats, ACRONYM exchange, the torch Dataset."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
import trimesh
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import graspfactory
from conftest import REPO, require_validation
from graspfactory.dataset import acronym, diff, merge, split, stats, synthetic
from graspfactory.dataset.layout import NOT_EVALUATED, RAGGED, UNSPECIFIED
from graspfactory.grasps.collide import collide
from graspfactory.grippers import load_gripper
from graspfactory.store import Array, read_arrays, read_meta, store_digest, write_store

G = "franka_panda"
PARAMS = {"collision_negatives": True}


def make_results(root: Path, counts: dict[str, tuple[int, int]], rejected=(), seed=0) -> Path:
    """Synthetic artifacts for objects {id: (grasps, negatives)}; each object's content depends on its id only."""
    for oid, (n, m) in counts.items():
        rng = np.random.default_rng([seed, sum(map(ord, oid))])
        synthetic.write_object(root, G, oid, n, m, rng, evaluated=5)
    for oid in rejected:
        synthetic.write_object(root, G, oid, 0, 0, np.random.default_rng(0), rejected=True)
    return root


def do_merge(root: Path, ids: list[str], out: Path, workers: int = 1):
    split.write_split(ids, split.check_fractions({"train": 0.6, "val": 0.2, "test": 0.2}), 0,
                      out / "split.tsv", out / "split")
    rec = merge.merge(root, G, ids, out / "split.tsv", out / f"{G}.zarr", out / f"{G}.manifest.json", PARAMS,
                      {"seed": 0}, workers)
    return rec, graspfactory.load(out / f"{G}.zarr")


def test_merged_rows_are_the_objects_artifacts_and_every_invariant_holds(tmp_path):
    counts = {"a": (40, 30), "empty": (0, 12), "b": (25, 0), "c": (7, 3)}
    root = make_results(tmp_path / "results", counts, rejected=["bad"])
    ids = ["a", "empty", "bad", "b", "c"]
    rec, ds = do_merge(root, ids, tmp_path / "ds")
    ds.check()
    assert ds.object_ids == ["a", "empty", "b", "c"]
    assert rec["rejected"] == [{"object_id": "bad", "rejected_by": "repair", "reason": "synthetic rejection"}]
    assert list(ds.ends["object_ends"]) == [40, 40, 65, 72]
    for oid, (n, m) in counts.items():
        o = ds.object(oid)
        p = merge.artifact_paths(root, G, oid)
        cf, cand = read_arrays(p["collision_free"]), read_arrays(p["candidates"])
        ev = read_arrays(p["eval"])
        assert np.array_equal(o.poses, cf["object_from_gripper"]) and len(o.poses) == n
        assert np.array_equal(o.negatives["object_from_gripper"],
                              cand["object_from_gripper"][cf["rejected/candidate_index"]])
        assert np.array_equal(np.flatnonzero(o.evaluated), ev["grasp_index"])
        assert np.array_equal(o.success[ev["grasp_index"]], ev["success"])
        assert np.all(o.grasps["failure"][~o.evaluated] == NOT_EVALUATED)
        assert np.all(np.isnan(o.grasps["slip_translation"][~o.evaluated]))
        assert np.allclose(o.grasps["width_mm"], cf["width"] * 1000, rtol=1e-6)
        assert np.all(o.grasps["object_index"] == ds.object_ids.index(oid))
        assert o.split in split.SPLITS and o.info["rows_sha256"]
    manifest = json.loads((tmp_path / "ds" / f"{G}.manifest.json").read_text())
    assert manifest["store_sha256"] == store_digest(tmp_path / "ds" / f"{G}.zarr")
    assert set(manifest["rejected"]) == {"bad"} and set(manifest["objects"]) == set(counts)
    assert manifest["objects"]["a"]["artifacts"]["eval"] == store_digest(merge.artifact_paths(root, G, "a")["eval"])


@settings(max_examples=4, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 30), st.integers(0, 10)), min_size=1, max_size=5))
def test_ragged_round_trip_with_random_counts(tmp_path_factory, sizes):
    tmp = tmp_path_factory.mktemp("ragged")
    counts = {f"o{i}": s for i, s in enumerate(sizes)}
    root = make_results(tmp / "results", counts)
    _, ds = do_merge(root, list(counts), tmp / "ds")
    ds.check()
    for e, fields in RAGGED.items():
        for name in fields:
            assert ds._arrays[name].shape[0] == (ds.ends[e][-1] if len(ds.ends[e]) else 0)
    assert [len(o.poses) for o in ds.iter_objects()] == [n for n, _ in sizes]
    assert [len(o.negatives["width"]) for o in ds.iter_objects()] == [m for _, m in sizes]


def test_merge_is_byte_identical_with_more_workers(tmp_path):
    root = make_results(tmp_path / "results", {"a": (30, 5), "b": (10, 10), "c": (0, 0)})
    do_merge(root, ["a", "b", "c"], tmp_path / "one", workers=1)
    do_merge(root, ["a", "b", "c"], tmp_path / "two", workers=2)
    assert store_digest(tmp_path / "one" / f"{G}.zarr") == store_digest(tmp_path / "two" / f"{G}.zarr")


def test_adding_an_object_changes_only_its_rows_and_no_split(tmp_path):
    counts = {"a": (30, 5), "b": (10, 10), "c": (12, 2)}
    root = make_results(tmp_path / "results", {**counts, "new": (9, 4)})
    _, before = do_merge(root, ["a", "b", "c"], tmp_path / "before")
    _, after = do_merge(root, ["a", "new", "b", "c"], tmp_path / "after")  # inserted in the middle
    for oid in counts:
        x, y = before.object(oid), after.object(oid)
        assert x.split == y.split and x.info["rows_sha256"] == y.info["rows_sha256"]
        for k in x.grasps:
            if k != "object_index":
                assert np.array_equal(x.grasps[k], y.grasps[k], equal_nan=True), k
        assert np.array_equal(x.vertices, y.vertices) and np.array_equal(x.negatives["width"], y.negatives["width"])
    d = diff.diff_datasets(tmp_path / "before", tmp_path / "after")
    assert d["grippers"][G]["objects_added"] == ["new"] and not d["grippers"][G]["objects_changed"]
    assert not d["identical"] and "+ new" in diff.format_diff(d)
    assert diff.diff_datasets(tmp_path / "after", tmp_path / "after")["identical"]


def test_diff_names_the_relabelled_grasp_and_the_changed_artifact(tmp_path):
    root = make_results(tmp_path / "results", {"a": (30, 5), "b": (10, 2)})
    do_merge(root, ["a", "b"], tmp_path / "v1")
    p = merge.artifact_paths(root, G, "b")["eval"]
    arrays = read_arrays(p)
    from graspfactory.store import Array, read_meta, write_store

    arrays["success"][0] = ~arrays["success"][0]
    write_store(p, {k: Array(v, ("grasp",) + ("trial",) * (v.ndim - 1)) for k, v in arrays.items()}, read_meta(p))
    do_merge(root, ["a", "b"], tmp_path / "v2")
    d = diff.diff_datasets(tmp_path / "v1" / f"{G}.zarr", tmp_path / "v2" / f"{G}.zarr")
    ch = d["grippers"][G]["objects_changed"]
    assert list(ch) == ["b"] and ch["b"]["grasps_relabelled"] == 1 and ch["b"]["artifacts_changed"] == ["eval"]
    assert ch["b"]["grasps_added"] == ch["b"]["grasps_removed"] == 0


def test_readers_random_access_and_split_pass_agree(tmp_path):
    counts = {f"o{i}": (int(n), 3) for i, n in enumerate(np.random.default_rng(1).integers(0, 50, 20))}
    root = make_results(tmp_path / "results", counts)
    _, ds = do_merge(root, list(counts), tmp_path / "ds")
    for s in split.SPLITS:
        got = list(ds.iter_objects(s))
        assert [o.object_id for o in got] == ds.split(s)
        for o in got:
            r = ds.object(o.object_id)
            assert np.array_equal(o.poses, r.poses) and np.array_equal(o.faces, r.faces)
            assert o.mesh().is_watertight
    assert sorted(sum((ds.split(s) for s in split.SPLITS), [])) == sorted(counts)


def test_xarray_opens_every_group(tmp_path):
    xr = pytest.importorskip("xarray")
    root = make_results(tmp_path / "results", {"a": (30, 5), "b": (10, 2)})
    _, ds = do_merge(root, ["a", "b"], tmp_path / "ds")
    g = xr.open_zarr(ds.path, group="grasps")
    assert g["object_from_gripper"].dims == ("grasp", "row", "col") and g.sizes["grasp"] == 40
    assert g["width"].attrs["units"] == "m"
    assert list(xr.open_zarr(ds.path, group="objects")["object_id"].values) == ["a", "b"]
    assert xr.open_zarr(ds.path, group="negatives").sizes["negative"] == 7


def test_split_is_stable_seeded_and_in_proportion():
    f = {"train": 12903 / 14690, "val": 1434 / 14690, "test": 353 / 14690}
    ids = [f"obj{i:05d}" for i in range(20000)]
    a = split.assign(ids, f, 0)
    b = split.assign(ids[::-1][:5000] + [f"new{i}" for i in range(100)], f, 0)  # others joined and left
    assert all(b[o] == a[o] for o in ids[::-1][:5000])
    frac = {s: sum(v[0] == s for v in a.values()) / len(ids) for s in split.SPLITS}
    assert all(abs(frac[s] - f[s]) < 0.01 for s in split.SPLITS), frac
    assert split.assign(ids[:50], f, 1) != {o: a[o] for o in ids[:50]}  # the seed matters
    with pytest.raises(ValueError, match="sum to 1"):
        split.check_fractions({"train": 0.5, "val": 0.2, "test": 0.2})


@pytest.mark.validation
def test_stats_tables_summary_and_byte_stable_plots(tmp_path):
    root = make_results(tmp_path / "results", {"a": (30, 5), "b": (10, 2), "c": (20, 0)}, rejected=["bad"])
    do_merge(root, ["a", "bad", "b", "c"], tmp_path / "ds")
    acr = sorted(require_validation("acronym", "grasps").glob("*.h5"))
    rows = stats.mesh_metrics_rows([str(p) for p in acr])
    assert [r["triangles"] for r in rows] == [2334, 1236]  # ACRONYM's Mug and Table
    stats.write_tsv(tmp_path / "acronym.tsv", rows, ("file",) + stats.METRICS)
    params = {"coverage_objects": 2, "overlay": {"ACRONYM": str(tmp_path / "acronym.tsv")}}
    s = stats.run_stats(tmp_path / "ds" / f"{G}.zarr", tmp_path / "s1", params, 0)
    stats.run_stats(tmp_path / "ds" / f"{G}.zarr", tmp_path / "s2", params, 0)
    for f in ("mesh_metrics.png", "mesh_metrics.svg", "coverage.png", "success_rate.png", "objects.tsv", "summary.json"):
        assert (tmp_path / "s1" / f).read_bytes() == (tmp_path / "s2" / f).read_bytes(), f
    table = (tmp_path / "s1" / "objects.tsv").read_text().splitlines()
    assert len(table) == 1 + 4 and any(line.startswith("bad\trejected") for line in table)
    ds = graspfactory.load(tmp_path / "ds" / f"{G}.zarr")
    assert s["objects"] == 3 and s["rejected"] == 1 and s["rejected_by_stage"] == {"repair": 1}
    assert s["evaluated"] == int(ds.objects["evaluated"].sum()) and s["successes"] == int(ds.objects["successes"].sum())
    assert s["collision_free"] == 60 and s["negatives"] == 7
    # p per gripper and per object: what the evaluated grasps' success probabilities give
    for r in stats.object_table(ds):
        if r["status"] != "ok" or not r["evaluated"]:
            continue
        o = ds.object(r["object_id"])
        p = o.success_probability[o.evaluated].astype(np.float64)
        assert r["mean_success_probability"] == pytest.approx(p.mean())
        assert r["success_probability_median"] == pytest.approx(np.median(p))
    p_all = np.concatenate([ds.object(i).success_probability[ds.object(i).evaluated] for i in ds.object_ids])
    assert sum(s["success_probability_counts"].values()) == s["evaluated"] == len(p_all)
    assert s["success_probability"]["mean"] == pytest.approx(float(p_all.astype(np.float64).mean()))


# --- ACRONYM exchange ---------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def acronym_files():
    return sorted(require_validation("acronym", "grasps").glob("*.h5"))


@pytest.fixture(scope="module")
def imported(acronym_files, tmp_path_factory):
    out = tmp_path_factory.mktemp("acr") / "acronym.zarr"
    acronym.import_acronym(acronym_files, out, REPO / "data/grippers/franka_panda")
    return out


@pytest.mark.validation
def test_acronym_import_then_export_gives_the_same_transforms_and_labels(acronym_files, imported, tmp_path):
    ds = graspfactory.load(imported)
    ds.check()
    files = acronym.export_acronym(imported, tmp_path / "out", REPO / "data/grippers/franka_panda")
    for src, out in zip(acronym_files, files):
        with h5py.File(src, "r") as a, h5py.File(out, "r") as b:
            assert np.array_equal(a["grasps/transforms"][()], b["grasps/transforms"][()])
            for k in a["grasps/qualities/flex"]:
                assert np.array_equal(a[f"grasps/qualities/flex/{k}"][()], b[f"grasps/qualities/flex/{k}"][()]), k
            assert b["grasps/qualities/flex/object_in_gripper"].dtype == a["grasps/qualities/flex/object_in_gripper"].dtype
            for k in ("object/mass", "object/friction", "object/volume"):
                assert b[k][()] == a[k][()], k
            # inertia from our mesh and the file's density: ACRONYM's own figures, same convention
            assert np.allclose(b["object/inertia"][()], a["object/inertia"][()], rtol=0.01, atol=1e-8)
            mesh = trimesh.load(out.parent.parent / b["object/file"][()].decode(), force="mesh")
            assert abs(mesh.volume - a["object/volume"][()]) < 0.02 * a["object/volume"][()]
    o = ds.object(0)
    assert o.evaluated.all() and set(np.unique(o.grasps["failure"])) <= {0, UNSPECIFIED}


@pytest.mark.validation
def test_our_export_has_the_keys_and_shapes_acronyms_readers_expect(acronym_files, tmp_path):
    root = make_results(tmp_path / "results", {"a": (30, 5), "b": (10, 2)})
    do_merge(root, ["a", "b"], tmp_path / "ds")
    files = acronym.export_acronym(tmp_path / "ds" / f"{G}.zarr", tmp_path / "out", REPO / "data/grippers/franka_panda")
    evaluated = graspfactory.load(tmp_path / "ds" / f"{G}.zarr").objects["evaluated"]
    with h5py.File(acronym_files[0], "r") as ref:
        want = {}
        ref.visititems(lambda n, o: want.setdefault(n, o) if isinstance(o, h5py.Dataset) else None)
        shapes = {n: (o.shape[1:], o.dtype.kind) for n, o in want.items()}
    for f, n_eval in zip(files, evaluated):
        with h5py.File(f, "r") as b:
            for n, (tail, kind) in shapes.items():
                if n.startswith("grasps/qualities/flex/object_motion"):
                    continue  # FleX's motion integrals: ours are under qualities/graspfactory
                assert n in b, n
                assert b[n].shape[1:] == tail and b[n].dtype.kind == kind, (n, b[n].shape, b[n].dtype)
            n = len(b["grasps/transforms"])
            assert b["grasps/transforms"].shape == (n, 4, 4) and b["grasps/qualities/flex/object_in_gripper"].shape == (n,)
            assert b["gripper/type"][()] == b"panda" and b["object/scale"][()] == 1.0
            assert (f.parent.parent / b["object/file"][()].decode()).exists()
            assert n == n_eval > 0  # the evaluated grasps only, by default
            for k in ("success_probability", "trials", "nominal_success", "nominal_failure"):
                assert b[f"grasps/qualities/graspfactory/{k}"].shape == (n,), k
    # and our import of our export keeps the robust label (p, trials, the nominal label)
    acronym.import_acronym(files, tmp_path / "back.zarr", REPO / "data/grippers/franka_panda")
    before, after = graspfactory.load(tmp_path / "ds" / f"{G}.zarr"), graspfactory.load(tmp_path / "back.zarr")
    ps = []
    for oid in after.object_ids:
        a, b = before.object(oid), after.object(oid)
        ev = a.evaluated
        for k in ("success_probability", "trials", "nominal_success", "nominal_failure", "success"):
            assert np.array_equal(a.grasps[k][ev], b.grasps[k]), (oid, k)
        ps.append(b.success_probability)
    ps = np.concatenate(ps)
    assert np.any((ps > 0) & (ps < 1))  # not turned into 0 / 1


@pytest.mark.validation
def test_acronym_frame_conversion_with_an_offset_gripper(acronym_files, tmp_path):
    gdir = tmp_path / "franka_panda"
    shutil.copytree(REPO / "data/grippers/franka_panda", gdir)
    spec = yaml.safe_load((gdir / "gripper.yaml").read_text())
    c, s = float(np.cos(0.3)), float(np.sin(0.3))
    T = [[c, -s, 0, 0.01], [s, c, 0, -0.002], [0, 0, 1, 0.05], [0, 0, 0, 1]]
    spec["acronym"]["gripper_from_acronym"] = T
    (gdir / "gripper.yaml").write_text(yaml.safe_dump(spec))
    acronym.import_acronym(acronym_files[:1], tmp_path / "x.zarr", gdir)
    o = graspfactory.load(tmp_path / "x.zarr").object(0)
    with h5py.File(acronym_files[0], "r") as f:
        theirs = f["grasps/transforms"][()]
    assert np.allclose(o.poses, theirs @ np.linalg.inv(np.array(T)), atol=1e-12)
    out = acronym.export_acronym(tmp_path / "x.zarr", tmp_path / "out", gdir)[0]
    with h5py.File(out, "r") as f:
        assert np.allclose(f["grasps/transforms"][()], theirs, atol=1e-12)


@pytest.mark.validation
def test_acronym_grasps_imported_into_our_frame_fit_our_panda(imported):
    """The frame on data: ACRONYM's grasps, in our frame, are collision-free for our Panda model and
    hold the object between the pads (a wrong offset or axis breaks both)."""
    ds = graspfactory.load(imported)
    panda = load_gripper(REPO / "data/grippers/franka_panda")
    for o in ds.iter_objects():
        mesh = o.mesh()
        hits, _ = collide(mesh, panda, o.poses, o.grasps["width"], 0.0)
        assert (hits == 0).mean() > 0.95, o.object_id
        tcp = (o.poses @ np.array([0, 0, panda.tcp_z(panda.max_width), 1.0]))[:, :3]
        x = o.poses[:, :3, 0]
        origins = tcp - x * panda.max_width / 2
        loc, idx, _ = mesh.ray.intersects_location(origins, x, multiple_hits=False)
        d = np.full(len(origins), np.inf)
        d[idx] = np.linalg.norm(loc - origins[idx], axis=1)
        assert (d < panda.max_width).mean() > 0.9, o.object_id


# --- training -----------------------------------------------------------------------------------------

@pytest.mark.validation
def test_torch_dataset_items_are_seeded_surface_points_and_successful_grasps(imported):
    torch = pytest.importorskip("torch")
    from graspfactory.dataset.training import GraspDataset, sample_item

    d = GraspDataset(imported, "train", n_points=256, n_grasps=32, seed=3)
    assert len(d) == 2
    item = d[0]
    assert item["points"].shape == (256, 3) and item["poses"].shape == (32, 4, 4) and item["success"].all()
    assert item["points"].dtype == torch.float32
    again = d[0]
    assert torch.equal(item["points"], again["points"]) and torch.equal(item["poses"], again["poses"])
    d.set_epoch(1)
    assert not torch.equal(d[0]["points"], item["points"])
    o = graspfactory.load(imported).object(item["object_id"])
    _, dist, _ = trimesh.proximity.closest_point(o.mesh(), item["points"].numpy().astype(np.float64))
    assert dist.max() < 1e-5
    ok = {p.tobytes() for p in o.poses[o.success].astype(np.float32)}
    assert all(p.tobytes() in ok for p in item["poses"].numpy())
    loader = torch.utils.data.DataLoader(d, batch_size=2, num_workers=0)
    batch = next(iter(loader))
    assert batch["points"].shape == (2, 256, 3)
    plain = sample_item(o, 256, 32, True, 3, 0)
    assert np.array_equal(plain["points"], item["points"].numpy())


def test_missing_facts_raise_instead_of_becoming_defaults(tmp_path):
    """A repair store without a volume fails the merge naming the object (it became 0.0), and a
    mesh file without a declared unit needs its scale for the mesh metrics (it became 1.0)."""
    root = make_results(tmp_path / "results", {"a": (10, 2), "novol": (8, 1)})
    p = merge.artifact_paths(root, G, "novol")
    m = read_meta(p["repair"])
    m["record"]["volume_m3"] = None
    mesh = read_arrays(p["repair"])
    write_store(p["repair"], {"vertices": Array(mesh["vertices"], ("vertex", "xyz"), "m"),
                              "faces": Array(mesh["faces"], ("face", "corner"))}, m)
    with pytest.raises(RuntimeError, match="novol.*records no volume"):
        do_merge(root, ["a", "novol"], tmp_path / "ds")
    stl = tmp_path / "part.stl"
    trimesh.creation.box((40.0, 30.0, 20.0)).export(stl)
    with pytest.raises(ValueError, match="--scale"):
        stats.mesh_metrics_rows([str(stl)])
    mm = stats.mesh_metrics_rows([str(stl)], 0.001)[0]
    assert mm["triangles"] == 12 and 0.01 < mm["edge_length_mean"] < 0.06  # metres



def test_a_dataset_from_before_a_field_was_added_still_opens(tmp_path):
    """A dataset merged before ``grasps/flagged`` existed opens, and reads it as the layout's
    default (no label was flagged then), so that ``diff`` compares it with one made after."""
    import shutil

    import zarr

    root = make_results(tmp_path / "results", {"a": (6, 2), "b": (4, 0)})
    _, ds = do_merge(root, ["a", "b"], tmp_path / "new")
    assert ds.object("a").grasps["flagged"].dtype == bool and not ds.object("a").grasps["flagged"].any()
    shutil.copytree(tmp_path / "new", tmp_path / "old")
    del zarr.open_group(tmp_path / "old" / f"{G}.zarr", mode="a")["grasps"]["flagged"]
    zarr.consolidate_metadata(tmp_path / "old" / f"{G}.zarr")
    old = graspfactory.load(tmp_path / "old" / f"{G}.zarr")
    assert "flagged" not in zarr.open_group(tmp_path / "old" / f"{G}.zarr", mode="r")["grasps"]
    assert list(old.object("b").grasps["flagged"]) == [False] * 4
    assert diff.diff_datasets(tmp_path / "old", tmp_path / "new")["grippers"][G]["objects_changed"] == {}
