"""The MuJoCo engine (MuJoCo's C library on the CPU): one model per object and gripper, every trial
of every grasp one world of one batch (``mujoco.batch.Batch``, stepped on threads in C; its results
are bit-identical at any thread count and do not depend on the batch around a world).

The model (:func:`model_spec`, built with MuJoCo's model-editing API, ``mujoco.MjSpec``) is the
hand and the object the SAPIEN engine builds, in MuJoCo's terms:

- The hand: the description every engine builds (``physics/hand.py``): a body per link, a slide
  or hinge joint per moving joint (the virtual ones unlimited, with ``evaluate.mujoco``'s
  ``hand_armature``), position actuators on the virtual joints and on the finger drives (their
  force range the drive's limit), a joint equality per coupling. The hand's geoms collide with
  the object only, never with each other. Gravity is compensated on every hand body
  (``gravcomp``), as SAPIEN disables it there.
- The object: a free body of mesh geoms, one per convex part (its contacts), its mass, centre of
  mass and inertia the part's, set explicitly (``protocol.ObjectModel``; the parts overlap);
  its gravity is compensated while the hand closes and switched on when closing ends. Its free
  joint is aligned with its inertial frame (``freejoint align``: the body frame at the centre of
  mass, along the principal axes), as PhysX integrates a body about its centre of mass and as
  MuJoCo recommends (XML reference, freejoint/align). A free joint at the mesh's own origin
  would be stepped there: MuJoCo's first-order integrators (Euler and implicit alike) advance
  that origin's position and velocity linearly over a step, which for an origin at a distance r
  from the centre of mass of a body spinning at w misplaces and accelerates the centre of mass
  by terms of order r (w dt)^2 per step (measured: ACRONYM's Table, its mesh origin 3.0 m from
  its centre of mass, spinning freely at 10 rad/s, moved its centre of mass 24 mm in 0.1 s, to
  0.23 m/s, where it must stay put; RK4 7 um; aligned, 0). The object's pose (the mesh frame the
  grasps are in) is read at the site ``object_frame``, which stays at the mesh frame's origin.
- Per world (model fields expanded per simulation): the palm's offset (the TCP of the 2F-85
  moves with the opening), the object's mass and inertia, every geom's friction and the finger
  actuators' force range, from the trial; the object's start pose is the world's state.
- Contacts: hand geoms collide with the object only (contype/conaffinity). Friction: the Coulomb
  coefficient on both geoms (``evaluate.friction``); with a torsional patch of radius a
  (``patch_radius``) the contacts get ``condim`` 4 and MuJoCo's torsional coefficient (2/3) mu a,
  the torsional capacity of a uniformly pressed disc of radius a (Johnson, Contact Mechanics,
  1985, sec. 7.3); with none, ``condim`` 3 and only the spread of the contact points resists
  torque, as in PhysX. Rolling friction (condim 6) has no counterpart in the SAPIEN engine and is
  left out. Multiple contacts per convex pair (``multiccd``, on by default in MuJoCo 4) give a
  flat pad several points.
- Soft pads (``evaluate.pad_model`` soft, ``physics/pads.py``): each pad's box and the object's
  geoms are frictionless (their contacts carry the normal force and hold the part's tilt); each
  pad's friction is three spatial tendons from the pad to the part through the centre of the pad's
  patch, whose dry friction is mu N along the face and mu N r_t about its normal
  (:func:`add_soft_friction`), set before every step (a batch with soft pads steps one step at a
  time, :class:`_SoftBatch`).

Its numerical settings are ``evaluate.mujoco`` (time step, solver iterations, cone, impratio,
check stride); what it reports at each check is MuJoCo's contact sensors' (:func:`model_spec`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ...grippers import Gripper
from ..hand import HandModel, hand_model, link_boxes, pad_model, start_positions
from ..pads import friction, hand_pads
from ..protocol import (BatchRun, Check, ObjectModel, Outcome, finger_force_limit, open_width,
                        world_from_gripper_start)
from ..robust import NOMINAL, apply
from . import EngineModelError

#: this engine simulates the convex parts of every object: MuJoCo 4.1 collides a moving mesh as its
#: convex hull, and its native mesh SDF geoms cost about 50 times a convex mesh's step (measured: 2 ms
#: against 0.04 ms, a torus on a box), so an object whose parts are out of the surface bound is
#: simulated on its parts and its labels are flagged (``stages.representation_record``)
EXACT_SURFACE = False

#: evaluate.mujoco's settings where the params hold none (sources in the config schema, which
#: gives the same defaults)
DEFAULTS = {"dt": 1 / 240, "iterations": 50, "ls_iterations": 20, "cone": "elliptic", "impratio": 10.0,
            "solver": "Newton", "check_every": 8, "solref_timeconst": 0.01, "solimp": [0.97, 0.995, 0.001],
            "hand_armature": 2.0, "multiccd": True}


#: the last batch's figures, for benches: worlds, steps simulated (world-steps), seconds spent
#: compiling the model and stepping
last_run: dict = {}


def settings(params: dict) -> dict:
    return {**DEFAULTS, **(params.get("mujoco") or {})}


def _quat(R: np.ndarray) -> np.ndarray:
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return np.array([w, x, y, z])


def _contact(geom, params: dict, frictionless: bool = False) -> None:
    """A geom's contact: ``frictionless`` (soft pads: a pad's box and the part's geoms, whose
    contacts then carry the normal force only; MuJoCo takes the larger condim and friction of a
    pair's two geoms, so every other hand geom still meets the part with mu) condim 1."""
    if frictionless:
        geom.condim, geom.friction = 1, [0.0, 0.0, 0.0]
        return
    mu = float(params["friction"])
    a = float(params.get("patch_radius", 0.0)) or float(params.get("min_patch_radius", 0.0))
    if a > 0:
        geom.condim, geom.friction = 4, [mu, 2.0 / 3.0 * mu * a, 0.0]
    else:
        geom.condim, geom.friction = 3, [mu, 0.0, 0.0]


