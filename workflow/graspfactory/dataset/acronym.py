"""Exchange with ACRONYM's HDF5 layout (Eppner et al. 2021), one file per object.

Export writes, per object, ``grasps/<object_id>.h5`` and its mesh ``meshes/<object_id>.obj`` (metres,
``object/scale`` 1) with the keys ACRONYM's readers use::

    grasps/transforms                          (n, 4, 4) object_from_gripper, ACRONYM's gripper frame
    grasps/qualities/flex/object_in_gripper    (n,) int64 0/1: OUR physics label (graspfactory evaluate), under
                                               ACRONYM's key so that its readers take it unchanged
    grasps/qualities/graspfactory/*            every label and figure of ours (success, failure, ...)
    grasps/width                               (n,) opening each grasp starts from (m)
    object/file, object/scale, object/mass, object/friction, object/density, object/volume,
    object/com, object/inertia
    gripper/type, gripper/configuration        (ACRONYM: per-finger opening, here max_width / 2)

Frames: ACRONYM's poses are ``object_from_acronym``; ours ``object_from_gripper``. The gripper's
spec gives ``gripper_from_acronym`` (identity for the Panda), so
``object_from_acronym = object_from_gripper @ gripper_from_acronym`` on export and the inverse on
import. ACRONYM's object frame is the mesh scaled to metres by ``object/scale``, which is our
object frame (import scales and never re-centres).

Import reads ACRONYM files (``object/file`` relative to the folder above ``grasps/``) into a
dataset store of our layout: every grasp evaluated, labelled by ``object_in_gripper``; failures
have no reason (``failed_unspecified``); the other ``qualities/flex/*`` figures are kept in
``grasps/source_quality/*`` and written back on export, so import then export gives the same file
contents for transforms and labels.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..grippers import Gripper, load_gripper
from ..store import file_sha256, lib_versions, partial_path
from .layout import NOT_EVALUATED, QUALITY_UNITS, UNSPECIFIED, Field
from .load import Dataset
from .merge import ObjectRows, read_split_table, write_dataset

FLEX = "grasps/qualities/flex"
GF = "grasps/qualities/graspfactory"


def acronym_frame(gripper: Gripper) -> tuple[str, np.ndarray]:
    """(ACRONYM gripper type, gripper_from_acronym (4, 4))."""
    spec = gripper.spec.get("acronym")
    if not spec:
        return gripper.name, np.eye(4)
    T = np.asarray(spec["gripper_from_acronym"], dtype=np.float64)
    if not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-9) or not np.allclose(T[3], [0, 0, 0, 1]):
        raise ValueError(f"gripper {gripper.name}: acronym.gripper_from_acronym is not a rigid transform")
    return spec["type"], T


def _inverse(T: np.ndarray) -> np.ndarray:
    inv = np.eye(4)
    inv[:3, :3] = T[:3, :3].T
    inv[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return inv


def _dset(f, name: str, data, **kw) -> None:
    f.create_dataset(name, data=data, track_times=False, **kw)


def export_acronym(dataset: str | os.PathLike, out: str | os.PathLike, gripper_dir: str | os.PathLike,
                   objects: list[str] | None = None, all_grasps: bool = False) -> list[Path]:
    """Write one ACRONYM file (and mesh) per object of ``dataset``; returns the files written."""
    import h5py
    import trimesh

    ds = Dataset(dataset)
    gripper = load_gripper(gripper_dir)
    if ds.gripper and ds.gripper != gripper.name:
        raise ValueError(f"acronym-export: {dataset} holds {ds.gripper} grasps, not {gripper.name}")
    gtype, T = acronym_frame(gripper)
    out = Path(out)
    (out / "grasps").mkdir(parents=True, exist_ok=True)
    (out / "meshes").mkdir(parents=True, exist_ok=True)
    written = []
    for oid in objects or ds.object_ids:
        if oid not in ds:
            raise KeyError(f"acronym-export: no object {oid!r} in {dataset}")
        o = ds.object(oid)
        sel = np.ones(len(o.poses), bool) if all_grasps else o.evaluated
        mesh = o.mesh()
        mesh_rel = f"meshes/{oid}.obj"
        obj_tmp = partial_path(out / mesh_rel)
        obj_tmp.write_text(trimesh.exchange.obj.export_obj(mesh, include_normals=False, include_texture=False))
        os.replace(obj_tmp, out / mesh_rel)
        mass, volume = float(o.info["mass"]), float(o.info["volume"] or mesh.volume)
        density = mass / volume if volume > 0 else 0.0
        m = mesh.copy()
        m.density = density
        path = out / "grasps" / f"{oid}.h5"
        tmp = partial_path(path)
        with h5py.File(tmp, "w", track_order=True) as f:
            _dset(f, "grasps/transforms", o.poses[sel] @ T)
            _dset(f, f"{FLEX}/object_in_gripper", o.success[sel].astype(np.int64))
            for k, v in o.extra.items():  # an imported file's other flex figures
                _dset(f, f"{FLEX}/{k}", v[sel].astype(np.float64))
            gf = GF
            for k in ("success", "success_probability", "trials", "evaluated", "failure", "nominal_success",
                      "nominal_failure", "failure_phase", *QUALITY_UNITS):
                _dset(f, f"{gf}/{k}", o.grasps[k][sel])
            f[gf].attrs["simulator"] = "graspfactory evaluate (the engine is the run config's evaluate.engine)"
            f[gf].attrs["labels"] = ("success: success_probability >= the config's threshold over `trials` seeded "
                                     "trials; failure: none for a success, else the most frequent failure of its "
                                     "trials; nominal_*, failure_phase and the figures: trial 0 (nominal settings)")
            _dset(f, "grasps/width", o.grasps["width"][sel])
            _dset(f, "object/file", mesh_rel)
            _dset(f, "object/scale", 1.0)
            _dset(f, "object/mass", mass)
            _dset(f, "object/friction", float(o.info["friction"]))
            _dset(f, "object/density", density)
            _dset(f, "object/volume", volume)
            _dset(f, "object/com", np.asarray(o.info["center_mass"], np.float64))
            # ACRONYM stores the products of inertia as +sum(m x y), trimesh the tensor's -sum(m x y)
            inertia = np.asarray(m.moment_inertia, np.float64)
            inertia = np.diag(np.diag(inertia)) - (inertia - np.diag(np.diag(inertia)))
            _dset(f, "object/inertia", inertia)
            _dset(f, "gripper/type", gtype)
            _dset(f, "gripper/configuration", np.array([gripper.max_width / 2.0]))
            f.attrs["exported_by"] = f"graspfactory {__version__}"
        os.replace(tmp, path)
        written.append(path)
    return written


def _read_str(v) -> str:
    v = v[()]
    return v.decode() if isinstance(v, bytes) else str(v)


def read_acronym_object(path: str | os.PathLike, gripper: Gripper, flex_keys: list[str]) -> ObjectRows:
    """One ACRONYM file as dataset rows (its mesh at its scale, every grasp evaluated)."""
    import h5py

    from ..mesh.metrics import mesh_record
    from ..objects import load_mesh_file

    path = Path(path)
    _, T = acronym_frame(gripper)
    with h5py.File(path, "r") as f:
        for key in ("grasps/transforms", f"{FLEX}/object_in_gripper", "object/file", "object/scale"):
            if key not in f:
                raise ValueError(f"acronym-import {path.name}: no {key!r}; not an ACRONYM grasp file")
        acr = f["grasps/transforms"][()].astype(np.float64)
        success = f[f"{FLEX}/object_in_gripper"][()].astype(bool)
        extra = {k: (f[f"{FLEX}/{k}"][()].astype(np.float64) if f"{FLEX}/{k}" in f
                     else np.full(len(acr), np.nan)) for k in flex_keys}
        rel, scale = _read_str(f["object/file"]), float(f["object/scale"][()])
        obj = {k: f[f"object/{k}"][()] for k in ("mass", "friction", "com", "volume") if f"object/{k}" in f}
        # a file we exported carries our robust label beside FleX's key: keep it
        ours = {k: f[f"{GF}/{k}"][()] for k in ("success_probability", "trials", "nominal_success", "nominal_failure")
                if f"{GF}/{k}" in f}
    mesh_path = path.parent.parent / rel
    if not mesh_path.exists():
        raise FileNotFoundError(f"acronym-import {path.name}: mesh {rel!r} not found under {path.parent.parent}")
    mesh, _ = load_mesh_file(mesh_path, scale, path.stem)
    n = len(acr)
    poses = acr @ _inverse(T)
    width = np.full(n, gripper.max_width)
    rec = mesh_record(mesh)
    g = {
        "grasps/object_index": np.zeros(n, np.int32), "grasps/object_from_gripper": poses, "grasps/width": width,
        "grasps/width_mm": (width * 1000).astype(np.float32),
        "grasps/contact_points": np.full((n, 2, 3), np.nan, np.float32),
        "grasps/sampled_on": np.full(n, 255, np.uint8), "grasps/cluster": np.full(n, -1, np.int32),
        "grasps/representative": np.zeros(n, bool), "grasps/evaluated": np.ones(n, bool), "grasps/success": success,
        "grasps/failure": np.where(success, 0, UNSPECIFIED).astype(np.uint8),
        # FleX's label is one simulation: one trial, at the file's settings (our own export keeps its trials)
        "grasps/success_probability": np.asarray(ours.get("success_probability", success), np.float32),
        "grasps/trials": np.asarray(ours.get("trials", np.ones(n)), np.uint16),
        "grasps/nominal_success": np.asarray(ours.get("nominal_success", success), bool),
        "grasps/nominal_failure": np.asarray(ours.get("nominal_failure", np.where(success, 0, UNSPECIFIED)), np.uint8),
        "grasps/failure_phase": np.full(n, -1, np.int8), "grasps/flagged": np.zeros(n, bool),
        **{f"grasps/{q}": np.full(n, np.nan, np.float32) for q in QUALITY_UNITS},
        "negatives/object_index": np.zeros(0, np.int32), "negatives/object_from_gripper": np.zeros((0, 4, 4)),
        "negatives/width": np.zeros(0), "negatives/width_mm": np.zeros(0, np.float32),
        "negatives/colliding_parts": np.zeros(0, np.uint32),
        "mesh/vertices": np.asarray(mesh.vertices, np.float64), "mesh/faces": np.asarray(mesh.faces, np.int32),
    }
    info = {
        "mass": float(obj.get("mass", np.nan)), "friction": float(obj.get("friction", np.nan)),
        "center_mass": np.asarray(obj.get("com", mesh.center_mass), np.float64),
        "scale": scale, "source_units": "acronym", "mesh_file": rel, "mesh_sha256": file_sha256(mesh_path),
        "mesh_artifact": "", "volume": float(obj.get("volume", np.nan if rec["volume_m3"] is None else rec["volume_m3"])),  # NaN: the file gives none and the mesh is open
        "triangles": rec["faces"], "vertices": rec["vertices"], "edge_length_mean": rec["edge_length_mean"],
        "edge_length_std": rec["edge_length_std"], "candidates": n, "collision_free": n, "evaluated": n,
        "successes": int(success.sum()),
        # FleX's label, on the mesh ACRONYM simulated: not ours to judge
        "simulated_as": "acronym", "parts_p99_mm": np.nan, "parts_max_mm": np.nan, "flagged": False,
    }
    return ObjectRows(path.stem, info, g, {"import": file_sha256(path)},
                      {f"grasps/source_quality/{k}": v for k, v in extra.items()})


def import_acronym(files: list[str | os.PathLike], out: str | os.PathLike, gripper_dir: str | os.PathLike,
                   split_table: str | os.PathLike | None = None) -> dict[str, Any]:
    """ACRONYM files -> one dataset store of our layout (objects in the order given)."""
    import h5py

    gripper = load_gripper(gripper_dir)
    files = [Path(p) for p in files]
    keys: set[str] = set()
    for p in files:
        with h5py.File(p, "r") as f:
            if FLEX in f:
                keys |= {k for k in f[FLEX].keys() if k != "object_in_gripper"}
    flex_keys = sorted(keys)
    rows = [read_acronym_object(p, gripper, flex_keys) for p in files]
    ids = [r.object_id for r in rows]
    if len(set(ids)) != len(ids):
        raise ValueError("acronym-import: two files give the same object id (file stem)")
    splits = read_split_table(split_table) if split_table else dict.fromkeys(ids, "train")
    extra_fields = {f"grasps/source_quality/{k}": Field("float64", (), ("grasp",), None,
                                                        f"ACRONYM grasps/qualities/flex/{k}") for k in flex_keys}
    record = {"objects": len(rows), "grasps": sum(len(r.ragged["grasps/width"]) for r in rows), "negatives": 0,
              "rejected": [], "source": "ACRONYM", "not_evaluated_code": NOT_EVALUATED}
    meta = {"schema_version": 1, "stage": "acronym-import", "object_id": None, "gripper": gripper.name,
            "status": "ok", "params": {"files": [p.name for p in files]}, "config": {},
            "code_version": __version__, "libs": lib_versions(),
            "inputs": {p.name: file_sha256(p) for p in files}, "record": record}
    write_dataset(out, [(r.object_id, r.counts()) for r in rows], rows, splits, meta, extra_fields)
    return record
