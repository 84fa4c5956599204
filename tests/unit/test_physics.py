"""Physics evaluation on analytic cases (SAPIEN on the CPU)."""

import numpy as np
import pytest
import trimesh

from graspfactory.physics.engines.sapien import simulate
from graspfactory.physics.protocol import ObjectModel
from graspfactory.physics.protocol import squeeze_force
from graspfactory.physics.stages import evaluate_grasps, outcome_dict, protocol_for

from conftest import box_model, check_grasp_recording, face_grasp
from graspfactory.physics.labels import FAILURES
from graspfactory.store import read_arrays


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return load_config()["evaluate"]


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_face_grasps_on_a_box_succeed(grip, params, request):
    g = request.getfixturevalue(grip)
    obj = box_model()
    for width, yaw in ((0.05, 0.0), (0.03, np.pi / 2)):
        o = simulate(obj, g, face_grasp(g, width, yaw), width, params, protocol_for(params, g))
        assert o.success and o.failure == "none", (grip, width, o)
        assert o.closed_width == pytest.approx(width, abs=1e-3)
        # the squeeze is the drives' limit, from both sides: too little is a grasp that barely
        # touches, too much a solver glitch (a PCM normal flip once read 440 N for 2 x 70 N; the
        # 2F-85's chattering drivers squeezed up to 5.2 kN for 2 x 100 N)
        open_width = min(width + 2 * params["open_clearance"], g.max_width)
        expected = 2 * squeeze_force(g, width, open_width)  # both pads
        assert 0.8 * expected < o.mean_contact_force < 1.15 * expected, (grip, width, o.mean_contact_force, expected)


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_a_box_held_across_its_faces_does_not_creep(grip, params, request):
    """The centre of mass lies on the closing axis and 2 x mu x squeeze is about 70 times the
    weight: nothing turns the box or pulls it through the pads, so its grasp point stays put."""
    g = request.getfixturevalue(grip)
    obj = box_model()
    for width, yaw in ((0.05, 0.0), (0.03, np.pi / 2)):
        o = simulate(obj, g, face_grasp(g, width, yaw), width, params, protocol_for(params, g))
        assert o.slip_translation < 0.005 and o.slip_rotation < np.radians(5), (grip, width, o)


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
@pytest.mark.parametrize("overlap", [0.008, 0.02])
def test_a_start_inside_the_part_is_an_initial_collision_at_any_depth(grip, overlap, params, request):
    """The box is ``overlap`` wider on each side than the grasp, so the fingers (open_clearance
    outside the grasp width) start 3 mm inside each face, or 15 mm, deeper than max_penetration.
    Either is a collision at the start, never an unstable simulation."""
    g = request.getfixturevalue(grip)
    assert overlap - params["open_clearance"] > params["penetration_tolerance"]
    deep = overlap - params["open_clearance"] > params["max_penetration"]
    width = 0.03  # the fingers start at 0.03 + 2 x open_clearance
    obj = box_model((width + 2 * overlap, 0.03, 0.04))
    o = simulate(obj, g, face_grasp(g, width), width, params, protocol_for(params, g))
    assert (o.success, o.failure, o.failure_phase, o.failure_time) == (False, "initial_collision", 0, 0.0), \
        (grip, overlap, deep, o)


def test_a_simulation_that_blows_up_is_unstable(panda, params):
    """A 1 mg box squeezed with 2 x 70 N: a mass ratio the solver cannot resolve, so a finger
    sinks through the box while closing (over max_penetration: one centimetre into a rigid
    part). That is `unstable`, not a collision (the start was clean) and not a lost grasp; the
    same grasp on a 0.2 kg box holds."""
    T = face_grasp(panda, 0.05)
    ok = simulate(box_model(mass=0.2), panda, T, 0.05, params, protocol_for(params, panda))
    assert ok.success
    o = simulate(box_model(mass=1e-6), panda, T, 0.05, params, protocol_for(params, panda))
    assert (o.success, o.failure, o.failure_phase) == (False, "unstable", 0), o
    assert o.failure_time > 0  # after a clean start
    # with the bound out of reach, the same run is not called unstable: the bound decides it
    loose = dict(params, max_penetration=1.0)
    assert simulate(box_model(mass=1e-6), panda, T, 0.05, loose, protocol_for(loose, panda)).failure != "unstable"


