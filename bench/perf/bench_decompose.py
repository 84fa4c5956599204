"""decompose per default object: seconds (wall and CPU), parts, the surface distance of the parts'
union to the repaired mesh (mm), before (the CoACD settings this project used until the decompose
issue: threshold 0.05, at most 32 parts, resolution 1000, MCTS 40 iterations x 10 nodes x depth 2,
CoACD's automatic preprocessing, no convex first pass) and after (the config's settings); and the
evaluate labels' agreement between the two decompositions on the same grasps.

    python bench/bench_decompose.py [--objects ID ...] [--per-object 16] [--no-labels] [--reuse]

The grasps: each object goes through the pipeline's stage functions (import, repair, decimate,
sample, collide, cluster, with the config's settings and seeds) into
bench/out/decompose_objects/results/; of the representatives the evaluate stage picks (its seeded
choice), the first ``--per-object`` of each object and gripper are simulated with the config's evaluate settings, once with each decomposition
(agreement = share of grasps with the same success label). ``--reuse`` reuses those stores and the
"before" decompositions of an earlier run (bench/out/decompose_objects/before/); its seconds are
then the earlier run's.

``--smoke``: one object (``_common.SMOKE_OBJECT``) from ``_common.smoke_results()`` (its stores
and its small config; the "before" settings at that config's resolution and MCTS iterations), two
grasps per gripper, scratch under bench/out/smoke/decompose_objects/.

Single process. The machine is shared: CPU seconds (``process_time``, all threads of the process)
are the fairer figure when others load it; wall seconds are printed beside them. Prints tables and
writes bench/out/decompose.json.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import (OUT, SMOKE_OBJECT, SMOKE_OVERRIDES, parse, prepare_object, smoke_config,  # noqa: E402
                     smoke_results, table, write_json)

from graspfactory import seeds  # noqa: E402
from graspfactory.config import load_config  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.objects import read_manifest  # noqa: E402
from graspfactory.physics.decompose import decompose, surface_bound, union_distance, within_bound  # noqa: E402
from graspfactory.physics.external import external_object  # noqa: E402
from graspfactory.physics.protocol import per_gripper  # noqa: E402
from graspfactory.physics.stages import choose, evaluate_grasps  # noqa: E402
from graspfactory.stage import read_mesh  # noqa: E402
from graspfactory.store import read_arrays  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
WORK = OUT / "decompose_objects"
#: The decompose settings before this bench's issue (schema defaults then; CoACD's own defaults for
#: the keys the config did not have).
BEFORE = {"threshold": 0.05, "max_convex_hull": 32, "resolution": 1000, "mcts_iterations": 40, "mcts_nodes": 10,
          "mcts_max_depth": 2, "max_ch_vertex": 64, "preprocess_mode": "auto", "preprocess_resolution": 50,
          "merge": "coacd", "convex_first": False}


def timed_decompose(mesh, params, seed):
    w, c = time.perf_counter(), time.process_time()
    hulls = decompose(mesh, params, seed)
    return hulls, time.perf_counter() - w, time.process_time() - c


def main(argv: list[str] | None = None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--objects", nargs="*", default=None)
    ap.add_argument("--per-object", type=int, default=16, help="representatives per object and gripper for the labels")
    ap.add_argument("--no-labels", action="store_true")
    ap.add_argument("--reuse", action="store_true")
    args = parse(ap, argv, __file__)
    cfg, work, res = load_config(), WORK, WORK / "results"
    before_small = {}
    if args.smoke:  # one object's stores from the smoke results (kept: reuse), a coarse CoACD, 2 grasps
        cfg, work, res = smoke_config(), OUT / "smoke" / "decompose_objects", smoke_results()
        args.objects, args.per_object, args.reuse = [SMOKE_OBJECT], min(args.per_object, 2), True
        before_small = SMOKE_OVERRIDES["decompose"]
    after = cfg["decompose"]
    before = {**after, **BEFORE, **before_small}
    ids = [e.object_id for e in read_manifest(REPO / "data" / "objects" / "manifest.tsv")]
    ids = [i for i in ids if not args.objects or i in args.objects]
    rows, label_rows = [], []
    for oid in ids:
        prepare_object(REPO / "data" / "objects" / "manifest.tsv", oid, res, cfg, args.reuse, decompose=False)
        mesh = read_mesh(res / "objects" / oid / "repair.zarr")
        seed = seeds.int_seed_for(cfg["seed"], oid, "evaluate", "decompose")
        cache = work / "before" / f"{oid}.npz"
        if args.reuse and cache.exists() and not args.smoke:  # a smoke run decomposes every time
            z = np.load(cache)
            ends = z["ends"]
            old = np.split(z["vertices"], ends[:-1])
            old_wall, old_cpu = float(z["wall"]), float(z["cpu"])
        else:
            old, old_wall, old_cpu = timed_decompose(mesh, before, seed)
            cache.parent.mkdir(parents=True, exist_ok=True)
            np.savez(cache, vertices=np.concatenate(old), ends=np.cumsum([len(h) for h in old]), wall=old_wall, cpu=old_cpu)
        new, new_wall, new_cpu = timed_decompose(mesh, after, seed)
        rng = np.random.default_rng(0)
        d_old = union_distance(mesh, old, after["distance_samples"], rng)
        d_new = union_distance(mesh, new, after["distance_samples"], np.random.default_rng(0))
        bound = surface_bound(after)
        row = {"object": oid, "faces": len(mesh.faces), "diag_mm": 1000 * float(np.linalg.norm(mesh.extents)),
               "before_parts": len(old), "before_wall_s": old_wall, "before_cpu_s": old_cpu,
               "after_parts": len(new), "after_wall_s": new_wall, "after_cpu_s": new_cpu,
               "bound_p99_mm": bound["p99_mm"], "bound_max_mm": bound["hausdorff_mm"]}
        for tag, d in (("before", d_old), ("after", d_new)):
            row.update({f"{tag}_chamfer_mm": d["chamfer_mm"], f"{tag}_p95_mm": d["p95_mm"],
                        f"{tag}_p99_mm": d["p99_mm"], f"{tag}_hausdorff_mm": d["hausdorff_mm"],
                        f"{tag}_union_volume_ratio": d["union_volume_m3"] / float(mesh.volume),
                        f"{tag}_within_bound": within_bound(d, after)})
        rows.append(row)
        print(f"  {oid:16s} before {len(old):3d} parts {old_cpu:7.2f} cpu-s   after {len(new):3d} parts "
              f"{new_cpu:6.2f} cpu-s  chamfer {d_old['chamfer_mm']:.3f} -> {d_new['chamfer_mm']:.3f} mm", file=sys.stderr)
        if args.no_labels:
            continue
        params = cfg["evaluate"]
        for g in cfg["grippers"]:
            gripper = load_gripper(REPO / cfg["gripper_dir"] / g)
            d = res / "grasps" / g / oid
            # the representatives the evaluate stage would pick (its own seeded choice), the first
            # --per-object of them: a spread over the clusters, not only the largest
            reps = read_arrays(d / "clusters.zarr", ["representatives"])["representatives"]
            k = int(per_gripper(params, "max_grasps", g))
            reps = reps[choose(len(reps), k, seeds.rng_for(cfg["seed"], oid, "evaluate", g))][: args.per_object]
            gr = read_arrays(d / "collision_free.zarr", ["object_from_gripper", "width"])
            P, W = gr["object_from_gripper"][reps], gr["width"][reps]
            a = evaluate_grasps(external_object(mesh, old, params), gripper, P, W, params, workers=1)
            b = evaluate_grasps(external_object(mesh, new, params), gripper, P, W, params, workers=1)
            sa, sb = np.array([o.success for o in a]), np.array([o.success for o in b])
            label_rows.append({"object": oid, "gripper": g, "grasps": len(reps), "same": int((sa == sb).sum()),
                               "agreement": float((sa == sb).mean()) if len(reps) else None,
                               "before_success": int(sa.sum()), "after_success": int(sb.sum())})
            print(f"    {g:14s} {len(reps)} grasps, agreement {label_rows[-1]['agreement']}", file=sys.stderr)
    cols = ["object", "faces", "diag_mm", "before_parts", "before_cpu_s", "before_wall_s", "after_parts", "after_cpu_s",
            "after_wall_s", "before_chamfer_mm", "after_chamfer_mm", "after_p95_mm", "after_p99_mm", "after_hausdorff_mm",
            "after_within_bound"]
    print(table(rows, cols))
    summary = {}
    for tag in ("before", "after"):
        for unit in ("cpu_s", "wall_s"):
            xs = [r[f"{tag}_{unit}"] for r in rows]
            summary[f"{tag}_{unit}_median"] = statistics.median(xs)
            summary[f"{tag}_{unit}_max"] = max(xs)
        summary[f"{tag}_chamfer_mm_max"] = max(r[f"{tag}_chamfer_mm"] for r in rows)
        summary[f"{tag}_hausdorff_mm_max"] = max(r[f"{tag}_hausdorff_mm"] for r in rows)
        summary[f"{tag}_within_bound"] = sum(r[f"{tag}_within_bound"] for r in rows)
    summary["objects"] = len(rows)
    if label_rows:
        print()
        print(table(label_rows, list(label_rows[0])))
        n = sum(r["grasps"] for r in label_rows)
        summary["label_grasps"] = n
        summary["label_agreement"] = sum(r["same"] for r in label_rows) / n if n else None
        summary["label_agreement_min_object_gripper"] = min(r["agreement"] for r in label_rows if r["grasps"])
    print()
    print(json.dumps(summary, indent=1))
    print("json:", write_json("decompose", {"rows": rows, "labels": label_rows, "summary": summary,
                                            "before": before, "after": after, "per_object": args.per_object}, args))


if __name__ == "__main__":
    main()
