"""The studies' benches (bench/studies/, and bench/validation/bench_sensitivity.py, a study of how
the labels move with each setting) in their smoke modes, in this process: each writes its one
stamped JSON (checked by ``run_bench``) and the test reads its rows back, so that a bench that
breaks, or whose JSON loses a key the docs render, fails here. Those that need a finished run read
``_common.smoke_results()`` (one small object, both grippers)."""

from __future__ import annotations

import math
import sys

import pytest

from conftest import REPO, bench_module, run_bench

from graspfactory.physics.labels import FAILURES

#: where a failure-mode trial can fail: the protocol's phases, or before any ("start")
PHASES = {"start", "close", "settle", "lift", "rotate", "lower", "shake"}

sys.path.insert(0, str(REPO / "bench"))  # as the benches do
from _common import SMOKE_OBJECT  # noqa: E402


def unit(x) -> bool:
    """A rate: in [0, 1], or NaN where nothing was counted."""
    return x is not None and (math.isnan(x) or 0.0 <= x <= 1.0)


def is_p(p: float, k: int) -> bool:
    """A success probability over k trials: a multiple of 1 / k in [0, 1]."""
    return 0.0 <= p <= 1.0 and math.isclose(p * k, round(p * k), abs_tol=1e-9)


def test_anchors(tmp_path):
    """The Panda's pad, as one box, as 2 x 2 tiles, as 2 x 2 tiles on springs and soft, on a face
    and an edge, in both engines: every case breaks away within the ramp, in twist below twice the
    corner lever and in sliding near mu N; the box's face twist lever is its corners' (1.85 times
    the uniform pressure's), the spring tiles' is less than the rigid tiles'; the tiles make more
    contact points; the soft pad resists twist at its patch's lever (the face's the uniform one),
    an edge less than a face."""
    d = run_bench("studies/bench_anchors.py", [], tmp_path)
    assert (d["mu"], d["mass_kg"], d["ramp_s"]) == (0.5, 1.0, 2.0)
    assert (d["twist_speed_rad_s"], d["slide_speed_m_s"], d["twist_deg"], d["speed_window_s"]) == (1.0, 0.02, 1.0, 0.025)
    rows = d["rows"]
    key = [(r["engine"], r["tiles"], r["case"]) for r in rows]
    assert key == [(e, t, c) for t in ("1x1", "2x2", "2x2s", "soft") for e in ("sapien", "mujoco")
                   for c in ("face", "edge")]
    for r in rows:
        assert r["gripper"] == "franka_panda" and r["load_N"] == 10.0
        assert 0 < r["lever_mm"] <= 2 * r["corner_mm"] * (1 + 1e-6), r
        assert r["over_uniform"] == pytest.approx(r["lever_mm"] / r["uniform_mm"])
        assert 0.9 < r["slide_over_muN"] < 1.2, r  # the ramp overshoots by up to ~10 %
        assert 0 < r["over_uniform_at_1deg"] and 0.9 < r["slide_over_muN_at_1mm"] < 1.2, r
        if r["engine"] == "sapien":  # PhysX's anchors hold until they slide: both criteria agree
            assert r["over_uniform_at_1deg"] == pytest.approx(r["over_uniform"], rel=0.05), r
    face = {(r["engine"], r["tiles"]): r for r in rows if r["case"] == "face"}
    for e in ("sapien", "mujoco"):
        assert face[e, "1x1"]["lever_mm"] == pytest.approx(face[e, "1x1"]["corner_mm"], rel=0.15)
        assert face[e, "2x2"]["contacts"] > face[e, "1x1"]["contacts"]
        assert face[e, "2x2s"]["lever_mm"] < 0.9 * face[e, "2x2"]["lever_mm"]
    # rigid tiles: PhysX's anchors move to the tiles' corners; MuJoCo's solver moves the load out to
    # the outermost points (its largest point force several times the mean), so at 10 N the part
    # slides at about the one box's lever
    assert face["sapien", "2x2"]["lever_mm"] < 0.9 * face["sapien", "1x1"]["lever_mm"]
    assert face["mujoco", "2x2"]["twist_spread"] > 1.5 * face["mujoco", "2x2s"]["twist_spread"]
    edge = {(r["engine"], r["tiles"]): r for r in rows if r["case"] == "edge"}
    for e in ("sapien", "mujoco"):
        soft = face[e, "soft"]
        assert soft["patch_lever_mm"] == pytest.approx(soft["uniform_mm"], rel=0.01)
        # the engine gives the patch's lever, within the ramp's overshoot (the slide's, at 10 N)
        assert soft["lever_over_slide_mm"] == pytest.approx(soft["patch_lever_mm"], rel=0.05), soft
        assert 0.88 < soft["over_uniform"] < 1.18, soft
        assert edge[e, "soft"]["lever_mm"] < soft["lever_mm"]
        assert edge[e, "soft"]["lever_over_slide_mm"] == pytest.approx(edge[e, "soft"]["patch_lever_mm"], rel=0.08)
    for r in rows:
        assert (r["patch_lever_mm"] is None) == (r["tiles"] != "soft"), r


