"""The evaluation protocol, which knows no physics engine: phases, schedule, success criteria,
labels, and the hand and contact model's physical parameters. Each engine (``engines/``) builds
the scene and steps it; what it sees is judged here.

Protocol (paper Section 3.3, Algorithm 1 step 3), for one grasp in a fresh scene:

1. Place the object so that the grasp's approach axis is aligned with the world z axis, pointing
   down (anti-parallel): the hand comes from above, as a robot picking an object up, and gravity
   pulls the object out of the hand. (With the approach pointing up, gravity would push a slipping
   object onto the palm and labels would say little.) The start TCP is the world origin.
2. The hand comes in open (to the grasp width plus ``open_clearance`` per side, the opening
   ``collide`` checked) along its approach from behind the part, and starts where it first meets
   the part (as the engine simulates it) or a support plane, ``approach.stop_gap`` before the
   contact: a real hand moving in along its approach stops where it meets things
   (``stages.trial_starts``, :mod:`graspfactory.grasps.approach`; each trial's stop distance is
   stored). Where it stopped with nothing of the part between its pads, it cannot grasp: an
   ``initial_collision``, not simulated. A support plane is a table the object stood on
   (real-robot sets give one, the pipeline's CAD objects none): a hand that would start below it
   (:func:`below_support`) starts where its approach meets the plane instead (or, in its
   ``"collision"`` mode, it is an ``initial_collision``); the plane is not a body of the
   simulation (the protocol's gravity and lift follow the approach, not the table's normal). If
   the object still overlaps the hand beyond ``penetration_tolerance`` after the first step:
   ``initial_collision``, however deep the overlap (a start inside the part is a collision, not an
   instability), checked before the instability bounds below.
3. Close: the finger drive targets ramp past the closed limit over ``close_time``, force-limited to
   the gripper's ``closing_force``; gravity is off for the object meanwhile. Closing ends when the
   grip is set: both pads touch and every finger drive has been at its force limit for
   ``grip_hold`` (checked at the contact checks). From then on the ramp changes nothing (a drive
   at its limit pushes with the limit wherever its target is), so the target jumps to its end
   and the protocol goes on; a grip that never sets closes for the whole ``close_time``. Both pads
   not in contact at the end of closing (for ``contact_grace`` or longer, or never during
   closing): ``no_contact``.
4. Gravity on, ``settle_time``, then the gripper's perturbation phases (config ``protocols``):
   smooth moves of the hand (lift, lower, rotations about world axes) and shakes.
5. Success criterion per gripper: ``contact_throughout`` (Franka Panda: both fingers keep contact
   with the object from closing to the end; a gap shorter than ``contact_grace`` is solver flicker
   and does not count) or ``between_at_end`` (Robotiq 2F-85:
   the object is still held between the pads at the end). Either way, an object that moved more
   than ``max_slip`` relative to the palm since closing is ``slipped``, not a success: it slid
   through the fingers while touching them. The slip is measured at the grasp point, the object
   point that was at the TCP when the hand closed: a part that only turns about the grasp (a long
   part pivoting between the pads) has not slid through the fingers, though its far end moves.
   A failure records the phase and time.
   ``lost`` is dated from the start of the contact gap that ended the grasp (the last time both
   fingers touched), for either criterion, not from when the criterion noticed it.
6. ``between_at_end`` need not run to the end to know a grasp is lost: once the object touches no
   hand link and flies free, its centre follows PhysX's own integration of gravity exactly, and the
   hand's pivot follows the protocol's schedule. If that path keeps the object farther from the
   hand than both can reach (object radius + hand radius + a margin) for every remaining step, no
   contact can return and the object cannot end between the pads, so the grasp is ``lost`` then,
   with the same label it would get at the end. The motion integrals and the slip then stop there.

A simulation that goes unstable after a clean start (non-finite state, object speed above
``max_speed``, penetration deeper than ``max_penetration``) is labelled ``unstable``, never
success.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..grippers import Gripper

#: the hand's virtual joints, in chain order: prismatic x, y, z, then revolute yaw, roll, pitch
#: about the world axes through the start TCP (every engine builds them so)
VIRTUAL = ("x", "y", "z", "yaw", "roll", "pitch")
AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1), "yaw": (0, 0, 1), "roll": (1, 0, 0), "pitch": (0, 1, 0)}

VIRTUAL_INDEX = {n: i for i, n in enumerate(VIRTUAL)}


#: kg/m^3 of the materials ``evaluate.material`` names (sources in the config schema)
MATERIAL_DENSITY = {"steel": 7850.0, "aluminium": 2700.0, "abs": 1050.0, "pla": 1260.0}


def density_of(params: dict) -> float:
    """kg/m^3: ``evaluate.density`` where set, else the density of ``evaluate.material``."""
    if params.get("density") is not None:
        return float(params["density"])
    return MATERIAL_DENSITY[params.get("material", "steel")]


def object_mass(params: dict, volume: float) -> float:
    """kg: the uniform ``evaluate.mass`` where set, else density x the repaired volume."""
    return float(params["mass"]) if params["mass"] is not None else density_of(params) * float(volume)


def part_density(hulls: list[np.ndarray], mass: float, volume: float) -> float:
    """kg/m^3 at which the convex parts together weigh ``mass``: the density each part's shape is
    given (PhysX needs one to add the body; MuJoCo's geoms carry one). It no longer decides the
    body's mass properties, which every engine sets from the part (:class:`ObjectModel`): the parts
    overlap and bulge a little past the surface (their volumes add up to 1.00-1.20 times the
    repaired volume on the default objects, 1.32 on ACRONYM's Mug). ``volume`` is the fallback where
    the parts enclose none (a flat part, which the engines then reject with their own error)."""
    from scipy.spatial import ConvexHull, QhullError

    total = 0.0
    for h in hulls:
        try:
            total += float(ConvexHull(np.asarray(h, dtype=np.float64)).volume)
        except (QhullError, ValueError):
            pass
    return float(mass) / (total if total > 0 else float(volume))


def inertia_per_kg(mesh) -> np.ndarray:
    """The inertia tensor (3, 3) of a closed mesh as a uniform solid, about its centre of mass in
    its own frame, per kg of its mass (m^2): trimesh's moment of inertia at density 1, whose mass
    is the volume."""
    return np.asarray(mesh.moment_inertia, dtype=np.float64) / float(mesh.volume)


def principal_inertia(inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An inertia tensor's principal moments (3,), ascending, and axes: a right-handed rotation
    (3, 3) whose columns are the axes, so that ``inertia = R diag(moments) R^T`` (what PhysX
    takes). PhysX's outcomes depend on which of the frames of one tensor it is handed, on cases
    at the edge of a label (docs/decisions.md, the body's mass properties): this ascending order
    is kept because the other frame tried turned a known-answer case, not for being more right."""
    moments, axes = np.linalg.eigh(0.5 * (np.asarray(inertia, dtype=np.float64) + np.asarray(inertia).T))
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


@dataclass
class ObjectModel:
    """What physics needs of an object: convex parts (object frame) for contacts, and the mass
    properties of the part itself: its mass, volume, centre of mass and inertia (the repaired
    mesh's, never the parts', which overlap: every engine sets them on the body as they are here)."""

    hulls: list[np.ndarray]
    mass: float
    volume: float
    com: np.ndarray
    vertices: np.ndarray | None = None  # for recordings
    faces: np.ndarray | None = None
    #: the part's inertia about ``com`` per kg (m^2, object frame; :func:`inertia_per_kg` of the
    #: repaired mesh). Left out: the solid union of the hulls' (an object given as convex parts
    #: alone, as the tests' boxes are; the union, not the sum, so overlaps count once), filled in
    #: once here, so that a trial's copy (``robust.apply``, ``dataclasses.replace``) keeps it
    inertia_per_kg: np.ndarray | None = None
    #: what the engines that can collide a moving body's exact surface simulate: ``"parts"`` (the
    #: convex parts) or ``"surface"`` (the repaired mesh, ``vertices`` and ``faces``: the parts'
    #: union is out of the bound, ``decompose.out_of_bound: surface``, or within it on more parts
    #: than ``decompose.surface_above_parts``)
    representation: str = "parts"
    #: whether the parts' union is within the surface bound (the decompose record's
    #: ``surface_within_bound``; None where unknown: an object given as parts alone)
    parts_within_bound: bool | None = None
    #: (vertices, faces) of the surface simulated for ``representation`` ``"surface"`` where it is
    #: not ``vertices`` and ``faces`` themselves (a decimated copy within the bound of a dense mesh,
    #: ``decompose.simulated_surface``, or a copy PhysX's SDF can take, ``decompose.sdf_copy``)
    surface_mesh: tuple | None = None

    def simulated_mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertices, faces) an engine simulates as the exact surface."""
        return self.surface_mesh if self.surface_mesh is not None else (self.vertices, self.faces)

    def __post_init__(self):
        if self.representation not in ("parts", "surface"):
            raise ValueError(f"ObjectModel.representation: {self.representation!r} (have: parts, surface)")
        if self.representation == "surface" and (self.vertices is None or self.faces is None):
            raise ValueError("ObjectModel: representation 'surface' needs the mesh's vertices and faces")
        if self.inertia_per_kg is None:
            from .decompose import hull_union

            self.inertia_per_kg = inertia_per_kg(hull_union(self.hulls))

    @cached_property
    def density(self) -> float:
        """kg/m^3 of the convex parts (:func:`part_density`), computed once per object."""
        return part_density(self.hulls, self.mass, self.volume)

    def simulated_as(self, exact_surface: bool) -> str:
        """What an engine simulates: the exact surface where the object has it and the engine can
        collide it (``exact_surface``), else the parts."""
        return "surface" if self.representation == "surface" and exact_surface else "parts"

    def flagged(self, exact_surface: bool) -> bool:
        """Whether an engine's labels of this object are flagged: it simulates parts whose union is
        out of the surface bound."""
        return self.parts_within_bound is False and self.simulated_as(exact_surface) == "parts"

    @property
    def inertia(self) -> np.ndarray:
        """kg m^2 (3, 3): the part's inertia tensor about ``com`` at ``mass``, object frame."""
        return float(self.mass) * np.asarray(self.inertia_per_kg, dtype=np.float64)


@dataclass
class Outcome:
    success: bool
    failure: str
    failure_phase: int = -1
    failure_time: float = float("nan")
    closed_width: float = float("nan")
    slip_translation: float = float("nan")
    slip_rotation: float = float("nan")
    motion_closing_linear: float = 0.0
    motion_closing_angular: float = 0.0
    motion_perturb_linear: float = 0.0
    motion_perturb_angular: float = 0.0
    contact_duration: float = 0.0
    mean_contact_force: float = 0.0
    trajectory: dict = field(default_factory=dict)


def not_simulated_collision() -> Outcome:
    """The outcome of a trial that starts in a collision found before any step (a hand below
    the table): ``initial_collision`` at phase 0, time 0, as an engine labels one at its first
    step."""
    return Outcome(success=False, failure="initial_collision", failure_phase=0, failure_time=0.0)


#: the motion integrals of an :class:`Outcome` (m and rad: the object's speed and spin integrated
#: over closing, and over the perturbation phases)
MOTION = ("motion_closing_linear", "motion_closing_angular", "motion_perturb_linear", "motion_perturb_angular")


def phase_names(protocol: list[dict]) -> list[str]:
    return ["close", "settle"] + [p["name"] for p in protocol]


def _smooth(s: float) -> float:
    return 0.5 - 0.5 * np.cos(np.pi * min(max(s, 0.0), 1.0))


def hand_schedule(protocol: list[dict], dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Virtual joint targets per step for the perturbation phases, and the phase index per step
    (read-only arrays, computed once per protocol and time step)."""
    return _schedule(json.dumps(protocol, sort_keys=True), float(dt))


@functools.lru_cache(maxsize=16)
def _schedule(protocol_json: str, dt: float) -> tuple[np.ndarray, np.ndarray]:
    protocol = json.loads(protocol_json)
    targets, phase = [], []
    current = np.zeros(len(VIRTUAL))
    for k, p in enumerate(protocol):
        n = max(1, int(round(p["duration"] / dt)))
        start = current.copy()
        goal = start.copy()
        for name, v in p.get("move", {}).items():
            goal[VIRTUAL_INDEX[name]] += v
        shake = p.get("shake")
        for i in range(n):
            s = (i + 1) / n
            t = start + (goal - start) * _smooth(s)
            if shake:
                t = t.copy()
                t[VIRTUAL_INDEX[shake["axis"]]] += shake["amplitude"] * np.sin(2 * np.pi * shake["frequency"] * (i + 1) * dt)
            targets.append(t)
            phase.append(k + 2)
        current = goal
    targets, phase = np.array(targets).reshape(-1, len(VIRTUAL)), np.array(phase, dtype=np.int64)
    targets.flags.writeable = phase.flags.writeable = False
    return targets, phase


def world_from_gripper_start(gripper: Gripper, width: float) -> np.ndarray:
    """Approach axis down (world -z), TCP at the world origin."""
    T = np.diag([1.0, -1.0, -1.0, 1.0])  # rotation by pi about x: z -> -z
    T[:3, 3] = -T[:3, :3] @ np.array([0.0, 0.0, float(gripper.tcp_z(width))])
    return T




def per_gripper(params: dict, key: str, gripper_name: str):
    """A per-gripper setting (a mapping gripper -> value, or one value for all); grippers it does
    not name take ``default_<key>``."""
    v = params[key]
    return v.get(gripper_name, params[f"default_{key}"]) if isinstance(v, dict) else v


# --- the hand model (every engine builds this hand) ------------------------------------------


def below_support(gripper: Gripper, poses: np.ndarray, opened: np.ndarray, planes: np.ndarray) -> np.ndarray:
    """m: how far below a support plane (a table the object stood on) each hand starts: the
    deepest corner of the hand's collision boxes at the opening it starts at (``opened``, the
    pads at that opening's depth, as the engines build it), 0 where the whole hand is above.

    ``poses``: (n, 4, 4) object_from_gripper; ``planes``: (n, 4) [nx, ny, nz, d] in the object
    frame, the unit normal pointing away from the table, a point x above it where n.x >= d."""
    poses, planes = np.asarray(poses, dtype=np.float64), np.asarray(planes, dtype=np.float64)
    opened = np.asarray(opened, dtype=np.float64)
    out = np.zeros(len(poses))
    if not len(poses):
        return out
    centres, sizes, axes = gripper.collision_box_arrays(opened)
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    # (n, p, 8, 3) corners in the gripper frame; a part absent at this opening has size 0
    local = centres[:, :, None, :] + np.einsum("npij,npkj->npki", axes, corners[None, None] * sizes[:, :, None, :])
    present = (sizes > 0).all(axis=2)
    world = np.einsum("nij,npkj->npki", poses[:, :3, :3], local) + poses[:, None, None, :3, 3]
    height = np.einsum("npki,ni->npk", world, planes[:, :3]) - planes[:, None, None, 3]
    lowest = np.where(present[:, :, None], height, np.inf).min(axis=(1, 2))
    return np.maximum(0.0, -lowest)


def open_width(gripper: Gripper, width: float, params: dict) -> float:
    """m: the opening the hand starts at (the grasp width plus ``open_clearance`` per side)."""
    return min(float(width) + 2 * params["open_clearance"], gripper.max_width)


def closed_target(gripper: Gripper) -> float:
    """The finger drives' target at the end of the ramp, past the closed limit: 10 mm (prismatic,
    per finger) or 0.2 rad (four-bar driver), beyond where a drive reaches its force limit, so a
    finger stopped by a part pushes with the limit."""
    return -0.01 if gripper.spec["kinematics"]["type"] == "prismatic" else gripper.spec["kinematics"]["q_max"] + 0.2


def bar_radius(gripper: Gripper) -> float:
    """m: a four-bar's bar length (the pad's arc radius about the knuckle)."""
    k = gripper.spec["kinematics"]
    return float(0.5 * np.hypot(k["gap_cos"], k["gap_sin"]))


def _bar_lever(gripper: Gripper, width: float) -> float:
    """m: the four-bar's lever r sin(q + phi) at a width (the width changes by -2 r sin(q + phi) dq)."""
    k = gripper.spec["kinematics"]
    r, phi = 0.5 * np.hypot(k["gap_cos"], k["gap_sin"]), np.arctan2(k["gap_sin"], k["gap_cos"])
    return float(r * np.sin(gripper.driver_angle(width) + phi))