def test_wider_than_the_stroke_is_an_initial_collision(panda, params):
    """A 9 cm box for a hand that opens to 8 cm: the fingers start 5 mm inside each face."""
    obj = box_model((0.09, 0.03, 0.04))
    o = simulate(obj, panda, face_grasp(panda, 0.08), 0.08, params, protocol_for(params, panda))
    assert (o.success, o.failure, o.failure_phase) == (False, "initial_collision", 0), o


def test_grasp_past_the_corner_fails_with_no_contact(panda, params):
    """Coming from above (object -z), the pads stop 1 cm short of the box's top corners."""
    obj = box_model((0.03, 0.03, 0.03))
    T = face_grasp(panda, 0.03, yaw=np.pi / 4)
    T[:3, :3] = T[:3, :3] @ trimesh.transformations.rotation_matrix(np.pi, [1, 0, 0])[:3, :3]
    tcp = np.array([0.0, 0.0, 0.015 + 0.01 + panda.spec["pad"]["length"] / 2])
    T[:3, 3] = tcp - float(panda.tcp_z(0.03)) * T[:3, 2]
    o = simulate(obj, panda, T, 0.03, params, protocol_for(params, panda))
    assert not o.success and o.failure == "no_contact", o


def test_diagonal_edge_grasp_holds_with_flat_pads(panda, params):
    """Flat pads on two vertical edges press along the closing axis: antipodal, so it holds."""
    obj = box_model((0.03, 0.03, 0.03))
    width = 0.03 * np.sqrt(2)
    o = simulate(obj, panda, face_grasp(panda, width, yaw=np.pi / 4), width, params, protocol_for(params, panda))
    assert o.success, o


# Was a known defect (strict xfail) at the Panda's 40 position iterations: the pad's edge crept
# sideways out of the grip at the 8 degree lean. It holds since the body's centre of mass and
# inertia are the part's (the cylinder's 256-vertex hull, which PhysX cooks to at most 255, had
# given the body the cooked hull's): the pad-edge contact is not converged (docs/decisions.md),
# so this case sits near an edge, and the test says so if it tips back.
def test_friction_cone_on_a_cylinder(panda, params):
    """A chord grasp on a cylinder (axis along the approach). Flat pads touch a cylinder at its
    tangent line whenever the pad covers it, which is always antipodal; so the cylinder's axis is
    put beside the pads, and the pad's edge touches the surface where its normal leans from the
    closing axis by the chord angle. Inside the friction cone (atan 0.3 = 16.7 degrees) the grasp
    holds; outside it the squeeze pushes the cylinder out sideways."""
    r = 0.02
    cyl = trimesh.creation.cylinder(radius=r, height=0.05, sections=128)
    obj = ObjectModel([cyl.vertices], 0.1, cyl.volume, np.zeros(3), cyl.vertices, cyl.faces)
    p = dict(params, friction=0.3)
    half_pad = panda.spec["pad"]["width"] / 2
    out = {}
    for name, lean in (("inside", np.deg2rad(8)), ("outside", np.deg2rad(35))):
        width = 2 * r * np.cos(lean)
        offset = half_pad + r * np.sin(lean)  # the pad's edge meets the surface at the lean angle
        out[name] = simulate(obj, panda, face_grasp(panda, width, offset=(0.0, offset, 0.0)), width, p,
                             protocol_for(p, panda))
    assert out["inside"].success, out["inside"]
    assert not out["outside"].success and out["outside"].failure in ("no_contact", "lost"), out["outside"]


