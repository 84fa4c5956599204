"""The MJX engine against the MuJoCo C engine on boxes (JAX's CPU backend).

Two compiles, each for a batch of four (about 40 s each on a loaded 2-core CPU; the batch then
runs its 300 steps in about 3 s): the Panda's on a box (a class of one part) and the 2F-85's on the
same box as three convex parts (a class of four); every other run reuses one of them. The protocol
is shortened (the same for both engines) to keep the runs short."""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("mujoco.mjx")

pytestmark = pytest.mark.slow  # each compile takes about 40 s on 2 cores

from graspfactory.physics.engines import mjx as engine  # noqa: E402
from graspfactory.physics.engines import mujoco as c_engine  # noqa: E402
from graspfactory.physics.robust import Trial  # noqa: E402
from graspfactory.physics.stages import protocol_for  # noqa: E402

from conftest import box_model, face_grasp, run_bench  # noqa: E402

# closed_width tolerance (m), MJX against MuJoCo C. Measured on these grasps: Panda up to
# 5.7e-5 in float64 (1.7e-6 in float32), 2F-85 up to 5.0e-4 (4.4e-4 in float32); float32 and
# float64 differ from each other by up to 6e-5, so rounding is not what separates the engines.
# The collider is: on a pad lying flat on a face, MuJoCo C's mesh collision gives four contact
# points per geom pair and MJX's convex collider one (its separating-axis test takes the
# face-face tie for an edge contact), so the box can turn a little between the pads, which
# widens the opening they close to (a turn of 1 degree about the approach axis widens the
# 5 x 3 cm box by 0.5 mm). 1 mm: twice the largest measured, and the band the MuJoCo engine's
# own tests allow about the grasp width.
WIDTH_TOL = {"franka_panda": 1e-3, "robotiq_2f85": 1e-3}


def short(protocol: dict, scale: float = 0.3) -> dict:
    """The gripper's protocol with every phase ``scale`` as long (the same moves, faster): MJX on
    JAX's CPU backend takes about a quarter of a second per step of a batch of four worlds, so the
    protocol's length is most of these tests' time (measured: the 2F-85's batch 68 s at 0.4). The
    C engine gives the cases below the same outcomes at 0.2, 0.25, 0.3 and 0.4 (measured), and
    the first test holds both engines to them at this one; at 0.25 the 2F-85's mean squeeze on
    the heavier box differed between the engines by 15% (174.7 N in MJX, 205.5 in C), over the
    test's 10%, which the transient of a shorter squeeze explains, so 0.3."""
    return dict(protocol, phases=[dict(p, duration=p["duration"] * scale) for p in protocol["phases"]])


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return dict(load_config()["evaluate"], mjx={"impl": "jax", "device": "cpu"})


def grasps(g):
    """Two face grasps that hold (the second with a heavier box, less grip force and less
    friction: the per-world model fields), a TCP 12 mm off centre along the closing axis (the
    left pad starts 7 mm inside the box: initial_collision), and a grasp at friction x 0.004
    (the box slides out: lost)."""
    poses = np.stack([face_grasp(g, 0.05), face_grasp(g, 0.03, np.pi / 2), face_grasp(g, 0.05, offset=(0.012, 0, 0)),
                      face_grasp(g, 0.05)])
    widths = np.array([0.05, 0.03, 0.05, 0.05])
    trials = [Trial(), Trial(mass_scale=1.3, force_scale=0.9, friction_scale=0.8), Trial(),
              Trial(friction_scale=0.004)]
    return poses, widths, trials


EXPECTED = [(True, "none"), (True, "none"), (False, "initial_collision"), (False, "lost")]


def _slabs(cuts, extents=(0.05, 0.03, 0.04)):
    """The box of :func:`box_model` as convex parts: slabs between the heights ``cuts`` (fractions
    of its height), the top one with a roof (its ridge along x at the box's top face, its eaves
    4 mm lower: a hull of 10 vertices and 7 faces, two of them pentagons; the slabs have 8 and 6)."""
    import trimesh

    from graspfactory.physics.protocol import ObjectModel

    hx, hy, hz = np.asarray(extents) / 2
    z = -hz + np.asarray([0.0, *cuts, 1.0]) * 2 * hz
    hulls = []
    for i, (z0, z1) in enumerate(zip(z[:-1], z[1:])):
        top = i == len(z) - 2
        v = [[x, y, h] for x in (-hx, hx) for y in (-hy, hy) for h in (z0, z1 - 0.004 * top)]
        hulls.append(np.array(v + ([[-hx, 0.0, z1], [hx, 0.0, z1]] if top else [])))
    b = trimesh.creation.box(extents)
    return ObjectModel(hulls, 0.2, b.volume, np.zeros(3), b.vertices, b.faces)


