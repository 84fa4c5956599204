"""graspfactory: CAD meshes to simulated 6-DoF parallel-jaw grasp datasets, and tools to score any grasp set.

Your commands: write a manifest of your meshes (manifest), evaluate any grasp set on a mesh with the
dataset's physics protocol (evaluate-grasps), replay one evaluated grasp and check its label
(audit), draw a recorded grasp's frames (frames), draw an object's evaluated grasps (show), and read, compare and exchange datasets (report,
diff, stats, mesh-metrics, acronym-export, acronym-import). The Snakemake workflow builds the dataset itself; the stages its
rules run, one object per call, are under `graspfactory stage <name>`. Score a grasp generator, or
its predictions, on a dataset's split with the dataset's own protocol (benchmark), and train the
learned baseline generator on a split (train). Generate a
folder of parametric industrial parts and their manifest, with no download (make-parts).

A gripper is its folder (holding gripper.yaml) or the name of a built-in one (franka_panda,
robotiq_2f85). Stage parameters come as JSON (--params, the validated config section the rules
pass) or from a config file (--config, validated and filled with defaults).

This module is the only place that turns the package's errors into messages and exit codes.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import warnings

from .errors import GraspFactoryError

# SAPIEN looks for a system libvulkan when it is imported and, finding none, warns that it uses the
# one it ships. Its physics (all this package runs in it) runs on the CPU and needs no Vulkan, so
# the notice says nothing a user could act on: exactly that warning is ignored.
warnings.filterwarnings("ignore", message="Failed to find system libvulkan", category=UserWarning)

#: exit codes (0, 1, 2 as diff(1) uses them; also in --help)
EXIT_OK, EXIT_DIFFERENT, EXIT_ERROR = 0, 1, 2
EXIT_CODES = """exit codes:
  0  done (audit: the stored label reproduced; diff: the datasets are the same)
  1  done, and the answer is no: audit re-simulated another outcome than the stored one, diff
     found changes, manifest found no meshes
  2  nothing done: a wrong command line, a config that breaks its schema (the message names the
     key and the constraint), an input that cannot be used as it is, or a stage that failed"""

GRIPPER_HELP = "gripper: its folder (holding gripper.yaml) or a built-in gripper's name (franka_panda, robotiq_2f85)"
THREADS_HELP = "worker processes (the labels do not depend on it; default: %(default)s)"
#: the stages the workflow's rules run, under `graspfactory stage`
STAGES = ("import", "repair", "decimate", "sample", "collide", "cluster", "decompose", "evaluate", "split", "merge")


def _version() -> str:
    from . import __version__

    return __version__


def _params(args, section: str) -> tuple[dict, int]:
    """The section's settings and the seed: ``--params`` and ``--seed`` as the rules pass them (the
    Snakefile has validated the config and filled its defaults), else from ``--config`` or the
    defaults. The config is read only where one of the two is missing: validating it took about
    0.4 CPU-s, a quarter of a light stage's job."""
    params = json.loads(args.params) if args.params else None
    seed = getattr(args, "seed", None)
    if params is None or seed is None:
        from .config import load_config

        cfg = load_config(args.config) if args.config else load_config()
        params = cfg[section] if params is None else params
        seed = cfg["seed"] if seed is None else seed
    return params, seed


def _gripper(name_or_folder: str):
    from .grippers import find_gripper

    return str(find_gripper(name_or_folder))


def _png_size(text: str) -> tuple[int, int]:
    """A PNG's ``--size`` WIDTHxHEIGHT in pixels, or an InputError saying what to give."""
    from .errors import InputError

    parts = text.lower().split("x")
    if len(parts) != 2 or not all(v.isdigit() and int(v) > 0 for v in parts):
        raise InputError(f"--size {text!r}: WIDTHxHEIGHT in pixels, e.g. 1200x900")
    return int(parts[0]), int(parts[1])


def _config_args(p, section: str, seed: bool = True):
    p.add_argument("--params", help=f"the config's {section} section as JSON (what the rules pass)")
    p.add_argument("--config", help=f"config file to take the {section} section from instead (default: the defaults)")
    if seed:
        p.add_argument("--seed", type=int, help="the config's seed (default: the config's)")


