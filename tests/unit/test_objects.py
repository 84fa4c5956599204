import csv

import numpy as np
import pytest
import trimesh

from conftest import REPO, require_validation
from graspfactory.errors import Rejection, StageError
from graspfactory.mesh.metrics import surface_distance
from graspfactory.objects import ObjectEntry, import_object, load_mesh_file, read_manifest, write_manifest
from graspfactory.store import file_sha256


def test_default_manifest_is_valid_and_matches_files():
    entries = read_manifest(REPO / "data" / "objects" / "manifest.tsv")
    assert len(entries) == 13
    for e in entries:
        assert file_sha256(e.path) == e.sha256, e.object_id
        mesh, info = import_object(e)
        ext = mesh.extents
        assert 0.01 <= ext.max() <= 0.2, (e.object_id, ext)   # 1 to 20 cm
        assert mesh.is_watertight, e.object_id
        assert info["geometries"] == 1


@pytest.mark.validation
def test_abc_step_and_stl_give_the_same_part_in_metres():
    step = require_validation("abc", "00000050_80d90bfdd2e74e709956122a_step_000.step")
    stl = require_validation("abc", "00000050_80d90bfdd2e74e709956122a_trimesh_000.stl")
    m_step, n_step = load_mesh_file(step, ObjectEntry("abc", step, "", "auto").scale(), "abc")
    m_stl, _ = load_mesh_file(stl, 1.0, "abc")
    assert n_step == 3  # three solids in the STEP file, all kept
    # About 64.7 x 6.5 x 118 mm, in metres from both files.
    assert np.allclose(m_step.extents, m_stl.extents, atol=2e-4)
    assert np.allclose(sorted(m_step.extents), sorted([0.0065, 0.0647, 0.118]), atol=1e-3)
    d = surface_distance(m_step, m_stl, 3000, np.random.default_rng(0))
    assert d["hausdorff_rel"] < 0.01 and d["chamfer_rel"] < 0.001


@pytest.mark.validation
def test_step_with_wrong_units_is_refused():
    step = require_validation("abc", "00000050_80d90bfdd2e74e709956122a_step_000.step")
    with pytest.raises(StageError, match="import.*auto"):
        ObjectEntry("abc", step, "", "mm").scale()


@pytest.mark.parametrize("ext", ["obj", "stl", "ply", "off", "glb"])
def test_formats_and_units(tmp_path, ext):
    box = trimesh.creation.box((50.0, 20.0, 10.0))  # millimetres
    path = tmp_path / f"box.{ext}"
    box.export(path)
    units = "auto" if ext == "glb" else "mm"
    entry = ObjectEntry("box", path, file_sha256(path), units)
    mesh, info = import_object(entry)
    expect = np.array([50.0, 20.0, 10.0]) * (1.0 if ext == "glb" else 0.001)
    assert np.allclose(mesh.extents, expect), (ext, mesh.extents)
    assert mesh.is_watertight and len(mesh.faces) == 12


def test_changed_file_fails_loudly_naming_object_and_stage(tmp_path):
    path = tmp_path / "box.stl"
    trimesh.creation.box().export(path)
    entry = ObjectEntry("mybox", path, "0" * 64, "m")
    with pytest.raises(StageError) as e:
        import_object(entry)
    assert "mybox" in str(e.value) and "import" in str(e.value) and "sha256" in str(e.value)


def test_unreadable_and_empty_files_are_rejected(tmp_path):
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"solid nothing\nendsolid nothing\n")
    with pytest.raises(Rejection, match="no triangles|cannot read"):
        load_mesh_file(bad, 1.0, "bad")
    with pytest.raises(Rejection, match="unsupported"):
        load_mesh_file(tmp_path / "x.xyz", 1.0, "x")


