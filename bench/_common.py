"""Shared helpers for the benchmarks: timing and peak memory in a forked worker, tables, and the
stamped JSON every bench writes.

Where results go: a full run writes ``bench/results/NAME.json`` (tracked: the docs' figures are
rendered from these files by ``bench/render_docs.py``); ``--smoke`` (tiny inputs, seconds: what the
tests run) writes under ``bench/out/smoke/`` (ignored), and ``--out DIR`` puts the JSON in DIR.
Every JSON carries a ``stamp``: the commit, whether the tracked tree differed from it, the machine,
its cores, the date and the exact command. Scratch files (prepared stores, caches) go to
``bench/out/`` (ignored).
"""

from __future__ import annotations

import argparse
import csv
import datetime as _dt
import json
import multiprocessing as mp
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
OUT = BENCH / "out"
RESULTS = BENCH / "results"


def _rss_kb(field: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return 0


def _child(conn, fn, args, repeat):
    try:
        try:
            with open("/proc/self/clear_refs", "w") as f:  # reset the peak (VmHWM) to now
                f.write("5")
        except OSError:
            pass
        base = _rss_kb("VmRSS")
        times, result = [], None
        for _ in range(repeat):
            t = time.perf_counter()
            result = fn(*args)
            times.append(time.perf_counter() - t)
        conn.send({"times": times, "peak_mb": (_rss_kb("VmHWM") - base) / 1024, "result": result})
    except Exception as e:  # report, do not hang the parent
        conn.send({"error": f"{type(e).__name__}: {e}"})
    finally:
        conn.close()


def measure(fn, *args, repeat: int = 3) -> dict:
    """Run ``fn(*args)`` ``repeat`` times in a forked worker.

    Returns median seconds, all times, the peak resident memory above the worker's start (MB) and
    the last result (must be picklable).
    """
    ctx = mp.get_context("fork")
    a, b = ctx.Pipe(duplex=False)
    p = ctx.Process(target=_child, args=(b, fn, args, repeat))
    p.start()
    out = a.recv()
    p.join()
    if "error" in out:
        raise RuntimeError(out["error"])
    out["median_s"] = statistics.median(out["times"])
    return out


def table(rows: list[dict], cols: list[str]) -> str:
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    widths = [max(len(c), *(len(fmt(r.get(c, ""))) for r in rows)) for c in cols]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, widths)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(fmt(r.get(c, "")).ljust(w) for c, w in zip(cols, widths)) for r in rows]
    return "\n".join(lines)


