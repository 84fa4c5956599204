"""Score a grasp generator on a split's objects with the dataset's own protocol and settings.

Each (object, generator seed) takes the first ``grasps`` predictions of one file, or of one call
of a generator, and scores them with:

- the success rate of the robust label, each prediction simulated exactly as ``graspfactory
  evaluate-grasps`` simulates it (:func:`graspfactory.physics.external.evaluate_external`: the
  dataset's mesh imported, repaired and decomposed, seeded by the object's id, with the dataset's
  ``evaluate``, ``repair`` and ``decompose`` settings, its seed, and the object's own mass and
  friction), with its Wilson interval (:func:`~.metrics.wilson_interval`);
- the share that collides with the part (:func:`~.metrics.collides`);
- the coverage of the dataset's successful grasps by the successful predictions
  (:func:`~.metrics.coverage`);
- the earth mover's distance between the successful predictions and the dataset's successful
  grasps in the clustering stage's metric (:func:`~.metrics.emd`).

A score is over every generator seed given (two or more). Settings come from the dataset's own
config (``attrs["graspfactory"]["config"]``), and :func:`dataset_settings` refuses a dataset that
does not record one the benchmark needs. A failing object (a missing or unusable prediction file,
a generator that raised, a mesh the import rejects) is recorded with its reason; the others go on.

Predictions folder: ``<dir>/<seed>/<object_id>.<ext>``, one file per object and seed, any format
``evaluate-grasps`` reads (``.npz``/``.npy`` with ``poses`` (n, 4, 4) and optional ``widths``
(n,), our ``.zarr`` stores, ACRONYM ``.h5``/``.hdf5``); a grasp without a width closes from
fully open. A generator is a Python entry point (``module:function`` or ``path/to/file.py:function``)
called as ``generate(points, n, seed, **context)`` (:func:`call_generator`); what it returns is
written to ``<out>/predictions/<seed>/<object_id>.npz`` and scored as a predictions file.
"""

from __future__ import annotations

import copy
import functools
import importlib
import importlib.util
import inspect
import json
import logging
import os
import sys
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__, seeds
from ..config import CONFIG_SCHEMA, load_schema, validate
from ..errors import ConfigError, InputError
from ..grippers import Gripper, find_gripper, load_gripper
from ..physics.labels import FAILURES
from ..store import jsonable, lib_versions, partial_path, read_arrays, store_digest, write_atomic
from . import DEFAULT_GRASPS, DEFAULT_POINTS, DEFAULT_SEEDS
from .metrics import COVERAGE_ANGLE_DEG, COVERAGE_DISTANCE, Z95, collides, coverage, emd, wilson_interval

log = logging.getLogger(__name__)

FORMAT = "graspfactory-benchmark/1"
#: the config sections the benchmark reads: the simulation's (``evaluate``, ``repair``,
#: ``decompose``, ``seed``), the collision check's and the clustering metric's
SECTIONS = ("seed", "repair", "decompose", "evaluate", "collide", "cluster")
#: what a predictions folder's files may end with (the formats ``read_grasp_file`` reads)
PREDICTION_SUFFIXES = (".npz", ".npy", ".h5", ".hdf5", ".zarr")
#: what a generator may ask for by naming it as a keyword (or take all with ``**kwargs``)
CONTEXT = ("mesh", "gripper", "config", "object_id", "dataset")


# --- the dataset's settings -------------------------------------------------------------------------

def _missing_keys(recorded: dict, filled: dict, prefix: str = "") -> list[str]:
    """Keys the schema filled in (``filled``) that the config as recorded lacks, as dotted paths;
    a whole missing section or sub-section is one entry."""
    out = []
    for k, v in filled.items():
        path = f"{prefix}{k}"
        if k not in recorded:
            out.append(path)
        elif isinstance(v, dict) and isinstance(recorded[k], dict):
            out += _missing_keys(recorded[k], v, path + ".")
    return out


def _absent_means_default(schema: dict, prefix: str = "") -> set[str]:
    """Dotted paths of the settings the schema marks ``x-absent-means-default``: added after
    datasets were made, and read, where a config lacks them, as what their default does (the
    behaviour from before they existed)."""
    out = set()
    for k, sub in (schema.get("properties") or {}).items():
        if sub.get("x-absent-means-default"):
            out.add(prefix + k)
        out |= _absent_means_default(sub, f"{prefix}{k}.")
    return out


