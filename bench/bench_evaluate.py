"""evaluate: grasps per second per core for each gripper on the default objects, beside a
high-accuracy reference (half the time step, twice the solver iterations) of the same grasps.

The grasps are each object's evaluated representatives from a finished default run
(results/grasps/<gripper>/<object>/eval.zarr; run ``snakemake --cores all`` first), at most
--per-object of them. Single process: rates are per core.

    python bench/bench_evaluate.py [--per-object 12] [--set KEY=VALUE ...] [--name evaluate]

``--set`` overrides an evaluate setting for the fast run (the reference is derived from it), for
example ``--set position_iterations=10 --set velocity_iterations=1`` to see what fewer
iterations cost in agreement. ``--ref-set`` overrides a setting of the reference after that, so
a cheaper run can be held to a fixed, stronger reference, for example
``--ref-set position_iterations=100 --ref-set velocity_iterations=8``.

Prints a table and writes bench/out/<name>.json. Target: 10 grasps/s per core, 98% agreement.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import table, write_json  # noqa: E402

from graspfactory.config import load_config  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.physics.stages import evaluate_grasps, object_model  # noqa: E402
from graspfactory.store import read_arrays, read_meta  # noqa: E402

REPO = Path(__file__).resolve().parent.parent


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--per-object", type=int, default=12)
    ap.add_argument("--results", default=str(REPO / "results"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override an evaluate setting (VALUE is read as JSON)")
    ap.add_argument("--ref-set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a setting of the reference (after it is derived from the fast run)")
    ap.add_argument("--name", default="evaluate", help="name of the JSON written under bench/out/")
    args = ap.parse_args()

    def parse(pairs):
        out = {}
        for kv in pairs:
            key, _, value = kv.partition("=")
            out[key] = json.loads(value)
        return out

    overrides, ref_overrides = parse(args.set), parse(args.ref_set)
    cfg = load_config(REPO / "config.yaml")
    if overrides:  # validated like any config
        cfg = load_config(REPO / "config.yaml", overrides={"evaluate": dict(cfg["evaluate"], **overrides)})
    fast = cfg["evaluate"]
    ref = dict(fast, dt=fast["dt"] / 2, position_iterations=2 * fast["position_iterations"],
               velocity_iterations=2 * fast["velocity_iterations"])
    if ref_overrides:
        ref = load_config(REPO / "config.yaml", overrides={"evaluate": dict(ref, **ref_overrides)})["evaluate"]
    res = Path(args.results)
    rows = []
    for gname in cfg["grippers"]:
        gripper = load_gripper(REPO / "data/grippers" / gname)
        for store in sorted((res / "grasps" / gname).glob("*/eval.zarr")):
            oid = store.parent.name
            if read_meta(store)["status"] != "ok":
                continue
            a = read_arrays(store, ["object_from_gripper", "width"])
            n = min(args.per_object, len(a["width"]))
            if n == 0:
                continue
            obj = object_model(str(res / "objects" / oid / "convex.zarr"), None, fast)
            P, W = a["object_from_gripper"][:n], a["width"][:n]
            t = time.perf_counter()
            lab_fast = evaluate_grasps(obj, gripper, P, W, fast, workers=1)
            t_fast = time.perf_counter() - t
            t = time.perf_counter()
            lab_ref = evaluate_grasps(obj, gripper, P, W, ref, workers=1)
            t_ref = time.perf_counter() - t
            agree = float(np.mean([x.success == y.success for x, y in zip(lab_fast, lab_ref)]))
            rows.append({"gripper": gname, "object": oid, "grasps": n, "hulls": len(obj.hulls),
                         "per_s": n / t_fast, "reference_per_s": n / t_ref, "agreement": agree,
                         "success_rate": float(np.mean([x.success for x in lab_fast]))})
            print(f"  {gname} {oid}: {n / t_fast:.1f}/s, reference {n / t_ref:.1f}/s, agree {agree:.2f}", file=sys.stderr)
    print(table(rows, ["gripper", "object", "grasps", "hulls", "per_s", "reference_per_s", "agreement", "success_rate"]))
    summary = []
    for gname in cfg["grippers"]:
        sel = [r for r in rows if r["gripper"] == gname]
        if sel:
            tot = sum(r["grasps"] for r in sel)
            summary.append({"gripper": gname, "grasps": tot,
                            "per_s": tot / sum(r["grasps"] / r["per_s"] for r in sel),
                            "reference_per_s": tot / sum(r["grasps"] / r["reference_per_s"] for r in sel),
                            "agreement": sum(r["agreement"] * r["grasps"] for r in sel) / tot})
    print()
    print(table(summary, ["gripper", "grasps", "per_s", "reference_per_s", "agreement"]))
    print("json:", write_json(args.name, {"rows": rows, "summary": summary, "fast": fast, "reference": ref}))


if __name__ == "__main__":
    main()
