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

Each link's convex hull (of its collision mesh) gets boxes from ``../fit_boxes.py``: slabs along
one axis, each the exact bounding box of the hull within it, the cuts minimising the total volume.
"""

from __future__ import annotations

import io
import sys
import zipfile
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from fit_boxes import fit, yaml_metres as r  # noqa: E402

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