@pytest.mark.parametrize("name, text", [
    ("truncated.obj", "v 0 0 0\nv 1 x 0\nf 1 2 3\n"),
    ("header_only.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n"),
    ("short.off", "OFF\n3 1 0\n0 0 0\n"),
    ("garbage.glb", "garbage"),
    ("no_buffer.gltf", '{"asset": {"version": "2.0"}, "buffers": [{"uri": "missing.bin", "byteLength": 36}]}'),
])
def test_broken_files_are_rejected_naming_the_file(tmp_path, name, text):
    """A file its reader cannot parse is the input's fault: a rejection that names it."""
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(Rejection) as e:
        load_mesh_file(path, 1.0, "broken")
    assert e.value.stage == "import" and e.value.object_id == "broken"
    assert name in e.value.reason and ("cannot read" in e.value.reason or "no triangles" in e.value.reason)


@pytest.mark.validation
def test_environment_faults_fail_loudly_not_as_rejections(tmp_path, monkeypatch):
    """No memory, a missing reader or a full disk is not the file's fault: the job fails with the
    object, the stage and the reason instead of ending green with a rejected object."""
    path = tmp_path / "box.stl"
    trimesh.creation.box().export(path)
    entry = ObjectEntry("mybox", path, file_sha256(path), "m")

    def out_of_memory(*a, **k):
        raise MemoryError("cannot allocate")

    monkeypatch.setattr(trimesh, "load", out_of_memory)
    with pytest.raises(StageError) as e:
        import_object(entry)
    assert (e.value.object_id, e.value.stage) == ("mybox", "import") and "MemoryError" in e.value.reason
    monkeypatch.undo()
    step = require_validation("abc", "00000050_80d90bfdd2e74e709956122a_step_000.step")
    monkeypatch.setattr(trimesh, "available_formats", lambda: {"stl", "obj"})  # as without cascadio
    with pytest.raises(StageError, match=r"no \.step reader"):
        load_mesh_file(step, 1.0, "part")
    # and the stage itself: no store is written, rejected or otherwise
    monkeypatch.undo()
    from graspfactory.mesh.stages import run_import

    manifest = tmp_path / "objects.tsv"
    manifest.write_text("object_id\tpath\tsha256\tunits\tsource\tlicense\n"
                        f"mybox\tbox.stl\t{file_sha256(path)}\tm\ttest\tCC0-1.0\n")
    monkeypatch.setattr(trimesh, "load", out_of_memory)
    with pytest.raises(StageError):
        run_import(manifest, "mybox", tmp_path / "import.zarr")
    assert not (tmp_path / "import.zarr").exists()


def test_units_auto_needs_a_self_describing_format(tmp_path):
    with pytest.raises(StageError, match="auto"):
        ObjectEntry("x", tmp_path / "x.stl", "", "auto").scale()


def test_manifest_command_writes_a_valid_manifest(tmp_path):
    (tmp_path / "parts" / "sub").mkdir(parents=True)
    trimesh.creation.box().export(tmp_path / "parts" / "a.stl")
    trimesh.creation.icosphere().export(tmp_path / "parts" / "sub" / "b.obj")
    out = tmp_path / "manifest.tsv"
    assert write_manifest(tmp_path / "parts", out, "mm") == 2
    entries = read_manifest(out)
    assert [e.object_id for e in entries] == ["a", "sub__b"]
    assert all(e.path.exists() and e.units == "mm" for e in entries)
    with open(out) as f:
        assert next(csv.reader(f, delimiter="\t")) == ["object_id", "path", "sha256", "units", "source", "license"]


def test_manifest_rejects_duplicates_and_bad_rows(tmp_path):
    m = tmp_path / "m.tsv"
    m.write_text("object_id\tpath\tsha256\tunits\n" + f"a\tx.stl\t{'0'*64}\tmm\n" * 2)
    with pytest.raises(ValueError, match="duplicate"):
        read_manifest(m)
    m.write_text("object_id\tpath\tsha256\tunits\n" + "a b\tx.stl\tnothex\tfurlongs\n")
    with pytest.raises(ValueError, match="invalid"):
        read_manifest(m)
