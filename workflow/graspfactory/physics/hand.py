"""The simulated hand of a gripper, engine-neutral: what every engine builds from ``gripper.yaml``
(SAPIEN's articulation, MuJoCo's model), written once.

The hand is a chain from the world (a fixed base): six virtual joints (prismatic x, y, z, then
revolute yaw, roll, pitch about the world axes through the start TCP, :data:`~.protocol.VIRTUAL`)
carry the palm, fixed to the last of them at the gripper base's start pose; the fingers hang from
the palm. No hand link feels gravity (the drives need not hold it up), and the hand's shapes
collide with the object only.

- Prismatic hand (Panda): one prismatic joint per finger, along the closing axis (outward), its
  link's origin the pad's inner face centre; the right finger is coupled to the left.
- Four-bar hand (2F-85): per side a revolute driver at the knuckle (the centre of the pad's arc,
  ``q > 0`` closes) and a revolute pad joint at the bar's end, coupled pad = -driver, so that the
  pad stays parallel while it moves on the arc and rises as it closes; the right driver is coupled
  to the left. The drivers' torque limit is the grip force times the bar's lever at the opening
  the hand starts at (:func:`~.protocol.driver_torque_limit`). Where the spec fits the linkage to
  its real link meshes (``links``), the real cranks (the 2F-85's outer knuckle with its outer
  finger, and its inner knuckle) are links of their own on the palm, each turning about its own
  joint, coupled to its driver's angle; the hand's shapes never touch each other then (they
  overlap at the pins). Left out: the underactuated adaptive wrap (the proximal phalanx touching
  first and the fingertip curling in); only the parallel pinch is modelled.

:func:`hand_model` builds the description for a gripper and the opening the hand starts at.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..grippers import Gripper
from .protocol import AXES, VIRTUAL, bar_radius, finger_force_limit, per_gripper, world_from_gripper_start

#: kg of a virtual link (and of SAPIEN's fixed base)
VIRTUAL_MASS = 0.01
#: kg m^2: every hand link's principal moments of inertia, about its origin
LINK_INERTIA = (1e-5, 1e-5, 1e-5)
#: kg of a prismatic finger (Panda)
FINGER_MASS = 0.015
#: kg of a four-bar driver (2F-85), its pad, and each real crank of a fitted linkage
DRIVER_MASS, PAD_MASS, CRANK_MASS = 0.02, 0.03, 0.02


@dataclass(frozen=True)
class Box:
    """A collision box in its link's frame: centre, half size, and its axes (the columns of
    ``rotation``; None: the link's axes)."""

    center: np.ndarray
    half: np.ndarray
    rotation: np.ndarray | None = None


@dataclass(frozen=True)
class Joint:
    """A link's joint to its parent: ``type`` "prismatic", "revolute" or "fixed"; ``frame``, the
    child link's frame at q = 0 in the parent's (a translation for a moving joint; the palm's is
    the gripper base's start pose); ``axis``, in both frames; ``limits`` (lo, hi), None for none;
    ``armature`` (kg or kg m^2), None where the engine's own setting applies (the virtual joints:
    MuJoCo's ``evaluate.mujoco.hand_armature``, none in PhysX)."""

    type: str
    frame: np.ndarray
    axis: tuple | None = None
    limits: tuple | None = None
    armature: float | None = None


@dataclass(frozen=True)
class Link:
    name: str
    parent: str | None  # None: the fixed base (the world)
    mass: float
    inertia: tuple  # principal moments about the link's origin, along its axes
    joint: Joint
    boxes: tuple = ()


@dataclass(frozen=True)
class Drive:
    """Position drives on ``joints``: stiffness, damping, force (N) or torque (N m) limit, None
    for none."""

    joints: tuple
    stiffness: float
    damping: float
    force_limit: float | None


@dataclass(frozen=True)
class Coupling:
    """``joint``'s position = ``ratio`` x ``follows``'s; ``kind``: "pad" (a four-bar pad to its
    driver), "crank" (a real crank to its driver) or "sides" (right to left)."""

    joint: str
    follows: str
    ratio: float
    kind: str


@dataclass(frozen=True)
class HandModel:
    kind: str  # the kinematics' type: "prismatic" or "four_bar"
    links: tuple  # Link, parents before children
    hand_drive: Drive  # the virtual joints
    finger_drive: Drive  # the joints driven to close
    couplings: tuple  # Coupling
    pads: tuple  # (left, right): the links whose contacts are the pads'
    cranks: tuple  # the real cranks of a fitted linkage, with their side
    start: dict  # joint -> position at the opening the hand starts at
    overlapping: bool  # the links overlap at their pins: the hand's shapes must never touch each other
    travel: float  # m: no finger point moves farther than this from where it is with the hand shut

    def link(self, name: str) -> Link:
        return next(lk for lk in self.links if lk.name == name)

    @property
    def mass(self) -> float:
        """kg: every link's mass together."""
        return float(sum(lk.mass for lk in self.links))


