"""Objects in: the manifest, mesh import (formats, units, sha256) and the canonical mesh."""

from __future__ import annotations

import csv
import os
import struct
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .config import MANIFEST_SCHEMA, validate
from .errors import Rejection, StageError
from .store import file_sha256

if TYPE_CHECKING:  # trimesh is imported where a mesh is read, not to read a manifest
    import trimesh

MANIFEST_COLUMNS = ("object_id", "path", "sha256", "units", "source", "license")
# The schema's optional ``class`` column (the object's class, on into the dataset's objects/class)
# and ``group`` column (objects the split keeps together) are not among the columns
# ``graspfactory manifest`` writes; ``graspfactory make-parts`` writes both.
MESH_SUFFIXES = {".obj", ".stl", ".ply", ".off", ".glb", ".gltf", ".step", ".stp"}
#: Formats whose coordinates are in metres after loading (STEP declares its unit and is
#: converted to metres by cascadio; glTF is metres by specification).
SELF_DESCRIBING = {".step", ".stp", ".glb", ".gltf"}
UNIT_SCALE = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254}
#: What trimesh's readers raise on a file they cannot parse: a fault of the input, so the object is
#: rejected. Seen here: ValueError (a truncated OBJ, OFF or GLB), KeyError (a PLY header without
#: its properties), FileNotFoundError (a glTF whose buffer is missing, a STEP file the converter
#: made nothing of; the file itself was checked to exist before). Anything else (a reader that
#: is not installed, no memory, a full disk or a permission, a bug) fails the job loudly:
#: a run that ends green with a report must not hide a broken environment.
INPUT_ERRORS = (ValueError, KeyError, IndexError, EOFError, struct.error, zlib.error, FileNotFoundError)


@dataclass(frozen=True)
class ObjectEntry:
    object_id: str
    path: Path  # absolute
    sha256: str
    units: str
    source: str = ""
    license: str = ""
    object_class: str = ""  # the manifest's optional ``class`` column ("" for none)
    group: str = ""  # the manifest's optional ``group`` column: the split keeps a group together

    def scale(self) -> float:
        """Metres per file unit."""
        suffix = self.path.suffix.lower()
        if self.units == "auto":
            if suffix not in SELF_DESCRIBING:
                raise StageError(self.object_id, "import",
                                 f"units 'auto' needs a format that declares its unit (STEP, glTF); "
                                 f"{suffix} does not: give m, cm, mm, in or a number")
            return 1.0
        if suffix in SELF_DESCRIBING and self.units != "m":
            raise StageError(self.object_id, "import",
                             f"{suffix} files are read in metres from their own unit declaration; "
                             f"set units to 'auto' (got {self.units!r})")
        return metres_per_unit(self.units)


def metres_per_unit(units: str) -> float:
    """``m``, ``cm``, ``mm``, ``in`` or a number of metres per unit."""
    return UNIT_SCALE[units] if units in UNIT_SCALE else float(units)


def read_manifest(path: str | os.PathLike) -> list[ObjectEntry]:
    """Read and validate a manifest TSV; paths are resolved relative to its folder."""
    path = Path(path)
    base = path.resolve().parent
    entries, seen = [], set()
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader((ln for ln in f if not ln.startswith("#")), delimiter="\t")]
    for i, row in enumerate(rows, start=2):
        row = {k: (v or "").strip() for k, v in row.items() if k is not None}
        try:
            validate(row, MANIFEST_SCHEMA, f"{path} line {i}")
        except ValueError as e:
            raise ValueError(str(e)) from None
        if row["object_id"] in seen:
            raise ValueError(f"{path} line {i}: duplicate object_id {row['object_id']!r}")
        seen.add(row["object_id"])
        entries.append(ObjectEntry(row["object_id"], (base / row["path"]).resolve(), row["sha256"],
                                   row["units"], row.get("source", ""), row.get("license", ""),
                                   row.get("class", ""), row.get("group", "")))
    return entries


def manifest_entry(manifest: str | os.PathLike, object_id: str) -> ObjectEntry:
    for e in read_manifest(manifest):
        if e.object_id == object_id:
            return e
    raise StageError(object_id, "import", f"not in manifest {manifest}")


