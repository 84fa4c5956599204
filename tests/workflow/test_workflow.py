"""The workflow end to end on a tiny config: lint, dry runs, a full run, determinism, rebuilds,
and an interrupted run.

Runs of the whole workflow: ``second_run`` (local, in two steps, with a crash), ``tiny_run``
(local, in one go) and, where a SLURM answers, ``slurm_run`` (one object through the SLURM
profile). The last two run in the background while the tests that read only ``second_run`` go
first; the last tests compare the runs' bytes."""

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

from conftest import (ENV, EVALUATED, REPO, SNAKEMAKE, TINY, TRIALS, WEDGE_HALF_ANGLE, artifact_digests,
                      check_grasp_recording, read_recording, tiny_workdir)
from conftest import snakemake as run
from graspfactory.store import read_arrays, read_meta
from graspfactory.physics.engines.sapien import position_iterations

# every test here runs Snakemake; those on the tiny workflow read one validation mesh (its rejected
# object), and those on its shared run (conftest.tiny_run, minutes) are slow
pytestmark = pytest.mark.workflow

@pytest.mark.slow  # Snakemake's lint and dry runs: 11 to 24 s on 2 cores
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
    assert not any(ln.split()[:1] in (["train"], ["benchmark"]) for ln in text.splitlines())  # none by default
    # with benchmark.baselines: per gripper the learned one trained, each scored, their table
    cfg = yaml.safe_load((tmp_path / "config.yaml").read_text())
    cfg["benchmark"] = {"baselines": ["prior", "learned"], "grasps": 20, "train_steps": 50}
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    p = run(["-n", "-p", "--cores", "2", "--directory", str(tmp_path)], tmp_path)
    text = p.stdout + p.stderr
    for rule, count in [("train", n_grip), ("benchmark", 2 * n_grip), ("benchmark_table", n_grip)]:
        line = next((ln for ln in text.splitlines() if ln.split()[:1] == [rule]), None)
        assert line is not None and int(line.split()[1]) == count, (rule, line)
    cmds = [ln.split("Shell command: ", 1)[1].strip() for ln in text.splitlines() if "Shell command: " in ln]
    assert ("graspfactory train results/dataset/franka_panda.zarr --gripper "
            f"{REPO}/data/grippers/franka_panda/gripper.yaml --out results/benchmark/franka_panda/model --seeds 0 1 "
            "--steps 50 --torch-threads 1 > results/logs/train/franka_panda.log 2>&1") in cmds
    learned = next(c for c in cmds if "--out results/benchmark/robotiq_2f85/learned" in c)
    assert "--generator results/benchmark/robotiq_2f85/model/generator.py:generate" in learned
    assert "--split test" in learned and "--grasps 20 --seeds 0 1" in learned
    prior = next(c for c in cmds if "--out results/benchmark/franka_panda/prior" in c)
    assert "--generator graspfactory.benchmark.baselines:prior" in prior
    assert ("graspfactory benchmark-table results/benchmark/franka_panda/prior results/benchmark/franka_panda/learned "
            "--labels prior learned --out results/benchmark/franka_panda/table.md") in " ".join(cmds)


def check_eval_recording(rrd: Path, store: Path) -> dict:
    """An evaluate stage's recording, read back: the object's mesh (static) and its pose, every
    hand link's boxes and pose, the label and the finger force; one grasp per nominal outcome (the
    first success and the first failure of each reason, record_per_reason: 1), each with its stored
    nominal label and success probability, and its frames on both timelines from the start
    (sim_time 0) on, as many for the object as for each link."""
    from graspfactory.physics.labels import FAILURES

    rec, a, meta = read_recording(rrd), read_arrays(store), read_meta(store)
    want, seen = [], set()
    for i, (ok, f) in enumerate(zip(a["nominal_success"], a["nominal_failure"])):
        key = "success" if ok else FAILURES[int(f)]
        if key not in seen:
            seen.add(key)
            want.append(i)
    assert sorted(rec["labels"]) == want, (rec["labels"], want)
    for i in want:
        label = rec["labels"][i]
        assert label["success"] == str(bool(a["nominal_success"][i])), (i, label)
        assert label["failure"] == FAILURES[int(a["nominal_failure"][i])], (i, label)
        assert float(label["success_probability"]) == round(float(a["success_probability"][i]), 4), (i, label)
    links = {e.split("/")[3] for e in rec["entities"] if e.startswith("/world/hand/")}
    assert len(links) >= 3 and "/world/object/mesh" in rec["static"]
    assert rec["entities"] >= {"/world/object", "/label", "/finger_force"} | {f"/world/hand/{k}" for k in links} \
        | {f"/world/hand/{k}/boxes" for k in links}
    assert rec["timelines"] == {"grasp", "sim_time"}
    frames = rec["frames"]
    for i in want:
        t = frames["/world/object"][i]
        assert len(t) > 50 and t == sorted(t) and 0 < t[0] < t[-1], (i, len(t))  # a trajectory, not a pose
        assert all(frames[f"/world/hand/{k}"][i] == t for k in links), i
        assert frames["/label"][i] == [0.0] and len(frames["/finger_force"][i]) > 1
    assert rec["properties"]["object_id"] == meta["object_id"] and rec["properties"]["gripper"] == meta["gripper"]
    return rec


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