def add_bench_args(ap: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options every bench has: ``--smoke`` and ``--out``."""
    ap.add_argument("--smoke", action="store_true",
                    help="tiny inputs, seconds: checks that the bench runs (what the tests run); "
                         "writes under bench/out/smoke/, never bench/results/")
    ap.add_argument("--out", default=None, help="folder for the JSON (default: bench/results/, or "
                                                "bench/out/smoke/ with --smoke)")
    return ap


def parse(ap: argparse.ArgumentParser, argv: list[str] | None, script: str) -> argparse.Namespace:
    """Parse ``argv`` (default ``sys.argv[1:]``) with the common options, and remember the command
    for the stamp."""
    add_bench_args(ap)
    argv = list(sys.argv[1:] if argv is None else argv)
    args = ap.parse_args(argv)
    rel = os.path.relpath(Path(script).resolve(), REPO)
    args.command = shlex.join(["python", rel, *argv])
    return args


def _git(*a: str) -> str:
    try:
        return subprocess.run(["git", "-C", str(REPO), *a], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def stamp(command: str, smoke: bool = False) -> dict:
    """What measured a result: commit, dirty (tracked files other than the results in
    bench/results/ differ from it: a bench run after another in the same checkout has rewritten
    those, which measure nothing), machine, cores, UTC date, the command, and whether it was a
    smoke run."""
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        usable = os.cpu_count()
    return {
        "commit": _git("rev-parse", "HEAD") or None,
        "dirty": bool(_git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)bench/results")),
        "machine": {"processor": platform.processor() or platform.machine(), "system": platform.system(),
                    "python": platform.python_version(), "cpus": os.cpu_count()},
        "cores": usable,
        # the machine's load when the result was written (1, 5 and 15 minutes): a time measured
        # beside other work says so here
        "load": [round(x, 2) for x in os.getloadavg()],
        "date": _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(),
        "command": command,
        "smoke": smoke,
    }


def write_json(name: str, payload: dict, args: argparse.Namespace) -> Path:
    """Write ``payload`` with its stamp as NAME.json where ``args`` says (see the module's doc)."""
    smoke = bool(getattr(args, "smoke", False))
    folder = Path(args.out) if getattr(args, "out", None) else (OUT / "smoke" if smoke else RESULTS)
    folder.mkdir(parents=True, exist_ok=True)
    payload = dict(payload, stamp=stamp(getattr(args, "command", shlex.join(sys.argv)), smoke))
    path = folder / f"{name}.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(payload, indent=2, default=float) + "\n")
    os.replace(tmp, path)
    return path


def _num(row: dict, key: str, f: Path, required: bool = True) -> float | None:
    """A field of a benchmark file as a number. Snakemake writes NA where it could not measure;
    that is allowed only for fields that are not ``required``. Anything else stops the bench."""
    v = row.get(key)
    if v == "NA" and not required:
        return None
    try:
        return float(v)
    except (TypeError, ValueError):
        raise SystemExit(f"benchmark file {f}: field {key!r} is {v!r}, not a number") from None


def read_benchmarks(results: Path) -> dict[str, list[dict]]:
    """Each job's benchmark row, per rule: wall seconds, CPU seconds, peak memory (MB; None where
    Snakemake wrote NA), the gripper (for per-gripper rules) and the file."""
    out: dict[str, list[dict]] = {}
    files = sorted((results / "benchmarks").rglob("*.tsv"))
    if not files:
        raise SystemExit(f"no benchmark files under {results / 'benchmarks'}")
    for f in files:
        parts = f.relative_to(results / "benchmarks").parts
        try:
            with open(f) as fh:
                row = next(csv.DictReader(fh, delimiter="\t"))
        except StopIteration:
            raise SystemExit(f"benchmark file {f} cannot be read: it has no data row") from None
        except (OSError, csv.Error) as e:
            raise SystemExit(f"benchmark file {f} cannot be read: {type(e).__name__}: {e}") from None
        out.setdefault(parts[0], []).append({
            "s": _num(row, "s", f), "cpu_time": _num(row, "cpu_time", f, required=False),
            "max_rss": _num(row, "max_rss", f, required=False),
            "gripper": parts[1] if len(parts) == 3 else None, "file": str(Path(*parts))})
    return out


def repo_config(path: Path | None = None) -> dict:
    """A config file (default: the repository's config.yaml) as written, its manifest and
    gripper_dir made absolute (relative to the file's folder), so that it runs from any folder."""
    import yaml

    path = Path(path) if path else REPO / "config.yaml"
    raw = yaml.safe_load(path.read_text()) or {}
    base = path.resolve().parent
    for key in ("manifest", "gripper_dir"):
        if key in raw:
            raw[key] = str((base / raw[key]).resolve())
    return raw


def run_workflow(work: Path, cfg: dict, cores: int) -> float:
    """The workflow (the README's first command) in ``work`` with config ``cfg`` (written there as
    config.yaml; its manifest and gripper_dir absolute), on ``cores``: its wall seconds, also kept
    in ``work/run.json`` with the cores and the machine's load, so that a bench reading the run
    later (bench_throughput ``--from``) has them."""
    import yaml

    work.mkdir(parents=True, exist_ok=True)
    (work / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    cmd = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--cores", str(cores),
           "--configfile", "config.yaml", "--quiet", "all"]
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    (work / "run.json").unlink(missing_ok=True)
    t = time.perf_counter()
    p = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(f"the workflow failed in {work}:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    (work / "run.json").write_text(json.dumps({"wall_s": round(wall, 1), "cores": cores,
                                               "load": [round(x, 2) for x in os.getloadavg()]}) + "\n")
    return wall


