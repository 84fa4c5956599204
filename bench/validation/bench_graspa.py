"""Our evaluator on real Franka Panda executions (GRASPA 1.0), scored against the real outcomes.

    python bench/validation/bench_graspa.py [FOLDER] [--threads 2] [--config FILE] [--engine E] [--name graspa]
        [--no-cache] [--table stop|collision|none] [--objects NAME ...] [--per-planner K] [--coarsen FACES]

FOLDER (default ../shared/validation/graspa) is any folder in GRASPA's layout (``runs/``,
``scenes/``, ``objects/``; see ``graspfactory.dataset.graspa``), so a user's own real-robot trials
written in that layout are scored the same way. Every executed grasp is put into our gripper
frame (the transform derived and tested in ``graspfactory.dataset.graspa``), each object goes
through ``external_mesh`` (our import, repair and CoACD decomposition, as ``evaluate-grasps``) and
every grasp through ``evaluate_robust`` (its K seeded trials, ``evaluate.robust``; each grasp's
trials seeded by its object and its row within the object) with the hand fully open (the files
give no width), the object's mass from the YCB paper (``YCB_MASS_KG``) and every other setting
from the config (default config.yaml: friction, protocol and all). No setting is chosen by its
score here; the table's model below was, in part (the README says how).

The objects stood on a table. Each gets it as a support plane (``table_plane``: the layout's
up axis, through the object's lowest vertex). A trial whose hand, with its own pose error, would
start below it starts where its approach meets the table, as the real hand moving in along its
approach stopped there (``--table stop``, the default; ``stages.trial_starts``), or is an
``initial_collision`` (``--table collision``); the table is checked at the start only (see
``physics.protocol``). ``--table none`` leaves it out, as the figures before it did. The
collision model came first; the stop model replaced it as the default after its figures were
seen (the real robot lifted 20 of the 31 grasps whose open hand would start in the table), for
the physical reason in the README ("The table"), which also gives all three figures.

Reported (AUROC: probability that a real success scores above a real failure, ties half):

- AUROC against the real ``Grasped`` of the success probability p (the fraction of the trials
  held), of our robust label (p >= threshold) and of the nominal trial's label; of the in-hand turn
  ``slip_rotation`` with its sign fixed beforehand (more turn = less likely held), over the grasps
  where it is defined and over our successes only; and of "our label, then less turn" (our
  failures ranked below every success, successes by turn);
- the same against ``GraspStability`` taken as a binary at 1.0 (held through the whole stability
  motion);
- per object: real and our success rates, Spearman rho between them;
- our failure reasons, and for ``initial_collision`` / ``unstable`` how many our own ``collide``
  stage (at the config's clearance, fully open) flags as colliding with the object, and how deep
  the open hand starts inside the object (``overlap_mm``);
- baselines: the planner's own ``ComputedQuality`` where the files have it (dexnet; both its
  ``quality_overall`` and its ``quality_collision_free``, the one the folder's README scores at
  0.555), and two purely
  geometric tests: the closing line through the TCP meets the (repaired) mesh, and the object lies
  between the open pads (``fits_between_open_pads``);
- everything per planner as well.

Writes bench/results/NAME.json and caches each object's repaired mesh and convex parts under
bench/out/NAME_cache/ (keyed by the mesh file's sha256 and the repair and decompose settings).

A slice (none by default): ``--objects`` only these objects, ``--per-planner K`` each object's
first K grasps of each planner, ``--coarsen FACES`` each object's scan decimated to about FACES
faces first (a copy beside the cache, through the decimate stage's quadric pass) before the same
import, repair and decomposition. ``--smoke`` (seconds, what the tests run) is the slice ``SMOKE``
(one object, two grasps of each of its planners, lifted and dropped among them, a coarse scan, one
thread; explicit options still win), with its cache and copies in the --out folder (default
bench/out/smoke/), never beside a full run's.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import pickle
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import OUT, parse, table, write_json  # noqa: E402

from graspfactory import __version__  # noqa: E402
from graspfactory.config import load_config  # noqa: E402
from graspfactory.dataset.graspa import (YCB_MASS_KG, auroc, closing_line_meets,  # noqa: E402
                                         fits_between_open_pads, mesh_path, read_graspa, table_plane)
from graspfactory.grasps.collide import collide  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.mesh.decimate import quadric_decimate  # noqa: E402
from graspfactory.physics.external import external_mesh, external_object  # noqa: E402
from graspfactory.physics.robust import trials_for  # noqa: E402
from graspfactory.physics.stages import SUPPORT_MODES, evaluate_robust, representation_record, trial_starts  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
DEFAULT = REPO.parent / "shared" / "validation" / "graspa"
PANDA = REPO / "data" / "grippers" / "franka_panda"
#: the code that makes an object's repaired mesh and convex parts (in the cache key)
CODE = sorted((REPO / "workflow" / "graspfactory" / "mesh").glob("*.py")) + [
    REPO / "workflow" / "graspfactory" / "physics" / "decompose.py", REPO / "workflow" / "graspfactory" / "objects.py",
    REPO / "workflow" / "graspfactory" / "physics" / "external.py"]
#: what --smoke changes (explicit options still win): a box-like object, the first two grasps of
#: each of its two planners (the robot lifted three of the four), its scan coarsened to 2,000
#: faces, simulated in this process (the labels do not depend on --threads)
SMOKE = {"objects": ["gelatin_box"], "per_planner": 2, "coarsen": 2000, "threads": 1}


def select(g, objects: list[str] | None, per_planner: int | None):
    """The grasps of ``objects`` (all: None), at most the first ``per_planner`` of each (object,
    planner), in the files' order."""
    keep = np.ones(len(g), bool) if not objects else np.isin(g.object_name, objects)
    if objects and set(objects) - set(g.object_name):
        raise SystemExit(f"no grasps of {sorted(set(objects) - set(g.object_name))} in the folder")
    if per_planner is not None:
        seen = Counter()
        for i in np.flatnonzero(keep):
            key = (g.object_name[i], g.planner[i])
            keep[i] = seen[key] < per_planner
            seen[key] += 1
    return dataclasses.replace(g, **{f.name: getattr(g, f.name)[keep] for f in dataclasses.fields(g)
                                     if getattr(g, f.name) is not None})