@pytest.fixture(scope="module")
def second_run(tiny_run_started, slurm_run_started, tmp_path_factory):
    """The tiny workflow again, in a fresh directory, built in two steps (the kingpin nut first,
    then the wedge and the rejected object join) with a crash in the second: the run is frozen (SIGSTOP) the moment
    a store is seen being written, so that the kill lands mid-write for certain, then killed
    (SIGKILL), and restarted (another order than tiny_run's; the mujoco engine's test below runs
    on 1 core and 2). It is built while tiny_run's run goes on in the background (asking for
    ``tiny_run_started`` starts it), so the tests that read only this run come first in this
    file; the last ones compare its bytes with tiny_run's. It serves the rebuild, audit and
    engine tests too, whose bytes are then tiny_run's (checked at the end). Its first step's
    artifacts (their digests, and a copy of its dataset) are kept: the SLURM run (conftest's
    ``slurm_run``, started here too) builds the same manifest."""
    tmp = tmp_path_factory.mktemp("second")
    wd = tiny_workdir(tmp / "b", ["kingpin_nut"], rejected=False)
    run(["--cores", "2"], wd)
    first = artifact_digests(wd)
    shutil.copytree(wd / "results/dataset", tmp / "before")
    tiny_workdir(tmp / "b")  # the wedge and the rejected object join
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
    killed = {"partial": partial, "partial_existed": partial is not None and partial.exists(),
              "target_existed": partial is not None and (partial.parent / partial.name.split(".partial-")[0]).exists(),
              "report": (wd / "results/report/objects.tsv").read_text()}
    run(["--unlock"], wd)  # a killed Snakemake leaves its lock, as after any crash
    run(["--cores", "2"], wd)
    return wd, tmp / "before", killed, first


@pytest.mark.validation
@pytest.mark.slow
def test_an_object_that_joins_is_the_only_change_to_the_dataset(second_run):
    """Built in two steps (one object first, then two join, one of them rejected by repair): the
    object that joined is the only change to the dataset, the rejected one is named as newly
    rejected, and no object's split changed. (That the two steps give the bytes of one go is the
    last tests' check.)"""
    wd2, before_dir = second_run[:2]
    from graspfactory.dataset.diff import diff_datasets

    d = diff_datasets(before_dir, wd2 / "results/dataset")
    for g in ("franka_panda", "robotiq_2f85"):
        assert d["grippers"][g]["objects_added"] == ["wedge"], d
        assert list(d["grippers"][g]["newly_rejected"]) == ["holey"], d
        assert not d["grippers"][g]["objects_changed"] and d["grippers"][g]["unchanged"] == 1
    before = (before_dir / "split.tsv").read_text().splitlines()
    after = (wd2 / "results/dataset/split.tsv").read_text().splitlines()
    assert set(before) <= set(after)  # no object's split changed


@pytest.mark.validation
@pytest.mark.slow
def test_killed_run_restarts_to_the_same_artifacts(second_run):
    """A crash while a store is half written (second_run): the half-written store never counts as
    done, and the restarted run leaves no partial file behind (and gives tiny_run's bytes: the
    last tests' check)."""
    wd, _, killed, _ = second_run
    assert killed["partial"] is not None, "never saw a store being written"
    assert killed["partial_existed"] and not killed["target_existed"]  # half written, and nothing counts as done
    assert "wedge" not in killed["report"], "killed too late to test anything"  # the first step's report
    assert not list(wd.rglob("*.partial-*"))


