"""The export SE(3)-DiffusionFields reads: `acronym-export --layout classes`.

The reader below is SE(3)-DiF's, re-implemented from robotgradient/grasp_diffusion at 59b633c
(se3dif/datasets/acronym_dataset.py: AcronymGrasps, AcronymGraspsDirectory and
AcronymAndSDFDataset), not imported: the glob ``grasps/<class>/*.h5``, the class as the second
component of ``object/file``, the SDF file's name cut from the mesh's at the first '.', the mesh
loaded as OBJ and scaled by ``object/scale``, the SDF points mapped to the mesh frame by
``(x + loc) * scale * object/scale``. Its random draws and its factor of 8 (``self.scale``) are
left out; its training script runs it with ``augmented_rotation=False``.

The dataset is four small parts (a box, a cylinder, a ring and a box whose grasps all succeed)
with analytic grasps across their faces, labelled successful, and the same grasps backed off
0.1 m along the approach, labelled failed; merged through the command line from a manifest with a
``class`` column and a split table chosen here.
"""

from __future__ import annotations

import glob
import logging
import os
import pickle
from pathlib import Path

import h5py
import numpy as np
import pytest
import trimesh
import zarr

import graspfactory
from conftest import REPO, annulus, require_validation
from graspfactory.cli import main
from graspfactory.dataset import acronym, merge, synthetic
from graspfactory.dataset.layout import ADDED_LATER
from graspfactory.errors import InputError
from graspfactory.objects import read_manifest

G = "franka_panda"
GRIPPER = REPO / "data" / "grippers" / G
SDF_POINTS, PCL_POINTS = 4000, 2000  # above the 1500 and 1000 AcronymAndSDFDataset draws per item
BOX = (0.05, 0.03, 0.04)
# object id -> (class in the manifest, split); all_good has no failed grasp, which the reader needs
OBJECTS = {"box_a": ("Box", "train"), "cyl.b": ("", "val"), "ring_c": ("Ring", "test"), "all_good": ("Box", "val")}
SPLITS_ALL = ("train", "val", "test")


# --- the dataset ---------------------------------------------------------------------------------

def _pose(gripper, closing, approach, tcp, width) -> np.ndarray:
    x = np.asarray(closing, float) / np.linalg.norm(closing)
    z = np.asarray(approach, float) / np.linalg.norm(approach)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z
    T[:3, 3] = np.asarray(tcp, float) - float(gripper.tcp_z(width)) * z
    return T


def _grasps(gripper, oid: str):
    """(mesh, poses, widths, success): grasps across the part, then the same backed off."""
    ok = []
    if oid in ("box_a", "all_good"):
        mesh = trimesh.creation.box(BOX)
        axes = np.eye(3)
        for c in range(3):  # close across each pair of faces, approach along each other axis, both ways
            for a in range(3):
                if a != c:
                    for s in (1, -1):
                        off = axes[3 - a - c] * 0.004 * s
                        ok.append((_pose(gripper, axes[c], s * axes[a], off, BOX[c] + 0.01), BOX[c] + 0.01))
    elif oid == "cyl.b":
        mesh = trimesh.creation.cylinder(radius=0.02, height=0.06, sections=32)
        for t in np.linspace(0, np.pi, 6, endpoint=False):
            x = [np.cos(t), np.sin(t), 0]
            ok.append((_pose(gripper, x, [0, 0, -1], [0, 0, 0.01], 0.05), 0.05))
            ok.append((_pose(gripper, x, [-np.sin(t), np.cos(t), 0], [0, 0, -0.01], 0.05), 0.05))
    else:
        mesh = annulus(0.01, 0.03, 0.02, sections=48)
        for t in np.linspace(0, 2 * np.pi, 8, endpoint=False):
            x = np.array([np.cos(t), np.sin(t), 0])
            ok.append((_pose(gripper, x, [0, 0, -1], 0.02 * x, 0.03), 0.03))
    poses = [T for T, _ in ok]
    widths = [w for _, w in ok]
    if oid != "all_good":
        for T, w in ok[::2]:
            B = T.copy()
            B[:3, 3] -= 0.1 * T[:3, 2]
            poses.append(B)
            widths.append(w)
    success = np.arange(len(poses)) < len(ok)
    return mesh, np.array(poses), np.array(widths), success


