"""The SAPIEN 3 engine (PhysX 5 on the CPU): the solver settings, the object (convex parts), the
hand (an articulation built from ``physics/hand.py``'s description), and ``simulate_batch``, which
steps the worlds and hands what it sees to the protocol (``physics/protocol.py``'s ``BatchRun``,
the same checks at the same steps as every engine); no outcome is decided here.

Every world is a fresh PhysX scene of its own at a fixed origin, with every process-wide setting
(scene, body and shape configs) set explicitly first: SAPIEN keeps them per process, and a fresh
scene with the same inputs is bit-identical, a reused one is not. Worlds are not put side by side
in one scene: PhysX's step costs the same per world in one scene as in separate ones (measured:
0.15 ms per world-step for the Panda at 1, 4 and 16 worlds), so nothing is shared, and a world's
float32 state would depend on where it sits. ``GROUP`` worlds step together in one process, so
that the protocol's checks are vectorised over them; the groups go to worker processes.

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
from ..hand import LINK_INERTIA, VIRTUAL_MASS, HandModel, hand_model, pad_model
from ..pads import friction, hand_pads
from ..protocol import (VIRTUAL, BatchRun, Check, ObjectModel, Outcome, open_width, per_gripper, principal_inertia,
                        world_from_gripper_start)
from ..robust import NOMINAL, apply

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


#: this engine collides a moving body's exact surface (an object whose parts are out of the surface
#: bound, or within it but many, is simulated on its repaired mesh: ``ObjectModel.representation``)
EXACT_SURFACE = True
#: PhysX's SDF: cells per subgrid (SAPIEN 3's default, 6)
SDF_SUBGRID = 6


def sdf_mesh_file(vertices: np.ndarray, faces: np.ndarray, spacing: float) -> str:
    """The repaired mesh as an OBJ file whose name is its content's digest and the SDF spacing, in
    a folder of the system's temporary directory. SAPIEN cooks a triangle mesh's SDF once per file
    name and process (cooking the wheel at 1 mm took 1.5 CPU-s, stepping a trial 0.3), and from
    arrays every time: so every trial of an object in one process shares one cooking. The
    vertices are written to float32 precision, all PhysX keeps."""
    import hashlib
    import os
    import tempfile
    from pathlib import Path

    v = np.ascontiguousarray(vertices, dtype=np.float32)
    f = np.ascontiguousarray(faces, dtype=np.int64)
    key = hashlib.sha256(v.tobytes() + f.tobytes() + np.float64(spacing).tobytes()).hexdigest()[:24]
    folder = Path(tempfile.gettempdir()) / "graspfactory-sdf"
    path = folder / f"{key}.obj"
    if not path.exists():
        folder.mkdir(parents=True, exist_ok=True)
        lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in v.astype(np.float64).tolist()]
        lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f.tolist()]
        tmp = folder / f"{key}.{os.getpid()}.tmp"
        tmp.write_text("\n".join(lines) + "\n")
        os.replace(tmp, path)  # atomic: a process beside this one reads a whole file or none
    return str(path)


def object_shapes(obj: ObjectModel, mat: px.PhysxMaterial, params: dict) -> list:
    """The object's collision shapes: its convex parts, or (``representation`` ``surface``) its
    repaired mesh as one triangle mesh with PhysX's signed distance field, which collides a
    moving non-convex body on the CPU against boxes and convex shapes, the hand's (not against
    another triangle mesh or a plane: PhysX issue #97; no scene here has either)."""
    if obj.simulated_as(EXACT_SURFACE) == "surface":
        px.set_sdf_config(spacing=float(params["sdf_spacing"]), subgrid_size=SDF_SUBGRID,
                          num_threads_for_construction=1)
        vertices, faces = obj.simulated_mesh()
        return [px.PhysxCollisionShapeTriangleMesh(sdf_mesh_file(vertices, faces, params["sdf_spacing"]),
                                                   np.ones(3, dtype=np.float32), mat, sdf=True)]
    return [px.PhysxCollisionShapeConvexMesh(np.ascontiguousarray(verts, dtype=np.float32),
                                             np.ones(3, dtype=np.float32), mat) for verts in obj.hulls]


