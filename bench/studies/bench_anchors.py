"""What a pad resists in twist and in sliding, in each engine, on a flat face, an edge, a corner and
a cylinder, against the analytic capacities: the pad as one box or tiled (``evaluate.pad_tiles``).

    python bench/studies/bench_anchors.py [--grippers franka_panda robotiq_2f85] [--tiles 1x1 3x3]
        [--cases face edge corner cylinder] [--loads 10 70] [--name anchors] [--smoke]

Why: a flat box pad resists twist at its corners in both engines. PhysX keeps at most two friction
anchors per patch, the contact points farthest apart (on a flat pad two diagonal corners);
MuJoCo's box collision returns up to four points, the corners again. A real pad's friction acts
over its contact area. Tiling the pad (the hand description's :func:`~graspfactory.physics.hand.
tiled`) puts the anchors at the tiles' corners instead, which spread over the pad as a uniform
pressure would.

Each case is one pad of the gripper, built as the hand builds it (its box, tiled), fixed in the
world with its inner face at x = 0 and its normal along x (the pad link's frame), and a part
pressed onto it by a force ``--loads`` N along +x, gravity off. The part is a dynamic body of
1 kg; it may move only along the normal and turn about it (twist), or move along the normal and
slide along the pad's width (slide): locked axes in SAPIEN (PhysX's rigid-body lock flags), joints
in MuJoCo. Parts: a 10 cm cube's face (the contact is the pad's rectangle), the cube turned
45 degrees about the pad's length axis (an edge along the pad's length), the cube with a body
diagonal on the normal (a corner at the pad's centre), and a cylinder of radius 20 mm (a 96-sided
hull, axis along the pad's length). A torque about the normal (or a force along the width) ramps
from 0 to twice the corner capacity (twice mu N) over ``--ramp`` s; the breakaway is the value when
the part first turns faster than 1 rad/s (slides faster than 20 mm/s) over 25 ms (:data:`TWIST_SPEED`,
:data:`SPEED_WINDOW`): a few
per cent above the true one, by the ramp's increase while the part starts to move. Beside it, the
value when the part had turned 1 degree (moved 1 mm), ``*_at_1deg`` (``*_at_1mm``): where a contact
creeps before it slides (MuJoCo's soft friction), the two differ.

Beside each twist, its **lever** (breakaway / (mu N), m) and the analytic ones:

- the **uniform-pressure** lever of the contact: on the face, the pad rectangle's (half sides A
  and B, d = sqrt(A^2 + B^2): [2ABd + A^3 ln((B + d)/A) + B^3 ln((A + d)/B)] / (6AB)); on the
  edge and the cylinder, a line along the pad's length (a quarter of the length); on a corner, 0;
- the **corner** lever, the rectangle's half diagonal (all the load at the pad's four corners).

And, in MuJoCo, the **spread** of the contact points' normal forces on the last step before the
twist broke away: the largest over the mean (1 where every point carries an even share). A solver
chooses how the load is shared among points that press the same way (the part cannot tilt on the
pad: nothing ties a point's share to its own compression), and a twist that nears the even
share's capacity finds the load moved outward, to the points that resist it most. (Not for
SAPIEN: PhysX reports a patch's normal impulse on its points as its Gauss-Seidel passes left them,
on a flat pad all on one point, which says nothing about the pressure.)

**Tiles on springs** (a tiling written ``3x3s``): each tile is a body of its own on a prismatic
joint along the normal with a spring (PhysX: an articulation drive, implicit; MuJoCo: the joint's
stiffness, which MuJoCo integrates explicitly, so each tile's joint gets armature enough for its
period to span ``--period-steps`` steps; SAPIEN's joints have :data:`SAPIEN_TILE_ARMATURE`),
damped critically for MuJoCo's armature (the same damping in SAPIEN, whose lighter joints are
then overdamped: the bench's figures are statics), no further out than the pad's face: a
Winkler foundation whose spring is the elastomer under the tile, k = E A / h, ``--modulus`` E
(default 3.6 MPa: Shore A 60 by Gent's relation, E = 0.0981 (56 + 7.66 S) / (0.137505 (254 - 2.54 S))
MPa, A. N. Gent, Trans. Inst. Rubber Ind. 34, 1958; the pads' hardness is an estimate, Shore A
40-80 giving 1.7 to 9.4 MPa) and ``--layer`` h (default 2 mm, an estimate: neither pad's elastomer
thickness is published). Each tile's load then follows its compression, not the solver's choice.

**Soft pads** (``soft``): the pad as one box whose contact carries the normal force only, its
friction one soft-finger contact at the centre of its patch (``physics.pads``: the elastomer as an
elastic foundation over the pad's face, under the normal force the engine's contact carried on
the last step, the part's surface found by rays from the face): linear friction mu N, twist friction
mu N r_t, r_t the patch's lever (``patch_lever_mm``; ``over_patch``, the breakaway's lever over
it). In SAPIEN a D6 drive from a shapeless link fixed to the pad to the part, at the patch's
centre (:class:`_SoftSapien`); in MuJoCo spatial tendons from the pad to the part through the
patch's centre whose dry friction is mu N along the face and mu N r_t about its normal
(:class:`_SoftMujoco`), both the engines' own. ``lever_over_slide_mm``: the twist's breakaway over the
slide's, both read off a ramp, so that the ramp's overshoot (larger at 10 N) cancels.

``--smoke`` (seconds, what the tests run): the Panda, tiles 1x1, 2x2 and 2x2s, the face and the
edge, one load. Prints a table and writes bench/results/NAME.json.
"""

