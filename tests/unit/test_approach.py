"""The approach (grasps/approach.py): the hand comes in along its approach from behind the part
and stops at the first contact; collide keeps only the poses it reaches; evaluate starts each
trial where its hand stopped."""

import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from graspfactory.grasps import approach as ap
from graspfactory.grasps.collide import blocked_on_approach, collide

from conftest import box_model, face_grasp

BOX = (0.05, 0.03, 0.04)  # the test box (m): closing across x, approach along object +z


def _palm_front(g) -> float:
    """Gripper z of the palm boxes' front faces (towards the fingertips)."""
    return max(b["center"][2] + 0.5 * b["size"][2] for b in g.spec["palm"])


@pytest.mark.parametrize("seed", range(40))
def test_a_box_swept_along_a_line_is_the_hull_of_its_two_ends(seed):
    """The swept volume's faces close a convex polytope, each facing out, whose volume is the
    hull's of the box at both ends: any rotation, and boxes with a face parallel to the path (the
    four-bar's links turn about the gripper's y axis, square to the approach)."""
    rng = np.random.default_rng(seed)
    R = Rotation.random(random_state=seed).as_matrix() if seed % 4 else \
        Rotation.from_euler("y", rng.uniform(5, 85), degrees=True).as_matrix()
    size = rng.uniform(0.005, 0.05, 3)
    t = R.T @ np.array([0.0, 0.0, -rng.uniform(0.001, 0.3)])  # the path, in the box's frame
    verts, faces = ap.swept_polytope(size, t)
    vol = sum(np.dot(verts[f[0]], np.cross(verts[f[j]], verts[f[j + 1]])) / 6
              for f in faces for j in range(1, len(f) - 1))
    assert vol == pytest.approx(ConvexHull(verts).volume, rel=1e-9)
    for f in faces:
        n = np.cross(verts[f[1]] - verts[f[0]], verts[f[2]] - verts[f[0]])
        assert np.all((verts - verts[f[0]]) @ n <= 1e-12 * np.linalg.norm(n))


def test_a_hand_whose_path_meets_the_part_stops_at_the_first_contact(panda):
    """A Panda grasp across the box, its TCP pushed deeper along the approach: where the palm
    would end inside the box, the hand stops where its palm's front face meets the box's near
    face (within the resolution, on the free side); where it would not, it reaches its pose."""
    box = trimesh.creation.box(BOX)
    solid = ap.Solid(box.vertices, box.faces)
    opening = 0.06
    front = _palm_front(panda) - float(panda.tcp_z(opening))  # palm front, relative to the TCP
    for dz in (0.0, 0.005, 0.02, 0.035):
        T = face_grasp(panda, 0.05, offset=(0.0, 0.0, dz))
        palm_at = dz + front  # object z of the palm's front face at the pose
        want = max(0.0, palm_at + 0.5 * BOX[2])
        got = float(ap.stops(solid, panda, T[None], np.array([opening]), resolution=1e-5)[0])
        assert want <= got <= want + 1e-5 if want > 0 else got == 0.0, (dz, want, got)
        assert bool(ap.reaches(solid, panda, T[None], np.array([opening]))[0]) == (want == 0.0)


def _overhang(panda):
    """A block to grasp and, behind where the hand's palm is at the grasp, a plate the hand must
    come through: a shelf over the block's approach side (object frame: the block at the origin,
    the approach along +z, the plate 4 cm behind the palm). One mesh of two bodies."""
    opening = 0.06
    T = face_grasp(panda, 0.05)
    palm_back = min(b["center"][2] - 0.5 * b["size"][2] for b in panda.spec["palm"]) - float(panda.tcp_z(opening))
    plate = trimesh.creation.box((0.2, 0.2, 0.005))
    plate.apply_translation([0.0, 0.0, palm_back - 0.04])
    mesh = trimesh.util.concatenate([trimesh.creation.box(BOX), plate])
    return mesh, T, opening


def test_a_free_pose_behind_an_overhang_is_not_reachable(panda):
    """The pose is free (collide's check at the pose finds nothing), but the hand coming in along
    its approach meets the plate first: it stops at the plate, the collide stage's approach check
    drops the pose, and the pose without the plate is reached."""
    mesh, T, opening = _overhang(panda)
    hits, _ = collide(mesh, panda, T[None], np.array([0.05]), 0.005)
    assert hits[0] == 0  # free at the pose
    assert blocked_on_approach(mesh, panda, T[None], np.array([0.05]), 0.005).tolist() == [True]
    stop = float(ap.stops(ap.Solid(mesh.vertices, mesh.faces), panda, T[None], np.array([opening]))[0])
    assert stop > 0.04  # short of the pose by more than the gap between the plate and the palm
    block = trimesh.creation.box(BOX)
    assert blocked_on_approach(block, panda, T[None], np.array([0.05]), 0.005).tolist() == [False]


def test_the_pads_straddle_the_part_or_the_hand_cannot_grasp(panda):
    """A hand stopped by its palm on the box still has the box between its pads; one stopped by a
    fingertip landing on the box's face has nothing between them."""
    box = trimesh.creation.box(BOX)
    solid = ap.Solid(box.vertices, box.faces)
    for offset, between in (((0.0, 0.0, 0.035), True), ((0.03, 0.0, 0.0), False)):
        T = face_grasp(panda, 0.05, offset=offset)
        s = float(ap.stops(solid, panda, T[None], np.array([0.06]))[0])
        assert s > 0
        S = np.eye(4)
        S[2, 3] = -s
        assert ap.straddles(solid, panda, T @ S, 0.06) is between, offset


