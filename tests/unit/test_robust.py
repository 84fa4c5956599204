"""The robust label: seeded trials per grasp, their settings, and p (SAPIEN on the CPU)."""

import numpy as np
import pytest
from conftest import box_model, face_grasp

from graspfactory.physics.robust import NOMINAL, Trial, apply, draw_trials, pose_delta, robust_failure, trials_for
from graspfactory.physics.stages import evaluate_robust, outcome_dict, robust_arrays, robust_summary, protocol_for


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return load_config()["evaluate"]


def test_trials_are_the_nominal_one_then_seeded_draws_per_grasp(params):
    k = params["robust"]["trials"]
    a = trials_for(params, 0, "obj", "franka_panda", [3, 7])
    b = trials_for(params, 0, "obj", "franka_panda", [7])
    assert len(a[0]) == k and a[0][0] is NOMINAL and a[1][0] is NOMINAL
    assert a[1] == b[0]  # a grasp's trials do not depend on which others are evaluated
    assert a[0][1:] != a[1][1:]  # nor are they shared between grasps
    assert trials_for(params, 1, "obj", "franka_panda", [7]) != b  # the config seed enters
    # the documented spreads, each draw clipped at 3 sigma
    r = params["robust"]
    draws = draw_trials({**params, "robust": {**r, "trials": 4001}}, np.random.default_rng(5))[1:]
    f = np.array([t.friction_scale for t in draws])
    assert np.std(f) == pytest.approx(r["friction_sigma_rel"], rel=0.05)
    assert np.all(np.abs(f - 1) <= 3 * r["friction_sigma_rel"] + 1e-12)
    xyz = np.array([t.translation for t in draws])
    assert np.std(xyz, axis=0) == pytest.approx([r["translation_sigma"]] * 3, rel=0.06)
    rot = np.degrees(np.array([t.rotation for t in draws]))
    assert np.std(rot, axis=0) == pytest.approx([r["rotation_sigma_deg"]] * 3, rel=0.06)
    # no spread: every trial is the nominal one
    flat = {**params, "robust": {"trials": 3, "friction_sigma_rel": 0, "mass_sigma_rel": 0, "force_sigma_rel": 0,
                                 "translation_sigma": 0, "rotation_sigma_deg": 0}}
    assert all(t.nominal for t in draw_trials(flat, np.random.default_rng(0)))


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_a_trial_turns_the_hand_about_the_tcp_and_scales_the_physical_settings(grip, params, request):
    from scipy.spatial.transform import Rotation

    from graspfactory.physics.protocol import driver_torque_limit

    g = request.getfixturevalue(grip)
    t = Trial(friction_scale=0.8, mass_scale=1.2, force_scale=0.9, translation=(0.001, -0.002, 0.003),
              rotation=(0.02, -0.01, 0.03))
    obj, width = box_model(), 0.03  # the 2F-85's TCP depth depends on the width: not its open one
    pose = face_grasp(g, width)
    o2, g2, p2, params2 = apply(t, obj, g, pose, width, params)
    assert o2.mass == pytest.approx(1.2 * obj.mass) and obj.mass == 0.2  # the nominal model is untouched
    assert g2.spec["closing_force"] == pytest.approx(0.9 * g.spec["closing_force"])
    if grip == "robotiq":  # the four-bar's driver torque follows the grip force
        assert driver_torque_limit(g2, 0.04) == pytest.approx(0.9 * driver_torque_limit(g, 0.04))
    assert params2["friction"] == pytest.approx(0.8 * params["friction"]) and params["friction"] == 0.5
    tcp = np.array([0.0, 0.0, float(g.tcp_z(width)), 1.0])
    # the TCP at the grasp's width moves by the translation alone; the hand turns by the trial's
    # rotation vector, in the gripper frame
    assert (p2 @ tcp)[:3] - (pose @ tcp)[:3] == pytest.approx(pose[:3, :3] @ np.array(t.translation), abs=1e-12)
    assert np.linalg.inv(pose)[:3, :3] @ p2[:3, :3] == pytest.approx(Rotation.from_rotvec(t.rotation).as_matrix(),
                                                                      abs=1e-12)
    D = pose_delta(t, float(g.tcp_z(width)))
    assert np.array_equal(pose @ D, p2)