from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import parse, table, write_json  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
GRIPPERS = REPO / "data" / "grippers"
#: kg: the part's mass; kg m^2: its moment about the normal (twist) and, where it may not turn, the
#: one given to its other axes in MuJoCo (its joints lock them; SAPIEN locks them exactly)
MASS, I_TWIST = 1.0, 1e-4
#: what counts as moved (the figures ``*_at_1deg``): a twist of this many degrees, or a slide of
#: this many metres
TWIST_DEG, SLIDE_M = 1.0, 1e-3
#: what counts as sliding (the breakaway): turning faster than this (rad/s), or sliding faster
#: (m/s), over :data:`SPEED_WINDOW` s. Under the ramp a part that sticks moves only as its contacts
#: give: measured in MuJoCo on spring tiles (the softest contact here, a twist stiffness of about
#: 7 N m/rad), the 70 N ramp's 0.45 N m/s turns it at about 0.06 rad/s. Once it slides, the ramp's
#: excess accelerates the 1 kg part (1e-4 kg m^2 about the normal) past these speeds: a twist at
#: 70 N within about 25 ms (4 % of the ramp's value later), a slide within 35 ms at 70 N and 90 ms
#: at 10 N (up to 9 %). A criterion on the turned angle cannot tell creep from sliding where an
#: engine's contact creeps (MuJoCo's soft friction had turned spring tiles 1 degree at 0.68 of the
#: torque they slid at): chosen after seeing that, see docs/decisions.md
TWIST_SPEED, SLIDE_SPEED = 1.0, 0.02
#: s: the speed is the mean over this long, so that a contact's one-step jolt (a corner settling
#: onto a tile) is not taken for sliding
SPEED_WINDOW = 0.025
#: m: the part cube's half size and the cylinder's radius
CUBE, RADIUS = 0.05, 0.02
CASES = ("face", "edge", "corner", "cylinder")
#: kg: a tile on a spring (its elastomer's share is less than a gram: heavier, for PhysX's mass ratios)
TILE_MASS = 0.01
#: kg: the armature of a spring tile's joint in SAPIEN. Numerical, measured (2F-85 3 x 3 and Panda
#: 4 x 4, face and edge, 70 N): from 0.03 to 0.3 the twist levers and slides agree within 0.12 of
#: uniform; without it PhysX's 10 g tiles let an edge slide at 0.73 mu N, at 1.0 the Panda's face
#: lever doubles, at MuJoCo's (2 to 10, below) friction never gives
SAPIEN_TILE_ARMATURE = 0.1
#: m: how far a tile on a spring may be pushed into the pad
TRAVEL = 0.002
#: MuJoCo's collision bits of a pad's boxes: they touch the part, never each other
TILE_PAIR = 'contype="2" conaffinity="1"'
#: what --smoke changes (explicit options still win)
SMOKE = {"grippers": ["franka_panda"], "tiles": ["1x1", "2x2", "2x2s", "soft"], "cases": ["face", "edge"],
         "loads": [10.0]}