def _mtimes(workdir: Path, object_id: str) -> dict[str, int]:
    """Modification times of every file of one object's artifacts (stores, recordings, logs)."""
    out = {}
    for sub in ("results/objects", "results/grasps/*", "results/logs/*", "results/logs/*/*"):
        for d in workdir.glob(f"{sub}/{object_id}*"):
            for p in [d] if d.is_file() else d.rglob("*"):
                if p.is_file():
                    out[str(p.relative_to(workdir))] = p.stat().st_mtime_ns
    return out


@pytest.mark.validation
@pytest.mark.slow
def test_one_object_one_stage_rebuild_is_identical(second_run):
    """In second_run's directory (whose bytes are tiny_run's: the last tests' check)."""
    wd = second_run[0]
    digests = artifact_digests(wd)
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
    for oid in ("kingpin_nut", "holey"):
        assert _mtimes(wd, oid) == before[oid], oid
    # The other gripper's stages of that object are now older than its repair store, so a full run
    # would redo them (Snakemake compares times): a dry run plans those, the object's decompose (not
    # asked for above), both grippers' evaluate of it and the dataset rules after them, for no other
    # object. (That a stage run again gives the same bytes is shown above, and for every stage by
    # the fresh runs' bytes at the end of this file; running them here cost about 30 CPU-s of the
    # suite.) Then --touch marks them done, so that the tests after this one find a finished run.
    planned = _planned_jobs(run(["-n", "--cores", "2"], wd))
    wedge = "gripper={}, object=wedge"
    assert planned == sorted([("decompose", "object=wedge"),
                              *((s, wedge.format("franka_panda")) for s in ("sample", "collide", "cluster", "evaluate")),
                              ("evaluate", wedge.format("robotiq_2f85")),
                              *((r, f"gripper={g}") for r in ("merge", "stats") for g in ("franka_panda", "robotiq_2f85")),
                              ("report", ""), ("all", "")]), planned
    run(["--touch", "--cores", "1"], wd)
    p = run(["-n", "--cores", "1"], wd)
    assert "Nothing to be done" in p.stdout + p.stderr
    assert artifact_digests(wd) == digests


def _planned_jobs(p: subprocess.CompletedProcess) -> list[tuple[str, str]]:
    """(rule, wildcards) of every job a Snakemake dry run printed, sorted."""
    jobs = []
    for line in (p.stdout + p.stderr).splitlines():
        s = line.strip()
        if s.startswith(("rule ", "localrule ")) and s.endswith(":"):
            jobs.append([s.split()[1][:-1], ""])
        elif s.startswith("wildcards:") and jobs:
            jobs[-1][1] = s.split(":", 1)[1].strip()
    return sorted(tuple(j) for j in jobs)


@pytest.mark.validation
@pytest.mark.slow
def test_audit_reproduces_a_stored_label(second_run):
    wd = second_run[0]
    store = wd / "results/grasps/franka_panda/kingpin_nut/eval.zarr"
    p = subprocess.run([str(Path(sys.executable).parent / "graspfactory"), "audit", str(store), "1",
                        "--gripper", str(REPO / "data/grippers/franka_panda")],
                       capture_output=True, text=True, env=ENV)
    assert p.returncode == 0, p.stdout + p.stderr
    check_audit_recording(wd / "results/grasps/franka_panda/kingpin_nut/eval.zarr.audit-1.rrd", store, 1, 0)


def check_audit_recording(rrd: Path, store: Path, grasp: int, trial: int) -> None:
    """What audit wrote, read back: the grasp re-simulated with its states (a trajectory for the
    object and every link), its label the one the store holds for that trial, and the audit's
    provenance (which store, grasp and trial; the stored label)."""
    from graspfactory.physics.labels import FAILURES

    a = read_arrays(store)
    stored = (bool(a["trial_success"][grasp, trial]), FAILURES[int(a["trial_failure"][grasp, trial])])
    rec = check_grasp_recording(rrd, grasp, *stored)  # reproduced, as audit says
    assert list(rec["labels"]) == [grasp], rec["labels"]
    assert rec["properties"]["audit_of"] == str(store)
    assert (rec["properties"]["grasp"], rec["properties"]["trial"]) == (str(grasp), str(trial))
    assert f"'success': {stored[0]}, 'failure': '{stored[1]}'" in rec["properties"]["stored"]


#: grasps the MuJoCo engine's workflow test evaluates (of the kingpin nut's, for the Panda)
MUJOCO_EVALUATED = 2


