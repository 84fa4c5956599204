"""The simulated part is the part: per mesh, how far the convex parts' union lies from the repaired
surface, what the simulator then gets, and what it costs.

On the default objects and every validation mesh (../shared/validation: the GRASPA YCB scans, the
ABC part as STEP and STL, ACRONYM's Mug and Table, and the Thingi10K meshes that repair accepts),
each through the pipeline's own import, repair and decompose (the config's settings, each object
seeded by its name as ``evaluate-grasps`` seeds it):

- decompose: CPU seconds (this process's and CoACD's child process's), parts, CoACD's runs
  (``coacd_runs``: stopped by the effort bound or not), the parts' volume sum over the mesh's;
- the union's distance to the surface on ``decompose.distance_samples`` samples on each surface
  (2 x 20,000 by default): 99th percentile and largest (mm), whether within the bound, and the
  representation the simulator gets (``parts``, or ``surface`` for an object out of bound or
  within it on more than ``decompose.surface_above_parts`` parts: ``surface_for``);
- SAPIEN's cost per trial: ``--grasps`` collision-free candidates of the Panda (the pipeline's
  sampler and collide on the repaired mesh, a seeded choice) simulated at the nominal settings on
  that representation, CPU seconds per trial with the SDF already cooked (its cooking is timed on
  its own, once per object and process), against the kingpin bolt's on its two convex parts (the
  issue's reference); and the same grasps on the other representation, how many labels (success
  or not) it changes: where the parts are out of the bound, what their error changes; within it,
  an invariance the exact surface must keep (not on a mesh whose SDF would not be defined
  everywhere, which is never simulated on its surface).

    python bench/validation/bench_surface.py [--sets default ycb abc acronym thingi10k]
        [--grasps 6] [--validation DIR] [--objects ID ...]

``--smoke``: the kingpin nut, the axle nut (within the bound on 32 parts: on its surface, for the cost), a
Thingi10K box and a Thingi10K mesh that touches itself (simulated
on a copy the SDF takes), two grasps each (seconds). Prints tables and
writes bench/results/surface.json. Single process; CPU seconds are the fairer figure on a shared
machine.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import parse, table, write_json  # noqa: E402

from graspfactory import seeds  # noqa: E402
from graspfactory.config import load_config  # noqa: E402
from graspfactory.errors import Rejection  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.grasps.collide import collide  # noqa: E402
from graspfactory.grasps.sample import MESH_NAMES, sample_grasps  # noqa: E402
from graspfactory.mesh.repair import repair  # noqa: E402
from graspfactory.objects import load_mesh_file, read_manifest  # noqa: E402
from graspfactory.physics.decompose import decompose, hull_arrays, read_surface, sdf_copy, sdf_unsuitable  # noqa: E402
from graspfactory.physics.external import external_object  # noqa: E402
from graspfactory.physics.stages import evaluate_grasps  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
VALIDATION = REPO.parent / "shared" / "validation"
SETS = ("default", "ycb", "abc", "acronym", "thingi10k")
REFERENCE = "kingpin_bolt"
GRIPPER = "franka_panda"
#: what --smoke changes (explicit options still win)
SMOKE = {"sets": ["default", "thingi10k"], "objects": ["kingpin_nut", "axle_nut", REFERENCE, "37620", "thingi10k/complex/49889"],
         "grasps": 2}


def items(sets, validation: Path, only=None):
    """(set, object, path, scale) of every mesh of ``sets`` (only ``only`` object ids where given)."""
    out = []
    if "default" in sets:
        out += [("default", e.object_id, e.path, e.scale()) for e in read_manifest(REPO / "data/objects/manifest.tsv")]
    if "ycb" in sets:  # GRASPA's YCB scans, in metres
        out += [("ycb", p.parent.name, p, 1.0) for p in sorted((validation / "graspa" / "objects").glob("*/nontextured.*"))
                if p.suffix in (".ply", ".stl")]
    if "abc" in sets:  # the STEP declares mm (read in metres), the STL is in metres
        out += [("abc", p.suffix[1:], p, 1.0) for p in sorted((validation / "abc").glob("*.step"))
                + sorted((validation / "abc").glob("*.stl"))]
    if "acronym" in sets:  # the scale is the grasp file's (its name's last field)
        for g in sorted((validation / "acronym" / "grasps").glob("*.h5")):
            cls, key, scale = g.stem.split("_")
            out.append(("acronym", cls, validation / "acronym" / "meshes" / cls / f"{key}.obj", float(scale)))
    if "thingi10k" in sets:
        out += [(f"thingi10k/{p.parent.name}", p.stem, p, 0.001)
                for p in sorted((validation / "thingi10k-defects").glob("*/*.stl"))]
    if only:  # an object id, or SET/ID for one set's
        out = [it for it in out if it[1] in only or f"{it[0]}/{it[1]}" in only]
    # the reference first: every row's cost is compared with it
    return sorted(out, key=lambda it: it[1] != REFERENCE)


def cpu_s() -> float:
    """CPU seconds of this process and of its finished children (CoACD runs in one)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def cost_per_trial(obj, gripper, poses, widths, params) -> tuple[float, list[str]]:
    t = time.process_time()
    out = evaluate_grasps(obj, gripper, poses, widths, params, workers=1)
    return (time.process_time() - t) / max(len(out), 1), [o.failure for o in out]


