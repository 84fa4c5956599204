import shutil

import numpy as np
import pytest
import yaml

from conftest import GRIPPERS
from graspfactory.grippers import gripper_dirs, load_gripper


@pytest.mark.parametrize("folder", gripper_dirs(GRIPPERS), ids=lambda p: p.name)
def test_every_gripper_folder_is_valid(folder):
    g = load_gripper(folder)
    assert (folder / "README.md").is_file(), "each gripper needs a README deriving its numbers"
    assert g.max_width > g.min_width >= 0
    for w in np.linspace(g.min_width, g.max_width, 7):
        boxes = {b.name: b for b in g.collision_boxes(w)}
        # pads' inner faces at +-w/2 on the closing axis (x), centred on the TCP depth
        assert boxes["left_pad"].center[0] + boxes["left_pad"].size[0] / 2 == pytest.approx(-w / 2)
        assert boxes["right_pad"].center[0] - boxes["right_pad"].size[0] / 2 == pytest.approx(w / 2)
        assert boxes["right_pad"].center[2] == pytest.approx(float(g.tcp_z(w)))
        assert all(np.all(b.size > 0) for b in boxes.values())


def test_panda_numbers(panda):
    assert panda.max_width == pytest.approx(0.08)
    assert float(panda.tcp_z(0.03)) == pytest.approx(0.1034)
    tip = max(b.center[2] + b.size[2] / 2 for b in panda.collision_boxes(0.08) if "pad" in b.name)
    assert tip == pytest.approx(0.1122, abs=1e-3)  # fingertips 112.2 mm from the hand frame


def test_robotiq_four_bar(robotiq):
    # pads rise as they close: ~130 mm open, ~144 mm closed
    assert float(robotiq.tcp_z(0.085)) == pytest.approx(0.130, abs=1e-3)
    assert float(robotiq.tcp_z(0.0)) == pytest.approx(0.144, abs=1e-3)
    w = np.linspace(0.002, 0.085, 20)
    assert np.allclose(robotiq.width_at(robotiq.driver_angle(w)), w, atol=1e-9)
    # the pads move on a circle: they rise as they close until the bar stands upright
    # (q = pi/2 - phi, about 6 mm), then dip by a fraction of a millimetre
    k = robotiq.spec["kinematics"]
    q_top = np.pi / 2 - np.arctan2(k["gap_sin"], k["gap_cos"])
    w_top = float(robotiq.width_at(q_top))
    z = robotiq.tcp_z(w[w > w_top])
    assert np.all(np.diff(z) < 0)
    assert float(robotiq.tcp_z(w_top)) == pytest.approx(k["tcp_z_open"] - 0.043 + 0.05712, abs=1e-4)
    # the pad stays parallel: every pad box is axis-aligned in the gripper frame by construction,
    # and its inner face is at w/2 whatever the depth
    b = {x.name: x for x in robotiq.collision_boxes(0.04)}
    assert b["right_pad"].center[0] - b["right_pad"].size[0] / 2 == pytest.approx(0.02)


def test_clearance_never_opens_past_max_width(panda):
    b = {x.name: x for x in panda.collision_boxes(0.078, clearance=0.005)}
    assert b["right_pad"].center[0] - b["right_pad"].size[0] / 2 == pytest.approx(0.04)


def test_a_new_gripper_is_a_new_folder(tmp_path):
    src = GRIPPERS / "franka_panda"
    dst = tmp_path / "my_gripper"
    shutil.copytree(src, dst)
    spec = yaml.safe_load((dst / "gripper.yaml").read_text())
    spec["name"] = "my_gripper"
    spec["max_width"] = 0.12
    (dst / "gripper.yaml").write_text(yaml.safe_dump(spec))
    g = load_gripper(dst)
    assert g.max_width == 0.12 and gripper_dirs(tmp_path) == [dst]


def test_bad_spec_is_refused(tmp_path):
    d = tmp_path / "bad"
    d.mkdir()
    (d / "gripper.yaml").write_text("name: bad\nmax_width: -1\n")
    with pytest.raises(ValueError, match="invalid gripper"):
        load_gripper(d)


def test_robotiq_links_are_the_real_linkage(robotiq):
    """The 2F-85's boxes, fitted to its real link meshes, keep the parallelogram: each crank's
    joint and length give the pad's arc, and the inner knuckle reaches inside the opening just
    below the pads when the hand is wide open (as the meshes do: 9.5 mm at z 95), not when closed."""
    k = robotiq.spec["kinematics"]
    r = 0.5 * np.hypot(k["gap_cos"], k["gap_sin"])
    cranks = {name: joint for name, joint, _ in robotiq.linkage(1.0)}
    assert set(cranks) == {"outer_knuckle", "inner_knuckle"}
    # the outer knuckle's joint plus the crank (gap_cos/2, gap_sin/2) is the inner finger's joint
    # 25.195 mm outward of and 32.42 mm below the pad's inner face centre (Robotiq's fingertip box)
    a = cranks["outer_knuckle"]
    pad_open = np.array([0.5 * float(robotiq.width_at(0.0)), 0.0, k["tcp_z_open"]])
    assert a + [0.5 * k["gap_cos"], 0, 0.5 * k["gap_sin"]] - pad_open == pytest.approx([0.025195, 0, -0.03242], abs=2e-5)
    assert r == pytest.approx(0.05712, abs=1e-4)

    def inward_edge(width, z):
        """The innermost x of the right finger's boxes (but the pad) in a 1 mm slab at depth z,
        less the pad face's x."""
        c, s, R = robotiq.collision_box_arrays(np.array([width]))
        u = np.linspace(-0.5, 0.5, 21)
        grid = np.stack(np.meshgrid(u, u, u, indexing="ij"), -1).reshape(-1, 3)
        pts = np.concatenate([p for j, n in enumerate(robotiq.part_names()) if n.startswith("right") and n != "right_pad"
                              for p in [c[0, j] + (grid * s[0, j]) @ R[0, j].T]])
        pts = pts[np.abs(pts[:, 2] - z) < 5e-4]
        assert len(pts)
        return float(pts[:, 0].min()) - width / 2

    assert inward_edge(robotiq.max_width, 0.095) == pytest.approx(-0.0095, abs=1e-3)
    assert inward_edge(robotiq.max_width, 0.110) > 0
    assert inward_edge(0.0, 0.095) > 0


def test_a_spec_needs_finger_or_links(tmp_path):
    d = tmp_path / "nofinger"
    d.mkdir()
    spec = yaml.safe_load((GRIPPERS / "franka_panda" / "gripper.yaml").read_text())
    spec["name"] = "nofinger"
    del spec["finger"]
    (d / "gripper.yaml").write_text(yaml.safe_dump(spec))
    with pytest.raises(ValueError, match="needs `finger`"):
        load_gripper(d)
