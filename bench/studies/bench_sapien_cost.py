"""Where a SAPIEN trial's time goes, and SAPIEN's nominal trials per CPU second on a run's stored
grasps (simulation only, one process).

    python bench/studies/bench_sapien_cost.py [--results results] [--per-object 8] [--rounds 1] [--name sapien_cost]

For every object and gripper of ``--results`` (a finished run's results/), its first
``--per-object`` evaluated grasps are simulated again at the nominal settings with
``stages.evaluate_grasps(..., workers=1)``, ``--rounds`` times; reported per gripper: trials per
CPU second (each round, and their median), and over one profiled round (cProfile) the share of the
CPU in PhysX's step, in building the scenes (object and hand), in reading contacts, in the
protocol's code (``physics/protocol.py``) and in the rest (the engine's Python per step). The
labels of every round are checked to be the same.

The bench imports ``graspfactory`` from wherever Python finds it, so the same bench measures
another checkout's engine: ``PYTHONPATH=OTHER/workflow python bench/studies/bench_sapien_cost.py``
(interleave the two in one session on one machine: this machine's speed drifts through the day).
Writes bench/results/NAME.json.

``--smoke`` (seconds, what the tests run): ``_common.smoke_results()`` (one small object, both
grippers) as ``--results``, 1 grasp per object and gripper, one timed round and the profiled one
(``SMOKE``; explicit options still win).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.append(str(REPO / "workflow"))  # last: PYTHONPATH (another checkout's package) comes first
sys.path.insert(0, str(REPO / "bench"))
from _common import parse, results_object, smoke_results, write_json  # noqa: E402

import graspfactory  # noqa: E402
from graspfactory.config import load_config  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.physics.stages import evaluate_grasps  # noqa: E402
from graspfactory.store import read_arrays, read_meta  # noqa: E402

#: cProfile rows (file name part, function name) -> category; the first match wins
CATEGORIES = [("step", ("", "step"), True), ("contacts", ("", "_contacts"), False),
              ("build", ("", "build_hand"), False), ("build", ("", "add_object"), False),
              ("protocol", ("protocol.py", ""), False)]
#: what --smoke changes (explicit options still win); --results defaults to smoke_results()
SMOKE = {"per_object": 1, "rounds": 1}


def jobs(results: Path, per_object: int, params: dict, grippers: list[str]) -> list:
    root = Path(graspfactory.__file__).resolve().parents[2]
    out = []
    for g in grippers:
        gripper = load_gripper(root / "data" / "grippers" / g)
        for d in sorted((results / "grasps" / g).glob("*")):  # a gripper the run left out: none
            store = d / "eval.zarr"
            if not store.exists() or read_meta(store)["status"] != "ok":
                continue
            a = read_arrays(store, ["object_from_gripper", "width"])
            obj = results_object(results, d.name, params)
            out.append((g, d.name, gripper, obj, a["object_from_gripper"][:per_object], a["width"][:per_object]))
    return out


def one_round(js, params) -> tuple[dict, list]:
    cpu, n, labels = {}, {}, []
    for g, _, gripper, obj, P, W in js:
        c = time.process_time()
        o = evaluate_grasps(obj, gripper, P, W, params, workers=1)
        cpu[g] = cpu.get(g, 0.0) + time.process_time() - c
        n[g] = n.get(g, 0) + len(P)
        labels += [(x.success, x.failure) for x in o]
    return {g: n[g] / cpu[g] for g in cpu}, labels


def shares(prof: cProfile.Profile) -> dict[str, float]:
    """Each category's share of the profiled CPU (own time of the functions, so nothing twice)."""
    st = pstats.Stats(prof)
    total = st.total_tt
    got = dict.fromkeys(["step", "contacts", "build", "protocol"], 0.0)
    for (file, _, func), (_, _, tt, ct, _) in st.stats.items():
        for cat, (fpart, fname), builtin in CATEGORIES:
            if builtin and file == "~" and func.endswith(f".{fname}>"):
                got[cat] += tt
                break
            if not builtin and fpart in file and (not fname or func == fname):
                # a function's whole time (with what it calls) for the named ones, own time for a file
                got[cat] += ct if fname else tt
                break
    got["rest"] = max(0.0, total - sum(got.values()))
    return {k: v / total for k, v in got.items()} | {"profiled_cpu_s": total}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", default=None,
                    help="a finished run's results/ (default: results/; with --smoke, _common.smoke_results())")
    ap.add_argument("--per-object", type=int, default=8, help="evaluated grasps per object and gripper")
    ap.add_argument("--rounds", type=int, default=1, help="timed rounds (besides the profiled one)")
    ap.add_argument("--name", default="sapien_cost", help="name of the JSON (bench/results/NAME.json)")
    if "--smoke" in (sys.argv[1:] if argv is None else argv):
        ap.set_defaults(**SMOKE)
    args = parse(ap, argv, __file__)
    if args.results is None:
        args.results = str(smoke_results() if args.smoke else REPO / "results")
    cfg = load_config()
    params = dict(cfg["evaluate"], engine="sapien")
    js = jobs(Path(args.results), args.per_object, params, list(cfg["grippers"]))
    rates, first = [], None
    for _ in range(args.rounds):
        r, labels = one_round(js, params)
        rates.append(r)
        assert first is None or labels == first, "the labels changed from one round to the next"
        first = labels
    prof = cProfile.Profile()
    prof.enable()
    _, labels = one_round(js, params)
    prof.disable()
    assert first is None or labels == first
    sh = shares(prof)
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(graspfactory.__file__).parent,
                                capture_output=True, text=True).stdout.strip()
    except OSError:
        commit = ""
    rows = [{"gripper": g, "trials": sum(len(j[4]) for j in js if j[0] == g),
             "per_cpu_s_rounds": [round(r[g], 3) for r in rates],
             "per_cpu_s_median": round(statistics.median(r[g] for r in rates), 3)} for g in cfg["grippers"]] if rates else []
    print(f"graspfactory from {Path(graspfactory.__file__).parent} ({commit or 'no git'})")
    print(f"{'gripper':<14} {'trials':>6}  trials per CPU second (rounds; median)")
    for r in rows:
        print(f"{r['gripper']:<14} {r['trials']:>6}  {r['per_cpu_s_rounds']}; {r['per_cpu_s_median']}")
    print("profiled round, share of the CPU: " + ", ".join(f"{k} {v:.1%}" for k, v in sh.items() if k != "profiled_cpu_s")
          + f" (of {sh['profiled_cpu_s']:.1f} s)")
    out = {"package": str(Path(graspfactory.__file__).parent), "commit": commit, "results": args.results,
           "per_object": args.per_object, "rows": rows, "profile_shares": sh, "nominal_labels": first or labels}
    print("json:", write_json(args.name, out, args))


if __name__ == "__main__":
    main()