def add_object(scene: sapien.Scene, obj: ObjectModel, world_from_object: np.ndarray, params: dict) -> px.PhysxRigidDynamicComponent:
    """The object: one dynamic body (its shapes: :func:`object_shapes`) whose mass, centre of mass
    and inertia are the part's (``obj``: the repaired mesh's), set on the body, not derived by PhysX
    from the parts, which overlap (PhysX sums each shape's mass properties at its density, so an
    overlap counts twice: the centre of mass moves towards it). They are set before the body joins
    the scene: set after, they replaced the ones SAPIEN had computed from the shapes at their
    density, and the body's first state differed in float32's last bits with that density (which
    the parts set), enough for a marginal trial of an object simulated on its exact surface to end
    otherwise with other parts (measured on the bearing: a trial of 2 of the Panda's 24 grasps and
    of 5 of the 2F-85's ended otherwise when its 8 parts were swapped for 32)."""
    mu = 0.0 if params.get("pad_model", "box") == "soft" else params["friction"]
    mat = px.PhysxMaterial(mu, mu, 0.0)  # soft pads: see build_hand
    body = px.PhysxRigidDynamicComponent()
    for shape in object_shapes(obj, mat, params):
        shape.set_density(obj.density)  # overridden below; PhysX needs a positive one to add the body
        _torsional_patch(shape, params)
        body.attach(shape)
    body.set_disable_gravity(True)
    body.set_max_depenetration_velocity(float(params["max_depenetration_velocity"]))
    body.set_solver_position_iterations(position_iterations(params))
    body.set_solver_velocity_iterations(int(params["velocity_iterations"]))
    moments, axes = principal_inertia(obj.inertia)
    frame = np.eye(4)
    frame[:3, :3], frame[:3, 3] = axes, obj.com
    body.set_mass(float(obj.mass))
    body.set_cmass_local_pose(to_pose(frame))
    body.set_inertia(moments.astype(np.float32))
    ent = sapien.Entity()
    ent.name = "object"
    ent.add_component(body)
    ent.set_pose(to_pose(world_from_object))
    scene.add_entity(ent)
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
    # soft pads: each pad's box shape (its contacts carry the normal force) and the shapeless link
    # fixed to its pad link that its friction drive hangs from (left, right)
    pad_shapes: list | None = None
    anchors: list | None = None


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
    soft = pad_model(params, gripper) == "soft"
    mu = float(params["friction"])
    # soft pads: the part's material and the pads' boxes are frictionless (the pads' friction is
    # their drives', SoftFriction); PhysX averages two materials' coefficients (SAPIEN sets no
    # combine mode), so every other hand shape gets 2 mu, which with the part's 0 is mu
    mat = px.PhysxMaterial(2 * mu, 2 * mu, 0.0) if soft else px.PhysxMaterial(mu, mu, 0.0)
    pad_mat = px.PhysxMaterial(0.0, 0.0, 0.0) if soft else mat
    builder = scene.create_articulation_builder()
    built = {None: _link(builder, None, "root", "root", None, None, None)}  # the fixed base
    for lk in desc.links:
        j = lk.joint
        if j.type == "fixed":  # the palm, where the caller places the gripper base
            poses, limits = (to_pose(world_from_gripper), sapien.Pose()), None
        else:
            poses, limits = _joint_poses(j), [list(j.limits) if j.limits is not None else [-FREE_LIMIT, FREE_LIMIT]]
        b = built[lk.name] = _link(builder, built[lk.parent], lk.name, j.type, *poses, limits, lk.mass, lk.inertia)
        for k, box in enumerate(lk.boxes):
            pose = sapien.Pose(box.center) if box.rotation is None else to_pose(_frame(box.rotation, box.center))
            pad_box = lk.name in desc.pads and k == 0  # the pad's own box comes first (hand.link_boxes)
            b.add_box_collision(pose, box.half, material=pad_mat if pad_box else mat)
        if soft and lk.name in desc.pads:
            # the friction drive's anchor: a link without shapes fixed to the pad (a PhysX joint
            # disables collision between the two bodies it joins, so it cannot join the pad's)
            _link(builder, b, f"friction_{lk.name}", "fixed", sapien.Pose(), sapien.Pose(), None)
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
    pads = [links[n] for n in desc.pads]
    pad_shapes = [p.get_collision_shapes()[0] for p in pads] if soft else None
    anchors = [links[f"friction_{n}"] for n in desc.pads] if soft else None
    return Hand(art, virtual, fingers, pads, links, desc.kind, float(reach), desc, pad_shapes, anchors)