@pytest.mark.validation
@pytest.mark.slow
def test_the_mujoco_engine_runs_the_evaluate_stage_deterministically(second_run, tmp_path):
    """With ``evaluate.engine: mujoco`` the evaluate rule reruns (the engine is a setting stored
    with the labels) and writes the same kind of store, its record naming the engine; two
    directories give the same bytes, run with 2 cores and with 1; audit replays a trial in it. On
    copies of second_run's directory."""
    wd = second_run[0]
    stores = {}
    # the Panda's with 2 cores and with 1 (the 2F-85 in MuJoCo: tests/unit/test_mujoco.py)
    for name, cores, grippers in (("m1", "2", ("franka_panda",)), ("m2", "1", ("franka_panda",))):
        wd2 = tmp_path / name
        shutil.copytree(wd, wd2, symlinks=True, ignore=shutil.ignore_patterns(".snakemake"))
        cfg = yaml.safe_load((wd2 / "config.yaml").read_text())
        cfg["evaluate"]["engine"] = "mujoco"
        cfg["evaluate"]["max_grasps"]["franka_panda"] = MUJOCO_EVALUATED
        (wd2 / "config.yaml").write_text(yaml.safe_dump(cfg))
        targets = [f"results/grasps/{g}/kingpin_nut/eval.zarr" for g in grippers]
        untouched = {p: p.stat().st_mtime_ns for p in (wd2 / "results/grasps/franka_panda/wedge/eval.zarr/zarr.json",
                                                        wd2 / "results/dataset/franka_panda.zarr/zarr.json")}
        # the targets before --forcerun, whose list would take them as rule names (and then rerun
        # every object's evaluate and the dataset)
        run(["--cores", cores, *targets, "--forcerun", "evaluate"], wd2)
        assert {p: p.stat().st_mtime_ns for p in untouched} == untouched  # only the targets ran
        stores[name] = {p: hashlib.sha256(f.read_bytes()).hexdigest() for t in targets
                        for f in sorted((wd2 / t).rglob("*")) if f.is_file() for p in [str(f.relative_to(wd2))]}
    assert stores["m1"] == stores["m2"] and stores["m2"]
    store = tmp_path / "m1/results/grasps/franka_panda/kingpin_nut/eval.zarr"
    meta = read_meta(store)
    assert meta["status"] == "ok" and meta["params"]["engine"] == "mujoco"
    assert meta["record"]["engine"]["name"] == "mujoco" and "mujoco-core" in meta["record"]["engine"]["versions"]
    a = read_arrays(store)
    assert a["trial_success"].shape == (MUJOCO_EVALUATED, TRIALS)
    check_eval_recording(tmp_path / "m1/results/grasps/franka_panda/kingpin_nut/eval.rrd", store)
    p = subprocess.run([str(Path(sys.executable).parent / "graspfactory"), "audit", str(store), "1", "--trial", "1",
                        "--gripper", str(REPO / "data/grippers/franka_panda")], capture_output=True, text=True, env=ENV)
    assert p.returncode == 0, p.stdout + p.stderr
    check_audit_recording(Path(f"{store}.audit-1-trial1.rrd"), store, 1, 1)


@pytest.mark.slow  # Snakemake's lint and dry runs: 11 to 24 s on 2 cores
@pytest.mark.validation
def test_bad_config_is_refused_with_the_key(tmp_path):
    wd = tiny_workdir(tmp_path / "d")
    cfg = yaml.safe_load((wd / "config.yaml").read_text())
    cfg["decimate"] = {"reduction": 1.5}
    (wd / "config.yaml").write_text(yaml.safe_dump(cfg))
    p = run(["-n", "--cores", "1"], wd, check=False)
    assert p.returncode != 0 and "reduction" in p.stdout + p.stderr