def driver_torque_limit(gripper: Gripper, open_width: float) -> float:
    """N m: a four-bar driver's force limit, the grip force at the bar's lever at the opening the
    hand is built at."""
    return float(gripper.spec["closing_force"]) * _bar_lever(gripper, open_width)


def finger_force_limit(gripper: Gripper, open_width: float) -> float:
    """Each finger drive's force limit: the grip force (N, prismatic) or the four-bar driver's
    torque limit (N m) at the opening the hand starts at."""
    if gripper.spec["kinematics"]["type"] == "prismatic":
        return float(gripper.spec["closing_force"])
    return driver_torque_limit(gripper, open_width)


def squeeze_force(gripper: Gripper, width: float, open_width: float) -> float:
    """The force (N) each pad presses with, quasi-statically, on a part ``width`` wide, for a hand
    built open to ``open_width``.

    A prismatic finger's drive pushes with ``closing_force``. A four-bar driver is limited to the
    torque ``closing_force * r sin(q_open + phi)``, its lever at the opening the hand is built
    at; by virtual work a pad at driver angle q then pushes along the closing axis with
    torque / (r sin(q + phi)), since the width changes by -2 r sin(q + phi) dq."""
    if gripper.spec["kinematics"]["type"] == "prismatic":
        return float(gripper.spec["closing_force"])
    return driver_torque_limit(gripper, open_width) / _bar_lever(gripper, width)


