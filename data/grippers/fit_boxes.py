"""Collision boxes around a link's convex hull: the fit both grippers' ``fit_*.py`` scripts use.

The hull is cut into slabs along one axis (z, or the hull's principal axis in the x-z plane where
that is the long axis of a bar at an angle); each box is the exact bounding box of the hull within
its slab, so the boxes together contain the hull. The cuts minimise the boxes' total volume
(dynamic programming over a 0.5 mm grid). Coordinates are in mm.
"""

from __future__ import annotations

import numpy as np
import trimesh


def _slab_points(P: np.ndarray, E: np.ndarray, a: float, b: float) -> np.ndarray:
    """The hull's points with a <= z <= b: its vertices there and its edges' crossings of z = a, b."""
    pts = [P[(P[:, 2] >= a) & (P[:, 2] <= b)]]
    p0, p1 = P[E[:, 0]], P[E[:, 1]]
    dz = p1[:, 2] - p0[:, 2]
    for c in (a, b):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (c - p0[:, 2]) / dz
        m = (dz != 0) & (t >= 0) & (t <= 1)
        pts.append(p0[m] + t[m, None] * (p1[m] - p0[m]))
    return np.concatenate(pts)


def fit(v: np.ndarray, k: int, along: str = "z", step: float = 0.5) -> tuple[list[dict], float]:
    """k boxes around the convex hull of v (mm), slabs along z or the principal x-z axis.

    Returns the boxes ({center, size, pitch}: pitch the turn of the box's axes about +y, rad) and
    the ratio of their volume to the hull's."""
    hull = trimesh.convex.convex_hull(v)
    if along == "z":
        d = np.array([0.0, 1.0])
    else:
        p = v[:, [0, 2]] - v[:, [0, 2]].mean(axis=0)
        d = np.linalg.eigh(p.T @ p)[1][:, 1]
        d = d if d[1] >= 0 else -d
    pitch = float(np.arctan2(d[0], d[1]))  # the box's z axis, turned by pitch about +y
    c, s = np.cos(pitch), np.sin(pitch)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])  # columns: the box axes in the link frame
    P = np.asarray(hull.vertices) @ R
    E = np.asarray(hull.edges_unique)
    lo, hi = P[:, 2].min(), P[:, 2].max()
    grid = np.concatenate([np.arange(lo, hi, step), [hi]])
    g = len(grid)

    def box(i, j):
        q = _slab_points(P, E, grid[i], grid[j])
        bl, bh = q.min(axis=0), q.max(axis=0)
        return float(np.prod(bh - bl)), bl, bh

    vol = {}
    best = np.full((k + 1, g), np.inf)
    arg = np.zeros((k + 1, g), dtype=int)
    best[0, 0] = 0.0
    for m in range(1, k + 1):
        for j in range(1, g):
            for i in range(m - 1, j):
                if not np.isfinite(best[m - 1, i]):
                    continue
                if (i, j) not in vol:
                    vol[(i, j)] = box(i, j)[0]
                x = best[m - 1, i] + vol[(i, j)]
                if x < best[m, j]:
                    best[m, j], arg[m, j] = x, i
    cuts, j = [g - 1], g - 1
    for m in range(k, 0, -1):
        j = arg[m, j]
        cuts.append(j)
    cuts = cuts[::-1]
    boxes = []
    for i, j in zip(cuts[:-1], cuts[1:]):
        _, bl, bh = box(i, j)
        boxes.append({"center": (R @ (0.5 * (bl + bh))).tolist(), "size": (bh - bl).tolist(), "pitch": pitch})
    return boxes, float(best[k, g - 1] / hull.volume)




def yaml_metres(x) -> str:
    """A list of mm values as metres for ``gripper.yaml``, to 0.01 mm, without an exponent (YAML 1.1
    reads ``2e-05`` as text)."""
    def num(a: float) -> str:
        t = f"{float(a) / 1000.0:.5f}".rstrip("0")
        return "0.0" if float(t) == 0 else t + "0" * t.endswith(".")

    return "[" + ", ".join(num(a) for a in x) + "]"
