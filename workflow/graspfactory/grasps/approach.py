"""The approach: a hand comes in from outside along its approach axis, and stops where it first
meets the part.

A real hand does not appear at its grasp pose. The arm brings it in from a pre-grasp pose backed
off along the approach (gripper +z), the fingers already open, and it stops where it first
touches something: the Franka's joints are compliant and its controller stops on contact (or the
hand pushes the part, which this geometric model leaves out). So:

- ``collide`` keeps a candidate only where the whole path in is free: the hand, open as ``collide``
  checks it, reaches the pose from behind the part (:func:`reaches`). A palm that would sweep
  through an overhang on its way to a pose that is itself free is blocked.
- ``evaluate`` starts each trial where its hand stops (:func:`stops`): the first contact along its
  own path (its pose error applied), backed off by ``stop_gap``; the simulation then closes from
  there and says what happens.

The geometry. The hand's collision boxes, at the opening it comes in at, translate along the
approach. Over a stretch of the path a box sweeps the convex hull of the box at the stretch's two
ends (a convex body translated along a line; :func:`swept_box`), so whether a stretch is free is
one exact collision query per box (python-fcl's GJK against the part's triangles or convex
parts), whatever the stretch's length: no contact is missed between samples. The path starts
where every hand point lies behind the part's bounding sphere along the approach
(:func:`back_off`). The first contact is found by bisection on the free stretch, which is
monotone (a longer stretch holds a shorter one), to ``resolution``.

What the part is: the geometry the engine simulates (``collide``: the repaired mesh; ``evaluate``:
the convex parts, or the exact surface where the engine collides it), so that a hand stopped
clear of it starts clear of it in the simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from ..grippers import Gripper

#: the 8 corners of a unit box about its centre, in a fixed order (x slowest)
_CORNERS = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)], dtype=np.float64)
#: the box's 6 faces as corner indices, counter-clockwise seen from outside, with their (axis, sign)
_FACES = (((0, 1, 3, 2), 0, -1.0), ((4, 6, 7, 5), 0, 1.0), ((0, 4, 5, 1), 1, -1.0), ((2, 3, 7, 6), 1, 1.0),
          ((0, 2, 6, 4), 2, -1.0), ((1, 5, 7, 3), 2, 1.0))


def _edges() -> tuple:
    """The box's 12 edges as (corner, corner, face, face): the two faces that meet there."""
    out = []
    for f1 in range(6):
        for f2 in range(f1 + 1, 6):
            common = sorted(set(_FACES[f1][0]) & set(_FACES[f2][0]))
            if len(common) == 2:
                out.append((common[0], common[1], f1, f2))
    return tuple(out)


_EDGES = _edges()
_REQUEST = fcl.CollisionRequest(num_max_contacts=1, enable_contact=False)
#: |cos| of a box axis with the path beyond which the box is taken as aligned with it (its sweep is
#: then a longer box)
_ALIGNED = 1.0 - 1e-9


def swept_box(centre: np.ndarray, axes: np.ndarray, size: np.ndarray, t: np.ndarray) -> tuple[fcl.CollisionGeometry, np.ndarray, np.ndarray]:
    """The volume a box (``centre``, ``axes`` as columns, full ``size``) sweeps translated by
    ``t``: (fcl geometry, rotation, translation). A box with an axis along ``t`` sweeps a longer
    box; any other sweeps the Minkowski sum of the box and the segment, a convex polytope of 16
    vertices whose faces are the box's faces facing away from ``t`` (at the start), those facing
    along it (at the end), the faces parallel to it stretched into hexagons, and the edges between
    a face of each kind stretched into quads."""
    centre, axes, size, t = (np.asarray(x, dtype=np.float64) for x in (centre, axes, size, t))
    length = float(np.linalg.norm(t))
    if length == 0.0:
        return fcl.Box(*size), axes, centre
    d = t / length
    cos = axes.T @ d
    i = int(np.argmax(np.abs(cos)))
    if abs(cos[i]) >= _ALIGNED:
        longer = size.copy()
        longer[i] += length
        return fcl.Box(*longer), axes, centre + 0.5 * t
    verts, faces = swept_polytope(size, axes.T @ t)
    flat = np.concatenate([[len(f), *f] for f in faces]).astype(np.int64)
    return fcl.Convex(verts, len(faces), flat), axes, centre