def coarse_copy(path: Path, faces: int, folder: Path, aggression: float) -> Path:
    """The mesh at ``path`` decimated to about ``faces`` faces, written as
    ``folder/<object>/<file>`` (the object's name is its folder's, as in the layout)."""
    import trimesh

    out = folder / path.parent.name / path.name
    mesh = trimesh.load(path, force="mesh")
    if len(mesh.faces) > faces:
        mesh = quadric_decimate(mesh, 1.0 - faces / len(mesh.faces), aggression)
    out.parent.mkdir(parents=True, exist_ok=True)
    mesh.export(out)
    return out


def prepared_object(path: Path, cfg: dict, cache: Path | None):
    """(repaired mesh, convex parts, decompose record) through ``external_mesh``, cached on disk."""
    # the code that makes the object is in the key too: it changes more often than the version
    code = [hashlib.sha256(p.read_bytes()).hexdigest() for p in CODE]
    key = hashlib.sha256(path.read_bytes()).hexdigest()[:16] + hashlib.sha256(json.dumps(
        [cfg["repair"], cfg["decompose"], cfg["seed"], __version__, code], sort_keys=True,
        default=str).encode()).hexdigest()[:16]
    f = cache / f"{path.parent.name}_{key}.pkl" if cache else None
    if f is not None and f.exists():
        with open(f, "rb") as fh:
            return pickle.load(fh)
    # the YCB meshes are in metres; each object is seeded by its own name (every file is "nontextured")
    out = external_mesh(path, 1.0, cfg["repair"], cfg["decompose"], cfg["seed"], object_id=path.parent.name)
    if f is not None:
        f.parent.mkdir(parents=True, exist_ok=True)
        with open(f, "wb") as fh:
            pickle.dump(out, fh)
    return out


