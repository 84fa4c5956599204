import json

import numpy as np
import pytest
import trimesh

from conftest import VALIDATION, require_validation
from graspfactory.errors import Rejection
from graspfactory.mesh.decimate import decimate
from graspfactory.mesh.metrics import bbox_growth, body_problems, is_closed_manifold, point_to_mesh, surface_distance
from graspfactory.mesh.repair import RESOLUTION_BACKOFF, STEPS, repair
from graspfactory.objects import load_mesh_file


# ------------------------------------------------------------------ Thingi10K, a dozen of its 160
#: The Thingi10K meshes repaired here; bench/bench_mesh.py sweeps all 160. Chosen by a rule, not by
#: whether they pass: sorted by (defect class, id), (1) the first mesh of each of the 8 defect
#: classes, then (2) for each repair path (repair_paths) that some of the 160 take and no mesh
#: chosen so far does, in the order of PATHS, the one the sweep repaired fastest among those that
#: take it. Each mesh with every path it takes, as a sweep of all 160 at a1eafb2 found them (a
#: change to the repair that moves a mesh to another path fails here and says which).
THINGI = {
    "clean/37620.stl": {"kept"},
    "complex/100728.stl": {"kept"},
    "fragmented/1004825.stl": {"light", "light: inside-out bodies turned", "light: winding alone"},
    "holes/100036.stl": {"light", "light: MeshFix", "light: bodies of no volume dropped"},
    "many_small_holes/100072.stl": {"kept"},
    "multiple_components/132444.stl": {"kept"},
    "non_manifold/101951.stl": {"light", "light: winding alone"},
    "self_intersecting/100728.stl": {"kept"},
    "non_manifold/61459.stl": {"light", "light: close vertices merged", "light: winding alone"},
    "many_small_holes/59849.stl": {"light", "light: MeshFix", "light: cavities kept"},
    "holes/73338.stl": {"remesh", "remesh: vertices held back"},
    "holes/55581.stl": {"rejected", "rejected after light", "rejected after remesh"},
}
#: every path one of the 160 takes (the sweep at a1eafb2), in the order the rule goes through them
PATHS = (
    "kept",
    "light",
    "light: winding alone",
    "light: close vertices merged",
    "light: MeshFix",
    "light: bodies of no volume dropped",
    "light: inside-out bodies turned",
    "light: cavities kept",
    "remesh",
    "remesh: vertices held back",
    "rejected",
    "rejected after light",
    "rejected after remesh",
)


def repair_paths(mesh, result) -> set[str]:
    """The paths the repair took on ``mesh``: its step, and within it what it did. ``result`` is
    repair's (mesh, record) or its Rejection."""
    if isinstance(result, Rejection):
        return {"rejected"} | {f"rejected after {t['step']}" for t in result.record["steps_tried"]}
    out, rec = result
    paths = {rec["step"]}
    if rec["step"] == "light":
        fixes = rec["light_fixes"]
        if any(f.startswith("merged") for f in fixes):
            paths.add("light: close vertices merged")
        if any(f.startswith("MeshFix: holes filled") for f in fixes):
            paths.add("light: MeshFix" + (" cleaned" if any("removed and refilled" in f for f in fixes) else ""))
        else:
            paths.add("light: winding alone")
        if rec.get("bodies_dropped"):
            paths.add("light: bodies of no volume dropped")
        if body_problems(mesh)["inside_out"]:
            paths.add("light: inside-out bodies turned")
        if body_problems(out)["cavities"]:
            paths.add("light: cavities kept")
    if rec["step"] == "remesh":
        r = rec["remesh"]
        if len(r["attempts"]) > 1:
            paths.add("remesh: coarser cells")
        if r["vertices_held_back"]:
            paths.add("remesh: vertices held back")
        if r["vertices_over_holes"]:
            paths.add("remesh: new surface over holes")
    return paths


