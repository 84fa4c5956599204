"""The pads' contact patch (physics.pads): an elastic foundation over the pad's face, checked
against the analytic patches of a face, an edge, a corner and a cylinder."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspfactory.physics import pads

#: the Panda's pad face (gripper.yaml): width, length
W, L = 0.0175, 0.0185


def cube(half=0.05, rotation=None):
    v = np.array([[x, y, z] for x in (-half, half) for y in (-half, half) for z in (-half, half)])
    if rotation is not None:
        v = v @ rotation.T
    return v - [v[:, 0].max(), 0.0, 0.0]  # touching the pad's face x = 0 from x < 0


def cylinder(radius=0.02, half=0.05, sides=96):
    a = np.linspace(0.0, 2 * np.pi, sides + 1)[:-1]
    v = np.array([[radius * np.cos(t), radius * np.sin(t), z] for t in a for z in (-half, half)])
    return v - [v[:, 0].max(), 0.0, 0.0]


def lever(vertices, force):
    return pads.pad_patch([pads.hull_equations(vertices)], W, L, force)


def test_gent_modulus_spans_the_stated_range():
    assert pads.MODULUS == pytest.approx(3.6e6, rel=0.01)
    lo, hi = (pads.gent_modulus(s) for s in pads.SHORE_A_RANGE)
    assert lo == pytest.approx(1.70e6, rel=0.01) and hi == pytest.approx(9.39e6, rel=0.01)


def test_gaps_along_a_ray():
    eq = pads.hull_equations(cube(0.01) - [0.002, 0.0, 0.0])  # its face at x = -2 mm
    g = pads.gaps([eq], np.array([[0.0, 0.0, 0.0], [0.0, 0.02, 0.0], [-0.005, 0.0, 0.0]]), np.array([-1.0, 0, 0]))
    assert g[0] == pytest.approx(0.002)
    assert np.isinf(g[1])  # beside the cube
    assert g[2] == pytest.approx(-0.003)  # inside: entered 3 mm behind


@pytest.mark.parametrize("force", [10.0, 70.0])
def test_a_flat_face_presses_evenly_over_the_pad(force):
    p = lever(cube(), force)
    assert p.lever == pytest.approx(pads.uniform_rectangle_lever(W / 2, L / 2), rel=1e-3)
    assert p.area == pytest.approx(W * L, rel=1e-6)
    np.testing.assert_allclose(p.center, 0.0, atol=1e-9)
    # the foundation carries the force: k * sum(u) * cell area
    assert p.depth == pytest.approx(force * pads.LAYER / (pads.MODULUS * W * L), rel=1e-6)


def test_a_face_over_half_the_pad_presses_that_half():
    v = cube() + [0.0, 0.05, 0.0]  # the face covers y > 0 only
    p = lever(v, 30.0)
    assert p.center[0] == pytest.approx(W / 4, rel=0.01)
    assert p.lever == pytest.approx(pads.uniform_rectangle_lever(W / 4, L / 2), rel=0.01)


def test_edge_below_face_corner_below_edge():
    edge = cube(rotation=Rotation.from_euler("z", 45, degrees=True).as_matrix())
    corner_rot, _ = Rotation.align_vectors([[1.0, 0, 0]], [[1.0, 1, 1]])
    corner = cube(rotation=corner_rot.as_matrix())
    for force in (10.0, 70.0):
        face, e, c = lever(cube(), force).lever, lever(edge, force).lever, lever(corner, force).lever
        assert c < e < face
        # a wedge's strip along the pad's length: a line's lever, L / 4, and a little for its width
        assert L / 4 < e < 1.1 * L / 4


def test_a_wedge_sinks_as_the_foundation_says():
    """A 90-degree edge (faces at 45 degrees to the pad) along the pad's length: the strip
    carries k L d^2, so d = sqrt(N h / (E L)). The depth is counted from the nearest cell's centre,
    which lies half a cell (W / 64) off the edge."""
    edge = cube(rotation=Rotation.from_euler("z", 45, degrees=True).as_matrix())
    p = lever(edge, 70.0)
    half_cell = W / (2 * pads.GRID[0])
    assert p.depth + half_cell == pytest.approx(np.sqrt(70.0 * pads.LAYER / (pads.MODULUS * L)), rel=0.02)


def test_a_cylinders_patch_grows_with_the_force():
    levers = [lever(cylinder(), f).lever for f in (5.0, 20.0, 70.0)]
    areas = [lever(cylinder(), f).area for f in (5.0, 20.0, 70.0)]
    assert levers[0] < levers[1] < levers[2]
    assert areas[0] < areas[1] < areas[2]


def test_soft_pad_on_either_side_and_on_a_mesh():
    """A pad on the left (its link's x outward, so the part lies at x > 0) sees the mirrored part
    as the right pad sees it; a part given as its mesh (simulated on its exact surface) makes the
    same patch as its convex hull; a pad that has not moved, or moved along its normal only, keeps
    its gaps (shifted by the move) and its patch."""
    import trimesh

    v = cube()
    right = pads.SoftPad(W, L, 1.0, hulls=[v])
    left = pads.SoftPad(W, L, -1.0, hulls=[-v])
    mesh = trimesh.convex.convex_hull(v)
    on_mesh = pads.SoftPad(W, L, 1.0, mesh=(mesh.vertices, mesh.faces))
    T = np.eye(4)
    a, b, c = right.patch(T, 50.0), left.patch(T, 50.0), on_mesh.patch(T, 50.0)
    assert a.lever == pytest.approx(b.lever) == pytest.approx(c.lever)
    assert a.area == pytest.approx(c.area)
    g = right.gaps(T)
    found = right._sorted
    np.testing.assert_array_equal(right.gaps(T), g)  # reused
    T2 = np.eye(4)
    T2[0, 3] = -0.001  # the pad 1 mm farther out along its normal: the same rays, 1 mm longer
    fresh = pads.SoftPad(W, L, 1.0, hulls=[v])
    np.testing.assert_allclose(right.gaps(T2), fresh.gaps(T2), atol=1e-12)
    assert right._sorted is found and right.patch(T2, 50.0) == a
    T3 = np.eye(4)
    T3[1, 3] = 0.001  # 1 mm across the face: found again
    right.gaps(T3)
    assert right._sorted is not found


def test_soft_pads_are_not_built_in_mjx(panda):
    """MJX does not build soft pads (their patch is found on the CPU before every step): asking it
    is a config error, not an object's; MuJoCo builds them."""
    pytest.importorskip("mujoco")
    from graspfactory.config import load_config
    from graspfactory.errors import ConfigError
    from graspfactory.physics.engines import EngineModelError
    from graspfactory.physics.engines import mjx
    from graspfactory.physics.engines.mujoco import model_spec
    from graspfactory.physics.protocol import ObjectModel

    params = dict(load_config()["evaluate"], pad_model="soft")
    obj = ObjectModel([cube(0.02)], 0.1, 6.4e-5, np.zeros(3))
    assert model_spec(obj, panda, params).compile().ntendon == 6  # three per pad
    with pytest.raises(ConfigError, match="pad_model soft") as e:
        mjx._setup(obj, panda, np.eye(4)[None], np.array([0.04]), params, None)
    assert not isinstance(e.value, EngineModelError)


def test_soft_pad_sides_and_reuse():
    """A face over half of the left pad (its link's x outward, the part at x > 0) puts the
    patch's centre on that half; a pad that moved finds its gaps again and forgets its last
    patch; one that has not keeps it while the force is within REUSE_FORCE."""
    v = -(cube() + [0.0, 0.05, 0.0])  # mirrored: the face covers y < 0 of the left pad
    left = pads.SoftPad(W, L, -1.0, hulls=[v])
    p = left.patch(np.eye(4), 30.0)
    assert p.center[0] == pytest.approx(-W / 4, rel=0.01)
    assert left.patch(np.eye(4), 30.0 * (1 + pads.REUSE_FORCE / 2)) is p  # kept
    assert left.patch(np.eye(4), 30.0 * (1 + 2 * pads.REUSE_FORCE)) is not p  # found again
    # moved (the pad now wholly over the part's face): the gaps and the patch found again
    T = np.eye(4)
    T[1, 3] = -W / 2
    q = left.patch(T, 30.0)
    assert q.center[0] == pytest.approx(0.0, abs=1e-3) and q.lever > p.lever
    left.gaps(np.eye(4))  # back where it was: found again, nothing kept from before
    assert left.patch(np.eye(4), 30.0).center[0] == pytest.approx(-W / 4, rel=0.01)


@pytest.mark.parametrize("turn", [0.0, 30.0])
def test_soft_pads_fast_patch_is_the_patch(turn):
    """SoftPad.patch (the depth searched over cells sorted once per pose) gives what patch() gives
    on the same gaps, on an edge, a corner and a cylinder, at several forces."""
    R = Rotation.from_euler("x", turn, degrees=True).as_matrix()
    corner_rot, _ = Rotation.align_vectors([[1.0, 0, 0]], [[1.0, 1, 1]])
    for v in (cube(rotation=Rotation.from_euler("z", 45, degrees=True).as_matrix()),
              cube(rotation=corner_rot.as_matrix()), cylinder()):
        v = v @ R.T
        v = v - [v[:, 0].max(), 0.0, 0.0]
        sp = pads.SoftPad(W, L, 1.0, hulls=[v])
        for f in (3.0, 20.0, 70.0):
            fast = sp.patch(np.eye(4), f)
            yz, a = pads.face_grid(W, L)
            slow = pads.patch(yz, sp.gaps(np.eye(4)), a, f)
            assert fast.lever == pytest.approx(slow.lever, rel=1e-9)
            assert fast.depth == pytest.approx(slow.depth, rel=1e-9)
            np.testing.assert_allclose(fast.center, slow.center, atol=1e-12)
            assert fast.area == pytest.approx(slow.area)


def test_pad_rays_are_the_reference_casts():
    """A pad's rays, cast at once on every convex part (hulls grouped and padded) and on an exact
    surface (embree's faces, their planes read once), see the part where a ray cast on each hull
    alone and trimesh's intersects_location see it, to the bit."""
    import trimesh

    rng = np.random.default_rng(3)
    hulls = [rng.normal(size=(int(rng.integers(8, 40)), 3)) * 0.01 + rng.normal(size=3) * 0.006 for _ in range(5)]
    cyl = trimesh.creation.cylinder(0.015, 0.05, sections=48)
    hits = cyl_hits = 0
    for k in range(20):
        R = Rotation.random(random_state=k).as_matrix()
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, R[:, 0] * 0.03 + rng.normal(size=3) * 0.004  # its rays towards the parts
        pad = pads.SoftPad(0.02, 0.03, 1.0, hulls=hulls)
        o = pad.origins @ R.T + T[:3, 3]
        u = R @ pad.direction
        alone = np.min([pads.gaps([pads.hull_equations(h)], o, u) for h in hulls], axis=0)
        assert np.array_equal(pad.gaps(T), alone - pads.BEHIND)
        hits += np.isfinite(alone).sum()
        on_mesh = pads.SoftPad(0.02, 0.03, 1.0, mesh=(cyl.vertices, cyl.faces))
        loc, ray, _ = cyl.ray.intersects_location(o, np.tile(u, (len(o), 1)), multiple_hits=False)
        ref = np.full(len(o), np.inf)
        ref[ray] = (loc - o[ray]) @ u
        assert np.array_equal(on_mesh.gaps(T), ref - pads.BEHIND)
        cyl_hits += np.isfinite(ref).sum()
    assert hits > 5000 and cyl_hits > 5000  # most rays meet the parts