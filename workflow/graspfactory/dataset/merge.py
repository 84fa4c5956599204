"""merge: the per-object artifacts of one gripper -> one consolidated dataset store + its manifest.

The store's layout is in :mod:`.layout`. Objects appear in manifest order, each with its rows
contiguous; an object's rows depend only on its own artifacts, so adding an object changes no
other object's rows (only where they sit) and no other object's split. Each object's rows carry
a sha256 (``objects/rows_sha256``, also in the manifest) so that two datasets can be compared
object by object (:mod:`.diff`).

Reading the per-object stores is the cost (about 50 ms per object); it is spread over worker
processes, while one writer appends rows in object order, a shard at a time.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing as mp
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..store import FlatWriter, jsonable, lib_versions, partial_path, read_arrays, read_meta, store_digest
from .layout import (ADDED_LATER, ARTIFACTS, FAILURE_VALUES, NOT_EVALUATED, OBJECT_FIELDS, QUALITY_UNITS, RAGGED,
                     SPLITS, Field)

MANIFEST_FORMAT = "graspfactory-dataset-manifest/1"


@dataclass
class ObjectRows:
    """One object's part of the dataset."""

    object_id: str
    info: dict[str, Any]                  # objects/* values (not object_id, split, rows_sha256; class optional)
    ragged: dict[str, np.ndarray]         # array path (grasps/..., negatives/..., mesh/...) -> rows
    artifacts: dict[str, str] = field(default_factory=dict)  # artifact name -> sha256
    extra: dict[str, np.ndarray] = field(default_factory=dict)  # grasps/source_quality/* (imports)

    def counts(self) -> dict[str, int]:
        return {ends: len(self.ragged[next(iter(fields))]) for ends, fields in RAGGED.items()}

    def digest(self) -> str:
        """sha256 over the object's rows and values: equal digests, equal data."""
        h = hashlib.sha256()
        for name in sorted(self.ragged) + sorted(self.extra):
            a = np.ascontiguousarray(self.ragged.get(name, self.extra.get(name)))
            h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
            h.update(a.tobytes())
        # a field added to the layout later, at its default, is left out: digests made before it still match
        info = {k: v for k, v in self.info.items() if not _is_added_later_default(f"objects/{k}", v)}
        h.update(json.dumps(jsonable(info), sort_keys=True).encode())
        return h.hexdigest()


def _is_added_later_default(name: str, value: Any) -> bool:
    return name in ADDED_LATER and isinstance(value, type(ADDED_LATER[name])) and value == ADDED_LATER[name]


def object_value(info: dict[str, Any], key: str) -> Any:
    """``objects/<key>`` of an object's info: a field added to the layout later reads as its default."""
    return info[key] if key in info else ADDED_LATER.get(f"objects/{key}")


def artifact_paths(results: str | os.PathLike, gripper: str, object_id: str) -> dict[str, Path]:
    """Where the workflow's path grammar puts one object's artifacts."""
    r = Path(results)
    obj = {a: r / "objects" / object_id / f"{a}.zarr" for a in ("import", "repair", "decimate")}
    grasps = {a: r / "grasps" / gripper / object_id / f"{a}.zarr"
              for a in ("candidates", "collision_free", "clusters", "eval")}
    return {**obj, **grasps}


def object_status(paths: dict[str, Path]) -> dict[str, Any]:
    """From the stores' provenance only: ok with row counts, or rejected with the stage and reason."""
    ev = read_meta(paths["eval"])
    if ev["status"] != "ok":
        return {"status": "rejected", "rejected_by": ev.get("rejected_by") or "evaluate",
                "reason": ev.get("reason") or ""}
    cf = read_meta(paths["collision_free"])["record"]
    rep = read_meta(paths["repair"])["record"]
    return {"status": "ok", "counts": {"object_ends": int(cf["collision_free"]), "negative_ends": int(cf["dropped"]),
                                       "vertex_ends": int(rep["vertices"]), "face_ends": int(rep["faces"])}}