def _thingi():
    if not (VALIDATION / "thingi10k-defects").exists():
        # one case that calls require_validation: it fails under CI and skips elsewhere, like every
        # other validation-data check (a skip mark here would skip under CI too)
        return [pytest.param(None, id="no-validation-data")]
    return [pytest.param(name, id=name) for name in THINGI]


@pytest.mark.validation
def test_the_chosen_meshes_cover_every_defect_class_and_repair_path():
    root = require_validation("thingi10k-defects")
    classes = json.loads((root / "index.json").read_text())["categories"]
    assert {name.split("/")[0] for name in THINGI} == set(classes) == {p.name for p in root.iterdir() if p.is_dir()}
    assert set().union(*THINGI.values()) == set(PATHS)
    assert len(THINGI) <= 14


def _within_bounds(mesh, out, rec, p):
    """The invariants of every accepted repair."""
    assert is_closed_manifold(out)
    assert rec["step"] in STEPS
    assert rec["distance_on_input"]["hausdorff_rel"] <= p["max_hausdorff_rel"]
    assert rec["distance_on_input"]["chamfer_rel"] <= p["max_chamfer_rel"]
    assert rec["offset_mm"]["outside_p95"] <= p["max_offset_mm"]
    assert rec["offset_mm"]["inside_p95"] <= p["max_offset_mm"]
    assert rec["new_surface_fraction"] <= p["max_new_surface_fraction"]
    growth = bbox_growth(mesh, out)["max"]
    assert growth <= p["max_bbox_growth_mm"] or "new surface" in rec["bbox_growth_why"]


@pytest.mark.validation
@pytest.mark.parametrize("name", _thingi())
def test_thingi10k_defects_come_out_watertight_and_close_or_are_rejected(name, config):
    path = require_validation("thingi10k-defects", *(name or "").split("/"))
    mesh, _ = load_mesh_file(path, 0.001, path.stem)
    p = config["repair"]
    try:
        out, rec = repair(mesh, p, path.stem, 7, np.random.default_rng(0))
    except Rejection as e:
        assert repair_paths(mesh, e) == THINGI[name]
        assert e.stage == "repair" and e.object_id == path.stem and e.reason
        assert e.record["steps_tried"] and all(t["problems"] for t in e.record["steps_tried"])
        return
    assert repair_paths(mesh, (out, rec)) == THINGI[name]
    _within_bounds(mesh, out, rec, p)
    assert (rec["step"] == "kept") == is_closed_manifold(mesh)
    # independent re-measure of closeness with another sample
    d = surface_distance(mesh, out, 2000, np.random.default_rng(1))
    assert d["chamfer_rel"] <= 2 * p["max_chamfer_rel"] + rec["new_surface_fraction"]
    json.dumps(rec)  # the record is plain JSON
    try:
        dec, drec = decimate(out, config["decimate"], path.stem, np.random.default_rng(2))
    except Rejection as e:  # only with on_failure: reject
        pytest.fail(f"decimate rejected with on_failure=keep: {e}")
    assert is_closed_manifold(dec)
    assert drec["distance_to_input"]["hausdorff_rel"] <= config["decimate"]["max_hausdorff_rel"]


@pytest.mark.validation
def test_most_thingi10k_defects_are_repaired(config):
    """The cascade works on defective meshes: nearly all come out, open inputs are never kept."""
    root = require_validation("thingi10k-defects")
    files = sorted(root.glob("holes/*.stl"))[:6] + sorted(root.glob("non_manifold/*.stl"))[:6]
    ok = open_inputs = 0
    steps = []
    for f in files:
        mesh, _ = load_mesh_file(f, 0.001, f.stem)
        open_inputs += not is_closed_manifold(mesh)
        try:
            _, rec = repair(mesh, config["repair"], f.stem, 7, np.random.default_rng(0))
        except Rejection:
            continue
        ok += 1
        steps.append(rec["step"])
        assert (rec["step"] == "kept") == is_closed_manifold(mesh)
    assert ok >= len(files) - 1 and open_inputs >= 3 and steps.count("light") >= 2


