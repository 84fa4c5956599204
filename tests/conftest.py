"""Shared fixtures and helpers: paths to the repository, its data and the external validation data;
the analytic physics cases (a box and a grasp across its faces), a hand's collision boxes as corners,
and how the tests run Snakemake. Test modules import the helpers from here (``from conftest import
box_model``), never from one another."""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

#: One thread per process for the libraries' own thread pools (OpenMP, OpenBLAS, XLA's Eigen), in
#: this process and, through the environment, in the xdist workers and every Snakemake job the
#: tests start: the suite runs two workers and background workflows on 2 cores, and a pool that
#: spins for cores another process holds slowed some tests tenfold (measured in a CI run: the open
#: sheet's repair 92 s, 7 s alone; MJX's two batches 403 s, about 150 alone). Set before numpy is
#: imported; a value the caller set is kept.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false")

import numpy as np  # noqa: E402
import pytest
import trimesh
import yaml

REPO = Path(__file__).resolve().parent.parent
VALIDATION = Path(os.environ.get("GRASPFACTORY_VALIDATION", REPO.parent / "shared" / "validation"))
GRIPPERS = REPO / "data" / "grippers"


_running: dict = {}


#: Files in the order the two workers should take them (pytest-xdist's ``--dist loadfile``, with
#: ``--no-loadscope-reorder`` so that this order holds: xdist would otherwise put the files with the
#: most tests first). Each worker starts with one file and keeps a second in hand: the workflow
#: tests (the longest file) go to one worker, the MJX compiles (the second longest) to the other, and
#: the short third file is the one the first worker holds behind its long one. Every other file
#: follows in collection order, taken by whichever worker is free.
FIRST = ("tests/workflow/test_workflow.py", "tests/unit/test_mjx.py", "tests/unit/test_seeds.py")


def pytest_collection_modifyitems(config, items):
    """The files in ``FIRST``'s order, then the rest as collected. Stable, so every worker collects
    the same order."""
    rank = {f: i for i, f in enumerate(FIRST)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::", 1)[0], len(FIRST)))


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    _running["item"] = item  # before its fixtures: a session fixture's data are asked for by this test


def require_validation(*parts: str) -> Path:
    """A path in ../shared/validation; missing data fails in CI and skips elsewhere. The test that
    asks (or whose fixture asks) must be marked ``validation``, so that ``-m "not validation"``
    leaves out every test that reads the external data."""
    item = _running.get("item")
    if item is not None and item.get_closest_marker("validation") is None:
        pytest.fail(f"{item.nodeid} reads validation data ({'/'.join(parts)}) but is not marked validation")
    p = VALIDATION.joinpath(*parts)
    if not p.exists():
        if os.environ.get("CI"):
            pytest.fail(f"validation data missing: {p}")
        pytest.skip(f"validation data missing: {p}")
    return p


@pytest.fixture(scope="session")
def panda():
    from graspfactory.grippers import load_gripper

    return load_gripper(GRIPPERS / "franka_panda")


@pytest.fixture(scope="session")
def robotiq():
    from graspfactory.grippers import load_gripper

    return load_gripper(GRIPPERS / "robotiq_2f85")


@pytest.fixture(scope="session")
def config():
    from graspfactory.config import load_config

    return load_config()


def annulus(r_in: float, r_out: float, height: float, sections: int = 64) -> trimesh.Trimesh:
    return trimesh.creation.annulus(r_min=r_in, r_max=r_out, height=height, sections=sections)


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


# ------------------------------------------------------------------------------- physics helpers
def box_model(extents=(0.05, 0.03, 0.04), mass=0.2):
    """A box (m) as the engines' object model: one convex part, centred at the origin."""
    from graspfactory.physics.protocol import ObjectModel

    b = trimesh.creation.box(extents)
    return ObjectModel([b.vertices], mass, b.volume, np.zeros(3), b.vertices, b.faces)


def face_grasp(gripper, width, yaw=0.0, offset=(0.0, 0.0, 0.0)):
    """Fingers closing along object x (rotated by yaw about z), approaching along object +z,
    TCP at the object centre + offset."""
    T = np.eye(4)
    T[:3, :3] = trimesh.transformations.rotation_matrix(yaw, [0, 0, 1])[:3, :3]
    T[:3, 3] = np.asarray(offset) - float(gripper.tcp_z(width)) * T[:3, 2]
    return T


def box_corners(center, size, rotation) -> np.ndarray:
    """A box's 8 corners, in a fixed order whatever its axes' order and signs."""
    signs = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], dtype=np.float64)
    p = np.asarray(center) + (signs * np.asarray(size) / 2) @ np.asarray(rotation).T
    return p[np.lexsort(np.round(p, 6).T[::-1])]


