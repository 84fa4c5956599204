"""The MuJoCo engine (CPU): the protocol's physical checks, as SAPIEN's tests hold them, and its
batch's guarantees (labels independent of the batch, the position in it and the threads)."""

import numpy as np
import pytest
import trimesh

pytest.importorskip("mujoco")

from conftest import box_model, check_grasp_recording, face_grasp  # noqa: E402

from graspfactory.physics.engines import mujoco as engine  # noqa: E402
from graspfactory.physics.protocol import squeeze_force  # noqa: E402
from graspfactory.physics.robust import NOMINAL, Trial, trials_for  # noqa: E402
from graspfactory.physics.stages import evaluate_grasps, outcome_dict, protocol_for  # noqa: E402


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return dict(load_config()["evaluate"], engine="mujoco")


def run(obj, g, poses, widths, params, trials=None, workers=1, keep=False):
    return engine.simulate_batch(obj, g, np.asarray(poses), np.asarray(widths, dtype=np.float64), params,
                                 protocol_for(params, g), trials=trials, workers=workers, keep_trajectory=keep)


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_face_grasps_on_a_box_succeed_and_hold_still(grip, params, request):
    g = request.getfixturevalue(grip)
    cases = ((0.05, 0.0), (0.03, np.pi / 2))
    out = run(box_model(), g, [face_grasp(g, w, y) for w, y in cases], [w for w, _ in cases], params)
    for (width, _), o in zip(cases, out):
        assert o.success and o.failure == "none", (grip, width, o)
        # MuJoCo's contacts are soft: each pad sinks a little into the part under the full grip
        assert width - 1e-3 < o.closed_width < width + 1e-3, (grip, width, o.closed_width)
        expected = 2 * squeeze_force(g, width, min(width + 2 * params["open_clearance"], g.max_width))
        assert 0.8 * expected < o.mean_contact_force < 1.25 * expected, (grip, width, o.mean_contact_force, expected)
        # the centre of mass is on the closing axis: nothing turns the box or pulls it through
        assert o.slip_translation < 0.005 and o.slip_rotation < np.radians(5), (grip, width, o)


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_a_start_inside_the_part_is_an_initial_collision(grip, params, request):
    g = request.getfixturevalue(grip)
    width = 0.03
    obj = box_model((width + 2 * 0.02, 0.03, 0.04))  # the fingers start 15 mm inside each face
    (o,) = run(obj, g, [face_grasp(g, width)], [width], params)
    assert (o.success, o.failure, o.failure_phase, o.failure_time) == (False, "initial_collision", 0, 0.0), o


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_very_low_friction_loses_the_grasp(grip, params, request):
    g = request.getfixturevalue(grip)
    p = dict(params, friction=0.005)  # 2 x 70-100 N x 0.005 = 0.7-1 N of friction for 2 N of weight
    (o,) = run(box_model(), g, [face_grasp(g, 0.05)], [0.05], p)
    assert not o.success and o.failure in ("lost", "slipped"), o
    assert o.failure_phase >= 1  # it held while gravity was off


def test_grasp_past_the_corner_fails_with_no_contact(panda, params):
    """Coming from above (object -z), the pads stop 1 cm short of the box's top corners (as in
    SAPIEN's test)."""
    obj = box_model((0.03, 0.03, 0.03))
    T = face_grasp(panda, 0.03, yaw=np.pi / 4)
    T[:3, :3] = T[:3, :3] @ trimesh.transformations.rotation_matrix(np.pi, [1, 0, 0])[:3, :3]
    T[:3, 3] = np.array([0.0, 0.0, 0.015 + 0.01 + panda.spec["pad"]["length"] / 2]) - float(panda.tcp_z(0.03)) * T[:3, 2]
    (o,) = run(obj, panda, [T], [0.03], params)
    assert not o.success and o.failure == "no_contact", o