def test_audit_replays_a_trial_from_the_settings_the_store_holds(panda, params):
    """What ``audit --trial`` reads back is the trial that was run (each setting in its column)."""
    from graspfactory.physics.audit import stored_trial, stored_trials

    t = Trial(friction_scale=0.8, mass_scale=1.2, force_scale=0.9, translation=(0.001, -0.002, 0.003),
              rotation=(0.02, -0.01, 0.03))
    labels = evaluate_robust(box_model(), panda, face_grasp(panda, 0.05)[None], np.array([0.05]), params,
                             [[NOMINAL, t]])
    p = {**params, "robust": {**params["robust"], "trials": 2}}
    a = {k: v.data for k, v in robust_arrays(labels, p, protocol_for(p, panda)).items()}
    assert stored_trial(a, 0, 1) == t and stored_trial(a, 0, 0) == NOMINAL
    assert a["trial_mean_contact_force"][0, 1] == labels[0].outcomes[1].mean_contact_force
    # the batch the benches replay: every trial of each grasp, grasp by grasp, nominal first
    a.update(object_from_gripper=face_grasp(panda, 0.05)[None], width=np.array([0.05]))
    poses, widths, trials, blocked = stored_trials(a, panda)
    assert trials == [NOMINAL, t] and widths.tolist() == [0.05, 0.05] and not blocked.any()
    assert np.array_equal(poses, np.repeat(a["object_from_gripper"], 2, axis=0))  # both reached their poses
    assert a["trial_approach_stop"].tolist() == [[0.0, 0.0]]


def test_p_counts_the_trials_and_the_threshold_makes_the_label(robotiq, params):
    """A 2 kg box across its faces in the 2F-85: at friction 0.5 the pads' friction (2 x 0.5 x
    96 N, ``squeeze_force``) is five times the 19.6 N weight, at a tenth of it (9.6 N) half the
    weight alone, so that trial drops the box. (At 1 kg, 9.6 N against 9.8 N, the box slid 18 mm
    and stayed: the simulated squeeze then rose above the quasi-static one.)"""
    obj, width = box_model(mass=2.0), 0.05
    trials = [[NOMINAL, Trial(friction_scale=0.1)]]
    labels = evaluate_robust(obj, robotiq, face_grasp(robotiq, width)[None], np.array([width]), params, trials)
    lb = labels[0]
    assert [o.success for o in lb.outcomes] == [True, False], [outcome_dict(o) for o in lb.outcomes]
    assert lb.outcomes[1].failure in ("lost", "slipped")
    assert lb.probability == 0.5 and lb.success(0.5) and not lb.success(0.75)
    assert lb.failure(0.5) == "none" and lb.failure(0.75) == lb.outcomes[1].failure
    # the store's arrays and the record say the same
    p = {**params, "robust": {**params["robust"], "trials": 2, "threshold": 0.75}}
    a = robust_arrays(labels, p, protocol_for(p, robotiq))
    assert a["success_probability"].data.tolist() == [0.5] and a["success"].data.tolist() == [False]
    assert a["nominal_success"].data.tolist() == [True] and a["trial_success"].data.tolist() == [[True, False]]
    assert a["trial_friction_scale"].data.tolist() == [[1.0, 0.1]]
    s = robust_summary(labels, p)
    assert s["success_probability_counts"] == [0, 1, 0] and s["successes"] == 0 and s["nominal_successes"] == 1


