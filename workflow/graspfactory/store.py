"""The one place that reads and writes Zarr artifacts.

Every stage writes one store per (object[, gripper]) with

- arrays, each with ``dimension_names`` and (where it has one) a ``units`` attribute;
- one namespaced attribute ``attrs["graspfactory"]`` holding the provenance::

    {schema_version, stage, object_id, gripper, status, reason, rejected_by, seed, params,
     inputs: {name: sha256}, code_version, libs: {...}, record: {...}}

``status`` is ``"ok"`` or ``"rejected"``; a rejected store has a ``reason`` and ``rejected_by``
(the stage that turned the object away) and usually no arrays.

Writes are atomic: the store is built in a sibling ``<name>.partial-<pid>`` folder and renamed into
place only when complete, so an interrupted run never leaves a half-written store under the real
name. Nothing time- or host-dependent goes into a store, so a rerun is byte-identical.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import warnings
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import numpy as np
import zarr
from zarr.codecs import ZstdCodec
from zarr.errors import ZarrUserWarning
from zarr.storage import LocalStore

from . import __version__

# Snakemake marks every directory() output, so every store the workflow writes, with an empty
# `.snakemake_timestamp` file inside it; zarr warns about that file whenever it lists a group's
# members. The file is Snakemake's, expected and harmless, and no user can act on the warning:
# exactly that one is ignored (any other unrecognised object in a store is still reported).
warnings.filterwarnings("ignore", message=r"Object at \.snakemake_timestamp is not recognized",
                        category=ZarrUserWarning)

SCHEMA_VERSION = 1
NAMESPACE = "graspfactory"
_LIBS = ("numpy", "scipy", "trimesh", "zarr", "point-cloud-utils", "fast-simplification",
         "manifold3d", "python-fcl", "embreex", "cascadio", "sapien", "coacd")
# Target chunk size for per-object stores (bytes); they are small, so unsharded.
_CHUNK_BYTES = 1 << 20


@dataclass
class Array:
    """An array to store, with its dimension names and optional unit."""

    data: np.ndarray
    dims: tuple[str, ...]
    units: str | None = None
    attrs: dict[str, Any] = field(default_factory=dict)


def lib_versions() -> dict[str, str]:
    """Versions of the libraries whose numerics the artifacts depend on."""
    out = {}
    for name in _LIBS:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "absent"
    return out


def file_sha256(path: str | os.PathLike) -> str:
    """sha256 hex digest of one file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def store_digest(path: str | os.PathLike) -> str:
    """sha256 over a store folder (relative paths and bytes of every file, in sorted order)."""
    root = Path(path)
    if root.is_file():
        return file_sha256(root)
    h = hashlib.sha256()
    for p in sorted(q for q in root.rglob("*") if q.is_file()):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(file_sha256(p).encode())
    return h.hexdigest()


