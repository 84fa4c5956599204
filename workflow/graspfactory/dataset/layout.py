"""The merged dataset's layout: one store per gripper, flat arrays with object offsets.

::

    <gripper>.zarr/
      meta/object_ends    (object,)  exclusive cumulative ends of each object's rows in grasps/*
      meta/negative_ends  (object,)  ... in negatives/*
      meta/vertex_ends, meta/face_ends (object,)  ... in mesh/*
      objects/*           (object, ...)   one row per object (id, split, mass, friction, mesh metrics, ...)
      grasps/*            (grasp, ...)    every collision-free grasp, with its cluster and, where it was
                                          simulated, its physics labels (NaN / not_evaluated elsewhere)
      negatives/*         (negative, ...) candidates that collide with the object (never simulated)
      mesh/vertices, mesh/faces           each object's repaired mesh (faces index its own vertices)

``data.shape[0] == meta/<x>_ends[-1]`` for every group, and ``grasps/object_index`` repeats the
offsets row by row so that xarray users can group by object without them.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..physics.labels import FAILURES

#: The failure codes of ``grasps/failure``: the evaluator's, plus two of the dataset's own.
NOT_EVALUATED = 255
UNSPECIFIED = 254  # a failure imported from another simulator, which gives no reason
FAILURE_VALUES = {**{i: f for i, f in enumerate(FAILURES)}, UNSPECIFIED: "failed_unspecified",
                  NOT_EVALUATED: "not_evaluated"}
SPLITS = ("train", "val", "test")


@dataclass(frozen=True)
class Field:
    dtype: object
    tail: tuple[int, ...] = ()
    dims: tuple[str, ...] = ()
    units: str | None = None
    description: str = ""


#: The evaluator's continuous figures (float32 in the dataset, NaN where not evaluated).
QUALITY_UNITS = {"failure_time": "s", "closed_width": "m", "slip_translation": "m", "slip_rotation": "rad",
                 "motion_closing_linear": "m", "motion_closing_angular": "rad", "motion_perturb_linear": "m",
                 "motion_perturb_angular": "rad", "contact_duration": "s", "mean_contact_force": "N"}

GRASP_FIELDS: dict[str, Field] = {
    "object_index": Field("int32", (), ("grasp",), None, "row of objects/* this grasp belongs to"),
    "object_from_gripper": Field("float64", (4, 4), ("grasp", "row", "col"), "m",
                                 "gripper pose in the object frame (approach +z, close along x)"),
    "width": Field("float64", (), ("grasp",), "m", "opening the grasp starts from"),
    "width_mm": Field("float32", (), ("grasp",), "mm", "the same opening in millimetres (the paper's format)"),
    "contact_points": Field("float32", (2, 3), ("grasp", "finger", "xyz"), "m", "the antipodal contact pair"),
    "sampled_on": Field("uint8", (), ("grasp",), None, "mesh the candidate was sampled on"),
    "cluster": Field("int32", (), ("grasp",), None, "SE(3) cluster label within the object"),
    "representative": Field("bool", (), ("grasp",), None, "the grasp is its cluster's representative"),
    "evaluated": Field("bool", (), ("grasp",), None, "simulated in physics"),
    "success": Field("bool", (), ("grasp",), None,
                     "the robust label: success_probability >= the config's evaluate.robust.threshold "
                     "(False where not evaluated)"),
    "success_probability": Field("float32", (), ("grasp",), None,
                                 "fraction of the grasp's trials held through the protocol (NaN where not evaluated)"),
    "trials": Field("uint16", (), ("grasp",), None, "trials behind success_probability (0 where not evaluated)"),
    "failure": Field("uint8", (), ("grasp",), None,
                     "failure code, see attribute values: none for a success, else the most frequent of its trials'"),
    "nominal_success": Field("bool", (), ("grasp",), None, "trial 0, at the nominal settings, was held"),
    "nominal_failure": Field("uint8", (), ("grasp",), None, "trial 0's failure code"),
    "failure_phase": Field("int8", (), ("grasp",), None, "protocol phase of trial 0's failure (-1: none)"),
    "flagged": Field("bool", (), ("grasp",), None,
                     "its object's labels are flagged: simulated on convex parts out of the surface bound "
                     "(objects/flagged)"),
    "approach_stop": Field("float32", (), ("grasp",), "m",
                           "how far short of its pose, along its approach, trial 0's hand started: it met the part "
                           "on its way in (0: it reached the pose; NaN where not evaluated)"),
    "approach_stopped": Field("uint16", (), ("grasp",), None,
                              "how many of the grasp's trials started short of the pose (0 where not evaluated)"),
    **{q: Field("float32", (), ("grasp",), u, "evaluator figure of trial 0 (NaN where not evaluated)")
       for q, u in QUALITY_UNITS.items()},
}

NEGATIVE_FIELDS: dict[str, Field] = {
    "object_index": Field("int32", (), ("negative",), None, "row of objects/*"),
    "object_from_gripper": Field("float64", (4, 4), ("negative", "row", "col"), "m", "candidate pose"),
    "width": Field("float64", (), ("negative",), "m", "candidate opening"),
    "width_mm": Field("float32", (), ("negative",), "mm", "candidate opening in millimetres"),
    "colliding_parts": Field("uint32", (), ("negative",), None, "bit i set: gripper part i collides"),
}

MESH_FIELDS: dict[str, Field] = {
    "vertices": Field("float64", (3,), ("vertex", "xyz"), "m", "repaired mesh vertices, object frame"),
    "faces": Field("int32", (3,), ("face", "corner"), None, "triangles, indexing the object's own vertices"),
}

OBJECT_FIELDS: dict[str, Field] = {
    "object_id": Field(str, (), ("object",)),
    "split": Field(str, (), ("object",), None, "train, val or test"),
    "class": Field(str, (), ("object",), None, "the object's class: the manifest's class column (empty where none)"),
    "mass": Field("float64", (), ("object",), "kg"),
    "friction": Field("float64", (), ("object",), None, "Coulomb coefficient used in simulation"),
    "center_mass": Field("float64", (3,), ("object", "xyz"), "m"),
    "scale": Field("float64", (), ("object",), None, "source units to metres"),
    "source_units": Field(str, (), ("object",)),
    "mesh_file": Field(str, (), ("object",), None, "source mesh, as the manifest names it"),
    "mesh_sha256": Field(str, (), ("object",), None, "sha256 of the source mesh file"),
    "mesh_artifact": Field(str, (), ("object",), None, "the repaired-mesh store the grasps refer to"),
    "volume": Field("float64", (), ("object",), "m^3"),
    "triangles": Field("int64", (), ("object",)),
    "vertices": Field("int64", (), ("object",)),
    "edge_length_mean": Field("float64", (), ("object",), "m"),
    "edge_length_std": Field("float64", (), ("object",), "m"),
    "candidates": Field("int64", (), ("object",), None, "sampled antipodal candidates"),
    "collision_free": Field("int64", (), ("object",)),
    "evaluated": Field("int64", (), ("object",)),
    "successes": Field("int64", (), ("object",)),
    "simulated_as": Field(str, (), ("object",), None,
                          "what the engine simulated: surface (the repaired mesh) or parts (its convex parts)"),
    "parts_p99_mm": Field("float64", (), ("object",), "mm",
                          "99th percentile of the convex parts' union's distance to the surface, both ways"),
    "parts_max_mm": Field("float64", (), ("object",), "mm", "the largest such distance"),
    "flagged": Field("bool", (), ("object",), None,
                     "simulated on convex parts out of the surface bound (decompose.max_p99_mm, max_surface_mm)"),
    "rows_sha256": Field(str, (), ("object",), None, "sha256 of this object's rows (see dataset.merge)"),
}

#: Fields added to the layout after datasets were made with it, and what a dataset without one
#: reads as (``load.Dataset``), so that one made before still opens and ``diff`` compares it:
#: ``grasps/flagged`` did not exist before the surface bound, when no label was flagged;
#: ``objects/class`` not before the manifest's class column, when no object had a class (an
#: object's rows digest leaves the class out where it is this default, so that digests made
#: before still match).
#: ``grasps/approach_stop`` and ``grasps/approach_stopped`` not before the approach, when every
#: hand started at its pose.
ADDED_LATER: dict[str, object] = {"grasps/flagged": False, "objects/class": "", "grasps/approach_stop": 0.0,
                                  "grasps/approach_stopped": 0}

#: The per-object artifacts whose sha256 the dataset records (objects/artifact_sha256 columns).
ARTIFACTS = ("import", "repair", "decimate", "candidates", "collision_free", "clusters", "eval")

#: The ragged arrays by the offsets that cut them into objects: ends name -> {array path: field}.
RAGGED: dict[str, dict[str, Field]] = {
    "object_ends": {f"grasps/{k}": f for k, f in GRASP_FIELDS.items()},
    "negative_ends": {f"negatives/{k}": f for k, f in NEGATIVE_FIELDS.items()},
    "vertex_ends": {"mesh/vertices": MESH_FIELDS["vertices"]},
    "face_ends": {"mesh/faces": MESH_FIELDS["faces"]},
}