def finger_link_origin(gripper: Gripper, sign: float, width: float) -> np.ndarray:
    """Gripper frame: where a finger link's origin (its pad's inner face centre) is at an opening."""
    k = gripper.spec["kinematics"]
    return np.array([sign * 0.5 * float(width), 0.0, float(gripper.tcp_z(width)) if k["type"] != "prismatic" else k["tcp_z"]])


def finger_travel(gripper: Gripper) -> float:
    """m: how far a finger point can move from where it starts: a prismatic finger within its
    stroke (half the maximum width); a four-bar pad keeps its orientation on an arc of radius r,
    so by at most its chord, 2 r."""
    return 0.5 * gripper.max_width if gripper.spec["kinematics"]["type"] == "prismatic" else 2.0 * bar_radius(gripper)


def hand_reach(gripper: Gripper) -> float:
    """m: no hand point is ever farther than this from the pivot (the start TCP), over any start
    opening: palm box corners; the pad's boxes at the widest opening plus the travel; and a
    turning link's joint distance plus its boxes' farthest corner from the joint."""
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
    reach = 0.0
    for w in (gripper.min_width, gripper.max_width):
        pivot = np.array([0.0, 0.0, float(gripper.tcp_z(w))])
        for b in gripper.spec["palm"]:
            pts = np.asarray(b["center"]) + corners * np.asarray(b["size"]) / 2
            reach = max(reach, float(np.linalg.norm(pts - pivot, axis=1).max()))
        for sign in (-1.0, 1.0):
            for c, h in gripper.pad_link_boxes(sign):
                pts = finger_link_origin(gripper, sign, gripper.max_width) + c + corners * h
                reach = max(reach, float(np.linalg.norm(pts - pivot, axis=1).max()) + finger_travel(gripper))
            for _, joint, boxes in gripper.linkage(sign):
                for c, h, R in boxes:
                    far = float(np.linalg.norm(c + (corners * h) @ R.T, axis=1).max())
                    reach = max(reach, float(np.linalg.norm(joint - pivot)) + far)
    return reach


