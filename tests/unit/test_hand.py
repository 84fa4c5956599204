"""The hand's description (``physics/hand.py``): it is the collide stage's boxes at any opening, and
each engine builds what it says (a description changed on purpose changes the built hand)."""

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from conftest import box_corners, box_model, collide_corners, face_grasp
from graspfactory.physics.hand import TILE_OVERLAP, VIRTUAL_MASS, Box, hand_model, pad_tiles, tiled


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return load_config()["evaluate"]


def _motion(joint, q: float) -> np.ndarray:
    T = np.eye(4)
    if joint.type == "prismatic":
        T[:3, 3] = np.asarray(joint.axis, dtype=np.float64) * q
    elif joint.type == "revolute":
        T[:3, :3] = Rotation.from_rotvec(np.asarray(joint.axis, dtype=np.float64) * q).as_matrix()
    return T


def link_frames(desc) -> dict:
    """Each link's frame at the description's start, in the gripper base's (the palm's) frame."""
    frames = {}
    for lk in desc.links:
        if lk.name == "palm":
            frames["palm"] = np.eye(4)
        elif lk.parent in frames:
            frames[lk.name] = frames[lk.parent] @ lk.joint.frame @ _motion(lk.joint, desc.start.get(lk.name, 0.0))
    return frames


def described_boxes(desc) -> np.ndarray:
    """Every box of the description at its start, as sorted corners in the gripper frame."""
    frames = link_frames(desc)
    out = []
    for lk in desc.links:
        for b in lk.boxes:
            T = frames[lk.name]
            R = T[:3, :3] @ (np.eye(3) if b.rotation is None else b.rotation)
            out.append(box_corners(T[:3, :3] @ b.center + T[:3, 3], 2 * np.asarray(b.half), R))
    return np.stack(sorted(out, key=lambda b: tuple(np.round(b.mean(axis=0), 6))))


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_the_description_is_the_collide_stage_s_boxes(grip, params, request):
    """Open to a width, the described hand has the boxes ``collide`` checked at that width: the
    palm, the pads and what moves with them, and the 2F-85's real cranks turned to the driver angle."""
    g = request.getfixturevalue(grip)
    for width in (0.01, 0.045, g.max_width):
        np.testing.assert_allclose(described_boxes(hand_model(g, width, params)), collide_corners(g, width), atol=2e-6)


@pytest.mark.parametrize("tiles", [(1, 1), (2, 1), (3, 3), (4, 6)])
def test_tiles_fill_the_pad_box_and_overlap_at_the_seams(tiles, panda, robotiq, params):
    """A pad's tiles (``pad_tiles``): the count asked for, each as thick as the pad; their union is
    the pad box (every point of the box is in a tile, no tile reaches out of it); each inner seam
    is covered TILE_OVERLAP of a cell deep on both sides. The default is the pad as one box, and
    params from before the setting read as that."""
    box = Box(np.array([0.003, 0.0, 0.0]), np.array([0.003, 0.01, 0.02]))
    out = tiled(box, tiles)
    assert len(out) == tiles[0] * tiles[1]
    lo = np.min([b.center - b.half for b in out], axis=0)
    hi = np.max([b.center + b.half for b in out], axis=0)
    np.testing.assert_allclose(lo, box.center - box.half, atol=1e-15)
    np.testing.assert_allclose(hi, box.center + box.half, atol=1e-15)
    assert all(b.half[0] == box.half[0] and b.center[0] == box.center[0] for b in out)
    pts = box.center + (np.random.default_rng(0).random((2000, 3)) * 2 - 1) * box.half
    inside = lambda p, b: np.all(np.abs(p - b.center) <= b.half + 1e-15, axis=-1)  # noqa: E731
    assert np.all(np.any([inside(pts, b) for b in out], axis=0))
    for axis, n in ((1, tiles[0]), (2, tiles[1])):
        cell = 2 * box.half[axis] / n
        for k in range(1, n):  # an inner seam: covered from both sides
            seam = box.center[axis] - box.half[axis] + k * cell
            assert any(b.center[axis] + b.half[axis] >= seam + TILE_OVERLAP * cell - 1e-12 for b in out)
            assert any(b.center[axis] - b.half[axis] <= seam - TILE_OVERLAP * cell + 1e-12 for b in out)
    for g in (panda, robotiq):
        assert pad_tiles(params, g) == (1, 1) == pad_tiles({}, g)
        pad = "left_finger" if g.spec["kinematics"]["type"] == "prismatic" else "left_pad"
        one = hand_model(g, 0.05, params).link(pad).boxes
        many = hand_model(g, 0.05, {**params, "pad_tiles": {g.name: list(tiles)}}).link(pad).boxes
        assert len(many) == len(one) - 1 + tiles[0] * tiles[1]
        rest = many[len(many) - len(one) + 1:]  # the boxes behind the pad, as they were
        assert all(np.array_equal(a.center, b.center) and np.array_equal(a.half, b.half) for a, b in zip(rest, one[1:]))