def gather_object(object_id: str, paths: dict[str, Path], negatives: bool = True,
                  mesh_ref: str | None = None, object_class: str = "") -> ObjectRows:
    """Read one object's artifacts into its dataset rows (``object_class``: the manifest's class)."""
    imp, rep = read_meta(paths["import"])["record"], read_meta(paths["repair"])["record"]
    ev_meta = read_meta(paths["eval"])
    cand_meta = read_meta(paths["candidates"])["record"]
    cf = read_arrays(paths["collision_free"])
    cl = read_arrays(paths["clusters"], ["labels", "representatives"])
    ev = read_arrays(paths["eval"])
    mesh = read_arrays(paths["repair"], ["vertices", "faces"])
    n = len(cf["width"])
    if len(cl["labels"]) != n:
        raise ValueError(f"{object_id}: {len(cl['labels'])} cluster labels for {n} collision-free grasps")
    gi = ev["grasp_index"]
    if "trial_success" not in ev:
        raise ValueError(f"{object_id}: {paths['eval']} predates the robust label (no trial_success): "
                         "evaluate the object again")
    g: dict[str, np.ndarray] = {
        "grasps/object_index": np.zeros(n, np.int32),
        "grasps/object_from_gripper": cf["object_from_gripper"],
        "grasps/width": cf["width"],
        "grasps/width_mm": (cf["width"] * 1000.0).astype(np.float32),
        "grasps/contact_points": cf["contact_points"].astype(np.float32),
        "grasps/sampled_on": cf["mesh_index"].astype(np.uint8),
        "grasps/cluster": cl["labels"].astype(np.int32),
    }
    rep_flag = np.zeros(n, bool)
    rep_flag[cl["representatives"]] = True
    evaluated = np.zeros(n, bool)
    evaluated[gi] = True
    success = np.zeros(n, bool)
    success[gi] = ev["success"]
    failure = np.full(n, NOT_EVALUATED, np.uint8)
    failure[gi] = ev["failure"]
    phase = np.full(n, -1, np.int8)
    phase[gi] = ev["failure_phase"]
    prob = np.full(n, np.nan, np.float32)
    prob[gi] = ev["success_probability"]
    trials = np.zeros(n, np.uint16)
    trials[gi] = ev["trial_success"].shape[1]
    nominal = np.zeros(n, bool)
    nominal[gi] = ev["nominal_success"]
    nominal_failure = np.full(n, NOT_EVALUATED, np.uint8)
    nominal_failure[gi] = ev["nominal_failure"]
    stop = np.full(n, np.nan, np.float32)
    stopped = np.zeros(n, np.uint16)
    if "trial_approach_stop" in ev:  # evaluated before the approach: every hand started at its pose
        stop[gi], stopped[gi] = ev["trial_approach_stop"][:, 0], (ev["trial_approach_stop"] > 0).sum(axis=1)
    else:
        stop[gi] = 0.0
    rec = ev_meta["record"]
    flagged = bool(rec.get("flagged", False))
    g.update({"grasps/flagged": np.full(n, flagged, bool)})
    g.update({"grasps/representative": rep_flag, "grasps/evaluated": evaluated, "grasps/success": success,
              "grasps/success_probability": prob, "grasps/trials": trials, "grasps/failure": failure,
              "grasps/nominal_success": nominal, "grasps/nominal_failure": nominal_failure,
              "grasps/failure_phase": phase, "grasps/approach_stop": stop, "grasps/approach_stopped": stopped})
    for q in QUALITY_UNITS:
        col = np.full(n, np.nan, np.float32)
        col[gi] = ev[q]
        g[f"grasps/{q}"] = col
    if negatives:
        idx = cf["rejected/candidate_index"]
        cand = read_arrays(paths["candidates"], ["object_from_gripper", "width"])
        nw = cand["width"][idx]
        g.update({"negatives/object_index": np.zeros(len(idx), np.int32),
                  "negatives/object_from_gripper": cand["object_from_gripper"][idx],
                  "negatives/width": nw, "negatives/width_mm": (nw * 1000.0).astype(np.float32),
                  "negatives/colliding_parts": cf["rejected/parts"].astype(np.uint32)})
    else:
        g.update({"negatives/object_index": np.zeros(0, np.int32),
                  "negatives/object_from_gripper": np.zeros((0, 4, 4)), "negatives/width": np.zeros(0),
                  "negatives/width_mm": np.zeros(0, np.float32), "negatives/colliding_parts": np.zeros(0, np.uint32)})
    g["mesh/vertices"] = mesh["vertices"].astype(np.float64)
    g["mesh/faces"] = mesh["faces"].astype(np.int32)
    if rep.get("volume_m3") is None:
        # repair passes on only closed manifolds, whose volume is defined: a store without one was
        # not written by it, and a 0 would go on into the mass and the stats as if measured
        raise ValueError(f"{object_id}: the repair store records no volume ({paths['repair']})")
    info = {
        "mass": float(rec["mass_kg"]), "friction": float(rec["friction"]),
        "center_mass": np.asarray(rec["center_mass"], np.float64),
        "scale": float(imp["scale_to_m"]), "source_units": str(imp["units"]),
        "mesh_file": str(imp["source_file"]), "mesh_sha256": str(imp["source_sha256"]),
        "mesh_artifact": mesh_ref or str(paths["repair"]),
        "volume": float(rep["volume_m3"]), "triangles": int(rep["faces"]), "vertices": int(rep["vertices"]),
        "edge_length_mean": float(rep["edge_length_mean"]), "edge_length_std": float(rep["edge_length_std"]),
        "candidates": int(cand_meta["candidates"]), "collision_free": n, "evaluated": int(len(gi)),
        "successes": int(np.count_nonzero(ev["success"])),
        # stores from before the surface bound: simulated on their parts, unjudged
        "simulated_as": str(rec.get("simulated_as", "parts")),
        "parts_p99_mm": float(rec.get("parts_surface_mm", {}).get("p99_mm", np.nan)),
        "parts_max_mm": float(rec.get("parts_surface_mm", {}).get("hausdorff_mm", np.nan)),
        "flagged": flagged,
        "class": object_class,
    }
    digests = {a: store_digest(p) for a, p in paths.items()}
    return ObjectRows(object_id, info, g, digests)