def overlap_mm(mesh, poses: np.ndarray, gripper, width: float, per_axis: int = 6) -> tuple[np.ndarray, list[str]]:
    """How deep the hand, open to ``width``, starts inside the object: per grasp, the largest
    depth (mm) below the object's surface of a grid of points filling each collision box
    (``per_axis``^3 points per box, winding-number signed distance to the repaired mesh), and the
    part where it is deepest."""
    import point_cloud_utils as pcu

    centres, sizes, axes = gripper.collision_box_arrays(np.array([width]))
    names = gripper.part_names()
    u = (np.arange(per_axis) + 0.5) / per_axis - 0.5
    grid = np.stack(np.meshgrid(u, u, u, indexing="ij"), -1).reshape(-1, 3)
    parts = [(names[j], centres[0, j] + (grid * sizes[0, j]) @ axes[0, j].T) for j in range(len(names)) if np.all(sizes[0, j] > 0)]
    local = np.concatenate([p for _, p in parts])
    owner = np.repeat(np.arange(len(parts)), len(grid))
    v, f = np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int32)
    depth, where = np.zeros(len(poses)), []
    for i, T in enumerate(poses):
        q = np.ascontiguousarray(local @ T[:3, :3].T + T[:3, 3])
        sd = np.asarray(pcu.signed_distance_to_mesh(q, v, f)[0])  # negative inside
        k = int(np.argmin(sd))
        depth[i] = max(0.0, -float(sd[k])) * 1e3
        where.append(parts[owner[k]][0] if sd[k] < 0 else "")
    return depth, where


def _q(v) -> dict | None:
    v = np.asarray(v, dtype=float)
    if not len(v):
        return None
    return {"n": int(len(v)), "median": float(np.median(v)), "p90": float(np.percentile(v, 90)), "max": float(v.max()),
            "under_2mm": int((v < 2).sum()), "under_5mm": int((v < 5).sum())}


def scores(mask: np.ndarray, real: np.ndarray, stab1: np.ndarray, d: dict) -> dict:
    """AUROCs and counts on the grasps in ``mask``."""
    m = mask
    succ, turn = d["success"], d["slip_rotation"]
    turn_ok = np.isfinite(turn)
    # failures below every success: the turn is in [0, pi], so -turn >= -pi > -4 (finite: auroc drops non-finite scores)
    label_then_turn = np.where(succ, -np.nan_to_num(turn, nan=np.pi), -4.0)
    out = {"grasps": int(m.sum()), "real_lifted": int(real[m].sum()),
           "real_rate": float(real[m].mean()) if m.any() else None,
           "our_rate": float(succ[m].mean()) if m.any() else None}
    for ref_name, ref in (("grasped", real), ("stability_1", stab1)):
        out[ref_name] = {
            "p": auroc(d["p"][m], ref[m]),
            "success": auroc(succ[m].astype(float), ref[m]),
            "nominal_success": auroc(d["nominal_success"][m].astype(float), ref[m]),
            "neg_slip_rotation_where_defined": auroc(-turn[m & turn_ok], ref[m & turn_ok]),
            "n_turn_defined": int((m & turn_ok).sum()),
            "neg_slip_rotation_our_successes": auroc(-turn[m & succ & turn_ok], ref[m & succ & turn_ok]),
            "n_our_successes": int((m & succ).sum()),
            "label_then_less_turn": auroc(label_then_turn[m], ref[m]),
            "computed_quality": auroc(d["computed_quality"][m], ref[m]),
            "n_computed_quality": int(np.isfinite(d["computed_quality"][m]).sum()),
            "computed_quality_collision_free": auroc(d["computed_quality_cf"][m], ref[m]),
            "closing_line_meets": auroc(d["line_meets"][m].astype(float), ref[m]),
            "fits_between_open_pads": auroc(d["fits"][m].astype(float), ref[m]),
        }
    return out