def part_hull(case: str) -> np.ndarray:
    """The part's convex hull (vertices, m), in the pad's frame, touching x = 0 from x < 0: the
    contact normal is x, the pad's width y and its length z."""
    cube = np.array([[x, y, z] for x in (-CUBE, CUBE) for y in (-CUBE, CUBE) for z in (-CUBE, CUBE)])
    if case == "face":
        v = cube
    elif case == "edge":  # turned 45 degrees about z (the pad's length): an edge along z
        c = s = np.sqrt(0.5)
        v = cube @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T
    elif case == "corner":  # the body diagonal (1, 1, 1) on the x axis
        from scipy.spatial.transform import Rotation

        R, _ = Rotation.align_vectors([[1.0, 0, 0]], [[1.0, 1, 1]])
        v = cube @ R.as_matrix().T
    elif case == "cylinder":  # axis along z
        a = np.linspace(0.0, 2 * np.pi, 97)[:-1]
        v = np.array([[RADIUS * np.cos(t), RADIUS * np.sin(t), z] for t in a for z in (-CUBE, CUBE)])
    else:
        raise ValueError(f"bench_anchors: case {case!r}: one of {', '.join(CASES)}")
    return v - [v[:, 0].max(), 0.0, 0.0]


def pad_boxes(gripper, tiles: tuple[int, int]) -> list:
    """The right pad's box, as the hand builds it (tiled), in the pad link's frame: inner face at
    x = 0, the pad at x > 0."""
    from graspfactory.physics.hand import Box, tiled

    c, h = gripper.pad_link_boxes(1.0)[0]
    return list(tiled(Box(c, h), tiles))


def uniform_lever(gripper, case: str) -> float:
    """m: the mean distance from its centre of the contact under uniform pressure."""
    from graspfactory.physics.pads import uniform_rectangle_lever

    pad = gripper.spec["pad"]
    A, B = pad["width"] / 2, pad["length"] / 2
    if case == "face":
        return uniform_rectangle_lever(A, B)
    return {"edge": B / 2, "cylinder": B / 2, "corner": 0.0}[case]


class _Watch:
    """Under the ramp, the load at which the part first turned (slid) faster than
    :data:`TWIST_SPEED` (:data:`SLIDE_SPEED`): ``speed``, the breakaway; and at which it had first
    moved :data:`TWIST_DEG` (:data:`SLIDE_M`) from where the ramp began: ``angle``."""

    def __init__(self, test: str, q0: float, dt: float):
        self.test, self.q0, self.dt = test, q0, dt
        self.window = max(1, int(round(SPEED_WINDOW / dt)))  # steps
        self.past = collections.deque([q0], maxlen=self.window + 1)
        self.speed = self.angle = None

    def step(self, load: float, q: float) -> bool:
        """The part's coordinate after a step at ``load``; True once both are found."""
        fast, far = (TWIST_SPEED, np.radians(TWIST_DEG)) if self.test == "twist" else (SLIDE_SPEED, SLIDE_M)
        self.past.append(q)
        moved = abs(q - self.past[0])  # over the window (or since the ramp began, before a window's time)
        if self.speed is None and moved > fast * self.window * self.dt:
            self.speed = float(load)
        if self.angle is None and abs(q - self.q0) > far:
            self.angle = float(load)
        return self.speed is not None and self.angle is not None

    def result(self, contacts: int, spread, levers=None) -> dict:
        """``levers``: the soft pad's patch levers (m) while the ramp ran, for its mean."""
        lever = float(np.mean(levers[-self.window:])) if levers else None
        return {"breakaway": self.speed, "breakaway_moved": self.angle, "contacts": contacts, "spread": spread,
                "patch_lever": lever}


