"""The validation benches (bench/validation/: GRASPA, ACRONYM, the analytic limits, the mesh
repair) in their smoke modes, in this process: each writes its one stamped JSON (checked by
``run_bench``) and the test reads its rows back, so that a bench that breaks, or whose JSON loses a
key the docs render, fails here. Each takes the external data's folder from ``require_validation``
(marked ``validation``) and a slice of it (each bench's ``SMOKE``)."""

from __future__ import annotations

import math

import pytest
from conftest import require_validation, run_bench
from graspfactory.physics.labels import FAILURES


def unit(x) -> bool:
    """A rate or an AUROC: in [0, 1] (an AUROC is NaN where one class is empty)."""
    return x is not None and (math.isnan(x) or 0.0 <= x <= 1.0)


@pytest.mark.validation
def test_mesh(tmp_path):
    """One default object and four Thingi10K meshes, one per cascade step: each row says its
    step, its distances and its seconds; the summaries count them."""
    root = require_validation()
    require_validation("thingi10k-defects")
    d = run_bench("validation/bench_mesh.py", ["--validation", str(root)], tmp_path)
    rows = {(r["set"], r["object"]): r for r in d["rows"]}
    assert list(rows) == [("default", "kingpin_bolt"), ("thingi10k/clean", "37620"),
                          ("thingi10k/non_manifold", "101951"), ("thingi10k/holes", "73338"),
                          ("thingi10k/holes", "55581")]
    assert [r["step"] for r in rows.values()] == ["kept", "kept", "light", "remesh", "rejected"]
    for r in rows.values():
        assert r["faces_in"] > 0 and r["repair_s"] > 0
        if r["step"] == "rejected":
            assert r["reason"] and "faces" not in r
            continue
        assert 0 <= r["chamfer_rel"] <= r["hausdorff_rel"] < d["repair_params"]["max_hausdorff_rel"]
        assert 0 < r["faces_decimated"] <= r["faces"] and 0 <= r["reduction"] < 1 and r["decimate_s"] > 0
    assert rows[("default", "kingpin_bolt")]["chamfer_rel"] < 1e-9  # kept: the input itself
    summary = {s["group"]: s for s in d["summary"]}
    assert (summary["default"]["objects"], summary["thingi10k"]["objects"], summary["thingi10k"]["rejected"]) == (1, 4, 1)
    assert [s["step"] for s in d["by_step"]] == ["kept", "light", "remesh", "rejected"]
    assert {c["group"] for c in d["by_defect_class"]} == {"clean", "non_manifold", "holes"}
    assert d["repeat"] == 1 and d["compare_rev"] is None


def test_analytic(tmp_path):
    """The Panda on the box's four corner cases and the long box at two lever arms: each case's
    limit-surface value decides its prediction, the clear cases agree with it, and none of the
    grids breaks monotonicity. (Analytic parts: no external data.)"""
    d = run_bench("validation/bench_analytic.py", [], tmp_path)
    assert list(d["grippers"]) == ["franka_panda"] and d["band"] == 1.25 and d["turn_threshold_rad"] == 0.05
    g = d["grippers"]["franka_panda"]
    linear, rotation, s = g["linear"], g["rotation"], g["summary"]
    assert [(r["mass"], r["friction"]) for r in linear] == [(0.1, 0.05), (0.1, 0.8), (4.0, 0.05), (4.0, 0.8)]
    assert [r["lever_arm"] for r in rotation] == [0.0, 0.06]
    for r in linear + rotation:
        assert r["squeeze_n"] > 0 and r["limit_surface"] > 0 and r["predicted"] == (r["limit_surface"] <= 1.0)
        assert r["failure"] in FAILURES and r["success"] == (r["failure"] == "none")
    # the light box at high friction holds, the heavy one at low friction slips: both predicted
    assert linear[1]["success"] and linear[1]["predicted"] and not linear[2]["success"] and not linear[2]["predicted"]
    assert s["linear"]["cases"] == 4 and s["linear_by_shape"]["box"]["cases"] == 4
    assert s["linear_by_shape"]["cylinder"] == {"cases": 0}
    assert s["linear"]["agree_clear"] == 1.0 and s["rotation_label"]["cases"] == s["rotation_still"]["cases"] == 2
    # held off its centre of mass, it turns; held at it, it turns at least ten times less. (Whether
    # that little is under turn_threshold_rad is numerical noise: one tensor, to 1e-7, turned the
    # box 0.044 rad in PhysX's own frame, 0.059 in the identity frame and 0.091 in the ascending
    # frame the engine now hands PhysX; docs/decisions.md)
    assert not rotation[1]["still"] and rotation[1]["turn_rad"] > d["turn_threshold_rad"]
    assert rotation[0]["success"] and rotation[0]["turn_rad"] < rotation[1]["turn_rad"] / 10
    assert all(v == [] for v in s["monotonicity_violations"].values())
    assert s["load_across_per_kg_m_s2"] > 9.81 * 0.9 and s["alpha_max_rad_s2"] > 0
    assert 0 < s["twist_lever_m"]["line"] < s["twist_lever_m"]["face"]
    assert "hammer" not in d and g["hammer"] == [] and s["hammer_still_by_section"] == {}


