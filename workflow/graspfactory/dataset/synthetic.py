"""Synthetic per-object artifacts, for the dataset's tests and benchmarks only.

Writes, for one (gripper, object), the seven stores the merge reads, in the stages' layout and with
their provenance fields: :func:`write_object` with random content (a small icosphere as the
repaired mesh, random rigid poses, random cluster labels and labels for up to ``evaluated``
representatives), :func:`write_given_object` with a mesh, poses and labels a test chose. Only the
arrays the merge reads are written. Nothing in the workflow uses this module.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..physics.labels import FAILURES
from ..physics.robust import robust_failure
from ..store import Array, provenance, write_store
from .layout import QUALITY_UNITS
from .merge import artifact_paths


def _poses(n: int, rng: np.random.Generator) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    T = np.zeros((n, 4, 4))
    T[:, :3, :3] = Rotation.random(n, random_state=rng).as_matrix() if n else np.zeros((0, 3, 3))
    T[:, :3, 3] = rng.normal(0, 0.1, (n, 3))
    T[:, 3, 3] = 1
    return T


def _write_mesh_stores(p: dict[str, Path], gripper: str, object_id: str, mesh, scale_to_m: float, units: str):
    """The import, repair and decimate stores of ``mesh`` (m, the repaired mesh); returns the
    provenance maker (stage, record) the object's other stores use."""
    edges = mesh.edges_unique_length
    mrec = {"faces": len(mesh.faces), "vertices": len(mesh.vertices), "volume_m3": float(mesh.volume),
            "edge_length_mean": float(edges.mean()), "edge_length_std": float(edges.std())}

    def meta(stage, record):
        return provenance(stage=stage, object_id=object_id, params={}, inputs={}, gripper=gripper, record=record)

    write_store(p["import"], {}, meta("import", {**mrec, "scale_to_m": scale_to_m, "units": units,
                                                 "source_file": f"{object_id}.stl", "source_sha256": "0" * 64}))
    write_store(p["repair"], {"vertices": Array(np.asarray(mesh.vertices, np.float64), ("vertex", "xyz"), "m"),
                              "faces": Array(np.asarray(mesh.faces, np.int32), ("face", "corner"))}, meta("repair", mrec))
    write_store(p["decimate"], {}, meta("decimate", mrec))
    return meta


