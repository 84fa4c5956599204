"""GRASPA reader: the Simox Panda hand frame -> our gripper frame, checked on the model and the data."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh

from conftest import require_validation
from graspfactory.dataset import graspa


def test_auroc_hand_computed():
    # positives 0.9, 0.5; negatives 0.5, 0.1: pairs 1 + 1 + 0.5 (tie) + 1 = 3.5 of 4
    assert graspa.auroc([0.9, 0.5, 0.5, 0.1], [1, 1, 0, 0]) == pytest.approx(0.875)
    assert graspa.auroc([0.1, 0.2, 0.8, 0.9], [1, 1, 0, 0]) == 0.0
    assert graspa.auroc([1, 1, 1, 1], [1, 0, 1, 0]) == 0.5  # all tied
    assert graspa.auroc([np.nan, 0.3, 0.2], [0, 1, 0]) == 1.0  # NaN scores dropped
    assert np.isnan(graspa.auroc([0.3, 0.2], [1, 1]))  # one class only


def _simox():
    return ET.parse(require_validation("graspa", "gripper", "panda_gripper_8_contacts.xml")).getroot()


def _translation_mm(node) -> np.ndarray:
    t = node.find("Transform/Translation")
    return np.array([float(t.attrib[k]) for k in "xyz"])


def _gripper_from_simox_root() -> np.ndarray:
    """inv(root_from_tcp @ tcp_from_gripper), in metres."""
    root_from_tcp = np.eye(4)
    root_from_tcp[2, 3] = graspa.SIMOX_TCP_Z_MM * 1e-3
    return np.linalg.inv(root_from_tcp @ graspa.simox_tcp_from_gripper())


@pytest.mark.validation
def test_simox_tcp_maps_onto_our_tcp(panda):
    nodes = {n.attrib["name"]: n for n in _simox().findall("RobotNode")}
    tcp_mm = _translation_mm(nodes["panda_tcp"])
    assert nodes["panda_tcp"].find("Transform/rollpitchyaw") is None  # a pure translation
    np.testing.assert_allclose(tcp_mm, [0, 0, graspa.SIMOX_TCP_Z_MM])
    p = _gripper_from_simox_root() @ np.append(tcp_mm * 1e-3, 1.0)
    assert abs(p[2] - float(panda.tcp_z(panda.max_width))) < 0.002  # within 2 mm of our TCP (1.6 mm)
    # and inside our pads
    half = 0.5 * panda.spec["pad"]["length"]
    assert abs(p[2] - float(panda.tcp_z(panda.max_width))) < half


@pytest.mark.validation
def test_simox_fingers_close_along_our_x(panda):
    G = _gripper_from_simox_root()
    fingers = [n for n in _simox().findall("RobotNode") if n.attrib["name"].startswith("hand_finger_")]
    assert len(fingers) == 8
    for n in fingers:
        origin = _translation_mm(n) * 1e-3
        d = n.find("Joint/TranslationDirection")
        direction = np.array([float(d.attrib[k]) for k in "xyz"])
        rpy = n.find("Transform/rollpitchyaw")
        yaw = float(rpy.attrib["yaw"]) if rpy is not None else 0.0
        assert rpy is None or (float(rpy.attrib["roll"]) == 0 and float(rpy.attrib["pitch"]) == 0)
        c, s = np.cos(np.radians(yaw)), np.sin(np.radians(yaw))
        direction = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ direction  # in the root frame
        o = G @ np.append(origin, 1.0)
        v = G[:3, :3] @ direction
        # the finger joint sits at half the stroke on our x axis, at our finger base height
        assert abs(abs(o[0]) - 0.5 * panda.max_width) < 1e-9 and abs(o[1]) < 1e-9
        assert abs(o[2] - panda.spec["finger"]["base_z"]) < 1e-9
        # and closes along our x, towards the axis
        np.testing.assert_allclose(np.abs(v), [1, 0, 0], atol=1e-12)
        assert np.sign(v[0]) == -np.sign(o[0])
        lim = n.find("Joint/Limits")
        assert float(lim.attrib["hi"]) * 1e-3 == pytest.approx(0.5 * panda.max_width)


def _wrl_points(path) -> np.ndarray:
    text = path.read_text()
    blocks = re.findall(r"point\s*\[([^\]]*)\]", text)
    vals = [float(x) for b in blocks for x in re.split(r"[\s,]+", b.strip()) if x]
    return np.array(vals).reshape(-1, 3)


@pytest.mark.validation
def test_simox_hand_body_matches_our_palm(panda):
    pts = _wrl_points(require_validation("graspa", "gripper", "iv_8contacts", "hand.wrl"))  # metres, root frame
    G = _gripper_from_simox_root()
    ours = pts @ G[:3, :3].T + G[:3, 3]
    # our palm is boxes fitted to Franka's collision mesh of the hand; their bounds are that mesh's
    c = np.array([b["center"] for b in panda.spec["palm"]])
    h = 0.5 * np.array([b["size"] for b in panda.spec["palm"]])
    lo, hi = (c - h).min(0), (c + h).max(0)
    np.testing.assert_allclose(ours.min(0), lo, atol=0.002)
    np.testing.assert_allclose(ours.max(0), hi, atol=0.002)
    # Simox's own model of the hand lies inside those boxes (to 1 mm) and fills them near the
    # fingers: the hand tapers there to y +-19.3 mm, and the top box keeps that within 2 mm
    inside = (np.abs(ours[:, None, :] - c[None]) <= h[None] + 0.001).all(-1).any(-1)
    assert inside.all()
    top = int(np.argmax(c[:, 2]))
    near = ours[ours[:, 2] >= c[top, 2] - h[top, 2]]
    assert abs(np.abs(near[:, 1]).max() - h[top, 1]) < 0.002
    # a frame without the quarter turn puts the 204 mm hand body across our y
    wrong = pts @ graspa._rz(0.0)[:3, :3].T
    assert not np.allclose(wrong.max(0), hi, atol=0.002)


@pytest.mark.validation
def test_reads_every_run():
    root = require_validation("graspa")
    g = graspa.read_graspa(root)
    assert len(g) == 295 and int(g.grasped.sum()) == 194  # the folder's README: 194 of 295 lifted
    counts = {p: int((g.planner == p).sum()) for p in set(g.planner)}
    assert counts == {"panda-dexnet": 100, "panda-gpd": 100, "panda-graspnet-1": 95}
    assert np.all(np.isfinite(g.computed_quality[g.planner != "panda-dexnet"]) == False)  # noqa: E712
    assert np.all((g.stability >= 0) & (g.stability <= 1))
    R = g.object_from_gripper[:, :3, :3]
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-3)
    assert set(g.object_name) <= set(graspa.YCB_MASS_KG)
    for name in set(g.object_name):
        assert graspa.mesh_path(root, name).exists()


def _between_rates(root, panda, tcp_from_gripper):
    g = graspa.read_graspa(root, tcp_from_gripper)
    meets, fits = np.zeros(len(g), bool), np.zeros(len(g), bool)
    tcp_z = float(panda.tcp_z(panda.max_width))
    for name in sorted(set(g.object_name)):
        s = g.object_name == name
        mesh = trimesh.load(graspa.mesh_path(root, name), force="mesh")
        meets[s] = graspa.closing_line_meets(mesh, g.object_from_gripper[s], tcp_z, 0.5 * panda.max_width)
        fits[s] = graspa.fits_between_open_pads(np.asarray(mesh.vertices), g.object_from_gripper[s], panda)
    return meets[g.grasped].mean(), fits[g.grasped].mean()


@pytest.mark.validation
def test_lifted_grasps_hold_the_object_between_our_pads(panda):
    """The real robot lifted these: in our frame the closing line through the TCP must meet the
    object, and the object must lie between the open pads, for a clear majority; a wrong hand
    frame (no quarter turn, or the pose read as the flange's instead of the TCP's) must not."""
    root = require_validation("graspa")
    meets, fits = _between_rates(root, panda, graspa.simox_tcp_from_gripper())
    assert meets >= 0.75 and fits >= 0.65  # measured 0.81 and 0.72
    _, fits_no_turn = _between_rates(root, panda, graspa.simox_tcp_from_gripper(yaw_deg=0.0))
    assert fits_no_turn <= 0.3 and fits - fits_no_turn >= 0.3  # measured 0.16
    meets_flange, _ = _between_rates(root, panda, graspa.simox_tcp_from_gripper(tcp_z_mm=0.0))
    assert meets_flange <= 0.3  # measured 0.10


def _pose_at(tcp_xyz, panda) -> np.ndarray:
    """A gripper pose whose TCP is at ``tcp_xyz``, approach -z (from above), fingers along x."""
    T = np.diag([1.0, -1.0, -1.0, 1.0])
    T[:3, 3] = np.asarray(tcp_xyz) - T[:3, 2] * float(panda.tcp_z(panda.max_width))
    return T


def test_geometric_tests_on_boxes(panda):
    tcp_z, half = float(panda.tcp_z(panda.max_width)), 0.5 * panda.max_width
    box = trimesh.creation.box((0.06, 0.03, 0.05))  # 60 mm across the closing direction
    wide = trimesh.creation.box((0.10, 0.03, 0.05))  # wider than the 80 mm stroke
    poses = np.stack([_pose_at([0, 0, 0], panda), _pose_at([0, 0.05, 0], panda), _pose_at([0, 0, 0.06], panda)])
    # centred: the line meets it; 5 cm off along y or 6 cm above the box: it does not
    assert graspa.closing_line_meets(box, poses, tcp_z, half).tolist() == [True, False, False]
    pts, _ = trimesh.sample.sample_surface(box, 4000, seed=0)
    wide_pts, _ = trimesh.sample.sample_surface(wide, 4000, seed=0)
    assert graspa.fits_between_open_pads(pts, poses[:1], panda).tolist() == [True]
    assert graspa.fits_between_open_pads(wide_pts, poses[:1], panda).tolist() == [False]
    # the wide box still meets the closing line: the two tests differ there
    assert graspa.closing_line_meets(wide, poses[:1], tcp_z, half).tolist() == [True]


@pytest.mark.validation
def test_each_object_rests_on_its_table_plane():
    """The table under each object of every layout, in the object's frame: the layout's up axis,
    through the object's lowest point. Back in the layout frame it is horizontal, at most a few
    millimetres from the printed table (z = 0), and every vertex is on or above it."""
    root = require_validation("graspa")
    g = graspa.read_graspa(root)
    assert g.layout_from_object.shape == (len(g), 4, 4)
    seen = set()
    for i in range(len(g)):
        key = (int(g.layout[i]), str(g.object_name[i]))
        if key in seen:
            continue
        seen.add(key)
        T = g.layout_from_object[i]
        assert np.array_equal(T, graspa.read_layout(root / "scenes" / f"layout_{key[0]}.xml")[key[1]])
        v = np.asarray(trimesh.load(graspa.mesh_path(root, key[1]), force="mesh").vertices)
        plane = graspa.table_plane(T, v)
        height = v @ plane[:3] - plane[3]
        z = (v @ T[:3, :3].T + T[:3, 3])[:, 2]  # the same heights, measured in the layout frame
        np.testing.assert_allclose(height, z - z.min(), atol=2e-5)  # its rotations: three decimals
        assert abs(z.min()) < 0.005, key
    assert len(seen) == 22  # (layout, object) pairs with runs