def test_object_moving_in_the_hand_is_slipped_not_success(panda, params):
    obj = box_model()
    ok = simulate(obj, panda, face_grasp(panda, 0.05), 0.05, params, protocol_for(params, panda))
    assert ok.success and 0 < ok.slip_translation < params["max_slip"]
    p = dict(params, max_slip=ok.slip_translation / 2)
    o = simulate(obj, panda, face_grasp(panda, 0.05), 0.05, p, protocol_for(p, panda))
    assert not o.success and o.failure == "slipped" and o.slip_translation == ok.slip_translation


def test_slip_is_measured_at_the_grasp_point():
    """A part that turns about the grasp point has not slid through the fingers, however far its
    own origin moves; one that slides along the pads has."""
    from graspfactory.physics.protocol import slip_of

    grasp_point = np.array([0.0, 0.0, 0.1, 1.0])  # the TCP, 10 cm along the palm's z
    closed = np.eye(4)
    closed[:3, 3] = [0.3, 0.0, 0.1]  # the part's origin 30 cm from the grasp point
    turn = trimesh.transformations.rotation_matrix(0.5, [1, 0, 0], point=grasp_point[:3])  # about the closing axis
    slide = np.eye(4)
    slide[2, 3] = 0.02
    for motion, expected in ((turn, 0.0), (slide, 0.02)):
        translation, rotation = slip_of(closed, grasp_point, np.eye(4), motion @ closed)
        assert translation == pytest.approx(expected, abs=1e-6)
        assert rotation == pytest.approx(0.5 if motion is turn else 0.0, abs=1e-6)


def test_very_low_friction_loses_the_grasp(panda, params):
    obj = box_model()
    o = simulate(obj, panda, face_grasp(panda, 0.05), 0.05, dict(params, friction=0.002), protocol_for(params, panda))
    assert not o.success and o.failure == "lost" and o.failure_phase >= 1


def test_between_at_end_stops_once_the_object_cannot_come_back(robotiq, params, monkeypatch):
    """A 2F-85 grasp at very low friction drops the box. The run stops once the free box's path
    keeps it out of the hand's reach to the end; its label is the one running to the end gives, and
    it is dated from when both pads last touched, not from the end."""
    import graspfactory.physics.protocol as protocol

    obj = box_model()
    p = dict(params, friction=0.005)  # 2 x 100 N x 0.005 = 1 N of friction for 2 N of weight
    prot = protocol_for(p, robotiq)
    early = simulate(obj, robotiq, face_grasp(robotiq, 0.05), 0.05, p, prot, keep_trajectory=True)
    n_close = int(np.sum(early.trajectory["phase"] == 0))
    n_total = n_close + round((p["settle_time"] + sum(ph["duration"] for ph in prot["phases"])) / p["dt"])
    assert not early.success and early.failure == "lost", early
    assert len(early.trajectory["time"]) < n_total - 10  # stopped early
    assert early.failure_phase < len(prot["phases"]) + 1 and early.failure_time < early.trajectory["time"][-1]
    monkeypatch.setattr(protocol, "free_flight_clear", lambda *a: False)
    full = simulate(obj, robotiq, face_grasp(robotiq, 0.05), 0.05, p, prot, keep_trajectory=True)
    assert len(full.trajectory["time"]) == n_total
    assert (full.success, full.failure, full.failure_phase, full.failure_time) == \
        (early.success, early.failure, early.failure_phase, early.failure_time)


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_closing_ends_once_the_grip_is_set(grip, params, request):
    """Closing ends when both pads touch with the drives at their force limit for grip_hold; the
    rest of the ramp would change nothing, so the grasp closes to the same width (within a
    millimetre: the box may tilt a little over a longer squeeze) and squeezes as
    hard as with the whole ramp (grip_hold null, as labels stored before the setting)."""
    g = request.getfixturevalue(grip)
    obj = box_model()
    prot = protocol_for(params, g)
    n_ramp = round(params["close_time"] / params["dt"])
    runs = {}
    for hold in (params["grip_hold"], None):
        o = simulate(obj, g, face_grasp(g, 0.05), 0.05, dict(params, grip_hold=hold), prot, keep_trajectory=True)
        assert o.success, (hold, o)
        runs[hold] = (o, int(np.sum(o.trajectory["phase"] == 0)))
    (set_, n_set), (full, n_full) = runs[params["grip_hold"]], runs[None]
    assert n_full == n_ramp and n_set < n_ramp
    assert n_set * params["dt"] >= params["grip_hold"]
    assert set_.closed_width == pytest.approx(full.closed_width, abs=1e-3)  # the box may tilt a little
    assert set_.mean_contact_force == pytest.approx(full.mean_contact_force, rel=0.05)