# ------------------------------------------------------------------------------------ the cascade
BOX = (0.05, 0.04, 0.03)


def _box(subdivisions: int = 2) -> trimesh.Trimesh:
    box = trimesh.creation.box(BOX)
    for _ in range(subdivisions):
        box = box.subdivide()
    return box


def _holed_box(subdivisions: int, drop: int) -> trimesh.Trimesh:
    box = _box(subdivisions)
    holed = trimesh.Trimesh(box.vertices, box.faces[drop:], process=False)
    assert not holed.is_watertight
    return holed


def test_closed_box_is_kept_as_it_is(config):
    box = _box()
    out, rec = repair(box, config["repair"], "box", 3, np.random.default_rng(0))
    assert rec["step"] == "kept" and rec["steps_tried"][0]["step"] == "kept"
    assert np.array_equal(out.vertices, box.vertices) and np.array_equal(out.faces, box.faces)
    assert rec["distance_to_input"]["hausdorff_m"] < 1e-12 and rec["bbox_growth_mm"]["max"] == 0


def _defective_box() -> trimesh.Trimesh:
    """A closed box exported badly: every face has its own three vertex copies (as an STL has, with
    float32 rounding of ~1e-9 m), a quarter of the faces wound the wrong way, one face duplicated
    and one face missing (a 6 mm hole)."""
    box = _box()
    rng = np.random.default_rng(5)
    faces = box.faces.copy()
    faces[::4] = faces[::4, ::-1]
    faces = np.concatenate([faces[1:], faces[5:6]])
    v = box.vertices[faces].reshape(-1, 3) + rng.uniform(-1e-9, 1e-9, (3 * len(faces), 3))
    mesh = trimesh.Trimesh(v, np.arange(len(v)).reshape(-1, 3), process=False)
    assert not mesh.is_watertight and mesh.body_count == len(mesh.faces)  # no face shares a vertex
    return mesh


def test_duplicated_vertices_flipped_faces_and_a_small_hole_get_light_fixes_that_move_no_surface(config):
    mesh = _defective_box()
    out, rec = repair(mesh, config["repair"], "box", 3, np.random.default_rng(0))
    assert rec["step"] == "light" and [t["step"] for t in rec["steps_tried"]] == ["light"]
    assert is_closed_manifold(out) and out.volume == pytest.approx(np.prod(BOX), rel=1e-6)
    assert any("merged" in f for f in rec["light_fixes"]) and any("MeshFix" in f for f in rec["light_fixes"])
    # surface unmoved: every input vertex lies on the result, no offset, no growth
    _, d, _ = trimesh.proximity.closest_point(out, mesh.vertices)
    assert d.max() < 1e-8
    assert rec["offset_mm"]["outside_max"] < 1e-4 and rec["offset_mm"]["inside_max"] < 1e-4
    assert rec["bbox_growth_mm"]["max"] < 1e-4
    assert 0 < rec["new_surface_fraction"] < 0.02  # the patch over the one missing face


def test_a_large_hole_left_to_the_remesh_comes_back_without_inflation(config):
    """An open box missing a 6 x 5 mm patch (two faces), with the light step off so that the remesh
    takes it: projected back onto the input, its surface sits on the input (no shell offset) and
    the box grows under 0.2 mm; the plain remesh is inflated by about a cell."""
    holed = _holed_box(3, 2)
    p = dict(config["repair"], light_fix=False)
    out, rec = repair(holed, p, "open", 3, np.random.default_rng(0))
    assert rec["step"] == "remesh" and [t["step"] for t in rec["steps_tried"]] == ["remesh"]
    _within_bounds(holed, out, rec, p)
    assert rec["offset_mm"]["outside_p95"] < 0.01 and rec["offset_mm"]["inside_p95"] < 0.01
    assert rec["bbox_growth_mm"]["max"] < 0.2
    plain, prec = repair(holed, dict(p, project=False, max_offset_mm=10, max_bbox_growth_mm=10, max_chamfer_rel=1),
                         "open", 3, np.random.default_rng(0))
    assert prec["offset_mm"]["outside_p50"] > 0.3 and prec["bbox_growth_mm"]["max"] > 0.3


