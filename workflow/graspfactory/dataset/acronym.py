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

The ``classes`` layout is the one SE(3)-DiffusionFields (Urain et al. 2023,
robotgradient/grasp_diffusion) reads: ``grasps/<Class>/<stem>.h5``, ``meshes/<Class>/<stem>.obj``
(``object/file``, whose second component is the class) and ``sdf/<Class>/<stem>.json``, a pickle of
points sampled around the mesh with their signed distance (:func:`se3dif_sdf`). Its reader cuts the
mesh's file name at the first '.', so the stem is the object id with '.' turned into '_'. Only the
train and val objects go by default (SE(3)-DiF splits what it reads again, at random), and only
objects with both a successful and a failed grasp (``AcronymAndSDFDataset`` draws from both).

Import reads ACRONYM files (``object/file`` relative to the folder above ``grasps/``, in either
layout) into a dataset store of our layout: every grasp evaluated, labelled by
``object_in_gripper``; failures have no reason (``failed_unspecified``); the other
``qualities/flex/*`` figures are kept in ``grasps/source_quality/*`` and written back on export, so
import then export gives the same file contents for transforms and labels. The class is the
second component of ``object/file`` (``meshes/Mug/...``), where it has one.
"""

from __future__ import annotations

import io
import logging
import os
import pickle
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__, seeds
from ..errors import InputError
from ..grippers import Gripper, load_gripper
from ..store import file_sha256, lib_versions, partial_path
from .layout import NOT_EVALUATED, QUALITY_UNITS, SPLITS, UNSPECIFIED, Field
from .load import Dataset, ObjectData
from .merge import ObjectRows, read_split_table, write_dataset
from .training import sample_surface

log = logging.getLogger(__name__)

FLEX = "grasps/qualities/flex"
GF = "grasps/qualities/graspfactory"

LAYOUTS = ("flat", "classes")
#: The class of the objects that have none (``objects/class`` empty), in the ``classes`` layout.
DEFAULT_CLASS = "GraspFactory"
#: The splits the ``classes`` layout exports unless told: SE(3)-DiF splits the files it finds again,
#: at random (its PointcloudAcronymAndSDFDataset) or by file name (AcronymAndSDFDataset), so a test
#: object exported would be trained on.
CLASSES_SPLITS = ("train", "val")
#: A class folder's name (the manifest schema's pattern): one path component, nothing a glob reads.
CLASS_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")

#: SE(3)-DiF's SDF points, as its scripts/create_data/generate_mesh_sdf.py makes them with
#: sample_sdf_near_surface of TheCamusean/mesh_to_sdf (mesh_to_sdf/surface_point_cloud.py): points
#: of the surface cloud offset by Gaussian noise of these standard deviations, in units of the
#: mesh's bounding-box diagonal (the mesh it samples is scaled to a diagonal of 1), one equal
#: share each. The widest reaches far from the part (that fork samples nothing uniformly).
SDF_SHELLS = (5.0, 0.45, 0.055, 0.0055)
#: Query points per object: generate_mesh_sdf.py asks for 200,000 (the fork returns 1.84 times that).
SDF_POINTS = 200_000
#: Points of ``pcl``, the surface cloud: the fork's sample_point_count.
PCL_POINTS = 100_000
#: The pickle protocol of the SDF files: the highest Python 3.7 reads (SE(3)-DiF's environment.yml).
SDF_PICKLE_PROTOCOL = 4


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
                   objects: list[str] | None = None, all_grasps: bool = False, layout: str = "flat",
                   splits: Sequence[str] | None = None, sdf_points: int | None = None,
                   pcl_points: int | None = None) -> list[Path]:
    """Write one ACRONYM file (and mesh) per object of ``dataset``; returns the grasp files written.

    Parameters
    ----------
    objects : only these objects (default: every object of ``splits``).
    all_grasps : also the collision-free grasps that were not simulated (labelled 0).
    layout : ``flat`` (``grasps/<id>.h5``, ``meshes/<id>.obj``) or ``classes`` (SE(3)-DiF's:
        ``grasps/<Class>/``, ``meshes/<Class>/``, ``sdf/<Class>/<stem>.json``; see the module).
    splits : the splits exported (default: all for ``flat``, train and val for ``classes``).
    sdf_points, pcl_points : the SDF files' query points and surface points (``classes``; default
        :data:`SDF_POINTS`, :data:`PCL_POINTS`).
    """
    import h5py
    import trimesh

    ds = Dataset(dataset)
    gripper = load_gripper(gripper_dir)
    if ds.gripper and ds.gripper != gripper.name:
        raise ValueError(f"acronym-export: {dataset} holds {ds.gripper} grasps, not {gripper.name}")
    if layout not in LAYOUTS:
        raise InputError(f"acronym-export: layout {layout!r}: one of {', '.join(LAYOUTS)}")
    splits = tuple(splits) if splits is not None else (SPLITS if layout == "flat" else CLASSES_SPLITS)
    if not splits or not set(splits) <= set(SPLITS):
        raise InputError(f"acronym-export: splits {list(splits)}: some of {', '.join(SPLITS)}")
    sdf_points = SDF_POINTS if sdf_points is None else int(sdf_points)
    pcl_points = PCL_POINTS if pcl_points is None else int(pcl_points)
    if layout == "classes" and (sdf_points < len(SDF_SHELLS) or pcl_points < 1):
        raise InputError(f"acronym-export: --sdf-points {sdf_points} and --pcl-points {pcl_points}: "
                         f"at least {len(SDF_SHELLS)} and 1")
    split_of = dict(zip(ds.object_ids, (str(x) for x in ds.objects["split"])))
    for oid in objects or ():
        if oid not in ds:
            raise InputError(f"acronym-export: no object {oid!r} in {dataset}")
        if split_of[oid] not in splits:
            raise InputError(f"acronym-export: object {oid!r} is in the {split_of[oid]} split, which is not "
                             f"exported ({', '.join(splits)}); name its split too")
    ids = list(objects) if objects else [o for o in ds.object_ids if split_of[o] in splits]
    gtype, T = acronym_frame(gripper)
    out = Path(out)
    if layout == "flat":
        (out / "grasps").mkdir(parents=True, exist_ok=True)
        (out / "meshes").mkdir(parents=True, exist_ok=True)
    config_seed = int((ds.meta.get("config") or {}).get("seed", 0))
    names = {}  # (class, stem) -> object id, in the classes layout
    written = []
    for oid in ids:
        o = ds.object(oid)
        sel = np.ones(len(o.poses), bool) if all_grasps else o.evaluated
        if layout == "flat":
            mesh_rel, h5_rel = f"meshes/{oid}.obj", f"grasps/{oid}.h5"
        else:
            cls, stem = _class_and_stem(o)
            if (cls, stem) in names:
                raise InputError(f"acronym-export: objects {names[cls, stem]!r} and {oid!r} both export as "
                                 f"{cls}/{stem} (SE(3)-DiF's reader cuts file names at '.'): rename one")
            names[cls, stem] = oid
            labels = o.success[sel]
            if labels.all() or not labels.any():
                # AcronymAndSDFDataset draws from both the successful and the failed grasps
                log.warning("acronym-export: object %r left out: %s", oid,
                            f"all {len(labels)} of its exported grasps succeed" if labels.all() and len(labels) else
                            f"none of its {len(labels)} exported grasps succeeds")
                continue
            mesh_rel, h5_rel = f"meshes/{cls}/{stem}.obj", f"grasps/{cls}/{stem}.h5"
            for d in ("grasps", "meshes", "sdf"):
                (out / d / cls).mkdir(parents=True, exist_ok=True)
        mesh = o.mesh()
        obj_tmp = partial_path(out / mesh_rel)
        obj_tmp.write_text(trimesh.exchange.obj.export_obj(mesh, include_normals=False, include_texture=False))
        os.replace(obj_tmp, out / mesh_rel)
        if layout == "classes":
            sdf = se3dif_sdf(mesh, sdf_points, pcl_points, seeds.rng_for(config_seed, oid, "acronym_sdf"), oid)
            path = out / "sdf" / cls / f"{stem}.json"
            tmp = partial_path(path)
            tmp.write_bytes(portable_pickle(sdf))
            os.replace(tmp, path)
        mass, volume = float(o.info["mass"]), float(o.info["volume"] or mesh.volume)
        density = mass / volume if volume > 0 else 0.0
        m = mesh.copy()
        m.density = density
        path = out / h5_rel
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


def _class_and_stem(o: ObjectData) -> tuple[str, str]:
    """The object's class folder and file stem in the ``classes`` layout."""
    cls = str(o.info.get("class") or "") or DEFAULT_CLASS
    if not CLASS_PATTERN.match(cls):
        raise InputError(f"acronym-export: object {o.object_id!r}: class {cls!r} is not a folder name "
                         "(letters, digits, '_', '.', '-')")
    return cls, o.object_id.replace(".", "_")


def se3dif_sdf(mesh, n_points: int, n_pcl: int, rng: np.random.Generator, object_id: str = "?") -> dict[str, Any]:
    """The SDF file SE(3)-DiF's ``AcronymAndSDFDataset`` reads, for a mesh in its file's frame.

    Its frame is the mesh scaled to a bounding-box diagonal of 1 and centred on the surface's
    centroid (``generate_mesh_sdf.py``): a point ``x`` of it is ``(x + loc) * scale`` in the mesh's
    frame (metres here; the reader multiplies by ``object/scale`` too, 1 in our files).

    Returns
    -------
    dict with
        loc : (3,) float64, the surface's area-weighted centroid in units of ``scale``.
        scale : float, the mesh's bounding-box diagonal (m).
        xyz : (n_points, 3) float32, query points (:data:`SDF_SHELLS` around surface points).
        sdf : (n_points,) float32, their signed distance to the surface in units of ``scale``:
            negative inside (the winding number above 1/2), positive outside.
        grad_sdf : (n_points, 3) float32, its gradient: the unit vector from the closest surface
            point, outward (the closest face's normal on the surface itself).
        pcl : (n_pcl, 3) float32, points uniform on the surface.
    """
    import point_cloud_utils as pcu

    from ..mesh.metrics import closest_on_faces

    v = np.ascontiguousarray(mesh.vertices, np.float64)
    f = np.ascontiguousarray(mesh.faces, np.int32)
    scale = float(np.linalg.norm(mesh.extents)) if len(f) else 0.0  # trimesh's Trimesh.scale
    if not scale > 0 or not mesh.area > 0:
        raise InputError(f"acronym-export: object {object_id!r}: its mesh has no area, so no SDF")
    loc = np.asarray(mesh.centroid, np.float64) / scale
    surface = sample_surface(v, f, n_pcl, rng)
    per_shell = n_points // len(SDF_SHELLS)
    counts = [per_shell] * len(SDF_SHELLS)
    counts[-1] += n_points - per_shell * len(SDF_SHELLS)
    query = np.concatenate([surface[rng.integers(0, n_pcl, n)] + rng.normal(0.0, sigma * scale, (n, 3))
                            for sigma, n in zip(SDF_SHELLS, counts)])
    xyz = (query / scale - loc).astype(np.float32)
    p = (xyz.astype(np.float64) + loc) * scale  # the stored point, in metres: its distance is the one stored
    closest, _, fid = closest_on_faces(p, mesh)
    inside = np.asarray(pcu.triangle_soup_fast_winding_number(v, f, p)).reshape(-1) > 0.5
    sign = np.where(inside, -1.0, 1.0)
    offset = p - closest
    dist = np.linalg.norm(offset, axis=1)
    on_surface = dist <= 1e-12 * scale
    grad = sign[:, None] * offset / np.where(on_surface, 1.0, dist)[:, None]
    grad[on_surface] = np.asarray(mesh.face_normals)[fid[on_surface]]
    return {"loc": loc, "scale": scale, "xyz": xyz, "sdf": (sign * dist / scale).astype(np.float32),
            "grad_sdf": grad.astype(np.float32), "pcl": (surface / scale - loc).astype(np.float32)}


class _PortablePickler(pickle.Pickler):
    """Arrays as ``numpy.ndarray(shape, dtype, bytearray)``: NumPy 2 pickles its arrays through
    ``numpy._core``, which NumPy 1 (SE(3)-DiF pins 1.21.6) cannot import."""

    def reducer_override(self, obj):
        if isinstance(obj, np.ndarray):
            a = np.ascontiguousarray(obj)
            return np.ndarray, (a.shape, a.dtype.str, bytearray(a.tobytes()))
        return NotImplemented


def portable_pickle(obj: Any) -> bytes:
    """``obj`` pickled at :data:`SDF_PICKLE_PROTOCOL`, its arrays readable by NumPy 1 and 2; the same
    bytes for the same values."""
    buf = io.BytesIO()
    _PortablePickler(buf, protocol=SDF_PICKLE_PROTOCOL).dump(obj)
    return buf.getvalue()


def _read_str(v) -> str:
    v = v[()]
    return v.decode() if isinstance(v, bytes) else str(v)


def _acronym_root(path: Path) -> Path:
    """The folder ``object/file`` is relative to: the one above ``grasps/`` (``grasps/<file>.h5`` or,
    in SE(3)-DiF's layout, ``grasps/<Class>/<file>.h5``), else the file's folder's parent."""
    for folder in (path.parent, path.parent.parent):
        if folder.name == "grasps":
            return folder.parent
    return path.parent.parent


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
    root = _acronym_root(path)
    mesh_path = root / rel
    if not mesh_path.exists():
        raise FileNotFoundError(f"acronym-import {path.name}: mesh {rel!r} not found under {root}")
    parts = rel.split("/")
    object_class = parts[1] if len(parts) > 2 and CLASS_PATTERN.match(parts[1]) else ""  # meshes/<Class>/...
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
        # FleX's hand starts at its pose
        "grasps/approach_stop": np.zeros(n, np.float32), "grasps/approach_stopped": np.zeros(n, np.uint16),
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
        "class": object_class,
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