def test_two_runs_identical_labels_and_states(panda, params):
    obj = box_model()
    T = face_grasp(panda, 0.05, yaw=0.3, offset=(0.004, -0.003, 0.002))
    a = simulate(obj, panda, T, 0.05, params, protocol_for(params, panda), keep_trajectory=True)
    b = simulate(obj, panda, T, 0.05, params, protocol_for(params, panda), keep_trajectory=True)
    assert a.success == b.success and a.failure == b.failure
    assert np.array_equal(a.trajectory["object"], b.trajectory["object"])
    assert np.array_equal(a.trajectory["links"], b.trajectory["links"])


def test_labels_do_not_depend_on_workers(robotiq, params):
    obj = box_model()
    poses = np.stack([face_grasp(robotiq, 0.05, yaw=0.0, offset=(0, 0, dz)) for dz in (-0.01, 0.0, 0.01, -0.06)])
    widths = np.full(4, 0.05)
    one = evaluate_grasps(obj, robotiq, poses, widths, params, workers=1)
    two = evaluate_grasps(obj, robotiq, poses, widths, params, workers=2)
    np.testing.assert_equal([outcome_dict(o) for o in one], [outcome_dict(o) for o in two])  # NaN == NaN
    # the third grasp, 10 mm deeper, has the box's lower edge in the inner knuckles' way as they
    # turn in while the hand closes (collide drops it), so its pads never reach the box
    assert [o.success for o in one] == [True, True, False, False]
    assert one[2].failure == "no_contact" and one[2].closed_width > 0.051


def test_a_world_does_not_depend_on_the_batch_around_it(panda, params, monkeypatch):
    """Each SAPIEN world is a scene of its own: a trial's outcome and states are the same to the
    bit alone, among other trials (successes, an initial collision, a lost grasp, perturbed
    trials), at another place in the batch, in other groups and in other processes."""
    import graspfactory.physics.engines.sapien as engine
    from graspfactory.physics.robust import NOMINAL, Trial

    obj = box_model()
    prot = protocol_for(params, panda)
    poses = np.stack([face_grasp(panda, 0.05, yaw=y, offset=(0.0, 0.0, dz))
                      for y, dz in ((0.0, 0.0), (0.4, 0.005), (0.0, -0.03), (0.2, 0.0), (0.0, 0.0), (0.1, 0.002))])
    widths = np.array([0.05, 0.05, 0.05, 0.05, 0.02, 0.05])  # the fifth starts inside the box
    trials = [NOMINAL, Trial(0.8, 1.2, 0.9, (0.002, -0.001, 0.0), (0.0, 0.05, 0.0)), NOMINAL,
              Trial(0.004, 1.0, 1.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), NOMINAL, Trial(1.2, 0.8, 1.1, (0.0, 0.002, 0.001),
                                                                                       (0.03, 0.0, -0.02))]
    both = evaluate_grasps(obj, panda, poses, widths, params, workers=1, trials=trials, keep_trajectory=True)
    assert {"none", "no_contact", "lost", "initial_collision"} <= {o.failure for o in both}

    def same(a, b):
        np.testing.assert_equal(outcome_dict(a), outcome_dict(b))  # NaN == NaN
        for k in ("object", "links", "time", "phase", "force"):
            assert np.array_equal(a.trajectory[k], b.trajectory[k]), k

    for i in range(len(poses)):
        alone = engine.simulate(obj, panda, poses[i], widths[i], params, prot, keep_trajectory=True, trial=trials[i])
        same(alone, both[i])
    order = np.arange(len(poses))[::-1]
    monkeypatch.setattr(engine, "GROUP", 4)
    for workers in (1, 2):
        back = evaluate_grasps(obj, panda, poses[order], widths[order], params, workers=workers,
                               trials=[trials[i] for i in order], keep_trajectory=True)
        for r, i in enumerate(order):
            same(back[r], both[i])


