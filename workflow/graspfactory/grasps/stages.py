"""The sample, collide and cluster stages as store-to-store steps (called by the CLI)."""

from __future__ import annotations


import numpy as np

from .. import seeds
from ..grippers import load_gripper
from ..stage import read_mesh, run_stage
from ..store import Array, read_arrays, read_meta

POSE_DIMS = ("grasp", "row", "col")


def candidate_arrays(a: dict[str, np.ndarray]) -> dict[str, Array]:
    """Grasp arrays with their dimension names and units."""
    from .sample import MESH_NAMES

    return {
        "object_from_gripper": Array(a["object_from_gripper"], POSE_DIMS, "m",
                                     {"description": "gripper base pose in the object frame (metres)"}),
        "width": Array(a["width"], ("grasp",), "m", {"description": "contact distance"}),
        "contact_points": Array(a["contact_points"], ("grasp", "finger", "xyz"), "m"),
        "contact_normals": Array(a["contact_normals"], ("grasp", "finger", "xyz"), None,
                                 {"description": "outward surface normals at the contacts"}),
        "mesh_index": Array(a["mesh_index"], ("grasp",), None,
                            {"description": "mesh the grasp was sampled on", "values": list(MESH_NAMES)}),
        "source_point": Array(a["source_point"], ("grasp",), None,
                              {"description": "index of the surface sample the rays left from, per mesh"}),
        "rotation": Array(a["rotation"], ("grasp",), None,
                          {"description": "which approach direction about the contact line"}),
    }


def run_sample(repaired: str, decimated: str, gripper_dir: str, object_id: str, out: str,
               params: dict, config_seed: int) -> dict:
    from .sample import MESH_NAMES, sample_grasps  # here: trimesh, which the cluster stage needs none of

    gripper = load_gripper(gripper_dir)

    def compute():
        meshes = {}
        if "repaired" in params["meshes"]:
            meshes["repaired"] = read_mesh(repaired)
        if "decimated" in params["meshes"]:
            dec_record = read_meta(decimated)["record"]
            if dec_record.get("reduction_used", 1.0) > 0:  # an undecimated copy adds nothing new
                meshes["decimated"] = read_mesh(decimated)
        rngs = {m: seeds.rng_for(config_seed, object_id, "sample", gripper.name, m) for m in MESH_NAMES}
        arrays, record = sample_grasps(meshes, gripper, params, rngs)
        record["meshes_sampled"] = sorted(meshes)
        return candidate_arrays(arrays), record

    return run_stage(out=out, stage="sample", object_id=object_id, params=params, gripper=gripper.name,
                     inputs={"repaired": repaired, "decimated": decimated, "gripper": gripper.path},
                     compute=compute, seed=config_seed)


def run_collide(candidates: str, mesh_store: str, gripper_dir: str, object_id: str, out: str,
                params: dict, config_seed: int) -> dict:
    from .collide import blocked_on_approach, collide  # here: python-fcl and trimesh, which the cluster stage needs none of

    gripper = load_gripper(gripper_dir)

    def compute():
        a = read_arrays(candidates)
        mesh = read_mesh(mesh_store)
        hits, names = collide(mesh, gripper, a["object_from_gripper"], a["width"], params["clearance"])
        free = hits == 0
        # of the grasps free at their pose, those the hand cannot reach along its approach
        on_approach = np.zeros(len(hits), dtype=bool)
        if params["approach"]:
            idx = np.flatnonzero(free)
            on_approach[idx] = blocked_on_approach(mesh, gripper, a["object_from_gripper"][idx], a["width"][idx],
                                                   params["clearance"])
        free &= ~on_approach
        kept = {k: v[free] for k, v in a.items()}
        arrays = candidate_arrays(kept)
        arrays["candidate_index"] = Array(np.nonzero(free)[0].astype(np.int64), ("grasp",), None,
                                          {"description": "index into candidates.zarr"})
        arrays["rejected/candidate_index"] = Array(np.nonzero(~free)[0].astype(np.int64), ("dropped",))
        arrays["rejected/parts"] = Array(hits[~free], ("dropped",), None,
                                         {"description": "bit mask of the parts colliding at the pose (0: the pose "
                                                         "is free, the path in is not)", "bits": names})
        arrays["rejected/on_approach"] = Array(on_approach[~free], ("dropped",), None,
                                               {"description": "free at its pose, but the hand meets the part on its "
                                                               "way in along its approach"})
        per_part = {name: int(((hits >> j) & 1).sum()) for j, name in enumerate(names)}
        record = {"candidates": int(len(hits)), "collision_free": int(free.sum()),
                  "dropped": int((~free).sum()), "dropped_by_part": per_part, "part_names": names,
                  "dropped_on_approach": int(on_approach.sum())}
        return arrays, record

    return run_stage(out=out, stage="collide", object_id=object_id, params=params, gripper=gripper.name,
                     inputs={"candidates": candidates, "mesh": mesh_store, "gripper": gripper.path},
                     compute=compute, seed=config_seed)


def run_cluster(grasps: str, gripper_dir: str, object_id: str, out: str, params: dict,
                config_seed: int) -> dict:
    from .cluster import cluster_stage_arrays

    gripper = load_gripper(gripper_dir)

    def compute():
        a = read_arrays(grasps, ["object_from_gripper", "width"])
        return cluster_stage_arrays(a["object_from_gripper"], a["width"], gripper, params,
                                    seeds.rng_for(config_seed, object_id, "cluster", gripper.name))

    return run_stage(out=out, stage="cluster", object_id=object_id, params=params, gripper=gripper.name,
                     inputs={"grasps": grasps, "gripper": gripper.path}, compute=compute, seed=config_seed)