def _sapien(gripper, boxes, case, test, load, mu, ramp, params, springs=None, soft=False) -> dict:
    import sapien
    import sapien.physx as px

    from graspfactory.physics.engines.sapien import HAND_GROUP, new_scene, pcm_for

    scene = new_scene({**params, "gravity": 0.0}, pcm_for(params, gripper.name))
    # soft: the pad's contact carries the normal force only; its friction is the drive's (_SoftSapien)
    mat = px.PhysxMaterial(0.0, 0.0, 0.0) if soft else px.PhysxMaterial(mu, mu, 0.0)
    # the pad: a fixed articulation's root link, as the hand's links are articulation links
    builder = scene.create_articulation_builder()
    root = builder.create_link_builder(None)
    root.set_mass_and_inertia(0.01, sapien.Pose(), np.full(3, 1e-5))
    for i, b in enumerate(boxes):
        if springs is None:
            root.add_box_collision(sapien.Pose(b.center), b.half, material=mat)
            continue
        # a tile on its own spring along the normal (x, into the pad), no further out than the face
        lk = builder.create_link_builder(root)
        lk.set_joint_name(f"tile{i}")
        lk.set_joint_properties("prismatic", [[0.0, TRAVEL]], sapien.Pose(b.center), sapien.Pose())
        lk.set_mass_and_inertia(springs["mass"], sapien.Pose(), np.full(3, 1e-6))
        lk.add_box_collision(sapien.Pose(), b.half, material=mat)
    if soft:  # the friction drive's anchor: a link without shapes, fixed to the pad (a PhysX joint
        # disables collision between the bodies it joins, so it cannot join the pad's own link)
        anchor = builder.create_link_builder(root)
        anchor.set_joint_name("friction_anchor")
        anchor.set_joint_properties("fixed", [], sapien.Pose(), sapien.Pose())
        anchor.set_mass_and_inertia(0.01, sapien.Pose(), np.full(3, 1e-5))
    ents = builder.build_entities(fix_root_link=True)
    for e in ents:  # the tiles overlap at the seams: they never touch each other (the hand's rule)
        for sh in e.components[0].get_collision_shapes():
            g = list(sh.get_collision_groups())
            sh.set_collision_groups([g[0], g[1], g[2] | HAND_GROUP, g[3]])
    for e in ents:
        scene.add_entity(e)
    if springs is not None:
        art = ents[0].components[0].articulation
        for j in art.active_joints:
            j.set_drive_properties(springs["k"], springs["c"], 1e6, "force")
            j.set_drive_target(0.0)
            j.set_armature(np.array([SAPIEN_TILE_ARMATURE], dtype=np.float32))
        for lk in art.links:
            lk.set_disable_gravity(True)
    body = px.PhysxRigidDynamicComponent()
    body.attach(px.PhysxCollisionShapeConvexMesh(part_hull(case).astype(np.float32), np.ones(3, dtype=np.float32), mat))
    body.set_mass(MASS)
    body.set_inertia(np.array([I_TWIST, 1.0, 1.0], dtype=np.float32))
    body.set_cmass_local_pose(sapien.Pose())
    # free: x, and the twist about x (twist) or y (slide)
    body.set_locked_motion_axes([False, test == "twist", True, test == "slide", True, True])
    body.set_solver_position_iterations(int(params["position_iterations_used"]))
    body.set_solver_velocity_iterations(int(params["velocity_iterations"]))
    ent = sapien.Entity()
    ent.add_component(body)
    ent.set_pose(sapien.Pose([-0.0002, 0.0, 0.0]))
    scene.add_entity(ent)
    friction = (_SoftSapien(gripper, case, body, ents[-1].components[0], ents[0].components[0].get_collision_shapes()[0],
                            mu, scene, float(params["dt"])) if soft else None)

    def q() -> float:
        p = ent.pose
        return float(p.p[1]) if test == "slide" else 2.0 * float(np.arctan2(p.q[1], p.q[0]))

    dt = float(params["dt"])
    press = np.array([load, 0.0, 0.0], dtype=np.float32)
    for _ in range(int(0.25 / dt)):
        body.add_force_torque(press, np.zeros(3, dtype=np.float32))
        if friction is not None:
            friction.update()
        scene.step()
    watch, top = _Watch(test, q(), dt), 2.0 * mu * load * (_corner(gripper) if test == "twist" else 1.0)
    contacts = sum(len(c.points) for c in scene.get_contacts())
    for k in range(int(ramp / dt)):
        v = top * (k + 1) * dt / ramp
        f = press + np.array([0.0, v if test == "slide" else 0.0, 0.0], dtype=np.float32)
        body.add_force_torque(f, np.array([v if test == "twist" else 0.0, 0.0, 0.0], dtype=np.float32))
        if friction is not None:
            friction.update()
        scene.step()
        if watch.step(v, q()):
            break
    return watch.result(contacts, None, friction.levers if friction is not None else None)


