import numpy as np
import trimesh

from conftest import annulus
from graspfactory.grasps.collide import collide
from graspfactory.grasps.sample import sample_grasps


def gripper_mesh(gripper, width, clearance):
    """The gripper's boxes as one trimesh, for an independent check."""
    parts = []
    for b in gripper.collision_boxes(width, clearance):
        parts.append(trimesh.creation.box(b.size, b.transform))
    return trimesh.util.concatenate(parts)


def _candidates(mesh, gripper, config, n=300):
    rngs = {"repaired": np.random.default_rng(0)}
    a, _ = sample_grasps({"repaired": mesh}, gripper, dict(config["sample"], points=n), rngs)
    return a


def _check_against_trimesh(mesh, gripper, a, clearance, limit=400):
    hits, names = collide(mesh, gripper, a["object_from_gripper"], a["width"], clearance)
    manager = trimesh.collision.CollisionManager()
    manager.add_object("object", mesh)
    idx = np.random.default_rng(0).permutation(len(hits))[:limit]
    for i in idx:
        g = gripper_mesh(gripper, a["width"][i], clearance)
        touching = manager.in_collision_single(g, transform=a["object_from_gripper"][i])
        assert touching == bool(hits[i]), (i, hits[i], names)
    return hits, names


def test_kept_grasps_do_not_collide_checked_with_trimesh(panda, config):
    mesh = annulus(0.012, 0.02, 0.05)
    a = _candidates(mesh, panda, config)
    hits, _ = _check_against_trimesh(mesh, panda, a, config["collide"]["clearance"])
    assert 0 < (hits == 0).sum() < len(hits)  # some kept, some dropped


def test_robotiq_against_trimesh(robotiq, config):
    mesh = trimesh.creation.box((0.04, 0.03, 0.06))
    a = _candidates(mesh, robotiq, config, n=150)
    hits, _ = _check_against_trimesh(mesh, robotiq, a, config["collide"]["clearance"], limit=200)
    assert (hits == 0).any()


def test_parts_are_named(panda):
    mesh = trimesh.creation.box((0.04, 0.04, 0.04))
    far = np.eye(4)
    far[:3, 3] = [1.0, 0.0, 0.0]
    inside = np.eye(4)
    inside[:3, 3] = [0.0, 0.0, -0.03]  # the palm's boxes around the cube's centre
    on_face = np.eye(4)  # approaching along +z from below, pads 5 mm into the cube's lower end
    on_face[:3, 3] = [0.0, 0.0, -0.02 + 0.005 - float(panda.tcp_z(0.04))]
    hits, names = collide(mesh, panda, np.stack([far, inside, on_face]), np.array([0.04, 0.04, 0.04]), 0.005)
    assert hits[0] == 0
    palm = sum(1 << j for j, n in enumerate(names) if n.startswith("palm"))
    assert hits[1] & palm
    assert hits[2] == 0


def test_box_fully_inside_counts_as_collision(panda):
    big = trimesh.creation.box((0.5, 0.5, 0.5))
    hits, names = collide(big, panda, np.eye(4)[None], np.array([0.04]), 0.005)
    assert hits[0] == (1 << len(names)) - 1 - sum(
        1 << j for j, n in enumerate(names) if n.endswith("finger_lower") and panda.spec["finger"]["inset"] >= panda.spec["pad"]["thickness"])


def test_empty_input(panda):
    hits, names = collide(trimesh.creation.box(), panda, np.zeros((0, 4, 4)), np.zeros(0), 0.005)
    assert hits.shape == (0,) and names


def test_a_crank_in_the_way_of_the_closing_fingers_is_a_collision(robotiq, config):
    """The 2F-85's inner knuckles turn inward as the fingers close: a box whose lower edge lies in
    their path is clear of the hand as it starts (open to the width plus the clearance) but not
    at the grasp width, so collide drops the grasp by its ``..._closed`` parts."""
    box = trimesh.creation.box((0.05, 0.03, 0.04))
    widths = np.full(2, 0.05)
    poses = np.tile(np.eye(4), (2, 1, 1))
    for k, dz in enumerate((0.0, 0.01)):  # TCP at the box centre, then 10 mm deeper
        poses[k, :3, 3] = [0.0, 0.0, dz - float(robotiq.tcp_z(0.05))]
    hits, names = collide(box, robotiq, poses, widths, config["collide"]["clearance"])
    assert hits[0] == 0
    hit = {n for j, n in enumerate(names) if hits[1] >> j & 1}
    assert hit and all(n.endswith("_closed") and "knuckle" in n for n in hit), hit
