"""The README's first command, measured: the whole workflow on the default objects (or a config
given), its wall time on the cores given, and the run's own figures per gripper, from the stats
stage's summary and per-object table.

    python bench/perf/bench_default_run.py [--config config.yaml] [--cores N] [--work DIR] [--reuse]

The run happens in its own working directory (default bench/out/default_run/): the config is
copied there with its manifest and gripper folder made absolute, so a user's results/ is never
touched. ``--reuse`` summarises a finished run in that directory without running it again (the
JSON says so, and its wall time is then null). ``--smoke`` runs the same workflow on one default
object, for one gripper, with tiny sampling and a few evaluated grasps.

JSON (bench/results/default_run.json): ``grippers`` (per gripper: objects, candidates,
collision_free, evaluated, successes, success_rate (robust), nominal_success_rate, mean_p,
p_counts (evaluated grasps per value of p), failures (per reason, of the evaluated grasps),
negatives, split), ``rows`` (per object and gripper: evaluated, successes, success_rate,
nominal_success_rate, mean_p), ``wall_s``, ``cores``, ``rule_seconds`` (the rules' benchmark
seconds summed per rule), ``objects``, and where the config's ``benchmark`` section names
baselines (``config.benchmark.yaml``), ``benchmark``: per gripper and baseline the overall figures
of its ``benchmark.json`` (success rate with its Wilson interval and per seed, collision rate,
coverage, EMD).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import sys
from datetime import datetime
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import (OUT, REPO, parse, read_benchmarks, repo_config, run_workflow, smoke_overrides,  # noqa: E402
                     table, write_json)

SMOKE_OBJECT = "kingpin_nut"


def _config(path: Path, smoke: bool) -> dict:
    """The config to run: the file's, runnable from the working directory; with ``smoke``, the
    benches' smoke settings (``_common.SMOKE_OVERRIDES``) for its first gripper only."""
    cfg = repo_config(path)
    if smoke:
        cfg = smoke_overrides(cfg)
        cfg["grippers"] = cfg["grippers"][:1]
    return cfg


def _smoke_manifest(work: Path, manifest: Path) -> Path:
    rows = list(csv.DictReader(manifest.open(), delimiter="\t"))
    keep = [r for r in rows if r["object_id"] == SMOKE_OBJECT]
    for r in keep:
        r["path"] = str((manifest.parent / r["path"]).resolve())
    out = work / "objects.tsv"
    with out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), delimiter="\t", lineterminator="\n")
        w.writeheader()
        w.writerows(keep)
    return out


def _float(v: str):
    try:
        return float(v)
    except ValueError:
        return None


def summarise(work: Path, grippers: list[str]) -> dict:
    """The run's figures from its stats stage (results/dataset/stats/<gripper>/)."""
    out, rows = {}, []
    for g in grippers:
        stats = work / "results" / "dataset" / "stats" / g
        s = json.loads((stats / "summary.json").read_text())
        failures = {k: v for k, v in s["failures"].items() if k != "not_evaluated"}
        out[g] = {"objects": s["objects"], "rejected": s["rejected"], "candidates": s["candidates"],
                  "collision_free": s["collision_free"], "negatives": s["negatives"],
                  "evaluated": s["evaluated"], "successes": s["successes"],
                  "success_rate": s["success_rate"], "nominal_success_rate": s["nominal_success_rate"],
                  "mean_p": s["success_probability"]["mean"], "p_counts": s["success_probability_counts"],
                  "failures": failures, "split": s["split"],
                  # the hands' approach: the trials that stopped short of their pose, and the
                  # collision-free candidates collide dropped as unreachable along their approach
                  "approach": s.get("approach"), "trial_stops": trial_stops(work, g),
                  "dropped_on_approach": _dropped_on_approach(work, g)}
        for r in csv.DictReader((stats / "objects.tsv").open(), delimiter="\t"):
            if r["status"] != "ok":
                continue
            rows.append({"object": r["object_id"], "gripper": g, "split": r["split"],
                         "evaluated": int(r["evaluated"]), "successes": int(r["successes"]),
                         "success_rate": _float(r["success_rate"]),
                         "nominal_success_rate": _float(r["nominal_success_rate"]),
                         "mean_p": _float(r["mean_success_probability"])})
    return {"grippers": out, "rows": rows}