@functools.lru_cache(maxsize=1)
def _same_when_absent() -> frozenset:
    return frozenset(_absent_means_default(load_schema(CONFIG_SCHEMA)))


def dataset_settings(config: dict | None, gripper: str, sections: Sequence[str] = SECTIONS) -> dict:
    """The dataset's own settings for ``sections`` of its config, exactly as it recorded them.

    Refuses (:class:`~graspfactory.errors.InputError`, naming every one) a setting that today's
    code reads and the dataset does not record (today's schema has a default for it: filling the
    default in would score with a setting the labels were not made with; but not one the schema
    marks ``x-absent-means-default``, whose absence the code reads as what was done before it), a
    recorded setting that today's schema no longer knows or allows, and a gripper without a
    protocol in ``evaluate.protocols``."""
    if not config:
        raise InputError("the dataset records no config (attrs graspfactory.config), so the settings its labels "
                         "were made with are unknown: merge it with the workflow (rule merge passes --full-config)")
    recorded = {k: copy.deepcopy(config[k]) for k in sections if k in config}
    filled = copy.deepcopy(recorded)
    problems = []
    try:
        validate(filled, CONFIG_SCHEMA, "the dataset's config")
    except ConfigError as e:
        problems += [x.split(": ", 1)[-1] for x in e.errors]
    same = _same_when_absent()
    missing = [m for m in _missing_keys(recorded, {k: filled[k] for k in sections}) if m not in same]
    if missing:
        problems.append(f"not recorded: {', '.join(missing)}")
    if not problems and "evaluate" in sections and gripper not in filled["evaluate"].get("protocols", {}):
        problems.append(f"evaluate.protocols has no protocol for {gripper}")
    if problems:
        raise InputError("the dataset's config cannot be scored as it was made (" + "; ".join(problems) + "): "
                         "today's code would fill in or drop settings its labels were not made with; rebuild the "
                         "dataset with this version")
    return recorded


# --- generators -------------------------------------------------------------------------------------

def load_generator(spec: str) -> Callable:
    """The function an entry point names: ``package.module:function`` (importable), or
    ``path/to/file.py:function``; a dotted ``function`` reaches into the module (``Class.method``)."""
    module, sep, name = spec.rpartition(":")
    if not sep or not module or not name:
        raise InputError(f"--generator {spec!r}: an entry point module:function (or path/to/file.py:function)")
    try:
        if module.endswith(".py"):
            path = Path(module)
            if not path.is_file():
                raise InputError(f"--generator {spec!r}: no file {path}")
            key = f"graspfactory_generator_{seeds.stable_hash(str(path.resolve())):x}"
            mspec = importlib.util.spec_from_file_location(key, path)
            mod = importlib.util.module_from_spec(mspec)
            sys.modules[key] = mod
            mspec.loader.exec_module(mod)
        else:
            mod = importlib.import_module(module)
    except InputError:
        raise
    except Exception as e:  # noqa: BLE001 -- the user's module: say what it raised
        raise InputError(f"--generator {spec!r}: importing {module} failed: {type(e).__name__}: {e}") from e
    fn: Any = mod
    for part in name.split("."):
        if not hasattr(fn, part):
            raise InputError(f"--generator {spec!r}: {module} has no {name}")
        fn = getattr(fn, part)
    if not callable(fn):
        raise InputError(f"--generator {spec!r}: {name} is not callable")
    return fn