@pytest.mark.parametrize("pads", ["box", "soft"])
def test_labels_do_not_depend_on_the_batch_its_order_or_the_threads(robotiq, panda, params, pads):
    """Each grasp's outcome (every figure, to the bit) is the same alone, inside a larger batch at
    another place, and on two threads; two runs give the same; with soft pads too."""
    obj = box_model()
    params = dict(params, pad_model=pads)
    for g in (panda, robotiq):
        poses = [face_grasp(g, 0.05), face_grasp(g, 0.03, np.pi / 2), face_grasp(g, 0.05, offset=(0, 0.02, 0.0)),
                 face_grasp(g, 0.04, 0.3, offset=(0.005, 0, 0))]
        widths = [0.05, 0.03, 0.05, 0.04]
        trials = [NOMINAL, Trial(0.8, 1.1, 0.9, (0.001, 0.0, -0.001), (0.0, 0.02, 0.0)), NOMINAL,
                  Trial(1.2, 0.9, 1.1, (0.0, 0.002, 0.0), (0.01, 0.0, 0.03))]
        batch = [outcome_dict(o) for o in run(obj, g, poses, widths, params, trials)]
        again = [outcome_dict(o) for o in run(obj, g, poses, widths, params, trials, workers=2)]
        rev = [outcome_dict(o) for o in run(obj, g, poses[::-1], widths[::-1], params, trials[::-1])][::-1]
        alone = [outcome_dict(run(obj, g, [poses[i]], [widths[i]], params, [trials[i]])[0]) for i in (1, 3)]
        assert repr(batch) == repr(again) == repr(rev)
        assert repr(alone) == repr([batch[1], batch[3]])


@pytest.mark.parametrize("pads", ["box", "soft"])
def test_an_error_in_one_world_leaves_the_others_as_they_were(panda, params, monkeypatch, pads):
    """mujoco.batch's contract: when MuJoCo raises in some worlds of a rollout, those keep their
    state and the others run the chunk to its end. A world that raises is ``unstable``; the
    others' outcomes are what they are without the error (each chunk stepped once; with soft pads,
    each step of it)."""
    from mujoco.batch import Batch, SimulationError

    params = dict(params, pad_model=pads)
    when = 20 if pads == "box" else 160
    obj = box_model()
    poses, widths = [face_grasp(panda, 0.05), face_grasp(panda, 0.03, np.pi / 2)], [0.05, 0.03]
    clean = [outcome_dict(o) for o in run(obj, panda, poses, widths, params)]
    real, calls = Batch.rollout, []

    def rollout(self, nstep, control=None, record=("qpos",), ids=None, out=None, **kw):
        calls.append(1)
        ids = np.asarray(ids)
        if len(calls) != when or 0 not in ids:  # world 0 raises mid-protocol
            return real(self, nstep, control=control, record=record, ids=ids, out=out, **kw)
        keep = ids != 0
        got = real(self, nstep, control=np.asarray(control)[keep], record=record, ids=ids[keep], **kw)
        for k, v in (out or {}).items():
            v[keep] = got[k]
        raise SimulationError(np.array([0]), "injected")

    monkeypatch.setattr(Batch, "rollout", rollout)
    failed, other = run(obj, panda, poses, widths, params)
    assert failed.failure == "unstable", outcome_dict(failed)
    assert repr(outcome_dict(other)) == repr(clean[1])


def test_robust_trials_through_evaluate_grasps_and_a_recording(tmp_path, panda, params):
    """The stage's entry point runs the engine on the trials, and a recorded re-simulation (with
    its states) repeats each label, as write_recording checks."""
    from graspfactory.physics.record import Recorder

    obj = box_model()
    poses = np.array([face_grasp(panda, 0.05), face_grasp(panda, 0.03, np.pi / 2)])
    trials = trials_for(dict(params, robust={"trials": 3}), 0, "box", panda.name, np.arange(2))
    flat = [t for ts in trials for t in ts]
    out = evaluate_grasps(obj, panda, np.repeat(poses, 3, axis=0), np.repeat([0.05, 0.03], 3), params, trials=flat)
    again = evaluate_grasps(obj, panda, poses[1:], np.array([0.03]), params, trials=[flat[3]], keep_trajectory=True)[0]
    assert (again.success, again.failure, again.mean_contact_force) == (out[3].success, out[3].failure,
                                                                         out[3].mean_contact_force)
    t = again.trajectory
    assert len(t["time"]) == len(t["object"]) == len(t["links"]) == len(t["phase"]) > 100
    assert t["link_names"][0] == "palm" and len(t["link_boxes"]) == len(t["link_names"])
    rec = Recorder(str(tmp_path / "r.rrd"), "box", panda.name, obj.vertices, obj.faces, {"engine": "mujoco"})
    rec.log_grasp(3, {"success": again.success, "failure": again.failure}, t)
    rec.close()
    read = check_grasp_recording(tmp_path / "r.rrd", 3, again.success, again.failure)
    assert len(read["frames"]["/world/object"][3]) == len(t["time"])  # every state went in


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_pads_do_not_sink_into_a_light_part(grip, params, request):
    """MuJoCo's contact softness is mass-normalised: at its default impedance a 5 g part gripped
    with the full force let each pad sink 5 mm into it. The model's impedance keeps that under the
    1 mm penetration tolerance for the default set's lightest part, 15.7 g (config schema,
    evaluate.mujoco.solimp)."""
    g = request.getfixturevalue(grip)
    (o,) = run(box_model((0.01, 0.03, 0.04), 0.0157), g, [face_grasp(g, 0.01)], [0.01], params)
    assert o.success, o
    assert 0.5 * (0.01 - o.closed_width) < params["penetration_tolerance"], o.closed_width