#: soft pads' drives: damping along the face (N s/m) and about its normal (N m s/rad), against a
#: relative velocity of 0. Numerical: large, so that a part the friction holds creeps slower than
#: 1e-4 m/s and 1e-3 rad/s at the drives' limits (bench/studies/bench_anchors.py, pads soft).
#: While the drives also moved the hand, ten to a thousand times more held the hand's parts no
#: better (bench/studies/bench_held_boxes.py, --soft-damping; docs/decisions.md, 2026-12-25)
SOFT_DAMPING = (1e6, 1e3)
#: the soft drives' inverse mass and inertia scales, (the hand's anchor, the part): 0 treats the
#: anchor as of infinite mass, so the drive moves the part alone. A modelling approximation made
#: for the solve: with both bodies free (1, 1) the drives, solved in turn with the hand's linkage,
#: its drives and the pads' contacts, did not converge within the step, and a part held well
#: within its pads' capacity crept (the 2F-85's long box, 1 kg held 60 mm off its centre of mass
#: at friction 1.0: 0.033 rad/s; with (0, 1) 0.003, still about 7 times the box pads' 0.0004).
#: What it leaves out: the friction's reaction on the hand, at most mu N along each pad's face
#: and mu N r_t about its normal. On the Panda that reaction lies across its fingers' travel and
#: would reach the palm's position drives (its virtual joints, 1e5 N/m: 0.1 mm under
#: 10 N). On the 2F-85 part of it lies along the pads' arc: it would load the force-limited
#: drivers and the coupling's tendon, and so change the grip under a pulling load; here only
#: the normal force does. MuJoCo's soft pads keep the reaction (docs/decisions.md, 2026-12-25,
#: "the friction drives move the part alone")
SOFT_MASS_SCALES = (0.0, 1.0)


class SoftFriction:
    """Soft pads (``evaluate.pad_model`` soft) in PhysX: each pad's friction a D6 drive from its
    anchor link to the part, at the centre of the pad's patch (:class:`~..pads.SoftPad`), x along
    the pad's normal: velocity drives (target 0) along the face limited to mu N and about the
    normal limited to mu N r_t, N the normal force the pad's box (``shapes``) carried on the last
    step, acting on the part alone (:data:`SOFT_MASS_SCALES`). :meth:`update` sets them; call it
    before every step. ``turns``: each pad's drive frame in its anchor's (x into the pad). Each
    axis is limited on its own (PhysX's D6 drives), so a slide along the face's diagonal is
    resisted up to sqrt(2) mu N, and a slide and a twist together are not held to one limit
    surface: known, not yet mended."""

    def __init__(self, body, pads: list, shapes: list, anchors: list, turns: list, mu: float, dt: float):
        self.pads, self.body, self.shapes, self.anchors, self.turn = pads, body, shapes, anchors, turns
        self.mu, self.dt = float(mu), float(dt)
        self.drives = []
        for anchor in self.anchors:
            d = px.PhysxDriveComponent(body)
            d.set_parent(anchor)
            body.entity.add_component(d)
            d.set_limit_twist(-np.inf, np.inf)  # SAPIEN limits it to a quarter turn by default
            d.set_limit_cone(np.pi, np.pi)
            d.set_drive_velocity_target(np.zeros(3), np.zeros(3))
            d.set_inv_mass_scales(*SOFT_MASS_SCALES)
            d.set_inv_inertia_scales(*SOFT_MASS_SCALES)
            self.drives.append(d)
        self.levers = [0.0] * len(pads)
        self.limits, self.last_levers = [None] * len(pads), [None] * len(pads)

    @classmethod
    def for_hand(cls, obj: ObjectModel, gripper: Gripper, body, hand: Hand, params: dict) -> "SoftFriction":
        """The hand's two pads on the object (its simulated parts, or its exact surface)."""
        pads = hand_pads(gripper, obj, surface=obj.simulated_as(EXACT_SURFACE) == "surface")
        # the drive's frame on the pad: x into the pad (the left pad's link x points inward)
        turns = [sapien.Pose(q=[0.0, 0.0, 0.0, 1.0]), sapien.Pose()]
        return cls(body, pads, hand.pad_shapes, hand.anchors, turns, params["friction"], params["dt"])

    def update(self, scene) -> None:
        force = [0.0] * len(self.pads)
        body = self.body
        for c in scene.get_contacts():
            b0, b1 = c.bodies
            if b0 is not body and b1 is not body:  # only the part's contacts with a pad's box
                continue
            s0, s1 = c.shapes
            k = next((i for i, sh in enumerate(self.shapes) if sh is s0 or sh is s1), -1)
            if k < 0:
                continue
            x = y = z = 0.0
            for pt in c.points:
                i, j, l = pt.impulse.tolist()
                x, y, z = x + i, y + j, z + l
            force[k] += math.sqrt(x * x + y * y + z * z) / self.dt
        part = self.body.entity.pose
        inv = part.inv()
        for k, (pad, anchor, drive) in enumerate(zip(self.pads, self.anchors, self.drives)):
            if force[k] == 0 and self.limits[k] == 0:
                continue  # still no contact: the drive, limited to nothing, stays as it was set
            part_from_pad = inv * anchor.entity_pose
            fr = friction(pad, to_matrix(part_from_pad), force[k], self.mu)
            self.levers[k] = fr.lever
            frame = sapien.Pose([0.0, *fr.center]) * self.turn[k]
            drive.set_pose_in_parent(frame)
            drive.set_pose_in_child(part_from_pad * frame)
            # SAPIEN 3.0.3 hands a drive's force limit to PhysX as an impulse per step (measured,
            # bench_anchors: a limit of mu N held a part past twice mu N; mu N dt slid it at mu N)
            limit = fr.slide * self.dt
            if limit != self.limits[k] or fr.lever != self.last_levers[k]:
                drive.set_drive_property_y(0.0, SOFT_DAMPING[0], limit)
                drive.set_drive_property_z(0.0, SOFT_DAMPING[0], limit)
                drive.set_drive_property_twist(0.0, SOFT_DAMPING[1], fr.twist * self.dt)
                self.limits[k], self.last_levers[k] = limit, fr.lever