def grasps_for(mesh, gripper, cfg, oid, k):
    """``k`` collision-free candidates (the pipeline's sampler and collide on the repaired mesh,
    seeded by the object), chosen by a seeded draw."""
    rngs = {m: seeds.rng_for(cfg["seed"], oid, "sample", gripper.name, m) for m in MESH_NAMES}
    arrays, _ = sample_grasps({"repaired": mesh}, gripper, cfg["sample"], rngs)
    hits, _ = collide(mesh, gripper, arrays["object_from_gripper"], arrays["width"], cfg["collide"]["clearance"])
    free = np.flatnonzero(hits == 0)
    pick = np.sort(seeds.rng_for(cfg["seed"], oid, "evaluate", "bench_surface").choice(free, size=min(k, len(free)), replace=False))
    return arrays["object_from_gripper"][pick], arrays["width"][pick]


def measure_one(group, oid, path, scale, cfg, gripper, k) -> dict:
    row = {"set": group, "object": oid}
    try:
        mesh, _ = load_mesh_file(path, scale, oid)
        repaired, _ = repair(mesh, cfg["repair"], oid, seeds.int_seed_for(cfg["seed"], oid, "repair"),
                             seeds.rng_for(cfg["seed"], oid, "repair", "distance"))
    except Rejection as e:
        return dict(row, status="rejected by repair", reason=e.reason)
    p = cfg["decompose"]
    dseed = seeds.int_seed_for(cfg["seed"], oid, "evaluate", "decompose")
    t, runs = cpu_s(), []
    hulls = decompose(repaired, p, dseed, runs)
    row["decompose_cpu_s"] = cpu_s() - t
    row["coacd_runs"] = runs
    t = time.process_time()
    arrays, rec = hull_arrays(hulls, repaired, p, dseed, oid, runs)
    rec = dict(rec, surface_mesh=read_surface(arrays))
    s = rec["surface"]
    row.update({"status": "ok", "faces": len(repaired.faces), "diag_mm": 1000 * float(np.linalg.norm(repaired.extents)),
                "parts": len(hulls), "volume_ratio": rec["hull_volume_ratio"], "samples": s["samples"],
                "measure_cpu_s": time.process_time() - t, "chamfer_mm": s["chamfer_mm"], "p99_mm": s["p99_mm"],
                "max_mm": s["hausdorff_mm"], "within_bound": rec["surface_within_bound"],
                "representation": rec["representation"], "surface_for": rec.get("surface_for"),
                "surface_not_cheaper": rec.get("surface_not_cheaper"),
                "simulated_faces": rec.get("simulated_surface", {}).get("faces"),
                "sdf_copy": {k: rec["sdf_copy"][k] for k in ("because", "moved_vertices", "p99_mm", "hausdorff_mm")}
                if "sdf_copy" in rec else None})
    params = cfg["evaluate"]
    obj = external_object(repaired, hulls, params, rec)
    row["sdf_cook_cpu_s"] = None
    if rec["representation"] == "surface":
        import sapien.physx as px

        from graspfactory.physics.engines.sapien import object_shapes

        t = time.process_time()
        object_shapes(obj, px.PhysxMaterial(0.5, 0.5, 0.0), params)  # cooks it: the trials below reuse it
        row["sdf_cook_cpu_s"] = time.process_time() - t
    poses, widths = grasps_for(repaired, gripper, cfg, oid, k)
    row["grasps"] = len(poses)
    if len(poses):
        row["trial_cpu_s"], fails = cost_per_trial(obj, gripper, poses, widths, params)
        row["failures"] = {f: fails.count(f) for f in sorted(set(fails))}
        # the same grasps on the other representation: the labels the parts' error changes (out of
        # bound), or an invariance the exact surface must keep (within it); not on a mesh whose SDF
        # is not defined everywhere (decompose.sdf_unsuitable)
        row["sdf_unsuitable"], other_rec = rec.get("surface_unsuitable", ""), dict(rec, representation="parts")
        if rec["representation"] == "parts" and not row["sdf_unsuitable"]:  # within the bound: its surface, or its copy
            other_rec["representation"] = "surface"
            why = sdf_unsuitable(repaired)
            if why:
                copy, fixed = sdf_copy(repaired, p, np.random.default_rng(dseed))
                if copy is None:
                    row["sdf_unsuitable"] = f"{why} ({fixed['why']})"
                else:
                    other_rec["surface_mesh"] = (np.asarray(copy.vertices), np.asarray(copy.faces))
        if not row["sdf_unsuitable"]:
            other = external_object(repaired, hulls, params, other_rec)
            t_other, fails_other = cost_per_trial(other, gripper, poses, widths, params)
            row["other_failures"] = {f: fails_other.count(f) for f in sorted(set(fails_other))}
            row["labels_same_as_other"] = int(sum((a == "none") == (b == "none") for a, b in zip(fails, fails_other)))
            row["trial_cpu_s_parts" if rec["representation"] == "surface" else "trial_cpu_s_surface"] = t_other
    return row


