"""Running one stage for one object: inputs, rejection passing, provenance, atomic output.

Every stage's ``run`` function goes through :func:`run_stage`, so all stages treat upstream
rejections, provenance and logging the same way.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import Rejection
from .store import Array, provenance, read_arrays, read_meta, store_digest, write_store

if TYPE_CHECKING:  # imported where a mesh is read: the cluster stage and the dataset stages need none
    import trimesh

log = logging.getLogger("graspfactory")

Compute = Callable[[], tuple[dict[str, Array], dict]]


def upstream_rejection(stores: dict[str, str | os.PathLike]) -> dict | None:
    """The provenance of the first rejected upstream store, if any."""
    for name in sorted(stores):
        p = Path(stores[name])
        if p.suffix == ".zarr":
            meta = read_meta(p)
            if meta["status"] != "ok":
                return meta
    return None


def run_stage(*, out: str | os.PathLike, stage: str, object_id: str, params: dict,
              inputs: dict[str, str | os.PathLike], compute: Compute, seed: int | None = None,
              gripper: str | None = None) -> dict:
    """Run ``compute`` unless an input is rejected, and write the store atomically.

    Parameters
    ----------
    inputs : name -> path of every input (stores and files); their sha256 goes into provenance
    compute : returns (arrays, record); may raise :class:`Rejection`

    Returns
    -------
    The written provenance dict.
    """
    t0 = time.perf_counter()
    digests = {name: store_digest(p) for name, p in inputs.items()}
    upstream = upstream_rejection(inputs)
    common = dict(stage=stage, object_id=object_id, params=params, inputs=digests, seed=seed, gripper=gripper)
    if upstream is not None:
        meta = provenance(**common, status="rejected", reason=upstream["reason"],
                          rejected_by=upstream["rejected_by"])
        write_store(out, {}, meta)
        log.warning("[%s] object %r: skipped, rejected upstream by %s: %s", stage, object_id,
                    upstream["rejected_by"], upstream["reason"])
        return meta
    try:
        arrays, record = compute()
        meta = provenance(**common, record=record)
    except Rejection as rej:
        arrays = {}
        meta = provenance(**common, status="rejected", reason=rej.reason, rejected_by=stage, record=rej.record)
        log.warning("%s", rej)
    write_store(out, arrays, meta)
    log.info("[%s] object %r: %s in %.2f s -> %s", stage, object_id, meta["status"],
             time.perf_counter() - t0, out)
    return meta


def mesh_arrays(mesh: trimesh.Trimesh) -> dict[str, Array]:
    """A mesh as store arrays."""
    return {
        "vertices": Array(np.asarray(mesh.vertices, dtype=np.float64), ("vertex", "xyz"), "m"),
        "faces": Array(np.asarray(mesh.faces, dtype=np.int32), ("face", "corner")),
    }


def read_mesh(path: str | os.PathLike) -> trimesh.Trimesh:
    """The mesh of a mesh store (import, repair or decimate)."""
    import trimesh

    a = read_arrays(path, ["vertices", "faces"])
    return trimesh.Trimesh(a["vertices"], a["faces"].astype(np.int64), process=False, validate=False)