def opening_of(gripper: Gripper, q: np.ndarray) -> np.ndarray:
    """m: the distance between the pads' inner faces from the driven finger joints' positions
    (n, 2): prismatic, the two fingers' travels summed; four-bar, the width at the drivers' mean."""
    q = np.asarray(q, dtype=np.float64)
    if gripper.spec["kinematics"]["type"] == "prismatic":
        return q[:, 0] + q[:, 1]
    return np.asarray(gripper.width_at(0.5 * (q[:, 0] + q[:, 1])), dtype=np.float64)


# --- success criteria, shared by every engine -----------------------------------------------


def slip_of(palm_from_object_closed: np.ndarray, grasp_point: np.ndarray, world_from_palm: np.ndarray,
            world_from_object: np.ndarray) -> tuple[float, float]:
    """(m, rad): how far the grasp point (palm frame, homogeneous, at closing) has moved relative
    to the palm, and how far the object has turned relative to it, since closing."""
    now = np.linalg.inv(world_from_palm) @ world_from_object
    rel = np.linalg.inv(palm_from_object_closed) @ now
    # where the object point that was at the grasp point is now, in the palm frame
    moved = now @ (np.linalg.inv(palm_from_object_closed) @ grasp_point)
    return (float(np.linalg.norm(moved[:3] - grasp_point[:3])),
            float(np.arccos(np.clip((np.trace(rel[:3, :3]) - 1) / 2, -1.0, 1.0))))


