"""`graspfactory <stage>`: parses arguments, calls one function.

The Snakemake rules call these subcommands; they are usable alone as well. Stage parameters come
either as JSON (``--params``, what the rules pass: the validated config section) or from a config
file (``--config``, validated and filled with defaults).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys

from .errors import GraspFactoryError


def _params(args, section: str) -> tuple[dict, int]:
    from .config import load_config

    cfg = load_config(args.config) if args.config else load_config()
    params = json.loads(args.params) if args.params else cfg[section]
    seed = args.seed if args.seed is not None else cfg["seed"]
    return params, seed


def _stage_parser(sub, name: str, help: str, inputs: list[str], gripper: bool = False):
    p = sub.add_parser(name, help=help)
    p.add_argument("--object", required=True, help="object id")
    for i in inputs:
        p.add_argument(f"--{i}", required=True, help=f"input: {i}")
    if gripper:
        p.add_argument("--gripper", required=True, help="gripper folder (holding gripper.yaml)")
    p.add_argument("--out", required=True, help="output store (*.zarr)")
    p.add_argument("--params", help="stage parameters as JSON (the config section)")
    p.add_argument("--config", help="config file to take the parameters from instead")
    p.add_argument("--seed", type=int, help="config seed (default: the config's)")
    return p


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="graspfactory", description=__doc__.splitlines()[0])
    ap.add_argument("-v", "--verbose", action="store_true")
    sub = ap.add_subparsers(dest="command", required=True)

    m = sub.add_parser("manifest", help="write a manifest for a folder of meshes")
    m.add_argument("folder")
    m.add_argument("--units", required=True, help="m, cm, mm, in or metres per unit (STEP/glTF: auto)")
    m.add_argument("--out", default=None, help="manifest path (default: FOLDER/manifest.tsv)")
    m.add_argument("--source", default="")
    m.add_argument("--license", default="")

    i = sub.add_parser("import", help="import one object of a manifest (sha256, units, canonical mesh)")
    i.add_argument("--manifest", required=True)
    i.add_argument("--object", required=True)
    i.add_argument("--out", required=True)

    _stage_parser(sub, "repair", "watertight manifold repair (Huang et al. 2018)", ["mesh"])
    _stage_parser(sub, "decimate", "quadric decimation of the repaired mesh", ["mesh"])
    _stage_parser(sub, "sample", "antipodal ray-cone grasp sampling", ["repaired", "decimated"], gripper=True)
    _stage_parser(sub, "collide", "gripper-vs-object collision filter (python-fcl)",
                  ["candidates", "mesh"], gripper=True)
    _stage_parser(sub, "cluster", "SE(3) agglomerative clustering, representatives", ["grasps"],
                  gripper=True)

    _stage_parser(sub, "decompose", "convex decomposition for the simulator (CoACD)", ["mesh"])
    e = _stage_parser(sub, "evaluate", "physics evaluation in SAPIEN of the representatives",
                      ["clusters", "grasps", "convex", "mesh"], gripper=True)
    e.add_argument("--recording", required=True, help="the .rrd to write")
    e.add_argument("--threads", type=int, default=1, help="worker processes")

    a = sub.add_parser("audit", help="re-simulate one evaluated grasp, check its label, write its recording")
    a.add_argument("eval", help="an eval.zarr (results/grasps/<gripper>/<object>/eval.zarr, or evaluate-grasps' --out)")
    a.add_argument("grasp", type=int, help="row of the grasp in eval.zarr")
    a.add_argument("--gripper", help="gripper folder (default: data/grippers/<gripper of the store>)")
    a.add_argument("--trial", type=int, default=0,
                   help="which of the grasp's trials to replay (0, the default: the nominal one)")
    a.add_argument("--out", help="recording to write (default: <eval>.audit-<grasp>[-trial<k>].rrd)")
    a.add_argument("--view", action="store_true", help="open the rerun viewer (needs a display)")
    a.add_argument("--mesh", help="for an evaluate-grasps store: the mesh, if not where the store says")

    x = sub.add_parser("evaluate-grasps", help="evaluate any grasp set with the same protocol")
    x.add_argument("--grasps", required=True, help="our Zarr store, ACRONYM HDF5, or .npz with poses (n,4,4) [+ widths]")
    x.add_argument("--mesh", required=True, help="object mesh file")
    x.add_argument("--gripper", required=True, help="gripper folder")
    x.add_argument("--out", required=True, help="eval.zarr to write")
    x.add_argument("--units", default=None, help="mesh units: m, cm, mm, in, metres per unit or auto (STEP/glTF); required unless the "
                   "grasp file gives the scale (ACRONYM) or the mesh declares its unit")
    x.add_argument("--config", help="config file (evaluate, repair, decompose sections)")
    x.add_argument("--mass", type=float, help="object mass (kg), overrides the config")
    x.add_argument("--density", type=float, help="object density (kg/m^3): mass from volume")
    x.add_argument("--friction", type=float, help="friction, overrides the config")
    x.add_argument("--limit", type=int, help="evaluate only the first N grasps")
    x.add_argument("--threads", type=int, default=1)

    r = sub.add_parser("report", help="summarise every object's status (rejections with reasons)")
    r.add_argument("--out", required=True, help="TSV to write")
    r.add_argument("stores", nargs="+", help="the last store of each object (and gripper)")

    sp = sub.add_parser("split", help="train / val / test by object (stable when objects are added)")
    sp.add_argument("--manifest", required=True)
    sp.add_argument("--out", required=True, help="split table (TSV: object_id, split, key)")
    sp.add_argument("--lists", required=True, help="folder for train.txt, val.txt, test.txt")
    sp.add_argument("--params", help="the config's split section as JSON")
    sp.add_argument("--config")
    sp.add_argument("--seed", type=int)

    mg = sub.add_parser("merge", help="merge one gripper's per-object artifacts into the dataset store")
    mg.add_argument("--manifest", required=True, help="object manifest (the objects, in order)")
    mg.add_argument("--split", required=True, help="split table from `graspfactory split`")
    mg.add_argument("--results", required=True, help="the workflow's results folder")
    mg.add_argument("--gripper", required=True, help="gripper name")
    mg.add_argument("--out", required=True, help="dataset store (*.zarr)")
    mg.add_argument("--dataset-manifest", required=True, help="JSON listing every artifact with its sha256")
    mg.add_argument("--params", help="the config's dataset section as JSON")
    mg.add_argument("--full-config", help="the whole config as JSON, kept as provenance")
    mg.add_argument("--config")
    mg.add_argument("--seed", type=int)
    mg.add_argument("--threads", type=int, default=1)

    st = sub.add_parser("stats", help="per-object and dataset statistics and plots of a merged dataset")
    st.add_argument("--dataset", required=True)
    st.add_argument("--out-dir", required=True)
    st.add_argument("--params", help="the config's stats section as JSON")
    st.add_argument("--config")
    st.add_argument("--seed", type=int)

    mm = sub.add_parser("mesh-metrics", help="triangles, vertices, edge-length mean/std of meshes (for overlays)")
    mm.add_argument("files", nargs="+", help="mesh files, or ACRONYM .h5 grasp files (their mesh at their scale)")
    mm.add_argument("--scale", type=float, help="metres per mesh unit: required for meshes that do not declare their unit "
                    "(STL, OBJ, PLY, OFF); ACRONYM files give their own")
    mm.add_argument("--out", required=True, help="TSV to write")

    df = sub.add_parser("diff", help="which objects and grasps changed between two datasets")
    df.add_argument("a", help="a dataset folder (results/dataset), store (*.zarr) or manifest (*.manifest.json)")
    df.add_argument("b")
    df.add_argument("--json", action="store_true", help="print the full comparison as JSON")

    ae = sub.add_parser("acronym-export", help="write a dataset in ACRONYM's HDF5 layout (one file per object)")
    ae.add_argument("dataset", help="dataset store (*.zarr)")
    ae.add_argument("--out", required=True, help="folder for grasps/*.h5 and meshes/*.obj")
    ae.add_argument("--gripper", required=True, help="gripper folder (its ACRONYM frame is in gripper.yaml)")
    ae.add_argument("--objects", nargs="*", help="only these objects")
    ae.add_argument("--all-grasps", action="store_true",
                    help="also the collision-free grasps that were not simulated (labelled 0)")

    ai = sub.add_parser("acronym-import", help="read ACRONYM HDF5 grasp files into a dataset store")
    ai.add_argument("files", nargs="+", help="ACRONYM .h5 files (object/file relative to the file's parent folder)")
    ai.add_argument("--out", required=True, help="dataset store (*.zarr)")
    ai.add_argument("--gripper", required=True, help="gripper folder (its ACRONYM frame is in gripper.yaml)")
    ai.add_argument("--split", help="split table; default: every object in train")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    try:
        return _dispatch(args)
    except GraspFactoryError as e:
        print(f"graspfactory: error: {e}", file=sys.stderr)
        return 1


def _dispatch(args) -> int:
    c = args.command
    if c == "manifest":
        from pathlib import Path

        from .objects import write_manifest

        out = args.out or str(Path(args.folder) / "manifest.tsv")
        n = write_manifest(args.folder, out, args.units, args.source, args.license)
        print(f"wrote {n} objects to {out}")
        return 0 if n else 1
    if c == "import":
        from .mesh.stages import run_import

        run_import(args.manifest, args.object, args.out)
        return 0
    if c == "repair":
        from .mesh.stages import run_repair

        params, seed = _params(args, "repair")
        run_repair(args.mesh, args.object, args.out, params, seed)
        return 0
    if c == "decimate":
        from .mesh.stages import run_decimate

        params, seed = _params(args, "decimate")
        run_decimate(args.mesh, args.object, args.out, params, seed)
        return 0
    if c == "sample":
        from .grasps.stages import run_sample

        params, seed = _params(args, "sample")
        run_sample(args.repaired, args.decimated, args.gripper, args.object, args.out, params, seed)
        return 0
    if c == "collide":
        from .grasps.stages import run_collide

        params, seed = _params(args, "collide")
        run_collide(args.candidates, args.mesh, args.gripper, args.object, args.out, params, seed)
        return 0
    if c == "cluster":
        from .grasps.stages import run_cluster

        params, seed = _params(args, "cluster")
        run_cluster(args.grasps, args.gripper, args.object, args.out, params, seed)
        return 0
    if c == "decompose":
        from .physics.stages import run_decompose

        params, seed = _params(args, "decompose")
        run_decompose(args.mesh, args.object, args.out, params, seed)
        return 0
    if c == "evaluate":
        from .physics.stages import run_evaluate

        params, seed = _params(args, "evaluate")
        run_evaluate(args.clusters, args.grasps, args.convex, args.mesh, args.gripper, args.object, args.out,
                     args.recording, params, seed, args.threads)
        return 0
    if c == "audit":
        from .physics.audit import audit

        result = audit(args.eval, args.grasp, args.gripper, args.out, args.view, args.mesh, args.trial)
        print(result.message)
        return 0 if result.same else 1
    if c == "evaluate-grasps":
        from .physics.external import evaluate_external

        summary = evaluate_external(grasps=args.grasps, mesh=args.mesh, gripper=args.gripper, out=args.out,
                                    units=args.units, config=args.config, mass=args.mass, density=args.density,
                                    friction=args.friction, limit=args.limit, threads=args.threads)
        print(json.dumps(summary, indent=1))
        return 0
    if c == "report":
        from .report import write_report

        rows = write_report(args.stores, args.out)
        rejected = sum(r["status"] != "ok" for r in rows)
        print(f"{len(rows)} entries, {rejected} rejected; see {args.out}")
        return 0
    return _dispatch_dataset(args)


def _dispatch_dataset(args) -> int:
    c = args.command
    if c == "split":
        from .dataset.split import write_split
        from .objects import read_manifest

        params, seed = _params(args, "split")
        ids = [e.object_id for e in read_manifest(args.manifest)]
        counts = write_split(ids, params["fractions"], seed, args.out, args.lists)
        print(json.dumps(counts))
        return 0
    if c == "merge":
        from .dataset.merge import merge
        from .objects import read_manifest

        params, _ = _params(args, "dataset")
        ids = [e.object_id for e in read_manifest(args.manifest)]
        config = json.loads(args.full_config) if args.full_config else None
        record = merge(args.results, args.gripper, ids, args.split, args.out, args.dataset_manifest, params,
                       config, args.threads)
        print(json.dumps(record, indent=1))
        return 0
    if c == "stats":
        from .dataset.stats import run_stats

        params, seed = _params(args, "stats")
        s = run_stats(args.dataset, args.out_dir, params, seed)
        print(json.dumps({k: s[k] for k in ("objects", "rejected", "evaluated", "successes", "success_rate")}))
        return 0
    if c == "mesh-metrics":
        from .dataset.stats import METRICS, mesh_metrics_rows, write_tsv

        rows = mesh_metrics_rows(args.files, args.scale)
        write_tsv(args.out, rows, ("file",) + METRICS)
        print(f"wrote {len(rows)} meshes to {args.out}")
        return 0
    if c == "diff":
        from .dataset.diff import diff_datasets, format_diff

        d = diff_datasets(args.a, args.b)
        print(json.dumps(d, indent=1, sort_keys=True) if args.json else format_diff(d))
        return 0 if d["identical"] else 1
    if c == "acronym-export":
        from .dataset.acronym import export_acronym

        files = export_acronym(args.dataset, args.out, args.gripper, args.objects, args.all_grasps)
        print(f"wrote {len(files)} ACRONYM files under {args.out}")
        return 0
    if c == "acronym-import":
        from .dataset.acronym import import_acronym

        record = import_acronym(args.files, args.out, args.gripper, args.split)
        print(json.dumps(record, indent=1))
        return 0
    raise AssertionError(c)


if __name__ == "__main__":
    sys.exit(main())