def test_failure_modes(tmp_path):
    """The bench's own kingpin bolt, made and run through the stages here: its head is found, one
    across-flats grasp is drawn, its 30-degree twin made (across corners), both simulated with
    their trials and turned back from their trajectories; each failed trial named with its phase."""
    d = run_bench("studies/bench_failure_modes.py", ["--work", str(tmp_path / "work")], tmp_path)
    assert d["per_class"] == 1 and set(d["hex_heads"]) == set(d["parts"]) == {"kingpin_bolt"}
    assert d["parts"]["kingpin_bolt"]["family"] == "bolt" and d["parts"]["kingpin_bolt"]["dims"]["across_flats"] == 19.0
    assert {"import", "repair", "decompose", "sample", "collide"} <= set(d["stage_seconds"]["kingpin_bolt"])
    assert (tmp_path / "work/parts/kingpin_bolt.stl").exists() and (tmp_path / "work/results.key").exists()
    head = d["hex_heads"]["kingpin_bolt"]
    assert head["across_flats_m"] == pytest.approx(0.019, abs=1e-6) and head["z_range_m"][0] < head["z_range_m"][1]
    assert 0 <= head["flat_angle_deg"] < 60
    rows = {r["class"]: r for r in d["rows"]}
    assert list(rows) == ["across_corners", "across_flats"]
    assert all((r["object"], r["gripper"]) == ("kingpin_bolt", "robotiq_2f85") for r in d["rows"])
    flats, corners = rows["across_flats"], rows["across_corners"]
    assert flats["grasps"] == 1 and int(flats["pool"]) >= 1 and corners["grasps"] in (0, 1)
    (t,) = d["tests"]
    assert (t["failure_class"], t["control_class"]) == ("across_corners", "across_flats")
    assert t["twins_made"] == 1 and t["twins_kept"] == corners["grasps"] <= t["twins_collision_free"] <= 1
    assert t["simulate_s"] > 0 and t["mass_kg"] > 0 and unit(t["auroc"])
    for r in d["rows"]:
        assert len(r["p"]) == r["grasps"] and all(0 <= p <= 1 for p in r["p"])
        assert all(unit(r[k]) for k in ("mean_p", "robust_rate", "nominal_rate", "held_of_started"))
        assert set(r["failed_trials"]) <= set(FAILURES) - {"none"}
        assert sum(r["failed_trials_by_phase"].values()) == sum(r["failed_trials"].values())
        for k in r["failed_trials_by_phase"]:
            reason, phase = k.split(" in ")
            assert reason in r["failed_trials"] and phase in PHASES, k
        assert len(r["head_turn"]["start_deg"]) == len(r["head_turn"]["settled_deg"]) == r["grasps"]
    assert flats["flat_offset_start_deg"] <= 10.0  # across flats: within ANGLE_TOL_DEG of a flat normal
    if corners["grasps"]:
        assert corners["flat_offset_start_deg"] >= 20.0  # across corners: within it of a diagonal
    assert d["seconds"] > 0 and d["definitions"]["ANGLE_TOL_DEG"] == 10.0 and d["settings"]["sample"]["points"] == 200
    # a second run reuses the stores the first made (the key is the config and the parts)
    again = run_bench("studies/bench_failure_modes.py", ["--work", str(tmp_path / "work")], tmp_path / "again")
    assert again["rows"] == d["rows"] and not again["stage_seconds"]["kingpin_bolt"]


def test_failure_modes_name_each_failed_trials_phase():
    """A trial that started in the part fails at the start, the others in the phase they failed in
    (counted by reason and phase; held trials are not counted)."""
    from types import SimpleNamespace as O

    fm = bench_module("studies/bench_failure_modes.py")
    out = lambda ok, f="none", ph=-1: O(success=ok, failure=f, failure_phase=ph, slip_rotation=0.01,  # noqa: E731
                                        motion_closing_angular=0.0)
    labels = [O(probability=0.5, outcomes=[out(True), out(False, "initial_collision", 0)]),
              O(probability=0.0, outcomes=[out(False, "lost", 4), out(False, "lost", 4)])]
    s = fm.summary(labels, 0.5, ["close", "settle", "lift", "rotate", "lower", "shake"])
    assert s["failed_trials"] == {"initial_collision": 1, "lost": 2}
    assert s["failed_trials_by_phase"] == {"initial_collision in start": 1, "lost in lower": 2}
    assert (s["grasps"], s["robust_rate"], s["held_of_started"]) == (2, 0.5, pytest.approx(1 / 3))