def swept_polytope(size: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, list[list[int]]]:
    """The Minkowski sum of a box (full ``size``, centred, in its own frame) and the segment from
    0 to ``t`` (box frame), no box axis along ``t``: its 16 vertices (the corners at the start,
    then at the end) and its faces, each counter-clockwise seen from outside."""
    local = _CORNERS * np.asarray(size, dtype=np.float64)
    tl = np.asarray(t, dtype=np.float64)
    verts = np.vstack([local, local + tl])  # 0..7 at the start, 8..15 at the end
    along = np.array([s * tl[ax] for _, ax, s in _FACES])
    eps = 1e-12 * float(np.linalg.norm(tl))
    faces = []
    for (quad, ax, s), a in zip(_FACES, along):
        if a > eps:
            faces.append([k + 8 for k in quad])
        elif a < -eps:
            faces.append(list(quad))
        else:  # parallel to the path: the face and its translate, one hexagon (or rectangle)
            faces.append(_ring(verts, list(quad) + [k + 8 for k in quad], s * np.eye(3)[ax]))
    mid = verts.mean(axis=0)
    for a, b, f1, f2 in _EDGES:
        if along[f1] * along[f2] < 0 and abs(along[f1]) > eps and abs(along[f2]) > eps:
            faces.append(_ring(verts, [a, b, b + 8, a + 8], _outward(verts[a], verts[b] - verts[a], tl, mid)))
    return verts, faces


def _outward(p: np.ndarray, edge: np.ndarray, t: np.ndarray, mid: np.ndarray) -> np.ndarray:
    n = np.cross(edge, t)
    return n if np.dot(n, p - mid) > 0 else -n


def _ring(verts: np.ndarray, idx: list[int], normal: np.ndarray) -> list[int]:
    """The corners of the convex hull of the coplanar vertices ``idx`` (a face), counter-clockwise
    about ``normal``: points inside it or on its edges left out (Andrew's monotone chain)."""
    n = normal / np.linalg.norm(normal)
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    pts = verts[idx]
    uv = np.stack([pts @ u, pts @ v], axis=1)
    order = sorted(range(len(idx)), key=lambda j: (uv[j, 0], uv[j, 1]))
    tol = 1e-12 * max(float(np.ptp(uv)), 1e-300) ** 2

    def cross(o, a, b):
        return (uv[a, 0] - uv[o, 0]) * (uv[b, 1] - uv[o, 1]) - (uv[a, 1] - uv[o, 1]) * (uv[b, 0] - uv[o, 0])

    def chain(seq):
        out = []
        for j in seq:
            while len(out) >= 2 and cross(out[-2], out[-1], j) <= tol:
                out.pop()
            out.append(j)
        return out

    lower, upper = chain(order), chain(order[::-1])
    return [idx[j] for j in lower[:-1] + upper[:-1]]