def test_robust_labels_do_not_depend_on_workers_or_the_batch(panda, params):
    obj = box_model()
    poses = np.stack([face_grasp(panda, 0.05), face_grasp(panda, 0.03, np.pi / 2)])
    widths = np.array([0.05, 0.03])
    trials = trials_for(params, 0, "box", panda.name, [0, 1])
    one = evaluate_robust(obj, panda, poses, widths, params, trials, workers=1)
    two = evaluate_robust(obj, panda, poses, widths, params, trials, workers=2)
    # grasp 1 alone, its trials drawn for it alone (by its index, not its place in the batch)
    alone = evaluate_robust(obj, panda, poses[1:], widths[1:], params, trials_for(params, 0, "box", panda.name, [1]),
                            workers=1)
    for a, b in zip(one, two):
        assert [repr(outcome_dict(o)) for o in a.outcomes] == [repr(outcome_dict(o)) for o in b.outcomes]
    assert [repr(outcome_dict(o)) for o in one[1].outcomes] == [repr(outcome_dict(o)) for o in alone[0].outcomes]


def test_the_failure_of_a_failed_grasp_is_the_most_frequent_among_its_trials():
    assert robust_failure(["lost", "slipped", "lost", "none"], "slipped") == "lost"
    assert robust_failure(["lost", "slipped"], "slipped") == "slipped"  # a tie: the nominal trial's
    assert robust_failure(["slipped", "lost"], "none") == "lost"  # a tie without it: FAILURES order
    assert robust_failure(["none", "none"], "none") == "none"


def _straddling_table(panda, params, obj, pose, width, normal=(0.0, 0.0, -1.0)):
    """A support plane with this normal through the nominal hand's deepest point (facing the
    hand, as a table beyond the object), and the trials of a grasp index that straddle it: some
    start clear, some more than ``penetration_tolerance`` into it."""
    from graspfactory.physics import stages
    from graspfactory.physics.protocol import below_support, open_width

    opened = open_width(panda, width, params)
    lo, hi = 0.0, 0.1  # bisect for the plane's offset
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        test = np.array([[*normal, -mid]])
        lo, hi = (mid, hi) if below_support(panda, pose[None], np.array([opened]), test)[0] > 0 else (lo, mid)
    plane = np.array([*normal, -hi])
    tol = params["penetration_tolerance"]
    for g in range(50):
        trials = trials_for(params, 0, "box", panda.name, [g])
        st = stages.trial_starts(obj, panda, pose[None], np.array([width]), params, trials, plane[None], "collision")
        if (st.depth > tol).any() and (st.depth <= tol).sum() >= 2:
            return plane, trials, st.depth
    pytest.fail("no grasp index among 50 gives a mixed set of trials")


def test_a_hand_that_would_start_in_the_table_is_an_initial_collision_in_collision_mode(panda, params, monkeypatch):
    """``support_mode="collision"``: the trials whose pose error puts a finger more than
    ``penetration_tolerance`` into the table are ``initial_collision`` and never reach the
    engine; the others are simulated exactly as without the plane."""
    params = {**params, "approach": {**params["approach"], "enabled": False}}  # the table alone (the part's: test_approach.py)
    from graspfactory.physics import stages

    obj, width = box_model(), 0.05
    pose = face_grasp(panda, width)
    plane, trials, depth = _straddling_table(panda, params, obj, pose, width)
    tol = params["penetration_tolerance"]
    assert depth[0] == pytest.approx(0.0, abs=1e-9)  # the nominal hand just touches it
    calls = []
    real = stages.evaluate_grasps
    monkeypatch.setattr(stages, "evaluate_grasps", lambda *a, **k: calls.append(len(a[2])) or real(*a, **k))
    run = lambda support, **kw: evaluate_robust(obj, panda, pose[None], np.array([width]), params, trials,  # noqa: E731
                                                support=support, support_mode="collision", **kw)[0]
    free, table = run(None), run(plane[None])
    assert calls == [len(trials[0]), int((depth <= tol).sum())]  # the blocked trials were not simulated
    for k, (a, b) in enumerate(zip(free.outcomes, table.outcomes)):
        if depth[k] > tol:
            assert (b.success, b.failure, b.failure_phase, b.failure_time) == (False, "initial_collision", 0, 0.0)
        else:
            assert repr(outcome_dict(a)) == repr(outcome_dict(b))
    # a table far beyond the fingers changes nothing; one under the whole hand blocks every trial
    far = run((plane + [0, 0, 0, -0.05])[None])
    assert [repr(outcome_dict(o)) for o in far.outcomes] == [repr(outcome_dict(o)) for o in free.outcomes]
    calls.clear()
    deep = run((plane + [0, 0, 0, 0.03])[None])
    assert calls == [] and deep.probability == 0.0 and deep.failure(0.5) == "initial_collision"