def between_pads(gripper: Gripper, world_from_palm: np.ndarray, com_world: np.ndarray, opening: float) -> bool:
    """The object's centre of mass lies in the box between the two pads."""
    c = (np.linalg.inv(world_from_palm) @ np.append(com_world, 1.0))[:3]
    w = opening
    pad = gripper.spec["pad"]
    z = float(gripper.tcp_z(w))
    return bool(abs(c[0]) <= 0.5 * w + 1e-3 and abs(c[1]) <= 0.5 * pad["width"] + 0.01
                and abs(c[2] - z) <= 0.5 * pad["length"] + 0.02)


# m, beyond the object's and the hand's radii, that a free object must keep from the hand's pivot
# for every remaining step before a between_at_end grasp is called lost early: it covers the
# hand's drive lag behind its targets (the drives have no target velocity, so the hand trails by
# about damping / stiffness x speed: 5.7 mm measured at the default gains and the protocol's peak
# speeds)
FREE_MARGIN = 0.02


def free_flight_clear(com: np.ndarray, v: np.ndarray, pivot_ahead: np.ndarray, dt: float, g_z: float,
                      reach: float) -> bool:
    """Whether a free object (no contact now: its centre of mass at ``com`` moving at ``v``) stays
    farther than ``reach`` from the hand's pivot at every remaining step. Both engines integrate a
    free body by semi-implicit Euler (v += g dt, then x += v dt; no linear damping), so after k
    steps it is at x0 + k dt v0 + k (k + 1) / 2 dt^2 g."""
    k = np.arange(1, len(pivot_ahead) + 1, dtype=np.float64)[:, None]
    path = np.asarray(com, dtype=np.float64) + k * dt * np.asarray(v, dtype=np.float64)
    path[:, 2:] += 0.5 * k * (k + 1) * dt * dt * g_z
    return bool(np.min(np.linalg.norm(path - pivot_ahead, axis=1)) > reach)