def test_a_part_mujoco_cannot_take_is_a_clear_error(panda, params):
    """A convex part MuJoCo cannot compile (coplanar points) raises EngineModelError with
    MuJoCo's reason, which the evaluate stage turns into a rejection of that object."""
    from graspfactory.physics.engines import EngineModelError
    from graspfactory.physics.protocol import ObjectModel

    flat = np.array([[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0], [0.01, 0.01, 0]], dtype=np.float64)
    with pytest.raises(EngineModelError, match="coplanar"):
        run(ObjectModel([flat], 0.1, 1e-6, np.zeros(3)), panda, [face_grasp(panda, 0.02)], [0.02], params)


def _shifted(obj, shift):
    """The same part with its mesh frame moved: every vertex at ``shift`` (m) from where it was."""
    from graspfactory.physics.protocol import ObjectModel

    return ObjectModel([h + shift for h in obj.hulls], obj.mass, obj.volume, obj.com + shift)


def test_a_part_far_from_its_mesh_origin_is_gripped_as_the_same_part_centred(panda, params):
    """A mesh's origin can lie far from its part (ACRONYM's Table: 3.0 m from its centre of mass).
    Where the part is put in the mesh frame changes nothing physical, so the same grasps (in the
    moved frame) get the same outcomes. With the free joint at the mesh origin, MuJoCo stepped that
    origin, 3 m from the box, and the 50 mm box held across its faces was lost as the hand turned
    back (phase lower)."""
    obj, shift = box_model(), np.array([2.75, 1.2, 0.1])
    cases = ((0.05, 0.0), (0.03, np.pi / 2))
    poses = np.array([face_grasp(panda, w, y) for w, y in cases])
    T = np.eye(4)
    T[:3, 3] = shift
    widths = [w for w, _ in cases]
    centred = run(obj, panda, poses, widths, params)
    moved = run(_shifted(obj, shift), panda, T @ poses, widths, params)
    for a, b in zip(centred, moved):
        assert a.success and b.success and b.failure == "none", (a, b)
        assert b.closed_width == pytest.approx(a.closed_width, abs=1e-4), (a, b)
        assert b.slip_translation == pytest.approx(a.slip_translation, abs=1e-3), (a, b)
        assert b.slip_rotation == pytest.approx(a.slip_rotation, abs=1e-2), (a, b)