def test_unknown_gripper_protocol_is_a_clear_error(panda, params):
    with pytest.raises(ValueError, match="no protocol"):
        protocol_for(dict(params, protocols={}), panda)



def test_evaluate_any_grasp_file(tmp_path, panda):
    """`evaluate-grasps` on a plain .npz of poses and widths, with a mesh in millimetres."""
    from graspfactory.physics.external import evaluate_external
    from graspfactory.store import read_arrays, read_meta

    mesh = tmp_path / "block.stl"
    trimesh.creation.box((50.0, 30.0, 40.0)).export(mesh)
    poses = np.stack([face_grasp(panda, 0.05), face_grasp(panda, 0.03, yaw=np.pi / 2),
                      face_grasp(panda, 0.05, offset=(0, 0, -0.08))])  # the last one misses
    np.savez(tmp_path / "preds.npz", poses=poses, widths=np.array([0.05, 0.03, 0.05]))
    summary = evaluate_external(grasps=tmp_path / "preds.npz", mesh=mesh, gripper=panda.path.parent,
                                out=tmp_path / "eval.zarr", units="mm", mass=0.2)
    a = read_arrays(tmp_path / "eval.zarr")
    assert list(a["success"]) == [True, True, False] and summary["evaluated"] == 3
    assert read_meta(tmp_path / "eval.zarr")["record"]["mass_kg"] == pytest.approx(0.2)


def test_evaluate_grasps_refuses_widths_beyond_the_stroke_and_a_mesh_without_units(tmp_path, panda, capsys):
    """A width the hand cannot open to is refused (it was clamped, starting the fingers inside the
    part), and a mesh whose units neither the grasp file nor its format gives needs --units."""
    from graspfactory.cli import main
    from graspfactory.physics.external import mesh_scale, read_grasp_file

    poses = np.stack([face_grasp(panda, 0.05)] * 3)
    np.savez(tmp_path / "wide.npz", poses=poses, widths=np.array([0.05, panda.max_width + 0.002, 0.03]))
    with pytest.raises(ValueError, match=r"1 of 3 grasps are wider .* \[1\]"):
        read_grasp_file(tmp_path / "wide.npz", panda.max_width)
    np.savez(tmp_path / "ok.npz", poses=poses, widths=np.array([0.05, panda.max_width + 1e-7, 0.03]))
    assert read_grasp_file(tmp_path / "ok.npz", panda.max_width)["widths"][1] == panda.max_width  # round-off
    with pytest.raises(ValueError, match="--units is required"):
        mesh_scale(None, {}, tmp_path / "part.stl")
    assert mesh_scale(None, {"scale": 0.01}, tmp_path / "part.stl") == 0.01  # ACRONYM's file says
    assert mesh_scale(None, {}, tmp_path / "part.step") == 1.0 and mesh_scale("mm", {}, "p.stl") == 0.001
    mesh = tmp_path / "block.stl"
    trimesh.creation.box((50.0, 30.0, 40.0)).export(mesh)
    rc = main(["evaluate-grasps", "--grasps", str(tmp_path / "ok.npz"), "--mesh", str(mesh), "--gripper",
               str(panda.path.parent), "--out", str(tmp_path / "e.zarr")])
    assert rc == 2 and not (tmp_path / "e.zarr").exists()
    assert "--units is required" in capsys.readouterr().err