#: m: where padding parts (``model_spec``'s ``dummy_parts``) sit, along the object frame's x
DUMMY_DISTANCE = 100.0
#: MuJoCo's contact sensor reductions (``reduce``: the sensor's intprm[1])
_MINDIST, _NETFORCE = 1, 3


def _contact_sensor(spec, name: str, objtype, objname: str, data: tuple, reduce: int) -> None:
    import mujoco

    bits = sum(1 << int(getattr(mujoco.mjtConDataField, f"mjCONDATA_{d.upper()}")) for d in data)
    spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=objtype, objname=objname,
                    reftype=mujoco.mjtObj.mjOBJ_BODY, refname="object", intprm=[bits, reduce, 1])


#: m: a soft pad's tendons' arms (:func:`add_soft_friction`). Numerical: each tendon pulls along
#: the line through the patch's centre, so its length does not change its force or its moment;
#: the twist's tendon turns the part with two such pulls this far either side of the centre
SOFT_ARM = 0.01
#: a soft pad's tendons: the slides along the face's y and z, the twist about its normal x
SOFT_TENDONS = ("y", "z", "twist")
#: the tendons' friction impedance (MuJoCo's solimp): the hardest MuJoCo takes. A softer one lets a
#: held part creep under a load below the limit, which a pad's dry friction does not (measured,
#: bench_anchors pads soft: at the contacts' 0.97 a part had slid 1 mm at 0.6 mu N)
SOFT_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
#: each tendon's sites, in its path's order (``pad...`` on the pad's body, ``part...`` on the part's)
_SOFT_SITES = {"y": ("pad", "part"), "z": ("pad", "part"), "twist": ("pad1", "part1", "part2", "pad2")}


def add_soft_friction(spec, pad_body, part_body, name: str, solref=None, solimp=SOFT_SOLIMP) -> None:
    """A soft pad's friction (``evaluate.pad_model`` soft) on a ``mujoco.MjSpec``: three spatial
    tendons from sites on the pad's body to sites on the part's (``{name}_y``, ``{name}_z``,
    ``{name}_twist``), whose dry friction (``frictionloss``) :class:`SoftFriction` sets before every
    step to mu N, mu N and mu N r_t / (2 :data:`SOFT_ARM`), with the sites moved to the patch's
    centre: the slides' each a straight pull along the face through it, the twist's two opposite
    pulls :data:`SOFT_ARM` either side of it (a couple about the normal, no net force). A tendon's
    friction is a constraint of MuJoCo's solver, as a contact's is (``solref``: its time constant,
    the contacts' in the engine; ``solimp``, :data:`SOFT_SOLIMP`). The pad's box must then be
    frictionless."""
    for t in SOFT_TENDONS:
        for n in _SOFT_SITES[t]:
            # away from the body's frame: MuJoCo places a site compiled at its body's frame there
            # (site_sameframe), whatever site_pos says later
            (pad_body if n.startswith("pad") else part_body).add_site(name=f"{name}_{t}_{n}", pos=[SOFT_ARM] * 3)
        tendon = spec.add_tendon(name=f"{name}_{t}")
        for n in _SOFT_SITES[t]:
            tendon.wrap_site(f"{name}_{t}_{n}")
        tendon.frictionloss = 0.0
        if solref is not None:
            tendon.solref_friction = list(solref)
        if solimp is not None:
            tendon.solimp_friction = list(solimp)


