"""Throughput per stage and end to end on the default objects, and the projection to the paper's scale.

Runs the whole workflow (README's first command, without the install) in a fresh working folder,
bench/out/throughput/, with ``--cores N``, then reads Snakemake's per-job benchmark files
(results/benchmarks/<rule>/...tsv: wall seconds, CPU seconds, peak memory) and the evaluation
stores (how many grasps each job simulated). ``--from DIR`` reads an existing run instead.
``--paper-job OBJECT`` then also runs that object's evaluate job at the paper's counts (2,000 Panda,
5,000 2F-85 grasps), as Snakemake runs it (the CLI, ``--threads`` = cores), so the per-job
start-up, loading and recordings are spread over as many grasps as at the paper's scale.

Figures:
- per stage: jobs, wall seconds per job, core-seconds per job (wall x threads) and CPU seconds,
  peak memory; objects per hour per core for that stage;
- end to end: the run's wall time and objects per hour per core (cores x wall);
- evaluation: grasps simulated per second per core (labels plus the recordings' re-simulations);
- projection: core-hours for the paper's 33,710 objects at 2,000 (Panda) + 5,000 (2F-85)
  evaluated grasps each, from these figures (and from the paper-count job's rate, if run).

    python bench/bench_throughput.py [--cores 2] [--from run_dir] [--paper-job hanger] [--name throughput]

Prints tables and writes bench/out/<name>.json.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import OUT, table, write_json  # noqa: E402

from graspfactory.config import load_config  # noqa: E402
from graspfactory.store import read_meta  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
PAPER_OBJECTS = 33710
PAPER_GRASPS = {"franka_panda": 2000, "robotiq_2f85": 5000}
THREADS = {"evaluate": 2, "merge": 2}  # the rules' threads: (as in workflow/rules)
PER_OBJECT = ("import_object", "repair", "decimate", "decompose")  # one job per object
PER_GRIPPER = ("sample", "collide", "cluster", "evaluate")  # one job per object and gripper
ONCE = ("split", "merge", "stats", "report")


def run_workflow(workdir: Path, cores: int) -> float:
    if workdir.exists():
        shutil.rmtree(workdir)
    workdir.mkdir(parents=True)
    cfg = {"manifest": str(REPO / "data/objects/manifest.tsv"), "gripper_dir": str(REPO / "data/grippers")}
    (workdir / "config.yaml").write_text("\n".join(f"{k}: {v}" for k, v in cfg.items()) + "\n")
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--cores", str(cores),
                        "--directory", str(workdir)], cwd=workdir, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(f"workflow failed:\n{p.stderr[-3000:]}")
    return wall


def paper_job(workdir: Path, object_id: str, cores: int) -> list[dict]:
    """One object's evaluate job per gripper at the paper's counts, through the CLI as the workflow
    runs it; wall seconds and grasps per second per core (wall x cores)."""
    cfg = load_config()
    res = workdir / "results"
    exe = Path(sys.executable).parent / "graspfactory"
    out = workdir / "paper_job"
    rows = []
    for g, n in PAPER_GRASPS.items():
        params = dict(cfg["evaluate"], max_grasps={g: n})
        d = out / g / object_id
        if d.exists():
            shutil.rmtree(d)
        d.mkdir(parents=True)
        cmd = [str(exe), "evaluate", "--clusters", str(res / "grasps" / g / object_id / "clusters.zarr"),
               "--grasps", str(res / "grasps" / g / object_id / "collision_free.zarr"),
               "--convex", str(res / "objects" / object_id / "convex.zarr"),
               "--mesh", str(res / "objects" / object_id / "repair.zarr"),
               "--gripper", str(REPO / "data/grippers" / g / "gripper.yaml"), "--object", object_id,
               "--out", str(d / "eval.zarr"), "--recording", str(d / "eval.rrd"), "--threads", str(cores),
               "--params", json.dumps(params), "--seed", str(cfg["seed"])]
        print(f"paper-count job: {g} {object_id}, {n} grasps, --threads {cores} ...", flush=True)
        t = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t
        if p.returncode != 0:
            raise SystemExit(f"paper-count job failed:\n{p.stderr[-3000:]}")
        m = read_meta(d / "eval.zarr")
        k = m["record"]["evaluated"]
        rows.append({"gripper": g, "object": object_id, "grasps": k, "wall_s": wall,
                     "grasps_per_s_per_core": k / (wall * cores)})
    return rows


def read_benchmarks(results: Path) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for f in sorted((results / "benchmarks").rglob("*.tsv")):
        rule = f.relative_to(results / "benchmarks").parts[0]
        with open(f) as fh:
            row = next(csv.DictReader(fh, delimiter="\t"))
        row["file"] = str(f.relative_to(results / "benchmarks"))
        out.setdefault(rule, []).append(row)
    return out


def _f(x: str) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return 0.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cores", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--from", dest="source", help="an existing run's working folder (holding results/)")
    ap.add_argument("--paper-job", metavar="OBJECT", help="also time OBJECT's evaluate jobs at the paper's counts")
    ap.add_argument("--name", default="throughput", help="name of the JSON written under bench/out/")
    args = ap.parse_args()
    if args.source:
        workdir, wall = Path(args.source), None
    else:
        workdir = OUT / "throughput"
        print(f"running the default workflow in {workdir} with --cores {args.cores} ...", flush=True)
        wall = run_workflow(workdir, args.cores)
    results = workdir / "results"
    bench = read_benchmarks(results)
    cfg = load_config()
    n_objects = len(list((results / "objects").iterdir()))
    grippers = sorted(p.name for p in (results / "grasps").iterdir())

    evaluated = 0
    for g in grippers:
        for d in sorted((results / "grasps" / g).iterdir()):
            m = read_meta(d / "eval.zarr")
            if m["status"] == "ok":
                evaluated += m["record"]["evaluated"]

    rows = []
    per_object_core_s = 0.0
    for rule in PER_OBJECT + PER_GRIPPER + ONCE:
        jobs = bench.get(rule, [])
        if not jobs:
            continue
        threads = THREADS.get(rule, 1)
        wall_s = sum(_f(j["s"]) for j in jobs)
        core_s = wall_s * threads
        cpu_s = sum(_f(j["cpu_time"]) for j in jobs)
        per_obj = core_s / n_objects
        if rule not in ONCE:
            per_object_core_s += per_obj
        rows.append({"stage": rule, "jobs": len(jobs), "wall_s_per_job": wall_s / len(jobs),
                     "core_s_per_object": per_obj, "cpu_s_per_object": cpu_s / n_objects,
                     "objects_per_hour_per_core": 3600 / per_obj if per_obj else None,
                     "max_rss_mb": max(_f(j["max_rss"]) for j in jobs)})
    ev_core_s = sum(_f(j["s"]) for j in bench.get("evaluate", [])) * THREADS["evaluate"]
    grasps_per_s_core = evaluated / ev_core_s if ev_core_s else None
    print(table(rows, ["stage", "jobs", "wall_s_per_job", "core_s_per_object", "cpu_s_per_object",
                       "objects_per_hour_per_core", "max_rss_mb"]))

    non_eval_core_s = per_object_core_s - ev_core_s / n_objects
    summary = {
        "objects": n_objects, "grippers": grippers, "cores": args.cores, "wall_s": wall,
        "end_to_end_objects_per_hour_per_core": (n_objects / (wall * args.cores / 3600)) if wall else None,
        "stage_core_s_per_object": per_object_core_s,
        "evaluated_grasps": evaluated, "grasps_evaluated_per_s_per_core": grasps_per_s_core,
        "evaluate_core_s": ev_core_s,
        "note": "evaluate core-seconds include loading, the labels and the re-simulated recordings "
                f"({cfg['evaluate']['record_per_reason']} per outcome); decompose is a stage of its own",
    }
    grasps_paper = PAPER_OBJECTS * sum(PAPER_GRASPS.values())
    if grasps_per_s_core:
        eval_core_h = grasps_paper / grasps_per_s_core / 3600
        other_core_h = PAPER_OBJECTS * non_eval_core_s / 3600
        summary["projection"] = {
            "objects": PAPER_OBJECTS, "evaluated_grasps": grasps_paper,
            "evaluate_core_hours": eval_core_h, "other_stages_core_hours": other_core_h,
            "total_core_hours": eval_core_h + other_core_h,
            "days_on_1000_cores": (eval_core_h + other_core_h) / 1000 / 24,
            "cores_for_65_grasps_per_s": 65 / grasps_per_s_core,
        }
    if args.paper_job:
        jobs = paper_job(workdir, args.paper_job, args.cores)
        print(table(jobs, ["gripper", "object", "grasps", "wall_s", "grasps_per_s_per_core"]))
        rate = sum(j["grasps"] for j in jobs) / sum(j["grasps"] / j["grasps_per_s_per_core"] for j in jobs)
        eval_core_h = grasps_paper / rate / 3600
        other_core_h = PAPER_OBJECTS * non_eval_core_s / 3600
        summary["paper_job"] = jobs
        summary["projection_paper_job"] = {
            "grasps_per_s_per_core": rate, "evaluate_core_hours": eval_core_h,
            "total_core_hours": eval_core_h + other_core_h,
            "days_on_1000_cores": (eval_core_h + other_core_h) / 1000 / 24,
            "grasps_per_s_on_8_cores": 8 * rate, "cores_for_65_grasps_per_s": 65 / rate,
        }
    srows = [{"figure": k, "value": v} for k, v in summary.items() if not isinstance(v, (dict, list, str))]
    for key in ("projection", "projection_paper_job"):
        srows += [{"figure": f"{key}.{k}", "value": v} for k, v in summary.get(key, {}).items()]
    print(table(srows, ["figure", "value"]))
    print("json:", write_json(args.name, {"stages": rows, **summary}))


if __name__ == "__main__":
    main()