def _at(c) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = c
    return T


def start_positions(gripper: Gripper, width: float) -> dict:
    """The finger joints' positions with the hand open to ``width``: half of it per prismatic
    finger; the four-bar's driver angle on each driver and real crank, its negative on each pad."""
    if gripper.spec["kinematics"]["type"] == "prismatic":
        return {"left_finger": 0.5 * width, "right_finger": 0.5 * width}
    qd = float(gripper.driver_angle(width))
    q = {}
    for side in ("left", "right"):
        q[f"{side}_driver"], q[f"{side}_pad"] = qd, -qd
        for name in gripper.crank_names:
            q[f"{side}_{name}"] = qd
    return q


def link_boxes(gripper: Gripper, tiles: tuple[int, int] = (1, 1)) -> dict:
    """Each link's collision boxes (link name -> tuple of :class:`Box`), in its frame: the palm's
    (``palm`` in the spec); the boxes that move with a pad, on the pad's link, whose origin is the
    pad's inner face centre (:meth:`~...grippers.Gripper.pad_link_boxes`: the pad box first,
    :func:`tiled` into ``tiles``); each real crank's, at q = 0 (:meth:`~...grippers.Gripper.linkage`)."""
    pad = "finger" if gripper.spec["kinematics"]["type"] == "prismatic" else "pad"
    boxes = {"palm": tuple(Box(np.asarray(b["center"], dtype=np.float64), np.asarray(b["size"]) / 2)
                           for b in gripper.spec["palm"])}
    for side, sign in (("left", -1.0), ("right", 1.0)):
        (pc, ph), *rest = gripper.pad_link_boxes(sign)
        boxes[f"{side}_{pad}"] = tiled(Box(pc, ph), tiles) + tuple(Box(c, h) for c, h in rest)
        for name, _, bx in gripper.linkage(sign):
            boxes[f"{side}_{name}"] = tuple(Box(c, h, R) for c, h, R in bx)
    return boxes


def pad_tiles(params: dict, gripper: Gripper) -> tuple[int, int]:
    """``evaluate.pad_tiles`` for ``gripper``: (across the pad's width, along its length); (1, 1),
    the pad as one box, where the params predate the setting (labels stored before it)."""
    if "pad_tiles" not in params:
        return (1, 1)
    n_width, n_length = per_gripper(params, "pad_tiles", gripper.name)
    return int(n_width), int(n_length)


def pad_model(params: dict, gripper: Gripper) -> str:
    """``evaluate.pad_model`` for ``gripper``: "box" (the engine's friction on the pad's box) or
    "soft" (one soft-finger contact at the patch, ``physics.pads``); "box" where the params
    predate the setting (labels stored before it)."""
    model = str(params.get("pad_model", "box"))
    if model == "soft" and pad_tiles(params, gripper) != (1, 1):
        raise ConfigError(f"evaluate.pad_model soft needs pad_tiles [1, 1] for {gripper.name}, "
                         f"not {list(pad_tiles(params, gripper))}")
    return model


#: how far each tile reaches over an inner seam into its neighbour, as a share of its own size:
#: tiles that only abut leave their edges exposed at the seams, where MuJoCo's box collision finds
#: edge-edge contacts whose normals lie in the pad's plane (a part's corner where the seams of 2 x 2
#: tiles cross was held 1.7 times mu N sideways, bench/studies/bench_anchors.py); overlapping, the
#: pad's face is flat across the seams. A numerical construction, not a property of the pad
TILE_OVERLAP = 0.1


def tiled(box: Box, tiles: tuple[int, int]) -> tuple[Box, ...]:
    """A pad box (in its link's axes: x its thickness, y its width, z its length) as ``tiles``
    (across y, along z) boxes, each as thick as the pad, on a regular grid that fills it; each
    reaches :data:`TILE_OVERLAP` of its size over an inner seam, never past the pad's own edges
    (their union is the pad box)."""
    n_y, n_z = tiles
    if (n_y, n_z) == (1, 1):
        return (box,)
    hx, hy, hz = box.half

    def cells(h: float, n: int) -> list[tuple[float, float]]:
        edges = np.linspace(-h, h, n + 1)
        e = TILE_OVERLAP * 2 * h / n
        return [(max(-h, lo - e), min(h, hi + e)) for lo, hi in zip(edges[:-1], edges[1:])]

    out = []
    for y0, y1 in cells(hy, n_y):
        for z0, z1 in cells(hz, n_z):
            c = box.center + np.array([0.0, (y0 + y1) / 2, (z0 + z1) / 2])
            out.append(Box(c, np.array([hx, (y1 - y0) / 2, (z1 - z0) / 2]), box.rotation))
    return tuple(out)