def test_masses_couplings_and_start(panda, robotiq, params):
    """The hand weighs the spec's mass and its finger links; a four-bar's pads turn against their
    drivers, its cranks with them, the right side with the left; the start obeys the couplings."""
    for g in (panda, robotiq):
        desc = hand_model(g, 0.05, params)
        fingers = desc.mass - 6 * VIRTUAL_MASS - float(g.spec["mass"])
        assert 0.02 < fingers < 0.3
        assert [lk.name for lk in desc.links[:7]] == ["v_x", "v_y", "v_z", "v_yaw", "v_roll", "v_pitch", "palm"]
        for c in desc.couplings:
            assert desc.start[c.joint] == pytest.approx(c.ratio * desc.start[c.follows])
    pairs = {(c.joint, c.follows, c.ratio) for c in hand_model(robotiq, 0.05, params).couplings}
    assert pairs == {("left_pad", "left_driver", -1.0), ("right_pad", "right_driver", -1.0),
                     ("right_driver", "left_driver", 1.0)} | {
        (f"{s}_{n}", f"{s}_driver", 1.0) for s in ("left", "right") for n in robotiq.crank_names}
    assert {(c.joint, c.follows, c.ratio) for c in hand_model(panda, 0.05, params).couplings} == {
        ("right_finger", "left_finger", 1.0)}
    # a four-bar driver's torque limit is the grip force at the bar's lever at the opening
    assert hand_model(robotiq, 0.02, params).finger_drive.force_limit != hand_model(robotiq, 0.08, params).finger_drive.force_limit


def tweaked(desc):
    """The description with every number an engine must take from it changed: each link's mass,
    inertia, armature and first box, and the drives' gains."""
    links = []
    for i, lk in enumerate(desc.links):
        boxes = tuple(dataclasses.replace(b, half=np.asarray(b.half) * 1.1) if k == 0 else b for k, b in enumerate(lk.boxes))
        arm = None if lk.joint.armature is None else lk.joint.armature * 3 + 1e-4
        links.append(dataclasses.replace(lk, mass=lk.mass + 0.001 * (i + 1), inertia=(2e-5, 3e-5, 4e-5), boxes=boxes,
                                         joint=dataclasses.replace(lk.joint, armature=arm)))
    drive = desc.finger_drive
    return dataclasses.replace(desc, links=tuple(links), finger_drive=dataclasses.replace(
        drive, stiffness=drive.stiffness * 2, damping=drive.damping * 3, force_limit=drive.force_limit * 1.5))