#: the histogram's bin edges (mm) for the trials' stop distances (the last bin open above)
STOP_BINS_MM = (0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0)


def trial_stops(work: Path, gripper: str) -> dict | None:
    """How far short of their pose the evaluated trials' hands stopped on their way in (each
    object's ``eval.zarr``, ``trial_approach_stop``): how many of how many trials stopped, their
    quantiles (mm) and a histogram over ``STOP_BINS_MM``; None where a store predates the approach."""
    from graspfactory.store import read_arrays, read_meta

    stops = []
    for store in sorted((work / "results" / "grasps" / gripper).glob("*/eval.zarr")):
        if read_meta(store)["status"] != "ok":
            continue
        if not (store / "trial_approach_stop").exists():
            return None
        stops.append(read_arrays(store, ["trial_approach_stop"])["trial_approach_stop"].reshape(-1))
    x = 1e3 * np.concatenate(stops).astype(np.float64) if stops else np.zeros(0)
    hit = x[x > 0]
    labels = [f"{a:g}-{b:g} mm" for a, b in zip(STOP_BINS_MM, STOP_BINS_MM[1:])] + [f"over {STOP_BINS_MM[-1]:g} mm"]
    counts = np.histogram(hit, bins=[*STOP_BINS_MM, np.inf])[0]
    median, p90, top = (float(v) for v in np.quantile(hit, [0.5, 0.9, 1.0])) if len(hit) else (None, None, None)
    return {"trials": int(len(x)), "stopped": int(len(hit)), "stopped_rate": float(len(hit) / len(x)) if len(x) else None,
            "median_mm": median, "p90_mm": p90, "max_mm": top,
            "histogram_mm": {k: int(c) for k, c in zip(labels, counts)}}


def _dropped_on_approach(work: Path, gripper: str) -> int | None:
    """The collide stage's ``dropped_on_approach``, summed over the gripper's objects (None where a
    store predates the approach check)."""
    from graspfactory.store import read_meta

    total = 0
    for store in sorted((work / "results" / "grasps" / gripper).glob("*/collision_free.zarr")):
        meta = read_meta(store)
        if meta["status"] != "ok":
            continue
        rec = meta.get("record") or {}
        if "dropped_on_approach" not in rec:
            return None
        total += int(rec["dropped_on_approach"])
    return total


#: what the JSON keeps of each baseline's benchmark.json (its ``overall``)
BENCHMARK_KEYS = ("objects", "failed", "grasps", "successes", "success_rate", "wilson95", "success_rate_by_seed",
                  "collision_rate", "coverage", "emd")


def benchmark_summary(work: Path, grippers: list[str], baselines: list[str]) -> list[dict]:
    """The benchmark's overall figures per gripper and baseline, where the config ran it
    (results/benchmark/<gripper>/<baseline>/benchmark.json): one row each."""
    rows = []
    for g in grippers:
        for b in baselines:
            r = json.loads((work / "results" / "benchmark" / g / b / "benchmark.json").read_text())
            o = r["overall"]
            lo, hi = o["wilson95"] if o.get("wilson95") else (None, None)
            rows.append({"gripper": g, "baseline": b, "split": r["split"], "grasps_per_seed": r["grasps"],
                         "seeds": r["seeds"], **{k: o[k] for k in BENCHMARK_KEYS},
                         # flat copies for the docs' tables: the pooled rate the interval is of (the
                         # mean over parts differs where parts scored different counts), its ends,
                         # each seed's rate, and the test parts scored of those asked
                         "pooled_success_rate": o["successes"] / o["grasps"] if o["grasps"] else None,
                         "wilson95_low": lo, "wilson95_high": hi, "asked": o["objects"] + o["failed"],
                         **{f"success_rate_seed{k}": v for k, v in (o.get("success_rate_by_seed") or {}).items()}})
    return rows