def prepare_object(manifest: Path, oid: str, res: Path, cfg: dict, reuse: bool = False,
                   decompose: bool = True) -> dict[str, float]:
    """One object through the pipeline's stage functions, as the workflow's rules call them, into
    the path grammar under ``res`` (``decompose=False`` leaves the convex parts out, for a bench
    that times them itself); stores already there are kept with ``reuse``. Seconds per stage."""
    from graspfactory.grasps.stages import run_cluster, run_collide, run_sample
    from graspfactory.mesh.stages import run_decimate, run_import, run_repair
    from graspfactory.physics.stages import run_decompose

    repo = Path(__file__).resolve().parent.parent
    o, seed = res / "objects" / oid, cfg["seed"]
    times: dict[str, float] = {}

    def step(name, out: Path, fn, *a):
        if reuse and out.exists():
            return
        t = time.perf_counter()
        fn(*a)
        times[name] = times.get(name, 0.0) + time.perf_counter() - t

    step("import", o / "import.zarr", run_import, str(manifest), oid, str(o / "import.zarr"))
    step("repair", o / "repair.zarr", run_repair, str(o / "import.zarr"), oid, str(o / "repair.zarr"), cfg["repair"], seed)
    step("decimate", o / "decimate.zarr", run_decimate, str(o / "repair.zarr"), oid, str(o / "decimate.zarr"),
         cfg["decimate"], seed)
    if decompose:
        step("decompose", o / "convex.zarr", run_decompose, str(o / "repair.zarr"), oid, str(o / "convex.zarr"),
             cfg["decompose"], seed)
    for g in cfg["grippers"]:
        d, gd = res / "grasps" / g / oid, str(repo / cfg["gripper_dir"] / g)
        step("sample", d / "candidates.zarr", run_sample, str(o / "repair.zarr"), str(o / "decimate.zarr"), gd, oid,
             str(d / "candidates.zarr"), cfg["sample"], seed)
        step("collide", d / "collision_free.zarr", run_collide, str(d / "candidates.zarr"), str(o / "repair.zarr"), gd,
             oid, str(d / "collision_free.zarr"), cfg["collide"], seed)
        step("cluster", d / "clusters.zarr", run_cluster, str(d / "collision_free.zarr"), gd, oid,
             str(d / "clusters.zarr"), cfg["cluster"], seed)
    return times


# ------------------------------------------------------------------------------- smoke results
#: The object of the smoke runs: one of the default objects (data/objects/manifest.tsv), small and
#: quick through every stage (the tiny workflow test's object too).
SMOKE_OBJECT = "kingpin_nut"
SMOKE = OUT / "smoke" / "results"
#: What the smoke config changes in the repository's config.yaml, per section (each merged into
#: that section): few candidates, few clusters, a coarse decomposition, 3 evaluated grasps per
#: gripper; everything else (the evaluate stage's physics, robust.trials, the seed) as configured.
SMOKE_OVERRIDES = {
    "sample": {"points": 60},
    "cluster": {"n_clusters": {"franka_panda": 12, "robotiq_2f85": 12}},
    "decompose": {"resolution": 500, "mcts_iterations": 20},
    "evaluate": {"max_grasps": {"franka_panda": 3, "robotiq_2f85": 3}, "record_per_reason": 1},
}
#: Snakemake's benchmark file columns (its ``benchmark:`` TSVs), in its order
_BENCHMARK_COLUMNS = ("s", "h:m:s", "max_rss", "max_vms", "max_uss", "max_pss", "io_in", "io_out", "mean_load",
                      "cpu_time")


def results_object(results: Path, oid: str, params: dict):
    """The :class:`~graspfactory.physics.protocol.ObjectModel` of one object of a results tree, as
    the evaluate rule builds it: its convex parts and its repaired mesh (which an object simulated on
    its exact surface needs)."""
    from graspfactory.physics.stages import object_model

    objects = Path(results) / "objects" / oid
    return object_model(str(objects / "convex.zarr"), str(objects / "repair.zarr"), params)


def smoke_config() -> dict:
    """The repository's config.yaml with ``SMOKE_OVERRIDES`` merged into its sections, validated
    and filled with the schema's defaults like any config (the manifest's path made absolute)."""

    from graspfactory.config import load_config

    return load_config(None, overrides=smoke_overrides(repo_config()))


