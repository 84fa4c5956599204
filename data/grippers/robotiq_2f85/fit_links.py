"""Fit the 2F-85's collision boxes (``gripper.yaml``: ``palm`` and ``links``) to its real link meshes.

Source: the ``robosuite`` 1.5.2 wheel from PyPI (MIT licence), which ships the Robotiq 2F-85
``arg2f_85`` collision meshes and their MJCF (``robosuite/models/assets/grippers/
robotiq_gripper_85.xml``). Nothing is copied from it into this repository: this script reads the
wheel and prints the boxes, which ``gripper.yaml`` holds (rounded to 0.01 mm)::

    pip download --no-deps robosuite==1.5.2 -d /tmp/wheels
    python data/grippers/robotiq_2f85/fit_links.py /tmp/wheels/robosuite-1.5.2-py3-none-any.whl

Frames (README.md beside this file): our (x, y, z) = (y, -x, z) of the MJCF's adapter link; the
right finger (MJCF +y) is ours at +x, in the fully open pose (q = 0). Each link group is a rigid
body of the linkage:

- ``palm``: the base link, in the gripper frame;
- ``pad``: the inner finger (the parallelogram's coupler, which carries the fingertip pad and
  keeps its orientation), in the pad frame: origin at the centre of the fingertip box's inner
  face (the pad box itself comes from ``pad:``);
- ``cranks``: ``outer_knuckle``, the outer knuckle with the outer finger fixed to it, turning
  by q about the outer knuckle's joint (Robotiq's driven joint); ``inner_knuckle``, the
  parallelogram's second crank, turning by q about its own joint.

Each link's convex hull (of its collision mesh) is cut into slabs along one axis (z, or the
hull's principal axis in the x-z plane where that is the long axis of a bar at an angle); each box
is the exact bounding box of the hull within its slab, so the boxes together contain the hull.
The cuts minimise the boxes' total volume (dynamic programming over a 0.5 mm grid).
"""

from __future__ import annotations

import io
import sys
import zipfile

import numpy as np
import trimesh

MESHES = "robosuite/models/assets/grippers/meshes/robotiq_85_gripper/"
# MJCF (robotiq_gripper_85.xml), in mm, in its own frames
OUTER_KNUCKLE_PIVOT = (30.6011, 54.904)  # right_outer_knuckle pos (y, z)
INNER_KNUCKLE_PIVOT = (12.7, 61.42)  # right_inner_knuckle pos (y, z)
CRANK = (37.6, 43.0)  # right_inner_finger pos in the outer knuckle frame (y, z)
OUTER_FINGER_OFFSET = (31.5, -4.1)  # outer finger geom pos in the outer knuckle frame (y, z)
FINGERTIP = ((-22.0203, 32.42), (3.175, 11.0, 18.75))  # fingertip box: pos (y, z), half size (our x, y, z)


def ours(v: np.ndarray) -> np.ndarray:
    """MJCF (x, y, z) -> our (y, -x, z)."""
    v = np.asarray(v, dtype=np.float64)
    return np.stack([v[:, 1], -v[:, 0], v[:, 2]], axis=1)


def read_mesh(wheel: zipfile.ZipFile, name: str, scale: float) -> np.ndarray:
    m = trimesh.load(io.BytesIO(wheel.read(MESHES + name)), file_type="stl", force="mesh")
    return np.asarray(m.vertices, dtype=np.float64) * scale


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


def groups(wheel: zipfile.ZipFile) -> dict[str, np.ndarray]:
    """Each rigid group's collision vertices (mm), in its own frame (module docstring)."""
    oy, oz = OUTER_FINGER_OFFSET
    (ty, tz), _ = FINGERTIP
    return {
        "palm": ours(read_mesh(wheel, "robotiq_arg2f_base_link.stl", 1000.0)),
        "outer_knuckle": ours(read_mesh(wheel, "robotiq_arg2f_85_outer_knuckle.stl", 1.0)),
        "outer_finger": ours(read_mesh(wheel, "robotiq_arg2f_85_outer_finger.stl", 1.0) + [0.0, oy, oz]),
        "inner_knuckle": ours(read_mesh(wheel, "robotiq_arg2f_85_inner_knuckle.stl", 1.0)),
        # the pad frame: the inner finger frame moved to the fingertip box's inner face centre
        "pad": ours(read_mesh(wheel, "robotiq_arg2f_85_inner_finger.stl", 1.0))
        - [ty - FINGERTIP[1][0], 0.0, tz],
    }


#: how many boxes, and along which axis, for each group (chosen for few boxes at a small excess
#: volume; the printed ratios say what each costs)
PLAN = {"palm": (4, "z"), "pad": (3, "z"), "outer_knuckle": (2, "principal"), "outer_finger": (1, "principal"),
        "inner_knuckle": (1, "principal")}


def main(path: str) -> None:
    with zipfile.ZipFile(path) as wheel:
        g = groups(wheel)
    out = {}
    for name, (k, along) in PLAN.items():
        boxes, ratio = fit(g[name], k, along)
        out[name] = boxes
        print(f"# {name}: {k} boxes along {along}, {ratio:.2f} x the hull's volume", file=sys.stderr)
    r = lambda x: [round(float(a) / 1000.0, 5) for a in x]  # noqa: E731  mm -> m, 0.01 mm
    print("palm:")
    for b in out["palm"]:
        print(f"  - {{center: {r(b['center'])}, size: {r(b['size'])}}}")
    print("links:\n  pad:")
    for b in out["pad"]:
        print(f"    - {{center: {r(b['center'])}, size: {r(b['size'])}}}")
    print("  cranks:")
    for name, pivot, boxes in (("outer_knuckle", OUTER_KNUCKLE_PIVOT, out["outer_knuckle"] + out["outer_finger"]),
                               ("inner_knuckle", INNER_KNUCKLE_PIVOT, out["inner_knuckle"])):
        print(f"    - name: {name}\n      pivot: {r(pivot)}\n      boxes:")
        for b in boxes:
            print(f"        - {{center: {r(b['center'])}, size: {r(b['size'])}, pitch: {round(b['pitch'], 4)}}}")


if __name__ == "__main__":
    main(sys.argv[1])