#: what each gripper's batch is run on: the Panda's on the box (a shape class of one part), the
#: 2F-85's on the same box as three convex parts (the class of four), so that the shape-class test
#: below reuses both compiles and MJX compiles twice in this file, not three times
OBJECT = {"franka_panda": lambda: box_model(), "robotiq_2f85": lambda: _slabs([0.3, 0.6])}


@pytest.fixture(scope="module")
def runs(params, panda, robotiq):
    """Each gripper's batch in both engines and MJX's timing, run when a test first asks."""
    done = {}

    def get(name):
        if name not in done:
            g = {"franka_panda": panda, "robotiq_2f85": robotiq}[name]
            poses, widths, trials = grasps(g)
            prot = short(protocol_for(params, g))
            ref = c_engine.simulate_batch(OBJECT[name](), g, poses, widths, params, prot, trials)
            got = engine.simulate_batch(OBJECT[name](), g, poses, widths, params, prot, trials)
            done[name] = (ref, got, dict(engine.last_timing))
        return done[name]

    return get


@pytest.mark.parametrize("grip", ["franka_panda", "robotiq_2f85"])
def test_labels_and_closed_widths_match_mujoco(grip, runs, params):
    ref, got, timing = runs(grip)
    assert [(o.success, o.failure) for o in ref] == EXPECTED, ref  # the cases are what they claim
    dt_check = params["dt"] * c_engine.settings(params)["check_every"]
    for i, (a, b) in enumerate(zip(ref, got)):
        assert (b.success, b.failure, b.failure_phase) == (a.success, a.failure, a.failure_phase), (grip, i, a, b)
        if a.failure != "none":
            assert abs(b.failure_time - a.failure_time) <= 2 * dt_check + 1e-9, (grip, i, a, b)
        if a.failure != "initial_collision":
            assert b.closed_width == pytest.approx(a.closed_width, abs=WIDTH_TOL[grip]), (grip, i, a, b)
            assert b.contact_duration == pytest.approx(a.contact_duration, abs=2 * dt_check), (grip, i, a, b)
        else:
            assert np.isnan(b.closed_width)
    # the squeeze: each pad's drive at its limit in both engines (2 pads x the grip force, within 10 %)
    for i in (0, 1):
        assert got[i].mean_contact_force == pytest.approx(ref[i].mean_contact_force, rel=0.1), (grip, i)
    assert timing["compile_s"] > 0 and timing["run_s"] > 0 and timing["n"] == 4


def _same(a, b) -> bool:
    da, db = dataclasses.asdict(a), dataclasses.asdict(b)
    return all(da[k] == db[k] or (isinstance(da[k], float) and np.isnan(da[k]) and np.isnan(db[k])) for k in da)


def test_a_grasp_does_not_depend_on_its_batch(runs, params, panda):
    """The batch in another order (the same compile: the same shape class and batch size) gives
    every grasp the outcome it got in the first order, to the bit; a second run, from the
    compiled cache, with the states kept, gives the same outcomes and a trajectory of every step.
    (A batch of one is another compile, whose XLA code rounds differently from a batch of four:
    measured, closed width 4e-7 m, slip 6e-7 m, mean force 0.1 N of 127, the same labels.)"""
    obj = box_model()
    poses, widths, trials = grasps(panda)
    prot = short(protocol_for(params, panda))
    first = runs("franka_panda")[1]
    order = [1, 3, 0, 2]
    moved = engine.simulate_batch(obj, panda, poses[order], widths[order], params, prot, [trials[i] for i in order])
    assert engine.last_timing["compile_s"] == 0.0  # the first order's compile
    for r, i in enumerate(order):
        assert _same(moved[r], first[i]), (i, moved[r], first[i])
    again = engine.simulate_batch(obj, panda, poses[order], widths[order], params, prot, [trials[i] for i in order],
                                  keep_trajectory=True)
    assert engine.last_timing["compile_s"] == 0.0  # cached: the recording comes from the same compile
    t = again[0].trajectory
    for o in again:
        o.trajectory = {}
    assert all(_same(x, y) for x, y in zip(again, moved))
    steps = engine.last_timing["steps"]
    assert len(t["time"]) == len(t["phase"]) == len(t["object"]) == steps and t["time"][-1] == pytest.approx(
        steps * c_engine.settings(params)["dt"])
    assert t["links"].shape == (steps, 3, 7) and t["link_names"] == ["palm", "left_finger", "right_finger"]
    assert np.allclose(np.linalg.norm(t["object"][:, 3:], axis=1), 1.0)