def _frame(R: np.ndarray, c: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, c
    return T


class _World:
    """One trial's scene (a fresh PhysX scene of its own: SAPIEN's CPU scenes share nothing, so a
    world steps the same whichever worlds are alive beside it) and the handles the protocol's
    checks read."""

    def __init__(self, obj: ObjectModel, gripper: Gripper, pose: np.ndarray, width: float, params: dict, trial,
                 keep: bool):
        obj, g, T, p = apply(trial, obj, gripper, pose, width, params)
        # this gripper's iteration count for every body of the scene (PhysX solves a contact pair
        # at the larger of its two bodies' counts)
        p = dict(p, position_iterations=position_iterations(p, g.name))
        self.opened = open_width(g, width, p)
        W_g = world_from_gripper_start(g, width)
        self.scene = new_scene(p, pcm_for(p, g.name))
        self.body = add_object(self.scene, obj, W_g @ np.linalg.inv(T), p)
        self.ent = self.body.entity
        self.hand = build_hand(self.scene, g, W_g, self.opened, p)
        self.finger_of = _finger_index(self.hand)
        names = [j.name for j in self.hand.articulation.active_joints]
        self.finger_dofs = [names.index(j.name) for j in self.hand.fingers]
        #: the finger drives' start targets as PhysX holds them (float32)
        self.start_q = [float(j.get_drive_target()[0]) for j in self.hand.fingers]
        self.palm = self.hand.links["palm"].entity
        self.gravity = False
        self.fingers_closed = False
        self.soft = SoftFriction.for_hand(obj, g, self.body, self.hand, p) if self.hand.anchors else None
        self.shown = [n for n in self.hand.links if n == "palm" or n.startswith(("left", "right"))] if keep else []
        self.shown_entities = [self.hand.links[n].entity for n in self.shown]

    def boxes(self) -> list:
        """Each shown link's boxes, (half size, pose [x y z qw qx qy qz]) in its frame."""
        return [[(np.asarray(sh.half_size), np.concatenate([sh.local_pose.p, sh.local_pose.q]))
                 for sh in self.hand.links[n].get_collision_shapes()] for n in self.shown]

    def com_local(self) -> np.ndarray:
        return np.asarray(self.body.cmass_local_pose.p, dtype=np.float64)


def simulate_batch(obj: ObjectModel, gripper: Gripper, poses: np.ndarray, widths: np.ndarray, params: dict,
                   protocol: dict, trials: list | None = None, workers: int = 1,
                   keep_trajectory: bool = False) -> list[Outcome]:
    """Every grasp (each in its trial, :class:`~..robust.Trial`; nominal without) as one world,
    judged by the protocol's :class:`~..protocol.BatchRun` at the same steps as every engine.
    Each world is a PhysX scene of its own; the worlds run in groups of :data:`GROUP`, the
    groups in ``workers`` processes. The outcomes do not depend on ``workers`` or on the group
    around a world. ``keep_trajectory`` also returns each world's states (for recordings)."""
    n = len(poses)
    if n == 0:
        return []
    trials = list(trials) if trials is not None else [NOMINAL] * n
    tasks = [(np.asarray(poses[i:i + GROUP]), np.asarray(widths[i:i + GROUP]), trials[i:i + GROUP])
             for i in range(0, n, GROUP)]
    workers = min(max(1, int(workers)), len(tasks))
    job = functools.partial(_run_group, obj, gripper, params=params, protocol=protocol, keep=keep_trajectory)
    if workers <= 1:
        groups = [job(t) for t in tasks]
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("fork")) as ex:
            # a group takes 0.5-3 s, far above the cost of handing it over; one group per task
            # keeps the workers busy to the end of a job
            groups = list(ex.map(job, tasks, chunksize=1))
    return [o for g in groups for o in g]