@pytest.fixture(scope="module")
def dataset(tmp_path_factory, panda) -> Path:
    tmp = tmp_path_factory.mktemp("se3dif")
    rows = ["object_id\tpath\tsha256\tunits\tsource\tlicense\tclass"]
    for oid, (cls, _) in OBJECTS.items():
        synthetic.write_given_object(tmp / "results", G, oid, *_grasps(panda, oid))
        rows.append(f"{oid}\t{oid}.stl\t{'0' * 64}\tm\ttest\tCC0-1.0\t{cls}")
    (tmp / "manifest.tsv").write_text("\n".join(rows) + "\n")
    (tmp / "split.tsv").write_text("object_id\tsplit\tkey\n" + "".join(f"{o}\t{s}\t0.5\n" for o, (_, s) in OBJECTS.items()))
    rc = main(["stage", "merge", "--manifest", str(tmp / "manifest.tsv"), "--split", str(tmp / "split.tsv"),
               "--results", str(tmp / "results"), "--gripper", G, "--out", str(tmp / f"{G}.zarr"),
               "--out-manifest", str(tmp / f"{G}.manifest.json")])
    assert rc == 0
    return tmp / f"{G}.zarr"


def export(dataset: Path, out: Path, *flags: str) -> int:
    return main(["acronym-export", str(dataset), "--out", str(out), "--gripper", G, *flags])


