"""decompose: the cheap first pass, the CoACD path, the union's surface distance and determinism."""

import numpy as np
import pytest
import trimesh

from conftest import REPO, annulus, require_validation
from graspfactory.errors import Rejection
from graspfactory.physics.decompose import (PHYSX_HULL_VERTICES, decompose, hull_arrays, hull_union, hull_vertex_cap,
                                            merge_hulls, surface_bound, union_distance, within_bound)


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return load_config()["decompose"]


def test_a_convex_part_is_its_own_hull_without_a_search(params):
    """The first pass keeps the whole hull (162 vertices); CoACD would cap a hull at max_ch_vertex."""
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.03)
    hulls = decompose(sphere, params, 3)
    assert len(hulls) == 1 and len(hulls[0]) == len(sphere.convex_hull.vertices) > params["max_ch_vertex"]
    _, rec = hull_arrays(hulls, sphere, params, 3)
    assert rec["surface"]["hausdorff_mm"] < 1e-6 and rec["surface_within_bound"]


def test_a_concave_part_is_split_and_its_union_recorded_against_the_bound(params):
    ring = annulus(0.015, 0.03, 0.02, sections=32)  # a single hull would fill the 3 cm bore
    hulls = decompose(ring, params, 3)
    assert len(hulls) > 3
    _, rec = hull_arrays(hulls, ring, params, 3)
    s = rec["surface"]
    # the union's samples inside the ring (where parts abut) are left out, the ring's all counted
    assert rec["parts"] == len(hulls) and s["samples"] + s["parts_samples_inside"] == 2 * params["distance_samples"]
    assert s["samples"] >= params["distance_samples"]
    assert rec["surface_bound_mm"] == surface_bound(params) == {"p99_mm": params["max_p99_mm"],
                                                                 "hausdorff_mm": params["max_surface_mm"]}
    assert rec["surface_within_bound"] == (s["p99_mm"] <= params["max_p99_mm"]
                                           and s["hausdorff_mm"] <= params["max_surface_mm"])
    many = len(hulls) > params["surface_above_parts"]  # within the bound, more parts than the surface costs
    assert rec["representation"] == ("parts" if rec["surface_within_bound"] and not many else "surface")
    # the bore stays open: the union's volume is the ring's, not the disc's
    assert s["union_volume_m3"] == pytest.approx(ring.volume, rel=0.15)
    # and the single hull would break the bound by far
    one = union_distance(ring, [ring.convex_hull.vertices], params["distance_samples"], np.random.default_rng(0))
    assert one["hausdorff_mm"] > 10 and one["chamfer_mm"] > s["chamfer_mm"] and not within_bound(one, params)


@pytest.mark.parametrize("policy", ["surface", "parts", "reject"])
def test_parts_out_of_the_bound_are_never_passed_on_silently(params, policy):
    """A single hull of a ring fills its bore (phantom material 15 mm deep): the record says it is
    out of bound, and the object gets its exact surface, is simulated on its parts (flagged later,
    by the evaluate record), or is rejected with the figures."""
    ring = annulus(0.015, 0.03, 0.02, sections=32)
    p = dict(params, out_of_bound=policy)
    if policy == "reject":
        with pytest.raises(Rejection, match=r"mm \(99th percentile\).*over the bound") as e:
            hull_arrays([ring.convex_hull.vertices], ring, p, 3, "ring")
        assert e.value.stage == "decompose" and not e.value.record["surface_within_bound"]
        return
    _, rec = hull_arrays([ring.convex_hull.vertices], ring, p, 3, "ring")
    assert not rec["surface_within_bound"] and rec["surface"]["hausdorff_mm"] > 10
    assert rec["representation"] == policy


def test_where_parts_abut_inside_the_material_no_finger_reaches():
    """Two halves of a box, cut and 1 micrometre apart: their union keeps the cut's two faces,
    up to 20 mm inside the box. They are left out of the distance, which is the box's own (0)."""
    halves = [trimesh.creation.box((0.02, 0.04, 0.04)).vertices + [dx, 0.0, 0.0] for dx in (-0.0100005, 0.0100005)]
    box = trimesh.creation.box((0.040001, 0.04, 0.04))
    d = union_distance(box, halves, 4000, np.random.default_rng(0))
    assert d["hausdorff_mm"] < 0.01 and d["parts_samples_inside"] > 100


