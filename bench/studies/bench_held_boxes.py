"""Held parts that nothing should move: how far a box held across two faces, well within what its
pads can carry, turns and creeps in the hand, per pad model and PhysX position iteration count.
A converged solve holds them still; what they move is the solver's, not the physics'.

    python bench/studies/bench_held_boxes.py [--grippers franka_panda robotiq_2f85]
        [--models box soft] [--iterations 15 30 40 60] [--workers 2]

Every case is a face grasp as ``bench_analytic.py`` builds them (closing along the box's x,
approaching along +z, the tool centre point ``r`` along y from the centre of mass): boxes 30 and
50 mm across the closing axis, 40, 80 and 160 mm along y, 50 mm along the approach; held at r = 0,
5, 20 and 60 mm (less than half its length); 0.2 and 0.8 kg; friction 0.5 and 1.0. Each case's
**share** of its pads' capacity is ``bench_analytic.limit_surface`` over the hand's motion
(Coulomb and the face's uniform twist lever). Counted, per setting, over the cases held within
half their capacity (share at most 0.5: no physics turns them): the most and the median they turn
(degrees) and creep (mm, the grasp point's slip), and how many turn more than 3 degrees or creep
more than 2.8 mm (the criterion by which the Panda's 40 iterations were chosen: docs/decisions.md,
"The Panda at 40 position iterations"); and how many of all cases the label calls a success.

The iteration count is the gripper's ``position_iterations`` (the box's too: PhysX solves a
contact at the larger of its two bodies' counts). ``--soft-damping LINEAR TWIST`` sets the SAPIEN
engine's ``SOFT_DAMPING`` (its soft pads' drives: N s/m along the face, N m s/rad about the
normal) for the run, a numerical constant studied here. Writes bench/results/NAME.json.

``--smoke`` (seconds, what the tests run): the 2F-85, one box, soft pads at 15 iterations.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import sys
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from _common import parse, table, write_json  # noqa: E402
from bench_analytic import (grasp, hand_motion, inertia_about_closing_axis, limit_surface, part,  # noqa: E402
                            twist_lever)

from graspfactory.config import load_config  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.physics.protocol import squeeze_force  # noqa: E402
from graspfactory.physics.engines import sapien as engine  # noqa: E402
from graspfactory.physics.robust import Trial  # noqa: E402
from graspfactory.physics.stages import evaluate_grasps, protocol_for  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
WIDTHS = (0.03, 0.05)  # m across the closing axis
LENGTHS = (0.04, 0.08, 0.16)  # m along y
HEIGHT = 0.05  # m along the approach
ARMS = (0.0, 0.005, 0.02, 0.06)  # m from the centre of mass (each less than half the box's length)
MASSES = (0.2, 0.8)
FRICTIONS = (0.5, 1.0)
#: a case counted as held still by physics: within this share of its capacity
HELD_SHARE = 0.5
#: the convergence criterion (degrees, mm)
TURN_DEG, CREEP_MM = 3.0, 2.8
SMOKE = {"grippers": ["robotiq_2f85"], "models": ["soft"], "iterations": [15]}


def cases(gripper, params: dict) -> list[dict]:
    """Every case of the grid with its share of the pads' capacity."""
    motion = hand_motion(gripper, params, protocol_for(params, gripper))
    out = []
    for width, length in itertools.product(WIDTHS, LENGTHS):
        mesh = trimesh.creation.box((width, length, HEIGHT))
        n = squeeze_force(gripper, width, min(width + 2 * params["open_clearance"], gripper.max_width))
        k = twist_lever(gripper, "face", height=HEIGHT)
        for r, mass, mu in itertools.product(ARMS, MASSES, FRICTIONS):
            if r >= length / 2:
                continue
            share = limit_surface(motion, mass, r, inertia_about_closing_axis(mesh, mass), 2 * mu * n, 2 * mu * n * k)
            out.append({"width": width, "length": length, "lever_arm": r, "mass": mass, "friction": mu,
                        "share": share})
    return out