def _mujoco(gripper, boxes, case, test, load, mu, ramp, params, springs=None, soft=False) -> dict:
    import mujoco

    from graspfactory.physics.engines.mujoco import settings

    mj = settings(params)
    f = lambda v: " ".join(repr(float(x)) for x in np.ravel(v))  # noqa: E731
    if soft:  # the pad's box and the part frictionless: the friction is the engine's tendons' (added below)
        pad = "".join(f'<geom name="pad" type="box" pos="{f(b.center)}" size="{f(b.half)}" {TILE_PAIR} condim="1" '
                      f'friction="0 0 0"/>' for b in boxes)
    elif springs is None:
        pad = "".join(f'<geom type="box" pos="{f(b.center)}" size="{f(b.half)}" {TILE_PAIR}/>' for b in boxes)
    else:  # each tile a body on its own spring along the normal, no further out than the face
        pad = "".join(f'<body pos="{f(b.center)}"><joint type="slide" axis="1 0 0" limited="true" range="0 {TRAVEL!r}" '
                      f'stiffness="{springs["k"]!r}" damping="{springs["c"]!r}" armature="{springs["armature"]!r}"/>'
                      f'<inertial pos="0 0 0" mass="{springs["mass"]!r}" diaginertia="1e-6 1e-6 1e-6"/>'
                      f'<geom type="box" size="{f(b.half)}" {TILE_PAIR}/></body>' for b in boxes)
    second = '<joint type="hinge" axis="1 0 0"/>' if test == "twist" else '<joint type="slide" axis="0 1 0"/>'
    xml = f"""<mujoco><option timestep="{float(mj['dt'])!r}" gravity="0 0 0" integrator="implicitfast"
      cone="{mj['cone']}" impratio="{float(mj['impratio'])!r}" solver="{mj['solver']}"
      iterations="{int(mj['iterations'])}" ls_iterations="{int(mj['ls_iterations'])}">
      <flag multiccd="{'enable' if mj['multiccd'] else 'disable'}"/></option>
      <default><geom condim="3" friction="{mu!r} 0 0" solref="{f([mj['solref_timeconst'], 1.0])}" solimp="{f(mj['solimp'])}"/></default>
      <asset><mesh name="part" vertex="{f(part_hull(case))}"/></asset>
      <worldbody>{pad}
      <body name="part" pos="-0.0002 0 0"><joint type="slide" axis="1 0 0"/>{second}
      <inertial pos="0 0 0" mass="{MASS}" diaginertia="{I_TWIST} 1 1"/><geom type="mesh" mesh="part" contype="1" conaffinity="2" {'condim="1" friction="0 0 0"' if soft else ''}/></body>
      </worldbody></mujoco>"""
    if soft:
        from graspfactory.physics.engines.mujoco import add_soft_friction

        spec = mujoco.MjSpec.from_string(xml)
        add_soft_friction(spec, spec.worldbody, spec.body("part"), "pad", [float(mj["solref_timeconst"]), 1.0])
        xml = spec.to_xml()
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    dt = float(mj["dt"])
    part = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "part")
    qi = int(m.jnt_qposadr[m.body_jntadr[part] + 1])  # the part's second joint (twist or slide)
    d.xfrc_applied[part, 0] = load
    friction = _SoftMujoco(gripper, case, m, d, mu) if soft else None
    mujoco.mj_forward(m, d)  # the poses the soft pad's first update reads
    for _ in range(int(0.25 / dt)):
        if friction is not None:
            friction.update()
        mujoco.mj_step(m, d)
    watch, top = _Watch(test, float(d.qpos[qi]), dt), 2.0 * mu * load * (_corner(gripper) if test == "twist" else 1.0)
    contacts = int(d.ncon)
    spread, c6 = None, np.zeros(6)
    for k in range(int(ramp / dt)):
        v = top * (k + 1) * dt / ramp
        d.xfrc_applied[part, 1 if test == "slide" else 3] = v
        if friction is not None:
            friction.update()
        mujoco.mj_step(m, d)
        if watch.step(v, float(d.qpos[qi])):
            break
        if watch.speed is None:  # the spread on the last step before it broke away
            normals = []
            for i in range(d.ncon):
                mujoco.mj_contactForce(m, d, i, c6)
                normals.append(float(c6[0]))
            spread = _spread(normals)
    return watch.result(contacts, spread, friction.levers if friction is not None else None)