def test_union_distance_measures_what_it_names():
    box = trimesh.creation.box((0.04, 0.04, 0.04))
    grown = box.vertices * 1.05  # 1 mm out on every face
    d = union_distance(box, [grown], 4000, np.random.default_rng(0))
    assert 1.0 < d["hausdorff_mm"] <= np.sqrt(3) + 1e-9  # 1 mm off a face, sqrt(3) at a corner
    assert 0.9 < d["chamfer_mm"] < 1.3
    assert hull_union([grown]).volume == pytest.approx(0.042**3, rel=1e-6)


def test_decompose_is_deterministic(params):
    ring = annulus(0.015, 0.03, 0.02, sections=32)
    a, ra = hull_arrays(decompose(ring, params, 11), ring, params, 11)
    b, rb = hull_arrays(decompose(ring, params, 11), ring, params, 11)
    assert np.array_equal(a["hull_vertices"].data, b["hull_vertices"].data)
    assert np.array_equal(a["hull_ends"].data, b["hull_ends"].data)
    assert ra == rb


def _sphere_sectors(parts: int = 16) -> list[np.ndarray]:
    """A sphere's surface points cut into ``parts`` wedges (each with the centre): convex parts
    of about 50 vertices whose merged hulls have more."""
    k = np.arange(800) + 0.5
    z = 1 - 2 * k / 800
    phi = np.pi * (1 + 5**0.5) * k
    pts = 0.03 * np.c_[np.sqrt(1 - z**2) * np.cos(phi), np.sqrt(1 - z**2) * np.sin(phi), z]
    sector = np.floor((np.arctan2(pts[:, 1], pts[:, 0]) + np.pi) / (2 * np.pi) * parts).astype(int) % parts
    return [np.vstack([pts[sector == s], np.zeros((1, 3))]) for s in range(parts)]


def test_merged_hulls_keep_to_the_vertex_cap():
    """A merge whose hull would have more vertices than the cap is skipped, even below the part
    cap: every hull stays within it, and more parts remain than asked for."""
    hulls = _sphere_sectors()
    assert max(len(h) for h in hulls) < 60
    free = merge_hulls(hulls, 1, np.inf, max_vertices=10**6)
    assert len(free) == 1 and len(free[0]) > 120  # uncapped, all merge into one hull of ~800 vertices
    capped = merge_hulls(hulls, 1, np.inf, max_vertices=120)  # two wedges fit (~100), four do not
    assert 1 < len(capped) < len(hulls) and max(len(h) for h in capped) <= 120


def test_every_hull_of_the_elbow_joint_is_within_the_cap(config):
    """The elbow joint had a merged hull of 322 vertices (PhysX cooks at most 255; CoACD cuts at
    max_ch_vertex): every hull now has at most max_ch_vertex or 255, whichever is smaller."""
    from graspfactory import seeds
    from graspfactory.mesh.repair import repair
    from graspfactory.objects import load_mesh_file, read_manifest

    entry = next(e for e in read_manifest(REPO / "data" / "objects" / "manifest.tsv") if e.object_id == "elbow_joint")
    mesh, _ = load_mesh_file(entry.path, entry.scale(), "elbow_joint")
    mesh, _ = repair(mesh, config["repair"], "elbow_joint", seeds.int_seed_for(config["seed"], "elbow_joint", "repair"),
                     seeds.rng_for(config["seed"], "elbow_joint", "repair", "distance"))
    params = config["decompose"]
    cap = hull_vertex_cap(params)
    assert cap == min(params["max_ch_vertex"], PHYSX_HULL_VERTICES)
    seed = seeds.int_seed_for(config["seed"], "elbow_joint", "evaluate", "decompose")
    hulls = decompose(mesh, params, seed)
    assert max(len(h) for h in hulls) <= cap
    # with the cheap merges barred by the cap, forced merges (to reach max_convex_hull) that add more
    # than merge_forced_max_added_rel of the volume are skipped: without that, 49 parts, one merge
    # added 54% of the volume and the union was 1.7 mm off the mesh
    _, rec = hull_arrays(hulls, mesh, params, seed)
    assert rec["surface"]["chamfer_mm"] < 0.5 and rec["hull_volume_ratio"] < 1.5


def test_forced_merges_stop_at_the_added_volume_bound():
    hulls = _sphere_sectors()
    assert len(merge_hulls(hulls, 1, 0.0, 10**6, np.inf)) == 1
    assert len(merge_hulls(hulls, 1, 0.0, 10**6, 0.0)) == len(hulls)  # every merge adds volume: none forced