def main(argv: list[str] | None = None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--sets", nargs="+", default=list(SETS), choices=SETS)
    ap.add_argument("--objects", nargs="+", default=None, help="only these object ids (or SET/ID)")
    ap.add_argument("--grasps", type=int, default=6, help="Panda grasps simulated per object for the cost")
    ap.add_argument("--validation", default=str(VALIDATION), help="the validation data's folder")
    if "--smoke" in (sys.argv[1:] if argv is None else argv):
        ap.set_defaults(**SMOKE)
    args = parse(ap, argv, __file__)
    cfg = load_config()
    gripper = load_gripper(REPO / "data/grippers" / GRIPPER)
    # warm-up: the process's first scene pays SAPIEN's start-up, which no object's cost should carry
    import trimesh

    box = trimesh.creation.box((0.04, 0.03, 0.05))
    warm = external_object(box, [box.vertices], cfg["evaluate"])
    T = np.eye(4)
    T[2, 3] = -float(gripper.tcp_z(0.04))
    evaluate_grasps(warm, gripper, T[None], np.array([0.04]), cfg["evaluate"], workers=1)
    rows = []
    for group, oid, path, scale in items(args.sets, Path(args.validation), args.objects):
        t = time.perf_counter()
        try:
            rows.append(measure_one(group, oid, path, scale, cfg, gripper, args.grasps))
        except Exception as e:  # a stage's error on one mesh: recorded with its reason, the others go on
            rows.append({"set": group, "object": oid, "status": "error", "reason": f"{type(e).__name__}: {e}"})
        r = rows[-1]
        print(f"  {group:28s} {oid:18s} {r['status']:18s} " + (
            f"{r['parts']:3d} parts {r['decompose_cpu_s']:6.2f} cpu-s p99 {r['p99_mm']:.2f} max {r['max_mm']:.2f} "
            f"{r['representation']:8s} trial {r.get('trial_cpu_s', float('nan')):.3f} cpu-s"
            if r["status"] == "ok" else r["reason"][:60]) + f"  ({time.perf_counter() - t:.0f} s)", file=sys.stderr, flush=True)
    ok = [r for r in rows if r["status"] == "ok"]
    ref = next((r for r in ok if r["object"] == REFERENCE), None)
    def on(r, representation):  # a row's cost per trial on one representation
        return r.get("trial_cpu_s") if r["representation"] == representation else r.get(f"trial_cpu_s_{representation}")

    for r in ok:
        if ref is not None and r.get("trial_cpu_s") is not None:
            r["trial_cost_vs_reference_parts"] = r["trial_cpu_s"] / on(ref, "parts")
    cols = ["set", "object", "faces", "parts", "decompose_cpu_s", "volume_ratio", "p99_mm", "max_mm", "within_bound",
            "representation", "simulated_faces", "sdf_cook_cpu_s", "grasps", "trial_cpu_s", "trial_cost_vs_reference_parts",
            "labels_same_as_other"]
    print(table(ok, cols))
    for r in rows:
        if r["status"] != "ok":
            print(f"  {r['set']}/{r['object']}: {r['status']}: {r['reason']}")
    summary = {}
    def member(r, name):  # "outside": every mesh but the default objects (the "other meshes")
        return name == "all" or r["set"].split("/")[0] == name or (name == "outside" and r["set"] != "default")

    for name in ["all", "outside", *SETS]:
        sel = [r for r in ok if member(r, name)]
        if not sel:
            continue
        dec = [r["decompose_cpu_s"] for r in sel]
        costs = [r for r in sel if r.get("trial_cost_vs_reference_parts") is not None]
        flagged = sum(r["representation"] == "parts" and not r["within_bound"] for r in sel)
        summary[name] = {
            "meshes": sum(1 for r in rows if member(r, name)),
            "accepted": len(sel), "within_bound": sum(r["within_bound"] for r in sel),
            "surface": sum(r["representation"] == "surface" for r in sel),
            "flagged_if_parts": sum(not r["within_bound"] for r in sel),
            "decompose_cpu_s_median": statistics.median(dec), "decompose_cpu_s_max": max(dec),
            "decompose_over_10_cpu_s": sum(x > 10 for x in dec),
            "coacd_stopped": sum(any(run["stopped"] for run in r.get("coacd_runs", [])) for r in sel),
            "volume_ratio_max": max(r["volume_ratio"] for r in sel),
            "volume_ratio_over_1.2": sum(r["volume_ratio"] > 1.2 for r in sel),
            "p99_mm_max": max(r["p99_mm"] for r in sel), "max_mm_max": max(r["max_mm"] for r in sel),
            "trial_cost_vs_reference_parts_max": max((r["trial_cost_vs_reference_parts"] for r in costs), default=None),
            "slowest_trial": max(costs, key=lambda r: r["trial_cpu_s"])["object"] if costs else None,
            "grasps": sum(r.get("grasps", 0) for r in sel if "labels_same_as_other" in r),
            "labels_same_as_other": sum(r.get("labels_same_as_other", 0) for r in sel),
            "grasps_within_bound": sum(r.get("grasps", 0) for r in sel if r["within_bound"] and "labels_same_as_other" in r),
            "flagged": flagged, "flagged_share": flagged / len(sel),
            "on_sdf_copy": sum(r.get("sdf_copy") is not None for r in sel),
            "surface_for_cost": sum(r.get("surface_for") == "cost" and r["representation"] == "surface" for r in sel),
            "labels_same_within_bound": sum(r.get("labels_same_as_other", 0) for r in sel if r["within_bound"]),
        }
    print(table([{"group": k, **v} for k, v in summary.items()],
                ["group", "meshes", "accepted", "within_bound", "surface", "decompose_cpu_s_median", "decompose_cpu_s_max",
                 "decompose_over_10_cpu_s", "volume_ratio_max", "p99_mm_max", "max_mm_max",
                 "trial_cost_vs_reference_parts_max", "slowest_trial", "grasps", "labels_same_as_other"]))
    p = cfg["decompose"]
    reference = None if ref is None else {"object": REFERENCE, "trial_cpu_s_parts": on(ref, "parts"),
                                          "trial_cpu_s_surface": on(ref, "surface")}
    if ref is not None and len(ok) > 1:  # the reference again, last: how far the machine's load moved it
        again = measure_one(ref["set"], REFERENCE, *next(it[2:] for it in items(["default"], Path(args.validation), [REFERENCE])),
                            cfg, gripper, args.grasps)
        reference["trial_cpu_s_parts_last"] = on(again, "parts")
    path = write_json("surface", {"rows": rows, "summary": summary, "reference": reference,
                                  "bound": {"p99_mm": p["max_p99_mm"], "max_mm": p["max_surface_mm"],
                                            "samples_each_way": p["distance_samples"]},
                                  "sdf_spacing_m": cfg["evaluate"]["sdf_spacing"], "gripper": GRIPPER}, args)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