class _Soft:
    """A soft pad (pads ``soft``): each step, the pad's patch on the part
    (``physics.pads.SoftPad``, an elastic foundation under the normal force the engine's contact
    carried on the last step), and its lever, which the engine's friction then takes; ``levers``,
    the patch's levers while the pad carried a force."""

    def __init__(self, gripper, case: str, mu: float):
        from graspfactory.physics.pads import hand_pads

        self.mu = float(mu)
        # the right pad (its normal into the pad along +x), fixed in the world at the origin
        self.pad = hand_pads(gripper, hulls=[part_hull(case)])[1]
        self.levers: list[float] = []


class _SoftSapien(_Soft):
    """In PhysX: the pad's shape frictionless (it carries the normal force), its friction the
    SAPIEN engine's :class:`~graspfactory.physics.engines.sapien.SoftFriction` (a D6 drive from a
    shapeless link fixed to the pad to the part, at the patch's centre)."""

    def __init__(self, gripper, case, body, anchor, pad_shape, mu, scene, dt):
        import sapien

        from graspfactory.physics.engines.sapien import SoftFriction

        super().__init__(gripper, case, mu)
        self.scene = scene
        self.friction = SoftFriction(body, [self.pad], [pad_shape], [anchor], [sapien.Pose()], mu, dt)

    def update(self) -> None:
        self.friction.update(self.scene)
        if self.friction.limits[0]:
            self.levers.append(self.friction.levers[0])