class Solid:
    """The part as the path check sees it, in the object frame: a triangle mesh (an fcl OBBRSS
    tree) or convex parts (an fcl convex each, with its axis-aligned bounds as a first test)."""

    def __init__(self, vertices: np.ndarray | None = None, faces: np.ndarray | None = None,
                 hulls: list[np.ndarray] | None = None):
        self.objects, self.bounds = [], []
        if hulls is not None:
            from scipy.spatial import ConvexHull

            pts_all = []
            for h in hulls:
                h = np.asarray(h, dtype=np.float64)
                hull = ConvexHull(h)
                flat = np.hstack([np.full((len(hull.simplices), 1), 3), hull.simplices]).ravel().astype(np.int64)
                self.objects.append(fcl.CollisionObject(fcl.Convex(h, len(hull.simplices), flat), fcl.Transform()))
                self.bounds.append((h.min(axis=0), h.max(axis=0)))
                pts_all.append(h)
            pts = np.vstack(pts_all)
        else:
            pts = np.asarray(vertices, dtype=np.float64)
            bvh = fcl.BVHModel()
            bvh.beginModel(len(pts), len(faces))
            bvh.addSubModel(pts, np.asarray(faces, dtype=np.int32))
            bvh.endModel()
            self.objects.append(fcl.CollisionObject(bvh, fcl.Transform()))
            self.bounds.append((pts.min(axis=0), pts.max(axis=0)))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self.lo, self.hi = lo, hi
        self.centre = 0.5 * (lo + hi)
        self.radius = float(np.linalg.norm(pts - self.centre, axis=1).max())

    @classmethod
    def of_model(cls, obj, exact_surface: bool) -> "Solid":
        """What an engine simulates of an :class:`~graspfactory.physics.protocol.ObjectModel`: its
        exact surface where the engine collides it and the object has one in the bound, else its
        convex parts."""
        if obj.simulated_as(exact_surface) == "surface":
            v, f = obj.simulated_mesh()
            return cls(v, f)
        return cls(hulls=obj.hulls)

    def hits(self, geom: fcl.CollisionGeometry, R: np.ndarray, t: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
        """Whether a shape (its pose R, t; its axis-aligned bounds lo, hi) meets the part."""
        shape = None
        for o, (blo, bhi) in zip(self.objects, self.bounds):
            if np.any(hi < blo) or np.any(lo > bhi):
                continue
            if shape is None:
                shape = fcl.CollisionObject(geom, fcl.Transform(R, t))
            if fcl.collide(shape, o, _REQUEST, fcl.CollisionResult()):
                return True
        return False


@dataclass
class Hand:
    """One pose's collision boxes in the object frame (the parts present at its opening, the
    ``..._closed`` copies left out: the hand comes in open), and its approach axis."""

    centres: np.ndarray  # (p, 3)
    sizes: np.ndarray  # (p, 3)
    axes: np.ndarray  # (p, 3, 3)
    approach: np.ndarray  # (3,)


def hands(gripper: Gripper, poses: np.ndarray, openings: np.ndarray) -> list[Hand]:
    """Each pose's :class:`Hand` (``poses``: (n, 4, 4) object_from_gripper; ``openings``: (n,),
    the distance between the pads the hand comes in at)."""
    poses = np.asarray(poses, dtype=np.float64)
    c, s, a = gripper.collision_box_arrays(np.asarray(openings, dtype=np.float64))
    names = gripper.part_names()
    keep = [j for j, nm in enumerate(names) if not nm.endswith("_closed")]
    out = []
    for i, T in enumerate(poses):
        present = [j for j in keep if np.all(s[i, j] > 0)]
        R = T[:3, :3]
        out.append(Hand(c[i, present] @ R.T + T[:3, 3], s[i, present], np.einsum("ij,pjk->pik", R, a[i, present]),
                        R[:, 2].copy()))
    return out


def _box_bounds(centre: np.ndarray, axes: np.ndarray, size: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    half = np.abs(axes) @ (0.5 * size)
    return centre - half, centre + half


def back_off(solid: Solid, hand: Hand, margin: float = 1e-3) -> float:
    """m: how far back along its approach the hand starts so that every hand point lies behind the
    part's bounding sphere (and ``margin`` more): the path's start, clear of the part."""
    corners = np.concatenate([c + (_CORNERS * s) @ a.T for c, s, a in zip(hand.centres, hand.sizes, hand.axes)])
    front = float((corners @ hand.approach).max())
    rear = float(solid.centre @ hand.approach) - solid.radius
    return max(0.0, front - rear) + margin


def stretch_free(solid: Solid, hand: Hand, near: float, far: float) -> bool:
    """Whether the hand meets nothing while it moves in from ``far`` to ``near`` (m back along its
    approach from its pose, far >= near)."""
    t = (far - near) * hand.approach  # from the near end back to the far end
    for c, s, a in zip(hand.centres, hand.sizes, hand.axes):
        start = c - near * hand.approach
        lo0, hi0 = _box_bounds(start, a, s)
        lo, hi = np.minimum(lo0, lo0 - t), np.maximum(hi0, hi0 - t)
        if np.any(hi < solid.lo) or np.any(lo > solid.hi):
            continue
        geom, R, centre = swept_box(start, a, s, -t)
        if solid.hits(geom, R, centre, lo, hi):
            return False
    return True


def reaches(solid: Solid, gripper: Gripper, poses: np.ndarray, openings: np.ndarray) -> np.ndarray:
    """(n,) bool: whether each hand comes in along its approach from behind the part to its pose
    without meeting it (the pose itself included)."""
    return np.array([stretch_free(solid, h, 0.0, back_off(solid, h)) for h in hands(gripper, poses, openings)],
                    dtype=bool)


def stops(solid: Solid, gripper: Gripper, poses: np.ndarray, openings: np.ndarray,
          resolution: float = 1e-4) -> np.ndarray:
    """(n,) m: how far short of its pose, along its approach, each hand coming in from behind the
    part first meets it: 0 where it reaches the pose; else the nearest free point of its path,
    found by bisection to within ``resolution`` (on the free side)."""
    out = np.zeros(len(poses))
    for i, h in enumerate(hands(gripper, poses, openings)):
        far = back_off(solid, h)
        if stretch_free(solid, h, 0.0, far):
            continue
        lo, hi = 0.0, far  # the path from hi back is free; from lo it is not
        while hi - lo > resolution:
            mid = 0.5 * (lo + hi)
            if stretch_free(solid, h, mid, hi):
                hi = mid
            else:
                lo = mid
        out[i] = hi
    return out


def closing_region(gripper: Gripper, opening: float) -> tuple[np.ndarray, np.ndarray]:
    """The box the pads close through (gripper frame): its centre and size. Across the closing
    axis it spans the inner faces at ``opening``; along the pads' width, their width; along the
    approach, the pads' length at this opening and at the narrowest (a four-bar's pads move along
    the approach as they close)."""
    pad = gripper.spec["pad"]
    z = [float(gripper.tcp_z(w)) for w in (opening, gripper.min_width)]
    lo, hi = min(z) - 0.5 * pad["length"], max(z) + 0.5 * pad["length"]
    return np.array([0.0, 0.0, 0.5 * (lo + hi)]), np.array([max(float(opening), 1e-6), pad["width"], hi - lo])


def straddles(solid: Solid, gripper: Gripper, pose: np.ndarray, opening: float) -> bool:
    """Whether any of the part lies between the open pads of the hand at ``pose`` (so that
    closing can meet it)."""
    c, size = closing_region(gripper, opening)
    R = np.asarray(pose, dtype=np.float64)[:3, :3]
    centre = R @ c + pose[:3, 3]
    lo, hi = _box_bounds(centre, R, size)
    return solid.hits(fcl.Box(*size), R, centre, lo, hi)