def test_a_flat_part_is_left_out():
    """CoACD returned a part of coplanar points on the ABC part (qhull then failed the merge): such
    a part has no volume and is dropped."""
    from graspfactory.physics.decompose import solid

    cube = trimesh.creation.box((0.01, 0.01, 0.01)).vertices
    flat = np.c_[np.zeros(5), np.random.default_rng(0).random((5, 2))]
    assert solid(cube) and not solid(flat) and not solid(cube[:3])
    assert len(merge_hulls([cube, cube + 0.02], 1, np.inf)) == 1


def test_parts_within_the_bound_but_many_are_simulated_on_the_surface(params):
    """An object within the bound of more than ``surface_above_parts`` parts is simulated on its
    exact surface where that is cheaper (``surface_for: cost``), unflagged in the engines that take
    its parts; at the cap, or where its simulated surface would have more faces than
    ``surface_max_faces``, on its parts, with the reason."""
    from graspfactory.physics.protocol import ObjectModel

    # a U of three boxes, its parts exactly the boxes (within the bound)
    move = trimesh.transformations.translation_matrix
    boxes = [trimesh.creation.box((0.06, 0.01, 0.02), move((0, -0.025, 0))),
             trimesh.creation.box((0.01, 0.04, 0.02), move((-0.025, 0, 0))),
             trimesh.creation.box((0.01, 0.04, 0.02), move((0.025, 0, 0)))]
    u = trimesh.boolean.union(boxes, engine="manifold")
    hulls = [b.vertices for b in boxes]
    _, rec = hull_arrays(hulls, u, dict(params, surface_above_parts=2), 3, "u")
    assert rec["surface_within_bound"] and rec["representation"] == "surface" and rec["surface_for"] == "cost"
    obj = ObjectModel(hulls, 0.1, float(u.volume), np.zeros(3), u.vertices, u.faces,
                      representation=rec["representation"], parts_within_bound=rec["surface_within_bound"])
    assert obj.simulated_as(True) == "surface" and obj.simulated_as(False) == "parts"
    assert not obj.flagged(True) and not obj.flagged(False)
    for cap in (3, 0):  # at the cap, or the rule off
        _, rec = hull_arrays(hulls, u, dict(params, surface_above_parts=cap), 3, "u")
        assert rec["surface_within_bound"] and rec["representation"] == "parts" and "surface_for" not in rec
    # a 20,480-face sphere as two parts, each its exact hull: no copy of 2,000 to 8,000 faces lies
    # within a 0.1 um bound, and its whole surface would cost more than the parts
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.03)
    two = [sphere.vertices, sphere.vertices]
    p = dict(params, surface_above_parts=1, surface_max_faces=2000, max_p99_mm=1e-4, max_surface_mm=1e-4)
    arrays, rec = hull_arrays(two, sphere, p, 3, "sphere")
    assert rec["surface_within_bound"] and rec["representation"] == "parts" and "surface_for" not in rec
    assert "20480 faces, over surface_max_faces (2000)" in rec["surface_not_cheaper"] and "surface_vertices" not in arrays


def test_a_dense_surface_is_simulated_on_a_copy_within_the_bound(params):
    """A 20,480-face sphere: simulated on a 2,000-face copy, which lies within the bound; where the
    bound is tighter than every copy (2,000, 4,000 and 8,000 faces), not on the mesh itself, whose
    20,480 faces are over four times the cap (``too_dense``): on its parts, flagged, with the
    reason and the copies tried."""
    from graspfactory.physics.decompose import read_surface, simulated_surface

    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.03)
    p = dict(params, surface_max_faces=2000)
    copy, rec = simulated_surface(sphere, p, np.random.default_rng(0))
    assert rec["decimated"] and rec["faces"] == len(copy.faces) <= 2000 and copy.is_watertight
    assert rec["p99_mm"] <= p["max_p99_mm"] and rec["hausdorff_mm"] <= p["max_surface_mm"]
    none, why = simulated_surface(sphere, dict(p, max_p99_mm=1e-4), np.random.default_rng(0))
    assert none is None and not why["decimated"] and "within the bound" in why["why"] and why["too_dense"]
    assert [t["faces"] for t in why["tried"]] == [2000, 4000, 8000]
    assert all(t["why"] == "out of the bound" and t["p99_mm"] > 1e-4 for t in why["tried"])
    assert simulated_surface(sphere, dict(p, surface_max_faces=0), np.random.default_rng(0))[0] is None
    # the store's arrays carry the copy for an object out of the bound, which the model then simulates
    arrays, record = hull_arrays([sphere.convex_hull.vertices * 0.8],  # a part 6 mm inside: out of the bound
                                 sphere, p, 3, "sphere")
    assert record["representation"] == "surface" and record["simulated_surface"]["decimated"]
    v, f = read_surface(arrays)
    assert len(f) == record["simulated_surface"]["faces"] and v.shape[1] == 3
    arrays, dense = hull_arrays([sphere.convex_hull.vertices * 0.8], sphere, dict(p, max_p99_mm=1e-4), 3, "sphere")
    assert dense["representation"] == "parts" and read_surface(arrays) is None
    assert "20480 faces, over 4 x surface_max_faces" in dense["surface_unsuitable"] and "surface_for" not in dense
    # under four times the cap, the whole mesh is simulated where no copy is within the bound
    _, whole = simulated_surface(sphere, dict(p, max_p99_mm=1e-4, surface_max_faces=6000), np.random.default_rng(0))
    assert not whole["decimated"] and "too_dense" not in whole