@pytest.mark.validation
def test_analytic_hammer(tmp_path):
    """The hammer's bar at GRASPA's nearest and farthest grasp across its handle (from the real
    executions in ../shared): YCB's mass, the bar's face overlap as the lever, the real outcome
    kept; held 18 cm from its centre of mass, the pads cannot hold it still, and it turns."""
    root = require_validation("graspa")
    d = run_bench("validation/bench_analytic.py", ["--grids", "hammer", "--graspa", str(root)], tmp_path)
    g = d["grippers"]["franka_panda"]
    s = g["summary"]
    assert g["linear"] == [] and g["rotation"] == []
    h, hammer = d["hammer"], g["hammer"]
    assert h["mass_kg"] == 0.665 and list(h["sections_m"]) == ["bar"] and len(h["graspa"]) == 2
    assert 0.03 < h["graspa"][0]["arm"] < h["graspa"][1]["arm"] < h["length_m"] / 2
    assert [(r["lever_arm"], r["real_lifted"]) for r in hammer] == [(x["arm"], x["lifted"]) for x in h["graspa"]]
    assert all(r["shape"] == "hammer_bar" and r["friction"] == 0.5 and r["twist_lever_m"] == s["twist_lever_m"]["face"]
               for r in hammer)
    assert hammer[0]["limit_surface"] < hammer[1]["limit_surface"]  # a longer arm asks more of the pads
    far = hammer[1]
    assert far["lever_arm"] > 0.15 and far["clear"] and not far["predicted"] and not far["still"], far
    assert far["turn_rad"] > 10 * d["turn_threshold_rad"]
    b = s["hammer_still_by_section"]["bar"]
    assert s["hammer_still"]["cases"] == b["cases"] == 2 and list(s["hammer_still_by_section"]) == ["bar"]
    assert b["still"] + b["turned"] == 2 and b["turned_successes"] <= b["successes"] <= 2
    assert b["turn_min_rad"] <= far["turn_rad"] == b["turn_max_rad"]
    assert h["frictions"] == [0.5]


@pytest.mark.validation
def test_acronym_collide(tmp_path):
    """The Mug's first grasps through our collide, on ACRONYM's mesh and on our repair of it."""
    root = require_validation("acronym")
    d = run_bench("validation/bench_acronym_collide.py", ["--acronym", str(root)], tmp_path)
    rows = d["rows"]
    assert [(r["object"], r["mesh"]) for r in rows] == [("Mug", "raw"), ("Mug", "repaired")]
    for r in rows:
        assert r["grasps"] == 8 and 0 <= r["kept"] <= 8 and math.isclose(r["kept_fraction"], r["kept"] / 8)
        assert r["acronym_mesh_collides"] == 0  # ACRONYM's own gripper: none of its grasps collide
        assert 0 <= r["dropped_successes"] <= 8 - r["kept"]
        assert sum(r["dropped_by_part"].values()) >= 8 - r["kept"] and r["repair"] and r["repair_hausdorff_mm"] >= 0


