"""The performance benches (bench/perf/) in their smoke modes, in this process: each writes its one
stamped JSON (checked by ``run_bench``) and the test reads its rows back (counts equal to what the
smoke mode asks for, rates in [0, 1], times positive, names from the known sets), so that a bench
that breaks, or whose JSON loses a key the docs render, fails here. Those that need a finished run
read ``_common.smoke_results()`` (one small object, both grippers)."""

from __future__ import annotations

import math
import sys

import pytest
from conftest import REPO, bench_module, run_bench

sys.path.insert(0, str(REPO / "bench"))  # as the benches do
from _common import SMOKE_OBJECT, SMOKE_OVERRIDES, smoke_config  # noqa: E402

GRIPPERS = ["franka_panda", "robotiq_2f85"]


def unit(x) -> bool:
    return x is not None and 0.0 <= x <= 1.0


def positive(*xs) -> bool:
    return all(x is not None and x > 0 and math.isfinite(x) for x in xs)


@pytest.mark.slow  # runs Snakemake's DAG or the tiny workflow's stages: more than a few seconds
def test_throughput(tmp_path):
    """The smoke results read as a finished run: one job per object stage, one per gripper stage
    and gripper, the evaluated grasps the smoke config asks for, every rule's threads from the
    workflow, and a projection from positive rates."""
    d = run_bench("perf/bench_throughput.py", [], tmp_path)
    assert d["objects"] == 1 and d["grippers"] == GRIPPERS and d["wall_s"] is None
    assert d["end_to_end_objects_per_hour_per_core"] is None
    per_object = {"import_object", "repair", "decimate", "decompose"}
    per_gripper = {"sample", "collide", "cluster", "evaluate"}
    stages = {r["stage"]: r for r in d["stages"]}
    assert set(stages) == per_object | per_gripper
    for name, r in stages.items():
        assert r["jobs"] == (1 if name in per_object else len(GRIPPERS)), r
        assert r["threads"] == d["threads"][name] >= 1
        assert positive(r["wall_s_per_job"], r["core_s_per_object"], r["cpu_s_per_object"], r["objects_per_hour_per_core"])
        assert r["max_rss_mb"] is None and r["jobs_without_memory_figure"] == r["jobs"]  # NA: run in one process
    asked = SMOKE_OVERRIDES["evaluate"]["max_grasps"]
    assert d["evaluated_grasps"] == {g: asked[g] for g in GRIPPERS}
    assert all(positive(d[k][g]) for k in ("whole_job_grasps_per_s_per_core", "whole_job_grasps_per_cpu_s",
                                           "evaluate_core_s", "evaluate_cpu_s") for g in GRIPPERS)
    p = d["projection"]
    assert p["objects"] == {"franka_panda": 14690, "robotiq_2f85": 33710}
    assert positive(p["total_core_hours"], p["days_on_1000_cores"], p["cores_for_65_grasps_per_s"])
    assert math.isclose(p["total_core_hours"], p["evaluate_core_hours_total"] + p["other_stages_core_hours"])
    assert "paper_job" not in d


def test_evaluate_references_run_at_least_the_floor_of_position_iterations():
    """Each reference runs twice the fast run's position iterations or REFERENCE_ITERATIONS,
    whichever is more, per gripper and for the default; half the step and twice the velocity
    iterations; the independent ones change only what they say (offset, stride, grip_hold, PCM)."""
    be = bench_module("perf/bench_evaluate.py")
    floor = be.REFERENCE_ITERATIONS
    fast = dict(smoke_config()["evaluate"], position_iterations={"franka_panda": 40, "robotiq_2f85": floor},
                default_position_iterations=15, velocity_iterations=2)
    refs = be.references(fast, GRIPPERS, {}, be.REFERENCES)
    assert list(refs) == list(be.REFERENCES)
    for name, r in refs.items():
        assert r["position_iterations"] == {"franka_panda": floor, "robotiq_2f85": 2 * floor}, name
        assert r["default_position_iterations"] == floor and r["velocity_iterations"] == 4
        assert math.isclose(r["dt"], fast["dt"] / 2)
    assert refs["derived"]["pcm"] == fast["pcm"] and refs["derived"]["grip_hold"] == fast["grip_hold"]
    for name, pcm in (("independent_pcm_on", True), ("independent_pcm_off", False)):
        r = refs[name]
        assert r["pcm"] == {g: pcm for g in GRIPPERS} and r["grip_hold"] is None and r["check_every"] == 1
        assert math.isclose(r["contact_offset"], fast["contact_offset"] / 2)