def test_a_mesh_that_touches_itself_is_given_to_the_sdf_as_a_copy_whose_sheets_are_apart(params):
    """Two cubes sharing one corner point, kept apart by separate vertices: closed, but PhysX
    would weld the corner into a non-manifold mesh. Out of the bound, it is simulated on a copy
    whose two corner vertices are moved apart, each into its own cube, within the bound of the
    mesh; where the bound is tighter than the copy, on its parts (flagged) with both reasons."""
    from graspfactory.physics.decompose import DETOUCH_M, read_surface, self_touching

    a = trimesh.creation.box((0.02, 0.02, 0.02))
    b = a.copy()
    b.apply_translation([0.02, 0.02, 0.02])
    pair = trimesh.util.concatenate([a, b])
    assert pair.is_watertight and self_touching(pair) == 2 and self_touching(a) == 0
    arrays, rec = hull_arrays([pair.convex_hull.vertices], pair, params, 3, "pair")
    assert not rec["surface_within_bound"] and rec["representation"] == "surface"
    assert "touches itself at 2 vertices" in rec["sdf_copy"]["because"] and rec["sdf_copy"]["moved_vertices"] == 2
    v, f = read_surface(arrays)
    copy = trimesh.Trimesh(v, f, process=False)
    assert copy.is_watertight and self_touching(copy) == 0 and copy.volume == pytest.approx(pair.volume, rel=1e-3)
    corner = np.linalg.norm(v - 0.01, axis=1)
    moved = np.sort(corner)[:2]  # the two copies of the shared corner, each a step into its own cube
    assert np.allclose(moved, DETOUCH_M, rtol=1e-3)
    assert np.sign(v[np.argsort(corner)[:2]] - 0.01).sum(axis=1).tolist() in ([-3, 3], [3, -3])
    assert rec["sdf_copy"]["hausdorff_mm"] < 0.1
    _, strict = hull_arrays([pair.convex_hull.vertices], pair, dict(params, max_p99_mm=0.0, max_surface_mm=1e-6), 3, "pair")
    assert strict["representation"] == "parts" and "sdf_copy" not in strict and "surface_for" not in strict
    assert "touches itself at 2 vertices" in strict["surface_unsuitable"]
    assert "its copy lies out of the surface bound" in strict["surface_unsuitable"]


def test_a_mesh_whose_bodies_overlap_is_simulated_on_their_union(params):
    """Two boxes that overlap by half (Thingi10K's 54227, the ABC part's three solids): the SDF
    takes their union, a quarter less than the two bodies' volumes, judged within the bound
    without the faces of each box that lie inside the other (no finger reaches them: measured,
    they would read up to 10 mm). A box with a closed cavity (an inward body) keeps its cavity."""
    from graspfactory.physics.decompose import _both_ways, read_surface, sdf_copy, sdf_unsuitable

    a = trimesh.creation.box((0.04, 0.02, 0.02))
    b = a.copy()
    b.apply_translation([0.02, 0.0, 0.0])
    pair = trimesh.util.concatenate([a, b])
    assert "overlap" in sdf_unsuitable(pair)
    arrays, rec = hull_arrays([pair.convex_hull.vertices * 0.9], pair, params, 3, "pair")
    assert rec["representation"] == "surface" and rec["sdf_copy"]["bodies"] == 2
    v, f = read_surface(arrays)
    union = trimesh.Trimesh(v, f, process=False)
    assert union.is_watertight and sdf_unsuitable(union) == ""
    assert union.volume == pytest.approx(0.06 * 0.02 * 0.02, rel=1e-6)
    assert rec["sdf_copy"]["p99_mm"] < 1e-3 and rec["sdf_copy"]["hausdorff_mm"] < 1e-3
    d, _ = _both_ways(pair, union, 4000, np.random.default_rng(0))  # each box's end inside the other
    assert 0.005 < d.max() <= 0.01
    outer, hole = trimesh.creation.box((0.04, 0.04, 0.04)), trimesh.creation.box((0.01, 0.01, 0.01))
    hole.invert()
    hollow = trimesh.util.concatenate([outer, hole])
    copy, done = sdf_copy(hollow, params, np.random.default_rng(0))
    assert done["cavities"] == 1 and copy.volume == pytest.approx(hollow.volume, rel=1e-6)