def training_summary(work: Path, grippers: list[str], baselines: list[str]) -> list[dict]:
    """The learned baseline's training runs, where the config trained it
    (results/benchmark/<gripper>/model/train.json): one row per gripper and seed."""
    if "learned" not in baselines:
        return []
    rows = []
    for g in grippers:
        rec = json.loads((work / "results" / "benchmark" / g / "model" / "train.json").read_text())
        for r in rec["runs"]:
            rows.append({"gripper": g, "seed": r["seed"], "steps": r["steps"], "seconds": r["seconds"],
                         "final_loss": r["final_loss"], "checkpoint_bytes": r["checkpoint_bytes"],
                         "train_objects": r["train_objects"], "threads": rec["threads"]})
    return rows


#: a Snakemake log's job lines start with their time, e.g. ``[Thu Dec 24 15:45:10 2026]``
_LOG_TIME = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$", re.M)


def log_wall_s(work: Path) -> float | None:
    """A run made outside this bench (``--reuse``): the wall time of its Snakemake invocations,
    each log's first to last job time (.snakemake/log/), summed; None without logs."""
    total, any_log = 0.0, False
    for log in sorted((work / ".snakemake" / "log").glob("*.snakemake.log")):
        times = [datetime.strptime(t, "%a %b %d %H:%M:%S %Y") for t in _LOG_TIME.findall(log.read_text())]
        if len(times) >= 2:
            total += (times[-1] - times[0]).total_seconds()
            any_log = True
    return total if any_log else None


def rule_seconds(work: Path) -> dict[str, float]:
    """Snakemake's benchmark seconds (wall, per job) summed per rule."""
    jobs = read_benchmarks(work / "results")
    return {rule: round(sum(j["s"] for j in rows), 3) for rule, rows in sorted(jobs.items())}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default=str(REPO / "config.yaml"))
    ap.add_argument("--cores", type=int, default=os.cpu_count())
    ap.add_argument("--work", default=None, help="working directory (default bench/out/default_run, "
                                                  "or bench/out/smoke/default_run with --smoke)")
    ap.add_argument("--reuse", action="store_true", help="summarise a finished run there, do not run")
    ap.add_argument("--name", default="default_run")
    args = parse(ap, argv, __file__)
    work = Path(args.work) if args.work else OUT / ("smoke/default_run" if args.smoke else "default_run")
    work.mkdir(parents=True, exist_ok=True)
    cfg = _config(Path(args.config), args.smoke)
    if args.smoke:
        cfg["manifest"] = str(_smoke_manifest(work, Path(cfg["manifest"])))
    wall = None
    if not args.reuse:
        wall = run_workflow(work, cfg, args.cores)
    summary = summarise(work, cfg["grippers"])
    baselines = list((cfg.get("benchmark") or {}).get("baselines") or [])
    payload = {"config": os.path.relpath(Path(args.config).resolve(), REPO), "objects": len(
        {r["object"] for r in summary["rows"]}), "cores": args.cores, "reused": args.reuse,
        "wall_s": None if wall is None else round(wall, 1), "rule_seconds": rule_seconds(work), **summary,
        "benchmark": benchmark_summary(work, cfg["grippers"], baselines),
        "training": training_summary(work, cfg["grippers"], baselines),
        "log_wall_s": log_wall_s(work) if args.reuse else None}
    cols = ["objects", "evaluated", "successes", "success_rate", "nominal_success_rate", "mean_p"]
    print(table([dict(v, gripper=g) for g, v in summary["grippers"].items()], ["gripper", *cols]))
    for g, v in summary["grippers"].items():
        print(f"{g}: p counts {v['p_counts']}; failures {v['failures']}")
    if payload["benchmark"]:
        print(table(payload["benchmark"], ["gripper", "baseline", "objects", "success_rate", "collision_rate", "coverage",
                                           "emd"]))
    if payload["training"]:
        print(table(payload["training"], ["gripper", "seed", "steps", "seconds", "final_loss", "checkpoint_bytes"]))
    print(f"wall {payload['wall_s']} s on {args.cores} cores"
          + (f" (its Snakemake logs span {payload['log_wall_s']:.0f} s)" if payload["log_wall_s"] is not None else ""))
    print("json:", write_json(args.name, payload, args))


if __name__ == "__main__":
    main()
