"""Our Panda evaluator on ACRONYM's grasps, with ACRONYM's object settings, against ACRONYM's
FleX labels (grasps/qualities/flex/object_in_gripper).

This is `graspfactory evaluate-grasps` on each file of ../shared/validation/acronym/grasps: the
mesh scale, density and friction come from the file, every grasp starts fully open as in ACRONYM.
Reports agreement, balanced accuracy (mean of the recall on ACRONYM's successes and on its
failures) and the confusion matrix. Targets: agreement >= 0.80, balanced accuracy >= 0.75.

    python bench/bench_acronym_evaluate.py [--limit 2000] [--threads 2] [--config FILE]

Prints a table and writes bench/out/acronym_evaluate.json (and the eval stores under bench/out/).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import h5py

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import OUT, table, write_json  # noqa: E402

from graspfactory.physics.external import evaluate_external  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
ACRONYM = REPO.parent / "shared" / "validation" / "acronym"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--limit", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--config", default=None, help="config file (default: the repository's config.yaml)")
    ap.add_argument("--name", default="acronym_evaluate", help="name of the JSON written under bench/out/")
    args = ap.parse_args()
    rows = []
    for h5 in sorted((ACRONYM / "grasps").glob("*.h5")):
        with h5py.File(h5, "r") as f:
            mesh = ACRONYM / f["object/file"][()].decode()
        ns = argparse.Namespace(grasps=str(h5), mesh=str(mesh), gripper=str(REPO / "data/grippers/franka_panda"),
                                out=str(OUT / f"acronym_{h5.stem.split('_')[0]}_eval.zarr"), units=None,
                                config=args.config, mass=None, density=None, friction=None, limit=args.limit,
                                threads=args.threads)
        t = time.perf_counter()
        s = evaluate_external(ns)
        dt = time.perf_counter() - t
        ref = s["against_reference"]
        rows.append({"object": h5.stem.split("_")[0], "grasps": s["evaluated"], "ours_success": s["success_rate"],
                     "agreement": ref["agreement"], "balanced_accuracy": ref["balanced_accuracy"],
                     **ref["confusion"], "failures": s["failures"], "seconds": dt, "mass_kg": s["mass_kg"]})
    print(table(rows, ["object", "grasps", "ours_success", "agreement", "balanced_accuracy", "both_success",
                       "both_failure", "ours_success_ref_failure", "ours_failure_ref_success", "seconds"]))
    for r in rows:
        print(r["object"], "our failure reasons:", r["failures"])
    print("json:", write_json(args.name, {"rows": rows, "config": args.config}))


if __name__ == "__main__":
    main()
