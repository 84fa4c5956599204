"""Grippers as data: load ``data/grippers/<name>/gripper.yaml`` and give geometry at any opening.

Frame convention (one for all grippers): origin at the gripper base (the mounting flange),
approach along +z, fingers close along x (left finger at -x, right at +x), y = z x x. The tool
centre point (TCP) is the centre between the pads; its depth ``tcp_z(width)`` is part of the spec
(fixed for a prismatic hand, a function of the width for a four-bar linkage).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml



@dataclass(frozen=True)
class Box:
    """An axis-aligned box in the gripper frame."""

    name: str
    center: np.ndarray  # (3,)
    size: np.ndarray  # (3,)


@dataclass(frozen=True)
class Gripper:
    name: str
    spec: dict
    path: Path

    @property
    def max_width(self) -> float:
        return float(self.spec["max_width"])

    @property
    def min_width(self) -> float:
        return float(self.spec["min_width"])

    @property
    def symmetric(self) -> bool:
        return bool(self.spec["symmetric"])

    def driver_angle(self, width: np.ndarray | float) -> np.ndarray:
        """Four-bar driver angle q for a width (inverse of the gap formula); 0 for prismatic."""
        k = self.spec["kinematics"]
        w = np.asarray(width, dtype=np.float64)
        if k["type"] == "prismatic":
            return np.zeros_like(w)
        a, b = 0.5 * k["gap_cos"], 0.5 * k["gap_sin"]
        r, phi = np.hypot(a, b), np.arctan2(b, a)
        c = np.clip((w - k["gap_offset"]) / (2 * r), -1.0, 1.0)
        return np.clip(np.arccos(c) - phi, 0.0, k["q_max"])

    def width_at(self, q: np.ndarray | float) -> np.ndarray:
        """Four-bar width for driver angle q."""
        k = self.spec["kinematics"]
        q = np.asarray(q, dtype=np.float64)
        return k["gap_offset"] + k["gap_cos"] * np.cos(q) - k["gap_sin"] * np.sin(q)

    def tcp_z(self, width: np.ndarray | float) -> np.ndarray:
        """Depth (m, along +z from the base) of the pad centre at a given width."""
        k = self.spec["kinematics"]
        w = np.asarray(width, dtype=np.float64)
        if k["type"] == "prismatic":
            return np.full_like(w, k["tcp_z"])
        q = self.driver_angle(w)
        return k["tcp_z_open"] + 0.5 * k["gap_sin"] * (np.cos(q) - 1.0) + 0.5 * k["gap_cos"] * np.sin(q)

    def part_names(self) -> list[str]:
        """Names of the collision parts, in the order of :meth:`collision_box_arrays`."""
        names = [f"palm{i}" for i in range(len(self.spec["palm"]))]
        for side in ("left", "right"):
            names += [f"{side}_pad", f"{side}_finger", f"{side}_finger_lower"]
        return names

    def collision_box_arrays(self, widths: np.ndarray, clearance: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Centres and sizes of every collision part at each opening, vectorised.

        Each finger is a pad box at the tip, a box behind the pad running down to where the finger
        leaves the palm, and a box below the pad (set back by ``finger.inset``). The pads' depth
        follows the width (``tcp_z``); the opening used is ``width + 2 clearance`` (at most
        ``max_width``), so that pads that touch the object at the contacts, or are tilted against
        the surface within the sampling cone, do not count as a collision. A part that does not
        exist at some width (zero extent) has size 0 there.

        Parameters
        ----------
        widths : (n,) grasp widths (m)

        Returns
        -------
        centres : (n, p, 3) float64; sizes : (n, p, 3) float64, in the gripper frame, parts in
        :meth:`part_names` order
        """
        s = self.spec
        pad, fin = s["pad"], s["finger"]
        w = np.atleast_1d(np.asarray(widths, dtype=np.float64))
        n = len(w)
        # The gripper cannot open past max_width: near it, the clearance shrinks.
        half = np.minimum(0.5 * w + float(clearance), 0.5 * self.max_width)
        zc = self.tcp_z(np.minimum(w, self.max_width))
        pad_t, pad_lo, pad_hi = pad["thickness"], zc - 0.5 * pad["length"], zc + 0.5 * pad["length"]
        centres, sizes = [], []
        for b in s["palm"]:
            centres.append(np.broadcast_to(np.array(b["center"], float), (n, 3)))
            sizes.append(np.broadcast_to(np.array(b["size"], float), (n, 3)))
        zero = np.zeros(n)
        for sign in (-1.0, 1.0):
            parts = [  # (x0, x1, z0, z1, extent along y), x measured outward from the grasp centre
                (half, half + pad_t, pad_lo, pad_hi, pad["width"]),
                (half + pad_t, half + pad_t + fin["thickness"], np.full(n, fin["base_z"]), pad_hi, fin["width"]),
                (half + fin["inset"], half + pad_t, np.full(n, fin["base_z"]), pad_lo, fin["width"]),
            ]
            for x0, x1, z0, z1, wy in parts:
                dx, dz = np.maximum(x1 - x0, 0.0), np.maximum(z1 - z0, 0.0)
                exists = (dx > 0) & (dz > 0)
                centres.append(np.stack([sign * 0.5 * (x0 + x1), zero, 0.5 * (z0 + z1)], axis=1))
                sizes.append(np.where(exists[:, None], np.stack([dx, np.full(n, wy), dz], axis=1), 0.0))
        return np.stack(centres, axis=1), np.stack(sizes, axis=1)

    def collision_boxes(self, width: float, clearance: float = 0.0) -> list[Box]:
        """The collision parts at one opening, as boxes (parts of zero extent left out)."""
        c, z = self.collision_box_arrays(np.array([width]), clearance)
        return [Box(name, c[0, j], z[0, j]) for j, name in enumerate(self.part_names()) if np.all(z[0, j] > 0)]


def load_gripper(folder: str | os.PathLike) -> Gripper:
    """Load and validate a gripper folder (or its gripper.yaml)."""
    path = Path(folder)
    if path.is_dir():
        path = path / "gripper.yaml"
    with open(path) as f:
        spec = yaml.safe_load(f)
    from .config import GRIPPER_SCHEMA, validate  # here: the physics engines import this module without jsonschema

    validate(spec, GRIPPER_SCHEMA, f"gripper {path}")
    if spec["name"] != path.parent.name:
        raise ValueError(f"gripper {path}: name {spec['name']!r} differs from its folder {path.parent.name!r}")
    return Gripper(spec["name"], spec, path.resolve())


def gripper_dirs(root: str | os.PathLike) -> list[Path]:
    """Every gripper folder under ``root``."""
    return sorted(p.parent for p in Path(root).glob("*/gripper.yaml"))