@pytest.mark.validation
@pytest.mark.slow
def test_full_run_reports_every_object_and_the_rejection(tiny_run):
    wd, digests = tiny_run
    report = (wd / "results/report/objects.tsv").read_text().splitlines()
    rows = [r.split("\t") for r in report[1:]]
    assert len(rows) == 3 * 2
    holey = [r for r in rows if r[0] == "holey"]
    assert len(holey) == 2 and all(r[3] == "rejected" and r[4] == "repair" and r[5] for r in holey)
    ok = [r for r in rows if r[0] != "holey"]
    assert all(r[3] == "ok" for r in ok)
    # what SAPIEN simulated and how far the parts lie from the surface: the kingpin nut's parts
    # are within the bound (0.45 mm at the 99th percentile), so it is simulated on them
    assert report[0].split("\t")[6:] == ["simulated_as", "parts_p99_mm", "parts_max_mm", "flagged", "why_flagged"]
    nut = [r for r in ok if r[0] == "kingpin_nut"]
    assert all(r[6] == "parts" and 0 < float(r[7]) <= float(r[8]) < 1.0 and r[9] == "no" for r in nut), nut
    assert all(r[6] in ("surface", "parts") and r[9] == "no" and r[10] == "" for r in ok), ok
    for g in ("franka_panda", "robotiq_2f85"):
        meta = read_meta(wd / f"results/grasps/{g}/kingpin_nut/clusters.zarr")
        assert meta["status"] == "ok" and meta["record"]["clusters"] > 0
        assert meta["gripper"] == g and set(meta["inputs"]) == {"grasps", "gripper"}
        ev = read_meta(wd / f"results/grasps/{g}/kingpin_nut/eval.zarr")
        assert ev["status"] == "ok" and ev["record"]["evaluated"] == EVALUATED
        assert position_iterations(ev["params"], g) > 0 and ev["libs"]["sapien"] != "absent"
        for oid in TINY:  # the wedge's have failures too
            check_eval_recording(wd / f"results/grasps/{g}/{oid}/eval.rrd", wd / f"results/grasps/{g}/{oid}/eval.zarr")
        empty = read_recording(wd / f"results/grasps/{g}/holey/eval.rrd")  # rejected: an empty recording
        assert not empty["labels"] and not empty["frames"] and empty["properties"]["status"] == "rejected"
        assert empty["properties"]["name"] == f"holey / {g}"
    assert (wd / "results/logs/repair/holey.log").read_text().count("rejected") >= 1
    bench = [ln.split("\t") for ln in (wd / "results/benchmarks/repair/kingpin_nut.tsv").read_text().splitlines()]
    assert len(bench) == 2 and bench[0][0] == "s" and float(bench[1][0]) > 0  # Snakemake's benchmark: one timed run
    assert "max_rss" in bench[0] and float(bench[1][bench[0].index("max_rss")]) > 0


@pytest.mark.validation
@pytest.mark.slow
def test_dataset_store_split_stats_and_report(tiny_run, tmp_path):
    wd, _ = tiny_run
    import matplotlib.pyplot as plt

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
        png = plt.imread(wd / f"results/dataset/stats/{g}/mesh_metrics.png")  # a picture, not just bytes
        assert png.ndim == 3 and min(png.shape[:2]) > 200 and len(np.unique(png.reshape(-1, png.shape[2]), axis=0)) > 10
    lists = {s: (wd / f"results/dataset/split/{s}.txt").read_text().split() for s in ("train", "val", "test")}
    assert sorted(sum(lists.values(), [])) == sorted(TINY + ["holey"])
    report = tmp_path / "report.html"
    run(["--report", str(report)], wd)
    html = report.read_text(errors="replace")
    assert "mesh_metrics.png" in html and "coverage.png" in html


def _wedge_grasps(wd: Path, g: str) -> tuple[list, list]:
    """The wedge's evaluated grasps (see write_wedge) across its two parallel faces and across its
    two legs (those the squeeze drives out sideways or through the fingertips, beyond the palm's
    reach), each (grasp, nominal success, nominal failure, away)."""
    import trimesh

    import graspfactory
    from graspfactory.grippers import load_gripper

    lean = 2 * np.degrees(WEDGE_HALF_ANGLE)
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
            legs.append(row)
    assert faces and legs, (g, faces, legs)
    return faces, legs


@pytest.mark.validation
@pytest.mark.slow
def test_labels_are_the_ones_physics_leaves_no_doubt_about(tiny_run):
    """End to end, the wedge's evaluated grasps get the labels the statics give in their nominal
    trial (the other trials move the hand and the friction, which the statics do not cover). The
    Panda: every grasp across the two legs fails unless the squeeze drives the part into the palm
    (or it starts near enough to the palm to be stopped by it); that every grasp across two
    parallel faces holds is the next test's, a known defect, and so are the 2F-85's statics. For
    both, a failure is the part leaving the hand, never a collision or a blow-up. So the run's
    nominal success rate is neither 0 nor 1."""
    import graspfactory
    from graspfactory.physics.labels import FAILURES

    wd, _ = tiny_run
    for g in ("franka_panda", "robotiq_2f85"):
        faces, legs = _wedge_grasps(wd, g)
        if g == "franka_panda":
            assert not any(ok for _, ok, _, _ in legs), (g, "a leg grasp held", legs)
        # it left the hand: while closing (no_contact) or later (lost), never a collision or blow-up
        assert {FAILURES[f] for _, ok, f, _ in faces + legs if not ok} <= {"no_contact", "lost"}, (g, faces, legs)
        o = graspfactory.load(wd / f"results/dataset/{g}.zarr").object("wedge")
        assert 0 < o.grasps["nominal_success"][o.evaluated].mean() < 1