@pytest.fixture(scope="module")
def exported(dataset, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("export") / "data"
    assert export(dataset, out, "--layout", "classes", "--sdf-points", str(SDF_POINTS),
                  "--pcl-points", str(PCL_POINTS)) == 0
    return out


# --- SE(3)-DiF's reader -----------------------------------------------------------------------------

def se3dif_read(data_dir: Path, class_type: str) -> list[dict]:
    """What AcronymAndSDFDataset(class_type) reads of each object, as it reads it."""
    data_dir = str(data_dir)
    items = []
    for grasp_file in sorted(glob.glob(os.path.join(data_dir, "grasps") + "/" + class_type + "/*.h5")):
        with h5py.File(grasp_file, "r") as data:  # AcronymGrasps
            mesh_fname = data["object/file"][()].decode("utf-8")
            mesh_scale = data["object/scale"][()]
            T = np.array(data["grasps/transforms"])
            success = np.array(data["grasps/qualities/flex/object_in_gripper"])
            width = np.array(data["grasps/width"])
        mesh_type, mesh_id = mesh_fname.split("/")[1], mesh_fname.split("/")[-1].split(".")[0]
        sdf_file = os.path.join(data_dir, "sdf", class_type, mesh_fname.split("/")[-1].split(".")[0] + ".json")
        # the point-cloud datasets name it from the mesh's class and cut at '.obj': the same file
        assert sdf_file == os.path.join(data_dir, "sdf", mesh_type, mesh_fname.split("/")[-1].split(".obj")[0] + ".json")
        with open(sdf_file, "rb") as handle:
            sdf_dict = pickle.load(handle)
        mesh = trimesh.load(os.path.join(data_dir, mesh_fname), file_type="obj", force="mesh")  # load_mesh
        mesh.apply_scale(mesh_scale)
        k = sdf_dict["scale"] * mesh_scale
        items.append({
            "file": grasp_file, "mesh_type": mesh_type, "mesh_id": mesh_id, "mesh": mesh, "sdf_dict": sdf_dict,
            "good": T[np.argwhere(success == 1)[:, 0]], "bad": T[np.argwhere(success == 0)[:, 0]],
            "good_width": width[success == 1], "bad_width": width[success == 0],
            "xyz": (sdf_dict["xyz"] + sdf_dict["loc"]) * k, "pcl": (sdf_dict["pcl"] + sdf_dict["loc"]) * k,
            "sdf": sdf_dict["sdf"] * k, "grad_sdf": sdf_dict["grad_sdf"],  # the reader itself uses -grad_sdf
        })
    return items


def pads_land(mesh: trimesh.Trimesh, acronym_poses: np.ndarray, widths: np.ndarray, gripper) -> np.ndarray:
    """Per grasp: each pad, closing from its opening along the gripper's x, meets the mesh within
    its stroke (half the opening). A pad meets the part anywhere on its inner face, so rays leave
    from the face's centre and its four corners (the pad's width and length in gripper.yaml)."""
    _, gripper_from_acronym = acronym.acronym_frame(gripper)
    P = acronym_poses @ np.linalg.inv(gripper_from_acronym)
    pw, pl = gripper.spec["pad"]["width"], gripper.spec["pad"]["length"]
    corners = [(0.0, 0.0)] + [(a * pw / 2, b * pl / 2) for a in (-1, 1) for b in (-1, 1)]
    both = np.ones(len(P), bool)
    for side in (-1.0, 1.0):  # left pad at -x closes along +x, right pad the other way
        hit = np.zeros(len(P), bool)
        for dy, dz in corners:
            local = np.stack([side * widths / 2, np.full_like(widths, dy), gripper.tcp_z(widths) + dz,
                              np.ones_like(widths)], axis=1)
            origins = np.einsum("nij,nj->ni", P, local)[:, :3]
            loc, idx, _ = mesh.ray.intersects_location(origins, -side * P[:, :3, 0], multiple_hits=False)
            d = np.full(len(P), np.inf)
            d[idx] = np.linalg.norm(loc - origins[idx], axis=1)
            hit |= d <= widths / 2 + 1e-9
        both &= hit
    return both


def closest_by_brute_force(mesh: trimesh.Trimesh, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each point's closest surface point, distance and triangle, over every triangle (exact, and
    independent of the export's point_cloud_utils; trimesh's own search misses some)."""
    n, m = len(points), len(mesh.faces)
    c = trimesh.triangles.closest_point(np.tile(mesh.triangles, (n, 1, 1)), np.repeat(points, m, axis=0))
    d = np.linalg.norm(c - np.repeat(points, m, axis=0), axis=1).reshape(n, m)
    tri = d.argmin(axis=1)
    return c.reshape(n, m, 3)[np.arange(n), tri], d[np.arange(n), tri], tri


def inside_convex(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Inside a convex mesh: behind every face's plane (exact; trimesh's ray-based ``contains``
    is not, on some meshes, nor the same from run to run)."""
    offsets = np.einsum("ij,ij->i", mesh.face_normals, mesh.triangles[:, 0])
    return (points @ mesh.face_normals.T - offsets).max(axis=1) < 0


def box_sdf(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The box's exact signed distance and its gradient (where it has one)."""
    q = np.abs(p) - np.asarray(BOX) / 2
    out = np.maximum(q, 0)
    d = np.linalg.norm(out, axis=1) + np.minimum(q.max(axis=1), 0)
    g = np.where((d > 0)[:, None], out / np.maximum(np.linalg.norm(out, axis=1), 1e-300)[:, None],
                 np.eye(3)[q.argmax(axis=1)])
    return d, g * np.sign(p)


# --- tests ------------------------------------------------------------------------------------------

def test_the_manifests_class_reaches_the_dataset_and_older_datasets_still_open(dataset, tmp_path):
    entries = read_manifest(dataset.parent / "manifest.tsv")
    assert [e.object_class for e in entries] == [c for c, _ in OBJECTS.values()]
    ds = graspfactory.load(dataset)
    assert list(ds.objects["class"]) == [c for c, _ in OBJECTS.values()]
    assert ds.object("box_a").info["class"] == "Box" and ds.object("cyl.b").info["class"] == ""
    # an object without a class has the digest a dataset without the field gave it
    root, split = dataset.parent / "results", dataset.parent / "split.tsv"
    merge.merge(root, G, list(OBJECTS), split, tmp_path / "plain.zarr", tmp_path / "plain.json",
                {"collision_negatives": True})
    plain = graspfactory.load(tmp_path / "plain.zarr")
    digests = dict(zip(ds.object_ids, ds.objects["rows_sha256"]))
    assert dict(zip(plain.object_ids, plain.objects["rows_sha256"]))["cyl.b"] == digests["cyl.b"]
    assert dict(zip(plain.object_ids, plain.objects["rows_sha256"]))["box_a"] != digests["box_a"]
    # a store written before objects/class existed reads it as the layout's default
    del zarr.open_group(tmp_path / "plain.zarr", mode="a")["objects"]["class"]
    zarr.consolidate_metadata(tmp_path / "plain.zarr")
    old = graspfactory.load(tmp_path / "plain.zarr")
    assert list(old.objects["class"]) == [ADDED_LATER["objects/class"]] * len(OBJECTS)
    assert old.object("box_a").info["class"] == ""
    (tmp_path / "bad.tsv").write_text("object_id\tpath\tsha256\tunits\tclass\nx\tx.stl\t" + "0" * 64 + "\tm\tMy Mugs\n")
    with pytest.raises(ValueError, match="class"):
        read_manifest(tmp_path / "bad.tsv")


def test_se3difs_reader_finds_every_class_and_its_grasps_pads_land_on_the_mesh(exported, panda):
    assert sorted(p.name for p in (exported / "grasps").iterdir()) == ["Box", acronym.DEFAULT_CLASS]
    files = sorted(str(p.relative_to(exported)) for p in exported.rglob("*") if p.is_file())
    assert files == ["grasps/Box/box_a.h5", "grasps/GraspFactory/cyl_b.h5", "meshes/Box/box_a.obj",
                     "meshes/GraspFactory/cyl_b.obj", "sdf/Box/box_a.json", "sdf/GraspFactory/cyl_b.json"]
    for cls, stem in (("Box", "box_a"), (acronym.DEFAULT_CLASS, "cyl_b")):
        (item,) = se3dif_read(exported, cls)
        assert item["mesh_type"] == cls and item["mesh_id"] == stem
        assert len(item["good"]) and len(item["bad"])  # AcronymAndSDFDataset draws from both
        assert item["good"].shape[1:] == (4, 4) and np.allclose(item["good"][:, 3], [0, 0, 0, 1])
        assert set(item["sdf_dict"]) == {"loc", "scale", "xyz", "sdf", "grad_sdf", "pcl"}
        assert item["sdf_dict"]["xyz"].shape == (SDF_POINTS, 3) and item["sdf_dict"]["pcl"].shape == (PCL_POINTS, 3)
        assert item["sdf_dict"]["loc"].shape == (3,) and isinstance(item["sdf_dict"]["scale"], float)
        # every successful grasp closes both pads on the mesh; backed off 0.1 m, none does
        assert pads_land(item["mesh"], item["good"], item["good_width"], panda).all()
        assert not pads_land(item["mesh"], item["bad"], item["bad_width"], panda).any()
        # the pads' inner faces start clear of the part (the grasps were collision-free)
        _, g_from_a = acronym.acronym_frame(panda)
        P, w = item["good"] @ np.linalg.inv(g_from_a), item["good_width"]
        for side in (-1, 1):
            pad = np.einsum("nij,nj->ni", P, np.stack([side * w / 2, 0 * w, panda.tcp_z(w), 1 + 0 * w], 1))[:, :3]
            assert not inside_convex(item["mesh"], pad).any()


def test_the_sdf_files_sign_distance_and_gradient_agree_with_the_mesh(exported):
    for cls in ("Box", acronym.DEFAULT_CLASS):
        (item,) = se3dif_read(exported, cls)
        mesh, xyz, sdf, grad = item["mesh"], item["xyz"], item["sdf"], item["grad_sdf"].astype(np.float64)
        diag = float(np.linalg.norm(mesh.extents))
        assert item["sdf_dict"]["scale"] == pytest.approx(diag)
        assert np.allclose(item["sdf_dict"]["loc"] * diag, mesh.centroid, atol=1e-9)
        # the points spread as generate_mesh_sdf.py's: near the surface and far beyond the part
        assert np.median(np.abs(sdf)) < 0.1 * diag and np.abs(sdf).max() > 2 * diag
        # pcl lies on the surface
        _, d, _ = closest_by_brute_force(mesh, item["pcl"][:300])
        assert d.max() < 1e-6
        # sign: negative exactly inside the mesh (both parts are convex)
        assert mesh.is_convex
        clear = np.abs(sdf) > 1e-6
        assert np.array_equal(sdf[clear] < 0, inside_convex(mesh, xyz[clear]))
        assert 0.05 < (sdf < 0).mean() < 0.95
        # grad_sdf: a unit vector, from the closest surface point, outward
        assert np.allclose(np.linalg.norm(grad, axis=1), 1, atol=1e-5)
        near = np.flatnonzero(np.abs(sdf) < 0.02 * diag)[:400]
        closest, dist, tri = closest_by_brute_force(mesh, xyz[near])
        assert np.allclose(dist, np.abs(sdf[near]), atol=1e-6)
        want = np.sign(sdf[near])[:, None] * (xyz[near] - closest) / np.maximum(dist, 1e-300)[:, None]
        ok = dist > 1e-7
        assert (np.einsum("ij,ij->i", grad[near][ok], want[ok]) > 0.999).mean() > 0.99
        assert (np.einsum("ij,ij->i", grad[near], mesh.face_normals[tri]) > 0).all()  # never inward
        if cls == "Box":  # the box's SDF in closed form
            d, g = box_sdf(xyz)
            assert np.abs(d - sdf).max() < 1e-6
            assert (np.einsum("ij,ij->i", g, grad) > 0.999).mean() > 0.99


def test_the_sdf_files_are_portable_pickles_and_the_export_is_byte_identical(dataset, exported, tmp_path):
    raw = (exported / "sdf" / "Box" / "box_a.json").read_bytes()
    assert raw[:2] == b"\x80\x04"  # protocol 4: SE(3)-DiF's Python 3.7 reads it
    assert b"_core" not in raw and b"multiarray" not in raw and b"_reconstruct" not in raw  # nor NumPy 1's loader
    d = pickle.loads(raw)
    assert d["xyz"].dtype == np.float32 and d["xyz"].flags.writeable
    assert export(dataset, tmp_path / "again", "--layout", "classes", "--sdf-points", str(SDF_POINTS),
                  "--pcl-points", str(PCL_POINTS)) == 0
    a = {p.relative_to(exported): p.read_bytes() for p in exported.rglob("*") if p.is_file()}
    b = {p.relative_to(tmp_path / "again"): p.read_bytes() for p in (tmp_path / "again").rglob("*") if p.is_file()}
    assert a == b


def test_train_and_val_only_by_default_and_one_sided_objects_left_out(dataset, exported, tmp_path, caplog):
    ds = graspfactory.load(dataset)
    assert ds.split("test") == ["ring_c"]
    assert not (exported / "grasps" / "Ring").exists()
    with caplog.at_level(logging.WARNING):
        files = acronym.export_acronym(dataset, tmp_path / "all", GRIPPER, layout="classes", splits=SPLITS_ALL,
                                       sdf_points=400, pcl_points=100)
    assert [str(f.relative_to(tmp_path / "all")) for f in files] == [
        "grasps/Box/box_a.h5", "grasps/GraspFactory/cyl_b.h5", "grasps/Ring/ring_c.h5"]
    assert "'all_good' left out: all 12 of its exported grasps succeed" in caplog.text
    with pytest.raises(InputError, match="'ring_c' is in the test split"):
        acronym.export_acronym(dataset, tmp_path / "x", GRIPPER, objects=["ring_c"], layout="classes")
    with pytest.raises(InputError, match="no object 'nothing'"):
        acronym.export_acronym(dataset, tmp_path / "x", GRIPPER, objects=["nothing"])
    with pytest.raises(InputError, match="layout"):
        acronym.export_acronym(dataset, tmp_path / "x", GRIPPER, layout="nested")


def test_the_flat_layout_is_unchanged_and_holds_the_same_grasp_files(dataset, exported, tmp_path):
    assert export(dataset, tmp_path / "flat") == 0
    files = sorted(str(p.relative_to(tmp_path / "flat")) for p in (tmp_path / "flat").rglob("*") if p.is_file())
    assert files == sorted([f"grasps/{o}.h5" for o in OBJECTS] + [f"meshes/{o}.obj" for o in OBJECTS])
    for cls, oid, stem in (("Box", "box_a", "box_a"), (acronym.DEFAULT_CLASS, "cyl.b", "cyl_b")):
        with h5py.File(tmp_path / "flat" / "grasps" / f"{oid}.h5", "r") as a, \
                h5py.File(exported / "grasps" / cls / f"{stem}.h5", "r") as b:
            names = []
            a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
            assert a["object/file"][()] == f"meshes/{oid}.obj".encode()
            assert b["object/file"][()] == f"meshes/{cls}/{stem}.obj".encode()
            for n in names:
                if n != "object/file":
                    x, y = a[n][()], b[n][()]
                    assert np.array_equal(x, y, equal_nan=np.asarray(x).dtype.kind == "f"), n
        assert (tmp_path / "flat" / "meshes" / f"{oid}.obj").read_bytes() == \
            (exported / "meshes" / cls / f"{stem}.obj").read_bytes()


def test_import_reads_the_classes_layout_back_with_its_classes(exported, tmp_path):
    files = sorted((exported / "grasps").glob("*/*.h5"))
    acronym.import_acronym(files, tmp_path / "back.zarr", GRIPPER)
    back = graspfactory.load(tmp_path / "back.zarr")
    assert back.object_ids == ["box_a", "cyl_b"] and list(back.objects["class"]) == ["Box", "GraspFactory"]


@pytest.mark.validation
def test_acronyms_own_grasps_through_the_classes_layout_land_on_their_meshes(tmp_path, panda):
    """ACRONYM's Mug and Table, imported and exported again for SE(3)-DiF: its FleX-successful
    grasps close both pads on the mesh the reader loads, and the SDF's sign is the mesh's."""
    files = sorted(require_validation("acronym", "grasps").glob("*.h5"))
    acronym.import_acronym(files, tmp_path / "acr.zarr", GRIPPER)
    assert list(graspfactory.load(tmp_path / "acr.zarr").objects["class"]) == ["Mug", "Table"]
    acronym.export_acronym(tmp_path / "acr.zarr", tmp_path / "data", GRIPPER, layout="classes",
                           sdf_points=SDF_POINTS, pcl_points=PCL_POINTS)
    for cls in ("Mug", "Table"):
        (item,) = se3dif_read(tmp_path / "data", cls)
        assert pads_land(item["mesh"], item["good"], item["good_width"], panda).mean() > 0.95
        # the same grasps read as if their origin were the TCP (a frame without the hand's depth) fail it
        deeper = np.eye(4)
        deeper[2, 3] = panda.tcp_z(panda.max_width)
        assert pads_land(item["mesh"], item["good"] @ deeper, item["good_width"], panda).mean() < 0.5
        # trimesh's ray-based contains, the only reference for these meshes, misjudges a few points of
        # the Table's, not the same ones from run to run (the winding number says they are inside)
        clear = np.abs(item["sdf"]) > 1e-4
        assert ((item["sdf"][clear] < 0) == item["mesh"].contains(item["xyz"][clear])).mean() > 0.99
