"""The workflow end to end on a tiny config: lint, dry runs, a full run, determinism, rebuilds,
and an interrupted run."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import REPO, require_validation
from graspfactory.store import file_sha256, read_arrays, read_meta
from graspfactory.physics.engines.sapien import position_iterations

SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile")]
ENV = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
TINY = ["kingpin_nut", "wedge"]
#: the tiny run's physics: a light part and slippery pads, so that the wedge's labels are decided
#: by its geometry beyond doubt (see write_wedge)
FRICTION, MASS = 0.05, 0.05
WEDGE_HALF_ANGLE = np.deg2rad(6.0)
EVALUATED = 12  # representatives evaluated per object and gripper
TRIALS = 3  # trials per evaluated grasp (the robust label)


def write_wedge(path: Path) -> Path:
    """A prism (mm) built to have both successes and failures, each beyond doubt.

    Its cross-section is a trapezoid, 52 mm wide at y = -20 mm and narrower at y = +20 mm: two
    parallel faces (y = +-20 mm) and two legs that lean 6 degrees from the y axis (their normals 6
    degrees from the x axis), so that the legs' normals are 12 degrees from opposite (inside the sampler's 15 degree cone). Extruded
    50 mm along z, so the end caps are parallel too. At friction 0.05 (tan 2.9 degrees):
    - across parallel faces the pads hold 2 mu F = 7 N (Panda) against 0.5 N of weight: success;
    - across the legs each pad's push leans 6 degrees, beyond the friction cone, so the squeeze
      drives the part towards its wide side with 2 F (sin 6 - mu cos 6), about 8 N: it shoots
      out of the hand unless that side faces the palm, which then stops it.
    """
    a0, h, length = 0.026, 0.020, 0.050
    a1 = a0 - 2 * h * np.tan(WEDGE_HALF_ANGLE)
    corners = [(x, y, z) for x, y in ((-a0, -h), (a0, -h), (a1, h), (-a1, h)) for z in (-length / 2, length / 2)]
    import trimesh

    trimesh.convex.convex_hull(np.array(corners) * 1000.0).export(path)
    return path


def run(args, cwd, check=True, **kw):
    p = subprocess.run(SNAKEMAKE + args, cwd=cwd, env=ENV, capture_output=True, text=True, **kw)
    if check and p.returncode != 0:
        raise AssertionError(f"snakemake {args} failed:\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}")
    return p


def tiny_workdir(path: Path, objects: list[str] = TINY) -> Path:
    """A working directory with a 3-object manifest (one of them rejected by repair) and a small config."""
    path.mkdir(parents=True, exist_ok=True)
    rows = ["object_id\tpath\tsha256\tunits\tsource\tlicense"]
    for oid in objects:
        f = write_wedge(path / "wedge.stl") if oid == "wedge" else REPO / "data" / "objects" / f"{oid}.stl"
        rows.append(f"{oid}\t{f}\t{file_sha256(f)}\tmm\tgraspfactory\tCC0-1.0")
    # repair turns it away: at most 5% new surface (repair.max_new_surface_fraction below), and its
    # hole patches are 10% (light fixes) and 19% (remesh) of its area
    bad = require_validation("thingi10k-defects", "holes", "42722.stl")
    rows.append(f"holey\t{bad}\t{file_sha256(bad)}\tmm\tThingi10K\tsee THIRD_PARTY_LICENSES.md")
    (path / "objects.tsv").write_text("\n".join(rows) + "\n")
    cfg = {
        "seed": 3,
        "manifest": "objects.tsv",  # relative: the config (kept in the dataset) is the same in every directory
        "gripper_dir": str(REPO / "data" / "grippers"),
        "repair": {"max_new_surface_fraction": 0.05},
        "sample": {"points": 120},
        "cluster": {"n_clusters": {"franka_panda": 40, "robotiq_2f85": 60}},
        "decompose": {"resolution": 500, "mcts_iterations": 20},
        "evaluate": {"max_grasps": {"franka_panda": EVALUATED, "robotiq_2f85": EVALUATED}, "record_per_reason": 1,
                     "friction": FRICTION, "mass": MASS, "robust": {"trials": TRIALS}},
    }
    (path / "config.yaml").write_text(yaml.safe_dump(cfg))
    return path


def artifact_digests(workdir: Path) -> dict[str, str]:
    """sha256 of every file of every artifact (stores and the report). Recordings (.rrd) are not
    byte-reproducible (rerun writes its own ids and times) and are compared by existence only."""
    out = {}
    for sub in ("results/objects", "results/grasps", "results/report", "results/dataset"):
        for p in sorted((workdir / sub).rglob("*")):
            if p.suffix == ".rrd":
                out[str(p.relative_to(workdir))] = "recording"
            elif p.is_file():
                out[str(p.relative_to(workdir))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    wd = tiny_workdir(tmp_path_factory.mktemp("wf") / "a")
    run(["--cores", "2"], wd)
    return wd, artifact_digests(wd)


def test_lint_and_default_dry_run_plans_every_stage(tmp_path):
    p = run(["--lint"], REPO)
    assert "good condition" in p.stdout + p.stderr
    # the default objects, planned from an empty directory: every job of every stage
    (tmp_path / "config.yaml").write_text(yaml.safe_dump({
        "manifest": str(REPO / "data/objects/manifest.tsv"), "gripper_dir": str(REPO / "data/grippers")}))
    p = run(["-n", "--quiet", "rules", "--cores", "2", "--directory", str(tmp_path)], tmp_path)
    text = p.stdout + p.stderr
    n_obj, n_grip = 13, 2
    for rule, count in [("import_object", n_obj), ("repair", n_obj), ("decimate", n_obj),
                        ("sample", n_obj * n_grip), ("collide", n_obj * n_grip),
                        ("cluster", n_obj * n_grip), ("decompose", n_obj), ("evaluate", n_obj * n_grip),
                        ("report", 1), ("split", 1), ("merge", n_grip), ("stats", n_grip)]:
        line = next((ln for ln in text.splitlines() if ln.split()[:1] == [rule]), None)
        assert line is not None and int(line.split()[1]) == count, (rule, line)


def test_full_run_reports_every_object_and_the_rejection(first_run):
    wd, digests = first_run
    report = (wd / "results/report/objects.tsv").read_text().splitlines()
    rows = [r.split("\t") for r in report[1:]]
    assert len(rows) == 3 * 2
    holey = [r for r in rows if r[0] == "holey"]
    assert len(holey) == 2 and all(r[3] == "rejected" and r[4] == "repair" and r[5] for r in holey)
    ok = [r for r in rows if r[0] != "holey"]
    assert all(r[3] == "ok" for r in ok)
    for g in ("franka_panda", "robotiq_2f85"):
        meta = read_meta(wd / f"results/grasps/{g}/kingpin_nut/clusters.zarr")
        assert meta["status"] == "ok" and meta["record"]["clusters"] > 0
        assert meta["gripper"] == g and set(meta["inputs"]) == {"grasps", "gripper"}
        ev = read_meta(wd / f"results/grasps/{g}/kingpin_nut/eval.zarr")
        assert ev["status"] == "ok" and ev["record"]["evaluated"] == EVALUATED
        assert position_iterations(ev["params"], g) > 0 and ev["libs"]["sapien"] != "absent"
        assert (wd / f"results/grasps/{g}/kingpin_nut/eval.rrd").stat().st_size > 0
        assert (wd / f"results/grasps/{g}/holey/eval.rrd").exists()  # rejected: an empty recording
    assert (wd / "results/logs/repair/holey.log").read_text().count("rejected") >= 1
    assert (wd / "results/benchmarks/repair/kingpin_nut.tsv").exists()


def test_dataset_store_split_stats_and_report(first_run, tmp_path):
    wd, _ = first_run
    import graspfactory

    for g in ("franka_panda", "robotiq_2f85"):
        ds = graspfactory.load(wd / f"results/dataset/{g}.zarr")
        ds.check()
        assert ds.object_ids == TINY and ds.gripper == g
        for oid in ds.object_ids:
            o = ds.object(oid)
            cf = read_meta(wd / f"results/grasps/{g}/{oid}/collision_free.zarr")["record"]
            assert len(o.poses) == cf["collision_free"] and len(o.negatives["width"]) == cf["dropped"]
            assert o.evaluated.sum() == EVALUATED and len(np.unique(o.grasps["cluster"])) == o.grasps["representative"].sum()
            assert o.mesh().is_watertight and o.info["mass"] > 0
            # the robust label: p is the fraction of the trials held, success is p at the threshold
            ev = o.evaluated
            assert np.all(o.grasps["trials"][ev] == TRIALS) and np.all(o.grasps["trials"][~ev] == 0)
            p = o.success_probability
            assert np.all(np.isin(np.rint(p[ev] * TRIALS), np.arange(TRIALS + 1))) and np.all(np.isnan(p[~ev]))
            assert np.array_equal(o.success[ev], p[ev] >= 0.5)
            eval_store = read_arrays(wd / f"results/grasps/{g}/{oid}/eval.zarr")
            assert np.array_equal(eval_store["trial_success"].mean(axis=1), eval_store["success_probability"])
            assert np.array_equal(eval_store["trial_success"][:, 0], eval_store["nominal_success"])
            # each grasp's trials are the ones its own index (into collision_free) draws
            meta = read_meta(wd / f"results/grasps/{g}/{oid}/eval.zarr")
            from graspfactory.physics.robust import trials_for

            want = trials_for(meta["params"], meta["seed"], oid, g, eval_store["grasp_index"])
            assert np.array_equal(eval_store["trial_friction_scale"], [[t.friction_scale for t in ts] for ts in want])
            assert np.array_equal(eval_store["trial_translation"], [[t.translation for t in ts] for ts in want])
        assert [r["object_id"] for r in ds.meta["record"]["rejected"]] == ["holey"]
        summary = json.loads((wd / f"results/dataset/stats/{g}/summary.json").read_text())
        assert summary["objects"] == 2 and summary["rejected_by_stage"] == {"repair": 1}
        assert summary["evaluated"] == 2 * EVALUATED
        assert sum(summary["success_probability_counts"].values()) == 2 * EVALUATED
        assert (wd / f"results/dataset/stats/{g}/mesh_metrics.png").stat().st_size > 0
    lists = {s: (wd / f"results/dataset/split/{s}.txt").read_text().split() for s in ("train", "val", "test")}
    assert sorted(sum(lists.values(), [])) == sorted(TINY + ["holey"])
    report = tmp_path / "report.html"
    run(["--report", str(report)], wd)
    html = report.read_text(errors="replace")
    assert "mesh_metrics.png" in html and "coverage.png" in html


def test_labels_are_the_ones_physics_leaves_no_doubt_about(first_run):
    """End to end, the wedge's evaluated grasps (see write_wedge) get the labels the statics give
    in their nominal trial (the other trials move the hand and the friction, which the statics
    below do not cover): every grasp across two parallel faces holds; every grasp across the two
    legs fails unless the squeeze drives the part into the palm (or it starts near enough to the
    palm to be stopped by it). So the run's nominal success rate is neither 0 nor 1."""
    import trimesh

    import graspfactory
    from graspfactory.grippers import load_gripper

    wd, _ = first_run
    lean = 2 * np.degrees(WEDGE_HALF_ANGLE)
    for g in ("franka_panda", "robotiq_2f85"):
        o = graspfactory.load(wd / f"results/dataset/{g}.zarr").object("wedge")
        mesh = o.mesh()
        palm_top = max(b["center"][2] + 0.5 * b["size"][2] for b in load_gripper(REPO / "data" / "grippers" / g).spec["palm"])
        extent = float(np.max(mesh.extents))
        faces, legs = [], []
        for i in np.flatnonzero(o.evaluated):
            _, _, tri = trimesh.proximity.closest_point(mesh, o.grasps["contact_points"][i])
            n = mesh.face_normals[tri]
            opposed = np.degrees(np.arccos(np.clip(-n[0] @ n[1], -1.0, 1.0)))  # 0: parallel faces
            # the legs' squeeze drives the part along -y (towards its wide side); the approach
            # axis z points from the palm to the part, so a positive component is away from the palm
            away = float(np.array([0.0, -1.0, 0.0]) @ o.poses[i][:3, 2])
            # how far the part starts in front of the palm (gripper frame): over the squeeze's whole
            # travel, at most the part's extent, a push with a component -away towards the palm
            # brings it up to -away x extent closer, so a part that starts nearer may be stopped
            # by the palm (at 7eddb43 a leg grasp 2.1 mm in front of the palm, away -0.08, held)
            P = np.linalg.inv(o.poses[i])
            clearance = float((mesh.vertices @ P[:3, :3].T + P[:3, 3])[:, 2].min()) - palm_top
            row = (int(i), bool(o.grasps["nominal_success"][i]), int(o.grasps["nominal_failure"][i]), round(away, 2))
            if opposed < 1.0:
                faces.append(row)
            elif abs(opposed - lean) < 1.0 and away > -0.1 and clearance > max(0.0, -away) * extent:
                legs.append(row)  # sideways or out through the fingertips, beyond the palm's reach
        assert faces and legs, (g, faces, legs)
        from graspfactory.physics.labels import FAILURES

        if g == "franka_panda":
            assert all(ok for _, ok, _, _ in faces), (g, "a face grasp failed", faces)
        else:
            # The 2F-85's real outer finger stands up to 31 mm out beside the pads: the light wedge
            # turns between the closing pads (the fingers meet its faces at an edge), and in one
            # face grasp of ten (at c3546f2) it then meets the outer finger and is lost; run
            # without the cranks, that grasp holds. Every other face grasp holds, and a failure
            # is the part leaving the hand, never a collision or a blow-up.
            held = [ok for _, ok, _, _ in faces]
            assert sum(held) >= 0.9 * len(held), (g, "face grasps failed", faces)
            assert {FAILURES[f] for _, ok, f, _ in faces if not ok} <= {"lost"}, (g, faces)
        assert not any(ok for _, ok, _, _ in legs), (g, "a leg grasp held", legs)
        # it left the hand: while closing (no_contact) or later (lost), never a collision or blow-up

        assert {FAILURES[f] for _, _, f, _ in legs} <= {"no_contact", "lost"}, (g, legs)
        assert 0 < o.grasps["nominal_success"][o.evaluated].mean() < 1