def test_a_mesh_with_faces_of_no_area_is_not_given_to_the_sdf():
    from graspfactory.physics.decompose import sdf_unsuitable

    box = trimesh.creation.box((0.02, 0.02, 0.02))
    assert sdf_unsuitable(box) == ""
    flat = trimesh.Trimesh(box.vertices, np.vstack([box.faces, [[0, 1, 1]]]), process=False)  # a face of no area
    assert "1 faces of no area" in sdf_unsuitable(flat)


def test_a_mesh_whose_bodies_overlap_is_not_given_to_the_sdf():
    """A box inside a box (Thingi10K's 61459 has one solid inside another): inside and outside are
    not defined there, and PhysX stepped such an SDF without end. Two boxes apart are fine."""
    from graspfactory.physics.decompose import sdf_unsuitable

    outer, inner = trimesh.creation.box((0.04, 0.04, 0.04)), trimesh.creation.box((0.01, 0.01, 0.01))
    apart = inner.copy()
    apart.apply_translation([0.1, 0.0, 0.0])
    assert "1 pairs of the mesh's closed bodies overlap" in sdf_unsuitable(trimesh.util.concatenate([outer, inner]))
    assert sdf_unsuitable(trimesh.util.concatenate([outer, apart])) == ""


def _comb(teeth: int) -> trimesh.Trimesh:
    """A comb: a spine with ``teeth`` thin teeth, which CoACD cuts tooth by tooth."""
    parts = [trimesh.creation.box((0.01 + 0.006 * teeth, 0.01, 0.01))]
    for i in range(teeth):
        tooth = trimesh.creation.box((0.003, 0.03, 0.01))
        tooth.apply_translation((-0.003 * teeth + 0.006 * i + 0.003, 0.02, 0.0))
        parts.append(tooth)
    return trimesh.boolean.union(parts, engine="manifold")


def test_coacd_is_stopped_by_a_count_of_its_evaluations_never_a_clock(params):
    """CoACD runs in a child process and is stopped at the iteration that would pass
    ``max_evaluations``; then at twice the threshold with a quarter as many; then the convex hull.
    Every run is in the record, and a run within its bound gives what an unbounded one gives."""
    from graspfactory.physics.decompose import coacd_parts, hull_arrays, run_coacd

    comb = _comb(6)
    p = dict(params, convex_first=False)
    free, n = run_coacd([comb], p, 5, p["threshold"], 10**6)
    assert n > 4 and len(free) >= 4  # a spine and its teeth: several iterations' pools
    same, m = run_coacd([comb], p, 5, p["threshold"], n)  # exactly its own count: not stopped
    assert m == n and all(np.array_equal(a, b) for a, b in zip(free, same)) and len(free) == len(same)
    stopped, k = run_coacd([comb], p, 5, p["threshold"], n - 1)
    assert stopped is None and k < n
    runs = []
    parts = coacd_parts(comb, dict(p, max_evaluations=2), 5, runs)
    assert [r["stopped"] for r in runs] == [True, True] and [r["max_evaluations"] for r in runs] == [2, 1]
    assert [r["bodies"] for r in runs] == [1, 1]
    assert runs[1]["threshold"] == 2 * p["threshold"]
    assert len(parts) == 1 and len(parts[0]) == len(comb.convex_hull.vertices)  # the hull
    _, record = hull_arrays(decompose(comb, dict(p, max_evaluations=2), 5, runs2 := []), comb, p, 5, "comb", runs2)
    assert record["coacd_runs"] == runs and record["parts"] == 1