@pytest.mark.validation
def test_acronym_evaluate(tmp_path):
    """The Mug's first four grasps evaluated against FleX's labels, then the same stores analysed
    again as a baseline of themselves (no label flips)."""
    root = require_validation("acronym")
    d = run_bench("validation/bench_acronym_evaluate.py", ["--acronym", str(root)], tmp_path)
    assert d["limit"] == 4 and d["analyse_only"] is None and (tmp_path / "acronym_evaluate_Mug_eval.zarr").is_dir()
    (r,) = d["rows"]
    assert r["object"] == "Mug" and r["grasps"] == 4 and r["friction"] == 1.0 and r["mass_kg"] > 0 and r["seconds"] > 0
    assert unit(r["ours_success"]) and unit(r["agreement"]) and unit(r["balanced_accuracy"])
    assert sum(r[k] for k in ("both_success", "both_failure", "ours_success_ref_failure",
                              "ours_failure_ref_success")) == 4
    assert set(r["failures"]) <= set(FAILURES)
    a = d["auroc_against_flex"]["Mug"]
    assert a["grasps"] == 4 and a["trials"] >= 1 and a["flex_success"] == 0.25  # FleX holds one of the four
    assert all(unit(a[k]) for k in ("auroc_p", "auroc_robust_label", "auroc_nominal_label", "mean_p", "robust_success"))
    b = d["breakdown"]["Mug"]
    assert sum(x["n"] for x in b["by_width"]) == 4 and len(b["turn_criterion"]) == 5
    assert b["gravity_torque"]["mass_kg"] == r["mass_kg"]

    again = run_bench("validation/bench_acronym_evaluate.py", ["--acronym", str(root), "--name", "again",
                                                               "--analyse-only", "acronym_evaluate",
                                                               "--baseline", "acronym_evaluate"], tmp_path)
    assert again["rows"] == [] and again["auroc_against_flex"] == d["auroc_against_flex"]
    c = again["against_baseline"]["Mug"]
    assert c["grasps"] == 4 and c["flipped"] == 0 and c["success_rate"] == c["baseline_success_rate"]


@pytest.mark.validation
def test_graspa(tmp_path):
    """One object's four real executions (two planners, lifted and dropped) through our
    evaluator on its coarsened scan, the table under it: every per-grasp array holds the four,
    the rates and AUROCs are rates, the reasons known ones."""
    root = require_validation("graspa")
    d = run_bench("validation/bench_graspa.py", [str(root)], tmp_path)
    assert d["grasps"] == 4 and list(d["objects"]) == ["gelatin_box"] and list(d["mass_kg"]) == ["gelatin_box"]
    pg = d["per_grasp"]
    assert all(len(v) == 4 for v in pg.values()), {k: len(v) for k, v in pg.items()}
    assert pg["planner"] == ["panda-dexnet"] * 2 + ["panda-gpd"] * 2 and set(pg["object"]) == {"gelatin_box"}
    assert pg["grasped"] == [True, False, True, True]  # the files' real outcomes
    assert set(pg["failure"]) <= set(FAILURES) and all(0 <= p <= 1 for p in pg["success_probability"])
    assert all(s == (f == "none") for s, f in zip(pg["success"], pg["failure"]))
    o = d["objects"]["gelatin_box"]
    assert o["grasps"] == 4 and o["real_lifted"] == 3 and o["real_rate"] == 0.75 and o["hulls"] >= 1
    assert o["watertight"] and o["volume_m3"] > 0 and o["our_successes"] == sum(pg["success"])
    overall = d["overall"]
    assert overall["grasps"] == 4 and overall["real_lifted"] == 3
    for ref in ("grasped", "stability_1"):
        assert all(unit(v) for k, v in overall[ref].items() if not k.startswith("n_"))
    assert overall["grasped"]["n_computed_quality"] == 2  # dexnet's files give ComputedQuality, gpd's none
    assert set(d["per_planner"]) == {"panda-dexnet", "panda-gpd"}
    assert d["table"]["mode"] == "stop" and d["table"]["of"] == 4 and d["table"]["trials"] == 4 * d["evaluate_settings"]["robust"]["trials"]
    assert d["collide_all"]["of"] == 4 and d["timing"]["gelatin_box"]["simulate_s"] > 0


