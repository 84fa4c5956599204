"""bench/perf/bench_default_run.py's smoke mode: the workflow itself (Snakemake, one default object,
one gripper, tiny sampling) run by the bench, and its summary read back."""

from __future__ import annotations

import json

import pytest
from conftest import run_bench

pytestmark = [pytest.mark.slow, pytest.mark.workflow]


def test_default_run(tmp_path):
    d = run_bench("perf/bench_default_run.py", ["--work", str(tmp_path / "work")], tmp_path / "out")
    assert d["objects"] == 1 and d["reused"] is False and d["wall_s"] > 0 and d["cores"] >= 1
    (g,) = d["grippers"]
    s = d["grippers"][g]
    assert s["objects"] == 1 and s["evaluated"] == 3 and 0 <= s["successes"] <= 3
    assert s["success_rate"] == pytest.approx(s["successes"] / 3)
    assert sum(s["p_counts"].values()) == 3 and sum(s["failures"].values()) == 3
    assert all(0.0 <= float(p) <= 1.0 for p in s["p_counts"]) and 0.0 <= s["mean_p"] <= 1.0
    a = s["approach"]  # the trials' stops on their way in, and collide's unreachable candidates
    assert a["trials"] >= 3 and a["trials"] % 3 == 0 and 0 <= a["trials_stopped"] <= a["trials"]
    assert 0 <= a["nominal_stopped"] <= 3
    assert (a["nominal_stop_mm"] is None) == (a["nominal_stopped"] == 0)
    assert 0 <= s["dropped_on_approach"] <= s["candidates"] - s["collision_free"]
    t = s["trial_stops"]  # the same trials read from the eval stores: their stop distances
    assert (t["trials"], t["stopped"]) == (a["trials"], a["trials_stopped"])
    assert sum(t["histogram_mm"].values()) == t["stopped"] and len(t["histogram_mm"]) == 7
    assert (t["median_mm"] is None) == (t["stopped"] == 0)
    if t["stopped"]:
        assert 0 < t["median_mm"] <= t["p90_mm"] <= t["max_mm"]
    assert d["benchmark"] == [] and d["training"] == []  # the default config scores no baseline
    assert d["log_wall_s"] is None  # a run the bench timed itself
    (row,) = d["rows"]
    assert row["object"] == "kingpin_nut" and row["gripper"] == g and row["evaluated"] == 3
    for rule in ("import_object", "repair", "sample", "collide", "cluster", "evaluate", "merge", "stats"):
        assert d["rule_seconds"][rule] > 0, rule
    run = json.loads((tmp_path / "work" / "run.json").read_text())
    assert run["wall_s"] == d["wall_s"] and run["cores"] == d["cores"]
    # --reuse summarises the same run without running it
    again = run_bench("perf/bench_default_run.py", ["--work", str(tmp_path / "work"), "--reuse"], tmp_path / "again")
    assert again["wall_s"] is None and again["grippers"] == d["grippers"] and again["rows"] == d["rows"]
    # its Snakemake logs (where --quiet let them hold job times) span at most the run's wall time
    assert again["log_wall_s"] is None or 0 <= again["log_wall_s"] <= d["wall_s"] + 1


def _bench_module():
    from conftest import bench_module

    return bench_module("perf/bench_default_run.py")


def test_the_learned_baselines_training_is_summarised_per_seed(tmp_path):
    """Where the config names the learned baseline, each seed's run of its train.json is a row."""
    module = _bench_module()
    model = tmp_path / "results" / "benchmark" / "franka_panda" / "model"
    model.mkdir(parents=True)
    runs = [{"seed": k, "checkpoint": f"seed{k}/model.pt", "steps": 2000, "trained_steps": 2000, "seconds": 60.0 + k,
             "final_loss": 0.5 - k / 10, "checkpoint_bytes": 1000 + k, "train_objects": 160} for k in (0, 1)]
    (model / "train.json").write_text(json.dumps({"threads": 1, "runs": runs}))
    assert module.training_summary(tmp_path, ["franka_panda"], ["prior"]) == []
    rows = module.training_summary(tmp_path, ["franka_panda"], ["prior", "learned"])
    assert [(r["gripper"], r["seed"], r["seconds"], r["final_loss"], r["checkpoint_bytes"], r["threads"]) for r in rows] == [
        ("franka_panda", 0, 60.0, 0.5, 1000, 1), ("franka_panda", 1, 61.0, 0.4, 1001, 1)]


def test_the_benchmarks_baselines_are_summarised_per_gripper(tmp_path):
    """Each baseline's benchmark.json gives one row: its overall figures, the interval's ends and
    each seed's rate flat (the docs' table reads them)."""
    module = _bench_module()
    for b, rate in (("prior", 0.9), ("learned", 0.8)):
        folder = tmp_path / "results" / "benchmark" / "franka_panda" / b
        folder.mkdir(parents=True)
        overall = {"objects": 2, "failed": 0, "grasps": 40, "successes": int(40 * rate), "success_rate": rate,
                   "wilson95": [rate - 0.1, rate + 0.05], "success_rate_by_seed": {"0": rate, "1": rate - 0.02},
                   "collision_rate": 0.0, "coverage": 0.5, "emd": 0.03}
        (folder / "benchmark.json").write_text(json.dumps({"split": "test", "grasps": 10, "seeds": [0, 1],
                                                           "overall": overall}))
    rows = module.benchmark_summary(tmp_path, ["franka_panda"], ["prior", "learned"])
    assert [(r["baseline"], r["success_rate"], r["wilson95_low"], r["wilson95_high"], r["success_rate_seed0"],
             r["success_rate_seed1"], r["grasps_per_seed"], r["asked"]) for r in rows] == [
        ("prior", 0.9, 0.9 - 0.1, 0.9 + 0.05, 0.9, 0.9 - 0.02, 10, 2),
        ("learned", 0.8, 0.8 - 0.1, 0.8 + 0.05, 0.8, 0.8 - 0.02, 10, 2)]
    assert [r["pooled_success_rate"] for r in rows] == [36 / 40, 32 / 40]


def test_a_reused_runs_wall_is_its_snakemake_logs_spans(tmp_path):
    """--reuse on a run made elsewhere: its wall time is each Snakemake log's first to last job
    time, summed over the invocations (a run resumed once has two logs)."""
    module = _bench_module()
    logs = tmp_path / ".snakemake" / "log"
    assert module.log_wall_s(tmp_path) is None
    logs.mkdir(parents=True)
    (logs / "a.snakemake.log").write_text("Building DAG of jobs...\n[Thu Dec 24 15:44:51 2026]\nrule x:\n"
                                          "[Thu Dec 24 15:46:21 2026]\nFinished job 1.\n")
    (logs / "b.snakemake.log").write_text("[Thu Dec 24 23:59:50 2026]\nrule y:\n[Fri Dec 25 00:00:20 2026]\n")
    (logs / "c.snakemake.log").write_text("Nothing to be done.\n")
    assert module.log_wall_s(tmp_path) == 90 + 30