@pytest.mark.slow
def test_evaluate(tmp_path):
    """One gripper's two grasps of the smoke object: the whole job (a fresh process) and the
    in-process simulation give the same labels, every robust trial ran, rates and agreements in
    range, and the summary counts the row."""
    d = run_bench("perf/bench_evaluate.py", [], tmp_path)
    trials = smoke_config()["evaluate"]["robust"]["trials"]
    (r,) = d["rows"]
    assert (r["set"], r["gripper"], r["object"], r["grasps"], r["trials"]) == ("default", "franka_panda", SMOKE_OBJECT, 2, trials)
    assert r["job_labels_match"] is True and r["hulls"] >= 1
    assert positive(r["sim_per_s"], r["sim_s"], r["whole_job_s"], r["whole_job_per_s"], r["sim_per_cpu_s"],
                    r["whole_job_per_cpu_s"], r["whole_job_trials_per_cpu_s"], r["derived_per_s"])
    assert unit(r["success_rate"]) and unit(r["derived_agreement"]) and unit(r["derived_success_rate"])
    assert all(0 <= i < 2 for i in r["derived_disagree"])
    assert math.isclose(r["derived_agreement"], 1 - len(r["derived_disagree"]) / 2)
    assert "independent_pcm_on_agreement" not in r and list(d["references"]) == ["derived"]
    (s,) = d["summary"]
    assert (s["objects"], s["grasps"], s["jobs_whose_labels_differ"]) == (1, 2, 0)
    assert d["per_object"] == 2 and d["sets"]["default"]["objects"] == [SMOKE_OBJECT]
    # the smoke's one variant (half the step) on the same grasps, held to the same reference
    assert list(d["variants"]) == ["half_step"] and math.isclose(d["variants"]["half_step"]["dt"], d["fast"]["dt"] / 2)
    v = r["variants"]["half_step"]
    assert positive(v["cpu_s"]) and unit(v["success_rate"]) and unit(v["derived_agreement"])
    assert math.isclose(v["derived_agreement"], 1 - len(v["derived_disagree"]) / 2)
    assert all(0 <= i < 2 for i in v["differs_from_fast"])
    fast_row, var_row = d["variants_summary"]
    assert (fast_row["variant"], var_row["variant"], fast_row["grasps"], var_row["grasps"]) == ("fast", "half_step", 2, 2)
    assert fast_row["derived_agreement"] == s["derived_agreement"] and fast_row["differs_from_fast"] == 0
    assert var_row["differs_from_fast"] == len(v["differs_from_fast"])
    assert not list(tmp_path.glob("*.partial.json"))


def test_grasps(tmp_path):
    """One object, one gripper: candidates sampled, a collision-free subset, the naive reference on
    20 of them agreeing with collide (the same boxes), positive rates."""
    d = run_bench("perf/bench_grasps.py", [], tmp_path)
    (r,) = d["rows"]
    assert (r["gripper"], r["object"]) == ("franka_panda", SMOKE_OBJECT)
    assert 0 < r["collision_free"] <= r["candidates"]
    assert r["naive_agreement"] == 1.0
    assert positive(r["sample_s"], r["sample_per_s"], r["collide_s"], r["collide_per_s"], r["naive_per_s"],
                    r["naive_build_ms"], r["speedup"])
    assert math.isclose(r["sample_collide_s"], r["sample_s"] + r["collide_s"])
    (s,) = d["summary"]
    assert s["gripper"] == "franka_panda" and s["speedup_min"] == s["speedup_max"] == r["speedup"]
    assert d["config"]["sample"]["points"] == SMOKE_OVERRIDES["sample"]["points"]