def _rigid_inverse(T: np.ndarray) -> np.ndarray:
    """A rigid transform's inverse (its rotation transposed), per step without a general inverse."""
    inv = np.eye(4)
    inv[:3, :3] = T[:3, :3].T
    inv[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return inv


class SoftFriction:
    """Soft pads in MuJoCo: each pad's friction (``physics.pads.friction``: mu N along the face,
    mu N r_t about its normal, at the patch's centre) as its tendons' dry friction
    (:func:`add_soft_friction`), for one model or one world of a batch: :meth:`set` before each
    step, from the poses and the pads' box forces of the last one."""

    def __init__(self, m, pads: list, names: list[str]):
        import mujoco

        sid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n)  # noqa: E731
        tid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, n)  # noqa: E731
        self.pads = pads
        self.tendons = [[tid(f"{n}_{t}") for t in SOFT_TENDONS] for n in names]
        sites = [(t, n) for t in SOFT_TENDONS for n in _SOFT_SITES[t]]
        self.sites = [[sid(f"{pad}_{t}_{n}") for t, n in sites] for pad in names]
        self.on_part = np.array([n.startswith("part") for _, n in sites])
        L = SOFT_ARM
        y, z = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
        #: each site's place in the pad's frame, from the patch's centre
        self.offsets = np.array([-L * y, 0 * y, -L * z, 0 * z, L * z - L * y, L * z, -L * z, -L * z + L * y])
        self.levers = [0.0] * len(pads)

    def set(self, site_pos: np.ndarray, frictionloss: np.ndarray, body: np.ndarray, mesh: np.ndarray,
            pad_frames: list, forces: list, mu: float) -> None:
        """Write one world's friction into its ``site_pos`` (nsite, 3) and ``frictionloss``
        (ntendon): ``body`` the object body's pose in the world (4 x 4: the part's sites are in
        it), ``mesh`` its mesh frame's (the pads' geometry is in it), ``pad_frames`` each pad
        body's, ``forces`` each pad box's normal force (N), ``mu`` the world's friction."""
        inv_mesh, inv_body = _rigid_inverse(mesh), _rigid_inverse(body)
        for k, (pad, T, f) in enumerate(zip(self.pads, pad_frames, forces)):
            if f <= 0 and frictionloss[self.tendons[k][0]] == 0:
                continue  # still no contact: nothing to move
            fr = friction(pad, inv_mesh @ T, float(f), mu)
            self.levers[k] = fr.lever
            local = self.offsets + np.array([0.0, *fr.center])  # in the pad's frame
            B = inv_body @ T
            site_pos[self.sites[k]] = np.where(self.on_part[:, None], local @ B[:3, :3].T + B[:3, 3], local)
            frictionloss[self.tendons[k]] = (fr.slide, fr.slide, fr.twist / (2 * SOFT_ARM))


