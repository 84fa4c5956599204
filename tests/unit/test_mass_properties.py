"""The simulated body's mass properties are the part's, whatever its convex parts' overlap.

Two overlapping boxes: A, 6 x 2 x 2 cm about the origin, and B, A's +x half, wholly inside A, so
the solid is A. PhysX and MuJoCo both sum their shapes' mass properties (at the shapes' density):
summed, B (half of A's volume, its centre 15 mm along +x) would move the centre of mass 5 mm
towards +x and change the inertia. The body must get A's: the centre of mass at the origin and
the analytic box tensor."""

import numpy as np
import pytest
import trimesh

from graspfactory.physics.protocol import ObjectModel, inertia_per_kg, principal_inertia

MASS = 0.3
A = trimesh.creation.box((0.06, 0.02, 0.02))
B = trimesh.creation.box((0.03, 0.02, 0.02), transform=trimesh.transformations.translation_matrix([0.015, 0.0, 0.0]))
#: the solid A's inertia about its centre (kg m^2): m/12 (b^2 + c^2) and the cyclic others
ANALYTIC = MASS / 12.0 * np.diag([0.02**2 + 0.02**2, 0.06**2 + 0.02**2, 0.06**2 + 0.02**2])
#: what summing the two parts at one density (MASS over their volume sum) would give instead
SUMMED_COM_X = (0.0 * A.volume + 0.015 * B.volume) / (A.volume + B.volume)


@pytest.fixture(scope="module")
def params():
    from graspfactory.config import load_config

    return load_config()["evaluate"]


def objects():
    """The part as the pipeline gives it (the repaired mesh's inertia) and as a test box is given
    (convex parts alone: the inertia of their union, which is A)."""
    hulls = [np.asarray(A.vertices), np.asarray(B.vertices)]
    return {"mesh": ObjectModel(hulls, MASS, A.volume, np.zeros(3), A.vertices, A.faces, inertia_per_kg(A)),
            "union": ObjectModel(hulls, MASS, A.volume, np.zeros(3))}


def test_the_model_holds_the_solid_s_inertia_not_the_parts_sum():
    assert SUMMED_COM_X == pytest.approx(0.005)  # the error the engines' own sums would make
    for name, obj in objects().items():
        assert np.allclose(obj.inertia, ANALYTIC, rtol=1e-6, atol=1e-12), name  # the union (manifold3d) rounds: 5e-8 off
    moments, axes = principal_inertia(ANALYTIC + 1e-7 * np.array([[0, 1, 0], [1, 0, 0], [0, 0, 0]]))
    assert np.linalg.det(axes) == pytest.approx(1.0)
    assert np.allclose(axes @ np.diag(moments) @ axes.T, ANALYTIC + 1e-7 * np.array([[0, 1, 0], [1, 0, 0], [0, 0, 0]]))


def test_sapien_sets_the_part_s_mass_centre_and_inertia(params):
    from graspfactory.physics.engines.sapien import add_object, new_scene, to_matrix

    for name, obj in objects().items():
        scene = new_scene(params)
        T = np.eye(4)
        T[:3, 3] = [0.1, 0.2, 0.3]
        body = add_object(scene, obj, T, params)
        assert body.mass == pytest.approx(MASS, rel=1e-6), name
        cm = to_matrix(body.cmass_local_pose)
        assert np.allclose(cm[:3, 3], 0.0, atol=1e-7), (name, cm[:3, 3])
        R = cm[:3, :3]
        tensor = R @ np.diag(np.asarray(body.inertia, dtype=np.float64)) @ R.T
        assert np.allclose(tensor, ANALYTIC, rtol=1e-5, atol=1e-10), (name, tensor)


def test_mujoco_and_mjx_models_carry_the_part_s_mass_centre_and_inertia(params, panda):
    """MJX steps MuJoCo's compiled model (``mujoco.model_spec``), so this covers both engines."""
    from graspfactory.physics.engines.mujoco import Layout, model_spec
    from graspfactory.physics.hand import hand_model
    from scipy.spatial.transform import Rotation

    for name, obj in objects().items():
        m = model_spec(obj, panda, params, sensors=False, dummy_parts=2).compile()
        lay = Layout(m, hand_model(panda, panda.max_width, params))
        b = lay.obj_body
        assert m.body_mass[b] == pytest.approx(MASS, rel=1e-9), name
        object_from_body = np.linalg.inv(lay.body_from_object)
        com = (object_from_body @ np.append(m.body_ipos[b], 1.0))[:3]
        assert np.allclose(com, 0.0, atol=1e-9), (name, com)
        R_bi = Rotation.from_quat(np.asarray(m.body_iquat[b])[[1, 2, 3, 0]]).as_matrix()
        R = object_from_body[:3, :3] @ R_bi
        tensor = R @ np.diag(m.body_inertia[b]) @ R.T
        assert np.allclose(tensor, ANALYTIC, rtol=1e-6, atol=1e-12), (name, tensor)


def test_the_decompose_record_holds_the_mesh_s_mass_properties():
    """What the evaluate stage reads (``physics.stages.object_model``): the repaired mesh's centre
    of mass and inertia per kg, beside the parts' volume ratio (here 1.5: B counts twice)."""
    from graspfactory.physics.decompose import hull_arrays

    _, record = hull_arrays([np.asarray(A.vertices), np.asarray(B.vertices)], A)
    assert record["hull_volume_ratio"] == pytest.approx(1.5)
    assert np.allclose(record["center_mass"], 0.0, atol=1e-12)
    assert np.allclose(MASS * np.asarray(record["inertia_per_kg_m2"]), ANALYTIC, rtol=1e-9, atol=1e-12)