#: worlds stepped together in one process (one BatchRun): the protocol's checks are vectorised
#: over them, and a process holds this many scenes at once
GROUP = 8


def _run_group(obj: ObjectModel, gripper: Gripper, task: tuple, params: dict, protocol: dict,
               keep: bool) -> list[Outcome]:
    poses, widths, trials = task
    n = len(poses)
    dt, every = float(params["dt"]), max(1, int(params["check_every"]))
    worlds = [_World(obj, gripper, poses[i], float(widths[i]), params, trials[i], keep) for i in range(n)]
    w0 = worlds[0]
    drive = w0.hand.model.finger_drive  # the gains the finger drives were built with (hand.py)
    com0 = w0.com_local()
    # the shape simulated: a surface object's radius from its surface, not from its parts
    shape = obj.simulated_mesh()[0] if obj.simulated_as(EXACT_SURFACE) == "surface" else np.concatenate(obj.hulls)
    obj_radius = float(np.linalg.norm(np.asarray(shape) - com0, axis=1).max())
    run = BatchRun(gripper, params, protocol, dt, every, np.array([w.start_q for w in worlds]),
                   (float(drive.stiffness), float(drive.damping)),
                   np.array([w.hand.model.finger_drive.force_limit for w in worlds]), obj_radius)
    # per move step, only the virtual joints whose target ever changes are set (the others keep 0)
    moving = [k for k, name in enumerate(VIRTUAL) if np.any(run.moves[:, k] != 0)]
    traj = [{"object": [], "links": [], "phase": [], "time": [], "force": [], "link_names": w.shown,
             "link_boxes": w.boxes()} for w in worlds] if keep else None
    first = True
    while run.running.any():
        ids = np.flatnonzero(run.running)
        fingers, hand_targets, gravity = run.chunk(ids)
        m = len(ids)
        speed, spin = np.zeros((m, every)), np.zeros((m, every))
        finite = np.ones((m, every), dtype=bool)
        deep0 = np.zeros(m)
        states = [[] for _ in range(m)] if keep else None
        contacts = []
        for r, w in enumerate(ids):
            world = worlds[w]
            closing = bool(run.closing[w])
            if bool(gravity[r]) and not world.gravity:
                world.body.set_disable_gravity(False)
                world.gravity = True
            if not closing and not world.fingers_closed:
                for j in world.hand.fingers:
                    j.set_drive_target(float(fingers[r, 0, 0]))
                world.fingers_closed = True
            virtual = [(world.hand.virtual[VIRTUAL[k]], k) for k in moving] if not closing else []
            body, ent, scene = world.body, world.ent, world.scene
            for k in range(every):
                if closing:
                    for j, t in zip(world.hand.fingers, fingers[r, k]):
                        j.set_drive_target(float(t))
                for j, v in virtual:
                    j.set_drive_target(float(hand_targets[r, k, v]))
                if world.soft is not None:
                    world.soft.update(scene)
                scene.step()
                pose = ent.pose
                p, q = pose.p.tolist(), pose.q.tolist()  # Python floats: cheaper than numpy scalars here
                vx, vy, vz = body.linear_velocity.tolist()
                wx, wy, wz = body.angular_velocity.tolist()
                s_ = math.sqrt(vx * vx + vy * vy + vz * vz)
                w_ = math.sqrt(wx * wx + wy * wy + wz * wz)
                speed[r, k], spin[r, k] = s_, w_
                if keep:
                    states[r].append((np.array(p + q, dtype=np.float64),
                                      np.stack([np.concatenate([e.pose.p, e.pose.q]) for e in world.shown_entities])
                                      .astype(np.float64)))
                if first and k == 0:
                    # a start inside the part is a collision, whatever its depth and whatever the
                    # first step made of it: the protocol looks at it before the instability
                    # bounds (PhysX has contacts once a step has run)
                    deep0[r] = _contacts(scene, body, world.finger_of, dt)[2]
                    if deep0[r] < -params["penetration_tolerance"]:
                        break
                # a non-finite position, orientation or velocity makes the sum non-finite; the
                # protocol ends the world at its first step out of bounds
                if not math.isfinite(sum(p) + sum(q) + s_ + w_) or s_ > params["max_speed"]:
                    finite[r, k] = math.isfinite(sum(p) + sum(q) + s_ + w_)
                    speed[r, k + 1:] = np.nan
                    finite[r, k + 1:] = False
                    break
            contacts.append(_contacts(scene, body, world.finger_of, dt))
        if first:
            run.initial(ids, deep0)
            first = False
        run.motion(ids, speed, spin, finite)
        art_q = [worlds[w].hand.articulation.qpos for w in ids]
        art_qd = [worlds[w].hand.articulation.qvel for w in ids]
        dofs = [worlds[w].finger_dofs for w in ids]
        check = Check(
            touching=np.array([c[0] for c in contacts], dtype=bool).reshape(m, 2),
            force=np.array([c[1] for c in contacts]), deepest=np.array([c[2] for c in contacts]),
            any_contact=np.array([c[3] for c in contacts], dtype=bool),
            finger_q=np.array([q[d] for q, d in zip(art_q, dofs)], dtype=np.float64),
            finger_qd=np.array([q[d] for q, d in zip(art_qd, dofs)], dtype=np.float64),
            world_from_palm=np.stack([to_matrix(worlds[w].palm.pose) for w in ids]),
            world_from_object=np.stack([to_matrix(worlds[w].ent.pose) for w in ids]),
            com=np.stack([_com_world(worlds[w].body) for w in ids]),
            com_velocity=np.array([worlds[w].body.linear_velocity for w in ids], dtype=np.float64))
        s = run.step + every - 1
        run.check(ids, check)
        if keep:
            for r, w in enumerate(ids):
                t = traj[w]
                for k, (obj_pose, links) in enumerate(states[r]):
                    t["object"].append(obj_pose)
                    t["links"].append(links)
                    t["phase"].append(run.phase_at(int(w), s - every + 1 + k))
                    t["time"].append((s - every + 2 + k) * dt)
                t["force"].append((s * dt, float(check.force[r])))
    outcomes = run.outcomes()
    if keep:
        for o, t in zip(outcomes, traj):
            o.trajectory = {k: (v if k in ("link_names", "link_boxes") else np.asarray(v)) for k, v in t.items()}
    return outcomes


def simulate(obj: ObjectModel, gripper: Gripper, object_from_gripper: np.ndarray, width: float,
             params: dict, protocol: dict, keep_trajectory: bool = False, trial=None) -> Outcome:
    """One grasp (a batch of one world: :func:`simulate_batch`)."""
    return simulate_batch(obj, gripper, np.asarray(object_from_gripper)[None], np.array([float(width)]), params,
                          protocol, trials=None if trial is None else [trial], keep_trajectory=keep_trajectory)[0]


def _com_world(body) -> np.ndarray:
    """The object's centre of mass (the part's, as add_object set it) in the world frame."""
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