def model_spec(obj: ObjectModel, gripper: Gripper, params: dict, sensors: bool = True, dummy_parts: int = 0):
    """The hand (:func:`~..hand.hand_model`, built open to ``max_width``: each world sets its palm's
    offset, its start and its finger drives' force range) and the object (at the origin; each world
    sets its pose), as a ``mujoco.MjSpec``, with the contact and frame sensors this engine reads
    (``sensors``; MJX reads its contacts itself).

    ``dummy_parts``: that many more parts on the object (named on from its own, ``part{k}``...),
    each a 1 cm cube :data:`DUMMY_DISTANCE` from the object's origin, massless (the body's mass,
    centre of mass and inertia are set from the part, explicitly) and colliding as the parts do, so
    that it is in the same geom pairs but never touches the hand. The MJX engine pads objects
    with them to a shape class's number of parts (so that one compile serves many objects).

    Soft pads (``evaluate.pad_model`` soft): each pad's box (``{pad}_box``) and the object's geoms
    frictionless, each pad's friction :func:`add_soft_friction`'s (named
    after the pad), and a contact sensor per pad's box (``{side}_box``: the normal force its
    friction takes)."""
    import mujoco

    mj = settings(params)
    hand = hand_model(gripper, gripper.max_width, params)
    soft = pad_model(params, gripper) == "soft"
    spec = mujoco.MjSpec()
    spec.modelname = "graspfactory"
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_AUTO
    opt = spec.option
    opt.timestep = float(mj["dt"])
    opt.gravity = [0.0, 0.0, -float(params["gravity"])]
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{str(mj['cone']).upper()}")
    opt.impratio = float(mj["impratio"])
    opt.solver = getattr(mujoco.mjtSolver, f"mjSOL_{str(mj['solver']).upper()}")
    opt.iterations, opt.ls_iterations = int(mj["iterations"]), int(mj["ls_iterations"])
    if not mj["multiccd"]:  # on by default in MuJoCo 4
        opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_MULTICCD
    # every geom's and equality's contact softness
    solref = [float(mj["solref_timeconst"]), 1.0]
    for default in (spec.default.geom, spec.default.equality):
        default.solref = solref
        solimp = np.array(default.solimp)
        solimp[:len(mj["solimp"])] = mj["solimp"]
        default.solimp = solimp
    # the hand: its geoms collide with the object only (contype 1, conaffinity 2); gravity is
    # compensated on every hand body
    bodies = {None: spec.worldbody}
    types = {"prismatic": mujoco.mjtJoint.mjJNT_SLIDE, "revolute": mujoco.mjtJoint.mjJNT_HINGE}
    for lk in hand.links:
        j = lk.joint
        body = bodies[lk.name] = bodies[lk.parent].add_body(
            name=lk.name, pos=j.frame[:3, 3], quat=_quat(j.frame[:3, :3]), gravcomp=1.0, mass=lk.mass,
            inertia=lk.inertia, ipos=[0.0, 0.0, 0.0], explicitinertial=True)
        if j.type != "fixed":
            joint = body.add_joint(name=lk.name, type=types[j.type], axis=[float(x) for x in j.axis])
            if j.limits is None:
                joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
            else:
                joint.limited, joint.range = mujoco.mjtLimited.mjLIMITED_TRUE, list(j.limits)
            joint.armature = float(mj["hand_armature"]) if j.armature is None else j.armature
        for k, b in enumerate(lk.boxes):
            geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, pos=b.center, size=b.half, contype=1, conaffinity=2)
            if b.rotation is not None:
                geom.quat = _quat(b.rotation)
            pad_box = soft and lk.name in hand.pads and k == 0  # the pad's own box comes first (hand.link_boxes)
            if pad_box:
                geom.name = f"{lk.name}_box"
            _contact(geom, params, frictionless=pad_box)
    # the object: its convex parts for contacts; its mass, centre of mass and inertia the part's
    # (obj's: the repaired mesh's), explicit, not the parts' (MuJoCo sums the geoms', so an overlap
    # would count twice); its free joint aligned with that inertial frame
    I = obj.inertia
    body = spec.worldbody.add_body(name="object", explicitinertial=True, mass=float(obj.mass),
                                   ipos=np.asarray(obj.com, dtype=np.float64).tolist(),
                                   fullinertia=[I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])
    body.add_freejoint(name="object", align=mujoco.mjtAlignFree.mjALIGNFREE_TRUE)
    body.add_site(name="object_frame")
    cube = np.array([[DUMMY_DISTANCE + x, y, z] for x in (-0.005, 0.005) for y in (-0.005, 0.005) for z in (-0.005, 0.005)])
    parts = [(h, obj.density) for h in obj.hulls] + [(cube, 0.0)] * int(dummy_parts)
    for i, (h, density) in enumerate(parts):
        spec.add_mesh(name=f"part{i}", uservert=np.ravel(h).tolist())
        geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"part{i}", density=float(density),
                             contype=2, conaffinity=1)
        _contact(geom, params, frictionless=soft)
    if soft:
        for p in hand.pads:
            add_soft_friction(spec, bodies[p], body, p, solref)
    # the couplings, in the order this model has always had them (pads, sides, then cranks: the
    # constraints' order is part of the solver's arithmetic)
    order = {"pad": 0, "sides": 1, "crank": 2}
    for c in sorted(hand.couplings, key=lambda c: order[c.kind]):
        eq = spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=c.joint, name2=c.follows)
        data = np.array(eq.data)
        data[:5] = [0.0, c.ratio, 0.0, 0.0, 0.0]  # polycoef: joint = ratio x follows
        eq.data = data
    # position actuators: the virtual joints', then the fingers' (the last two), whose force range
    # each world sets from its trial
    for drive in (hand.hand_drive, hand.finger_drive):
        for name in drive.joints:
            act = spec.add_actuator(trntype=mujoco.mjtTrn.mjTRN_JOINT, target=name)
            act.set_to_position(kp=float(drive.stiffness), kv=float(drive.damping))
            if drive.force_limit is not None:
                act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
                act.forcerange = [-float(drive.force_limit), float(drive.force_limit)]
    if sensors:
        fingers = hand.finger_drive.joints
        body_, site, joint = mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_JOINT
        for side, p in zip(("left", "right"), hand.pads):
            _contact_sensor(spec, side, body_, p, ("found", "force"), _NETFORCE)
        _contact_sensor(spec, "deepest", mujoco.mjtObj.mjOBJ_XBODY, "palm", ("found", "dist"), _MINDIST)  # the palm's subtree
        S = mujoco.mjtSensor
        for t, ot, name in ((S.mjSENS_FRAMEPOS, body_, "palm"), (S.mjSENS_FRAMEQUAT, body_, "palm"),
                            (S.mjSENS_FRAMEPOS, site, "object_frame"), (S.mjSENS_FRAMEQUAT, site, "object_frame"),
                            (S.mjSENS_SUBTREECOM, body_, "object"), (S.mjSENS_SUBTREELINVEL, body_, "object"),
                            (S.mjSENS_FRAMEANGVEL, body_, "object"),
                            *((S.mjSENS_JOINTPOS, joint, j) for j in fingers), *((S.mjSENS_JOINTVEL, joint, j) for j in fingers)):
            spec.add_sensor(type=t, objtype=ot, objname=name)
        if soft:
            for side, p in zip(("left", "right"), hand.pads):
                _contact_sensor(spec, f"{side}_box", mujoco.mjtObj.mjOBJ_GEOM, f"{p}_box", ("found", "force"), _NETFORCE)
    return spec


def model_xml(obj: ObjectModel, gripper: Gripper, params: dict, sensors: bool = True, dummy_parts: int = 0) -> str:
    """:func:`model_spec` as MJCF (for reading, or for a tool that wants XML)."""
    return model_spec(obj, gripper, params, sensors, dummy_parts).to_xml()