def test_cluster(tmp_path):
    """Two sizes, three variants each: the forced variants use their method, at most the clusters
    asked for, a covering radius at least the mean distance, and the ratios to exact."""
    d = run_bench("perf/bench_cluster.py", [], tmp_path)
    rows = d["rows"]
    assert [(r["n"], r["variant"]) for r in rows] == [(n, v) for n in (200, 400) for v in ("auto", "exact", "two-level")]
    assert d["clusters"] == 20
    for r in rows:
        assert r["method"] in ("exact", "two-level") and r["blocks"] >= 1
        assert 0 < r["clusters"] <= 20 and r["seconds"] > 0
        assert r["cover_max"] >= r["cover_mean"] > 0
        if r["variant"] != "auto":
            assert r["method"] == r["variant"]
        if r["variant"] == "two-level":
            assert r["blocks"] > 1 and positive(r["mean_vs_exact"], r["max_vs_exact"])


def test_dataset(tmp_path):
    """A handful of synthetic objects merged and read back: every step timed, the merge's counts
    those asked for, the pass reading every row of the train split."""
    d = run_bench("perf/bench_dataset.py", [], tmp_path)
    assert (d["objects"], d["grasps"], d["workers"]) == (8, 4000, 1) and d["store_bytes"] > 0
    steps = [r["step"] for r in d["rows"]]
    assert steps == ["merge", "open", "random access (one object)", "random access (poses, labels, mesh)",
                     "pass over train"]
    assert all(positive(r["seconds"]) for r in d["rows"])
    assert d["rows"][0]["detail"].startswith("8 objects, 4000 grasps,")
    assert d["rows"][1]["detail"] == "8 objects"


def test_decompose(tmp_path):
    """The smoke object decomposed before and after, its parts' distance to the surface, and the
    labels of two grasps per gripper compared between the two decompositions."""
    d = run_bench("perf/bench_decompose.py", [], tmp_path)
    (r,) = d["rows"]
    assert r["object"] == SMOKE_OBJECT and r["before_parts"] >= 1 and r["after_parts"] >= 1
    assert positive(r["before_wall_s"], r["after_wall_s"], r["bound_p99_mm"], r["bound_max_mm"], r["after_chamfer_mm"])
    assert r["after_hausdorff_mm"] >= r["after_p99_mm"] >= r["after_p95_mm"] >= 0
    assert [(x["object"], x["gripper"], x["grasps"]) for x in d["labels"]] == [(SMOKE_OBJECT, g, 2) for g in GRIPPERS]
    assert all(unit(x["agreement"]) and 0 <= x["same"] <= 2 for x in d["labels"])
    s = d["summary"]
    assert s["objects"] == 1 and s["label_grasps"] == 4 and unit(s["label_agreement"])
    assert d["per_object"] == 2


@pytest.mark.slow  # runs Snakemake's DAG or the tiny workflow's stages: more than a few seconds
@pytest.mark.workflow
def test_dag(tmp_path):
    """Dry runs of 2 and 4 copies of the default objects, and the restart at 4 with the first
    half's outputs present: every job of those objects found, fewer jobs left to plan, the figures
    per object computed from the measured ones."""
    d = run_bench("perf/bench_dag.py", ["--work", str(tmp_path / "work")], tmp_path / "out")
    rows = {r["objects"]: r for r in d["rows"]}
    assert set(rows) == {2, 4} and not any(r.get("skipped") for r in rows.values())
    for n, r in rows.items():
        assert positive(r["wall_s"], r["cpu_s"], r["peak_gb"])
        assert r["ms_per_object"] == pytest.approx(1000 * r["wall_s"] / n)
    assert rows[4]["marginal_ms_per_object"] == pytest.approx(
        1000 * (rows[4]["wall_s"] - rows[2]["wall_s"]) / 2)
    r = d["restart"]
    assert r["objects"] == 4 and r["objects_present"] == 2
    # 12 jobs per object (both grippers), all of the first half's present, and the aggregating ones
    assert r["jobs_present"] == 12 * 2 and r["jobs_in_dag"] == 12 * 4 + 7
    assert positive(r["wall_s"], r["peak_gb"])
