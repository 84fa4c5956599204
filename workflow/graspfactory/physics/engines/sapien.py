"""The SAPIEN 3 engine (PhysX 5 on the CPU), one grasp per scene: the solver settings, the object
(convex parts), the hand (an articulation), and the protocol's stepping loop (``simulate``; the
protocol itself is ``physics/protocol.py``).

Every scene is built fresh for one grasp at a fixed origin, with every process-wide setting
(scene, body and shape configs) set explicitly first: SAPIEN keeps them per process, and a fresh
scene with the same inputs is bit-identical, a reused one is not.

The hand is a fixed-base articulation: virtual joints (prismatic x, y, z, then revolute yaw, roll,
pitch about the world axes through the start TCP) carry the palm, so the protocol moves the hand by
drive targets. Gravity is off for every hand link (the drives need not hold it up).

- Prismatic hand (Panda): one prismatic joint per finger, along the closing axis, position drives
  with their target past the closed limit and their force limit at the grip force; a fixed tendon
  keeps the two openings equal.
- Four-bar hand (2F-85): per side a revolute driver at the knuckle (the centre of the pad's arc) and
  a revolute pad joint at the bar's end; a fixed tendon holds pad angle = -driver angle, so the pad
  stays parallel while it moves on the arc and rises as it closes. Another tendon couples the two
  drivers. The driver's torque limit is the grip force times the bar's lever at the opening the
  hand starts at (:func:`driver_torque_limit`; :func:`squeeze_force` gives what the pads then press with).
  Where the spec fits the linkage to its real link meshes (``links``), the real cranks (the 2F-85's
  outer knuckle with its outer finger, and its inner knuckle) are links of their own on the palm,
  each turning about its own joint, held to the driver's angle by a fixed tendon; the hand's shapes
  never touch each other. Left out: the underactuated adaptive wrap (the proximal phalanx touching
  first and the fingertip curling in); only the parallel pinch is modelled.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import sapien
import sapien.physx as px
from scipy.spatial.transform import Rotation

from ...grippers import Gripper
from ..hand import LINK_INERTIA, VIRTUAL_MASS, HandModel, hand_model
from ..protocol import (FREE_MARGIN, VIRTUAL, ObjectModel, Outcome, between_pads, closed_target,
                        free_flight_clear, hand_schedule, open_width,
                        part_density, per_gripper, slip_of, world_from_gripper_start)

#: the collision group 2 bit every hand shape of a fitted linkage carries (no self-collision)
HAND_GROUP = 1 << 30


def to_pose(T: np.ndarray) -> sapien.Pose:
    """A (4, 4) transform as a sapien.Pose (quaternion wxyz)."""
    q_xyzw = Rotation.from_matrix(np.asarray(T)[:3, :3]).as_quat()
    return sapien.Pose(np.asarray(T)[:3, 3], [q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]])


def to_matrix(p: sapien.Pose) -> np.ndarray:
    return np.asarray(p.to_transformation_matrix(), dtype=np.float64)


def axis_frame(axis) -> sapien.Pose:
    """A joint frame whose x axis (SAPIEN's joint axis) is ``axis``."""
    p, q = _axis_frame(tuple(float(x) for x in axis))
    return sapien.Pose(p, q)


@functools.lru_cache(maxsize=64)
def _axis_frame(axis: tuple) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    x = np.array([1.0, 0.0, 0.0])
    v = np.cross(x, a)
    s, c = np.linalg.norm(v), float(np.dot(x, a))
    rot = np.eye(3) if s < 1e-12 and c > 0 else (
        Rotation.from_euler("z", np.pi).as_matrix() if s < 1e-12 else Rotation.from_rotvec(v / s * np.arctan2(s, c)).as_matrix())
    T = np.eye(4)
    T[:3, :3] = rot
    pose = to_pose(T)
    return pose.p, pose.q


def pcm_for(params: dict, gripper_name: str) -> bool:
    """Whether PhysX's persistent contact manifolds are on for this gripper (labels stored before
    the setting existed used them)."""
    if "pcm" not in params:
        return True
    return bool(per_gripper(params, "pcm", gripper_name))


def position_iterations(params: dict, gripper_name: str | None = None) -> int:
    """PhysX position iterations for a scene with this gripper (``position_iterations``: one
    number, or one per gripper with ``default_position_iterations`` for the others and for
    scenes without a hand)."""
    if gripper_name is None and isinstance(params["position_iterations"], dict):
        return int(params["default_position_iterations"])
    return int(per_gripper(params, "position_iterations", gripper_name))


def configure(params: dict, pcm: bool = True) -> None:
    """Set SAPIEN's process-wide scene, body and shape configs from the evaluate params."""
    sc = px.PhysxSceneConfig()
    sc.gravity = np.array([0.0, 0.0, -float(params["gravity"])], dtype=np.float32)
    sc.enable_tgs = params["solver"] == "TGS"
    sc.enable_pcm = bool(pcm)
    sc.enable_ccd = False
    sc.enable_enhanced_determinism = True
    sc.enable_friction_every_iteration = True
    sc.bounce_threshold = 2.0
    px.set_scene_config(sc)
    bc = px.PhysxBodyConfig()
    bc.solver_position_iterations = position_iterations(params)
    bc.solver_velocity_iterations = int(params["velocity_iterations"])
    bc.sleep_threshold = 0.0
    px.set_body_config(bc)
    shc = px.PhysxShapeConfig()
    shc.contact_offset = float(params["contact_offset"])
    shc.rest_offset = 0.0
    px.set_shape_config(shc)


def new_scene(params: dict, pcm: bool = True) -> sapien.Scene:
    configure(params, pcm)
    scene = sapien.Scene([px.PhysxCpuSystem()])
    scene.set_timestep(float(params["dt"]))
    return scene


def _torsional_patch(shape, params: dict) -> None:
    """PhysX's torsional friction patch on a pad or part shape (``patch_radius``,
    ``min_patch_radius``); left at PhysX's default (none) when both are 0, as labels stored before
    the settings existed were made."""
    r, r_min = float(params.get("patch_radius", 0.0)), float(params.get("min_patch_radius", 0.0))
    if r or r_min:
        shape.set_patch_radius(r)
        shape.set_min_patch_radius(r_min)


def add_object(scene: sapien.Scene, hulls: list[np.ndarray], world_from_object: np.ndarray,
               mass: float, volume: float, params: dict, density: float | None = None) -> px.PhysxRigidDynamicComponent:
    """The object: one dynamic body of convex parts at the uniform density at which they weigh
    ``mass`` together (:func:`~..protocol.part_density`; ``density`` where the caller has it), its
    mass exactly ``mass``."""
    mat = px.PhysxMaterial(params["friction"], params["friction"], 0.0)
    body = px.PhysxRigidDynamicComponent()
    density = part_density(hulls, mass, volume) if density is None else density
    for verts in hulls:
        shape = px.PhysxCollisionShapeConvexMesh(np.ascontiguousarray(verts, dtype=np.float32),
                                                 np.ones(3, dtype=np.float32), mat)
        shape.set_density(density)
        _torsional_patch(shape, params)
        body.attach(shape)
    body.set_disable_gravity(True)
    body.set_max_depenetration_velocity(float(params["max_depenetration_velocity"]))
    body.set_solver_position_iterations(position_iterations(params))
    body.set_solver_velocity_iterations(int(params["velocity_iterations"]))
    ent = sapien.Entity()
    ent.name = "object"
    ent.add_component(body)
    ent.set_pose(to_pose(world_from_object))
    scene.add_entity(ent)
    # PhysX cooks each hull into its own convex mesh (measured on the default objects: the given
    # hulls' vertices lie up to 0.7 mm outside the cooked ones, 4-7% of the volume on average), so
    # the mass it derives from the density falls short: the body takes the object's mass, its
    # inertia scaled with it
    m0 = float(body.mass)
    if m0 > 0 and abs(m0 - mass) > 1e-9 * mass:
        inertia = np.asarray(body.inertia, dtype=np.float64) * (mass / m0)
        body.set_mass(float(mass))
        body.set_inertia(inertia.astype(np.float32))
    return body



@dataclass
class Hand:
    articulation: px.PhysxArticulation
    virtual: dict  # name -> joint
    fingers: list  # joints driven to close
    pads: list  # link components that touch the object (left, right)
    links: dict  # name -> link component (for recording)
    kind: str
    reach: float = float("inf")  # m: no hand point is ever farther from the pivot (virtual x, y, z)
    model: HandModel | None = None  # the description it was built from


#: m (prismatic) or rad (revolute): PhysX's limits for a joint the description leaves unlimited
#: (the virtual joints)
FREE_LIMIT = 10.0
#: N: PhysX's force limit for a drive the description leaves unlimited (the virtual joints)
FREE_FORCE = 1e6
#: a coupling's fixed tendon (SAPIEN's coupling): rest length, stiffness, damping
TENDON = {"rest_length": 0.0, "stiffness": 1e5, "damping": 10.0}


def _link(builder, parent, name, joint_type, axis_pose_parent, axis_pose_child, limits, mass=VIRTUAL_MASS,
          inertia=LINK_INERTIA):
    lb = builder.create_link_builder(parent)
    lb.set_name(name)
    lb.set_joint_name(name)
    if joint_type != "root":
        lb.set_joint_properties(joint_type, limits, axis_pose_parent, axis_pose_child)
    lb.set_mass_and_inertia(mass, sapien.Pose(), np.asarray(inertia, dtype=np.float64))
    return lb


def _joint_poses(joint) -> tuple[sapien.Pose, sapien.Pose]:
    """A moving joint's frame in its parent and its child link: SAPIEN's joint axis is the frame's
    x axis, at the child's origin (a translation from the parent's)."""
    axis = axis_frame(joint.axis)
    origin = joint.frame[:3, 3]
    return (sapien.Pose(origin) * axis if origin.any() else axis), axis


def build_hand(scene: sapien.Scene, gripper: Gripper, world_from_gripper: np.ndarray, width: float,
               params: dict) -> Hand:
    """The hand (:func:`~..hand.hand_model`) at its start pose, fingers open to ``width``, the
    palm (the gripper base) at ``world_from_gripper``."""
    desc = hand_model(gripper, width, params)
    mat = px.PhysxMaterial(params["friction"], params["friction"], 0.0)
    builder = scene.create_articulation_builder()
    built = {None: _link(builder, None, "root", "root", None, None, None)}  # the fixed base
    for lk in desc.links:
        j = lk.joint
        if j.type == "fixed":  # the palm, where the caller places the gripper base
            poses, limits = (to_pose(world_from_gripper), sapien.Pose()), None
        else:
            poses, limits = _joint_poses(j), [list(j.limits) if j.limits is not None else [-FREE_LIMIT, FREE_LIMIT]]
        b = built[lk.name] = _link(builder, built[lk.parent], lk.name, j.type, *poses, limits, lk.mass, lk.inertia)
        for box in lk.boxes:
            pose = sapien.Pose(box.center) if box.rotation is None else to_pose(_frame(box.rotation, box.center))
            b.add_box_collision(pose, box.half, material=mat)
    art_entities = builder.build_entities(fix_root_link=True)
    for e in art_entities:
        scene.add_entity(e)
    art = art_entities[0].components[0].articulation
    art.set_solver_position_iterations(position_iterations(params, gripper.name))
    art.set_solver_velocity_iterations(int(params["velocity_iterations"]))
    links = {lk.name: lk for lk in art.links}
    for lk in art.links:
        lk.set_disable_gravity(True)
        lk.set_max_depenetration_velocity(float(params["max_depenetration_velocity"]))
        if lk.name.startswith(("left", "right")):  # the fingers (pads and finger boxes)
            for shape in lk.get_collision_shapes():
                _torsional_patch(shape, params)
        if desc.overlapping:
            # a linkage's links overlap at their pins: the hand's shapes never touch each other
            # (SAPIEN drops a pair whose groups 2 share a bit and whose groups 3 are equal; the
            # object's group 2 is 0, so it still touches every one of them)
            for shape in lk.get_collision_shapes():
                g = list(shape.get_collision_groups())
                shape.set_collision_groups([g[0], g[1], g[2] | HAND_GROUP, g[3]])
    joints = {j.name: j for j in art.joints}
    virtual = {n: joints[f"v_{n}"] for n in VIRTUAL}
    for drive in (desc.hand_drive, desc.finger_drive):
        limit = FREE_FORCE if drive.force_limit is None else drive.force_limit
        for name in drive.joints:
            joints[name].set_drive_properties(drive.stiffness, drive.damping, limit, "force")
    for j in virtual.values():
        j.set_drive_target(0.0)
    for lk in desc.links:
        if lk.joint.armature is not None:
            joints[lk.name].set_armature(np.array([lk.joint.armature], dtype=np.float32))
    for c in desc.couplings:  # c.joint = c.ratio x c.follows, through the palm
        art.create_fixed_tendon([links["palm"], links[c.follows], links[c.joint]], [0, -c.ratio, 1],
                                [0, -1.0 / c.ratio, 1], **TENDON)
    q = np.zeros(art.dof)
    names = [j.name for j in art.active_joints]
    for name, v in desc.start.items():
        q[names.index(name)] = v
    fingers = [joints[n] for n in desc.finger_drive.joints]
    art.set_qpos(q)
    for j in fingers:
        j.set_drive_target(float(q[names.index(j.name)]))
    # The hand is rigid about its pivot but for the fingers, whose points move by at most their
    # travel (:attr:`~..hand.HandModel.travel`)
    travel = desc.travel
    reach = 0.0
    for name, lk in links.items():
        for sh in lk.get_collision_shapes():
            T = to_matrix(lk.entity_pose * sh.local_pose)
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * sh.half_size
            pts = corners @ T[:3, :3].T + T[:3, 3]
            if name in desc.cranks:  # turns about its joint (the link's origin)
                o = to_matrix(lk.entity_pose)[:3, 3]
                d = np.linalg.norm(o) + np.linalg.norm(pts - o, axis=1).max()
            else:
                d = np.linalg.norm(pts, axis=1).max() + (0.0 if name == "palm" else travel)
            reach = max(reach, d)
    return Hand(art, virtual, fingers, [links[n] for n in desc.pads], links, desc.kind, float(reach), desc)


def _frame(R: np.ndarray, c: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, c
    return T


def simulate(obj: ObjectModel, gripper: Gripper, object_from_gripper: np.ndarray, width: float,
             params: dict, protocol: dict, keep_trajectory: bool = False) -> Outcome:
    """Simulate one grasp with the protocol; returns its outcome (and, on request, its states)."""
    # this gripper's iteration count for every body of the scene (PhysX solves a contact pair at
    # the larger of its two bodies' counts)
    params = dict(params, position_iterations=position_iterations(params, gripper.name))
    dt = float(params["dt"])
    opened = open_width(gripper, width, params)
    W_g = world_from_gripper_start(gripper, width)
    W_o = W_g @ np.linalg.inv(object_from_gripper)
    scene = new_scene(params, pcm_for(params, gripper.name))
    body = add_object(scene, obj.hulls, W_o, obj.mass, obj.volume, params, obj.density)
    moves, move_phase = hand_schedule(protocol["phases"], dt)
    hand = build_hand(scene, gripper, W_g, opened, params)
    finger_of = _finger_index(hand)
    closed = closed_target(gripper)
    start_targets = [float(j.get_drive_target()[0]) for j in hand.fingers]
    n_ramp = max(1, int(round(params["close_time"] / dt)))
    n_settle = max(1, int(round(params["settle_time"] / dt)))
    # closing ends early once the grip is set (see the module docstring, point 3); without the
    # setting (labels stored before it existed) the ramp always runs its full length
    hold = params.get("grip_hold")
    grip = _GripTest(hand, start_targets, closed) if hold is not None else None
    set_since = None  # first check of the current run with the grip set
    n_close = n_ramp  # the number of closing steps, final once closing has ended
    closing = True
    every = max(1, int(params["check_every"]))
    criterion = protocol["success"]
    traj = {"object": [], "links": [], "phase": [], "time": [], "force": []} if keep_trajectory else {}
    shown = [n for n in hand.links if n == "palm" or n.startswith(("left", "right"))]
    if keep_trajectory:
        traj["link_names"] = shown
        traj["link_boxes"] = [[(np.asarray(sh.half_size), np.concatenate([sh.local_pose.p, sh.local_pose.q]))
                               for sh in hand.links[n].get_collision_shapes()] for n in shown]
    out = Outcome(success=False, failure="none")
    in_contact_since = None
    forces = []
    palm = hand.links["palm"]
    palm_from_object_closed = grasp_point = None
    apart_since = None  # first check of the current run without contact on both fingers
    # while closing: whether both fingers touched at some check, and the first check of the gap since
    ever_both, closing_gap = False, None
    grace = float(params["contact_grace"])

    def phase_at(step):
        if step < n_close:
            return 0
        if step < n_close + n_settle:
            return 1
        return int(move_phase[step - n_close - n_settle])

    def fail(kind, phase, step):
        out.failure, out.failure_phase, out.failure_time = kind, int(phase), step * dt
        return out

    # between_at_end: the hand's pivot per step (virtual x, y, z targets), to see when a free object
    # can no longer come back (see the module docstring, point 6); set once closing has ended
    if criterion == "between_at_end":
        com_local = np.asarray(body.cmass_local_pose.p, dtype=np.float64)
        obj_radius = max(float(np.linalg.norm(h - com_local, axis=1).max()) for h in obj.hulls)
        reach = obj_radius + hand.reach + 2 * float(params["contact_offset"]) + FREE_MARGIN
        g_z = -float(params["gravity"])
    pivot = None

    ent = body.entity
    # per move step, only the virtual joints whose target changes are set (the others keep theirs)
    moving = [(hand.virtual[name], k) for k, name in enumerate(VIRTUAL) if np.any(moves[:, k] != 0)]
    n_total = n_close + n_settle + len(moves)  # final once closing has ended
    step = -1
    while step + 1 < n_total:
        step += 1
        if closing:
            phase = 0
            s = (step + 1) / n_ramp
            for j, t0 in zip(hand.fingers, start_targets):
                j.set_drive_target(t0 + (closed - t0) * s)
        elif step < n_close + n_settle:
            phase = 1
            if step == n_close:
                body.set_disable_gravity(False)
        else:
            i = step - n_close - n_settle
            phase = int(move_phase[i])
            for j, k in moving:
                j.set_drive_target(float(moves[i, k]))
        scene.step()
        pose = ent.pose
        p, q = pose.p.tolist(), pose.q.tolist()  # Python floats: cheaper than numpy scalars here
        vx, vy, vz = body.linear_velocity.tolist()
        wx, wy, wz = body.angular_velocity.tolist()
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        spin = math.sqrt(wx * wx + wy * wy + wz * wz)
        if keep_trajectory:
            traj["object"].append(np.array(p + q, dtype=np.float64))
            traj["links"].append(np.stack([np.concatenate([hand.links[n].entity.pose.p, hand.links[n].entity.pose.q])
                                           for n in shown]).astype(np.float64))
            traj["phase"].append(phase)
            traj["time"].append((step + 1) * dt)
        if step == 0:
            # a start inside the part is a collision, whatever its depth and whatever the first
            # step made of it (a deep overlap is pushed apart fast, or read as deep penetration):
            # it is looked at before the instability bounds, which are for runs that blow up
            first = _contacts(scene, body, finger_of, dt)
            if first[2] < -params["penetration_tolerance"]:
                return _finish(fail("initial_collision", phase, step), traj, keep_trajectory)
        # a non-finite position, orientation or velocity makes the sum non-finite
        if not math.isfinite(sum(p) + sum(q) + speed + spin) or speed > params["max_speed"]:
            return _finish(fail("unstable", phase, step), traj, keep_trajectory)
        if phase == 0:
            out.motion_closing_linear += speed * dt
            out.motion_closing_angular += spin * dt
        elif phase >= 2:
            out.motion_perturb_linear += speed * dt
            out.motion_perturb_angular += spin * dt
        if step % every and step not in (0, n_total - 1) and not (closing and step == n_ramp - 1):
            continue
        touching, force, deepest, any_contact = first if step == 0 else _contacts(scene, body, finger_of, dt)
        if keep_trajectory:
            traj["force"].append((step * dt, force))
        if deepest < -params["max_penetration"]:
            return _finish(fail("unstable", phase, step), traj, keep_trajectory)
        both = all(touching)
        if closing:
            if both:
                ever_both, closing_gap = True, None
            elif closing_gap is None:
                closing_gap = step
            if grip is not None:
                if both and grip.set():
                    set_since = step if set_since is None else set_since
                else:
                    set_since = None
            if step == n_ramp - 1 or (set_since is not None and (step - set_since) * dt >= hold):
                # the grip is set (or the ramp is over): closing ends with this step; the drives
                # stay at their force limit with the target at its end
                closing = False
                n_close = step + 1
                n_total = n_close + n_settle + len(moves)
                for j in hand.fingers:
                    j.set_drive_target(closed)
                if criterion == "between_at_end":
                    pivot = np.concatenate([np.zeros((n_close + n_settle, 3)), moves[:, :3]])
                out.closed_width = _opening(hand, gripper)
                # as later on, a gap in contact shorter than the grace time is solver flicker
                if not ever_both or (not both and (step - closing_gap) * dt >= grace):
                    return _finish(fail("no_contact", phase, step), traj, keep_trajectory)
                in_contact_since = step
                apart_since = closing_gap
                palm_from_object_closed = np.linalg.inv(to_matrix(palm.entity.pose)) @ to_matrix(body.entity.pose)
                # the grasp point: the TCP (pad centre between the fingers, palm frame) at closing
                grasp_point = np.array([0.0, 0.0, float(gripper.tcp_z(out.closed_width)), 1.0])
        else:
            if both:
                forces.append(force)
                apart_since = None
                out.contact_duration = (step - in_contact_since + 1) * dt  # until the last contact
            else:
                apart_since = step if apart_since is None else apart_since
                # a contact gap shorter than the grace time is solver flicker, not a lost grasp
                if criterion == "contact_throughout" and (step - apart_since) * dt >= grace:
                    return _finish(fail("lost", phase_at(apart_since), apart_since), traj, keep_trajectory, palm,
                                   body, (palm_from_object_closed, grasp_point), forces)
                if criterion == "between_at_end" and not any_contact and step < n_total - 1 and \
                        _gone(body, pivot[step + 1:], dt, g_z, reach):
                    return _finish(fail("lost", phase_at(apart_since), apart_since), traj, keep_trajectory, palm,
                                   body, (palm_from_object_closed, grasp_point), forces)
    if criterion == "between_at_end" and apart_since is not None and not _between(hand, body, gripper):
        # the last check (at the last step) found no contact on both fingers, and the centre of mass
        # is not between the pads either
        return _finish(fail("lost", phase_at(apart_since), apart_since), traj, keep_trajectory, palm, body,
                       (palm_from_object_closed, grasp_point), forces)
    out.success = True
    out = _finish(out, traj, keep_trajectory, palm, body, (palm_from_object_closed, grasp_point), forces)
    if out.slip_translation > params["max_slip"]:
        out.success = False
        out.failure, out.failure_phase, out.failure_time = "slipped", int(phase), n_total * dt
    return out


def _finish(out, traj, keep, palm=None, body=None, closed=None, forces=None):
    """``closed``: (palm_from_object at closing, grasp point in the palm frame, homogeneous)."""
    if palm is not None and closed is not None and closed[0] is not None:
        palm_from_object_closed, grasp_point = closed
        out.slip_translation, out.slip_rotation = slip_of(palm_from_object_closed, grasp_point, to_matrix(palm.entity.pose),
                                                          to_matrix(body.entity.pose))
    if forces:
        out.mean_contact_force = float(np.mean(forces))
    if keep:
        out.trajectory = {k: (v if k in ("link_names", "link_boxes") else np.asarray(v)) for k, v in traj.items()}
    return out


def _gone(body, pivot_ahead: np.ndarray, dt: float, g_z: float, reach: float) -> bool:
    """Whether a free object (no contact now) can no longer come back (PhysX integrates a free
    body by semi-implicit Euler, as :func:`~..protocol.free_flight_clear` assumes)."""
    return free_flight_clear(_com_world(body), np.asarray(body.linear_velocity, dtype=np.float64), pivot_ahead, dt,
                             g_z, reach)


class _GripTest:
    """Whether the grip is set: every finger drive is at its force limit in the closing direction
    (stiffness x (target - position) - damping x velocity beyond the limit), so moving the target
    further along its ramp would not change the force the fingers apply."""

    def __init__(self, hand, start_targets, closed):
        names = [j.name for j in hand.articulation.active_joints]
        self.art = hand.articulation
        self.fingers = [(j, names.index(j.name), 1.0 if closed > t0 else -1.0, float(j.stiffness),
                         float(j.damping), float(j.force_limit)) for j, t0 in zip(hand.fingers, start_targets)]

    def set(self) -> bool:
        q, qd = self.art.qpos.tolist(), self.art.qvel.tolist()
        return all(sign * (k * (float(j.get_drive_target()[0]) - q[i]) - d * qd[i]) >= limit
                   for j, i, sign, k, d, limit in self.fingers)


def _com_world(body) -> np.ndarray:
    """The object's centre of mass (as PhysX has it, from the convex parts) in the world frame."""
    com = to_matrix(body.entity.pose) @ np.append(np.asarray(body.cmass_local_pose.p, dtype=np.float64), 1.0)
    return com[:3]


def _finger_index(hand) -> dict[int, int]:
    """id of each link component that counts as a finger -> finger (0 left, 1 right). The ids are
    those of the Python objects SAPIEN hands back for the components in contacts (the same
    objects, as long as ``hand`` holds them)."""
    return {id(pad): k for k, pad in enumerate(hand.pads)}


def _contacts(scene, body, finger_of: dict[int, int], dt) -> tuple[list[bool], float, float, bool]:
    """Which fingers touch the object (a contact with impulse, or one within 0.1 mm), the total
    normal force on the object from the fingers, the deepest separation (negative = penetration)
    of any contact with the object, and whether the object has any contact point at all (with any
    hand link, within the contact offsets). PhysX may report the same contacts in another order
    from run to run, so the force is an exactly rounded sum (the same for any order)."""
    touching = [False, False]
    impulses, deepest, any_contact = [], math.inf, False
    sqrt = math.sqrt
    for c in scene.get_contacts():
        b0, b1 = c.bodies
        if b0 is body:
            other = b1
        elif b1 is body:
            other = b0
        else:
            continue
        pts = c.points
        if not pts:
            continue
        any_contact = True
        k = finger_of.get(id(other), -1)
        if k < 0:
            deepest = min(deepest, min(pt.separation for pt in pts))
            continue
        imp, sep = 0.0, math.inf
        for pt in pts:
            d = pt.separation
            if d < sep:
                sep = d
            x, y, z = pt.impulse.tolist()  # Python floats: twice as fast as float() on each
            m = sqrt(x * x + y * y + z * z)
            impulses.append(m)
            imp += m
        deepest = min(deepest, sep)
        if imp > 0 or sep <= 1e-4:
            touching[k] = True
    return touching, math.fsum(impulses) / dt, (deepest if math.isfinite(deepest) else 0.0), any_contact


def _opening(hand, gripper) -> float:
    """Distance between the pads' inner faces now (m)."""
    q = {j.name: float(v) for j, v in zip(hand.articulation.active_joints, hand.articulation.qpos)}
    if hand.kind == "prismatic":
        return q["left_finger"] + q["right_finger"]
    return float(gripper.width_at(0.5 * (q["left_driver"] + q["right_driver"])))


def _between(hand, body, gripper) -> bool:
    """The object's centre of mass lies in the box between the two pads."""
    return between_pads(gripper, to_matrix(hand.links["palm"].entity.pose), _com_world(body), _opening(hand, gripper))
