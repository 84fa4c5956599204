"""Grippers as data: load ``data/grippers/<name>/gripper.yaml`` and give geometry at any opening.

Frame convention (one for all grippers): origin at the gripper base (the mounting flange),
approach along +z, fingers close along x (left finger at -x, right at +x), y = z x x. The tool
centre point (TCP) is the centre between the pads; its depth ``tcp_z(width)`` is part of the spec
(fixed for a prismatic hand, a function of the width for a four-bar linkage).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml


def _turn_y(angle: float) -> np.ndarray:
    """Rotation by ``angle`` (rad) about +y."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _turn_y_many(angles: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations about +y."""
    a = np.asarray(angles, dtype=np.float64)
    c, s, z, o = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _side(c, sign: float) -> np.ndarray:
    """A right-finger point on the given side (the left is the right turned half a turn about z)."""
    c = np.asarray(c, dtype=np.float64)
    return np.array([sign * c[0], sign * c[1], c[2]])


@dataclass(frozen=True)
class Box:
    """A box in the gripper frame: its centre, its size along its own axes, and those axes
    (the columns of ``rotation``; the identity for an axis-aligned box)."""

    name: str
    center: np.ndarray  # (3,)
    size: np.ndarray  # (3,)
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))  # (3, 3)

    @property
    def transform(self) -> np.ndarray:
        """(4, 4) pose of the box's own frame in the gripper frame."""
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self.rotation, self.center
        return T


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

    @property
    def links(self) -> dict | None:
        """The linkage's boxes fitted to the real link meshes (``links`` in the spec), or None."""
        return self.spec.get("links")

    @property
    def crank_names(self) -> list[str]:
        """Names of the fitted linkage's cranks (:meth:`linkage`), without the side; empty without."""
        return [lk["name"] for lk in (self.links or {}).get("cranks", [])]

    def pad_link_boxes(self, sign: float) -> list[tuple[np.ndarray, np.ndarray]]:
        """(centre, half size) of the boxes that move with a pad, in a frame at the pad's inner
        face centre (gripper axes; ``sign`` -1 left, +1 right): the pad box, then either the
        spec's ``links.pad`` boxes (fitted to the real finger) or the ``finger`` boxes (one behind
        the pad down to ``base_z``, one below the pad set back by ``inset``)."""
        s = self.spec
        pad = s["pad"]
        t = pad["thickness"]
        boxes = [(np.array([sign * t / 2, 0.0, 0.0]), np.array([t, pad["width"], pad["length"]]) / 2)]
        if self.links is not None:
            boxes += [(_side(b["center"], sign), np.asarray(b["size"], dtype=np.float64) / 2) for b in self.links["pad"]]
            return boxes
        fin, k = s["finger"], s["kinematics"]
        tcp_z = k["tcp_z"] if k["type"] == "prismatic" else k["tcp_z_open"]
        lo = fin["base_z"] - tcp_z
        hi = 0.5 * pad["length"]
        x0, x1 = t, t + fin["thickness"]
        boxes.append((np.array([sign * (x0 + x1) / 2, 0.0, (lo + hi) / 2]), np.array([x1 - x0, fin["width"], hi - lo]) / 2))
        below = -0.5 * pad["length"]
        inset = fin["inset"]
        if inset < t and below - lo > 0:
            boxes.append((np.array([sign * (inset + t) / 2, 0.0, (lo + below) / 2]),
                          np.array([t - inset, fin["width"], below - lo]) / 2))
        return boxes

    def linkage(self, sign: float) -> list[tuple[str, np.ndarray, list[tuple[np.ndarray, np.ndarray, np.ndarray]]]]:
        """The links that turn by the driver angle q about their own joints in the palm (the
        spec's ``links.cranks``: a parallelogram's real cranks), for one side: (name, joint
        position (3,) in the gripper frame, boxes (centre, half size, rotation) in the link frame
        at q = 0, which has the gripper's axes). The left side is the right turned half a turn
        about z. Empty without ``links``."""
        if self.links is None:
            return []
        out = []
        for lk in self.links.get("cranks", []):
            px, pz = lk["pivot"]
            boxes = [(_side(b["center"], sign), np.asarray(b["size"], dtype=np.float64) / 2,
                      _turn_y(sign * float(b.get("pitch", 0.0)))) for b in lk["boxes"]]
            out.append((lk["name"], np.array([sign * px, 0.0, pz]), boxes))
        return out

    def part_names(self) -> list[str]:
        """Names of the collision parts, in the order of :meth:`collision_box_arrays`."""
        names = [f"palm{i}" for i in range(len(self.spec["palm"]))]
        for side, sign in (("left", -1.0), ("right", 1.0)):
            if self.links is None:
                names += [f"{side}_pad", f"{side}_finger", f"{side}_finger_lower"]
                continue
            names += [f"{side}_pad"] + [f"{side}_finger{i}" for i in range(len(self.links["pad"]))]
            for suffix in ("", "_closed"):  # as the hand starts, at the grasp width
                for name, _, boxes in self.linkage(sign):
                    names += [f"{side}_{name}{i}{suffix}" for i in range(len(boxes))]
        return names

    def collision_box_arrays(self, widths: np.ndarray, clearance: float = 0.0
                             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centres, sizes and rotations of every collision part at each opening, vectorised.

        Each finger is a pad box at the tip and the boxes that move with it
        (:meth:`pad_link_boxes`); a linkage fitted to real link meshes adds the links that turn
        about their joints by the driver angle (:meth:`linkage`), twice: at the opening the hand
        starts at and at the grasp width (parts named ``..._closed``), since they turn inward as
        the fingers close. The pads' depth follows the
        width (``tcp_z``); the opening used is ``width + 2 clearance`` (at most ``max_width``),
        so that pads that touch the object at the contacts, or are tilted against the surface
        within the sampling cone, do not count as a collision; the turning links take the driver
        angle of that opening. A part that does not exist at some width (zero extent) has size 0
        there.

        Parameters
        ----------
        widths : (n,) grasp widths (m)

        Returns
        -------
        centres : (n, p, 3) float64; sizes : (n, p, 3) float64; rotations : (n, p, 3, 3) float64
        (each box's axes in the gripper frame), in the gripper frame, parts in :meth:`part_names`
        order
        """
        s = self.spec
        w = np.atleast_1d(np.asarray(widths, dtype=np.float64))
        n = len(w)
        # The gripper cannot open past max_width: near it, the clearance shrinks.
        half = np.minimum(0.5 * w + float(clearance), 0.5 * self.max_width)
        zc = self.tcp_z(np.minimum(w, self.max_width))
        centres, sizes, rots = [], [], []
        eye = np.broadcast_to(np.eye(3), (n, 3, 3))
        for b in s["palm"]:
            centres.append(np.broadcast_to(np.array(b["center"], float), (n, 3)))
            sizes.append(np.broadcast_to(np.array(b["size"], float), (n, 3)))
            rots.append(eye)
        if self.links is None:
            pad, fin = s["pad"], s["finger"]
            pad_t, pad_lo, pad_hi = pad["thickness"], zc - 0.5 * pad["length"], zc + 0.5 * pad["length"]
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
                    rots.append(eye)
        else:
            q = self.driver_angle(2.0 * half)
            q_closed = self.driver_angle(np.minimum(w, self.max_width))
            for sign in (-1.0, 1.0):
                origin = np.stack([sign * half, np.zeros(n), zc], axis=1)
                for c, h in self.pad_link_boxes(sign):
                    centres.append(origin + c)
                    sizes.append(np.broadcast_to(2 * h, (n, 3)))
                    rots.append(eye)
                # the cranks at the opening the hand starts at, then at the grasp width: they turn
                # inward as the hand closes, and one that meets the part on the way stops the
                # pads short of their contacts. The sweep between the two is not checked (a crank
                # point strays up to about 5 mm from the line between its end poses); the
                # simulation sees such a hit (the pads then close on nothing). Measured on the
                # default run at 71b4d9b: 38 of the 2F-85's 57,802 collision-free grasps (0.07%)
                # meet the part with a crank at one of seven angles between the two. The pads
                # and what moves with them stay at the grasp width's depth, opened by the
                # clearance in x (the convention since the first collide; the simulator starts
                # them at the opened width's depth, 1-4 mm lower on the 2F-85). Measured the
                # same way on every tenth candidate (24,930): at the start's depth no grasp that
                # passes here would collide, and 25 that fail here would pass, so this is the
                # stricter of the two
                cranks = self.linkage(sign)
                for angle in (q, q_closed):
                    R = _turn_y_many(-sign * angle)  # the right driver turns about -y as q grows
                    for _, pivot, boxes in cranks:
                        for c, h, Rb in boxes:
                            centres.append(pivot + np.einsum("nij,j->ni", R, c))
                            sizes.append(np.broadcast_to(2 * h, (n, 3)))
                            rots.append(R @ Rb)
        return np.stack(centres, axis=1), np.stack(sizes, axis=1), np.stack(rots, axis=1)

    def collision_boxes(self, width: float, clearance: float = 0.0) -> list[Box]:
        """The collision parts at one opening, as boxes (parts of zero extent left out)."""
        c, z, r = self.collision_box_arrays(np.array([width]), clearance)
        return [Box(name, c[0, j], z[0, j], r[0, j]) for j, name in enumerate(self.part_names()) if np.all(z[0, j] > 0)]


def load_gripper(folder: str | os.PathLike) -> Gripper:
    """Load and validate a gripper folder (or its gripper.yaml)."""
    path = Path(folder)
    if path.is_dir():
        path = path / "gripper.yaml"
    with open(path) as f:
        spec = yaml.safe_load(f)
    from .config import GRIPPER_SCHEMA, validate  # here: the physics engines import this module without jsonschema

    validate(spec, GRIPPER_SCHEMA, f"gripper {path}")
    if "links" not in spec and "finger" not in spec:
        raise ValueError(f"gripper {path}: needs `finger` (its finger boxes) or `links` (boxes fitted to its links)")
    if "links" in spec and spec["kinematics"]["type"] != "four_bar":
        raise ValueError(f"gripper {path}: `links` describes a four-bar linkage; this gripper's kinematics are "
                         f"{spec['kinematics']['type']}")
    if spec["name"] != path.parent.name:
        raise ValueError(f"gripper {path}: name {spec['name']!r} differs from its folder {path.parent.name!r}")
    return Gripper(spec["name"], spec, path.resolve())


def gripper_dirs(root: str | os.PathLike) -> list[Path]:
    """Every gripper folder under ``root``."""
    return sorted(p.parent for p in Path(root).glob("*/gripper.yaml"))


def builtin_gripper_root() -> Path:
    """The folder of the built-in grippers, one folder each (what ``gripper_dir`` names in the config).

    Their one source is ``data/grippers/`` in the repository. A wheel carries them as package data,
    ``graspfactory/builtin_grippers/`` (copied there at build time by setup.py), read with
    :mod:`importlib.resources`; a checkout (an editable install) has no copy and reads
    ``data/grippers/`` in place.
    """
    from importlib.resources import files

    packaged = files("graspfactory") / "builtin_grippers"
    if packaged.is_dir():
        return Path(str(packaged))
    return Path(__file__).resolve().parents[2] / "data" / "grippers"


def find_gripper(gripper: str | os.PathLike) -> Path:
    """The gripper a user names: a folder holding gripper.yaml (or that file), else the name of a
    built-in gripper (``franka_panda``, ``robotiq_2f85``)."""
    from .errors import InputError

    path = Path(gripper)
    if path.exists():
        return path
    builtin = builtin_gripper_root() / str(gripper)
    if path.name == str(gripper) and (builtin / "gripper.yaml").is_file():
        return builtin
    names = ", ".join(p.name for p in gripper_dirs(builtin_gripper_root()))
    raise InputError(f"gripper {str(gripper)!r}: no such folder, nor a built-in gripper (built-in: {names})")