@pytest.mark.validation
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "known defect: one of the Panda's face grasps on the light (50 g), slippery (friction 0.05) "
    "wedge is lost in the rotation (phase 3) while its twin of the same geometry (69% of each pad "
    "on the face, the centre of mass 21.9 mm off the patch across the closing axis) holds, and the "
    "statics give it a twist load of about 0.011 N m against a capacity near 0.035; it held until "
    "the body's mass properties were set before it joined the scene (0577c64), which changed the "
    "first state in float32's last bits only: the label turns on them"))
def test_the_panda_holds_every_face_grasp_of_the_wedge(tiny_run):
    """The Panda across the wedge's two parallel faces: every grasp holds, as the statics say."""
    wd, _ = tiny_run
    faces, _ = _wedge_grasps(wd, "franka_panda")
    assert all(ok for _, ok, _, _ in faces), faces


@pytest.mark.validation
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "known defect: the 2F-85's labels on the light (50 g), slippery (friction 0.05) wedge are not "
    "beyond doubt. Its real outer finger stands up to 31 mm out beside the pads, the wedge turns "
    "between the closing pads, and whether it then holds depends on one step: when SAPIEN's checks "
    "moved from the first to the last step of each 8-step chunk (f84edee, the checks every engine "
    "makes), closing ended one step earlier, a second face grasp of ten turned lost (two of ten; "
    "before, one) and the one leg grasp held through the whole protocol (before: lost, but "
    "only in the last rotation, not while closing as the statics say)"))
def test_the_2f85_gives_the_wedge_the_labels_of_its_statics(tiny_run):
    """The 2F-85 on the wedge as the Panda: every face grasp holds, every leg grasp fails."""
    wd, _ = tiny_run
    faces, legs = _wedge_grasps(wd, "robotiq_2f85")
    assert all(ok for _, ok, _, _ in faces) and not any(ok for _, ok, _, _ in legs), (faces, legs)


@pytest.mark.validation
@pytest.mark.slow
def test_second_run_in_a_fresh_directory_is_byte_identical(tiny_run, second_run):
    """second_run (built in two steps, killed mid-write and restarted, then rebuilt in part by the
    tests above) has tiny_run's bytes, every store's: the same config and inputs give the same
    bytes, whatever the order, the crash or the rebuilds."""
    _, digests = tiny_run
    assert artifact_digests(second_run[0]) == digests


@pytest.mark.validation
@pytest.mark.slow
def test_the_slurm_profile_runs_the_tiny_workflow_to_the_local_bytes(slurm_run, second_run):
    """Where a SLURM answers (CI starts one), the tiny workflow on one object went through the
    project's SLURM profile (conftest.slurm_run, with small_node_profile's copy): every job was a
    SLURM job (the light stages in one group job; evaluate, merge, stats, split and report on
    their own), and every artifact (the object's stores, the report, the datasets) has the bytes
    of the local run of the same manifest in another directory (second_run's first step)."""
    if slurm_run is None:
        if os.environ.get("GRASPFACTORY_REQUIRE_SLURM"):
            pytest.fail("GRASPFACTORY_REQUIRE_SLURM is set but no SLURM answered sinfo: see .ci/slurm")
        pytest.skip("no SLURM runs here (`.ci/slurm start` starts one on this machine, as root)")
    wd, digests = slurm_run
    # one log per SLURM job, under a folder per rule (and its wildcards) or group
    ran = {("per_object" if d.name.startswith("group_per_object_") else d.name.removeprefix("rule_")):
           len(list(d.rglob("*.log"))) for d in (wd / ".snakemake/slurm_logs").iterdir() if d.is_dir()}
    assert ran == {"per_object": 1, "evaluate": 2, "merge": 2, "stats": 2, "split": 1, "report": 1}, ran
    first = second_run[3]
    assert digests == first and any("/dataset/" in k for k in first) and any("/report/" in k for k in first)