def test_wide_hole_backs_off_to_coarser_cells_and_never_comes_back_as_a_two_sided_shell(config):
    """At the box's own resolution (2000 leaves, 2.2 mm cells) a 12 mm hole lets the flood fill in:
    a shell of ~2x the area. The remesh then backs off to coarser cells, which close it."""
    holed = _holed_box(2, 1)
    p = dict(config["repair"], light_fix=False)
    out, rec = repair(holed, p, "holed", 3, np.random.default_rng(0))
    tries = rec["remesh"]["attempts"]
    assert len(tries) >= 2 and tries[0]["area_ratio"] > p["max_area_ratio"]  # the first try was a shell ...
    assert rec["remesh"]["resolution_used"] < tries[0]["resolution"]  # ... so it backed off
    assert tries[-1]["area_ratio"] <= p["max_area_ratio"] and out.area / holed.area < p["max_area_ratio"]
    assert is_closed_manifold(out) and out.volume == pytest.approx(np.prod(BOX), rel=0.05)
    _within_bounds(holed, out, rec, p)


def test_an_open_sheet_is_rejected_with_object_stage_reason_and_figures(config):
    """At the tiny workflow's 4,000 remesh leaves (a tenth of the default's: 0.6 CPU-s against 5.4,
    the same reason at every resolution tried)."""
    sheet = trimesh.Trimesh([[0, 0, 0], [0.05, 0, 0], [0.05, 0.05, 0], [0, 0.05, 0]], [[0, 1, 2], [0, 2, 3]],
                            process=False)
    with pytest.raises(Rejection) as e:
        repair(sheet, dict(config["repair"], max_resolution=4000), "sheet", 3, np.random.default_rng(0))
    assert e.value.object_id == "sheet" and e.value.stage == "repair"
    assert "two-sided shell" in e.value.reason
    tried = e.value.record["steps_tried"]
    assert [t["step"] for t in tried] == ["light"] and tried[0]["problems"]
    assert len(e.value.record["remesh"]["attempts"]) == len(RESOLUTION_BACKOFF)


@pytest.mark.validation
def test_abc_part_is_kept_by_repair_and_its_three_solids_made_one(config):
    """The ABC part's STEP and STL are closed and wound outward (kept), but hold three solids that
    overlap: the part is their union, one body whose surface lies on the input's (no face moved)
    and whose volume counts no overlap twice."""
    root = require_validation("abc")
    for f in sorted(root.glob("*.step")) + sorted(root.glob("*.stl")):
        mesh, _ = load_mesh_file(f, 1.0, f.stem)
        out, rec = repair(mesh, config["repair"], "abc", 3, np.random.default_rng(0))
        assert rec["step"] == "kept", f.name
        united = rec["bodies_united"]
        assert united["overlapping_pairs"] == 3 and united["bodies"] == mesh.body_count == 3 and out.body_count == 1
        assert is_closed_manifold(out) and united["volume_m3"] == pytest.approx(out.volume)
        assert 0.7 * mesh.volume < out.volume < 0.9 * mesh.volume and united["volume_before_m3"] == pytest.approx(mesh.volume)
        on, _ = trimesh.sample.sample_surface(out, 5000, seed=np.random.default_rng(1))
        assert point_to_mesh(on, mesh).max() < 1e-6 * np.linalg.norm(mesh.extents) + 1e-7