def write_object(results: str | os.PathLike, gripper: str, object_id: str, n_grasps: int, n_negatives: int,
                 rng: np.random.Generator, evaluated: int = 60, rejected: bool = False) -> dict[str, Path]:
    """Write one object's synthetic artifacts under ``results``; returns their paths."""
    import trimesh

    p = artifact_paths(results, gripper, object_id)
    if rejected:
        for stage in p:
            write_store(p[stage], {}, provenance(stage=stage, object_id=object_id, params={}, inputs={},
                                                 gripper=gripper, status="rejected", rejected_by="repair",
                                                 reason="synthetic rejection"))
        return p
    mesh = trimesh.creation.icosphere(subdivisions=1, radius=float(rng.uniform(0.02, 0.08)))
    meta = _write_mesh_stores(p, gripper, object_id, mesh, 0.001, "mm")
    n, m = n_grasps, n_negatives
    poses, widths = _poses(n + m, rng), rng.uniform(0.005, 0.08, n + m)
    order = rng.permutation(n + m)
    free, neg = np.sort(order[:n]), np.sort(order[n:])
    write_store(p["candidates"], {"object_from_gripper": Array(poses, ("candidate", "row", "col"), "m"),
                                  "width": Array(widths, ("candidate",), "m")},
                meta("candidates", {"candidates": n + m}))
    write_store(p["collision_free"], {
        "object_from_gripper": Array(poses[free], ("grasp", "row", "col"), "m"),
        "width": Array(widths[free], ("grasp",), "m"),
        "contact_points": Array(rng.normal(0, 0.05, (n, 2, 3)), ("grasp", "finger", "xyz"), "m"),
        "mesh_index": Array(rng.integers(0, 2, n).astype(np.uint8), ("grasp",)),
        "rejected/candidate_index": Array(neg.astype(np.int64), ("candidate",)),
        "rejected/parts": Array(rng.integers(1, 128, m).astype(np.uint32), ("candidate",)),
    }, meta("collision_free", {"collision_free": n, "dropped": m}))
    k = max(1, min(n, n // 4 or 1))
    labels = rng.integers(0, k, n).astype(np.int32) if n else np.zeros(0, np.int32)
    reps = np.array(sorted({int(np.flatnonzero(labels == c)[0]) for c in np.unique(labels)}), dtype=np.int64)
    write_store(p["clusters"], {"labels": Array(labels, ("grasp",)), "representatives": Array(reps, ("cluster",))},
                meta("clusters", {"clusters": len(reps)}))
    gi = np.sort(rng.choice(reps, size=min(evaluated, len(reps)), replace=False)) if len(reps) else reps
    e = len(gi)
    trials = rng.random((e, 3)) < 0.7  # three trials per grasp, as the robust label stores them
    trial_failure = np.where(trials, 0, rng.integers(1, 6, (e, 3))).astype(np.uint8)
    prob = trials.mean(axis=1)
    success = prob >= 0.5
    failure = np.array([0 if ok else FAILURES.index(robust_failure([FAILURES[c] for c in row], FAILURES[row[0]]))
                        for ok, row in zip(success, trial_failure)], dtype=np.uint8)
    ev = {"grasp_index": Array(gi, ("grasp",)), "success": Array(success, ("grasp",)),
          "failure": Array(failure, ("grasp",)),
          "success_probability": Array(prob, ("grasp",)), "nominal_success": Array(trials[:, 0], ("grasp",)),
          "nominal_failure": Array(trial_failure[:, 0], ("grasp",)),
          "trial_success": Array(trials, ("grasp", "trial")), "trial_failure": Array(trial_failure, ("grasp", "trial")),
          "failure_phase": Array(np.where(trials[:, 0], -1, rng.integers(0, 4, e)).astype(np.int8), ("grasp",))}
    ev.update({q: Array(rng.random(e), ("grasp",), u) for q, u in QUALITY_UNITS.items()})
    write_store(p["eval"], ev, meta("evaluate", {"mass_kg": 0.2, "friction": 1.0, "center_mass": [0.0, 0.0, 0.0],
                                                 "evaluated": e, "successes": int(success.sum())}))
    return p


def write_given_object(results: str | os.PathLike, gripper: str, object_id: str, mesh, poses: np.ndarray,
                       widths: np.ndarray, success: np.ndarray, mass: float = 0.2) -> dict[str, Path]:
    """Write one object's artifacts with the content given: ``mesh`` (m) as the repaired mesh,
    ``poses`` (n, 4, 4) ``object_from_gripper`` at openings ``widths`` (n,) as the collision-free
    grasps, each its own cluster and evaluated, labelled ``success`` (n,) in all of its three trials;
    no collision negatives; the evaluator's figures NaN."""
    p = artifact_paths(results, gripper, object_id)
    poses, widths = np.asarray(poses, np.float64), np.asarray(widths, np.float64)
    success = np.asarray(success, bool)
    n = len(poses)
    meta = _write_mesh_stores(p, gripper, object_id, mesh, 1.0, "m")
    write_store(p["candidates"], {"object_from_gripper": Array(poses, ("candidate", "row", "col"), "m"),
                                  "width": Array(widths, ("candidate",), "m")}, meta("candidates", {"candidates": n}))
    write_store(p["collision_free"], {
        "object_from_gripper": Array(poses, ("grasp", "row", "col"), "m"), "width": Array(widths, ("grasp",), "m"),
        "contact_points": Array(np.full((n, 2, 3), np.nan), ("grasp", "finger", "xyz"), "m"),
        "mesh_index": Array(np.zeros(n, np.uint8), ("grasp",)),
        "rejected/candidate_index": Array(np.zeros(0, np.int64), ("candidate",)),
        "rejected/parts": Array(np.zeros(0, np.uint32), ("candidate",)),
    }, meta("collision_free", {"collision_free": n, "dropped": 0}))
    idx = np.arange(n, dtype=np.int64)
    write_store(p["clusters"], {"labels": Array(idx.astype(np.int32), ("grasp",)),
                                "representatives": Array(idx, ("cluster",))}, meta("clusters", {"clusters": n}))
    trials = np.repeat(success[:, None], 3, axis=1)
    failure = np.where(success, 0, FAILURES.index("lost")).astype(np.uint8)
    ev = {"grasp_index": Array(idx, ("grasp",)), "success": Array(success, ("grasp",)),
          "failure": Array(failure, ("grasp",)), "success_probability": Array(trials.mean(axis=1), ("grasp",)),
          "nominal_success": Array(success, ("grasp",)), "nominal_failure": Array(failure, ("grasp",)),
          "trial_success": Array(trials, ("grasp", "trial")),
          "trial_failure": Array(np.repeat(failure[:, None], 3, axis=1), ("grasp", "trial")),
          "failure_phase": Array(np.where(success, -1, 1).astype(np.int8), ("grasp",))}
    ev.update({q: Array(np.full(n, np.nan), ("grasp",), u) for q, u in QUALITY_UNITS.items()})
    write_store(p["eval"], ev, meta("evaluate", {"mass_kg": mass, "friction": 1.0,
                                                 "center_mass": np.asarray(mesh.center_mass).tolist(),
                                                 "evaluated": n, "successes": int(success.sum())}))
    return p