class Layout:
    """Indices into the model's qpos, bodies, geoms, actuators and sensordata."""

    def __init__(self, m, hand: HandModel):
        import mujoco

        # the joint names are the hand description's (model_spec built the model from it)
        self.fingers = list(hand.finger_drive.joints)
        self.pads = list(hand.pads)
        self.cranks = list(hand.cranks)  # the real cranks of a fitted linkage, which turn with the drivers
        jid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)  # noqa: E731
        self.qadr = {lk.name: int(m.jnt_qposadr[jid(lk.name)]) for lk in hand.links if lk.joint.type != "fixed"}
        self.obj_qadr = int(m.jnt_qposadr[jid("object")])
        self.obj_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
        # the object's mesh frame in its body frame (which the aligned free joint put at the
        # centre of mass, along the principal axes): the site object_frame's pose
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "object_frame")
        self.body_from_object = np.eye(4)
        self.body_from_object[:3, :3] = Rotation.from_quat(np.asarray(m.site_quat[site])[[1, 2, 3, 0]]).as_matrix()
        self.body_from_object[:3, 3] = m.site_pos[site]
        self.palm_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "palm")
        # the bodies a recording shows: the palm, the pads, and the real cranks of a fitted linkage
        self.shown = ["palm"] + self.pads + self.cranks
        n = len(hand.hand_drive.joints)  # the virtual joints' actuators, then the fingers' (then soft pads')
        self.finger_act = [n, n + 1]
        s = 0
        self.sensor = {}
        for i in range(m.nsensor):
            self.sensor[i] = slice(s, s + int(m.sensor_dim[i]))
            s += int(m.sensor_dim[i])
        order = ["left", "right", "deepest", "palm_pos", "palm_quat", "obj_pos", "obj_quat", "com", "com_vel",
                 "obj_angvel", "q0", "q1", "qd0", "qd1", "left_box", "right_box"]
        self.sens = {k: self.sensor[i] for i, k in enumerate(order) if i in self.sensor}  # none without sensors


def _poses(pos: np.ndarray, quat_wxyz: np.ndarray) -> np.ndarray:
    """(n, 4, 4) poses; NaN where a world's record is not finite (a world MuJoCo raised in)."""
    T = np.tile(np.eye(4), (len(pos), 1, 1))
    ok = np.isfinite(pos).all(axis=1) & np.isfinite(quat_wxyz).all(axis=1)
    T[~ok] = np.nan
    if ok.any():
        T[ok, :3, :3] = Rotation.from_quat(quat_wxyz[ok][:, [1, 2, 3, 0]]).as_matrix()
        T[ok, :3, 3] = pos[ok]
    return T


