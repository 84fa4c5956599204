"""collide: drop candidates whose gripper touches the object (python-fcl).

The object's BVH (an OBBRSS tree over the repaired mesh) is built once per object; each gripper
part is an fcl box (turned with its link) whose pose is set per grasp, the fingers opened to the grasp width plus
``clearance`` per side. Two vectorised tests decide most parts before fcl is asked: a part whose
box misses the object's bounding box is free, and a part whose bounding sphere (centre, half
diagonal) does not reach the surface is free when its centre is outside the object and colliding
when inside (one batched closest-point query and one batched containment query per object; only
for a watertight mesh, which the repaired mesh is). The rest, the boxes near the surface, go to fcl. Every part of every grasp is checked, so each dropped
grasp records all the parts that collided (a bit mask over ``part_names``).
"""

from __future__ import annotations

import fcl
import numpy as np
import point_cloud_utils as pcu
import trimesh

from ..grippers import Gripper


def object_bvh(mesh: trimesh.Trimesh) -> fcl.CollisionObject:
    """The object's fcl collision object (identity pose)."""
    bvh = fcl.BVHModel()
    bvh.beginModel(len(mesh.vertices), len(mesh.faces))
    bvh.addSubModel(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int32))
    bvh.endModel()
    return fcl.CollisionObject(bvh, fcl.Transform())


def collide(mesh: trimesh.Trimesh, gripper: Gripper, object_from_gripper: np.ndarray,
            widths: np.ndarray, clearance: float) -> tuple[np.ndarray, list[str]]:
    """Which parts of each grasp's gripper touch the object.

    Parameters
    ----------
    object_from_gripper : (n, 4, 4) float64
    widths : (n,) grasp widths (m)

    Returns
    -------
    hits : (n,) uint32 bit mask, bit j set when part j collides (0 = collision-free)
    part_names : names of the bits
    """
    n = len(widths)
    names = gripper.part_names()
    if len(names) > 32:
        raise ValueError(f"gripper {gripper.name}: {len(names)} collision parts, more than the 32 bits of the "
                         f"collide stage's per-grasp mask")
    centres, sizes, axes = gripper.collision_box_arrays(widths, clearance)
    if n == 0:
        return np.zeros(0, np.uint32), names
    rot = object_from_gripper[:, :3, :3]
    # Each box's axes in the object frame, (n, p, 3, 3); its centre and its half extents along
    # the object's axes, (n, p, 3).
    box_rot = np.einsum("nij,npjk->npik", rot, axes)
    c_obj = np.einsum("nij,npj->npi", rot, centres) + object_from_gripper[:, None, :3, 3]
    half_obj = np.einsum("npij,npj->npi", np.abs(box_rot), 0.5 * sizes)
    lo, hi = mesh.bounds
    may_touch = np.all((c_obj + half_obj >= lo) & (c_obj - half_obj <= hi), axis=2)
    may_touch &= np.all(sizes > 0, axis=2)
    hits = np.zeros(n, np.uint32)
    # Bounding-sphere test for the boxes inside the object's bounding box.
    ii, jj = np.nonzero(may_touch)
    if len(ii) and mesh.is_watertight:  # inside/outside needs a closed surface
        centres_q = c_obj[ii, jj]
        dist, _, _ = pcu.closest_points_on_mesh(np.ascontiguousarray(centres_q),
                                                np.ascontiguousarray(mesh.vertices, dtype=np.float64),
                                                np.ascontiguousarray(mesh.faces, dtype=np.int32))
        radius = 0.5 * np.linalg.norm(sizes[ii, jj], axis=1)
        clear = np.asarray(dist) > radius * (1.0 + 1e-9)
        if np.any(clear):
            inside = np.zeros(len(ii), bool)
            inside[clear] = mesh.contains(centres_q[clear])
            for i, j in zip(ii[clear & inside], jj[clear & inside]):
                hits[i] |= np.uint32(1 << j)
            may_touch[ii[clear], jj[clear]] = False
    obj = object_bvh(mesh)
    request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=False)
    # Parts of one size for every grasp (palm, pads, fitted links) share one fcl object; a
    # four-bar's finger boxes without fitted links change length with the width and get their own.
    fixed = {j: fcl.CollisionObject(fcl.Box(*sizes[0, j]), fcl.Transform())
             for j in range(len(names)) if np.all(sizes[:, j] == sizes[0, j]) and np.all(sizes[0, j] > 0)}
    for i, j in zip(*np.nonzero(may_touch)):
        part = fixed.get(j)
        if part is None:
            part = fcl.CollisionObject(fcl.Box(*sizes[i, j]), fcl.Transform())
        part.setTransform(fcl.Transform(box_rot[i, j], c_obj[i, j]))
        if fcl.collide(part, obj, request, fcl.CollisionResult()):
            hits[i] |= np.uint32(1 << j)
    return hits, names


def blocked_on_approach(mesh: trimesh.Trimesh, gripper: Gripper, object_from_gripper: np.ndarray,
                        widths: np.ndarray, clearance: float) -> np.ndarray:
    """(n,) bool: the hand, open as :func:`collide` checks it (the grasp width plus ``clearance``
    per side, at most ``max_width``), meets the repaired mesh somewhere on its way in along its
    approach from behind the part (:func:`~graspfactory.grasps.approach.reaches`), its pose
    included."""
    from .approach import Solid, reaches

    n = len(widths)
    if n == 0:
        return np.zeros(0, dtype=bool)
    openings = np.minimum(np.asarray(widths, dtype=np.float64) + 2.0 * float(clearance), gripper.max_width)
    solid = Solid(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces))
    return ~reaches(solid, gripper, np.asarray(object_from_gripper, dtype=np.float64), openings)