class _SoftMujoco(_Soft):
    """In MuJoCo: the pad's box and the part frictionless, the friction the MuJoCo engine's
    (``engines.mujoco.add_soft_friction``: spatial tendons from the pad to the part through the
    patch's centre, their dry friction mu N along the face and a couple of mu N r_t about its
    normal, set by :class:`~graspfactory.physics.engines.mujoco.SoftFriction` before each step, N
    the box's contacts' normal force on the last one)."""

    def __init__(self, gripper, case, m, d, mu):
        import mujoco

        from graspfactory.physics.engines.mujoco import SoftFriction

        super().__init__(gripper, case, mu)
        self.m, self.d = m, d
        self.geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "pad")
        self.part = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "part")
        self.friction = SoftFriction(m, [self.pad], ["pad"])
        self.c6 = np.zeros(6)

    def update(self) -> None:
        import mujoco

        force = 0.0
        for i in range(self.d.ncon):
            if self.geom in (self.d.contact.geom1[i], self.d.contact.geom2[i]):
                mujoco.mj_contactForce(self.m, self.d, i, self.c6)
                force += float(self.c6[0])
        T = np.eye(4)  # the part's mesh frame in the world, which is the pad's frame
        T[:3, :3], T[:3, 3] = self.d.xmat[self.part].reshape(3, 3), self.d.xpos[self.part]
        self.friction.set(self.m.site_pos, self.m.tendon_frictionloss, T, T, [np.eye(4)], [force], self.mu)
        if force > 0:
            self.levers.append(self.friction.levers[0])


def _spread(normals: list[float]) -> float | None:
    """The largest contact point's normal force over the mean (1: an even share; with n points, n
    at most): how far the solver has moved the load among the points."""
    n = np.asarray(normals, dtype=np.float64)
    return float(n.max() / n.mean()) if n.size and n.mean() > 0 else None


def _corner(gripper) -> float:
    pad = gripper.spec["pad"]
    return 0.5 * float(np.hypot(pad["width"], pad["length"]))


def _springs(gripper, tiles, args, params) -> dict:
    """Each tile's spring along the normal: a layer of modulus ``--modulus`` and thickness
    ``--layer`` under the tile's share of the pad (k = E A / h, a Winkler foundation), damped
    critically for MuJoCo's armature (SAPIEN uses the same damping); MuJoCo integrates a joint's stiffness explicitly, so each tile's joint gets the
    armature that keeps its period ``--period-steps`` time steps long."""
    pad = gripper.spec["pad"]
    area = pad["width"] * pad["length"] / (tiles[0] * tiles[1])
    k = args.modulus * area / args.layer
    mass = TILE_MASS
    dt = float(params["dt"])
    armature = max(0.0, k * (args.period_steps * dt / (2 * np.pi)) ** 2 - mass)
    return {"k": float(k), "mass": mass, "armature": float(armature), "c": float(2.0 * np.sqrt(k * (mass + armature)))}