def read_split_table(path: str | os.PathLike) -> dict[str, str]:
    """object_id -> split, from the split stage's TSV."""
    out = {}
    with open(path) as f:
        header = f.readline().rstrip("\n").split("\t")
        if header[:2] != ["object_id", "split"]:
            raise ValueError(f"{path}: not a split table (header {header})")
        for line in f:
            oid, split = line.rstrip("\n").split("\t")[:2]
            out[oid] = split
    return out


def write_dataset(out: str | os.PathLike, entries: list[tuple[str, dict[str, int]]], rows: Iterable[ObjectRows],
                  splits: dict[str, str], meta: dict[str, Any], extra_fields: dict[str, Field] | None = None
                  ) -> dict[str, dict[str, Any]]:
    """Write the dataset store from rows streamed in ``entries`` order.

    Parameters
    ----------
    entries : (object_id, counts) per object, counts as :meth:`ObjectRows.counts` will give them, so
        every array can be declared at its final size before the first row arrives.
    rows : the objects' rows, in the same order.
    splits : object_id -> train | val | test.
    meta : provenance for ``attrs["graspfactory"]``.
    extra_fields : optional extra per-grasp arrays (``grasps/source_quality/*`` of an import).

    Returns
    -------
    object_id -> {split, grasps, negatives, rows_sha256, artifacts}, for the dataset manifest.
    """
    w = FlatWriter(out)
    try:
        totals = {ends: sum(c[ends] for _, c in entries) for ends in RAGGED}
        for ends, fields in RAGGED.items():
            for name, f in fields.items():
                w.declare(name, totals[ends], f.tail, f.dtype, f.dims, f.units, _field_attrs(name, f))
        for name, f in (extra_fields or {}).items():
            w.declare(name, totals["object_ends"], f.tail, f.dtype, f.dims, f.units, {"description": f.description})
        ends = {e: np.zeros(len(entries), np.int64) for e in RAGGED}
        cursor = dict.fromkeys(RAGGED, 0)
        table: dict[str, list] = {k: [] for k in OBJECT_FIELDS}
        artifacts, summary = [], {}
        it = iter(rows)
        for i, (oid, counts) in enumerate(entries):
            r = next(it)
            if r.object_id != oid:
                raise ValueError(f"merge: rows of {r.object_id!r} arrived where {oid!r} was expected")
            if r.counts() != counts:
                raise ValueError(f"merge: object {oid!r} has {r.counts()} rows, its stores' records say {counts}")
            if oid not in splits or splits[oid] not in SPLITS:
                raise ValueError(f"merge: object {oid!r} has no split (split table: {splits.get(oid)!r})")
            digest = r.digest()
            for e, fields in RAGGED.items():
                for name in fields:
                    data = r.ragged[name]
                    if name.endswith("/object_index"):
                        data = np.full(len(data), i, np.int32)
                    w.append(name, data)
                cursor[e] += counts[e]
                ends[e][i] = cursor[e]
            for name in (extra_fields or {}):
                w.append(name, r.extra[name])
            for k in OBJECT_FIELDS:
                table[k].append({"object_id": oid, "split": splits[oid], "rows_sha256": digest}.get(k, object_value(r.info, k)))
            artifacts.append([r.artifacts.get(a, "") for a in ARTIFACTS])
            summary[oid] = {"split": splits[oid], "grasps": counts["object_ends"], "negatives": counts["negative_ends"],
                            "evaluated": int(r.info["evaluated"]), "successes": int(r.info["successes"]),
                            "rows_sha256": digest, "artifacts": dict(sorted(r.artifacts.items()))}
        n = len(entries)
        for e in RAGGED:
            w.declare(f"meta/{e}", n, (), "int64", ("object",), None,
                      {"description": f"exclusive cumulative ends of each object's rows in {sorted(RAGGED[e])}"})
            w.append(f"meta/{e}", ends[e])
        for k, f in OBJECT_FIELDS.items():
            data = np.array(table[k] if n else [], dtype=f.dtype).reshape((n,) + f.tail)
            w.declare(f"objects/{k}", n, f.tail, f.dtype, f.dims, f.units, {"description": f.description})
            w.append(f"objects/{k}", data)
        w.declare("objects/artifact_sha256", n, (len(ARTIFACTS),), str, ("object", "artifact"), None,
                  {"artifacts": list(ARTIFACTS), "description": "sha256 of each per-object input artifact"})
        w.append("objects/artifact_sha256", np.array(artifacts, dtype=str).reshape(n, len(ARTIFACTS)))
        meta = dict(meta)
        meta["inputs"] = {"objects_sha256": hashlib.sha256(json.dumps(
            {k: v["artifacts"] for k, v in summary.items()}, sort_keys=True).encode()).hexdigest(),
            **meta.get("inputs", {})}
        w.close(meta)
    except BaseException:
        w.abort()
        raise
    return summary