def collide_corners(gripper, width) -> np.ndarray:
    """Every collision box of ``collide`` at an opening (no clearance), as corners, sorted; the
    cranks as the hand starts (not their ``_closed`` copies at the grasp width)."""
    c, s, R = gripper.collision_box_arrays(np.array([width]))
    names = gripper.part_names()
    boxes = [box_corners(c[0, j], s[0, j], R[0, j]) for j in range(c.shape[1])
             if np.all(s[0, j] > 0) and not names[j].endswith("_closed")]
    return np.stack(sorted(boxes, key=lambda b: tuple(np.round(b.mean(axis=0), 6))))


# ------------------------------------------------------------------------------------ recordings
def read_recording(path) -> dict:
    """What a recording (.rrd) holds, read back with rerun: ``entities`` (paths, the properties
    left out), ``static`` (those logged static), ``timelines``, ``frames`` ({entity: {grasp:
    [sim_time in s, ...]}}, one per row logged on the timelines), ``labels`` ({grasp: {key: value
    as text}}, parsed from the ``label`` text log) and ``properties`` ({name: value as text})."""
    import rerun.chunk as rc

    out = {"entities": set(), "static": set(), "timelines": set(), "frames": {}, "labels": {}, "properties": {}}
    for ch in rc.RrdReader(str(path)).stream().to_chunks():
        e, rows = ch.entity_path, ch.to_record_batch().to_pydict()
        if e.startswith("/__properties"):
            for k, v in rows.items():
                if k != "rerun.controls.RowId":  # a component column: one row, one value
                    val = v[0][0] if isinstance(v[0], list) and len(v[0]) == 1 else v[0]
                    out["properties"][k.split(":", 1)[-1]] = str(val)
            continue
        out["entities"].add(e)
        if ch.is_static:
            out["static"].add(e)
            continue
        out["timelines"] |= set(ch.timeline_names)
        frames = out["frames"].setdefault(e, {})
        for g, t in zip(rows["grasp"], rows["sim_time"]):
            frames.setdefault(int(g), []).append(t.total_seconds())
        if e == "/label":
            for g, text in zip(rows["grasp"], rows["TextLog:text"]):
                out["labels"][int(g)] = dict(kv.split("=", 1) for kv in text[0].split(", "))
    return out


def check_grasp_recording(path, grasp: int, success: bool, failure: str | None = None,
                          simulated: bool = True) -> dict:
    """One recorded grasp, read back: its label (success, and failure where given) under
    ``grasp``; if ``simulated``, the object's mesh (static), the object's and every hand link's
    poses on the same frames from after the start, and the links' boxes; if not (a trial the
    table blocks), the label alone."""
    rec = read_recording(path)
    label = rec["labels"].get(int(grasp))
    assert label is not None and label["success"] == str(bool(success)), (path, rec["labels"])
    assert failure is None or label["failure"] == failure, (path, label)
    frames = rec["frames"]
    if not simulated:
        assert int(grasp) not in frames.get("/world/object", {}), path
        return rec
    links = {e.split("/")[3] for e in rec["entities"] if e.startswith("/world/hand/")}
    assert "palm" in links and len(links) >= 3 and "/world/object/mesh" in rec["static"], rec["entities"]
    assert {f"/world/hand/{k}/boxes" for k in links} <= rec["entities"]
    t = frames["/world/object"][int(grasp)]
    assert len(t) > 50 and t == sorted(t) and 0 < t[0] < t[-1], len(t)  # a trajectory, not a pose
    assert all(frames[f"/world/hand/{k}"][int(grasp)] == t for k in links)
    return rec


# ------------------------------------------------------------------------------------- Snakemake
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile")]
#: the venv's bin first, so that the rules' ``graspfactory`` is this checkout's
ENV = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")


def snakemake(args, cwd, check=True, **kw) -> subprocess.CompletedProcess:
    """Snakemake on the repository's Snakefile in ``cwd``; a failure (with ``check``) shows its output."""
    p = subprocess.run(SNAKEMAKE + list(args), cwd=cwd, env=ENV, capture_output=True, text=True, **kw)
    if check and p.returncode != 0:
        raise AssertionError(f"snakemake {args} failed:\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}")
    return p


# ------------------------------------------------------------------------- the tiny workflow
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
    trimesh.convex.convex_hull(np.array(corners) * 1000.0).export(path)
    return path