def test_audit_of_an_evaluate_grasps_store(tmp_path, panda):
    """`audit` rebuilds the object of an evaluate-grasps store from the mesh it names, reproduces a
    success and a failure, writes their recordings, and says when a label does not reproduce."""
    import zarr

    from graspfactory.errors import InputError
    from graspfactory.physics.audit import audit
    from graspfactory.physics.external import evaluate_external

    mesh = tmp_path / "block.stl"
    trimesh.creation.box((50.0, 30.0, 40.0)).export(mesh)
    poses = np.stack([face_grasp(panda, 0.05), face_grasp(panda, 0.05, offset=(0, 0, -0.08))])
    np.savez(tmp_path / "preds.npz", poses=poses, widths=np.array([0.05, 0.05]))
    store = tmp_path / "eval.zarr"
    evaluate_external(grasps=str(tmp_path / "preds.npz"), mesh=str(mesh), gripper=panda.path.parent, out=store,
                      units="mm", mass=0.2)
    a = read_arrays(store)
    for grasp in (0, 1):
        out = tmp_path / f"audit-{grasp}.rrd"
        assert audit(str(store), grasp, out=str(out))
        check_grasp_recording(out, grasp, bool(a["trial_success"][grasp, 0]), FAILURES[int(a["trial_failure"][grasp, 0])])
    # every trial of the robust label replays from its stored settings (the default config runs
    # 5 trials per grasp; trial 3 is perturbed in friction, mass, grip force and pose)
    k = zarr.open_array(str(store / "trial_success"), mode="r").shape[1]
    assert k == 5 and zarr.open_array(str(store / "trial_friction_scale"), mode="r")[0, 3] != 1.0
    assert audit(str(store), 0, out=str(tmp_path / "trial.rrd"), trial=3)
    with pytest.raises(InputError, match="trial 5 out of range"):
        audit(str(store), 0, out=str(tmp_path / "none.rrd"), trial=5)
    # a stored outcome that the simulation does not give is reported, not confirmed
    zarr.open_array(str(store / "trial_success"), mode="r+")[0, 0] = False
    assert not audit(str(store), 0, out=str(tmp_path / "again.rrd"))
    # the mesh moved: a clear error, and --mesh finds it
    moved = tmp_path / "elsewhere.stl"
    mesh.rename(moved)
    with pytest.raises(InputError, match="block.stl"):
        audit(str(store), 1, out=str(tmp_path / "x.rrd"))
    assert audit(str(store), 1, out=str(tmp_path / "x.rrd"), mesh=str(moved))


def test_depenetration_is_capped(params):
    """Two overlapping parts are pushed apart no faster than max_depenetration_velocity; with
    PhysX's own default (unbounded) a deep overlap is undone at once."""
    from graspfactory.physics.engines.sapien import add_object, new_scene

    moved = {}
    for cap in (0.1, 1e32):
        p = dict(params, max_depenetration_velocity=cap)
        scene = new_scene(p)
        bodies = []
        for x in (0.0, 0.035):  # 5 mm overlap along x
            T = np.eye(4)
            T[0, 3] = x
            bodies.append(add_object(scene, box_model((0.04, 0.04, 0.04)), T, p))
        scene.step()
        moved[cap] = max(abs(float(body.entity.pose.p[0]) - x) for body, x in zip(bodies, (0.0, 0.035)))
    dt = params["dt"]
    assert moved[0.1] <= 0.1 * dt * 1.01
    assert moved[1e32] > 2 * 0.1 * dt