def write_manifest(folder: str | os.PathLike, out: str | os.PathLike, units: str,
                   source: str = "", license: str = "") -> int:
    """Write a manifest for every mesh file under ``folder``; returns the number of rows.

    Object ids come from the file's path relative to ``folder`` (separators become ``__``).
    """
    folder, out = Path(folder).resolve(), Path(out).resolve()
    files = sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in MESH_SUFFIXES)
    rows = []
    for p in files:
        rel = p.relative_to(folder)
        oid = "__".join(rel.with_suffix("").parts)
        oid = "".join(c if (c.isalnum() or c in "_.-") else "_" for c in oid)
        u = "auto" if p.suffix.lower() in SELF_DESCRIBING else units
        rows.append((oid, os.path.relpath(p, out.parent), file_sha256(p), u, source, license))
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="") as f:
        w = csv.writer(f, delimiter="\t", lineterminator="\n")
        w.writerow(MANIFEST_COLUMNS)
        w.writerows(rows)
    return len(rows)


def load_mesh_file(path: str | os.PathLike, scale: float, object_id: str = "?") -> tuple[trimesh.Trimesh, int]:
    """Load any supported mesh file as one triangle mesh in metres.

    Every body of the file is kept (a scene's geometries are concatenated with their transforms).

    Returns
    -------
    mesh : the concatenated mesh, vertices merged, degenerate and duplicate faces removed
    n_geometries : how many separate geometries (parts, solids) the file held
    """
    import trimesh  # here, not at the top: reading a manifest (every Snakemake start) needs none

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise Rejection(object_id, "import", f"unsupported format {path.suffix!r} ({path.name})")
    if suffix.lstrip(".") not in trimesh.available_formats():
        # a supported format whose reader is missing here (STEP needs cascadio): the environment's
        # fault, not the file's
        raise StageError(object_id, "import", f"no {suffix} reader in this environment (trimesh "
                         f"{trimesh.__version__} lists {sorted(trimesh.available_formats())}); "
                         "install the package's pinned dependencies")
    try:
        loaded = trimesh.load(str(path), force=None, process=False)
    except INPUT_ERRORS as e:
        raise Rejection(object_id, "import", f"cannot read {path.name}: {type(e).__name__}: {e}") from e
    except Exception as e:
        raise StageError(object_id, "import", f"reading {path.name} failed for a reason that is not the "
                         f"file's: {type(e).__name__}: {e}") from e
    if isinstance(loaded, trimesh.Scene):
        geoms = [g for g in loaded.dump(concatenate=False) if isinstance(g, trimesh.Trimesh)]
    elif isinstance(loaded, trimesh.Trimesh):
        geoms = [loaded]
    else:
        geoms = []
    geoms = [g for g in geoms if len(g.faces)]
    if not geoms:
        raise Rejection(object_id, "import", f"{path.name} holds no triangles")
    mesh = trimesh.util.concatenate(geoms) if len(geoms) > 1 else geoms[0].copy()
    mesh = canonical_mesh(mesh.vertices * scale, mesh.faces)
    if len(mesh.faces) == 0:
        raise Rejection(object_id, "import", f"{path.name}: every triangle is degenerate")
    if not np.all(np.isfinite(mesh.vertices)):
        raise Rejection(object_id, "import", f"{path.name}: non-finite vertex coordinates")
    return mesh, len(geoms)


def canonical_mesh(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    """Merge coincident vertices, drop degenerate/duplicate faces and unused vertices.

    Vertices closer than 1e-9 m are merged (trimesh's merge tolerance is relative to its
    ``tol.merge`` of 1e-8 in model units; metres here), which rejoins STEP faces tessellated apart.
    """
    import trimesh  # here, not at the top: reading a manifest (every Snakemake start) needs none

    m = trimesh.Trimesh(np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64),
                        process=False, validate=False)
    m.merge_vertices(merge_tex=True, merge_norm=True)
    m.update_faces(m.nondegenerate_faces(height=1e-12))
    m.update_faces(m.unique_faces())
    m.remove_unreferenced_vertices()
    return m


def import_object(entry: ObjectEntry) -> tuple[trimesh.Trimesh, dict]:
    """Import one manifest entry: check its sha256, load it in metres, describe it.

    Raises :class:`StageError` when the file is missing or changed (fails loudly) and
    :class:`Rejection` when it cannot be used as a mesh.
    """
    oid = entry.object_id
    if not entry.path.is_file():
        raise StageError(oid, "import", f"file not found: {entry.path}")
    digest = file_sha256(entry.path)
    if digest != entry.sha256:
        raise StageError(oid, "import", f"sha256 of {entry.path.name} is {digest}, manifest says "
                         f"{entry.sha256}: the file changed; update the manifest if that is intended")
    mesh, n_geoms = load_mesh_file(entry.path, entry.scale(), oid)
    return mesh, {"source_file": entry.path.name, "source_sha256": digest, "units": entry.units,
                  "scale_to_m": entry.scale(), "geometries": n_geoms}