def test_a_hand_that_would_start_in_the_table_stops_where_its_approach_meets_it(panda, params):
    """``support_mode="stop"`` (the default): a trial whose hand would start below the table
    starts moved back along its own approach until it touches it, and is simulated from there;
    the others as without the plane; a hand whose approach leads out of the plane (it would
    have come through the table) is an ``initial_collision``."""
    params = {**params, "approach": {**params["approach"], "enabled": False}}  # the table alone (the part's: test_approach.py)
    from graspfactory.physics import stages
    from graspfactory.physics.protocol import below_support, open_width

    obj, width = box_model(), 0.05
    pose = face_grasp(panda, width)
    # a table the approach meets at 0.5 rad from its normal
    tilted, trials, _ = _straddling_table(panda, params, obj, pose, width, (0.0, np.sin(0.5), -np.cos(0.5)))
    st = stages.trial_starts(obj, panda, pose[None], np.array([width]), params, trials, tilted[None], "stop")
    moved = st.shift > 0
    assert moved.any() and (~moved).any() and not st.blocked.any()
    opened = open_width(panda, width, params)
    for k, t in enumerate(trials[0]):
        T = apply(t, obj, panda, pose, width, params)[2]
        start = apply(t, obj, panda, st.poses[k], width, params)[2]  # where the engine starts it
        if moved[k]:
            # back along its own approach (gripper z), by the depth over the cosine of the angle
            back = np.eye(4)
            back[2, 3] = -st.shift[k]
            np.testing.assert_allclose(np.linalg.inv(T) @ start, back, atol=1e-12)
            assert st.shift[k] == pytest.approx(st.depth[k] / -(tilted[:3] @ T[:3, 2]), rel=1e-12)
            assert below_support(panda, start[None], np.array([opened]), tilted[None])[0] == pytest.approx(0.0, abs=1e-12)
        else:
            assert st.depth[k] == 0.0 and np.array_equal(st.poses[k], pose)
    labels = evaluate_robust(obj, panda, pose[None], np.array([width]), params, trials, support=tilted[None])[0]
    free = evaluate_robust(obj, panda, st.poses, np.full(len(st.poses), width), params, [[t] for t in trials[0]])
    assert [repr(outcome_dict(o)) for o in labels.outcomes] == [repr(outcome_dict(f.outcomes[0])) for f in free]
    # a plane the approach leads out of: the hand came through the table
    out = np.array([0.0, 0.0, 1.0, 0.2])  # its normal along the approach, the whole hand below it
    st = stages.trial_starts(obj, panda, pose[None], np.array([width]), params, trials, out[None], "stop")
    assert st.blocked.all() and not st.shift.any()
    # an approach 10 degrees off the table's plane would slide along it, not stop: blocked too
    # (one plane for every grasp, (4,), is the same as one per grasp)
    a = np.radians(80.0)
    graze, _, _ = _straddling_table(panda, params, obj, pose, width, (0.0, np.sin(a), -np.cos(a)))
    graze = graze + [0, 0, 0, 0.01]  # every hand 1 cm into it
    two = [trials[0], trials[0]]
    one = stages.trial_starts(obj, panda, np.stack([pose, pose]), np.full(2, width), params, two, graze, "stop")
    per = stages.trial_starts(obj, panda, np.stack([pose, pose]), np.full(2, width), params, two,
                                np.stack([graze, graze]), "stop")
    assert one.blocked.all() and not one.shift.any() and np.array_equal(one.depth, per.depth)
    with pytest.raises(ValueError, match="one each per grasp"):
        stages.trial_starts(obj, panda, np.stack([pose, pose]), np.full(2, width), params, trials, graze, "stop")