def call_generator(fn: Callable, points: np.ndarray, n: int, seed: int,
                   context: dict[str, Any]) -> tuple[np.ndarray, np.ndarray | None]:
    """``fn(points, n, seed, **kw)``, ``kw`` the part of ``context`` (:data:`CONTEXT`) its signature
    names (all of it for ``**kwargs``): ``mesh`` (the dataset's repaired mesh, a
    ``trimesh.Trimesh`` in metres, object frame), ``gripper`` (:class:`~graspfactory.grippers.
    Gripper`), ``config`` (the dataset's config as it recorded it), ``object_id``, ``dataset`` (the
    dataset being scored, as :func:`graspfactory.load` opens it: for a generator that learns from
    its train split, as the retrieval baseline does; reading a test object's labels would defeat
    the benchmark).

    Returns its (poses (n, 4, 4) float64 ``object_from_gripper``, widths (n,) float64 m, or None:
    the hand closes from fully open), checked for shape and finiteness."""
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):  # a builtin without a signature: only the positional arguments
        params = []
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params):
        kw = dict(context)
    else:
        names = {p.name for p in params if p.kind in (inspect.Parameter.KEYWORD_ONLY,
                                                      inspect.Parameter.POSITIONAL_OR_KEYWORD)}
        kw = {k: v for k, v in context.items() if k in names}
    out = fn(points, int(n), int(seed), **kw)
    if not isinstance(out, (tuple, list)) or len(out) != 2:
        raise InputError(f"the generator returned {type(out).__name__}, not (poses, widths or None)")
    poses = np.asarray(out[0], dtype=np.float64)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise InputError(f"the generator's poses must be (n, 4, 4), got {poses.shape}")
    if not np.all(np.isfinite(poses)):
        raise InputError("the generator's poses are not all finite")
    widths = None if out[1] is None else np.asarray(out[1], dtype=np.float64)
    if widths is not None and widths.shape != (len(poses),):
        raise InputError(f"the generator's widths must be ({len(poses)},) or None, got {widths.shape}")
    return poses, widths


# --- files ------------------------------------------------------------------------------------------

def prediction_file(root: Path, seed: int, object_id: str) -> Path:
    """``<root>/<seed>/<object_id>.<ext>``: the one predictions file of an object and seed."""
    folder = Path(root) / str(seed)
    found = [folder / f"{object_id}{s}" for s in PREDICTION_SUFFIXES if (folder / f"{object_id}{s}").exists()]
    if not found:
        raise InputError(f"no predictions file {folder / object_id}{{{','.join(PREDICTION_SUFFIXES)}}}")
    if len(found) > 1:
        raise InputError(f"more than one predictions file: {', '.join(p.name for p in found)} in {folder}")
    return found[0]