def _stage_parser(sub, name: str, help: str, inputs: dict[str, str], gripper: bool = False):
    p = sub.add_parser(name, help=help, description=help)
    p.add_argument("--object", required=True, help="object id (the manifest's object_id)")
    for i, what in inputs.items():
        p.add_argument(f"--{i}", required=True, help=f"input: {what}")
    if gripper:
        p.add_argument("--gripper", required=True, help=GRIPPER_HELP)
    p.add_argument("--out", required=True, help="output store (*.zarr)")
    _config_args(p, name)
    return p


def _stage_parsers(stage) -> None:
    sub = stage.add_subparsers(dest="stage", required=True, metavar="<name>")
    i = sub.add_parser("import", help="import one object of a manifest (sha256, units, canonical mesh)")
    i.add_argument("--manifest", required=True, help="object manifest (TSV)")
    i.add_argument("--object", required=True, help="object id (the manifest's object_id)")
    i.add_argument("--out", required=True, help="output store (*.zarr)")

    _stage_parser(sub, "repair", "watertight manifold repair (Huang et al. 2018)", {"mesh": "import store"})
    _stage_parser(sub, "decimate", "quadric decimation of the repaired mesh", {"mesh": "repair store"})
    _stage_parser(sub, "sample", "antipodal ray-cone grasp sampling",
                  {"repaired": "repair store", "decimated": "decimate store"}, gripper=True)
    _stage_parser(sub, "collide", "gripper-vs-object collision filter (python-fcl)",
                  {"candidates": "candidates store (sample)", "mesh": "repair store"}, gripper=True)
    _stage_parser(sub, "cluster", "SE(3) agglomerative clustering, representatives",
                  {"grasps": "collision_free store (collide)"}, gripper=True)
    _stage_parser(sub, "decompose", "convex decomposition for the simulator (CoACD)", {"mesh": "repair store"})
    e = _stage_parser(sub, "evaluate", "physics evaluation of the representatives by the protocol, in the engine the "
                      "config's evaluate.engine names",
                      {"clusters": "clusters store (cluster)", "grasps": "collision_free store (collide)",
                       "convex": "convex store (decompose)", "mesh": "repair store"}, gripper=True)
    e.add_argument("--out-recording", required=True, help="recording (.rrd) to write")
    e.add_argument("--threads", type=int, default=1, help=THREADS_HELP)

    sp = sub.add_parser("split", help="train / val / test by object, or by the manifest's group where it gives one "
                        "(stable when objects are added)")
    sp.add_argument("--manifest", required=True, help="object manifest (TSV)")
    sp.add_argument("--out", required=True, help="split table to write (TSV: object_id, split, key[, group])")
    sp.add_argument("--out-lists", required=True, help="folder to write train.txt, val.txt, test.txt in")
    _config_args(sp, "split")

    mg = sub.add_parser("merge", help="merge one gripper's per-object artifacts into the dataset store")
    mg.add_argument("--manifest", required=True, help="object manifest (the objects, in order)")
    mg.add_argument("--split", required=True, help="split table from `graspfactory stage split`")
    mg.add_argument("--results", required=True, help="the workflow's results folder")
    mg.add_argument("--gripper", required=True, help=GRIPPER_HELP)
    mg.add_argument("--out", required=True, help="dataset store (*.zarr)")
    mg.add_argument("--out-manifest", required=True, help="JSON to write, listing every artifact with its sha256")
    mg.add_argument("--full-config", help="the whole config as JSON, kept as provenance")
    mg.add_argument("--threads", type=int, default=1, help=THREADS_HELP)
    _config_args(mg, "dataset")