def _field_attrs(name: str, f: Field) -> dict[str, Any]:
    attrs: dict[str, Any] = {"description": f.description} if f.description else {}
    if name in ("grasps/failure", "grasps/nominal_failure"):
        attrs["values"] = {str(k): v for k, v in FAILURE_VALUES.items()}
    return attrs


def _gather_task(args):
    oid, paths, negatives, ref, cls = args
    try:
        return gather_object(oid, paths, negatives, ref, cls)
    except Exception as e:  # noqa: BLE001 -- name the object, keep the traceback's message
        raise RuntimeError(f"merge: object {oid!r}: {type(e).__name__}: {e}") from None


def merge(results: str | os.PathLike, gripper: str, object_ids: list[str], split_table: str | os.PathLike,
          out: str | os.PathLike, manifest_out: str | os.PathLike, params: dict, config: dict | None = None,
          workers: int = 1, classes: dict[str, str] | None = None) -> dict[str, Any]:
    """Merge one gripper's per-object artifacts (the path grammar under ``results``) into ``out``;
    ``classes``: object_id -> the manifest's class column (``objects/class``; empty for none)."""
    results = Path(results)
    splits = read_split_table(split_table)
    entries, rejected, paths = [], {}, {}
    for oid in object_ids:
        p = artifact_paths(results, gripper, oid)
        st = object_status(p)
        if st["status"] == "ok":
            entries.append((oid, st["counts"]))
            paths[oid] = p
        else:
            rejected[oid] = {"rejected_by": st["rejected_by"], "reason": st["reason"],
                             "artifacts": {a: store_digest(q) for a, q in p.items() if q.exists()}}
    tasks = [(oid, paths[oid], params["collision_negatives"], f"{results.name}/objects/{oid}/repair.zarr",
              (classes or {}).get(oid, "")) for oid, _ in entries]
    record = {"objects": len(entries), "grasps": sum(c["object_ends"] for _, c in entries),
              "negatives": sum(c["negative_ends"] for _, c in entries),
              "rejected": [{"object_id": k, **{x: v[x] for x in ("rejected_by", "reason")}} for k, v in rejected.items()]}
    meta = {"schema_version": 1, "stage": "merge", "object_id": None, "gripper": gripper, "status": "ok",
            "params": params, "config": config or {}, "code_version": __version__, "libs": lib_versions(),
            "inputs": {"split_table": store_digest(split_table)}, "record": record,
            "layout": "see graspfactory.dataset.layout; data.shape[0] == meta/<ends>[-1]"}
    summary = write_dataset(out, entries, _gathered(tasks, workers), splits, meta)
    record["evaluated"] = sum(v["evaluated"] for v in summary.values())
    record["successes"] = sum(v["successes"] for v in summary.values())
    manifest = {"format": MANIFEST_FORMAT, "gripper": gripper, "store": Path(out).name,
                "store_sha256": store_digest(out), "code_version": __version__,
                "config_sha256": hashlib.sha256(json.dumps(config or {}, sort_keys=True).encode()).hexdigest(),
                "objects": summary, "rejected": rejected}
    _write_json(manifest_out, manifest)
    return record


def _gathered(tasks: list, workers: int) -> Iterator[ObjectRows]:
    if workers <= 1 or len(tasks) <= 1:
        for t in tasks:
            yield _gather_task(t)
        return
    with mp.get_context("fork").Pool(workers) as pool:
        yield from pool.imap(_gather_task, tasks, chunksize=2)


def _write_json(path: str | os.PathLike, data: Any) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(path)
    tmp.write_text(json.dumps(jsonable(data), indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)