def _pose_matrix(pose) -> np.ndarray:
    from graspfactory.physics.engines.sapien import to_matrix

    return to_matrix(pose)


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
@pytest.mark.parametrize("change", [False, True, "tiles"])
def test_sapien_builds_the_description(grip, change, params, request, monkeypatch):
    """SAPIEN's articulation has each link's mass, inertia and boxes, each joint's limits and
    armature, the drives and the couplings of the description, also of one changed on purpose and
    of one with tiled pads (``pad_tiles``)."""
    pytest.importorskip("sapien")
    from graspfactory.physics.engines import sapien as engine

    g = request.getfixturevalue(grip)
    width = 0.05
    if change == "tiles":
        params = {**params, "pad_tiles": {g.name: [3, 2]}}
    desc = hand_model(g, width, params)
    if change is True:
        desc = tweaked(desc)
        monkeypatch.setattr(engine, "hand_model", lambda *a: desc)
    scene = engine.new_scene(params, engine.pcm_for(params, g.name))
    hand = engine.build_hand(scene, g, np.eye(4), width, params)
    links = {lk.name: lk for lk in hand.articulation.links}
    joints = {j.name: j for j in hand.articulation.joints}
    assert set(links) == {"root"} | {lk.name for lk in desc.links}
    mass = 0.0
    for lk in desc.links:
        built = links[lk.name]
        assert built.mass == pytest.approx(lk.mass, rel=1e-6)
        np.testing.assert_allclose(built.inertia, lk.inertia, rtol=1e-6)
        mass += built.mass
        shapes = built.get_collision_shapes()
        assert len(shapes) == len(lk.boxes)
        for sh, b in zip(shapes, lk.boxes):
            np.testing.assert_allclose(sh.half_size, b.half, rtol=1e-6)
            T = _pose_matrix(sh.local_pose)
            np.testing.assert_allclose(T[:3, 3], b.center, atol=1e-7)
            np.testing.assert_allclose(T[:3, :3], np.eye(3) if b.rotation is None else b.rotation, atol=1e-6)
        j = joints[lk.name]
        if lk.joint.limits is not None:
            np.testing.assert_allclose(j.limits, [lk.joint.limits], rtol=1e-6)
        if lk.joint.armature is not None:
            assert j.armature[0] == pytest.approx(lk.joint.armature, rel=1e-6)
    assert mass == pytest.approx(desc.mass, rel=1e-6)
    for drive in (desc.hand_drive, desc.finger_drive):
        for name in drive.joints:
            assert (joints[name].stiffness, joints[name].damping) == pytest.approx((drive.stiffness, drive.damping), rel=1e-6)
    for name in desc.finger_drive.joints:
        assert joints[name].force_limit == pytest.approx(desc.finger_drive.force_limit, rel=1e-6)
    if change is not True:  # the start: the described boxes, where the palm is
        boxes = []
        for lk in hand.links.values():
            for sh in lk.get_collision_shapes():
                T = _pose_matrix(lk.entity_pose * sh.local_pose)
                boxes.append(box_corners(T[:3, 3], 2 * np.asarray(sh.half_size, dtype=np.float64), T[:3, :3]))
        boxes = np.stack(sorted(boxes, key=lambda b: tuple(np.round(b.mean(axis=0), 6))))
        np.testing.assert_allclose(boxes, described_boxes(desc), atol=2e-6)
    # the couplings hold while the fingers close (the tendons are there)
    for j in hand.fingers:
        j.set_drive_target(0.5 * float(j.get_drive_target()[0]))
    for _ in range(120):
        scene.step()
    active = [j.name for j in hand.articulation.active_joints]
    q = dict(zip(active, np.asarray(hand.articulation.qpos, dtype=np.float64)))
    assert q[desc.finger_drive.joints[0]] < 0.9 * desc.start[desc.finger_drive.joints[0]]  # it moved
    for c in desc.couplings:
        assert q[c.joint] == pytest.approx(c.ratio * q[c.follows], abs=2e-3), c


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
@pytest.mark.parametrize("change", [False, True, "tiles"])
def test_mujoco_builds_the_description(grip, change, params, request, monkeypatch):
    """MuJoCo's model has each link's mass, inertia and boxes, each joint's axis, limits and
    armature, the drives and the couplings of the description, also of one changed on purpose and
    of one with tiled pads; and each world starts as the description does at its opening."""
    mujoco = pytest.importorskip("mujoco")
    from graspfactory.physics.engines import mujoco as engine

    g = request.getfixturevalue(grip)
    if change == "tiles":
        params = {**params, "pad_tiles": {g.name: [3, 2]}}
    desc = hand_model(g, g.max_width, params)
    if change is True:
        desc = tweaked(desc)
        monkeypatch.setattr(engine, "hand_model", lambda *a: desc)
    widths = np.array([0.01, 0.045, g.max_width - 0.01])
    st = engine.setup(box_model(), g, np.stack([face_grasp(g, w) for w in widths]), widths, params, None)
    m = st.model
    arm = engine.settings(params)["hand_armature"]
    ids = lambda t, n: mujoco.mj_name2id(m, t, n)  # noqa: E731
    mass = 0.0
    for lk in desc.links:
        b = ids(mujoco.mjtObj.mjOBJ_BODY, lk.name)
        assert b >= 0 and m.body_mass[b] == pytest.approx(lk.mass, rel=1e-12)
        np.testing.assert_allclose(m.body_inertia[b], lk.inertia, rtol=1e-12)
        mass += m.body_mass[b]
        geoms = [k for k in range(m.ngeom) if m.geom_bodyid[k] == b]
        assert len(geoms) == len(lk.boxes)
        for k, box in zip(geoms, lk.boxes):
            np.testing.assert_allclose(m.geom_size[k], box.half, rtol=1e-12)
            np.testing.assert_allclose(m.geom_pos[k], box.center, atol=1e-12)
            R = np.eye(3) if box.rotation is None else box.rotation
            np.testing.assert_allclose(Rotation.from_quat(m.geom_quat[k][[1, 2, 3, 0]]).as_matrix(), R, atol=1e-9)
        if lk.joint.type == "fixed":
            assert m.body_jntnum[b] == 0
            continue
        j = ids(mujoco.mjtObj.mjOBJ_JOINT, lk.name)
        np.testing.assert_allclose(m.jnt_axis[j], lk.joint.axis, atol=1e-12)
        assert bool(m.jnt_limited[j]) == (lk.joint.limits is not None)
        if lk.joint.limits is not None:
            np.testing.assert_allclose(m.jnt_range[j], lk.joint.limits, rtol=1e-12)
        assert m.dof_armature[m.jnt_dofadr[j]] == pytest.approx(arm if lk.joint.armature is None else lk.joint.armature)
    assert mass == pytest.approx(desc.mass, rel=1e-12)
    assert sorted((mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.eq_obj1id[e])),
                   mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.eq_obj2id[e])), float(m.eq_data[e, 1]))
                  for e in range(m.neq)) == sorted((c.joint, c.follows, c.ratio) for c in desc.couplings)
    for drive in (desc.hand_drive, desc.finger_drive):
        for name in drive.joints:
            a = [k for k in range(m.nu) if m.actuator_trnid[k, 0] == ids(mujoco.mjtObj.mjOBJ_JOINT, name)]
            assert len(a) == 1
            assert (m.actuator_gainprm[a[0], 0], -m.actuator_biasprm[a[0], 2]) == pytest.approx((drive.stiffness, drive.damping))
            if drive.force_limit is None:
                assert not m.actuator_forcelimited[a[0]]
            else:
                np.testing.assert_allclose(m.actuator_forcerange[a[0]], [-drive.force_limit, drive.force_limit])
    if change:
        return
    # each world's start (its palm's offset and its joints) is the description at its opening
    d, lay = mujoco.MjData(m), st.layout
    for i, w in enumerate(widths):
        d.qpos[:] = st.qpos[i]
        m.body_pos[lay.palm_body] = st.palm_pos[i]
        mujoco.mj_forward(m, d)
        P = np.eye(4)
        P[:3, :3], P[:3, 3] = d.xmat[lay.palm_body].reshape(3, 3), d.xpos[lay.palm_body]
        boxes = []
        for k in range(m.ngeom):
            if m.geom_contype[k] != 1:  # the hand's geoms
                continue
            T = np.linalg.inv(P) @ np.vstack([np.hstack([d.geom_xmat[k].reshape(3, 3), d.geom_xpos[k][:, None]]), [0, 0, 0, 1]])
            boxes.append(box_corners(T[:3, 3], 2 * m.geom_size[k], T[:3, :3]))
        boxes = np.stack(sorted(boxes, key=lambda b: tuple(np.round(b.mean(axis=0), 6))))
        opened = min(w + 2 * params["open_clearance"], g.max_width)
        np.testing.assert_allclose(boxes, described_boxes(hand_model(g, opened, params)), atol=2e-6)