def _chunks(shape: tuple[int, ...], itemsize: int) -> tuple[int, ...]:
    row = int(np.prod(shape[1:], dtype=np.int64)) * itemsize if len(shape) > 1 else itemsize
    rows = max(1, min(max(shape[0], 1), _CHUNK_BYTES // max(row, 1)))
    return (rows,) + tuple(max(1, s) for s in shape[1:])


def partial_path(target: str | os.PathLike, keep_suffix: bool = False) -> Path:
    """The temporary sibling to write ``target`` under before renaming it into place (atomic), with
    the ones a killed run left for the same target removed first, so none of them lingers.

    ``keep_suffix``: the name ends with the target's suffix (``plot.partial-<pid>.png``), for
    writers that choose the format by it."""
    target = Path(target)
    if keep_suffix:
        stale, name = f"{target.stem}.partial-*{target.suffix}", f"{target.stem}.partial-{os.getpid()}{target.suffix}"
    else:
        stale, name = f"{target.name}.partial-*", f"{target.name}.partial-{os.getpid()}"
    for p in target.parent.glob(stale):
        if p.is_dir():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
    return target.parent / name


def write_atomic(path: str | os.PathLike, data: bytes | str) -> Path:
    """``data`` (text is written as UTF-8) to ``path`` through a temporary sibling renamed into
    place: a reader never sees it half written, and a killed writer leaves no file at ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(path)
    tmp.write_bytes(data.encode() if isinstance(data, str) else data)
    os.replace(tmp, path)
    return path


def write_store(path: str | os.PathLike, arrays: dict[str, Array], meta: dict[str, Any],
                consolidate: bool = False) -> Path:
    """Write a store atomically.

    Parameters
    ----------
    path : target folder (``*.zarr``); replaced if it exists.
    arrays : name -> :class:`Array`; names may contain ``/`` for subgroups.
    meta : the provenance dict stored under ``attrs["graspfactory"]``.
    consolidate : write consolidated metadata (for the large merged stores; per-object stores are
        a handful of arrays and skip it).
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(target)
    root = zarr.open_group(store=LocalStore(tmp), mode="w", zarr_format=3)
    root.attrs[NAMESPACE] = jsonable(meta)
    for name in sorted(arrays):
        spec = arrays[name]
        data = np.ascontiguousarray(spec.data)
        if data.ndim != len(spec.dims):
            raise ValueError(f"array {name!r}: {data.ndim} dims but names {spec.dims}")
        group = root
        *parents, leaf = name.split("/")
        for p in parents:
            group = group.require_group(p)
        attrs = dict(spec.attrs)
        if spec.units:
            attrs["units"] = spec.units
        arr = group.create_array(
            leaf,
            shape=data.shape,
            dtype=data.dtype,
            chunks=_chunks(data.shape, data.dtype.itemsize),
            compressors=[ZstdCodec(level=3)],
            dimension_names=list(spec.dims),
            attributes=jsonable(attrs),
            fill_value=0,
        )
        if data.size:
            arr[...] = data
    if consolidate:
        zarr.consolidate_metadata(LocalStore(tmp))
    if target.exists():
        shutil.rmtree(target)
    os.replace(tmp, target)
    return target


def read_meta(path: str | os.PathLike) -> dict[str, Any]:
    """The provenance dict of a store."""
    g = zarr.open_group(store=LocalStore(Path(path), read_only=True), mode="r")
    return dict(g.attrs[NAMESPACE])


def read_arrays(path: str | os.PathLike, names: list[str] | None = None) -> dict[str, np.ndarray]:
    """Read arrays of a store into memory (all, or the named ones)."""
    g = zarr.open_group(store=LocalStore(Path(path), read_only=True), mode="r")
    out: dict[str, np.ndarray] = {}

    def visit(group, prefix=""):
        for key, member in group.members():
            full = f"{prefix}{key}"
            if isinstance(member, zarr.Group):
                visit(member, full + "/")
            elif names is None or full in names:
                out[full] = member[...]

    visit(g)
    if names is not None:
        missing = set(names) - set(out)
        if missing:
            raise KeyError(f"{path}: no arrays {sorted(missing)}")
    return out


def provenance(
    *,
    stage: str,
    object_id: str,
    params: dict[str, Any],
    inputs: dict[str, str],
    seed: int | None = None,
    gripper: str | None = None,
    status: str = "ok",
    reason: str | None = None,
    rejected_by: str | None = None,
    record: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Build the provenance dict for :func:`write_store`."""
    return {
        "schema_version": SCHEMA_VERSION,
        "stage": stage,
        "object_id": object_id,
        "gripper": gripper,
        "status": status,
        "reason": reason,
        "rejected_by": rejected_by,
        "seed": seed,
        "params": params,
        "inputs": dict(sorted(inputs.items())),
        "code_version": __version__,
        "libs": lib_versions(),
        "record": record or {},
    }


def jsonable(x: Any) -> Any:
    """Plain JSON types (numpy scalars and arrays converted; NaN kept out)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return None if not np.isfinite(v) else v
    return x


# --- The merged dataset: large flat arrays, chunked about 1 MiB and sharded -----------------------

#: Chunks per shard along the first axis: shards of about 16 MiB, so a random read of one object
#: touches a ~1 MiB chunk, and a full pass reads whole shards.
_CHUNKS_PER_SHARD = 16


def dataset_chunks(rows: int, tail: tuple[int, ...], itemsize: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """(chunks, shards) for a flat array of ``rows`` rows of shape ``tail``."""
    row_bytes = max(1, int(np.prod(tail, dtype=np.int64)) * itemsize)
    chunk_rows = max(1, min(max(rows, 1), _CHUNK_BYTES // row_bytes))
    shard_rows = chunk_rows * max(1, min(_CHUNKS_PER_SHARD, -(-max(rows, 1) // chunk_rows)))
    tail = tuple(max(1, s) for s in tail)
    return (chunk_rows,) + tail, (shard_rows,) + tail


class FlatWriter:
    """Write a store of flat arrays of known length by appending rows, in shard-sized writes.

    Every array is declared with its final number of rows (:meth:`declare`), then filled in order
    with :meth:`append`; rows are buffered until a whole shard can be written, so memory stays at
    about one shard per array whatever the dataset's size. :meth:`close` checks that every array got
    exactly its rows, writes consolidated metadata and renames the store into place (atomic, as
    :func:`write_store`). Strings (``dtype=str``) are stored as variable-length UTF-8.
    """

    def __init__(self, path: str | os.PathLike):
        self.target = Path(path)
        self.target.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = partial_path(self.target)
        if self.tmp.exists():
            shutil.rmtree(self.tmp)
        self.root = zarr.open_group(store=LocalStore(self.tmp), mode="w", zarr_format=3)
        self._arrays: dict[str, Any] = {}
        self._buf: dict[str, list[np.ndarray]] = {}
        self._buffered: dict[str, int] = {}
        self._written: dict[str, int] = {}

    def declare(self, name: str, rows: int, tail: tuple[int, ...], dtype: Any, dims: tuple[str, ...],
                units: str | None = None, attrs: dict[str, Any] | None = None) -> None:
        if len(dims) != 1 + len(tail):
            raise ValueError(f"array {name!r}: dims {dims} do not fit shape ({rows}, *{tail})")
        is_str = dtype is str
        dt = str if is_str else np.dtype(dtype)
        chunks, shards = dataset_chunks(rows, tail, 16 if is_str else np.dtype(dtype).itemsize)
        group = self.root
        *parents, leaf = name.split("/")
        for p in parents:
            group = group.require_group(p)
        a = dict(attrs or {})
        if units:
            a["units"] = units
        kw = {} if is_str else {"shards": shards, "fill_value": 0}
        self._arrays[name] = group.create_array(
            leaf, shape=(rows,) + tuple(tail), dtype=dt, chunks=chunks if not is_str else (max(1, rows),) + tail,
            compressors=[ZstdCodec(level=3)], dimension_names=list(dims), attributes=jsonable(a), **kw)
        self._buf[name], self._buffered[name], self._written[name] = [], 0, 0

    def append(self, name: str, rows: np.ndarray) -> None:
        arr = self._arrays[name]
        rows = np.asarray(rows)
        if rows.shape[1:] != arr.shape[1:]:
            raise ValueError(f"array {name!r}: rows of shape {rows.shape[1:]}, expected {arr.shape[1:]}")
        if len(rows) == 0:
            return
        self._buf[name].append(rows)
        self._buffered[name] += len(rows)
        step = max(1, arr.shards[0] if arr.shards else arr.shape[0])
        if self._buffered[name] >= step:
            self._flush(name, whole_shards_only=True)

    def _flush(self, name: str, whole_shards_only: bool) -> None:
        arr, n = self._arrays[name], self._buffered[name]
        if n == 0:
            return
        step = max(1, arr.shards[0] if arr.shards else arr.shape[0])
        take = (n // step) * step if whole_shards_only else n
        if take == 0:
            return
        data = np.concatenate(self._buf[name]) if len(self._buf[name]) > 1 else self._buf[name][0]
        start = self._written[name]
        if start + take > arr.shape[0]:
            raise ValueError(f"array {name!r}: more than the {arr.shape[0]} declared rows")
        arr[start:start + take] = data[:take]
        self._written[name] += take
        rest = data[take:]
        self._buf[name] = [rest] if len(rest) else []
        self._buffered[name] = len(rest)

    def close(self, meta: dict[str, Any]) -> Path:
        for name, arr in self._arrays.items():
            self._flush(name, whole_shards_only=False)
            if self._written[name] != arr.shape[0]:
                raise ValueError(f"array {name!r}: {self._written[name]} rows written, {arr.shape[0]} declared")
        self.root.attrs[NAMESPACE] = jsonable(meta)
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # consolidated metadata is not (yet) in the v3 spec
            zarr.consolidate_metadata(LocalStore(self.tmp))
        if self.target.exists():
            shutil.rmtree(self.target)
        os.replace(self.tmp, self.target)
        return self.target

    def abort(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)


def open_read(path: str | os.PathLike) -> "zarr.Group":
    """A read-only group whose arrays are read lazily (slices only): for the dataset readers."""
    import warnings

    p = Path(path)
    if not (p / "zarr.json").exists():
        raise FileNotFoundError(f"{p}: not a Zarr store")
    # the merged datasets carry consolidated metadata (one read for the whole tree); per-object
    # stores are written without it. Which one a store is, its root zarr.json says; a store that
    # says it has consolidated metadata which then cannot be read is broken, and that is raised.
    consolidated = json.loads((p / "zarr.json").read_text()).get("consolidated_metadata") is not None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # consolidated metadata is not (yet) in the v3 spec
        if consolidated:
            return zarr.open_consolidated(store=LocalStore(p, read_only=True), mode="r", zarr_format=3)
        return zarr.open_group(store=LocalStore(p, read_only=True), mode="r", use_consolidated=False)