def test_overlapping_bodies_are_made_one_solid_and_a_cavity_is_kept(config):
    """Two boxes overlapping by half: one body of their union's volume and centre of mass. A box
    with a closed cavity (an inward body inside it) is no overlap and stays as it is."""
    a = trimesh.creation.box((0.04, 0.02, 0.02))
    b = a.copy()
    b.apply_translation([0.02, 0.0, 0.0])
    pair = trimesh.util.concatenate([a, b])
    out, rec = repair(pair, config["repair"], "pair", 3, np.random.default_rng(0))
    assert rec["step"] == "kept" and rec["bodies_united"]["overlapping_pairs"] == 1 and out.body_count == 1
    assert out.volume == pytest.approx(0.06 * 0.02 * 0.02, rel=1e-6) and rec["volume_m3"] == pytest.approx(out.volume)
    assert np.allclose(out.center_mass, [0.01, 0.0, 0.0], atol=1e-7)
    outer, hole = trimesh.creation.box((0.04, 0.04, 0.04)), trimesh.creation.box((0.01, 0.01, 0.01))
    hole.invert()
    hollow = trimesh.util.concatenate([outer, hole])
    kept, rec = repair(hollow, config["repair"], "hollow", 3, np.random.default_rng(0))
    assert "bodies_united" not in rec and kept.volume == pytest.approx(0.04 ** 3 - 0.01 ** 3)


@pytest.mark.validation
def test_repair_is_deterministic(config):
    # 100037: repaired by the light step (100036, the first of the class, is rejected since #17's
    # per-body check: its sheet cannot be dropped, and the remesh grows its box at sharp edges)
    path = require_validation("thingi10k-defects", "holes", "100037.stl")
    mesh, _ = load_mesh_file(path, 0.001)
    a, _ = repair(mesh, config["repair"], "x", 11, np.random.default_rng(0))
    b, _ = repair(mesh, config["repair"], "x", 11, np.random.default_rng(0))
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


def test_remesh_step_is_deterministic(config):
    holed = _holed_box(3, 2)
    p = dict(config["repair"], light_fix=False)
    a, ra = repair(holed, p, "x", 11, np.random.default_rng(0))
    b, rb = repair(holed, p, "x", 11, np.random.default_rng(0))
    assert ra["step"] == "remesh" and ra == rb
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


def test_decimate_removes_the_configured_fraction(config):
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.03)
    dec, rec = decimate(sphere, config["decimate"], "s", np.random.default_rng(0))
    assert is_closed_manifold(dec)
    assert rec["reduction_used"] == pytest.approx(0.6)
    assert rec["kept_fraction"] == pytest.approx(0.4, abs=0.02)
    assert rec["distance_to_input"]["hausdorff_rel"] < 0.02


def test_decimate_backs_off_or_rejects_when_shape_cannot_be_kept(config):
    box = trimesh.creation.box((0.05, 0.05, 0.05))  # 12 triangles: nothing can go
    dec, rec = decimate(box, config["decimate"], "box", np.random.default_rng(0))
    assert rec["reduction_used"] == 0 and "not_decimated" in rec and len(dec.faces) == 12
    with pytest.raises(Rejection) as e:
        decimate(box, dict(config["decimate"], on_failure="reject"), "box", np.random.default_rng(0))
    assert e.value.stage == "decimate" and "shape-preserving" in e.value.reason


# --------------------------------------------------------------------- bodies, one by one (#17)
def _double_sheet(origin, size: float) -> trimesh.Trimesh:
    """An open square closed as two triangle layers back to back (as MeshFix closes an open sheet):
    watertight and consistently wound, but a body of no volume."""
    o = np.asarray(origin, dtype=float)
    v = o + size * np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    f = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])  # top split along 0-2, bottom along 1-3
    return trimesh.Trimesh(v, f, process=False)


def _join(*meshes) -> trimesh.Trimesh:
    return trimesh.util.concatenate(list(meshes))