def test_evaluate_starts_each_trial_where_its_hand_stopped(panda, config):
    """Through evaluate_robust, the engine-free step every engine is given its starts by: a grasp
    whose palm would start 15 mm inside the box stops on the box and holds it (it was an
    initial_collision before the approach); its stop is stored per trial; a hand that lands a
    fingertip on the box is an initial_collision, not simulated; with the approach off, the deep
    grasp is an initial_collision again."""
    from graspfactory.physics.robust import NOMINAL
    from graspfactory.physics.stages import evaluate_robust, protocol_for, robust_arrays, robust_summary

    params = dict(config["evaluate"])
    front = _palm_front(panda) - float(panda.tcp_z(0.05 + 2 * params["open_clearance"]))
    deep = 0.015 - 0.5 * BOX[2] - front  # the palm's front face 15 mm inside the box, past its near face
    poses = np.stack([face_grasp(panda, 0.05, offset=(0.0, 0.0, deep)), face_grasp(panda, 0.05, offset=(0.03, 0, 0))])
    widths = np.array([0.05, 0.05])
    labels = evaluate_robust(box_model(BOX), panda, poses, widths, params, [[NOMINAL], [NOMINAL]])
    (a,), (b,) = [lb.outcomes for lb in labels]
    assert a.success, a
    assert labels[0].stops[0] == pytest.approx(0.015 + params["approach"]["stop_gap"], abs=2e-4)
    assert b.failure == "initial_collision" and labels[1].stops[0] > 0
    p = {**params, "robust": {**params["robust"], "trials": 1}}
    arrays = robust_arrays(labels, p, protocol_for(p, panda))
    assert arrays["trial_approach_stop"].data.shape == (2, 1) and arrays["trial_approach_stop"].units == "m"
    summary = robust_summary(labels, p)["approach"]
    assert summary["stopped"] == 2 and summary["stopped_blocked"] == 1 and summary["trials"] == 2
    off = {**params, "approach": {**params["approach"], "enabled": False}}
    (c,) = evaluate_robust(box_model(BOX), panda, poses[:1], widths[:1], off, [[NOMINAL]])[0].outcomes
    assert c.failure == "initial_collision"


def test_the_recording_replays_each_nominal_trial_from_where_its_hand_stopped(panda, config, tmp_path):
    """The evaluate stage's recording re-simulates its sample of nominal trials from their stops
    (the deep grasp again holds, with a trajectory) and records a trial that was not simulated (a
    fingertip on the box's face) by its label alone."""
    from graspfactory.physics.robust import NOMINAL
    from graspfactory.physics.stages import evaluate_robust, write_recording

    from conftest import check_grasp_recording

    params = dict(config["evaluate"], record_per_reason=1)
    front = _palm_front(panda) - float(panda.tcp_z(0.05 + 2 * params["open_clearance"]))
    poses = np.stack([face_grasp(panda, 0.05, offset=(0.0, 0.0, 0.015 - 0.5 * BOX[2] - front)),
                      face_grasp(panda, 0.05, offset=(0.03, 0, 0))])
    widths = np.array([0.05, 0.05])
    obj = box_model(BOX)
    labels = evaluate_robust(obj, panda, poses, widths, params, [[NOMINAL], [NOMINAL]])
    path = tmp_path / "eval.rrd"
    picked = write_recording(path, "box", panda, obj, poses, widths, [lb.outcomes[0] for lb in labels], params,
                             stops=[lb.stops[0] for lb in labels])
    assert picked == [0, 1]
    check_grasp_recording(path, 0, True)
    check_grasp_recording(path, 1, False, "initial_collision", simulated=False)
    # read back by the library, and drawn as frames (graspfactory frames)
    from PIL import Image

    from graspfactory.cli import main
    from graspfactory.errors import InputError
    from graspfactory.physics.record import read_recording

    rec = read_recording(path)
    g = rec["grasps"][0]
    assert rec["properties"]["object_id"] == "box" and len(rec["mesh"][1]) == 12
    assert g["label"].startswith("success=True") and len(g["time"]) > 50 and np.all(np.diff(g["time"]) > 0)
    assert g["object"].shape == (len(g["time"]), 7) and "palm" in g["links"] and "palm" in g["boxes"]
    assert all(v.shape == g["object"].shape for v in g["links"].values())
    assert rec["grasps"][1]["label"].startswith("success=False, failure=initial_collision")
    assert main(["frames", str(path), "0", "--out", str(tmp_path / "f.png"), "--count", "4", "--size", "800x500"]) == 0
    assert Image.open(tmp_path / "f.png").size == (800, 500)
    assert main(["frames", str(path), "1", "--out", str(tmp_path / "g.png")]) == 2  # its label alone
    assert not (tmp_path / "g.png").exists()
    (tmp_path / "not.rrd").write_text("no")
    with pytest.raises(InputError, match="not a rerun recording"):
        read_recording(tmp_path / "not.rrd")