def test_sapien_cost(tmp_path):
    """One stored grasp per gripper, a timed round and a profiled one: a rate per gripper, the
    profile's shares adding up to the whole, the same nominal labels in both rounds."""
    d = run_bench("studies/bench_sapien_cost.py", [], tmp_path)
    assert d["per_object"] == 1
    assert [r["gripper"] for r in d["rows"]] == ["franka_panda", "robotiq_2f85"]
    for r in d["rows"]:
        assert r["trials"] == 1 and len(r["per_cpu_s_rounds"]) == 1 and r["per_cpu_s_median"] > 0
    sh = d["profile_shares"]
    assert set(sh) == {"step", "contacts", "build", "protocol", "rest", "profiled_cpu_s"}
    assert sh["profiled_cpu_s"] > 0 and sh["step"] > 0 and all(0 <= v <= 1 for k, v in sh.items() if k != "profiled_cpu_s")
    assert math.isclose(sum(v for k, v in sh.items() if k != "profiled_cpu_s"), 1.0, rel_tol=1e-6)
    assert len(d["nominal_labels"]) == 2
    for success, failure in d["nominal_labels"]:
        assert failure in FAILURES and success == (failure == "none")


def test_sensitivity(tmp_path):
    """Every setting's row on the 2F-85's first stored grasp: one grasp each, rates in [0, 1],
    the failed grasps listed as many as failed, the pose rows' p over their two trials."""
    d = run_bench("validation/bench_sensitivity.py", [], tmp_path)
    assert d["per_object"] == 1 and d["pose_trials"] == 2 and d["nominal"]["robust"]["trials"] >= 1
    assert [(r["setting"], r["value"]) for r in d["rows"]] == [
        ("nominal", "-"), ("friction", 0.3), ("friction", 0.8), ("mass", "x0.5"), ("mass", "x2"),
        ("grip force", "x0.5"), ("grip force", "x1.5"), ("patch radius", "5 mm"),
        ("pose error", "2 mm / 2 deg"), ("pose error", "4 mm / 4 deg")]
    for r in d["rows"]:
        assert not any(k.startswith("franka_panda") for k in r)
        n, rate, failed = r["robotiq_2f85_grasps"], r["robotiq_2f85_success_rate"], r["robotiq_2f85_failed"]
        assert n == 1 and unit(rate) and r["seconds"] > 0
        assert len(failed) == round(n * (1 - rate))
        assert all(f["object"] == SMOKE_OBJECT and f["row"] == 0 and f["failure"] in FAILURES for f in failed)
        if r["setting"] == "pose error":
            assert is_p(r["robotiq_2f85_mean_p"], 2)


def test_held_boxes(tmp_path):
    """The 2F-85's soft pads on one small box at 15 iterations: every case's share of its pads'
    capacity, turn and creep; the summary counts what its cases say."""
    d = run_bench("studies/bench_held_boxes.py", [], tmp_path)
    assert d["criterion"] == {"turn_deg": 3.0, "creep_mm": 2.8} and d["held_share"] == 0.5
    assert d["soft_damping"] == [1e6, 1e3]  # the engine's own
    [s] = d["settings"]
    assert (s["gripper"], s["pad_model"], s["position_iterations"]) == ("robotiq_2f85", "soft", 15)
    rows, summ = s["cases"], s["summary"]
    assert len(rows) == summ["cases"] == 2
    for r in rows:
        assert r["share"] > 0 and r["turn_deg"] >= 0 and r["creep_mm"] >= 0 and r["failure"] in FAILURES
    held = [r for r in rows if r["share"] <= d["held_share"]]
    assert summ["held_cases"] == len(held) and summ["successes"] == sum(r["success"] for r in rows)
    assert summ["over_criterion"] == sum(not r["success"] or r["turn_deg"] > 3.0 or r["creep_mm"] > 2.8 for r in held)
    if held:
        assert summ["turn_max_deg"] == max(r["turn_deg"] for r in held)
    assert d["rows"] == [{"gripper": "robotiq_2f85", "pad_model": "soft", "position_iterations": 15, **summ}]
    arms = [r for r in d["arm_rows"] if r["cases"]]
    assert sum(r["cases"] for r in arms) == summ["cases"] and sum(r["held_cases"] for r in arms) == summ["held_cases"]