# --- the protocol for a batch of worlds -------------------------------------------------------


@dataclass
class Check:
    """What a batched engine sees at a contact check, for the worlds it was asked about (arrays
    over those worlds): which fingers touch the object, the fingers' total normal force on it (N),
    the deepest separation of any hand contact with it (m, negative = penetration, 0 with none),
    whether it touches the hand at all, the driven finger joints' positions and velocities
    (n, 2), the palm's and the object's world poses (n, 4, 4), and its centre of mass (world) and
    that point's velocity (n, 3)."""

    touching: np.ndarray
    force: np.ndarray
    deepest: np.ndarray
    any_contact: np.ndarray
    finger_q: np.ndarray
    finger_qd: np.ndarray
    world_from_palm: np.ndarray
    world_from_object: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray


class BatchRun:
    """The protocol (module docstring, points 2-6) for n worlds stepped together by an engine.

    The engine runs the batch in chunks of ``check_every`` steps (:meth:`chunk` gives each chunk's
    drive targets and whether the object's gravity is on), reports every step's object speed and
    spin and whether its state stayed finite (:meth:`motion`), and at the last step of each chunk
    the contacts (:meth:`check`). Worlds whose label is known drop out (:attr:`running`). Every
    engine checks at every chunk's end, and nowhere else: closing ends at the first check at or
    after the ramp's end, and the run ends at the first check at or after the schedule's end (at
    most ``check_every - 1`` steps later, the hand holding its last targets)."""

    def __init__(self, gripper: Gripper, params: dict, protocol: dict, dt: float, every: int,
                 start_q: np.ndarray, gains: tuple[float, float], force_limit: np.ndarray, obj_radius: float):
        n = len(start_q)
        self.gripper, self.params, self.dt, self.every = gripper, params, float(dt), int(every)
        self.criterion = protocol["success"]
        self.moves, self.move_phase = hand_schedule(protocol["phases"], dt)
        self.n_ramp = max(1, int(round(params["close_time"] / dt)))
        self.n_settle = max(1, int(round(params["settle_time"] / dt)))
        self.hold = params.get("grip_hold")
        self.grace = float(params["contact_grace"])
        self.start_q = np.asarray(start_q, dtype=np.float64)  # (n, 2) the drives' start targets
        self.closed = closed_target(gripper)
        self.kp, self.kv = gains
        self.limit = np.asarray(force_limit, dtype=np.float64)  # (n,)
        self.reach = obj_radius + hand_reach(gripper) + 2 * float(params.get("contact_offset", 0.0)) + FREE_MARGIN
        self.step = 0  # the next step to run
        self.running = np.ones(n, dtype=bool)
        self.closing = np.ones(n, dtype=bool)
        self.n_close = np.full(n, self.n_ramp, dtype=np.int64)
        self.set_since = np.full(n, -1, dtype=np.int64)
        self.ever_both = np.zeros(n, dtype=bool)
        self.closing_gap = np.full(n, -1, dtype=np.int64)
        self.in_contact_since = np.zeros(n, dtype=np.int64)
        self.apart_since = np.full(n, -1, dtype=np.int64)
        self.force_sum = np.zeros(n)
        self.force_count = np.zeros(n, dtype=np.int64)
        self.closed_pose = np.tile(np.eye(4), (n, 1, 1))
        self.grasp_point = np.zeros((n, 4))
        self.out = [Outcome(success=False, failure="none") for _ in range(n)]
        #: (n, 4): the motion integrals, in MOTION's order (written to the outcomes at the end)
        self.motion_sums = np.zeros((n, len(MOTION)))

    @property
    def n_total(self) -> np.ndarray:
        return self.n_close + self.n_settle + len(self.moves)

    def _phases(self, ids: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """:meth:`phase_at` for the worlds ``ids`` at ``steps``, (n, len(steps))."""
        close = self.n_close[ids][:, None]
        i = steps[None, :] - close - self.n_settle
        moving = self.move_phase[np.clip(i, 0, len(self.moves) - 1)]
        return np.where(steps[None, :] < close, 0, np.where(i < 0, 1, moving))

    def phase_at(self, w: int, step: int) -> int:
        if step < self.n_close[w]:
            return 0
        if step < self.n_close[w] + self.n_settle:
            return 1
        return int(self.move_phase[min(step - self.n_close[w] - self.n_settle, len(self.moves) - 1)])

    def chunk(self, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For the worlds ``ids`` and the next ``every`` steps: the finger drives' targets
        (n, every, 2), the virtual joints' targets (n, every, 6), and the object's gravity (n,)."""
        steps = self.step + np.arange(self.every)
        closing = self.closing[ids]
        ramp = np.minimum((steps + 1) / self.n_ramp, 1.0)
        sq = self.start_q[ids]
        fingers = np.where(closing[:, None, None], sq[:, None, :] + (self.closed - sq[:, None, :]) * ramp[None, :, None],
                           self.closed)
        i = steps[None, :] - (self.n_close[ids] + self.n_settle)[:, None]  # move index per world and step
        hand = np.where((i >= 0)[..., None], self.moves[np.clip(i, 0, len(self.moves) - 1)], 0.0)
        hand = np.where(closing[:, None, None], 0.0, hand)
        return fingers, hand, ~closing

    def _fail(self, w: int, kind: str, phase: int, step: int) -> None:
        o = self.out[w]
        o.failure, o.failure_phase, o.failure_time = kind, int(phase), step * self.dt
        self.running[w] = False

    def initial(self, ids: np.ndarray, deepest: np.ndarray) -> None:
        """The contacts at the start: an overlap beyond ``penetration_tolerance`` is an initial
        collision, whatever its depth."""
        for w, d in zip(ids, deepest):
            if d < -self.params["penetration_tolerance"]:
                self._fail(int(w), "initial_collision", 0, 0)

    def motion(self, ids: np.ndarray, speed: np.ndarray, spin: np.ndarray, finite: np.ndarray) -> None:
        """Every step of the chunk just run (n, every): instability bounds and motion integrals
        (each world's up to its first step out of bounds, that step excluded)."""
        steps = self.step + np.arange(self.every)
        phases = self._phases(ids, steps)
        bad = ~finite | ~(speed <= self.params["max_speed"])
        ends = np.where(bad.any(axis=1), np.argmax(bad, axis=1), self.every)
        live = self.running[ids]
        valid = (np.arange(self.every)[None, :] < ends[:, None]) & live[:, None]
        closing, perturb = valid & (phases == 0), valid & (phases >= 2)
        # rows of nothing but zeros where a world is not counted: its bad steps' NaNs never enter
        sums = np.stack([np.where(closing, speed, 0.0).sum(axis=1), np.where(closing, spin, 0.0).sum(axis=1),
                         np.where(perturb, speed, 0.0).sum(axis=1), np.where(perturb, spin, 0.0).sum(axis=1)], axis=1)
        self.motion_sums[ids[live]] += sums[live] * self.dt
        for r in np.flatnonzero(live & (ends < self.every)):
            w, s = int(ids[r]), int(steps[ends[r]])
            self._fail(w, "unstable", self.phase_at(w, s), s)

    def _grip_set(self, w_rows: np.ndarray, q: np.ndarray, qd: np.ndarray, target: np.ndarray) -> np.ndarray:
        sign = np.sign(self.closed - self.start_q[w_rows])
        return np.all(sign * (self.kp * (target - q) - self.kv * qd) >= self.limit[w_rows, None], axis=1)

    def check(self, ids: np.ndarray, c: Check) -> None:
        """The contact check at the chunk's last step, then the next chunk."""
        s = self.step + self.every - 1
        dt = self.dt
        ramp = min((s + 1) / self.n_ramp, 1.0)
        target = np.where(self.closing[ids, None], self.start_q[ids] + (self.closed - self.start_q[ids]) * ramp, self.closed)
        grip = self._grip_set(ids, c.finger_q, c.finger_qd, target)
        opening = opening_of(self.gripper, c.finger_q)
        g_z = -float(self.params["gravity"])
        for r, w in enumerate(ids):
            w = int(w)
            if not self.running[w]:
                continue
            o = self.out[w]
            if c.deepest[r] < -self.params["max_penetration"]:
                self._fail(w, "unstable", self.phase_at(w, s), s)
                continue
            both = bool(np.all(c.touching[r]))
            if self.closing[w]:
                if both:
                    self.ever_both[w], self.closing_gap[w] = True, -1
                elif self.closing_gap[w] < 0:
                    self.closing_gap[w] = s
                if self.hold is not None:
                    if both and grip[r]:
                        self.set_since[w] = s if self.set_since[w] < 0 else self.set_since[w]
                    else:
                        self.set_since[w] = -1
                if s >= self.n_ramp - 1 or (self.hold is not None and self.set_since[w] >= 0
                                            and (s - self.set_since[w]) * dt >= self.hold):
                    self.closing[w] = False
                    self.n_close[w] = s + 1
                    o.closed_width = float(opening[r])
                    if not self.ever_both[w] or (not both and (s - self.closing_gap[w]) * dt >= self.grace):
                        self._fail(w, "no_contact", 0, s)
                        continue
                    self.in_contact_since[w] = s
                    self.apart_since[w] = self.closing_gap[w]
                    self.closed_pose[w] = np.linalg.inv(c.world_from_palm[r]) @ c.world_from_object[r]
                    self.grasp_point[w] = [0.0, 0.0, float(self.gripper.tcp_z(o.closed_width)), 1.0]
                continue
            last = s >= self.n_total[w] - 1
            if both:
                self.force_sum[w] += c.force[r]
                self.force_count[w] += 1
                self.apart_since[w] = -1
                o.contact_duration = (s - self.in_contact_since[w] + 1) * dt
            else:
                if self.apart_since[w] < 0:
                    self.apart_since[w] = s
                a = int(self.apart_since[w])
                lost = self.criterion == "contact_throughout" and (s - a) * dt >= self.grace
                if not lost and self.criterion == "between_at_end" and not c.any_contact[r] and not last:
                    ahead = s + 1 + np.arange(int(self.n_total[w]) - s - 1)
                    pivot = self._pivot(w, ahead)
                    lost = free_flight_clear(c.com[r], c.com_velocity[r], pivot, dt, g_z, self.reach)
                if lost:
                    self._end(w, r, c)
                    self._fail(w, "lost", self.phase_at(w, a), a)
                    continue
            if last:
                self._end(w, r, c)
                self.running[w] = False
                if self.criterion == "between_at_end" and self.apart_since[w] >= 0 and \
                        not between_pads(self.gripper, c.world_from_palm[r], c.com[r], float(opening[r])):
                    a = int(self.apart_since[w])
                    o.failure, o.failure_phase, o.failure_time = "lost", self.phase_at(w, a), a * dt
                    continue
                o.success = True
                if o.slip_translation > self.params["max_slip"]:
                    o.success = False
                    o.failure, o.failure_phase, o.failure_time = "slipped", self.phase_at(w, s), float(self.n_total[w]) * dt
        self.step += self.every

    def _pivot(self, w: int, steps: np.ndarray) -> np.ndarray:
        """The hand's pivot (virtual x, y, z targets) at the given steps of world w."""
        i = steps - (self.n_close[w] + self.n_settle)
        return np.where((i >= 0)[:, None], self.moves[np.clip(i, 0, len(self.moves) - 1), :3], 0.0)

    def _end(self, w: int, r: int, c: Check) -> None:
        o = self.out[w]
        o.slip_translation, o.slip_rotation = slip_of(self.closed_pose[w], self.grasp_point[w], c.world_from_palm[r],
                                                      c.world_from_object[r])
        if self.force_count[w]:
            o.mean_contact_force = float(self.force_sum[w] / self.force_count[w])

    def outcomes(self) -> list[Outcome]:
        assert not self.running.any(), "the batch has worlds still running"
        for o, sums in zip(self.out, self.motion_sums):
            for name, v in zip(MOTION, sums):
                setattr(o, name, float(v))
        return self.out