def object_frame(pos: np.ndarray, quat_wxyz: np.ndarray, body_from_object: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The object's mesh frame (position (n, 3), quaternion w x y z (n, 4)) from its body's pose
    (the aligned free joint's frame, as MJX's ``xpos``/``xquat`` give it); rows that are not
    finite stay NaN."""
    pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
    quat = np.asarray(quat_wxyz, dtype=np.float64).reshape(-1, 4)
    out_p, out_q = np.full_like(pos, np.nan), np.full_like(quat, np.nan)
    ok = np.isfinite(pos).all(axis=1) & np.isfinite(quat).all(axis=1) & (np.linalg.norm(quat, axis=1) > 0)
    if ok.any():
        T = _poses(pos[ok], quat[ok]) @ body_from_object
        out_p[ok], out_q[ok] = T[:, :3, 3], Rotation.from_matrix(T[:, :3, :3]).as_quat()[:, [3, 0, 1, 2]]
    return out_p, out_q


class World:
    """One world's start: the object's pose, the hand's opening and the trial's settings."""

    def __init__(self, obj: ObjectModel, gripper: Gripper, pose: np.ndarray, width: float, params: dict, trial):
        o, g, T, p = apply(trial, obj, gripper, pose, width, params)
        self.opened = open_width(g, width, p)
        self.W_g = world_from_gripper_start(g, width)
        self.W_o = self.W_g @ np.linalg.inv(T)
        self.mass_scale = o.mass / obj.mass
        self.friction = float(p["friction"])
        self.limit = finger_force_limit(g, self.opened)


@dataclass
class Setup:
    """One batch's model and its worlds' starts, for any engine that steps MuJoCo's model: the
    compiled model, its layout, and per world (n, ...) the palm's offset, the object's mass scale,
    the friction coefficient, the finger drives' force limit, the drives' start targets and the
    start qpos; the finger drives' gains and the object's radius about its centre of mass."""

    model: object
    layout: Layout
    palm_pos: np.ndarray
    mass_scale: np.ndarray
    friction: np.ndarray
    limit: np.ndarray
    start_q: np.ndarray
    qpos: np.ndarray
    gains: tuple
    obj_radius: float

    @property
    def n(self) -> int:
        return len(self.qpos)

    def batch(self, nthread: int = 1):
        """A ``mujoco.batch.Batch`` of these worlds with their per-world model fields set (the
        object's gravity compensated, as while the hand closes) and MuJoCo's derived constants
        recomputed (``set_const``)."""
        from mujoco.batch import Batch

        m, lay = self.model, self.layout
        batch = Batch(m, self.n, nthread=nthread)
        batch.expand("body_pos")[:, lay.palm_body] = self.palm_pos
        mass, inertia = batch.expand("body_mass"), batch.expand("body_inertia")
        mass[:, lay.obj_body] = m.body_mass[lay.obj_body] * self.mass_scale
        inertia[:, lay.obj_body] = m.body_inertia[lay.obj_body] * self.mass_scale[:, None]
        batch.expand("geom_friction")[:] = self.geom_friction()
        forcerange = batch.expand("actuator_forcerange")
        for a in lay.finger_act:
            forcerange[:, a] = np.stack([-self.limit, self.limit], axis=1)
        batch.expand("body_gravcomp")[:, lay.obj_body] = 1.0
        batch.set_const()
        return batch

    def geom_friction(self) -> np.ndarray:
        """(n, ngeom, 3): every geom's friction per world (the trial scales the Coulomb
        coefficient; the torsional one, (2/3) mu a, scales with it)."""
        m = self.model
        nominal = m.geom_friction[None].copy()
        mu0 = nominal[..., 0].max()
        if mu0 > 0:
            return nominal * (self.friction / mu0)[:, None, None]
        nominal = np.repeat(nominal, self.n, axis=0)
        nominal[:, :, 0] = self.friction[:, None]
        return nominal


def setup(obj: ObjectModel, gripper: Gripper, poses: np.ndarray, widths: np.ndarray, params: dict,
          trials: list | None = None, sensors: bool = True, dummy_parts: int = 0) -> Setup:
    """Compile the model and lay out every world's start (grasp i in ``trials[i]``); ``dummy_parts``:
    :func:`model_spec`'s."""
    n = len(poses)
    trials = trials if trials is not None else [NOMINAL] * n
    try:
        m = model_spec(obj, gripper, params, sensors, dummy_parts).compile()
    except ValueError as e:
        raise EngineModelError(f"MuJoCo cannot compile the model: {' '.join(str(e).split())}") from e
    lay = Layout(m, hand_model(gripper, gripper.max_width, params))
    worlds = [World(obj, gripper, poses[i], float(widths[i]), params, trials[i]) for i in range(n)]
    qpos = np.tile(m.qpos0, (n, 1))
    start_q = np.zeros((n, 2))
    for i, w in enumerate(worlds):
        q = start_positions(gripper, w.opened)
        for name, v in q.items():
            qpos[i, lay.qadr[name]] = v
        start_q[i] = [q[f] for f in lay.fingers]
        W_b = w.W_o @ np.linalg.inv(lay.body_from_object)  # the free joint's frame (at the centre of mass)
        qpos[i, lay.obj_qadr:lay.obj_qadr + 3] = W_b[:3, 3]
        qpos[i, lay.obj_qadr + 3:lay.obj_qadr + 7] = _quat(W_b[:3, :3])
    # the centre of mass in the mesh frame the hulls are in
    com_local = (np.linalg.inv(lay.body_from_object) @ np.append(m.body_ipos[lay.obj_body], 1.0))[:3]
    a = lay.finger_act[0]
    return Setup(m, lay, np.array([w.W_g[:3, 3] for w in worlds]).reshape(n, 3),
                 np.array([w.mass_scale for w in worlds]), np.array([w.friction for w in worlds]),
                 np.array([w.limit for w in worlds]), start_q, qpos,
                 (float(m.actuator_gainprm[a, 0]), float(-m.actuator_biasprm[a, 2])),
                 max(float(np.linalg.norm(h - com_local, axis=1).max()) for h in obj.hulls))


def shown_links(gripper: Gripper, lay: Layout) -> tuple[list[str], list[list]]:
    """The bodies a recording shows (:attr:`Layout.shown`: the palm, the pads and the real cranks
    of a fitted linkage) and each one's boxes, (half size, pose [x y z qw qx qy qz]) in its
    frame, as the SAPIEN engine's recordings give them."""
    unit = np.array([1.0, 0.0, 0.0, 0.0])
    boxes = {name: [(b.half, np.concatenate([b.center, unit if b.rotation is None else _quat(b.rotation)])) for b in bx]
             for name, bx in link_boxes(gripper).items()}
    return list(lay.shown), [boxes[n] for n in lay.shown]


def simulate_batch(obj: ObjectModel, gripper: Gripper, poses: np.ndarray, widths: np.ndarray, params: dict,
                   protocol: dict, trials: list | None = None, workers: int = 1,
                   keep_trajectory: bool = False, probe: tuple | None = None) -> list[Outcome]:
    """Every grasp (each in its trial, :class:`~..robust.Trial`; nominal without) as one world of
    one batch; the outcomes do not depend on ``workers`` or on the batch. ``keep_trajectory``
    also returns each world's states (for recordings). ``probe``, for benches: (record items,
    callback): those MjData fields or mjtState specs are recorded too, and each chunk's
    ``callback(batch, ids, records)`` gets them ((len(ids), check_every, ...) per item), with the
    ``mujoco.batch.Batch`` as it ran the chunk (its per-world model fields)."""
    import mujoco
    from mujoco.batch import SimulationError

    n = len(poses)
    if n == 0:
        return []
    mj = settings(params)
    dt, every = float(mj["dt"]), int(mj["check_every"])
    t0 = time.perf_counter()
    st = setup(obj, gripper, poses, widths, params, trials)
    m, lay = st.model, st.layout
    t1 = time.perf_counter()
    steps = 0
    batch = st.batch(max(1, int(workers)))
    gravcomp = batch.expand("body_gravcomp")
    batch.bind("qpos")[:] = st.qpos
    batch.bind("qvel")[:] = 0.0
    ctrl = batch.bind("ctrl")
    ctrl[:] = 0.0
    ctrl[:, lay.finger_act] = st.start_q
    run = BatchRun(gripper, params, protocol, dt, every, st.start_q, st.gains, st.limit, st.obj_radius)
    sens = lay.sens
    sd = batch.bind("sensordata")  # bound before the call that fills it
    trailing = {"sensordata": (m.nsensordata,), "xpos": (m.nbody, 3), "xquat": (m.nbody, 4)}
    soft = None
    if pad_model(params, gripper) == "soft":
        if probe is not None:
            raise ValueError("a probe records whole chunks; soft pads step one step at a time (not built together)")
        soft = _SoftBatch(batch, st, obj, gripper, trailing)  # its fields bound before the call that fills them
    batch.forward()
    deep = sd[:, sens["deepest"]]
    run.initial(np.arange(n), np.where(deep[:, 0] > 0, deep[:, 1], 0.0))
    record = ("sensordata",)
    if keep_trajectory:
        names, boxes = shown_links(gripper, lay)
        bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in names]
        record = ("sensordata", "xpos", "xquat")
        traj = [{"object": [], "links": [], "phase": [], "time": [], "force": [], "link_names": names,
                 "link_boxes": boxes} for _ in range(n)]
    extra = tuple(probe[0]) if probe is not None else ()
    while run.running.any():
        ids = np.flatnonzero(run.running)
        fingers, hand, gravity = run.chunk(ids)
        gravcomp[ids, lay.obj_body] = np.where(gravity, 0.0, 1.0)
        control = np.zeros((len(ids), every, m.nu))
        control[:, :, :6] = hand
        control[:, :, lay.finger_act] = fingers
        steps += len(ids) * every
        failed = np.zeros(len(ids), dtype=bool)
        # the records go into these, so that they survive an error in some worlds
        out = {k: np.empty((len(ids), every, *trailing[k])) for k in record}
        if soft is not None:
            failed = soft.chunk(ids, control, record, out)
        else:
            try:
                got = batch.rollout(every, control=control, record=record + extra, ids=ids, out=out)
                if probe is not None:
                    probe[1](batch, ids, {k: got[k] for k in extra})
            except SimulationError as e:
                # MuJoCo raised in some worlds, which kept the state they had before the call:
                # unstable there. The others ran the chunk to its end
                # (mujoco.batch.SimulationError), their records in out; they must not be stepped again
                failed = np.isin(ids, e.ids)
                for v in out.values():
                    v[failed] = np.nan
        rec = out["sensordata"]
        if keep_trajectory:
            _keep(traj, run, ids, out, bodies, lay, sens, dt, every)
        speed = np.linalg.norm(rec[:, :, sens["com_vel"]], axis=2)
        spin = np.linalg.norm(rec[:, :, sens["obj_angvel"]], axis=2)
        finite = np.isfinite(rec).all(axis=2) & ~failed[:, None]
        run.motion(ids, speed, spin, finite)
        last = rec[:, -1]
        left, right, deep = last[:, sens["left"]], last[:, sens["right"]], last[:, sens["deepest"]]
        run.check(ids, Check(
            touching=np.stack([left[:, 0] > 0, right[:, 0] > 0], axis=1),
            force=np.linalg.norm(left[:, 1:4], axis=1) + np.linalg.norm(right[:, 1:4], axis=1),
            deepest=np.where(deep[:, 0] > 0, np.minimum(deep[:, 1], 0.0), 0.0),
            any_contact=deep[:, 0] > 0,
            finger_q=np.concatenate([last[:, sens["q0"]], last[:, sens["q1"]]], axis=1),
            finger_qd=np.concatenate([last[:, sens["qd0"]], last[:, sens["qd1"]]], axis=1),
            world_from_palm=_poses(last[:, sens["palm_pos"]], last[:, sens["palm_quat"]]),
            world_from_object=_poses(last[:, sens["obj_pos"]], last[:, sens["obj_quat"]]),
            com=last[:, sens["com"]], com_velocity=last[:, sens["com_vel"]]))
    outcomes = run.outcomes()
    last_run.clear()
    last_run.update(worlds=n, steps=steps, model_s=t1 - t0, run_s=time.perf_counter() - t1)
    if keep_trajectory:
        for o, t in zip(outcomes, traj):
            o.trajectory = {k: (v if k in ("link_names", "link_boxes") else np.asarray(v)) for k, v in t.items()}
    return outcomes