@pytest.mark.validation
def test_a_decimation_that_pinches_the_surface_is_closed_again(config):
    """Quadric decimation of GRASPA's tomato soup can scan to 5,000 faces leaves edges of four
    faces (measured); the copy CoACD cuts and the simulator collides is closed again and stays on
    the scan."""
    from graspfactory.mesh.decimate import quadric_decimate
    from graspfactory.mesh.metrics import is_closed_manifold
    from graspfactory.physics.decompose import DECIMATE_AGGRESSION, _both_ways, _figures, closed_decimation

    from graspfactory import seeds
    from graspfactory.mesh.repair import repair
    from graspfactory.objects import load_mesh_file

    raw, _ = load_mesh_file(require_validation("graspa", "objects", "tomato_soup_can", "nontextured.ply"), 1.0, "tomato")
    scan, _ = repair(raw, config["repair"], "tomato", seeds.int_seed_for(0, "tomato", "repair"),
                     seeds.rng_for(0, "tomato", "repair", "distance"))
    assert is_closed_manifold(scan)
    assert not is_closed_manifold(quadric_decimate(scan, 1.0 - 5000 / len(scan.faces), DECIMATE_AGGRESSION))
    copy = closed_decimation(scan, 5000)
    assert copy is not None and is_closed_manifold(copy) and 4500 <= len(copy.faces) <= 5000
    d = _figures(*_both_ways(scan, copy, 20000, np.random.default_rng(0)), scan)
    assert d["p99_mm"] <= 1.0 and d["hausdorff_mm"] <= 3.0, d  # within the default bound


def test_bodies_are_cut_one_by_one_and_a_cavity_keeps_its_body(params):
    """Two overlapping solids are cut one by one, each into what it alone needs (CoACD on their
    whole cuts the overlap too); a body with a cavity (a shell wound inward inside it) is cut whole."""
    from graspfactory.physics.decompose import bodies_to_cut, coacd_parts

    a = trimesh.creation.box((0.04, 0.01, 0.01))
    b = trimesh.creation.box((0.01, 0.04, 0.01))  # a cross: two boxes through each other
    cross = trimesh.util.concatenate([a, b])
    assert [len(x.faces) for x in bodies_to_cut(cross)] == [12, 12]
    runs = []
    parts = coacd_parts(cross, dict(params, convex_first=False), 5, runs)
    assert len(parts) == 2 and runs[0]["bodies"] == 2 and runs[0]["evaluations"] == 2  # each convex: kept whole
    inner = trimesh.creation.box((0.01, 0.005, 0.005))
    inner.invert()
    hollow = trimesh.util.concatenate([trimesh.creation.box((0.03, 0.02, 0.02)), inner])
    assert len(bodies_to_cut(hollow)) == 1


def test_a_coacd_that_works_without_a_line_is_stopped_as_stalled(params):
    """The stall guard: a CoACD child that works ``stall_cpu_s`` of its own CPU seconds without a
    line (here a twentieth of a second, less than its one evaluation of a 20,480-face sphere) is
    stopped, and the body is its hull, within the vertex cap, the run recorded as stalled."""
    from graspfactory.physics.decompose import CoacdStalled, coacd_parts, hull_vertex_cap, run_coacd

    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.03)
    p = dict(params, convex_first=False, stall_cpu_s=0.05)
    with pytest.raises(CoacdStalled, match="without a line"):
        run_coacd([sphere], p, 5, p["threshold"], 10**6, p["stall_cpu_s"])
    runs = []
    parts = coacd_parts(sphere, dict(p, max_faces=0), 5, runs)
    assert len(runs) == 1 and runs[0]["stopped"] and "0.05 CPU-s without a line" in runs[0]["stalled"]
    assert len(parts) == 1 and len(parts[0]) <= hull_vertex_cap(p)


def test_a_hull_in_place_of_parts_keeps_to_the_vertex_cap():
    """The fallback hull of a body whose hull has more vertices than the cap (a sphere's 642) is
    the hull of a farthest-point sample of them: at most the cap, every vertex one of the hull's,
    and most of the volume."""
    from graspfactory.physics.decompose import capped_hull

    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.03)
    v = capped_hull(np.asarray(sphere.vertices), 64)
    assert len(v) <= 64 and trimesh.convex.convex_hull(v).volume > 0.85 * sphere.volume
    assert np.all(np.min(np.linalg.norm(v[:, None] - sphere.vertices[None], axis=2), axis=1) < 1e-12)
    small = trimesh.creation.box((0.01, 0.01, 0.01))
    assert len(capped_hull(np.asarray(small.vertices), 64)) == 8