def build_parser() -> argparse.ArgumentParser:
    doc = __doc__.split("\n\nThis module")[0]
    ap = argparse.ArgumentParser(prog="graspfactory", description=doc, epilog=EXIT_CODES,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    ap.add_argument("--version", action="version", version=f"graspfactory {_version()}")
    sub = ap.add_subparsers(dest="command", required=True, metavar="<command>")

    def command(name: str, help: str):
        return sub.add_parser(name, help=help, description=help, epilog=EXIT_CODES,
                              formatter_class=argparse.RawDescriptionHelpFormatter)

    m = command("manifest", "write a manifest for a folder of meshes")
    m.add_argument("folder", help="folder of mesh files (OBJ, STL, PLY, OFF, GLB/GLTF, STEP; searched recursively)")
    m.add_argument("--units", required=True, help="m, cm, mm, in or metres per unit (STEP/glTF: auto)")
    m.add_argument("--out", default=None, help="manifest to write (default: FOLDER/manifest.tsv)")
    m.add_argument("--source", default="", help="where the meshes come from (the manifest's source column)")
    m.add_argument("--license", default="", help="the meshes' license (the manifest's license column)")

    x = command("evaluate-grasps", "evaluate any grasp set on a mesh with the dataset's protocol")
    x.add_argument("--grasps", required=True, help="our Zarr store, ACRONYM HDF5, or .npz with poses (n,4,4) [+ widths]")
    x.add_argument("--mesh", required=True, help="object mesh file")
    x.add_argument("--gripper", required=True, help=GRIPPER_HELP)
    x.add_argument("--out", required=True, help="eval store to write (*.zarr)")
    x.add_argument("--units", default=None, help="mesh units: m, cm, mm, in, metres per unit or auto (STEP/glTF); required "
                   "unless the grasp file gives the scale (ACRONYM) or the mesh declares its unit")
    x.add_argument("--config", help="config file (its evaluate, repair and decompose sections; default: the defaults)")
    x.add_argument("--mass", type=float, help="object mass (kg), overrides the config")
    x.add_argument("--density", type=float, help="object density (kg/m^3): mass from volume")
    x.add_argument("--friction", type=float, help="friction, overrides the config")
    x.add_argument("--limit", type=int, help="evaluate only the first N grasps")
    x.add_argument("--threads", type=int, default=1, help=THREADS_HELP)

    a = command("audit", "re-simulate one evaluated grasp, check its label, write its recording")
    a.add_argument("eval", help="an eval store (results/grasps/<gripper>/<object>/eval.zarr, or evaluate-grasps' --out)")
    a.add_argument("grasp", type=int, help="row of the grasp in the eval store")
    a.add_argument("--gripper", help=GRIPPER_HELP + " (default: the built-in gripper the store names)")
    a.add_argument("--trial", type=int, default=0,
                   help="which of the grasp's trials to replay (0, the default: the nominal one)")
    a.add_argument("--out", help="recording to write (default: <eval>.audit-<grasp>[-trial<k>].rrd)")
    a.add_argument("--view", action="store_true", help="open the rerun viewer (needs a display)")
    a.add_argument("--mesh", help="for an evaluate-grasps store: the mesh, if not where the store says")

    fr = command("frames", "draw frames of one grasp in a recording (evaluate's eval.rrd or audit's) as one PNG: "
                 "the object and the hand where the simulation put them")
    fr.add_argument("recording", help="a recording (.rrd) written by evaluate or audit")
    fr.add_argument("grasp", type=int, help="the grasp's index in the recording (its 'grasp' timeline)")
    fr.add_argument("--out", help="PNG to write (default: <recording>.grasp-<grasp>.png)")
    fr.add_argument("--count", type=int, default=6, help="frames, evenly spaced in time (default: %(default)s)")
    fr.add_argument("--size", default="1500x1000", help="the PNG's size in pixels, WIDTHxHEIGHT (default: %(default)s)")
    fr.add_argument("--camera", nargs=2, type=float, default=[-60.0, 25.0], metavar=("AZIMUTH", "ELEVATION"),
                    help="view direction in degrees, about the world's +z from +x and above its x-y plane (default: -60 25)")

    sh = command("show", "draw one object's evaluated grasps for one gripper (each as the gripper's outline, coloured by "
                 "its success probability): a rerun recording, a GLB and a PNG")
    sh.add_argument("eval", nargs="+", help="eval stores (results/grasps/<gripper>/<object>/eval.zarr, or evaluate-grasps' "
                    "--out); one set of files for each")
    sh.add_argument("--out", help="folder to write <gripper>/<object>.{rrd,glb,png} in (default: beside each store, "
                    "<eval>.show.{rrd,glb,png})")
    sh.add_argument("--label", choices=("all", "success", "failure"), default="all",
                    help="which grasps by their label (default: %(default)s)")
    sh.add_argument("--failure", action="append", default=[], metavar="REASON",
                    help="only the failures for this reason (initial_collision, no_contact, lost, slipped, unstable); "
                    "repeat for several")
    sh.add_argument("--limit", type=int, help="draw only the first N grasps selected")
    sh.add_argument("--formats", nargs="+", choices=("rrd", "glb", "png"), default=["rrd", "glb", "png"],
                    help="which files to write (default: all three)")
    sh.add_argument("--size", default="1200x900", help="the PNG's size in pixels, WIDTHxHEIGHT (default: %(default)s)")
    sh.add_argument("--camera", nargs=2, type=float, default=[-60.0, 25.0], metavar=("AZIMUTH", "ELEVATION"),
                    help="the PNG's view direction in degrees, about the object's +z from +x and above its x-y plane "
                    "(default: -60 25)")
    sh.add_argument("--gripper", help=GRIPPER_HELP + " (default: the built-in gripper the store names)")
    sh.add_argument("--mesh", help="the object's mesh, if not where the store says (a mesh store, or for an "
                    "evaluate-grasps store its mesh file)")

    r = command("report", "summarise every object's status (rejections with reasons)")
    r.add_argument("--out", required=True, help="TSV to write")
    r.add_argument("stores", nargs="*", help="the last store of each object (and gripper); or, instead, --manifest")
    r.add_argument("--manifest", help="every object of this manifest: its eval store for each --gripper-name under --results")
    r.add_argument("--results", default="results", help="the workflow's results folder (with --manifest)")
    r.add_argument("--gripper-name", dest="grippers", action="append", default=[],
                   help="a gripper's folder name under results/grasps/ (with --manifest); once per gripper")

    df = command("diff", "which objects and grasps changed between two datasets")
    df.add_argument("a", help="the dataset before: a folder (results/dataset), store (*.zarr) or manifest (*.manifest.json)")
    df.add_argument("b", help="the dataset after, the same kinds")
    df.add_argument("--json", action="store_true", help="print the full comparison as JSON")

    st = command("stats", "per-object and dataset statistics and plots of a merged dataset")
    st.add_argument("--dataset", required=True, help="dataset store (*.zarr)")
    st.add_argument("--out", required=True, help="folder to write objects.tsv, summary.json and the plots in")
    _config_args(st, "stats")

    mm = command("mesh-metrics", "triangles, vertices, edge-length mean/std of meshes (for overlays)")
    mm.add_argument("files", nargs="+", help="mesh files, or ACRONYM .h5 grasp files (their mesh at their scale)")
    mm.add_argument("--scale", type=float, help="metres per mesh unit: required for meshes that do not declare their unit "
                    "(STL, OBJ, PLY, OFF); ACRONYM files give their own")
    mm.add_argument("--out", required=True, help="TSV to write")

    ae = command("acronym-export", "write a dataset in ACRONYM's HDF5 layout (one file per object)")
    ae.add_argument("dataset", help="dataset store (*.zarr)")
    ae.add_argument("--out", required=True, help="folder to write grasps/, meshes/ (and sdf/) in")
    ae.add_argument("--gripper", required=True, help=GRIPPER_HELP + "; its ACRONYM frame is in gripper.yaml")
    ae.add_argument("--objects", nargs="*", help="only these objects")
    ae.add_argument("--all-grasps", action="store_true",
                    help="also the collision-free grasps that were not simulated (labelled 0)")
    ae.add_argument("--layout", choices=("flat", "classes"), default="flat",
                    help="flat: grasps/<id>.h5, meshes/<id>.obj; classes: SE(3)-DiffusionFields' layout, "
                    "grasps/<Class>/, meshes/<Class>/ and the SDF files sdf/<Class>/<id>.json, the class from "
                    "the manifest's class column (GraspFactory where none) (default: %(default)s)")
    ae.add_argument("--splits", nargs="+", choices=("train", "val", "test"),
                    help="the splits to export (default: all for flat, train and val for classes)")
    ae.add_argument("--sdf-points", type=int,
                    help="classes: SDF query points per object (default: the 200000 SE(3)-DiF's script asks for)")
    ae.add_argument("--pcl-points", type=int,
                    help="classes: surface points per object in the SDF file's pcl (default: 100000)")

    ai = command("acronym-import", "read ACRONYM HDF5 grasp files into a dataset store")
    ai.add_argument("files", nargs="+", help="ACRONYM .h5 files (object/file relative to the file's parent folder)")
    ai.add_argument("--out", required=True, help="dataset store (*.zarr)")
    ai.add_argument("--gripper", required=True, help=GRIPPER_HELP + "; its ACRONYM frame is in gripper.yaml")
    ai.add_argument("--split", help="split table; default: every object in train")

    _benchmark_parser(command)
    bt = command("benchmark-table", "the tables of several benchmarks side by side (each folder's benchmark.json, "
                 "as graspfactory benchmark wrote it), as markdown")
    bt.add_argument("results", nargs="+", help="folders holding benchmark.json, in the tables' order")
    bt.add_argument("--labels", nargs="+", help="a name for each folder's column (default: its generator's entry point)")
    bt.add_argument("--out", help="markdown file to write (default: standard output)")
    _train_parser(command)
    _make_parts_parser(command)

    s = command("stage", "the workflow's stages, one object per call (what the Snakemake rules run)")
    _stage_parsers(s)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    try:
        return _dispatch(args)
    except (GraspFactoryError, OSError) as e:  # a ConfigError's message is one line: the key and the constraint
        print(f"graspfactory: error: {e}", file=sys.stderr)
        return EXIT_ERROR


def _dispatch(args) -> int:
    c = args.command
    if c == "stage":
        return _dispatch_stage(args)
    if c == "manifest":
        from pathlib import Path

        from .objects import write_manifest

        out = args.out or str(Path(args.folder) / "manifest.tsv")
        n = write_manifest(args.folder, out, args.units, args.source, args.license)
        print(f"wrote {n} objects to {out}")
        return EXIT_OK if n else EXIT_DIFFERENT
    if c == "audit":
        from .physics.audit import audit

        gripper = _gripper(args.gripper) if args.gripper else None
        result = audit(args.eval, args.grasp, gripper, args.out, args.view, args.mesh, args.trial)
        print(result.message)
        return EXIT_OK if result.same else EXIT_DIFFERENT
    if c == "frames":
        from pathlib import Path

        from .dataset.show import write_frames_png
        from .physics.record import read_recording

        out = args.out or str(Path(args.recording).with_suffix("")) + f".grasp-{args.grasp}.png"
        path = write_frames_png(out, read_recording(args.recording), args.grasp, args.count,
                                _png_size(args.size), tuple(args.camera))
        print(f"wrote {path}")
        return EXIT_OK
    if c == "evaluate-grasps":
        from .physics.external import evaluate_external

        summary = evaluate_external(grasps=args.grasps, mesh=args.mesh, gripper=_gripper(args.gripper), out=args.out,
                                    units=args.units, config=args.config, mass=args.mass, density=args.density,
                                    friction=args.friction, limit=args.limit, threads=args.threads)
        print(json.dumps(summary, indent=1))
        return EXIT_OK
    if c == "show":
        from .dataset.show import show

        size = _png_size(args.size)
        gripper = _gripper(args.gripper) if args.gripper else None
        for store in args.eval:
            result = show(store, args.out, args.label, args.failure, args.limit, gripper, args.mesh,
                          tuple(args.formats), size, tuple(args.camera))
            print(result.message)
        return EXIT_OK
    if c == "report":
        from .errors import InputError
        from .report import write_report

        stores = list(args.stores)
        if args.manifest:
            from .dataset.merge import artifact_paths
            from .objects import read_manifest

            if not args.grippers:
                raise InputError("report: --manifest needs at least one --gripper-name")
            objects = [e.object_id for e in read_manifest(args.manifest)]
            stores += [artifact_paths(args.results, g, oid)["eval"] for g in args.grippers for oid in objects]
        if not stores:
            raise InputError("report: no store given (list them, or give --manifest with --gripper-name)")
        rows = write_report(stores, args.out)
        rejected = sum(r["status"] != "ok" for r in rows)
        print(f"{len(rows)} entries, {rejected} rejected; see {args.out}")
        return EXIT_OK
    if c == "stats":
        from .dataset.stats import run_stats

        params, seed = _params(args, "stats")
        s = run_stats(args.dataset, args.out, params, seed)
        print(json.dumps({k: s[k] for k in ("objects", "rejected", "evaluated", "successes", "success_rate")}))
        return EXIT_OK
    if c == "mesh-metrics":
        from .dataset.stats import METRICS, mesh_metrics_rows, write_tsv

        rows = mesh_metrics_rows(args.files, args.scale)
        write_tsv(args.out, rows, ("file",) + METRICS)
        print(f"wrote {len(rows)} meshes to {args.out}")
        return EXIT_OK
    if c == "diff":
        from .dataset.diff import diff_datasets, format_diff

        d = diff_datasets(args.a, args.b)
        print(json.dumps(d, indent=1, sort_keys=True) if args.json else format_diff(d))
        return EXIT_OK if d["identical"] else EXIT_DIFFERENT
    if c == "acronym-export":
        from .dataset.acronym import export_acronym

        files = export_acronym(args.dataset, args.out, _gripper(args.gripper), args.objects, args.all_grasps,
                               args.layout, args.splits, args.sdf_points, args.pcl_points)
        print(f"wrote {len(files)} ACRONYM files under {args.out}")
        return EXIT_OK
    if c == "acronym-import":
        from .dataset.acronym import import_acronym

        record = import_acronym(args.files, args.out, _gripper(args.gripper), args.split)
        print(json.dumps(record, indent=1))
        return EXIT_OK
    if c == "benchmark":
        return _dispatch_benchmark(args)
    if c == "benchmark-table":
        return _dispatch_benchmark_table(args)
    if c == "train":
        return _dispatch_train(args)
    if c == "make-parts":
        return _dispatch_make_parts(args)
    raise AssertionError(c)


def _dispatch_stage(args) -> int:
    c = args.stage
    if c == "import":
        from .mesh.stages import run_import

        run_import(args.manifest, args.object, args.out)
        return EXIT_OK
    if c in ("repair", "decimate"):
        from .mesh.stages import run_decimate, run_repair

        params, seed = _params(args, c)
        (run_repair if c == "repair" else run_decimate)(args.mesh, args.object, args.out, params, seed)
        return EXIT_OK
    if c == "sample":
        from .grasps.stages import run_sample

        params, seed = _params(args, "sample")
        run_sample(args.repaired, args.decimated, _gripper(args.gripper), args.object, args.out, params, seed)
        return EXIT_OK
    if c == "collide":
        from .grasps.stages import run_collide

        params, seed = _params(args, "collide")
        run_collide(args.candidates, args.mesh, _gripper(args.gripper), args.object, args.out, params, seed)
        return EXIT_OK
    if c == "cluster":
        from .grasps.stages import run_cluster

        params, seed = _params(args, "cluster")
        run_cluster(args.grasps, _gripper(args.gripper), args.object, args.out, params, seed)
        return EXIT_OK
    if c == "decompose":
        from .physics.stages import run_decompose

        params, seed = _params(args, "decompose")
        run_decompose(args.mesh, args.object, args.out, params, seed)
        return EXIT_OK
    if c == "evaluate":
        from .physics.stages import run_evaluate

        params, seed = _params(args, "evaluate")
        run_evaluate(args.clusters, args.grasps, args.convex, args.mesh, _gripper(args.gripper), args.object, args.out,
                     args.out_recording, params, seed, args.threads)
        return EXIT_OK
    if c == "split":
        from .dataset.split import write_split
        from .objects import read_manifest

        params, seed = _params(args, "split")
        entries = read_manifest(args.manifest)
        counts = write_split([e.object_id for e in entries], params["fractions"], seed, args.out, args.out_lists,
                             {e.object_id: e.group for e in entries if e.group})
        print(json.dumps(counts))
        return EXIT_OK
    if c == "merge":
        from .dataset.merge import merge
        from .grippers import load_gripper
        from .objects import read_manifest

        params, _ = _params(args, "dataset")
        entries = read_manifest(args.manifest)
        ids = [e.object_id for e in entries]
        config = json.loads(args.full_config) if args.full_config else None
        gripper = load_gripper(_gripper(args.gripper)).name
        record = merge(args.results, gripper, ids, args.split, args.out, args.out_manifest, params, config,
                       args.threads, {e.object_id: e.object_class for e in entries})
        print(json.dumps(record, indent=1))
        return EXIT_OK
    raise AssertionError(c)


# --- graspfactory benchmark -------------------------------------------------------------------------

def _benchmark_parser(command) -> None:
    from .benchmark import DEFAULT_GRASPS, DEFAULT_POINTS, DEFAULT_SEEDS  # constants only: no numpy here

    b = command("benchmark", "score a grasp generator, or its predictions, on a dataset's split with the dataset's "
                "own protocol and settings: success rate with its Wilson interval, collisions, coverage, EMD")
    b.add_argument("dataset", help="dataset store (*.zarr); its config gives every setting")
    b.add_argument("--split", choices=("train", "val", "test"), default="test",
                   help="whose objects to score (default: %(default)s)")
    b.add_argument("--gripper", required=True, help=GRIPPER_HELP + "; the dataset's own")
    src = b.add_mutually_exclusive_group(required=True)
    src.add_argument("--predictions", help="folder of predictions, <seed>/<object_id>.<npz|npy|h5|hdf5|zarr> "
                     "(the formats evaluate-grasps reads)")
    src.add_argument("--generator", help="a generator's entry point, module:function or path/to/file.py:function, "
                     "called as generate(points, n, seed[, mesh=, gripper=, config=, object_id=]) -> (poses, "
                     "widths or None); e.g. graspfactory.benchmark.baselines:prior")
    b.add_argument("--grasps", type=int, default=DEFAULT_GRASPS,
                   help="grasps scored per object and seed: the first N (default: %(default)s)")
    b.add_argument("--seeds", type=int, nargs="+", default=list(DEFAULT_SEEDS),
                   help=f"the generator's seeds, two or more (default: {' '.join(map(str, DEFAULT_SEEDS))})")
    b.add_argument("--objects", nargs="+", help="only these objects of the split")
    b.add_argument("--points", type=int, default=DEFAULT_POINTS,
                   help="--generator: surface points per object it is given (default: %(default)s)")
    b.add_argument("--out", required=True, help="folder to write benchmark.json, benchmark.md and the eval stores in")
    b.add_argument("--threads", type=int, default=1, help=THREADS_HELP)


def _dispatch_benchmark(args) -> int:
    from .benchmark.run import run_benchmark

    result = run_benchmark(args.dataset, args.gripper, args.out, split=args.split, predictions=args.predictions,
                           generator=args.generator, grasps=args.grasps, seeds_=args.seeds, objects=args.objects,
                           threads=args.threads, points=args.points)
    o = result["overall"]
    for oid, r in result["objects"].items():
        if r["status"] != "ok":
            print(f"graspfactory: benchmark: object {oid!r} not scored: {r['reason']}", file=sys.stderr)
    if not o["objects"]:
        print(f"graspfactory: error: benchmark: no object could be scored; see {args.out}/benchmark.json",
              file=sys.stderr)
        return EXIT_ERROR
    print(json.dumps({k: o[k] for k in ("objects", "failed", "success_rate", "wilson95", "collision_rate",
                                        "coverage", "emd")}))
    return EXIT_OK


def _dispatch_benchmark_table(args) -> int:
    from .benchmark.table import markdown
    from .store import write_atomic

    results = []
    for d in args.results:
        f = os.path.join(d, "benchmark.json")
        try:
            with open(f) as fh:
                results.append(json.load(fh))
        except (OSError, ValueError) as e:
            print(f"graspfactory: error: benchmark-table: {f}: {e.__class__.__name__}: {e}", file=sys.stderr)
            return EXIT_ERROR
    try:
        text = markdown(results, args.labels)
    except ValueError as e:
        print(f"graspfactory: error: benchmark-table: {e}", file=sys.stderr)
        return EXIT_ERROR
    if args.out:
        write_atomic(args.out, text)
    else:
        sys.stdout.write(text)
    return EXIT_OK


# --- graspfactory train -----------------------------------------------------------------------------

def _train_parser(command) -> None:
    t = command("train", "train the learned baseline generator (a point-cloud encoder and a conditional flow over "
                "the grasp) on a dataset's train split, one model per seed, on the CPU; writes the entry point "
                "graspfactory benchmark --generator takes")
    t.add_argument("dataset", help="dataset store (*.zarr)")
    t.add_argument("--gripper", required=True, help=GRIPPER_HELP + "; the dataset's own")
    t.add_argument("--out", required=True, help="folder: seed<k>/model.pt and loss.png, generator.py, train.json")
    t.add_argument("--seeds", type=int, nargs="+", default=[0, 1], help="one model per seed (default: 0 1)")
    t.add_argument("--steps", type=int, help="optimiser steps per model (default: 2000)")
    t.add_argument("--batch-objects", type=int, help="objects per step (default: 8)")
    t.add_argument("--points", type=int, help="surface points per object and step (default: 512)")
    t.add_argument("--grasps", type=int, help="successful grasps per object and step (default: 32)")
    t.add_argument("--lr", type=float, help="AdamW learning rate (default: 1e-3)")
    t.add_argument("--checkpoint-every", type=int, help="steps between checkpoints (default: 200)")
    t.add_argument("--resume", action="store_true", help="go on from each seed's checkpoint to --steps")
    t.add_argument("--torch-threads", type=int, default=1,
                   help="PyTorch's CPU threads (default: 1; the weights are the same bytes at one count, not across "
                   "counts)")


def _dispatch_train(args) -> int:
    from .grippers import load_gripper
    from .model.train import train

    record = train(args.dataset, load_gripper(_gripper(args.gripper)), args.out, seeds_=args.seeds, resume=args.resume,
                   threads=args.torch_threads, steps=args.steps, batch_objects=args.batch_objects, points=args.points,
                   grasps=args.grasps, lr=args.lr, checkpoint_every=args.checkpoint_every)
    print(json.dumps({"generator": record["generator"],
                      "runs": [{k: r[k] for k in ("seed", "steps", "seconds", "final_loss", "checkpoint_bytes")}
                               for r in record["runs"]]}))
    return EXIT_OK


# --- graspfactory make-parts ------------------------------------------------------------------------

def _make_parts_parser(command) -> None:
    from .parts import FAMILY_NAMES, VARIANTS  # constants only: no manifold3d, no numpy here

    mp = command("make-parts", "write parametric industrial parts (12 families, drawn by seed) as STL files and their "
                 "manifest, with a class (the family) and a group (its design) per part; no download")
    mp.add_argument("--out", required=True, help="folder to write <family>/<id>.stl, manifest.tsv and parts.json in")
    mp.add_argument("--per-family", type=int, required=True, help="parts of each family")
    mp.add_argument("--seed", type=int, default=0, help="the parts' seed: the same seed writes the same bytes "
                    "(default: %(default)s)")
    mp.add_argument("--families", nargs="+", choices=FAMILY_NAMES, metavar="FAMILY",
                    help=f"only these families (default: all: {' '.join(FAMILY_NAMES)})")
    mp.add_argument("--variants", type=int, default=VARIANTS,
                    help="variants per design, the near-copies one group holds (default: %(default)s)")


def _dispatch_make_parts(args) -> int:
    from .errors import InputError
    from .parts.make import make_parts

    if args.per_family < 1 or args.variants < 1:
        raise InputError("make-parts: --per-family and --variants must be at least 1")
    parts = make_parts(args.out, args.per_family, args.seed, args.families, args.variants)
    groups = len({p.group for p in parts})
    print(f"wrote {len(parts)} parts in {groups} groups to {args.out} (manifest {args.out}/manifest.tsv)")
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