def test_closed_manifold_is_checked_body_by_body():
    """The total volume is positive in each case; only the per-body check tells them apart."""
    big = _box()
    sheet = _double_sheet((0.1, 0, 0), 0.005)
    small = trimesh.creation.box((0.01, 0.01, 0.01))
    apart_inside_out = small.copy()
    apart_inside_out.apply_translation((0.1, 0, 0))
    apart_inside_out.invert()
    cavity = small.copy()
    cavity.invert()  # wound inward, inside the big box: a hollow part
    for bad in (_join(big, sheet), _join(big, apart_inside_out)):
        assert bad.is_watertight and bad.is_winding_consistent and bad.volume > 0
        assert not is_closed_manifold(bad)
    hollow = _join(big, cavity)
    assert is_closed_manifold(hollow) and hollow.volume == pytest.approx(np.prod(BOX) - 1e-6)
    assert body_problems(hollow) == {"bodies": 2, "flat": 0, "inside_out": 0, "cavities": 1}


def test_light_step_drops_bodies_of_no_volume_and_turns_inside_out_bodies(config):
    big = _box()
    small = trimesh.creation.box((0.01, 0.01, 0.01))
    small.apply_translation((0.1, 0, 0))
    small.invert()
    cavity = trimesh.creation.box((0.01, 0.01, 0.01))
    cavity.invert()
    # a stray sheet 0.1 mm above the top face, 0.5% of the area: dropping it moves the surface by 0.1 mm
    mesh = _join(big, small, cavity, _double_sheet((-0.0025, -0.0025, BOX[2] / 2 + 1e-4), 0.005))
    out, rec = repair(mesh, config["repair"], "bodies", 3, np.random.default_rng(0))
    assert rec["step"] == "light" and [t["step"] for t in rec["steps_tried"]] == ["light"]
    assert is_closed_manifold(out)
    assert body_problems(out) == {"bodies": 3, "flat": 0, "inside_out": 0, "cavities": 1}
    assert out.volume == pytest.approx(np.prod(BOX) + 1e-6 - 1e-6)  # the far box turned, the cavity kept
    d = rec["bodies_dropped"]
    assert d["bodies"] == 1 and d["faces"] == 4 and d["area_m2"] == pytest.approx(2 * 0.005**2)
    assert any("dropped 1 bodies of no volume" in f for f in rec["light_fixes"])


@pytest.mark.validation
def test_49886s_sheets_do_not_pass_the_light_step(config):
    """Thingi10K 49886: MeshFix closes its two open sheets as two layers back to back; the light
    step drops them (and says so), which takes 2.6% of the input's surface away, one sheet 5.9 mm
    from the rest: beyond the Hausdorff bound, so it falls through the cascade. CoACD ran over 18
    minutes on the light result with the sheets in it."""
    path = require_validation("thingi10k-defects", "complex", "49886.stl")
    mesh, _ = load_mesh_file(path, 0.001, "49886")
    # The remesh after the light step at its lowest resolution: its result is not what this test
    # checks, and it is rejected at any (Hausdorff 0.076 of the diagonal at 2,000 cells, 0.100 at
    # the default 40,000, which takes 47 CPU-seconds here)
    p = dict(config["repair"], max_resolution=config["repair"]["min_resolution"])
    try:
        out, rec = repair(mesh, p, "49886", 7, np.random.default_rng(0))
        tried = rec["steps_tried"]
    except Rejection as e:
        out, tried = None, e.record["steps_tried"]
    light = tried[[t["step"] for t in tried].index("light")]
    assert light["bodies_dropped"]["bodies"] == 2 and light["bodies_dropped"]["faces"] == 8
    assert light["bodies_dropped"]["area_m2"] == pytest.approx(0.001308, rel=1e-3)
    # the samples on the sheets are counted apart; what their loss costs is a shape check's to say:
    # one sheet lies 5.9 mm (6% of the diagonal) from the rest, beyond the Hausdorff bound
    assert light["input_surface_moved"]["fraction_on_dropped_bodies"] > 0.02
    assert any("Hausdorff" in q for q in light["problems"])
    assert len(tried) > 1  # the light result is not taken: the cascade goes on
    if out is not None:
        assert rec["step"] != "light" and is_closed_manifold(out)
        assert body_problems(out)["flat"] == 0 and body_problems(out)["inside_out"] == 0