def run(gripper, params: dict, grid: list[dict], workers: int) -> list[dict]:
    """Each case simulated (one call of the engine per box), its turn (degrees), creep (mm) and label."""
    out = []
    for (width, length), rows in itertools.groupby(grid, key=lambda c: (c["width"], c["length"])):
        rows = list(rows)
        mesh = trimesh.creation.box((width, length, HEIGHT))
        trials = [Trial(friction_scale=c["friction"], mass_scale=c["mass"]) for c in rows]
        poses = np.stack([grasp(gripper, width, c["lever_arm"]) for c in rows])
        outcomes = evaluate_grasps(part(mesh, 1.0), gripper, poses, np.full(len(rows), width),
                                   dict(params, friction=1.0), workers=workers, trials=trials)
        for c, o in zip(rows, outcomes):
            out.append({**c, "success": bool(o.success), "failure": o.failure,
                        "turn_deg": float(np.degrees(o.slip_rotation)), "creep_mm": 1e3 * float(o.slip_translation)})
    return out


def summary(rows: list[dict]) -> dict:
    held = [r for r in rows if r["share"] <= HELD_SHARE]
    turns = [r["turn_deg"] for r in held if np.isfinite(r["turn_deg"])]
    creeps = [r["creep_mm"] for r in held if np.isfinite(r["creep_mm"])]
    return {"cases": len(rows), "successes": sum(r["success"] for r in rows), "held_cases": len(held),
            "held_lost": sum(not r["success"] for r in held),
            "turn_max_deg": max(turns, default=None), "turn_median_deg": statistics.median(turns) if turns else None,
            "creep_max_mm": max(creeps, default=None), "creep_median_mm": statistics.median(creeps) if creeps else None,
            "over_criterion": sum(not r["success"] or r["turn_deg"] > TURN_DEG or r["creep_mm"] > CREEP_MM
                                  for r in held)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grippers", nargs="+", default=["franka_panda", "robotiq_2f85"])
    ap.add_argument("--models", nargs="+", default=["box", "soft"], choices=["box", "soft"], help="evaluate.pad_model")
    ap.add_argument("--iterations", nargs="+", type=int, default=[15, 30, 40, 60],
                    help="position iterations (each gripper's)")
    ap.add_argument("--workers", type=int, default=1, help="SAPIEN's processes (the results do not depend on them)")
    ap.add_argument("--soft-damping", nargs=2, type=float, default=None, metavar=("LINEAR", "TWIST"),
                    help="the SAPIEN engine's SOFT_DAMPING for this run (default: the engine's)")
    ap.add_argument("--name", default="held_boxes", help="bench/results/NAME.json")
    if "--smoke" in (sys.argv[1:] if argv is None else argv):
        ap.set_defaults(**SMOKE)
    args = parse(ap, argv, __file__)
    base = dict(load_config()["evaluate"], engine="sapien")
    if args.soft_damping is not None:  # before any worker forks: they inherit it
        engine.SOFT_DAMPING = tuple(args.soft_damping)
    result = {"params": base, "soft_damping": list(engine.SOFT_DAMPING), "held_share": HELD_SHARE,
              "criterion": {"turn_deg": TURN_DEG, "creep_mm": CREEP_MM},
              "settings": [], "rows": [], "arm_rows": []}
    for gname in args.grippers:
        gripper = load_gripper(REPO / "data" / "grippers" / gname)
        grid = cases(gripper, base)
        if args.smoke:
            grid = [c for c in grid if c["width"] == WIDTHS[0] and c["length"] == LENGTHS[0]][:2]
        for model, count in itertools.product(args.models, args.iterations):
            params = dict(base, pad_model=model, position_iterations={gname: count})
            rows = run(gripper, params, grid, args.workers)
            s = summary(rows)
            key = {"gripper": gname, "pad_model": model, "position_iterations": count}
            result["settings"].append({**key, "summary": s, "cases": rows})
            result["rows"].append({**key, **s})
            for arm in ARMS:  # the same figures per lever arm
                result["arm_rows"].append({**key, "lever_arm_mm": int(round(1e3 * arm)),
                                           **summary([r for r in rows if r["lever_arm"] == arm])})
            print(f"  {gname} {model} {count}: done", file=sys.stderr)
    print(table(result["rows"], ["gripper", "pad_model", "position_iterations", "cases", "successes", "held_cases",
                                 "held_lost", "over_criterion", "turn_median_deg", "turn_max_deg", "creep_median_mm",
                                 "creep_max_mm"]))
    print("json:", write_json(args.name, result, args))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