def test_contact_manifolds_per_gripper(params, panda, robotiq):
    """PCM is chosen per gripper (the defaults: off for the Panda, on for the 2F-85), and labels
    stored before the setting existed, whose params lack it, are reproduced with PCM on."""
    import sapien.physx as px

    from graspfactory.physics.engines.sapien import configure, pcm_for

    assert pcm_for(params, panda.name) is False and pcm_for(params, robotiq.name) is True
    assert pcm_for(dict(params, pcm={}), panda.name) is params["default_pcm"]
    old = {k: v for k, v in params.items() if k not in ("pcm", "default_pcm")}
    assert pcm_for(old, panda.name) is True
    for on in (False, True):
        configure(params, on)
        assert px.get_scene_config().enable_pcm is on



def test_evaluate_grasps_with_the_table_the_object_stood_on_and_its_audit(tmp_path, panda):
    """A real scene's grasp file gives the table under the object (``support``): a hand that
    would start below it is moved back along its approach, the plane goes into the store, and
    ``audit`` replays each trial where it started; a bad plane is refused with the file named."""
    from graspfactory.physics.audit import audit
    from graspfactory.physics.external import evaluate_external, read_grasp_file
    from graspfactory.physics.labels import FAILURES
    from graspfactory.physics.protocol import below_support, open_width
    from graspfactory.store import read_arrays

    mesh = tmp_path / "block.stl"
    trimesh.creation.box((50.0, 30.0, 40.0)).export(mesh)
    pose = face_grasp(panda, 0.05)  # approach along +z: the table lies beyond the block's far face
    # a table that the nominal hand's deepest corner reaches 3 mm into, tilted so that the approach
    # meets it at 20 degrees (only the hand is checked against it)
    n = np.array([0.0, np.sin(np.radians(20)), -np.cos(np.radians(20))])
    opened = np.array([open_width(panda, 0.05, {"open_clearance": 0.005})])
    d0 = float(below_support(panda, pose[None], opened, np.append(n, 1.0)[None])[0])  # depth at d = 1 (far in)
    plane = np.append(n, 1.0 - d0 + 0.003)  # the nominal hand 3 mm into it
    assert below_support(panda, pose[None], opened, plane[None])[0] == pytest.approx(0.003, abs=1e-9)
    # a second grasp on a plane its approach leads out of: the hand came through the table, blocked
    out = np.array([0.0, 0.0, 1.0, 0.5])
    np.savez(tmp_path / "scene.npz", poses=np.stack([pose, pose]), widths=np.array([0.05, 0.05]),
             support=np.stack([plane, out]))
    store = tmp_path / "eval.zarr"
    summary = evaluate_external(grasps=str(tmp_path / "scene.npz"), mesh=str(mesh), gripper=panda.path.parent,
                                out=store, units="mm", mass=0.2)
    a = read_arrays(store)
    assert np.array_equal(a["support"], np.stack([plane, out]))
    k = a["trial_success"].shape[1]
    assert summary["support"]["trials_moved"] >= 1 and summary["support"]["trials_blocked"] == k
    assert a["trial_failure"][1].tolist() == [FAILURES.index("initial_collision")] * k
    for grasp in (0, 1):
        for trial in range(k):
            rec = tmp_path / f"g{grasp}t{trial}.rrd"
            assert audit(str(store), grasp, out=str(rec), trial=trial)
            check_grasp_recording(rec, grasp, bool(a["trial_success"][grasp, trial]),
                                  FAILURES[int(a["trial_failure"][grasp, trial])], simulated=grasp == 0)
    np.savez(tmp_path / "bad.npz", poses=pose[None], support=np.array([0.0, 0.0, 2.0, 0.0]))
    with pytest.raises(ValueError, match=r"bad.npz: support normals must be unit vectors"):
        read_grasp_file(tmp_path / "bad.npz", panda.max_width)


