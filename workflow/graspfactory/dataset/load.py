"""Readers of the merged dataset: one object without reading the store, or a pass over a split.

>>> import graspfactory
>>> ds = graspfactory.load("results/dataset/franka_panda.zarr")
>>> obj = ds.object("hanger")              # reads only that object's rows
>>> obj.poses[obj.success]                 # (k, 4, 4) successful grasps, object frame
>>> obj.success_probability[obj.evaluated]   # each evaluated grasp's fraction of successful trials
>>> for obj in ds.iter_objects("train"):   # a pass over a split, read in whole shards
...     ...

xarray opens the same store: ``xarray.open_zarr(path, group="grasps")`` (dims grasp, row, col, ...).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..store import NAMESPACE, open_read
from .layout import ADDED_LATER, FAILURE_VALUES, RAGGED, SPLITS

_BLOCK_ROWS = 1 << 18  # rows per read in a pass (a few shards of the pose array)


def manifest_of(store: str | os.PathLike) -> tuple[Path, dict] | None:
    """The manifest the workflow's merge writes beside a dataset store (``<gripper>.manifest.json``
    beside ``<gripper>.zarr``) and its content; None where there is none."""
    store = Path(store)
    path = store.with_name(store.name.removesuffix(".zarr") + ".manifest.json")
    return (path, json.loads(path.read_text())) if path.is_file() else None


@dataclass
class ObjectData:
    """One object of the dataset: its values, grasps, collision negatives and mesh."""

    object_id: str
    index: int
    info: dict[str, Any]
    grasps: dict[str, np.ndarray]
    negatives: dict[str, np.ndarray]
    vertices: np.ndarray
    faces: np.ndarray
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def split(self) -> str:
        return self.info["split"]

    @property
    def poses(self) -> np.ndarray:
        """(n, 4, 4) float64 ``object_from_gripper``."""
        return self.grasps["object_from_gripper"]

    @property
    def success(self) -> np.ndarray:
        return self.grasps["success"]

    @property
    def evaluated(self) -> np.ndarray:
        return self.grasps["evaluated"]

    @property
    def success_probability(self) -> np.ndarray:
        """The fraction of each grasp's trials that succeeded (NaN where not evaluated); the
        label ``success`` is this at or above the config's threshold."""
        return self.grasps["success_probability"]

    def successful_grasps(self) -> tuple[np.ndarray, np.ndarray]:
        """The successful evaluated grasps: (poses (k, 4, 4) ``object_from_gripper``, widths (k,) m)."""
        ok = np.asarray(self.success & self.evaluated, bool)
        return self.poses[ok], np.asarray(self.grasps["width"])[ok]

    def failure_names(self) -> np.ndarray:
        return np.array([FAILURE_VALUES[int(c)] for c in self.grasps["failure"]], dtype=object)

    def mesh(self):
        """The repaired mesh as a ``trimesh.Trimesh`` (metres, object frame)."""
        import trimesh

        return trimesh.Trimesh(self.vertices, self.faces, process=False)


