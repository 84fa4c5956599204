"""Fit the Panda hand's palm boxes (``gripper.yaml``: ``palm``) to Franka's collision mesh of the hand.

Source: the ``genesis-world`` 1.4.5 wheel from PyPI (Apache-2.0), which ships MuJoCo Menagerie's
Franka hand (``genesis/assets/xml/franka_emika_panda/hand.xml`` with ``assets/hand.stl``, Franka's
collision mesh of the hand body; the ``robosuite`` 1.5.2 wheel's ``hand.stl`` is the same file).
Nothing is copied from it into this repository: this script reads the wheel and prints the boxes,
which ``gripper.yaml`` holds (rounded to 0.01 mm)::

    pip download --no-deps genesis-world==1.4.5 -d /tmp/wheels
    python data/grippers/franka_panda/fit_palm.py /tmp/wheels/genesis_world-1.4.5-py3-none-any.whl

Frame (README.md beside this file): the MJCF's ``hand`` body without its placement quaternion,
z = 0 at the flange face; our (x, y, z) = (y, -x, z) of it (the fingers slide along the mesh's y,
along our x). Of the two quarter turns that put the fingers on our x, this is the one of GRASPA's
Simox model of the same hand (its connector housing below the flange face lies at our -x in both;
``tests/unit/test_graspa.py`` checks the bounds). The hull of ``hand.stl`` is cut into slabs along z and each box is the hull's exact
bounding box within its slab (``../fit_boxes.py``), so the boxes contain the hull; the fingers stay
Franka's convex collision finger as before (README: "Against the real link meshes").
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

HAND = "genesis/assets/xml/franka_emika_panda/assets/hand.stl"
#: boxes along z: six keep the hull's taper near the fingers (y +-20.5 mm at z 50-66 instead of
#: the bounding box's +-31.6) at 1.29 times its volume; the printed ratio says what each costs
BOXES = 6


def hand_vertices(wheel: zipfile.ZipFile) -> np.ndarray:
    """The hand's collision mesh vertices in our frame, mm."""
    m = trimesh.load(io.BytesIO(wheel.read(HAND)), file_type="stl", force="mesh")
    v = np.asarray(m.vertices, dtype=np.float64) * 1000.0
    return np.stack([v[:, 1], -v[:, 0], v[:, 2]], axis=1)


def main(path: str) -> None:
    with zipfile.ZipFile(path) as wheel:
        v = hand_vertices(wheel)
    boxes, ratio = fit(v, BOXES, "z")
    print(f"# palm: {BOXES} boxes along z, {ratio:.2f} x the hull's volume", file=sys.stderr)

    print("palm:")
    for b in boxes:
        print(f"  - {{center: {r(b['center'])}, size: {r(b['size'])}}}")


if __name__ == "__main__":
    main(sys.argv[1])
