"""Generated parts: every family gives closed, outward-wound manifolds within its stated ranges and
the hands' opening; the same seed writes the same bytes; the manifest validates; the default
objects keep their bytes; the split keeps a group together and leaves ungrouped objects as they
were; the benchmark config needs nothing outside the checkout; the docs' tables are the code's."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import re

import numpy as np
import pytest
import trimesh
import yaml
from conftest import REPO
from graspfactory.cli import main
from graspfactory.config import load_config
from graspfactory.dataset import split
from graspfactory.objects import import_object, read_manifest
from graspfactory.parts import make
from graspfactory.parts.csg import stl_bytes
from graspfactory.parts.families import (
    DEFAULT_OBJECTS,
    FAMILIES,
    GRIP_MAX_MM,
    MAX_EXTENT_MM,
    MIN_EXTENT_MM,
    build_default,
)
from graspfactory.parts.space import DECIMALS, VARIANT_JITTER
from graspfactory.store import file_sha256

SEEDS = (0, 1, 2)


def _stl_mesh(data: bytes) -> trimesh.Trimesh:
    """The mesh as the import stage gets it: the float32 STL read back, vertices merged."""
    return trimesh.load(io.BytesIO(data), file_type="stl", process=True)


@pytest.mark.parametrize("family", list(FAMILIES))
def test_every_family_gives_sound_graspable_parts_within_its_ranges(family):
    fam = FAMILIES[family]
    parts = [make.make_part(family, s, 0, 0) for s in SEEDS] + [make.make_part(family, 0, 0, 1)]
    for p in parts:
        for d in fam.space:
            assert d.contains(p.values[d.name]), (p.object_id, d.name, p.values[d.name], d.describe())
        assert fam.check(p.dims) is None
        m = _stl_mesh(p.stl)
        assert m.is_watertight and m.is_winding_consistent and m.volume > 0, p.object_id
        assert m.body_count == 1, p.object_id
        ext = m.extents
        assert MIN_EXTENT_MM <= ext.max() <= MAX_EXTENT_MM and ext.min() <= GRIP_MAX_MM, (p.object_id, ext)
        assert np.allclose(m.bounds.mean(axis=0), 0, atol=1e-3)  # bounding box centred
    # a variant is a near-copy of its design, not a copy: the same features, proportions within 5%
    design, variant = parts[0], parts[-1]
    assert variant.stl != design.stl
    for d in fam.space:
        a, b = design.values[d.name], variant.values[d.name]
        half_step = 0.5 * 10.0 ** -DECIMALS[d.unit] if d.continuous else 0.0  # drawn values are rounded
        assert (abs(b - a) <= VARIANT_JITTER * abs(a) + half_step + 1e-9) if d.continuous else a == b, (d.name, a, b)


def test_draws_keep_every_rule_over_many_designs():
    """The rules a draw must keep, over many designs and variants (dimensions only, nothing built)."""
    from graspfactory import seeds
    from graspfactory.parts.families import snap
    from graspfactory.parts.space import draw_values, vary_values

    for family, fam in FAMILIES.items():
        kept = 0
        for design in range(60):
            rng = seeds.rng_for(7, family, "parts", "design", str(design))
            v = draw_values(fam.space, rng)
            if fam.check(snap(fam.params(v))) is None:
                kept += 1
                for d in fam.space:
                    assert d.contains(v[d.name])
                w = vary_values(fam.space, v, rng)
                assert all(d.contains(w[d.name]) for d in fam.space)
        assert kept >= 30, (family, kept)  # most draws are sound, so a redraw is rare


def test_same_seed_same_bytes_and_different_seeds_differ(tmp_path):
    fams = ["plate", "nut", "strut"]
    a = make.make_parts(tmp_path / "a", 3, 5, fams, variants=2)
    make.make_parts(tmp_path / "b", 3, 5, fams, variants=2)
    files = sorted(p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*") if p.is_file())
    assert len(files) == 9 + 2 and all((tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()
                                       for f in files)
    other = make.make_parts(tmp_path / "c", 3, 6, fams, variants=2)
    assert all(x.stl != y.stl for x, y in zip(a, other))
    # more parts per family add parts and change none of the first ones
    more = make.make_parts(tmp_path / "d", 4, 5, fams, variants=2)
    assert {p.object_id: p.stl for p in a}.items() <= {p.object_id: p.stl for p in more}.items()


def test_the_manifest_validates_and_imports(tmp_path):
    rc = main(["make-parts", "--out", str(tmp_path / "parts"), "--per-family", "3", "--seed", "1",
               "--families", "wheel", "bolt", "--variants", "2"])
    assert rc == 0
    entries = read_manifest(tmp_path / "parts" / "manifest.tsv")  # validated against the manifest schema
    assert [e.object_id for e in entries] == ["wheel_000_00", "wheel_000_01", "wheel_001_00",
                                              "bolt_000_00", "bolt_000_01", "bolt_001_00"]
    with open(tmp_path / "parts" / "manifest.tsv") as f:
        header = next(csv.reader(f, delimiter="\t"))
    assert header == list(make.MANIFEST_HEADER)
    for e in entries:
        family = e.object_id.split("_")[0]
        assert e.object_class == family and e.group == e.object_id.rsplit("_", 1)[0]
        assert e.units == "mm" and e.license == "CC0-1.0" and file_sha256(e.path) == e.sha256
    mesh, info = import_object(entries[0])
    assert mesh.is_watertight and 0.01 <= mesh.extents.max() <= 0.2 and info["scale_to_m"] == 0.001
    assert main(["make-parts", "--out", str(tmp_path / "x"), "--per-family", "0"]) == 2
    with pytest.raises(SystemExit):
        main(["make-parts", "--out", str(tmp_path / "x"), "--per-family", "1", "--families", "gear"])


def test_the_default_objects_keep_their_bytes():
    """The builders the default objects moved into give the committed files, byte for byte."""
    with open(REPO / "data" / "objects" / "manifest.tsv") as f:
        rows = {r["object_id"]: r for r in csv.DictReader(f, delimiter="\t")}
    assert set(rows) == set(DEFAULT_OBJECTS)
    make.make_part("joint", 3, 0, 0)  # other solids built first in this process change nothing
    for oid in DEFAULT_OBJECTS:
        data, _ = stl_bytes(build_default(oid))
        assert hashlib.sha256(data).hexdigest() == rows[oid]["sha256"], oid


def test_the_split_keeps_a_group_together_and_ungrouped_objects_as_they_were(tmp_path):
    f = {"train": 0.6, "val": 0.2, "test": 0.2}
    ids = [f"g{g}_{v}" for g in range(40) for v in range(3)] + [f"solo{i}" for i in range(30)]
    groups = {o: o.split("_")[0] for o in ids if not o.startswith("solo")}
    got = split.assign(ids, f, 0, groups)
    alone = split.assign(ids, f, 0)
    for g in set(groups.values()):
        members = [o for o in ids if groups.get(o) == g]
        assert len({got[o] for o in members}) == 1, g
        assert got[members[0]] == split.assign([g], f, 0)[g]  # the group's key is its name's
    assert all(got[o] == alone[o] for o in ids if o not in groups)
    assert {s for s, _ in got.values()} == set(split.SPLITS)
    assert split.assign(ids, f, 0, {}) == alone
    # the table: unchanged without groups, with a group column when there are
    split.write_split(ids, f, 0, tmp_path / "a.tsv", tmp_path / "a")
    split.write_split(ids, f, 0, tmp_path / "b.tsv", tmp_path / "b", {o: "" for o in ids})
    assert (tmp_path / "a.tsv").read_bytes() == (tmp_path / "b.tsv").read_bytes()
    assert (tmp_path / "a.tsv").read_text().splitlines()[0] == "object_id\tsplit\tkey"
    split.write_split(ids, f, 0, tmp_path / "c.tsv", tmp_path / "c", groups)
    lines = (tmp_path / "c.tsv").read_text().splitlines()
    assert lines[0] == "object_id\tsplit\tkey\tgroup" and lines[1].split("\t")[3] == "g0"
    assert lines[-1].split("\t")[3] == ""


def test_the_split_stage_reads_groups_from_the_manifest(tmp_path):
    make.make_parts(tmp_path / "p", 4, 0, ["nut", "plate"], variants=2)
    out = tmp_path / "split.tsv"
    params = '{"fractions": {"train": 0.5, "val": 0.25, "test": 0.25}}'
    assert main(["stage", "split", "--manifest", str(tmp_path / "p" / "manifest.tsv"), "--out", str(out),
                 "--out-lists", str(tmp_path / "lists"), "--params", params, "--seed", "0"]) == 0
    with open(out) as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    by_group: dict[str, set] = {}
    for r in rows:
        by_group.setdefault(r["group"], set()).add(r["split"])
    assert len(by_group) == 4 and all(len(s) == 1 for s in by_group.values())
    # the default objects' manifest has no groups: their split is what it was
    default = tmp_path / "default.tsv"
    assert main(["stage", "split", "--manifest", str(REPO / "data" / "objects" / "manifest.tsv"), "--out",
                 str(default), "--out-lists", str(tmp_path / "dl"), "--seed", "0"]) == 0
    ids = [e.object_id for e in read_manifest(REPO / "data" / "objects" / "manifest.tsv")]
    fr = load_config()["split"]["fractions"]
    expected = "object_id\tsplit\tkey\n" + "".join(f"{o}\t{s}\t{u:.12f}\n" for o, (s, u) in split.assign(ids, fr, 0).items())
    assert default.read_text() == expected


def test_the_benchmark_config_needs_nothing_outside_the_checkout():
    text = (REPO / "config.benchmark.yaml").read_text()
    cfg = load_config(REPO / "config.benchmark.yaml")
    raw = yaml.safe_load(text)
    assert cfg["manifest"] == "data/parts/manifest.tsv" and ".." not in text and "shared" not in text
    assert "graspa" not in text.lower() and "data/parts/" in (REPO / ".gitignore").read_text()
    assert cfg["evaluate"].get("engine", "sapien") == "sapien" and raw["grippers"] == ["franka_panda"]
    # the documented commands write where the config reads
    assert "graspfactory make-parts --out data/parts --per-family 20 --seed 0" in text
    assert "snakemake --cores all --configfile config.benchmark.yaml" in text
    assert sum(cfg["split"]["fractions"].values()) == pytest.approx(1.0)
    # its time is the measured one: the comments send the reader to docs/parts.md, whose table is
    # rendered from the committed run of this config, with every rule of the workflow in it
    assert "docs/parts.md" in text and "bench/results/benchmark_run.json" in text
    run = json.loads((REPO / "bench" / "results" / "benchmark_run.json").read_text())
    assert run["config"] == "config.benchmark.yaml" and run["log_wall_s"] > 0
    for rule in ("import_object", "repair", "decimate", "decompose", "sample", "collide", "cluster", "evaluate",
                 "merge", "stats", "train", "benchmark"):
        assert run["rule_seconds"][rule] > 0, rule
    assert "<!-- table benchmark_run rule_seconds" in (REPO / "docs" / "parts.md").read_text()


def test_the_docs_tables_are_the_codes_ranges():
    page = (REPO / "docs" / "parts.md").read_text()
    for name, fam in FAMILIES.items():
        section = page.split(f"### `{name}` {{ #{name} }}\n", 1)[1].split("\n### ", 1)[0].split("\n## ", 1)[0]
        rows = re.findall(r"^\| `(\w+)` \| (.*?) \| (.*?) \| (.*?) \|$", section, re.MULTILINE)
        assert rows == [(d.name, d.what, d.describe(), d.basis) for d in fam.space], name
        assert f"Kind: {fam.kind}; grip: {fam.grip}" in section