def hand_model(gripper: Gripper, width: float, params: dict) -> HandModel:
    """The hand of ``gripper`` open to ``width`` (m), with the evaluate ``params``' drives and
    armature; the palm at the gripper base's start pose for that opening
    (:func:`~.protocol.world_from_gripper_start`); each pad's box as its ``pad_tiles``
    (:func:`tiled`)."""
    kin = gripper.spec["kinematics"]
    links, parent = [], None
    for name in VIRTUAL:
        jt = "prismatic" if name in ("x", "y", "z") else "revolute"
        links.append(Link(f"v_{name}", parent, VIRTUAL_MASS, LINK_INERTIA, Joint(jt, np.eye(4), AXES[name])))
        parent = f"v_{name}"
    boxes = link_boxes(gripper, pad_tiles(params, gripper))
    links.append(Link("palm", parent, float(gripper.spec["mass"]), LINK_INERTIA,
                      Joint("fixed", world_from_gripper_start(gripper, width)), boxes["palm"]))
    arm = float(params["finger_armature"])
    couplings, cranks = [], []
    for side, sign in (("left", -1.0), ("right", 1.0)):
        if kin["type"] == "prismatic":
            # joint frame at the gripper centre line, axis pointing outward along the closing axis
            links.append(Link(f"{side}_finger", "palm", FINGER_MASS, LINK_INERTIA,
                              Joint("prismatic", _at([0, 0, kin["tcp_z"]]), (sign, 0, 0), (0.0, 0.5 * gripper.max_width), arm),
                              boxes[f"{side}_finger"]))
            continue
        r = bar_radius(gripper)
        phi = np.arctan2(kin["gap_sin"], kin["gap_cos"])
        xc, zc = 0.5 * kin["gap_offset"], kin["tcp_z_open"] - 0.5 * kin["gap_sin"]
        # driver: revolute about -y (right) / +y (left) so that q > 0 closes, at the arc centre
        axis = (0, -sign, 0)
        links.append(Link(f"{side}_driver", "palm", DRIVER_MASS, LINK_INERTIA,
                          Joint("revolute", _at([sign * xc, 0, zc]), axis, (0.0, kin["q_max"]), arm * r * r)))
        # pad link origin at the bar's end; at q = 0 the end is at angle phi from the x axis
        end = [sign * r * np.cos(phi), 0.0, r * np.sin(phi)]
        links.append(Link(f"{side}_pad", f"{side}_driver", PAD_MASS, LINK_INERTIA,
                          Joint("revolute", _at(end), axis, (-kin["q_max"], 0.0), arm * r * r), boxes[f"{side}_pad"]))
        couplings.append(Coupling(f"{side}_pad", f"{side}_driver", -1.0, "pad"))
        for name, joint, _ in gripper.linkage(sign):
            # a real crank, turning by q about its own joint in the palm (coupled to the driver).
            # The driver stays at the arc's centre, so that the pad's contact forces act at its own
            # joint and its coupling carries no lever: with the driver at the outer knuckle's
            # joint, the pad 41 mm from the crank's end tilted on the coupling's give (SAPIEN's
            # tendon) and pressed 6-13 times the grip force (a face grasp on a box)
            links.append(Link(f"{side}_{name}", "palm", CRANK_MASS, LINK_INERTIA,
                              Joint("revolute", _at(joint), axis, (0.0, kin["q_max"]), arm * r * r),
                              boxes[f"{side}_{name}"]))
            couplings.append(Coupling(f"{side}_{name}", f"{side}_driver", 1.0, "crank"))
            cranks.append(f"{side}_{name}")
    if kin["type"] == "prismatic":
        fingers, pads = ("left_finger", "right_finger"), ("left_finger", "right_finger")
        k, c = params["finger_stiffness"], params["finger_damping"]
        couplings.append(Coupling("right_finger", "left_finger", 1.0, "sides"))
    else:
        fingers, pads = ("left_driver", "right_driver"), ("left_pad", "right_pad")
        # a driver's gains act on its angle: the finger gains at the bar's radius
        k, c = params["finger_stiffness"] * r * r, params["finger_damping"] * r * r
        couplings.append(Coupling("right_driver", "left_driver", 1.0, "sides"))
    return HandModel(
        kind=kin["type"], links=tuple(links),
        hand_drive=Drive(tuple(f"v_{n}" for n in VIRTUAL), params["hand_stiffness"], params["hand_damping"], None),
        finger_drive=Drive(fingers, k, c, finger_force_limit(gripper, width)),
        couplings=tuple(couplings), pads=pads, cranks=tuple(cranks), start=start_positions(gripper, width),
        overlapping=gripper.links is not None,
        # a prismatic finger moves within its stroke, half the maximum width; a 2F-85 pad
        # translates (it keeps its orientation) along an arc of radius r, so by at most its chord
        travel=0.5 * gripper.max_width if kin["type"] == "prismatic" else 2.0 * bar_radius(gripper))