def _tiles(text: str) -> tuple[int, int]:
    a, b = text.lower().split("x")
    return int(a), int(b)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grippers", nargs="+", default=["franka_panda", "robotiq_2f85"])
    ap.add_argument("--tiles", nargs="+", default=["1x1", "2x2", "3x3", "4x4", "3x3s", "4x4s"],
                    help="pad tilings, across the width x along the length; a trailing s: each tile on a spring")
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    ap.add_argument("--loads", nargs="+", type=float, default=[10.0, 70.0], help="N pressing the part on the pad")
    ap.add_argument("--mu", type=float, default=0.5)
    ap.add_argument("--ramp", type=float, default=2.0, help="s over which the torque or force ramps")
    ap.add_argument("--modulus", type=float, default=3.6e6, help="Pa: the pads' elastomer (tiles on springs)")
    ap.add_argument("--layer", type=float, default=0.002, help="m: the elastomer's thickness (tiles on springs)")
    ap.add_argument("--period-steps", type=float, default=12.0,
                    help="MuJoCo: a spring tile's period in time steps (sets its armature)")
    ap.add_argument("--engines", nargs="+", default=["sapien", "mujoco"], choices=["sapien", "mujoco"])
    ap.add_argument("--name", default="anchors")
    if "--smoke" in (sys.argv[1:] if argv is None else argv):
        ap.set_defaults(**SMOKE)
    args = parse(ap, argv, __file__)

    from graspfactory.config import load_config
    from graspfactory.grippers import load_gripper
    from graspfactory.physics.engines.sapien import position_iterations

    params = load_config()["evaluate"]
    rows = []
    for gname in args.grippers:
        g = load_gripper(GRIPPERS / gname)
        p = {**params, "position_iterations_used": position_iterations(params, gname)}
        for name in args.tiles:
            soft = name == "soft"
            tiles = (1, 1) if soft else _tiles(name.rstrip("s"))
            boxes = pad_boxes(g, tiles)
            springs = _springs(g, tiles, args, p) if name.endswith("s") and not soft else None
            for engine in args.engines:
                fn = _sapien if engine == "sapien" else _mujoco
                for case in args.cases:
                    for load in args.loads:
                        tw = fn(g, boxes, case, "twist", load, args.mu, args.ramp, p, springs, soft)
                        sl = fn(g, boxes, case, "slide", load, args.mu, args.ramp, p, springs, soft)
                        mun = args.mu * load
                        lever = tw["breakaway"] / mun if tw["breakaway"] is not None else None
                        moved = tw["breakaway_moved"] / mun if tw["breakaway_moved"] is not None else None
                        uni = uniform_lever(g, case)
                        rows.append({"gripper": gname, "engine": engine, "tiles": name,
                                     "case": case, "load_N": int(load) if float(load).is_integer() else load,
                                     "twist_breakaway_Nm": tw["breakaway"],
                                     "lever_mm": None if lever is None else 1e3 * lever,
                                     "uniform_mm": 1e3 * uni, "corner_mm": 1e3 * _corner(g),
                                     "over_uniform": lever / uni if lever is not None and uni > 0 else None,
                                     "over_uniform_at_1deg": moved / uni if moved is not None and uni > 0 else None,
                                     "slide_breakaway_N": sl["breakaway"],
                                     "slide_over_muN": None if sl["breakaway"] is None else sl["breakaway"] / mun,
                                     "slide_over_muN_at_1mm": None if sl["breakaway_moved"] is None
                                     else sl["breakaway_moved"] / mun,
                                     "contacts": tw["contacts"], "twist_spread": tw["spread"],
                                     # the twist over the slide, both read off the same ramp: the
                                     # lever in the units of the friction the engine gave
                                     "lever_over_slide_mm": None if tw["breakaway"] is None or not sl["breakaway"]
                                     else 1e3 * tw["breakaway"] / sl["breakaway"],
                                     "patch_lever_mm": None if tw["patch_lever"] is None else 1e3 * tw["patch_lever"],
                                     "over_patch": lever / tw["patch_lever"] if lever is not None and tw["patch_lever"]
                                     else None})
                        r = rows[-1]
                        print(f"{gname} {engine} {r['tiles']} {case} {load:g} N: lever {r['lever_mm']} mm, "
                              f"slide {r['slide_over_muN']}", flush=True)
    print(table(rows, ["gripper", "engine", "tiles", "case", "load_N", "lever_mm", "uniform_mm", "over_uniform",
                       "over_uniform_at_1deg", "slide_over_muN", "slide_over_muN_at_1mm", "contacts", "twist_spread",
                       "lever_over_slide_mm", "patch_lever_mm", "over_patch"]))
    print("json:", write_json(args.name, {"mu": args.mu, "mass_kg": MASS, "ramp_s": args.ramp, "twist_deg": TWIST_DEG,
                                          "slide_m": SLIDE_M, "twist_speed_rad_s": TWIST_SPEED,
                                          "slide_speed_m_s": SLIDE_SPEED, "speed_window_s": SPEED_WINDOW,
                                          "rows": rows}, args))


if __name__ == "__main__":
    main()