def smoke_overrides(raw: dict) -> dict:
    """``raw`` (a config as written) with ``SMOKE_OVERRIDES`` merged into its sections."""
    raw = dict(raw)
    for section, small in SMOKE_OVERRIDES.items():
        raw[section] = dict(raw.get(section) or {}, **small)
    return raw


def write_if_changed(path: Path, data: bytes) -> None:
    """``data`` into ``path`` atomically, unless the file already holds it (its time then stays,
    so the smoke cache keyed on it is not rebuilt)."""
    from graspfactory.store import write_atomic

    if not path.exists() or path.read_bytes() != data:
        write_atomic(path, data)


def smoke_box_manifest() -> Path:
    """A manifest of one box, 50 x 30 x 40 mm (one convex part of 8 vertices), written under
    bench/out/smoke/box/: the smallest object the whole pipeline runs on, for a bench whose smoke
    cost grows with the object's convex parts (MJX's compile)."""
    import hashlib

    import trimesh

    folder = OUT / "smoke" / "box"
    folder.mkdir(parents=True, exist_ok=True)
    data = trimesh.creation.box(extents=(50.0, 30.0, 40.0)).export(file_type="stl")
    write_if_changed(folder / "box.stl", data)
    manifest = folder / "manifest.tsv"
    write_if_changed(manifest, ("object_id\tpath\tsha256\tunits\tsource\tlicense\n"
                                 f"box\tbox.stl\t{hashlib.sha256(data).hexdigest()}\tmm\tgraspfactory bench/_common.py"
                                 "\tCC0-1.0\n").encode())
    return manifest


def cache_key(settings: object, inputs: list[Path]) -> str:
    """What a bench's cached stores depend on: ``settings`` (JSON), the package's code and data
    (its modules and schemas, the grippers) and the ``inputs`` (manifests, meshes). A change to any
    of them gives another key."""
    import hashlib

    h = hashlib.sha256(json.dumps(settings, sort_keys=True, default=str).encode())
    code = sorted((REPO / "workflow" / "graspfactory").rglob("*.py")) + sorted(
        (REPO / "workflow" / "graspfactory").rglob("*.yaml")) + sorted(
        p for p in (REPO / "data" / "grippers").rglob("*") if p.is_file())
    for p in code:
        h.update(str(p.relative_to(REPO)).encode() + b"\0" + p.read_bytes())
    for p in inputs:
        h.update(Path(p).name.encode() + b"\0" + Path(p).read_bytes())
    return h.hexdigest()


def _smoke_key(cfg: dict, object_id: str) -> str:
    """What the cached smoke results depend on: their config, the package's code and data (the
    grippers, the object's mesh). A change to any of them rebuilds the cache."""
    return cache_key([object_id, cfg], [Path(cfg["manifest"]), Path(cfg["manifest"]).parent / f"{object_id}.stl"])