def test_second_run_in_a_fresh_directory_is_byte_identical(first_run, tmp_path):
    """Built in two steps (one object first, then the other joins): the same bytes as in one go, and
    the object that joined is the only change to the dataset."""
    wd, digests = first_run
    wd2 = tiny_workdir(tmp_path / "b", [o for o in TINY if o != "wedge"])
    run(["--cores", "1"], wd2)  # other core count, other order
    shutil.copytree(wd2 / "results/dataset", tmp_path / "before")
    tiny_workdir(tmp_path / "b")
    run(["--cores", "1"], wd2)
    assert artifact_digests(wd2) == digests
    from graspfactory.dataset.diff import diff_datasets

    d = diff_datasets(tmp_path / "before", wd2 / "results/dataset")
    for g in ("franka_panda", "robotiq_2f85"):
        assert d["grippers"][g]["objects_added"] == ["wedge"], d
        assert not d["grippers"][g]["objects_changed"] and d["grippers"][g]["unchanged"] == 1
    before = (tmp_path / "before/split.tsv").read_text().splitlines()
    after = (wd2 / "results/dataset/split.tsv").read_text().splitlines()
    assert set(before) <= set(after)  # no object's split changed


def _mtimes(workdir: Path, object_id: str) -> dict[str, int]:
    """Modification times of every file of one object's artifacts (stores, recordings, logs)."""
    out = {}
    for sub in ("results/objects", "results/grasps/*", "results/logs/*", "results/logs/*/*"):
        for d in workdir.glob(f"{sub}/{object_id}*"):
            for p in [d] if d.is_file() else d.rglob("*"):
                if p.is_file():
                    out[str(p.relative_to(workdir))] = p.stat().st_mtime_ns
    return out


