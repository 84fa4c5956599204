"""Evaluate a grasp set that did not come from our sampler, with the same protocol.

Grasp files: our Zarr stores (``object_from_gripper`` and ``width``), ACRONYM's HDF5
(``grasps/transforms``; no per-grasp width: every grasp starts fully open, as in ACRONYM; the mesh
scale, density and friction are taken from ``object/*`` unless given), or ``.npz`` / ``.npy`` with
``poses`` (n, 4, 4) in our gripper frame and optional ``widths`` (n,) in metres. The mesh goes
through our import, repair and decompose first, as in the workflow.

A grasp set from a real scene can give the table its object stood on: ``support`` in the
``.npz``, (4,) or (n, 4), the plane [nx, ny, nz, d] in the object frame (the unit normal pointing
away from the table; a point x is above it where n.x >= d). A trial whose hand would start below
it starts where its approach meets it (``stages.trial_starts``); the plane goes into the
store, so that ``audit`` replays such a trial as it ran.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import seeds
from ..config import load_config
from ..errors import InputError
from ..grippers import find_gripper, load_gripper
from ..mesh.repair import repair
from ..objects import SELF_DESCRIBING, load_mesh_file, metres_per_unit
from ..store import Array, file_sha256, provenance, store_digest, write_store
from .decompose import decompose, hull_arrays, read_surface
from .protocol import ObjectModel, inertia_per_kg, object_mass
from .robust import trials_for
from .stages import (SUPPORT_MODES, evaluate_robust, parts_figures, protocol_for, representation_record, robust_arrays,
                     robust_summary, trial_starts)


def read_grasp_file(path: str | Path, max_width: float) -> dict:
    """Poses, widths and (ACRONYM) object settings from any supported grasp file."""
    path = Path(path)
    out: dict = {}
    if path.suffix in (".h5", ".hdf5"):
        import h5py

        with h5py.File(path, "r") as f:
            out["poses"] = f["grasps/transforms"][()].astype(np.float64)
            out["widths"] = np.full(len(out["poses"]), max_width)
            for key in ("scale", "density", "friction", "mass"):
                if f"object/{key}" in f:
                    out[key] = float(f[f"object/{key}"][()])
            if "grasps/qualities/flex/object_in_gripper" in f:
                out["reference_success"] = f["grasps/qualities/flex/object_in_gripper"][()].astype(bool)
    elif path.suffix in (".npz", ".npy"):
        data = np.load(path)
        if isinstance(data, np.ndarray):
            out["poses"] = data
        else:
            out["poses"] = data["poses"]
            if "widths" in data:
                out["widths"] = data["widths"]
            if "support" in data:
                out["support"] = data["support"]
        out["poses"] = np.asarray(out["poses"], dtype=np.float64)
        out.setdefault("widths", np.full(len(out["poses"]), max_width))
    else:
        from ..store import read_arrays

        a = read_arrays(path, ["object_from_gripper", "width"])
        out["poses"], out["widths"] = a["object_from_gripper"], a["width"]
    if out["poses"].ndim != 3 or out["poses"].shape[1:] != (4, 4):
        raise InputError(f"{path}: poses must be (n, 4, 4), got {out['poses'].shape}")
    out["widths"] = np.asarray(out["widths"], dtype=np.float64)
    if out["widths"].shape != (len(out["poses"]),):
        raise InputError(f"{path}: widths must be ({len(out['poses'])},), got {out['widths'].shape}")
    # a width the hand cannot open to is not a grasp this hand can try: refused, not clamped (a
    # clamped width would start the fingers inside the part and label it a collision). The
    # tolerance covers round-off of widths written in millimetres.
    over = np.flatnonzero(~(out["widths"] <= max_width + WIDTH_TOLERANCE))
    if len(over):
        raise InputError(f"{path}: {len(over)} of {len(out['widths'])} grasps are wider than the gripper opens "
                         f"({max_width * 1000:.1f} mm), up to {np.nanmax(out['widths'][over]) * 1000:.1f} mm "
                         f"(grasps {over[:10].tolist()}{' ...' if len(over) > 10 else ''}); drop them or use "
                         "another gripper")
    out["widths"] = np.minimum(out["widths"], max_width)  # only round-off within the tolerance
    if "support" in out:
        sup = np.asarray(out["support"], dtype=np.float64)
        sup = np.broadcast_to(sup, (len(out["poses"]), 4)).copy() if sup.shape == (4,) else sup
        if sup.shape != (len(out["poses"]), 4) or not np.all(np.isfinite(sup)):
            raise InputError(f"{path}: support must be (4,) or ({len(out['poses'])}, 4) finite planes, got {sup.shape}")
        norm = np.linalg.norm(sup[:, :3], axis=1)
        if not np.allclose(norm, 1.0, atol=1e-6):
            bad = np.flatnonzero(~np.isclose(norm, 1.0, atol=1e-6))
            raise InputError(f"{path}: support normals must be unit vectors; rows {bad[:10].tolist()} are not")
        out["support"] = sup
    return out


#: m a width may exceed the gripper's opening by (round-off of widths given in millimetres)
WIDTH_TOLERANCE = 1e-6


def mesh_scale(units: str | None, grasp_file: dict, mesh_path: str | Path) -> float:
    """Metres per mesh unit: ``--units``, else the ACRONYM file's scale, else the mesh's own unit
    (STEP, glTF). Anything else must say its units: a mesh read as metres by default would
    silently be 1000 times too large if it was in millimetres."""
    if units:
        if units == "auto":
            if Path(mesh_path).suffix.lower() not in SELF_DESCRIBING:
                raise InputError(f"--units auto needs a mesh format that declares its unit (STEP, glTF), not {mesh_path}")
            return 1.0
        return metres_per_unit(units)
    if "scale" in grasp_file:
        return float(grasp_file["scale"])
    if Path(mesh_path).suffix.lower() in SELF_DESCRIBING:
        return 1.0
    raise InputError(f"--units is required: the grasp file gives no mesh scale and {Path(mesh_path).name} does "
                     "not declare its unit (m, cm, mm, in or metres per unit)")


def external_mesh(mesh_path: str | Path, scale: float, repair_params: dict, decompose_params: dict, seed: int,
                  object_id: str | None = None):
    """The object as ``evaluate-grasps`` simulates it: import, repair and decompose, seeded by
    ``object_id`` (default: the mesh's name). Returns (repaired mesh, convex parts, the decompose
    record: the parts' distance to the surface and the representation the simulators get).
    ``audit`` rebuilds it with the same call. The last objects built are kept, keyed by the mesh
    file's bytes and every argument, so that one process evaluating several grasp files on one
    mesh (``graspfactory benchmark``'s seeds) repairs and decomposes it once; the caller must not
    change what it gets."""
    key = (file_sha256(mesh_path), float(scale), json.dumps(repair_params, sort_keys=True),
           json.dumps(decompose_params, sort_keys=True), int(seed), object_id or Path(mesh_path).stem)
    if key not in _BUILT:
        _BUILT[key] = _build_mesh(mesh_path, scale, repair_params, decompose_params, seed, object_id)
        while len(_BUILT) > 2:
            _BUILT.pop(next(iter(_BUILT)))
    return _BUILT[key]


#: :func:`external_mesh`'s last objects, oldest first
_BUILT: dict = {}


def _build_mesh(mesh_path: str | Path, scale: float, repair_params: dict, decompose_params: dict, seed: int,
                object_id: str | None = None):
    """:func:`external_mesh`'s work, uncached."""
    object_id = object_id or Path(mesh_path).stem
    mesh, _ = load_mesh_file(mesh_path, scale, object_id)
    repaired, _ = repair(mesh, repair_params, object_id, seeds.int_seed_for(seed, object_id, "repair"),
                         seeds.rng_for(seed, object_id, "repair", "distance"))
    dseed = seeds.int_seed_for(seed, object_id, "evaluate", "decompose")
    runs = []
    hulls = decompose(repaired, decompose_params, dseed, runs)
    arrays, record = hull_arrays(hulls, repaired, decompose_params, dseed, object_id, runs)
    return repaired, hulls, dict(record, surface_mesh=read_surface(arrays))  # the simulated surface's own copy


def external_object(repaired, hulls, params: dict, record: dict | None = None) -> ObjectModel:
    """The :class:`ObjectModel` of a repaired mesh and its parts, with the representation and the
    bound of the decompose ``record`` (:func:`external_mesh`; without it, the parts)."""
    record = record or {}
    return ObjectModel(hulls, object_mass(params, repaired.volume), float(repaired.volume), np.asarray(repaired.center_mass),
                       repaired.vertices, repaired.faces, inertia_per_kg(repaired),
                       representation=record.get("representation", "parts"),
                       parts_within_bound=record.get("surface_within_bound"), surface_mesh=record.get("surface_mesh"))


def against_reference(ours: np.ndarray, ref: np.ndarray) -> dict:
    """Agreement, balanced accuracy (mean of the recall on the reference's successes and on its
    failures) and the confusion matrix of our success labels against a reference's."""
    ours, ref = np.asarray(ours, dtype=bool), np.asarray(ref, dtype=bool)
    tp, tn = int((ours & ref).sum()), int((~ours & ~ref).sum())
    fp, fn = int((ours & ~ref).sum()), int((~ours & ref).sum())
    return {"agreement": float((ours == ref).mean()),
            "balanced_accuracy": 0.5 * (tp / max(tp + fn, 1) + tn / max(tn + fp, 1)),
            "confusion": {"both_success": tp, "both_failure": tn, "ours_success_ref_failure": fp,
                          "ours_failure_ref_success": fn}}


def evaluate_external(*, grasps: str | Path, mesh: str | Path, gripper: str | Path, out: str | Path,
                      units: str | None = None, config: str | Path | None = None, mass: float | None = None,
                      density: float | None = None, friction: float | None = None, limit: int | None = None,
                      threads: int = 1) -> dict:
    """Evaluate the grasps of a grasp file (see the module) on a mesh with our protocol and write
    them as an eval store at ``out``; returns the summary (the store's record).

    ``gripper``: a gripper folder or a built-in gripper's name. ``units``: the mesh's (m, cm, mm,
    in, metres per unit, or auto for STEP/glTF; see :func:`mesh_scale`). ``config``: a config file
    (its evaluate, repair and decompose sections and seed; default: the defaults). ``mass``,
    ``density``, ``friction`` override the config (and an ACRONYM file's object settings);
    ``limit``: only the first N grasps; ``threads``: worker processes. Raises
    :class:`~graspfactory.errors.InputError` for a file, width or unit that cannot be used.
    """
    cfg = load_config(config) if config else load_config()
    gripper = load_gripper(find_gripper(gripper))
    g = read_grasp_file(grasps, gripper.max_width)
    scale = mesh_scale(units, g, mesh)
    object_id = Path(mesh).stem
    repaired, hulls, parts_record = external_mesh(mesh, scale, cfg["repair"], cfg["decompose"], cfg["seed"])
    params = dict(cfg["evaluate"])
    if friction is not None:
        params["friction"] = friction
    elif "friction" in g:
        params["friction"] = g["friction"]
    density = density if density is not None else g.get("density")
    if mass is not None:
        params["mass"] = mass
    elif density is not None:
        params["mass"], params["density"] = None, density
    obj = external_object(repaired, hulls, params, parts_record)
    n = len(g["poses"]) if limit is None else min(limit, len(g["poses"]))
    # each grasp's trials are seeded by its row in the grasp file (and the mesh's name)
    support = g["support"][:n] if "support" in g else None
    trials = trials_for(params, cfg["seed"], object_id, gripper.name, range(n))
    st = trial_starts(obj, gripper, g["poses"][:n], g["widths"][:n], params, trials, support)
    labels = evaluate_robust(obj, gripper, g["poses"][:n], g["widths"][:n], params, trials, threads,
                             support=support, starts=st)
    arrays = robust_arrays(labels, params, protocol_for(params, gripper))
    arrays["object_from_gripper"] = Array(g["poses"][:n], ("grasp", "row", "col"), "m")
    arrays["width"] = Array(g["widths"][:n], ("grasp",), "m")
    summary = robust_summary(labels, params)
    if support is not None:
        arrays["support"] = Array(support, ("grasp", "plane"), None,
                                  {"mode": SUPPORT_MODES[0], "description": "the table the object stood on, object frame: "
                                   "[nx, ny, nz, d], above where n.x >= d"})
        summary["support"] = {"trials_moved": int((st.shift > 0).sum()),
                              "trials_blocked": int((st.blocked & (st.depth > params["penetration_tolerance"])).sum()),
                              "trials": int(len(st.shift))}
    summary.update({"mass_kg": float(obj.mass), "friction": params["friction"], **representation_record(obj, params),
                    **parts_figures(parts_record)})
    if "reference_success" in g:
        ref = g["reference_success"][:n]
        summary["against_reference"] = against_reference(arrays["success"].data, ref)
        summary["nominal_against_reference"] = against_reference(arrays["nominal_success"].data, ref)
        arrays["reference_success"] = Array(ref, ("grasp",))
    meta = provenance(stage="evaluate", object_id=object_id, params=params, gripper=gripper.name,
                      inputs={"grasps": store_digest(grasps), "mesh": store_digest(mesh),
                              "gripper": store_digest(gripper.path)}, record=summary, seed=cfg["seed"])
    # what `audit` needs to rebuild the object (the poses and widths are in the store); the mesh
    # path as given, so that the same inputs give the same bytes wherever the command runs
    meta["source"] = {"mesh": str(mesh), "scale": float(scale), "repair": cfg["repair"],
                      "decompose": cfg["decompose"]}
    write_store(out, arrays, meta)
    return summary