def _write_benchmark(path: Path, wall_s: float, cpu_s: float) -> None:
    """One job's benchmark file as Snakemake writes it: wall and CPU seconds measured here, the
    memory and I/O columns NA (what Snakemake writes where it could not measure them: a stage run
    in this process has no peak of its own)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    hms = time.strftime("%H:%M:%S", time.gmtime(wall_s))
    row = {"s": f"{wall_s:.4f}", "h:m:s": hms, "cpu_time": f"{cpu_s:.4f}"}
    path.write_text("\t".join(_BENCHMARK_COLUMNS) + "\n"
                    + "\t".join(row.get(c, "NA") for c in _BENCHMARK_COLUMNS) + "\n")


def _build_smoke(res: Path, cfg: dict, oid: str) -> None:
    from graspfactory.physics.stages import run_evaluate

    manifest, seed = Path(cfg["manifest"]), cfg["seed"]
    bench = res / "benchmarks"
    rule = {"import": "import_object"}  # the stage's rule where the names differ
    for i, g in enumerate(cfg["grippers"]):
        # one gripper at a time (the per-object stores kept after the first), so each per-gripper
        # job's seconds are its own
        c0 = time.process_time()
        walls = prepare_object(manifest, oid, res, dict(cfg, grippers=[g]), reuse=i > 0)
        cpu_total = time.process_time() - c0
        wall_total = sum(walls.values()) or 1.0
        for stage, s in walls.items():
            # CPU seconds per stage: the call's CPU time shared out by wall time (every stage
            # runs in this one thread)
            cpu = cpu_total * s / wall_total
            sub = (rule.get(stage, stage), f"{oid}.tsv") if stage in ("import", "repair", "decimate", "decompose") \
                else (stage, g, f"{oid}.tsv")
            _write_benchmark(bench.joinpath(*sub), s, cpu)
        d, o = res / "grasps" / g / oid, res / "objects" / oid
        t, c = time.perf_counter(), time.process_time()
        run_evaluate(str(d / "clusters.zarr"), str(d / "collision_free.zarr"), str(o / "convex.zarr"),
                     str(o / "repair.zarr"), str(REPO / cfg["gripper_dir"] / g), oid, str(d / "eval.zarr"),
                     str(d / "eval.rrd"), cfg["evaluate"], seed, threads=1)
        _write_benchmark(bench / "evaluate" / g / f"{oid}.tsv", time.perf_counter() - t, time.process_time() - c)
    (res / "config.json").write_text(json.dumps(cfg, indent=2, sort_keys=True, default=str) + "\n")


def smoke_results(object_id: str = SMOKE_OBJECT, manifest: Path | None = None) -> Path:
    """A small finished run's ``results/`` folder for the benches' smoke modes, built once and
    cached in ``bench/out/smoke/results`` (rebuilt when its config, the package's code, the
    grippers or the object change). Another default object than ``SMOKE_OBJECT`` (a bench that
    needs fewer convex parts: MJX's compile on a CPU grows with them) is cached apart, in
    ``bench/out/smoke/results-<object_id>``.

    What it holds, in the pipeline's path grammar (the Snakefile's), for one default object
    (``object_id``) and both grippers of config.yaml, with ``smoke_config()`` (config.yaml made
    small: ``SMOKE_OVERRIDES``):

    - ``objects/<oid>/{import,repair,decimate,convex}.zarr``;
    - ``grasps/<gripper>/<oid>/{candidates,collision_free,clusters,eval}.zarr`` and ``eval.rrd``,
      each made by the stage function its rule calls (evaluate: ``run_evaluate``, one thread, with
      the configured engine and robust trials, on 3 representatives per gripper);
    - ``benchmarks/<rule>/[<gripper>/]<oid>.tsv``: each job's wall and CPU seconds in Snakemake's
      benchmark format (memory and I/O NA: the stages ran in this process);
    - ``config.json``: the config it was made with (JSON, which is YAML: a Snakemake configfile);
    - ``smoke.key``: what it was made from (config, code and data hashed).

    No dataset/ or report/: the dataset rules are not run. Built atomically: into a temporary
    sibling folder, then renamed into place; when two processes build at once, the first rename
    wins and the other uses that one.
    """
    import shutil
    import tempfile

    cfg = smoke_config()
    if manifest is not None:  # an object of another manifest (smoke_box_manifest)
        cfg["manifest"] = str(manifest)
    key = _smoke_key(cfg, object_id)
    final = SMOKE if object_id == SMOKE_OBJECT else SMOKE.with_name(f"results-{object_id}")

    def fresh(p: Path) -> bool:
        try:
            return (p / "smoke.key").read_text() == key
        except OSError:
            return False

    if fresh(final):
        return final
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".results-build-", dir=final.parent))
    try:
        _build_smoke(tmp, cfg, object_id)
        (tmp / "smoke.key").write_text(key)
        for _ in range(3):
            try:
                os.rename(tmp, final)  # atomic; fails if final is there and not empty
                return final
            except OSError:
                if fresh(final):  # another process won with the same inputs: use theirs
                    return final
                # a stale cache: move it aside (atomically), drop it, and try again
                old = Path(tempfile.mkdtemp(prefix=".results-old-", dir=final.parent))
                try:
                    os.rename(final, old / "results")
                except OSError:
                    pass  # another process moved it first
                shutil.rmtree(old, ignore_errors=True)
        raise RuntimeError(f"could not put the smoke results in place at {final}")
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