def write_mesh(path: Path, vertices: np.ndarray, faces: np.ndarray) -> Path:
    """A binary PLY with float64 vertices (exact: trimesh's own PLY writer rounds to float32), the
    dataset's mesh as ``evaluate-grasps`` imports it."""
    vertices = np.ascontiguousarray(vertices, dtype="<f8")
    faces = np.asarray(faces, dtype="<i4")
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(vertices)}\nproperty double x\n"
              f"property double y\nproperty double z\nelement face {len(faces)}\n"
              "property list uchar int vertex_indices\nend_header\n")
    rows = np.zeros(len(faces), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    rows["n"], rows["v"] = 3, faces
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(path, keep_suffix=True)
    with open(tmp, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(vertices.tobytes())
        f.write(rows.tobytes())
    os.replace(tmp, path)
    return path


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> Path:
    """An ``.npz`` (what ``np.load`` reads) whose bytes depend on the arrays alone: ``np.savez``
    stamps each member with the time it was written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(path, keep_suffix=True)
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED) as z:
        for name, a in arrays.items():
            with z.open(zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0)), "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.asanyarray(a), allow_pickle=False)
    os.replace(tmp, path)
    return path


def _rel(path: Path, out: Path) -> str:
    try:
        return Path(path).relative_to(out).as_posix()
    except ValueError:
        return str(path)


# --- scoring ----------------------------------------------------------------------------------------

def _mean(values) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else None


class ObjectFailed(Exception):
    """One seed of one object could not be scored (the message names the seed and the reason)."""


def _score_seed(*, obj, mesh, mesh_file: Path, predictions: Path, seed: int, grasps: int, gripper: Gripper,
                settings: dict, config_file: Path, reference: tuple[np.ndarray, np.ndarray], out: Path,
                threads: int) -> dict:
    """One object's predictions of one seed: read, collision-checked, simulated, compared."""
    from ..physics.external import evaluate_external, read_grasp_file

    g = read_grasp_file(predictions, gripper.max_width)
    if "support" in g:
        raise InputError(f"{predictions.name}: gives a support plane; the dataset's objects float (no table), so "
                         "a benchmark simulates none: leave `support` out")
    k = min(int(grasps), len(g["poses"]))
    if k == 0:
        raise InputError(f"{predictions.name}: no grasps")
    poses, widths = g["poses"][:k], g["widths"][:k]
    if not np.all(np.isfinite(poses)):
        raise InputError(f"{predictions.name}: poses are not all finite")
    hit = collides(mesh, gripper, poses, widths, settings["collide"])
    store = out / "eval" / str(seed) / f"{obj.object_id}.zarr"
    # the dataset's object as its labels were made: its mass and friction, whatever a file says
    evaluate_external(grasps=predictions, mesh=mesh_file, gripper=gripper.path.parent, out=store, units="m",
                      config=config_file, mass=float(obj.info["mass"]), friction=float(obj.info["friction"]),
                      limit=k, threads=threads)
    a = read_arrays(store, ["success", "failure"])
    ok = np.asarray(a["success"], bool)
    failures = [FAILURES[int(c)] for c in a["failure"]]
    ref_poses, ref_widths = reference
    cov, covered = coverage(ref_poses, ref_widths, poses[ok], widths[ok], gripper)
    rng = seeds.rng_for(settings["seed"], obj.object_id, "benchmark", gripper.name, "emd", str(int(seed)))
    dist, pairs = emd(poses[ok], widths[ok], ref_poses, ref_widths, gripper, settings["cluster"], rng)
    return {"predictions": _rel(predictions, out), "predictions_sha256": store_digest(predictions),
            "eval_store": _rel(store, out), "grasps": k, "successes": int(ok.sum()), "success_rate": float(ok.mean()),
            "wilson95": wilson_interval(int(ok.sum()), k), "collisions": int(hit.sum()),
            "collision_rate": float(hit.mean()),
            "failures": {f: failures.count(f) for f in FAILURES if f != "none" and f in failures},
            "coverage": cov, "covered": covered, "emd": dist, "emd_pairs": pairs}


def _score_object(ds, object_id: str, *, seeds_: Sequence[int], grasps: int, gripper: Gripper, settings: dict,
                  config: dict, config_file: Path, out: Path, threads: int, points: int,
                  predictions: Path | None, generator: Callable | None) -> dict:
    import trimesh

    obj = ds.object(object_id)
    reference = obj.successful_grasps()
    mesh = obj.mesh()
    mesh_file = write_mesh(out / "meshes" / f"{object_id}.ply", obj.vertices, obj.faces)
    cloud = None
    per_seed = {}
    for seed in seeds_:
        try:
            if generator is not None:
                if cloud is None:  # the same points for every seed: the seeds vary the generator only
                    rng = seeds.rng_for(settings["seed"], object_id, "benchmark", "points")
                    cloud = np.asarray(trimesh.sample.sample_surface(mesh, points, seed=rng)[0], np.float64)
                context = {"mesh": mesh.copy(), "gripper": gripper, "config": copy.deepcopy(config),
                           "object_id": object_id, "dataset": ds}
                poses, widths = call_generator(generator, cloud.copy(), grasps, seed, context)
                path = write_npz(out / "predictions" / str(seed) / f"{object_id}.npz",
                                 {"poses": poses} if widths is None else {"poses": poses, "widths": widths})
            else:
                path = prediction_file(predictions, seed, object_id)
            per_seed[str(seed)] = _score_seed(obj=obj, mesh=mesh, mesh_file=mesh_file, predictions=path, seed=seed,
                                              grasps=grasps, gripper=gripper, settings=settings,
                                              config_file=config_file, reference=reference, out=out, threads=threads)
        except Exception as e:  # noqa: BLE001 -- named by its seed; run_benchmark records it
            raise ObjectFailed(f"seed {seed}: {type(e).__name__}: {e}") from e
    n = sum(r["grasps"] for r in per_seed.values())
    k = sum(r["successes"] for r in per_seed.values())
    c = sum(r["collisions"] for r in per_seed.values())
    emds = [r["emd"] for r in per_seed.values() if r["emd"] is not None]
    return {"status": "ok", "split": obj.split, "rows_sha256": str(obj.info.get("rows_sha256", "")),
            "mass_kg": float(obj.info["mass"]), "friction": float(obj.info["friction"]),
            "reference_grasps": len(reference[0]), "grasps": n, "successes": k, "success_rate": k / n,
            "wilson95": wilson_interval(k, n), "success_rate_by_seed": {s: r["success_rate"] for s, r in per_seed.items()},
            "collision_rate": c / n, "coverage": _mean(r["coverage"] for r in per_seed.values()),
            "emd": _mean(emds), "emd_seeds": len(emds), "seeds": per_seed}


def summarise(objects: dict[str, dict], seeds_: Sequence[int]) -> dict:
    """Over the scored objects: each rate the mean over objects; ``wilson95`` the interval of all
    their grasps pooled (the mean's own interval when every object scored the same number)."""
    ok = [r for r in objects.values() if r["status"] == "ok"]
    n = sum(r["grasps"] for r in ok)
    k = sum(r["successes"] for r in ok)
    cov = [r["coverage"] for r in ok if r["coverage"] is not None]
    emds = [r["emd"] for r in ok if r["emd"] is not None]
    return {"objects": len(ok), "failed": len(objects) - len(ok),
            "success_rate": _mean(r["success_rate"] for r in ok),
            "success_rate_by_seed": {str(s): _mean(r["seeds"][str(s)]["success_rate"] for r in ok) for s in seeds_},
            "wilson95": wilson_interval(k, n), "grasps": n, "successes": k,
            "collision_rate": _mean(r["collision_rate"] for r in ok),
            "coverage": _mean(cov), "coverage_objects": len(cov), "emd": _mean(emds), "emd_objects": len(emds)}


def _dataset_identity(ds, path: Path) -> dict:
    from ..dataset.load import manifest_of

    meta = ds.meta
    ident = {"path": str(path), "gripper": ds.gripper, "code_version": meta.get("code_version"),
             "objects_sha256": (meta.get("inputs") or {}).get("objects_sha256")}
    found = manifest_of(path)
    if found:
        manifest, m = found
        ident.update({"manifest": str(manifest), "store_sha256": m.get("store_sha256"),
                      "config_sha256": m.get("config_sha256")})
    return ident


def run_benchmark(dataset: str | os.PathLike, gripper: str | os.PathLike, out: str | os.PathLike, *,
                  split: str = "test", predictions: str | os.PathLike | None = None, generator: str | None = None,
                  grasps: int = DEFAULT_GRASPS, seeds_: Sequence[int] = DEFAULT_SEEDS,
                  objects: Sequence[str] | None = None, threads: int = 1, points: int = DEFAULT_POINTS) -> dict:
    """Score predictions (``predictions``: a folder, see the module) or a generator (``generator``:
    an entry point) on the objects of ``split`` (or ``objects`` of it), ``grasps`` per object and
    seed, over ``seeds_`` (two or more); writes ``out/benchmark.json`` and ``out/benchmark.md``
    (:func:`~.table.markdown`) and, beside them, the settings used (``config.yaml``), each object's
    mesh as simulated (``meshes/``), each seed's eval stores (``eval/<seed>/<object>.zarr``, which
    ``graspfactory audit`` and ``show`` read) and a generator's predictions (``predictions/``).
    Returns the JSON's content.

    Raises :class:`~graspfactory.errors.InputError` for what stops every object (a dataset without
    the settings, another gripper's dataset, fewer than two seeds, a folder or entry point that
    cannot be used); an object that cannot be scored is recorded as failed, with the reason."""
    import yaml

    from ..dataset.load import load
    from .table import markdown

    if (predictions is None) == (generator is None):
        raise InputError("benchmark: give either --predictions DIR or --generator module:function")
    seeds_ = [int(s) for s in seeds_]
    if len(seeds_) < 2 or len(set(seeds_)) != len(seeds_):
        raise InputError(f"benchmark: --seeds {' '.join(map(str, seeds_))}: two or more distinct generator seeds "
                         "(one seed shows nothing of the generator's own spread)")
    if grasps < 1 or points < 1:
        raise InputError(f"benchmark: --grasps {grasps} and --points {points} must be at least 1")
    path = Path(dataset)
    ds = load(path)
    g = load_gripper(find_gripper(gripper))
    if ds.gripper and ds.gripper != g.name:
        raise InputError(f"benchmark: {path} holds {ds.gripper} grasps, not {g.name}")
    settings = dataset_settings(ds.meta.get("config"), g.name)
    in_split = ds.split(split)
    failed: dict[str, dict] = {}
    if objects:
        split_of = dict(zip(ds.object_ids, (str(s) for s in ds.objects["split"])))
        ids = list(dict.fromkeys(objects))
        for oid in ids:
            if oid not in split_of:
                failed[oid] = {"status": "failed", "reason": f"not in {path}"}
            elif split_of[oid] != split:
                failed[oid] = {"status": "failed", "split": split_of[oid],
                               "reason": f"in the {split_of[oid]} split, not {split}"}
    else:
        ids = in_split
        if not ids:
            raise InputError(f"benchmark: the {split} split of {path} has no objects")
    root = None
    fn = None
    if predictions is not None:
        root = Path(predictions)
        absent = [str(s) for s in seeds_ if not (root / str(s)).is_dir()]
        if absent:
            raise InputError(f"benchmark: --predictions {root} has no folder for seed {', '.join(absent)} "
                             f"(the layout is <dir>/<seed>/<object_id>.npz)")
    else:
        fn = load_generator(generator)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config_file = out / "config.yaml"
    write_atomic(config_file, yaml.safe_dump(settings, sort_keys=True))
    results: dict[str, dict] = {}
    for oid in ids:
        if oid in failed:
            results[oid] = failed[oid]
            continue
        log.info("benchmark: %s", oid)
        try:
            results[oid] = _score_object(ds, oid, seeds_=seeds_, grasps=grasps, gripper=g, settings=settings,
                                         config=ds.meta["config"], config_file=config_file, out=out,
                                         threads=threads, points=points, predictions=root, generator=fn)
        except Exception as e:  # noqa: BLE001 -- one object's failure is recorded, the others go on
            reason = str(e) if isinstance(e, ObjectFailed) else f"{type(e).__name__}: {e}"
            log.warning("benchmark: object %r failed: %s", oid, reason)
            log.debug("benchmark: object %r", oid, exc_info=e)
            results[oid] = {"status": "failed", "split": split, "reason": reason}
    notes = []
    if ds.meta.get("code_version") != __version__:
        notes.append(f"the dataset was made by graspfactory {ds.meta.get('code_version')}, this is {__version__}: "
                        "its labels and these scores may differ by what changed between the two")
    for oid, r in results.items():
        short = [s for s, x in r.get("seeds", {}).items() if x["grasps"] < grasps]
        if short:
            notes.append(f"{oid}: fewer than {grasps} predictions for seed {', '.join(short)}")
    result = {
        "format": FORMAT,
        "dataset": _dataset_identity(ds, path),
        "generator": {"kind": "entry_point", "name": generator} if generator else
                     {"kind": "predictions", "name": str(predictions)},
        "gripper": {"name": g.name, "spec_sha256": store_digest(g.path), "symmetric": g.symmetric},
        "split": split, "grasps": int(grasps), "seeds": seeds_, "points": int(points) if generator else None,
        "metrics": {"success": f"robust label of evaluate-grasps: success_probability >= "
                               f"{settings['evaluate']['robust']['threshold']} over "
                               f"{settings['evaluate']['robust']['trials']} trials", "wilson_z": Z95,
                    "coverage": {"translation_m": COVERAGE_DISTANCE, "angle_deg": COVERAGE_ANGLE_DEG,
                                 "translation_point": "tcp", "symmetric": g.symmetric},
                    "emd": {"translation_point": settings["cluster"]["translation_point"],
                            "rotation_scale_m_per_rad": settings["cluster"]["rotation_scale"],
                            "symmetric": settings["cluster"]["symmetric"]},
                    "approach_check": False},
        "settings": settings,
        "objects": results,
        "overall": summarise(results, seeds_),
        "warnings": notes,
        "code_version": __version__, "libs": lib_versions(),
    }
    result = jsonable(result)
    write_atomic(out / "benchmark.json", json.dumps(result, indent=1) + "\n")
    write_atomic(out / "benchmark.md", markdown([result]))
    return result