class Dataset:
    """A merged dataset store, opened lazily: only offsets and the object table are read up front."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self._g = open_read(self.path)
        self.meta: dict[str, Any] = dict(self._g.attrs[NAMESPACE])
        self.gripper: str = self.meta.get("gripper") or ""
        self.ends = {e: np.asarray(self._g[f"meta/{e}"][...], np.int64) for e in RAGGED}
        self._objects = {k: np.asarray(a[...]) for k, a in self._g["objects"].arrays()}
        for name, default in ADDED_LATER.items():  # an object field added to the layout later
            group, key = name.split("/", 1)
            if group == "objects" and key not in self._objects:
                self._objects[key] = np.full(len(self._objects["object_id"]), default,
                                             self._objects["object_id"].dtype if isinstance(default, str) else None)
        self._artifact_names = list(self._g["objects/artifact_sha256"].attrs.get("artifacts", []))
        self.object_ids: list[str] = [str(s) for s in self._objects["object_id"]]
        self._index = {o: i for i, o in enumerate(self.object_ids)}
        if len(self._index) != len(self.object_ids):
            raise ValueError(f"{self.path}: an object id appears twice")
        missing = [name for fields in RAGGED.values() for name in fields
                   if name not in self._g and name not in ADDED_LATER]
        if missing:
            raise ValueError(f"{self.path}: no {', '.join(missing)}: a dataset of an older layout; merge it again")
        self._arrays = {}
        for e, fields in RAGGED.items():
            end = int(self.ends[e][-1]) if len(self.ends[e]) else 0
            for name, f in fields.items():  # a field added to the layout later reads as its default
                self._arrays[name] = self._g[name] if name in self._g else np.full(end, ADDED_LATER[name], f.dtype)
        self._extra = {}
        if "grasps" in self._g and "source_quality" in self._g["grasps"]:
            self._extra = {f"grasps/source_quality/{k}": a for k, a in self._g["grasps/source_quality"].arrays()}
        for e, fields in RAGGED.items():
            end = int(self.ends[e][-1]) if len(self.ends[e]) else 0
            for name in fields:
                if self._arrays[name].shape[0] != end:
                    raise ValueError(f"{self.path}: {name} has {self._arrays[name].shape[0]} rows, "
                                     f"meta/{e}[-1] says {end}")

    # --- the object table -----------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.object_ids)

    def __contains__(self, object_id: str) -> bool:
        return object_id in self._index

    @property
    def objects(self) -> dict[str, np.ndarray]:
        """The per-object table (``objects/*``), one row per object."""
        return self._objects

    def split(self, name: str) -> list[str]:
        """The object ids of one split, in dataset order."""
        if name not in SPLITS:
            raise ValueError(f"split must be one of {SPLITS}, got {name!r}")
        return [o for o, s in zip(self.object_ids, self._objects["split"]) if s == name]

    def rows(self, object_id: str | int, ends: str = "object_ends") -> slice:
        i = self._index[object_id] if isinstance(object_id, str) else int(object_id)
        e = self.ends[ends]
        return slice(int(e[i - 1]) if i else 0, int(e[i]))

    # --- reading --------------------------------------------------------------------------------
    def object(self, object_id: str | int, fields: list[str] | None = None) -> ObjectData:
        """One object's data; reads only the chunks that hold its rows.

        ``fields`` limits the read to some arrays (``"grasps/success"``, ``"mesh/faces"``, ...;
        the mesh is always read): each array costs about 1-2 ms, so a training loop that needs
        poses and labels reads a fifth of the time.
        """
        i = self._index[object_id] if isinstance(object_id, str) else int(object_id)
        if not 0 <= i < len(self.object_ids):
            raise KeyError(object_id)
        wanted = None if fields is None else set(fields) | {"mesh/vertices", "mesh/faces"}
        parts = {}
        for e, names in RAGGED.items():
            s = self.rows(i, e)
            for name in names:
                if wanted is None or name in wanted:
                    parts[name] = np.asarray(self._arrays[name][s])
        s = self.rows(i)
        extra = {k.split("/")[-1]: np.asarray(a[s]) for k, a in self._extra.items()}
        return self._assemble(i, parts, extra)

    def iter_objects(self, split: str | None = None) -> Iterator[ObjectData]:
        """Every object (of ``split``), in dataset order, reading the arrays in large blocks."""
        wanted = None if split is None else set(self.split(split))
        n = len(self.object_ids)
        i = 0
        while i < n:
            # objects [i, j): as many as fit in one block of grasp rows (at least one)
            start = int(self.ends["object_ends"][i - 1]) if i else 0
            j = int(np.searchsorted(self.ends["object_ends"], start + _BLOCK_ROWS, side="right"))
            j = min(max(j, i + 1), n)
            if wanted is not None and not any(self.object_ids[k] in wanted for k in range(i, j)):
                i = j
                continue
            blocks, base = {}, {}
            for e, fields in RAGGED.items():
                lo = int(self.ends[e][i - 1]) if i else 0
                hi = int(self.ends[e][j - 1])
                base[e] = lo
                for name in fields:
                    blocks[name] = np.asarray(self._arrays[name][lo:hi])
            lo, hi = base["object_ends"], int(self.ends["object_ends"][j - 1])
            xblocks = {k.split("/")[-1]: np.asarray(a[lo:hi]) for k, a in self._extra.items()}
            for k in range(i, j):
                if wanted is not None and self.object_ids[k] not in wanted:
                    continue
                parts = {}
                for e, fields in RAGGED.items():
                    s = self.rows(k, e)
                    for name in fields:
                        parts[name] = blocks[name][s.start - base[e]:s.stop - base[e]]
                s = self.rows(k)
                extra = {x: v[s.start - lo:s.stop - lo] for x, v in xblocks.items()}
                yield self._assemble(k, parts, extra)
            i = j

    def _assemble(self, i: int, parts: dict[str, np.ndarray], extra: dict[str, np.ndarray]) -> ObjectData:
        info: dict[str, Any] = {}
        for k, v in self._objects.items():
            x = v[i]
            if k == "artifact_sha256":
                info[k] = {a: str(d) for a, d in zip(self._artifact_names, x)}
            elif isinstance(x, np.ndarray):
                info[k] = x
            elif isinstance(x, np.generic):
                info[k] = x.item()
            else:  # a string of a StringDType array is already a str
                info[k] = x
        grasps = {k.split("/", 1)[1]: v for k, v in parts.items() if k.startswith("grasps/")}
        negatives = {k.split("/", 1)[1]: v for k, v in parts.items() if k.startswith("negatives/")}
        return ObjectData(self.object_ids[i], i, info, grasps, negatives, parts["mesh/vertices"],
                          parts["mesh/faces"], extra)

    def check(self) -> None:
        """Every invariant of the layout (reads the offsets and object indices, not the poses)."""
        for e in RAGGED:
            ends = self.ends[e]
            if len(ends) != len(self.object_ids):
                raise ValueError(f"{self.path}: meta/{e} has {len(ends)} entries for {len(self.object_ids)} objects")
            if len(ends) and (np.any(np.diff(ends) < 0) or ends[0] < 0):
                raise ValueError(f"{self.path}: meta/{e} is not non-decreasing")
        counts = {e: np.diff(self.ends[e], prepend=0) for e in RAGGED}
        owner = {e: np.repeat(np.arange(len(c), dtype=np.int32), c) for e, c in counts.items()}
        for group, e in (("grasps", "object_ends"), ("negatives", "negative_ends")):
            if not np.array_equal(np.asarray(self._arrays[f"{group}/object_index"][...]), owner[e]):
                raise ValueError(f"{self.path}: {group}/object_index disagrees with meta/{e}")
        faces = np.asarray(self._arrays["mesh/faces"][...])
        if faces.size and (faces.min() < 0 or np.any(faces.max(axis=1) >= counts["vertex_ends"][owner["face_ends"]])):
            raise ValueError(f"{self.path}: a mesh face indexes a vertex outside its object")
        for s in self._objects["split"]:
            if s not in SPLITS:
                raise ValueError(f"{self.path}: unknown split {s!r}")
        ev, ok = np.asarray(self._arrays["grasps/evaluated"][...]), np.asarray(self._arrays["grasps/success"][...])
        if np.any(ok & ~ev):
            raise ValueError(f"{self.path}: a grasp is successful but was never evaluated")
        p = np.asarray(self._arrays["grasps/success_probability"][...])
        if np.any(np.isnan(p) == ev) or np.any((p[ev] < 0) | (p[ev] > 1)):
            raise ValueError(f"{self.path}: success_probability is not in [0, 1] exactly where grasps were evaluated")


def load(path: str | os.PathLike) -> Dataset:
    """Open a merged dataset store (``results/dataset/<gripper>.zarr``)."""
    return Dataset(path)