@pytest.mark.validation
def test_surface(tmp_path):
    """The kingpin bolt and nut (their parts within the bound), the axle nut (within it, on more
    parts than the surface costs), a clean Thingi10K box and a Thingi10K mesh that touches itself:
    each row its parts' distance to the surface on 2 x 20,000 samples, the representation that
    follows from the bound and the parts (the last on a copy the SDF takes), and the cost per
    trial against the bolt's, measured first and again last."""
    root = require_validation("thingi10k-defects")
    d = run_bench("validation/bench_surface.py", ["--validation", str(root.parent)], tmp_path)
    rows = {r["object"]: r for r in d["rows"]}
    assert list(rows) == ["kingpin_bolt", "kingpin_nut", "axle_nut", "37620", "49889"]
    touching = rows["49889"]
    assert touching["set"] == "thingi10k/complex" and not touching["within_bound"]
    assert "touches itself" in touching["sdf_copy"]["because"]
    assert touching["sdf_copy"]["moved_vertices"] == 0  # manifold3d's union parts its sheets here itself
    assert touching["sdf_copy"]["p99_mm"] <= d["bound"]["p99_mm"] and touching["sdf_unsuitable"] == ""
    bound = d["bound"]
    for r in rows.values():
        assert r["status"] == "ok" and r["parts"] >= 1 and r["decompose_cpu_s"] > 0
        assert r["samples"] >= bound["samples_each_way"] and 0 <= r["p99_mm"] <= r["max_mm"]
        assert r["within_bound"] == (r["p99_mm"] <= bound["p99_mm"] and r["max_mm"] <= bound["max_mm"])
        many = r["parts"] > 8  # decompose.surface_above_parts
        assert r["representation"] == ("parts" if r["within_bound"] and not many else "surface")
        assert r["surface_for"] == (None if r["representation"] == "parts" else "bound" if not r["within_bound"] else "cost")
        assert (r["sdf_cook_cpu_s"] is None) == (r["representation"] == "parts")
        assert r["grasps"] == 2 and r["trial_cpu_s"] > 0 and r["trial_cost_vs_reference_parts"] > 0
        assert 0 <= r["labels_same_as_other"] <= 2 and sum(r["other_failures"].values()) == 2
    assert rows["37620"]["max_mm"] < 0.01  # a box is its own hull
    assert d["reference"]["object"] == "kingpin_bolt"
    assert d["reference"]["trial_cpu_s_parts"] > 0 and d["reference"]["trial_cpu_s_surface"] > 0
    assert d["reference"]["trial_cpu_s_parts_last"] > 0
    assert rows["axle_nut"]["within_bound"] and rows["axle_nut"]["parts"] > 8 and "trial_cpu_s_parts" in rows["axle_nut"]
    s = d["summary"]["all"]
    assert s["meshes"] == s["accepted"] == 5 and s["within_bound"] + s["flagged_if_parts"] == 5
    assert s["on_sdf_copy"] == 1 and s["surface_for_cost"] == 1 and s["flagged"] == 0
    assert d["summary"]["outside"]["accepted"] == 2


def test_analytic_soft_pads(tmp_path):
    """The same smoke grid with soft pads (evaluate.pad_model soft, SAPIEN): the linear cases
    agree with Coulomb as with the box (the pads' friction is the drives', mu N), and the long box
    held 6 cm off its centre of mass turns out of the grip where the soft-finger limit says."""
    cfg = tmp_path / "soft.yaml"
    cfg.write_text("evaluate:\n  pad_model: soft\n")
    d = run_bench("validation/bench_analytic.py", ["--config", str(cfg), "--engine", "sapien"], tmp_path)
    assert d["params"]["pad_model"] == "soft"
    g = d["grippers"]["franka_panda"]
    linear, rotation, s = g["linear"], g["rotation"], g["summary"]
    assert s["linear"]["agree_clear"] == 1.0
    assert linear[1]["success"] and not linear[2]["success"]
    assert not rotation[1]["predicted"] and not rotation[1]["still"]
    assert rotation[0]["still"] and rotation[0]["turn_rad"] < rotation[1]["turn_rad"] / 10