def _matrices(pos: np.ndarray, quat_wxyz: np.ndarray) -> np.ndarray:
    """(k, 4, 4) poses from MuJoCo's positions and unit quaternions (w x y z), every step of a soft
    batch: :func:`_poses` without its checks and scipy's normalisation (the worlds stepped are
    finite)."""
    w, x, y, z = np.moveaxis(np.asarray(quat_wxyz, dtype=np.float64), -1, 0)
    T = np.zeros((len(w), 4, 4))
    T[:, 0] = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), pos[:, 0]], axis=1)
    T[:, 1] = np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), pos[:, 1]], axis=1)
    T[:, 2] = np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), pos[:, 2]], axis=1)
    T[:, 3, 3] = 1.0
    return T


class _SoftBatch:
    """Soft pads in a batch: each chunk stepped one step at a time, every running world's pads'
    friction (:class:`SoftFriction`) set before each step from the state the last one left (its
    poses and its pads' box forces)."""

    def __init__(self, batch, st: Setup, obj: ObjectModel, gripper: Gripper, trailing: dict):
        import mujoco

        m, lay = st.model, st.layout
        self.bodies = np.array([lay.obj_body] + [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, p) for p in lay.pads])
        self.friction = [SoftFriction(m, hand_pads(gripper, obj), lay.pads) for _ in range(st.n)]
        self.batch, self.mu, self.trailing = batch, st.friction, trailing
        self.site_pos, self.frictionloss = batch.expand("site_pos"), batch.expand("tendon_frictionloss")
        self.xpos, self.xquat, self.sd = batch.bind("xpos"), batch.bind("xquat"), batch.bind("sensordata")
        sens = lay.sens
        self.box = [sens["left_box"], sens["right_box"]]
        self.mesh = (sens["obj_pos"], sens["obj_quat"])

    def set(self, ws: np.ndarray) -> None:
        """The worlds ``ws``' pads' friction, from their current data."""
        sd = self.sd[ws]
        T = _matrices(self.xpos[ws][:, self.bodies].reshape(-1, 3), self.xquat[ws][:, self.bodies].reshape(-1, 4))
        T = T.reshape(len(ws), len(self.bodies), 4, 4)
        mesh = _matrices(sd[:, self.mesh[0]], sd[:, self.mesh[1]])
        found = np.stack([sd[:, b][:, 0] > 0 for b in self.box], axis=1)
        forces = np.where(found, np.stack([np.linalg.norm(sd[:, b][:, 1:4], axis=1) for b in self.box], axis=1), 0.0)
        for r, w in enumerate(ws):
            self.friction[w].set(self.site_pos[w], self.frictionloss[w], T[r, 0], mesh[r], list(T[r, 1:]),
                                 forces[r].tolist(), float(self.mu[w]))

    def chunk(self, ids: np.ndarray, control: np.ndarray, record: tuple, out: dict) -> np.ndarray:
        """Step the worlds ``ids`` one chunk (``control``: (len(ids), every, nu)), recording into
        ``out``; return which raised (their records from that step on NaN; not stepped again)."""
        from mujoco.batch import SimulationError

        every = control.shape[1]
        alive = np.ones(len(ids), dtype=bool)
        for k in range(every):
            rows = np.flatnonzero(alive)
            if not len(rows):
                break
            self.set(ids[rows])
            step = {key: np.empty((len(rows), 1, *self.trailing[key])) for key in out}
            try:
                self.batch.rollout(1, control=control[rows, k:k + 1], record=record, ids=ids[rows], out=step)
            except SimulationError as e:
                bad = np.isin(ids[rows], e.ids)
                for v in step.values():
                    v[bad] = np.nan
                alive[rows[bad]] = False
                for v in out.values():
                    v[rows[bad], k:] = np.nan
            for key in out:
                out[key][rows, k] = step[key][:, 0]
        return ~alive


def _keep(traj, run: BatchRun, ids, out, bodies, lay: Layout, sens, dt: float, every: int) -> None:
    """Append a chunk's states to the trajectories of the worlds still running (before the
    chunk's check: a world that ends at this check keeps its last chunk)."""
    xpos, xquat, sd = out["xpos"], out["xquat"], out["sensordata"]
    for r, w in enumerate(ids):
        if not run.running[w]:
            continue
        t = traj[w]
        for k in range(every):
            s = run.step + k
            t["object"].append(np.concatenate([sd[r, k, sens["obj_pos"]], sd[r, k, sens["obj_quat"]]]))
            t["links"].append(np.concatenate([xpos[r, k, bodies], xquat[r, k, bodies]], axis=1))
            t["phase"].append(run.phase_at(int(w), s))
            t["time"].append((s + 1) * dt)
        left, right = sd[r, -1, sens["left"]], sd[r, -1, sens["right"]]
        t["force"].append(((run.step + every - 1) * dt, float(np.linalg.norm(left[1:4]) + np.linalg.norm(right[1:4]))))
