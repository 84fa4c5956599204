"""The batched protocol (BatchRun) on observations written by hand: what the criteria make of
them, with no engine in the loop."""

import numpy as np
import pytest

from graspfactory.physics.protocol import BatchRun, Check, closed_target, hand_schedule


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return load_config()["evaluate"]


def _run(gripper, params, n, q):
    p = params
    return BatchRun(gripper, p, p["protocols"][gripper.name], p["dt"], 8, np.full((n, 2), q),
                    (p["finger_stiffness"], p["finger_damping"]), np.full(n, float(gripper.spec["closing_force"])), 0.05)


def _check(n, touching, q, obj_z=None):
    obj = np.tile(np.eye(4), (n, 1, 1))
    if obj_z is not None:
        obj[:, 2, 3] = obj_z
    return Check(touching=np.asarray(touching, dtype=bool).reshape(n, 2), force=np.full(n, 140.0), deepest=np.zeros(n),
                 any_contact=np.asarray(touching, dtype=bool).reshape(n, 2).any(axis=1),
                 finger_q=np.asarray(q, dtype=np.float64).reshape(n, 2), finger_qd=np.zeros((n, 2)),
                 world_from_palm=np.tile(np.eye(4), (n, 1, 1)), world_from_object=obj, com=obj[:, :3, 3],
                 com_velocity=np.zeros((n, 3)))


def _step(run, n, touching, q, obj_z=None):
    ids = np.flatnonzero(run.running)
    every = run.every
    run.chunk(ids)
    run.motion(ids, np.zeros((len(ids), every)), np.zeros((len(ids), every)), np.ones((len(ids), every), dtype=bool))
    c = _check(n, touching, q, obj_z)
    sel = lambda a: a[ids]  # noqa: E731
    run.check(ids, Check(*(sel(getattr(c, f)) for f in c.__dataclass_fields__)))


def test_closing_ends_once_the_grip_is_set_and_a_held_part_succeeds(panda, params):
    """A 50 mm part: both pads touch from the start; the drives reach their force limit once the
    ramp's target is limit / stiffness (7 mm) past the fingers; closing ends grip_hold after
    that, at a check, and the part held still to the end is a success."""
    start, q = 0.0275, 0.025
    run = _run(panda, params, 1, start)
    dt, k, limit = params["dt"], params["finger_stiffness"], panda.spec["closing_force"]
    n_ramp = round(params["close_time"] / dt)
    ramp = lambda s: start + (closed_target(panda) - start) * min((s + 1) / n_ramp, 1.0)  # noqa: E731
    first_set = next(s for s in range(7, 400, 8) if k * (q - ramp(s)) >= limit)
    end = next(s for s in range(first_set, 400, 8) if (s - first_set) * dt >= params["grip_hold"])
    while run.running.any():
        _step(run, 1, [[True, True]], [[q, q]])
    o = run.outcomes()[0]
    assert run.n_close[0] == end + 1
    assert o.success and o.failure == "none" and o.closed_width == pytest.approx(2 * q)
    assert o.slip_translation == pytest.approx(0.0, abs=1e-12) and o.mean_contact_force == pytest.approx(140.0)
    moves, _ = hand_schedule(params["protocols"]["franka_panda"]["phases"], dt)
    assert run.step - 1 >= end + 1 + round(params["settle_time"] / dt) + len(moves) - 1  # ran to the schedule's end


def test_a_gap_longer_than_the_grace_is_lost_dated_from_its_start(panda, params):
    """World 0 keeps both pads on; world 1 loses them at a check after closing: it is lost once the
    gap lasts contact_grace, dated from the gap's first check, in that step's phase; world 0 is
    unaffected by the other's fate."""
    q = 0.025
    run = _run(panda, params, 2, 0.0275)
    gap_at = None
    while run.running.any():
        s = run.step + run.every - 1  # the check this chunk ends at
        apart = not run.closing[1] and s > int(run.n_close[1]) + 80
        if apart and gap_at is None:
            gap_at = s
        _step(run, 2, [[True, True], [not apart, not apart]], [[q, q], [q, q]])
    ok, lost = run.outcomes()
    assert ok.success
    assert lost.failure == "lost" and lost.failure_time == pytest.approx(gap_at * params["dt"])
    assert lost.failure_phase == run.phase_at(1, gap_at)


def test_a_part_that_slides_out_of_the_pads_is_slipped(panda, params):
    """Both pads keep touching, but the part moves 6 cm along the approach axis relative to the
    palm after closing: beyond max_slip, so slipped, not a success."""
    q = 0.025
    run = _run(panda, params, 1, 0.0275)
    while run.running.any():
        _step(run, 1, [[True, True]], [[q, q]], obj_z=None if run.closing[0] else np.array([0.06]))
    o = run.outcomes()[0]
    assert not o.success and o.failure == "slipped" and o.slip_translation == pytest.approx(0.06)


def test_a_start_inside_the_part_is_an_initial_collision(panda, params):
    run = _run(panda, params, 2, 0.0275)
    run.initial(np.arange(2), np.array([-0.002, -0.0005]))
    assert not run.running[0] and run.running[1]
    o = run.out[0]
    assert (o.failure, o.failure_phase, o.failure_time) == ("initial_collision", 0, 0.0)


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_how_far_a_hand_starts_below_a_support_plane(grip, params, request):
    """``below_support``: the hand's deepest box corner below the plane, at the opening it starts
    at, checked against each box's support along the normal (a different formula from the
    corners'), and unchanged by a change of object frame."""
    from scipy.spatial.transform import Rotation
    from conftest import face_grasp

    from graspfactory.physics.protocol import below_support, open_width

    g = request.getfixturevalue(grip)
    width = 0.03
    opened = open_width(g, width, params)
    c, s, a = g.collision_box_arrays(np.array([opened]))
    present = (s[0] > 0).all(axis=1)
    # the fingertips' reach along the approach (gripper z): each box's centre plus its half-extent along z
    reach = max(c[0, j, 2] + 0.5 * np.abs(a[0, j, 2, :]) @ s[0, j] for j in np.flatnonzero(present))
    pose = face_grasp(g, width)  # approach along object +z, no rotation
    tip = reach + pose[2, 3]
    for h in (0.004, 0.0005, 0.0, -0.01):
        plane = np.array([[0.0, 0.0, -1.0, -(tip - h)]])  # a table beyond the object, facing the hand
        assert below_support(g, pose[None], np.array([opened]), plane)[0] == pytest.approx(max(h, 0.0), abs=1e-12)
    # another object frame: the pose and the plane move together, the depth stays
    Q = np.eye(4)
    Q[:3, :3], Q[:3, 3] = Rotation.from_rotvec([0.3, -1.2, 0.7]).as_matrix(), [0.1, -0.2, 0.05]
    n, d = np.array([0.0, 0.0, -1.0]), -(tip - 0.004)
    n2 = Q[:3, :3] @ n
    moved = np.append(n2, d + n2 @ Q[:3, 3])
    assert below_support(g, (Q @ pose)[None], np.array([opened]), moved[None])[0] == pytest.approx(0.004, abs=1e-12)
