"""How the labels move with each physical setting, one at a time, on the default objects.

    python bench/validation/bench_sensitivity.py [--results DIR] [--per-object 8] [--threads 2]
                                                 [--grippers G ...] [--trials K] [--name sensitivity]

``--results`` is a finished run's ``results/`` folder (the default config's); its first
``--per-object`` evaluated grasps of every object and gripper are simulated again with one
setting changed at a time, everything else at the config's nominal values:

- friction 0.3 and 0.8 (nominal 0.5);
- mass x 0.5 and x 2 (each object's own, from its material's density);
- grip force x 0.5 and x 1.5 (the gripper's ``closing_force``);
- the torsional patch: ``patch_radius`` and ``min_patch_radius`` 5 mm on the pads and the part
  (PhysX's; nominal 0, none);
- the hand's pose error: the robust label's trials (``evaluate.robust``, 5 per grasp) with the
  pose spread alone at 2 mm / 2 deg (the default) and 4 mm / 4 deg, every other spread 0
  (``--trials``: other than the config's trials per grasp).

Rows: the nominal label's success rate per gripper, or for the pose rows the mean success
probability p and the robust success rate (p >= threshold). Prints a table and writes
bench/results/NAME.json, where each row also lists the grasps that failed (``<gripper>_failed``: the
object, the grasp's row in its eval store, the failure), so that any of them can be replayed.

``--smoke`` (seconds, what the tests run): ``_common.smoke_results()`` (one small object) as
``--results``, its first grasp, the 2F-85 alone (the quicker hand in SAPIEN), 2 trials per grasp
in the pose rows, in this process (``SMOKE``; explicit options still win): every row, 12 trials.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import parse, results_object, smoke_results, table, write_json  # noqa: E402

from graspfactory.config import load_config  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.physics.robust import NOMINAL, Trial, trials_for  # noqa: E402
from graspfactory.physics.stages import evaluate_grasps, evaluate_robust  # noqa: E402
from graspfactory.store import read_arrays, read_meta  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
#: what --smoke changes (explicit options still win); --results defaults to smoke_results()
SMOKE = {"per_object": 1, "threads": 1, "grippers": ["robotiq_2f85"], "trials": 2}


def nominal_rows(nominal_friction: float):
    """(setting, value, the params' changes, the trial that scales friction, mass or grip force):
    the scaling is the robust label's own (``robust.apply``)."""
    yield "nominal", "-", {}, NOMINAL
    for mu in (0.3, 0.8):
        yield "friction", mu, {}, Trial(friction_scale=mu / nominal_friction)
    for s in (0.5, 2.0):
        yield "mass", f"x{s:g}", {}, Trial(mass_scale=s)
    for s in (0.5, 1.5):
        yield "grip force", f"x{s:g}", {}, Trial(force_scale=s)
    yield "patch radius", "5 mm", {"patch_radius": 0.005, "min_patch_radius": 0.005}, NOMINAL


def main(argv: list[str] | None = None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", default=None,
                    help="a finished run's results/ (default: results/; with --smoke, _common.smoke_results())")
    ap.add_argument("--per-object", type=int, default=8)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--grippers", nargs="+", default=None, help="default: the config's")
    ap.add_argument("--trials", type=int, default=None, help="the pose rows' trials per grasp (default: the config's)")
    ap.add_argument("--name", default="sensitivity")
    if "--smoke" in (sys.argv[1:] if argv is None else argv):
        ap.set_defaults(**SMOKE)
    args = parse(ap, argv, __file__)
    res = Path(args.results) if args.results else (smoke_results() if args.smoke else REPO / "results")
    cfg = load_config()
    nominal = cfg["evaluate"]
    names = args.grippers or list(cfg["grippers"])
    grasps = {}  # (gripper, object) -> (object model, poses, widths, grasp indices)
    for g in names:
        for d in sorted((res / "grasps" / g).iterdir()):
            store = d / "eval.zarr"
            if not store.exists() or read_meta(store)["status"] != "ok":
                continue
            a = read_arrays(store, ["object_from_gripper", "width", "grasp_index"])
            k = min(args.per_object, len(a["width"]))
            obj = results_object(res, d.name, nominal)
            grasps[g, d.name] = (obj, a["object_from_gripper"][:k], a["width"][:k], a["grasp_index"][:k])
    grippers = {g: load_gripper(REPO / cfg["gripper_dir"] / g) for g in names}
    rows = []
    for setting, value, change, trial in nominal_rows(nominal["friction"]):
        row = {"setting": setting, "value": value}
        t = time.perf_counter()
        params = dict(nominal, **change)
        for g, gripper in grippers.items():
            ok, failed = [], []
            for (gg, oid), (obj, P, W, _) in grasps.items():
                if gg != g:
                    continue
                out = evaluate_grasps(obj, gripper, P, W, params, args.threads, trials=[trial] * len(P))
                ok += [x.success for x in out]
                failed += [{"object": oid, "row": i, "failure": x.failure} for i, x in enumerate(out) if not x.success]
            row[f"{g}_success_rate"] = float(np.mean(ok))
            row[f"{g}_grasps"] = len(ok)
            row[f"{g}_failed"] = failed
        row["seconds"] = time.perf_counter() - t
        rows.append(row)
        print({k: v for k, v in row.items() if not k.endswith("_failed")}, flush=True)
    pose_trials = args.trials or int(nominal["robust"]["trials"])
    for t_mm, r_deg in ((2.0, 2.0), (4.0, 4.0)):
        row = {"setting": "pose error", "value": f"{t_mm:g} mm / {r_deg:g} deg"}
        t = time.perf_counter()
        robust = {**nominal["robust"], "friction_sigma_rel": 0.0, "mass_sigma_rel": 0.0, "force_sigma_rel": 0.0,
                  "translation_sigma": t_mm / 1000, "rotation_sigma_deg": r_deg,
                  "trials": pose_trials}
        params = dict(nominal, robust=robust)
        for g, gripper in grippers.items():
            p, ok, failed = [], [], []
            for (gg, oid), (obj, P, W, gi) in grasps.items():
                if gg != g:
                    continue
                labels = evaluate_robust(obj, gripper, P, W, params, trials_for(params, cfg["seed"], oid, g, gi),
                                         args.threads)
                p += [lb.probability for lb in labels]
                ok += [lb.success(robust["threshold"]) for lb in labels]
                failed += [{"object": oid, "row": i, "failure": lb.failure(robust["threshold"]), "p": lb.probability}
                           for i, lb in enumerate(labels) if not lb.success(robust["threshold"])]
            row[f"{g}_success_rate"] = float(np.mean(ok))
            row[f"{g}_mean_p"] = float(np.mean(p))
            row[f"{g}_grasps"] = len(ok)
            row[f"{g}_failed"] = failed
        row["seconds"] = time.perf_counter() - t
        rows.append(row)
        print({k: v for k, v in row.items() if not k.endswith("_failed")}, flush=True)
    cols = ["setting", "value"] + [f"{g}_{k}" for g in names for k in ("success_rate", "mean_p")] + ["seconds"]
    print(table(rows, cols))
    print("json:", write_json(args.name, {"results": str(res), "per_object": args.per_object, "rows": rows,
                                          "pose_trials": pose_trials,
                                          "nominal": {k: v for k, v in nominal.items() if k != "protocols"}}, args))


if __name__ == "__main__":
    main()