def tiny_workdir(path: Path, objects: list[str] = TINY, rejected: bool = True) -> Path:
    """A working directory with a manifest of ``objects`` and, with ``rejected``, one more that
    repair rejects (by default 3 objects), and a small config. Reads validation data where
    ``rejected``: the test that calls it is then marked ``validation``."""
    from graspfactory.store import file_sha256

    path.mkdir(parents=True, exist_ok=True)
    rows = ["object_id\tpath\tsha256\tunits\tsource\tlicense"]
    for oid in objects:
        f = write_wedge(path / "wedge.stl") if oid == "wedge" else REPO / "data" / "objects" / f"{oid}.stl"
        rows.append(f"{oid}\t{f}\t{file_sha256(f)}\tmm\tgraspfactory\tCC0-1.0")
    # repair turns it away: its light fixes' hole patches are 10% of its area, over the 5% of
    # repair.max_new_surface_fraction below, and its remesh, at most 4,000 leaves here (a sixth of
    # the default's CPU time: 0.8 CPU-s against 6.0), lies further from the input than the distance
    # bounds allow
    if rejected:
        bad = require_validation("thingi10k-defects", "holes", "42722.stl")
        rows.append(f"holey\t{bad}\t{file_sha256(bad)}\tmm\tThingi10K\tsee THIRD_PARTY_LICENSES.md")
    (path / "objects.tsv").write_text("\n".join(rows) + "\n")
    cfg = {
        "seed": 3,
        "manifest": "objects.tsv",  # relative: the config (kept in the dataset) is the same in every directory
        "gripper_dir": str(REPO / "data" / "grippers"),
        "repair": {"max_new_surface_fraction": 0.05, "max_resolution": 4000},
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
    byte-reproducible (rerun writes its own ids and times) and are compared by existence only;
    audit's recordings (``*.audit-*.rrd``, written on demand beside a store) are no artifact."""
    out = {}
    for sub in ("results/objects", "results/grasps", "results/report", "results/dataset"):
        for p in sorted((workdir / sub).rglob("*")):
            if p.suffix == ".rrd":
                if ".audit-" not in p.name:
                    out[str(p.relative_to(workdir))] = "recording"
            elif p.is_file():
                out[str(p.relative_to(workdir))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def slurm_node() -> dict | None:
    """This machine's SLURM, where one answers: its default partition's name, CPUs and memory (MB)
    per node; None where no SLURM runs (``.ci/slurm start`` starts one, as CI does)."""
    if not shutil.which("sinfo"):
        return None
    p = subprocess.run(["sinfo", "-h", "-o", "%P|%c|%m|%T"], capture_output=True, text=True)
    rows = [line.split("|") for line in p.stdout.split()] if p.returncode == 0 else []
    rows = [r for r in rows if r[0].endswith("*") and r[3] in ("idle", "mixed", "allocated")]
    if not rows:
        return None
    return {"partition": rows[0][0].rstrip("*"), "cpus": int(rows[0][1]), "mem_mb": int(rows[0][2].rstrip("+"))}


def small_node_profile(dst: Path, node: dict) -> Path:
    """A copy of profiles/slurm with the edits docs/cluster.md tells a user to make, and no other:
    no account (this SLURM keeps none), the node's partition with its limits, the status command
    where accounting is off (squeue), the jobs' CPUs capped at the node's, and one object per group
    job. The status checks start after 2 s instead of 40, and every job's SLURM log is kept, so that
    a test sees which jobs SLURM ran."""
    shutil.copytree(REPO / "profiles/slurm", dst)
    prof = yaml.safe_load((dst / "config.yaml").read_text())
    prof["default-resources"].pop("slurm_account")
    prof["slurm-no-account"] = True
    prof["slurm-status-command"] = "squeue"
    prof["slurm-init-seconds-before-status-checks"] = 2
    prof["slurm-keep-successful-logs"] = True
    cpus = node["cpus"]
    prof["set-threads"] = {rule: min(n, cpus) for rule, n in prof["set-threads"].items()}
    for res in prof["set-resources"].values():
        if "cpus_per_task" in res:
            res["cpus_per_task"] = min(res["cpus_per_task"], cpus)
    prof["group-components"] = {"per_object": 1}
    (dst / "config.yaml").write_text(yaml.safe_dump(prof))
    (dst / "partitions.yaml").write_text(yaml.safe_dump({"partitions": {node["partition"]: {
        "max_threads": cpus, "max_cpus_per_task": cpus, "max_mem_mb": node["mem_mb"]}}}))
    return dst


def _start_workflow(wd: Path, args: list[str]) -> tuple[subprocess.Popen, Path]:
    """Snakemake on the repository's Snakefile in ``wd``, in the background, its output in a log
    beside ``wd``."""
    log = wd.parent / f"{wd.name}.snakemake.log"
    with open(log, "w") as out:
        proc = subprocess.Popen(SNAKEMAKE + args, cwd=wd, env=ENV, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    return proc, log


def _stop(proc: subprocess.Popen) -> None:
    """A background Snakemake still running at the session's end (a test failed first): stopped;
    a SLURM run cancels its jobs."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=120)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)


def _finished(wd: Path, proc: subprocess.Popen, log: Path, what: str) -> dict[str, str]:
    """Wait for a background run; its artifact digests, or a failure showing its output."""
    try:
        rc = proc.wait(timeout=1800)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{what} ran over 30 minutes:\n{log.read_text()[-3000:]}")
    if rc != 0:
        logs = sorted((wd / ".snakemake/slurm_logs").rglob("*.log"))
        raise AssertionError(f"{what} failed:\n{log.read_text()[-5000:]}\n" + "".join(f.read_text()[-1500:] for f in logs[-3:]))
    return artifact_digests(wd)


@pytest.fixture(scope="session")
def tiny_run_started(tmp_path_factory):
    """The tiny workflow's ONE full run (:func:`tiny_run`), local on 2 cores, started in the
    background so that a test file can go on with work that does not need it
    (tests/workflow/test_workflow.py builds ``second_run`` meanwhile): (working directory, the
    running Snakemake, its log)."""
    wd = tiny_workdir(tmp_path_factory.mktemp("wf") / "a")
    proc, log = _start_workflow(wd, ["--cores", "2"])
    yield wd, proc, log
    _stop(proc)


@pytest.fixture(scope="session")
def tiny_run(tiny_run_started):
    """The tiny workflow's ONE full run, finished, shared by every test that reads it: (working
    directory, artifact digests). A test that reruns part of it in place must leave the same bytes
    (and says so); one that changes the config works on a copy."""
    wd, proc, log = tiny_run_started
    return wd, _finished(wd, proc, log, "the tiny workflow")


@pytest.fixture(scope="session")
def slurm_run_started(tmp_path_factory):
    """Where a SLURM answers (CI starts one: ``.ci/slurm``), the tiny workflow on one object (the
    kingpin nut) through the project's SLURM profile (:func:`small_node_profile`), started in the
    background: (working directory, the running Snakemake, its log); None where no SLURM runs.

    One object, because SLURM's jobs cost far more than a local run's: each job, and each member
    of a group job, is a Snakemake of its own (measured on 2 cores: the 3-object tiny workflow
    114 CPU-s locally, 325 through SLURM), and every rule of the workflow runs for one object as
    for three. ``test_the_slurm_profile_runs_the_tiny_workflow_to_the_local_bytes`` compares its
    bytes with a local run's of the same manifest (``second_run``'s first step)."""
    node = slurm_node()
    if node is None:
        yield None
        return
    wd = tiny_workdir(tmp_path_factory.mktemp("wfslurm") / "s", ["kingpin_nut"], rejected=False)
    profile = small_node_profile(tmp_path_factory.mktemp("slurm") / "profile", node)
    proc, log = _start_workflow(wd, ["--profile", str(profile)])
    yield wd, proc, log
    _stop(proc)


@pytest.fixture(scope="session")
def slurm_run(slurm_run_started):
    """:func:`slurm_run_started`'s run, finished: (working directory, artifact digests), or None."""
    if slurm_run_started is None:
        return None
    wd, proc, log = slurm_run_started
    return wd, _finished(wd, proc, log, "the tiny workflow through SLURM")


#: What every bench's JSON stamp holds (bench/_common.py's stamp).
STAMP_FIELDS = {"commit", "dirty", "machine", "cores", "date", "command", "smoke"}


def bench_module(relpath: str):
    """The module ``bench/<relpath>``, loaded afresh (the benches are scripts, not a package),
    registered in ``sys.modules`` under ``benchmod_<stem>`` as an imported module is; the caller
    may pop it."""
    import importlib.util

    path = REPO / "bench" / relpath
    name = "benchmod_" + path.stem
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def run_bench(relpath: str, argv: list[str], out: Path) -> dict:
    """Run the bench ``bench/<relpath>`` in this process (its ``main(argv)``, with ``--smoke --out
    OUT`` added), and return the one JSON it wrote there, its stamp checked: every field, the smoke
    flag set, the command the one given. The caller checks the rows."""
    name = "benchmod_" + Path(relpath).stem
    try:
        module = bench_module(relpath)
        before = set(out.glob("*.json")) if out.exists() else set()
        module.main([*argv, "--smoke", "--out", str(out)])
    finally:
        sys.modules.pop(name, None)
    written = sorted(set(out.glob("*.json")) - before)
    assert len(written) == 1, f"{relpath} wrote {[p.name for p in written]} (one JSON expected)"
    import json

    payload = json.loads(written[0].read_text())
    st = payload["stamp"]
    assert STAMP_FIELDS <= set(st), f"{relpath}: stamp lacks {STAMP_FIELDS - set(st)}"
    assert st["smoke"] is True and st["cores"] >= 1 and st["machine"]["cpus"] >= 1
    assert st["command"].startswith(f"python bench/{relpath}") and "--smoke" in st["command"]
    assert st["commit"] is None or len(st["commit"]) == 40
    assert isinstance(st["dirty"], bool) and st["date"].endswith("+00:00")
    return payload