def test_vertices_held_back_at_sharp_edges_are_checked_not_new_surface(config):
    """A closed box sent through the remesh: its input has no hole, so nothing is new surface. The
    vertices the projection holds back at the box's edges are counted, and their faces stay in the
    offset and bounding-box checks: a bound tighter than their growth rejects the box instead of
    excusing the growth as 'new surface'."""
    box = _box()
    p = dict(config["repair"], skip_if_watertight=False, light_fix=False)
    out, rec = repair(box, p, "box", 3, np.random.default_rng(0))
    r = rec["remesh"]
    assert rec["step"] == "remesh" and r["vertices_over_holes"] == 0 and r["vertices_held_back"] > 0
    assert rec["new_surface_fraction"] == 0 and "bbox_growth_why" not in rec
    assert 0 < r["held_back_distance_m"]["max"] <= r["largest_distance_left_m"]
    grow = rec["bbox_growth_mm"]["max"]
    assert 0 < grow < p["max_bbox_growth_mm"]
    with pytest.raises(Rejection) as e:
        repair(box, dict(p, max_bbox_growth_mm=grow / 2), "box", 3, np.random.default_rng(0))
    assert "bounding box grows" in e.value.reason


@pytest.mark.validation
def test_dropped_sheets_pass_the_light_step_on_the_shape_checks(config):
    """Thingi10K 42293: MeshFix closes its two open sheets (1.8% of the input's surface, up to 2 mm
    from the rest) as two layers back to back. A zero-thickness sheet encloses no solid: the light
    step drops them and is accepted on the same shape checks as any step, measured against the
    whole input, sheets included, and the record says what was dropped and why it was accepted.
    (The remesh that took it before grew its box 1.0 mm at the sheets' edges and was rejected.)"""
    path = require_validation("thingi10k-defects", "holes", "42293.stl")
    mesh, _ = load_mesh_file(path, 0.001, "42293")
    p = config["repair"]
    out, rec = repair(mesh, p, "42293", 7, np.random.default_rng(0))
    assert rec["step"] == "light" and [t["step"] for t in rec["steps_tried"]] == ["light"]
    _within_bounds(mesh, out, rec, p)
    d = rec["bodies_dropped"]
    assert d["bodies"] == 2 and d["faces"] == 8
    assert 0.01 < d["input_surface_on_them"] == rec["input_surface_moved"]["fraction_on_dropped_bodies"] < 0.03
    assert rec["input_surface_moved"]["fraction_off"] <= p["light_max_removed_fraction"]
    assert "enclose no solid" in d["why"] and "within bounds" in d["why"]
    assert body_problems(out)["flat"] == 0
    # the loss is still measured: the sheets' samples are in the input's side of the distance
    assert rec["distance_on_input"]["hausdorff_m"] > 1e-3


@pytest.mark.validation
@pytest.mark.slow  # 12 s on 2 cores
def test_held_back_vertices_slide_onto_sharp_edges(config):
    """Thingi10K 771610 goes to the remesh (MeshFix's cleaning moves 9% of its surface). At a sharp
    edge of its base, two vertices' own closest points would fold their triangles, so the
    projection held them back 1 mm below the base: the box grew 0.84 mm. Offered the input's point
    under their neighbours' centroid instead, they slide onto the edge; the box grows 0.12 mm."""
    path = require_validation("thingi10k-defects", "holes", "771610.stl")
    mesh, _ = load_mesh_file(path, 0.001, "771610")
    p = config["repair"]
    out, rec = repair(mesh, p, "771610", 1, np.random.default_rng(0))
    assert rec["step"] == "remesh"
    _within_bounds(mesh, out, rec, p)
    assert rec["bbox_growth_mm"]["max"] < p["max_bbox_growth_mm"] and "bbox_growth_why" not in rec
    assert rec["remesh"]["largest_distance_left_m"] < 1e-3
    with pytest.raises(Rejection) as e:
        repair(mesh, dict(p, project_relax_iterations=0), "771610", 1, np.random.default_rng(0))
    assert "bounding box grows" in e.value.reason