def main(argv: list[str] | None = None):
    ap = argparse.ArgumentParser()
    ap.add_argument("folder", nargs="?", default=str(DEFAULT))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--config", default=None, help="config file (default: the repository's config.yaml)")
    ap.add_argument("--name", default="graspa", help="name of the JSON (bench/results/NAME.json) and of the cache")
    ap.add_argument("--no-cache", action="store_true", help="rebuild every object's mesh and parts")
    ap.add_argument("--engine", default=None, choices=["sapien", "mujoco", "mjx"],
                    help="evaluate.engine (default: the config's)")
    ap.add_argument("--table", default="stop", choices=["stop", "collision", "none"],
                    help="the table under each object: a hand that would start below it stops where its approach "
                         "meets it (stop), or is an initial_collision (collision); none: no table, as the figures "
                         "before it")
    ap.add_argument("--objects", nargs="+", default=None, help="only these objects (default: all)")
    ap.add_argument("--per-planner", type=int, default=None, metavar="K",
                    help="only each object's first K grasps of each planner (default: all)")
    ap.add_argument("--coarsen", type=int, default=None, metavar="FACES",
                    help="decimate each scan to about FACES faces first (default: the scans as they are)")
    if "--smoke" in (sys.argv[1:] if argv is None else argv):
        ap.set_defaults(**SMOKE)
    args = parse(ap, argv, __file__)
    # scratch: a smoke run's cache and copies never go where a full run's live
    work = (Path(args.out) if args.out else OUT / "smoke") if args.smoke else OUT
    folder = Path(args.folder)
    cfg = load_config(args.config) if args.config else load_config()
    if args.engine:
        cfg["evaluate"]["engine"] = args.engine
    panda = load_gripper(PANDA)
    g = select(read_graspa(folder), args.objects, args.per_planner)
    n = len(g)
    cache = None if args.no_cache else work / f"{args.name}_cache"
    d = {k: np.full(n, np.nan) for k in ("slip_rotation", "slip_translation", "closed_width", "mean_contact_force")}
    d.update(success=np.zeros(n, bool), nominal_success=np.zeros(n, bool), p=np.full(n, np.nan), failure=np.array([""] * n, dtype=object), collide_hits=np.zeros(n, np.uint32),
             line_meets=np.zeros(n, bool), fits=np.zeros(n, bool), computed_quality=g.computed_quality,
             computed_quality_cf=g.computed_quality_collision_free, overlap_mm=np.zeros(n),
             overlap_part=np.array([""] * n, dtype=object), below_table_mm=np.zeros(n), table_shift_mm=np.zeros(n),
             table_trials=np.zeros(n, int), table_blocked=np.zeros(n, int))
    objects, timing, all_shifts = {}, {}, []
    width = panda.max_width
    tcp_z = float(panda.tcp_z(width))
    for name in sorted(set(g.object_name)):
        sel = np.flatnonzero(g.object_name == name)
        if name not in YCB_MASS_KG:
            raise SystemExit(f"no YCB mass for {name!r}: add it to YCB_MASS_KG with its source")
        t = time.perf_counter()
        path = mesh_path(folder, name)
        if args.coarsen:
            path = coarse_copy(path, args.coarsen, work / f"{args.name}_coarse_{args.coarsen}",
                               cfg["decimate"]["aggression"])
        repaired, hulls, parts_record = prepared_object(path, cfg, cache)
        t_prep = time.perf_counter() - t
        params = dict(cfg["evaluate"], mass=YCB_MASS_KG[name])
        obj = external_object(repaired, hulls, params, parts_record)
        poses = g.object_from_gripper[sel]
        widths = np.full(len(sel), width)
        # the table each object stood on, in its frame, through its lowest (repaired) vertex
        planes = None if args.table == "none" else np.array(
            [table_plane(T, repaired.vertices) for T in g.layout_from_object[sel]])
        t = time.perf_counter()
        thr = float(params["robust"]["threshold"])
        trials = trials_for(params, cfg["seed"], name, panda.name, range(len(sel)))
        mode = SUPPORT_MODES[0] if args.table == "none" else args.table  # (no plane: the mode is not used)
        st = trial_starts(obj, panda, poses, widths, params, trials, planes, mode)
        labels = evaluate_robust(obj, panda, poses, widths, params, trials, args.threads, support=planes,
                                 support_mode=mode, starts=st)
        if planes is not None:
            k = len(trials[0])
            d["below_table_mm"][sel] = 1e3 * st.depth.reshape(-1, k)[:, 0]  # the nominal hand's
            d["table_shift_mm"][sel] = 1e3 * st.shift.reshape(-1, k)[:, 0]
            d["table_trials"][sel] = (st.depth.reshape(-1, k) > params["penetration_tolerance"]).sum(axis=1)
            # blocked by the table (below it, at a grazing angle), not by the part on the way in
            d["table_blocked"][sel] = (st.blocked & (st.depth > params["penetration_tolerance"])).reshape(-1, k).sum(axis=1)
            all_shifts.append(1e3 * st.shift[st.shift > 0])
        outcomes = [lb.outcomes[0] for lb in labels]  # the nominal trials' figures
        t_sim = time.perf_counter() - t
        d["success"][sel] = [lb.success(thr) for lb in labels]
        d["nominal_success"][sel] = [o.success for o in outcomes]
        d["p"][sel] = [lb.probability for lb in labels]
        d["failure"][sel] = [lb.failure(thr) for lb in labels]
        for k in ("slip_rotation", "slip_translation", "closed_width", "mean_contact_force"):
            d[k][sel] = [getattr(o, k) for o in outcomes]
        hits, part_names = collide(repaired, panda, poses, widths, cfg["collide"]["clearance"])
        d["collide_hits"][sel] = hits
        d["line_meets"][sel] = closing_line_meets(repaired, poses, tcp_z, 0.5 * width)
        d["fits"][sel] = fits_between_open_pads(np.asarray(repaired.vertices), poses, panda)
        d["overlap_mm"][sel], d["overlap_part"][sel] = overlap_mm(repaired, poses, panda, width)
        objects[name] = {"grasps": int(len(sel)), "mass_kg": YCB_MASS_KG[name], "hulls": len(hulls),
                         "simulated_as": representation_record(obj, params)["simulated_as"],
                         "parts_p99_mm": parts_record.get("surface", {}).get("p99_mm"),
                         "watertight": bool(repaired.is_watertight), "volume_m3": float(repaired.volume),
                         "real_rate": float(g.grasped[sel].mean()), "our_rate": float(d["success"][sel].mean()),
                         "our_mean_p": float(d["p"][sel].mean()), "our_nominal_rate": float(d["nominal_success"][sel].mean()),
                         "real_lifted": int(g.grasped[sel].sum()), "our_successes": int(d["success"][sel].sum()),
                         "failures": dict(Counter(d["failure"][sel][~d["success"][sel]]))}
        timing[name] = {"prepare_s": t_prep, "simulate_s": t_sim}
        print(f"{name}: {len(sel)} grasps, real {g.grasped[sel].sum()}, ours {d['success'][sel].sum()} "
              f"(prepare {t_prep:.1f} s, simulate {t_sim:.1f} s)", flush=True)
    real, stab1 = g.grasped, g.stability >= 1.0
    overall = scores(np.ones(n, bool), real, stab1, d)
    per_planner = {p: scores(g.planner == p, real, stab1, d) for p in sorted(set(g.planner))}
    names = sorted(objects)
    rho = spearmanr([objects[k]["real_rate"] for k in names], [objects[k]["our_rate"] for k in names])
    rho_p = spearmanr([objects[k]["real_rate"] for k in names], [objects[k]["our_mean_p"] for k in names])
    failed = ~d["success"]
    reasons = Counter(d["failure"][failed])
    collide_by_reason = {r: {"n": int(c), "collide_flags": int((d["collide_hits"][failed & (d["failure"] == r)] != 0).sum()),
                             "real_lifted": int(real[failed & (d["failure"] == r)].sum()),
                             "line_meets": int(d["line_meets"][failed & (d["failure"] == r)].sum())}
                         for r, c in reasons.items()}
    part_counts = {}
    for r in ("initial_collision", "unstable"):
        m = failed & (d["failure"] == r)
        part_counts[r] = {pn: int(((d["collide_hits"][m] >> j) & 1).sum()) for j, pn in enumerate(part_names)
                          if ((d["collide_hits"][m] >> j) & 1).any()}
    ic = failed & (d["failure"] == "initial_collision")
    overlap = {"initial_collision": _q(d["overlap_mm"][ic]),
               "initial_collision_real_lifted": _q(d["overlap_mm"][ic & real]),
               "initial_collision_real_dropped": _q(d["overlap_mm"][ic & ~real]),
               "initial_collision_deepest_part": dict(Counter(d["overlap_part"][ic])),
               "our_successes_collide_flags": _q(d["overlap_mm"][d["success"] & (d["collide_hits"] != 0)]),
               "our_successes": _q(d["overlap_mm"][d["success"]])}
    collide_all = {"flagged": int((d["collide_hits"] != 0).sum()), "of": n,
                   "flagged_our_successes": int((d["collide_hits"][d["success"]] != 0).sum()),
                   "flagged_real_lifted": int((d["collide_hits"][real] != 0).sum())}

    tol = float(cfg["evaluate"]["penetration_tolerance"])
    below = d["below_table_mm"] > 1e3 * tol
    table_all = None if args.table == "none" else {
        "mode": args.table, "nominal_hand_below_table": int(below.sum()), "of": n,
        "real_lifted_of_those": int(real[below].sum()), "our_successes_of_those": int(d["success"][below].sum()),
        "trials_below_table": int(d["table_trials"].sum()), "trials_blocked": int(d["table_blocked"].sum()),
        "trials": int(n * int(cfg["evaluate"]["robust"]["trials"])),
        "depth_mm": _q(d["below_table_mm"][below]), "nominal_shift_mm": _q(d["table_shift_mm"][below]),
        "trial_shift_mm": _q(np.concatenate(all_shifts)) if all_shifts else None,
        "objects": {str(k): int(v) for k, v in Counter(g.object_name[below]).items()}}

    # ---- print
    def row(label, s, ref="grasped"):
        a = s[ref]
        return {"set": label, "grasps": s["grasps"], "real": s["real_rate"], "ours": s["our_rate"],
                "AUROC p": a["p"], "AUROC success": a["success"], "nominal": a["nominal_success"], "turn (defined)": a["neg_slip_rotation_where_defined"],
                "turn (our succ.)": a["neg_slip_rotation_our_successes"], "label+turn": a["label_then_less_turn"],
                "CQ overall": a["computed_quality"], "CQ coll.-free": a["computed_quality_collision_free"],
                "line meets": a["closing_line_meets"],
                "fits pads": a["fits_between_open_pads"]}
    cols = ["set", "grasps", "real", "ours", "AUROC p", "AUROC success", "nominal", "turn (defined)", "turn (our succ.)", "label+turn",
            "CQ overall", "CQ coll.-free", "line meets", "fits pads"]
    print("\nAUROC against the real Grasped (lifted):")
    print(table([row("all", overall)] + [row(p, s) for p, s in per_planner.items()], cols))
    print("\nAUROC against GraspStability == 1.0 (held through the whole stability motion):")
    print(table([row("all", overall, "stability_1")] + [row(p, s, "stability_1") for p, s in per_planner.items()], cols))
    print("\nPer object (real lifted / ours successful):")
    print(table([{"object": k, "grasps": objects[k]["grasps"], "mass_kg": objects[k]["mass_kg"],
                  "real": objects[k]["real_rate"], "ours": objects[k]["our_rate"], "mean p": objects[k]["our_mean_p"],
                  "nominal": objects[k]["our_nominal_rate"],
                  "failures": ", ".join(f"{r} {c}" for r, c in sorted(objects[k]["failures"].items()))} for k in names],
                ["object", "grasps", "mass_kg", "real", "ours", "mean p", "nominal", "failures"]))
    print(f"Spearman rho (per-object rates, {len(names)} objects): {rho.statistic:.3f} (p = {rho.pvalue:.3f}); "
          f"real rate against our mean success probability: {rho_p.statistic:.3f}")
    print("\nOur failure reasons, with how many our collide stage flags (fully open, clearance "
          f"{cfg['collide']['clearance']} m), how many the real robot lifted, and how many the closing line meets:")
    print(table([{"reason": r, **v} for r, v in sorted(collide_by_reason.items())],
                ["reason", "n", "collide_flags", "real_lifted", "line_meets"]))
    print("colliding parts:", part_counts)
    print("how deep the open hand starts inside the object (mm; grid points in the collision boxes):")
    print(table([{"grasps": k, **v} for k, v in overlap.items() if v and "n" in v],
                ["grasps", "n", "median", "p90", "max", "under_2mm", "under_5mm"]))
    print("deepest part of the initial_collision grasps:", overlap["initial_collision_deepest_part"])
    print("collide on every grasp:", collide_all)
    print("the table (through each object's lowest vertex):", "none (--table none)" if table_all is None else table_all)
    git = lambda *a: subprocess.run(["git", *a], cwd=REPO, capture_output=True, text=True).stdout.strip()  # noqa: E731
    code = {"commit": git("rev-parse", "HEAD"),
            "workflow_uncommitted": git("status", "--porcelain", "--", "workflow").splitlines()}
    settings = {k: v for k, v in cfg["evaluate"].items() if k not in ("protocols", "mass")}
    payload = {"folder": str(folder), "config": args.config, "grasps": n, "width_m": width, "code": code,
               "evaluate_settings": settings, "mass_kg": {k: YCB_MASS_KG[k] for k in names},
               "overall": overall, "per_planner": per_planner, "objects": objects,
               "spearman_rho": float(rho.statistic), "spearman_p": float(rho.pvalue),
               "spearman_rho_mean_p": float(rho_p.statistic),
               "failure_reasons": collide_by_reason, "colliding_parts": part_counts, "collide_all": collide_all,
               "start_overlap_mm": overlap, "table": table_all,
               "stability_reference": "binary: GraspStability >= 1.0", "timing": timing,
               "per_grasp": {"planner": g.planner.tolist(), "layout": g.layout.tolist(),
                             "object": g.object_name.tolist(), "grasp": g.grasp_name.tolist(),
                             "grasped": real.tolist(), "stability": g.stability.tolist(),
                             "success": d["success"].tolist(), "failure": d["failure"].tolist(),
                             "success_probability": d["p"].tolist(), "nominal_success": d["nominal_success"].tolist(),
                             "slip_rotation": d["slip_rotation"].tolist(), "collide_hits": d["collide_hits"].tolist(),
                             "line_meets": d["line_meets"].tolist(), "fits": d["fits"].tolist(),
                             "start_overlap_mm": d["overlap_mm"].tolist(), "overlap_part": d["overlap_part"].tolist(),
                             "below_table_mm": d["below_table_mm"].tolist(), "table_shift_mm": d["table_shift_mm"].tolist(),
                             "table_trials": d["table_trials"].tolist(), "table_blocked": d["table_blocked"].tolist()}}
    print("json:", write_json(args.name, payload, args))


if __name__ == "__main__":
    main()