def test_a_freely_spinning_part_keeps_its_centre_of_mass_still(panda, params):
    """No force on it: whatever it spins about, its centre of mass stays where it is, however far
    its mesh origin is (here 3 m, at 10 rad/s for 0.1 s; with the free joint at the mesh origin
    it moved 60 mm). And the pose the engine reads is the mesh frame's (the grasps' frame)."""
    import mujoco

    shift = np.array([3.0, 0.0, 0.0])
    st = engine.setup(_shifted(box_model(), shift), panda, np.array([face_grasp(panda, 0.05)]), np.array([0.05]), params)
    m, lay = st.model, st.layout
    m.opt.gravity[:] = 0.0
    d = mujoco.MjData(m)
    d.qpos[:] = st.qpos[0]
    d.qpos[lay.obj_qadr:lay.obj_qadr + 3] += 10.0  # far from the hand
    mujoco.mj_forward(m, d)
    W = engine._poses(d.sensordata[lay.sens["obj_pos"]][None], d.sensordata[lay.sens["obj_quat"]][None])[0]
    c0 = d.xipos[lay.obj_body].copy()
    # 10 rad/s about the world y axis, the centre of mass at rest (the free joint's velocity:
    # its origin's in the world frame, then the spin in the body frame)
    omega = np.array([0.0, 10.0, 0.0])
    dof = int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "object")])
    d.qvel[dof:dof + 3] = np.cross(omega, d.xpos[lay.obj_body] - c0)
    d.qvel[dof + 3:dof + 6] = d.xmat[lay.obj_body].reshape(3, 3).T @ omega
    for _ in range(int(round(0.1 / m.opt.timestep))):
        mujoco.mj_step(m, d)
    assert np.linalg.norm(d.xipos[lay.obj_body] - c0) < 1e-6
    # the mesh frame's pose puts the box's centre (at shift in its mesh frame) at the centre of mass
    assert np.allclose(W[:3, :3] @ shift + W[:3, 3], c0, atol=1e-9)


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_soft_pads_hold_face_grasps_by_their_tendons(grip, params, request, monkeypatch):
    """Soft pads (evaluate.pad_model soft): each pad's box and the part frictionless (condim 1),
    every other hand geom meets the part with mu, the pads' friction their tendons'
    (engines.mujoco.add_soft_friction). Face grasps on the box hold as with the box pads, the
    tendons' last lever a face's (the uniform pad's); with the tendons' friction set to 0 a box
    under the pads' height (12 mm) drops."""
    import mujoco

    from graspfactory.physics.pads import uniform_rectangle_lever

    g = request.getfixturevalue(grip)
    p = dict(params, pad_model="soft")
    cases = ((0.05, 0.0), (0.03, np.pi / 2))
    seen = {}
    set_ = engine.SoftFriction.set

    def watch(self, *a, **k):
        set_(self, *a, **k)
        seen.setdefault(id(self), []).append(list(self.levers))

    monkeypatch.setattr(engine.SoftFriction, "set", watch)
    out = run(box_model(), g, [face_grasp(g, w, y) for w, y in cases], [w for w, _ in cases], p)
    for (width, _), o in zip(cases, out):
        assert o.success and o.failure == "none", (grip, width, o)
        assert o.slip_translation < 0.005 and o.slip_rotation < np.radians(5), (grip, width, o)
    pad = g.spec["pad"]
    first = next(iter(seen.values()))[-1]  # the first world's
    uniform = uniform_rectangle_lever(pad["width"] / 2, pad["length"] / 2)
    if grip == "panda":  # the whole pad on the box's 30 x 40 mm face
        assert first == pytest.approx([uniform] * 2, rel=0.02)
    else:  # the 2F-85's 37.5 mm pad reaches past the face's edge: a part of the pad's rectangle
        assert all(0.5 * uniform < r < uniform for r in first), first
    m = engine.model_spec(box_model(), g, p).compile()
    geom = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)  # noqa: E731
    lay = engine.Layout(m, engine.hand_model(g, g.max_width, p))
    boxes = [geom(f"{n}_box") for n in lay.pads]
    part = [i for i in range(m.ngeom) if m.geom_bodyid[i] == lay.obj_body]
    rest = [i for i in range(m.ngeom) if m.geom_bodyid[i] != lay.obj_body and i not in boxes and m.geom_contype[i]]
    assert all(m.geom_condim[i] == 1 and m.geom_friction[i, 0] == 0 for i in boxes + part)
    assert rest and all(m.geom_condim[i] == 3 and m.geom_friction[i, 0] == p["friction"] for i in rest)
    monkeypatch.setattr(engine.SoftFriction, "set", lambda self, *a, **k: set_(self, *a[:-1], mu=0.0))
    small = box_model((0.05, 0.03, 0.012), mass=0.1)
    o = run(small, g, [face_grasp(g, 0.05)], [0.05], p)[0]
    assert not o.success and o.failure in ("lost", "slipped", "no_contact"), (grip, o)