def test_one_object_one_stage_rebuild_is_identical(first_run):
    wd, digests = first_run
    before = {oid: _mtimes(wd, oid) for oid in TINY + ["holey"]}
    assert before["wedge"] and before["kingpin_nut"]
    target = "results/grasps/robotiq_2f85/wedge/clusters.zarr"
    run([target, "--forcerun", "repair", "--cores", "2"], wd)
    after = _mtimes(wd, "wedge")
    # the repair and every stage from it to the target ran again (new files), to the same bytes
    for stage in ("results/objects/wedge/repair.zarr/zarr.json", "results/objects/wedge/decimate.zarr/zarr.json",
                  f"{target}/zarr.json"):
        assert after[stage] > before["wedge"][stage], stage
    assert after["results/grasps/franka_panda/wedge/clusters.zarr/zarr.json"] == \
        before["wedge"]["results/grasps/franka_panda/wedge/clusters.zarr/zarr.json"]  # not asked for
    assert artifact_digests(wd) == digests
    # The other gripper's stages of that object are now older than its repair store, so a full run
    # redoes them (Snakemake compares times) -- to the same bytes, and touches no other object.
    run(["--cores", "2"], wd)
    assert _mtimes(wd, "wedge")["results/grasps/franka_panda/wedge/clusters.zarr/zarr.json"] > \
        before["wedge"]["results/grasps/franka_panda/wedge/clusters.zarr/zarr.json"]
    for oid in ("kingpin_nut", "holey"):
        assert _mtimes(wd, oid) == before[oid], oid
    assert artifact_digests(wd) == digests