def test_soft_pads_hold_a_face_grasp(panda, params):
    """Soft pads (evaluate.pad_model soft): the pads' boxes frictionless, their friction a drive
    from a shapeless link on each pad to the part; a face grasp on the box holds as with the box
    pads, and the drives carried the grip (their last lever, a face's, the uniform pad's)."""
    import sapien

    from graspfactory.physics.engines import sapien as engine
    from graspfactory.physics.hand import pad_model
    from graspfactory.physics.pads import uniform_rectangle_lever

    p = dict(params, pad_model="soft")
    o = simulate(box_model(), panda, face_grasp(panda, 0.05), 0.05, p, protocol_for(p, panda))
    assert o.success, o
    hand = engine.build_hand(engine.new_scene(p), panda, np.eye(4), 0.08, p)
    assert [a.name for a in hand.anchors] == ["friction_left_finger", "friction_right_finger"]
    assert all(not a.get_collision_shapes() for a in hand.anchors)
    assert all(sh.physical_material.static_friction == 0.0 for sh in hand.pad_shapes)
    rest = [sh for lk in hand.links.values() for sh in lk.get_collision_shapes() if sh not in hand.pad_shapes]
    assert rest and all(sh.physical_material.static_friction == pytest.approx(2 * p["friction"]) for sh in rest)
    with pytest.raises(ValueError, match="pad_tiles"):
        pad_model(dict(p, pad_tiles=[2, 2]), panda)
    # a world's drives after a face grasp's closing: the face's lever
    from graspfactory.physics.robust import NOMINAL

    world = engine._World(box_model(), panda, face_grasp(panda, 0.05), 0.05, p, NOMINAL, False)
    for _ in range(240):
        for j in world.hand.fingers:
            j.set_drive_target(0.0)
        world.soft.update(world.scene)
        world.scene.step()
    half_w, half_l = panda.spec["pad"]["width"] / 2, panda.spec["pad"]["length"] / 2
    assert world.soft.levers == pytest.approx([uniform_rectangle_lever(half_w, half_l)] * 2, rel=0.01)
    assert isinstance(world.soft.drives[0].parent, sapien.physx.PhysxArticulationLinkComponent)


def test_soft_pads_hold_a_long_box_off_its_centre_of_mass(robotiq, params):
    """The 2F-85's soft pads hold a long box (1 kg, 160 mm) 60 mm off its centre of mass at friction
    1.0, a third of their capacity (bench_analytic's limit surface): it must not turn in the hand.
    Over the protocol it turned 0.06 rad while the friction drives also moved the hand (unconverged
    within the step), 0.005 rad since they move the part alone (SOFT_MASS_SCALES; the decisions
    page, 2026-12-25)."""
    p = dict(params, pad_model="soft", friction=1.0)
    o = simulate(box_model((0.04, 0.16, 0.05), mass=1.0), robotiq, face_grasp(robotiq, 0.04, offset=(0.0, 0.06, 0.0)),
                 0.04, p, protocol_for(p, robotiq))
    assert o.success, o
    assert o.slip_rotation < 0.02, o


def test_soft_pads_friction_is_the_drives(panda, params, monkeypatch):
    """With soft pads the pads' boxes and the part are frictionless: drives limited to 0 let a
    face grasp drop a box that touches the pads only (12 mm tall, under the pads' 18.5 mm; the
    Panda's finger below its pad is flush with it and grips a taller part with its own, rigid
    friction), which the drives hold."""
    from graspfactory.physics.engines import sapien as engine

    p = dict(params, pad_model="soft")
    update = engine.SoftFriction.update

    def frictionless(self, scene):
        self.mu = 0.0
        update(self, scene)

    small = box_model((0.05, 0.03, 0.012), mass=0.1)
    held = simulate(small, panda, face_grasp(panda, 0.05), 0.05, p, protocol_for(p, panda))
    assert held.success, held
    monkeypatch.setattr(engine.SoftFriction, "update", frictionless)
    o = simulate(small, panda, face_grasp(panda, 0.05), 0.05, p, protocol_for(p, panda))
    assert not o.success and o.failure in ("lost", "slipped", "no_contact"), o