def test_what_mjx_cannot_run_is_a_clear_error(params, panda):
    """The model with MuJoCo's contact sensors (which MJX's JAX implementation lacks), an impl
    that is not installed and a device JAX does not have: each a ValueError naming the engine."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(c_engine.model_xml(box_model(), panda, params, sensors=True))
    with pytest.raises(ValueError, match="engine mjx: MJX .*cannot step this model: .*[Cc]ontact sensor"):
        engine._put_model(m, "jax", None)
    with pytest.raises(ValueError, match="engine mjx: evaluate.mjx.impl 'mpi'"):
        engine._impl("mpi")
    from mujoco.mjx import warp

    if not warp.WARP_INSTALLED:
        with pytest.raises(ValueError, match="engine mjx: evaluate.mjx.impl 'warp' needs warp-lang"):
            engine._impl("warp")
    with pytest.raises(ValueError, match="engine mjx: evaluate.mjx.device 'tpu:3'"):
        engine._device("tpu:3")


def test_objects_of_one_shape_class_share_a_compile(runs, params, panda, robotiq):
    """Objects whose convex parts differ in number (up to the class's power of two: padding parts
    that never touch) and in their hulls' sizes (padded) run through one compile, and get the
    labels the C engine gives them. The box of the Panda's batch compiled a one-part class, and a
    box of other proportions is in it too (its raw hull arrays, static in MJX's model, differ);
    the 2F-85's batch compiled its three slabs' class of four, and four slabs are in it too."""
    poses, widths, trials = grasps(panda)
    prot = short(protocol_for(params, panda))
    runs("franka_panda")  # the box's class, compiled for a batch of four
    box_class = engine.last_timing["shape_class"]
    engine.simulate_batch(box_model((0.05, 0.032, 0.042)), panda, poses, widths, params, prot, trials)
    assert engine.last_timing["compile_s"] == 0.0 and engine.last_timing["shape_class"] == box_class
    three = runs("robotiq_2f85")[2]  # three slabs: their class, compiled for a batch of four
    assert three["shape_class"][0] == 4 and three["parts"] == 3 and three["compile_s"] > 0
    poses, widths, trials = grasps(robotiq)
    prot = short(protocol_for(params, robotiq))
    four = _slabs([0.2, 0.5, 0.7])
    got = engine.simulate_batch(four, robotiq, poses, widths, params, prot, trials)
    assert engine.last_timing["shape_class"] == three["shape_class"] and engine.last_timing["parts"] == 4
    assert engine.last_timing["compile_s"] == 0.0
    ref = c_engine.simulate_batch(four, robotiq, poses, widths, params, prot, trials)
    assert [(o.success, o.failure) for o in got] == [(o.success, o.failure) for o in ref] == EXPECTED


def test_the_gpu_bench_smoke_reuses_the_box_compile(runs, tmp_path):
    """bench/perf/bench_mjx_gpu.py's smoke mode (its "perf/bench_mjx_gpu.py" run, prepared from
    the pipeline's stores of a box: the mujoco engine's labels, then one MJX batch of 4 worlds on
    JAX's CPU backend), in this file's process: a box in a batch of 4 is the shape class the
    Panda's batch above compiled, so the bench's run reuses that compile (its first call no
    slower than twice the second). The labels repeat and agree with MuJoCo C's."""
    runs("franka_panda")  # the box's class, compiled for a batch of four
    d = run_bench("perf/bench_mjx_gpu.py", [], tmp_path)
    assert d["devices"] and all("cpu" in x.lower() for x in d["devices"])
    (r,) = d["rows"]
    assert r["batch"] == "franka_panda_box" and r["worlds"] == 4 and r["parts"] == 1
    assert r["labels_repeat"] is True and 0.0 <= r["agreement_mujoco"] <= 1.0
    assert r["timing_first"]["compile_s"] == 0.0 and r["timing"]["compile_s"] == 0.0
    assert r["timing_first"]["shape_class"] == r["timing"]["shape_class"]
    assert r["first_call_s"] > 0 and r["run_s"] > 0 and r["first_call_s"] <= 2 * r["run_s"] + 1.0
    assert abs(r["trials_per_s"] - 4 / r["run_s"]) <= 0.05 + 0.01 * 4 / r["run_s"]
    assert r["world_steps_per_s"] is None or r["world_steps_per_s"] > 0