def _stores_being_written(results: Path) -> list[Path]:
    """Stores (``*.zarr``) being written: their ``.partial-<pid>`` folders. Jobs rename and remove
    folders while this walks, so entries that vanish are skipped."""
    found = []
    for root, dirs, _ in os.walk(results, onerror=lambda e: None):
        found += [Path(root) / d for d in dirs if ".zarr.partial-" in d]
    return found


def _group_stopped(pgid: int) -> bool:
    """Whether every process of the group is stopped (state T), as SIGSTOP leaves them once it has
    been delivered (killpg returns before that)."""
    states = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # the process has just exited
            continue
        if int(fields[2]) == pgid:  # fields: state, ppid, pgrp, ...
            states.append(fields[0])
    return all(st in "TtZX" for st in states)


def test_killed_run_restarts_to_the_same_artifacts(first_run, tmp_path):
    """A crash while a store is half written: the half-written store never counts as done, and the
    restarted run gives the same bytes and leaves no partial file behind. The run is frozen
    (SIGSTOP) the moment a store is seen being written, so that the kill lands mid-write for
    certain, then killed (SIGKILL)."""
    _, digests = first_run
    wd = tiny_workdir(tmp_path / "c")
    proc = subprocess.Popen(SNAKEMAKE + ["--cores", "2"], cwd=wd, env=ENV, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline, partial = time.time() + 300, None
    try:
        while time.time() < deadline and proc.poll() is None:
            if _stores_being_written(wd / "results"):
                os.killpg(proc.pid, signal.SIGSTOP)  # freeze every job where it is
                frozen_by = time.time() + 10
                while not _group_stopped(proc.pid) and time.time() < frozen_by:
                    time.sleep(0.001)
                partials = _stores_being_written(wd / "results")
                if partials:
                    partial = partials[0]
                    break
                os.killpg(proc.pid, signal.SIGCONT)  # the write finished in between: go on
            time.sleep(0.005)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # a crash: nobody cleans up
        except ProcessLookupError:  # the run ended by itself (then `partial` is None, said below)
            pass
        proc.wait()
    assert partial is not None, "never saw a store being written"
    target = partial.parent / partial.name.split(".partial-")[0]
    assert partial.exists() and not target.exists()  # half written, and nothing counts as done
    assert not (wd / "results/report/objects.tsv").exists(), "killed too late to test anything"
    run(["--unlock"], wd)  # a killed Snakemake leaves its lock, as after any crash
    run(["--cores", "2"], wd)
    assert artifact_digests(wd) == digests
    assert not list(wd.rglob("*.partial-*"))


def test_audit_reproduces_a_stored_label(first_run):
    wd, _ = first_run
    store = wd / "results/grasps/franka_panda/kingpin_nut/eval.zarr"
    p = subprocess.run([str(Path(sys.executable).parent / "graspfactory"), "audit", str(store), "1",
                        "--gripper", str(REPO / "data/grippers/franka_panda")],
                       capture_output=True, text=True, env=ENV)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "reproduced" in p.stdout
    assert (wd / "results/grasps/franka_panda/kingpin_nut/eval.zarr.audit-1.rrd").stat().st_size > 0


def test_bad_config_is_refused_with_the_key(tmp_path):
    wd = tiny_workdir(tmp_path / "d")
    cfg = yaml.safe_load((wd / "config.yaml").read_text())
    cfg["decimate"] = {"reduction": 1.5}
    (wd / "config.yaml").write_text(yaml.safe_dump(cfg))
    p = run(["-n", "--cores", "1"], wd, check=False)
    assert p.returncode != 0 and "reduction" in p.stdout + p.stderr


def test_the_mujoco_engine_runs_the_evaluate_stage_deterministically(first_run, tmp_path):
    """With ``evaluate.engine: mujoco`` the evaluate rule reruns (the engine is a setting stored
    with the labels) and writes the same kind of store, its record naming the engine; two
    directories give the same bytes, on 2 threads and on 1; audit replays a trial in it."""
    wd, _ = first_run
    stores = {}
    for name, cores in (("m1", "2"), ("m2", "1")):
        wd2 = tmp_path / name
        shutil.copytree(wd, wd2, symlinks=True, ignore=shutil.ignore_patterns(".snakemake"))
        cfg = yaml.safe_load((wd2 / "config.yaml").read_text())
        cfg["evaluate"]["engine"] = "mujoco"
        (wd2 / "config.yaml").write_text(yaml.safe_dump(cfg))
        targets = [f"results/grasps/{g}/kingpin_nut/eval.zarr" for g in ("franka_panda", "robotiq_2f85")]
        run(["--cores", cores, "--forcerun", "evaluate", *targets], wd2)
        stores[name] = {p: hashlib.sha256(f.read_bytes()).hexdigest() for t in targets
                        for f in sorted((wd2 / t).rglob("*")) if f.is_file() for p in [str(f.relative_to(wd2))]}
    assert stores["m1"] == stores["m2"]
    store = tmp_path / "m1/results/grasps/franka_panda/kingpin_nut/eval.zarr"
    meta = read_meta(store)
    assert meta["status"] == "ok" and meta["params"]["engine"] == "mujoco"
    assert meta["record"]["engine"]["name"] == "mujoco" and "mujoco-core" in meta["record"]["engine"]["versions"]
    a = read_arrays(store)
    assert a["trial_success"].shape == (EVALUATED, TRIALS)
    assert (tmp_path / "m1/results/grasps/franka_panda/kingpin_nut/eval.rrd").stat().st_size > 0
    p = subprocess.run([str(Path(sys.executable).parent / "graspfactory"), "audit", str(store), "2", "--trial", "1",
                        "--gripper", str(REPO / "data/grippers/franka_panda")], capture_output=True, text=True, env=ENV)
    assert p.returncode == 0 and "reproduced" in p.stdout, p.stdout + p.stderr
