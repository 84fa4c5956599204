"""The simulated part is the part: an object whose convex parts are out of the surface bound is
simulated on its repaired mesh (SAPIEN: PhysX's signed distance field of the triangle mesh), which
keeps a bore open where the parts' union fills it; MuJoCo and MJX simulate the parts and flag the
labels."""

import numpy as np
import pytest

from conftest import annulus, face_grasp
from graspfactory.physics.protocol import ObjectModel, inertia_per_kg
from graspfactory.physics.stages import evaluate_grasps, representation_record


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return load_config()["evaluate"]


def ring(representation: str) -> ObjectModel:
    """A ring (bore 100 mm, wall 10 mm, 20 mm high) whose one convex part is the full disc: 50 mm of
    phantom material in the bore, far out of the bound."""
    m = annulus(0.05, 0.06, 0.02, sections=48)
    return ObjectModel([m.convex_hull.vertices], 0.1, float(m.volume), np.asarray(m.center_mass), m.vertices, m.faces,
                       inertia_per_kg(m), representation=representation, parts_within_bound=False)


def test_the_exact_surface_keeps_a_bore_open_that_the_parts_fill(panda, params):
    """Fingers closing inside the bore: on the parts they start inside the phantom disc (a
    collision); on the exact surface they close on nothing. Across the wall (one finger in the
    bore): on the parts a collision again, on the exact surface the wall is held."""
    in_bore = face_grasp(panda, 0.02)  # pads 15 mm from the axis, the fingers within 42 mm: in the bore
    on_wall = face_grasp(panda, 0.01, offset=(0.055, 0.0, 0.0))
    poses, widths = np.stack([in_bore, on_wall]), np.array([0.02, 0.01])
    parts = evaluate_grasps(ring("parts"), panda, poses, widths, params)
    surface = evaluate_grasps(ring("surface"), panda, poses, widths, params)
    assert parts[0].failure == "initial_collision", parts[0]
    assert surface[0].failure == "no_contact", surface[0]
    assert parts[1].failure == "initial_collision" and surface[1].success, (parts[1], surface[1])
    # flat pads on a curved wall: the outer face touches at x = 60 mm, the bore's at the pad's edges
    # (half its width off the closing axis), so the wall measures more than its 10 mm there
    h = 0.5 * panda.spec["pad"]["width"]
    assert surface[1].closed_width == pytest.approx(0.06 - np.sqrt(0.05**2 - h**2), abs=1e-3)


def test_an_object_on_its_exact_surface_does_not_depend_on_its_parts(panda, params):
    """The wall held across (as above) on the ring's exact surface, its parts once the full disc
    and once the disc's eight sectors: the same trajectory to the bit (the parts set the shapes'
    density, which PhysX's mass computation at the body's entry into the scene saw)."""
    import dataclasses

    from graspfactory.physics.decompose import hull_union

    one = ring("surface")
    disc = one.hulls[0]
    angle = np.arctan2(disc[:, 1], disc[:, 0])
    sectors = [disc[(angle >= a - 1e-9) & (angle <= a + np.pi / 4 + 1e-9)] for a in np.arange(-np.pi, np.pi, np.pi / 4)]
    sectors = [np.vstack([h, [[0, 0, z] for z in (disc[:, 2].min(), disc[:, 2].max())]]) for h in sectors]
    eight = dataclasses.replace(one, hulls=sectors)
    assert eight.density != pytest.approx(one.density, rel=1e-6)  # the sectors' volume is not the disc's
    assert hull_union(sectors).volume == pytest.approx(hull_union([disc]).volume, rel=0.05)
    on_wall = face_grasp(panda, 0.01, offset=(0.055, 0.0, 0.0))[None]
    a, b = (evaluate_grasps(o, panda, on_wall, np.array([0.01]), params, keep_trajectory=True)[0] for o in (one, eight))
    assert a.success and b.success
    assert np.array_equal(np.asarray(a.trajectory["object"]), np.asarray(b.trajectory["object"]))


def test_what_each_engine_simulates_and_flags(params):
    obj = ring("surface")
    assert representation_record(obj, dict(params, engine="sapien")) == {
        "simulated_as": "surface", "parts_within_bound": False, "flagged": False}
    for name in ("mujoco", "mjx"):
        assert representation_record(obj, dict(params, engine=name)) == {
            "simulated_as": "parts", "parts_within_bound": False, "flagged": True}
    assert representation_record(ring("parts"), dict(params, engine="sapien"))["flagged"]


def test_a_surface_model_needs_its_mesh():
    m = annulus(0.02, 0.03, 0.02)
    with pytest.raises(ValueError, match="needs the mesh"):
        ObjectModel([m.convex_hull.vertices], 0.1, float(m.volume), np.zeros(3), representation="surface")


def test_the_sdf_is_cooked_from_one_file_per_mesh_and_spacing(tmp_path):
    from graspfactory.physics.engines.sapien import sdf_mesh_file

    m = annulus(0.02, 0.03, 0.02)
    a, b = sdf_mesh_file(m.vertices, m.faces, 0.001), sdf_mesh_file(m.vertices, m.faces, 0.001)
    assert a == b and a != sdf_mesh_file(m.vertices, m.faces, 0.002)
    rows = [ln.split() for ln in open(a).read().splitlines()]
    v = np.array([[float(x) for x in r[1:]] for r in rows if r[0] == "v"])
    f = np.array([[int(x) - 1 for x in r[1:]] for r in rows if r[0] == "f"])
    assert np.array_equal(v, m.vertices.astype(np.float32).astype(np.float64)) and np.array_equal(f, m.faces)


def test_the_report_lists_what_was_simulated_and_why_it_is_flagged(tmp_path):
    from graspfactory.report import write_report
    from graspfactory.store import Array, provenance, write_store

    def store(name, record):
        path = tmp_path / f"{name}.zarr"
        write_store(path, {"x": Array(np.zeros(1), ("grasp",))},
                    provenance(stage="evaluate", object_id=name, params={}, gripper="franka_panda", inputs={},
                               record=record, seed=0))
        return path

    surface = store("a", {"simulated_as": "surface", "flagged": False, "engine": {"name": "sapien"},
                          "parts_surface_mm": {"p99_mm": 2.5, "hausdorff_mm": 4.0}})
    parts = store("b", {"simulated_as": "parts", "flagged": True, "engine": {"name": "mujoco"},
                        "parts_surface_mm": {"p99_mm": 2.5, "hausdorff_mm": 4.0}})
    rows = write_report([surface, parts], tmp_path / "objects.tsv")
    assert [(r["simulated_as"], r["parts_p99_mm"], r["parts_max_mm"], r["flagged"]) for r in rows] == [
        ("surface", "2.50", "4.00", "no"), ("parts", "2.50", "4.00", "yes")]
    assert rows[0]["why_flagged"] == "" and "mujoco simulated them" in rows[1]["why_flagged"]
