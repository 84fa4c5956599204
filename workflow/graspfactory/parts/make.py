"""Generated parts: designs and variants drawn by seed, written as STL files with their manifest.

A family's part ``k`` is variant ``k % variants`` of design ``k // variants``. A design is one draw
of the family's design space (every range, count, flag and choice), seeded by (seed, family,
design); variant 0 is the design itself and each other variant draws its continuous dimensions
again within +-5% of the design's (:data:`~.space.VARIANT_JITTER`), seeded by (seed, family,
design, variant), keeping its counts, flags and choices: near-copies. The variants of one design
are one ``group`` in the manifest, and the split keeps a group together
(:mod:`graspfactory.dataset.split`). Asking for more parts never changes the ones already drawn.

A draw whose dimensions break its family's rules (a wall under 1.5 mm, features that meet), or
whose part is larger than 200 mm or smaller than 10 mm or has no extent of at most 70 mm, is drawn again from the same
generator, so the result is still a function of the seed alone.
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import trimesh

from .. import seeds
from ..store import write_atomic
from . import VARIANTS
from .csg import stl_bytes
from .families import FAMILIES, GRIP_MAX_MM, MAX_EXTENT_MM, MIN_EXTENT_MM, snap
from .space import draw_values, vary_values

#: draws tried before a design (or a variant) is given up on; no family needs more than a few
MAX_TRIES = 200
LICENSE = "CC0-1.0"
MANIFEST_HEADER = ("object_id", "path", "sha256", "units", "source", "license", "class", "group")


@dataclass(frozen=True)
class Part:
    """One generated part: its id, group and family, the values drawn, the dimensions built and the STL."""

    object_id: str
    group: str
    family: str
    design: int
    variant: int
    values: dict[str, Any]
    dims: Any
    stl: bytes
    mesh: trimesh.Trimesh


def part_id(family: str, design: int, variant: int) -> str:
    return f"{family}_{design:03d}_{variant:02d}"


def group_id(family: str, design: int) -> str:
    return f"{family}_{design:03d}"


def why_unsound(mesh: trimesh.Trimesh) -> str | None:
    """Why a built part is not kept (too large, no extent the hands close across, several bodies)."""
    ext = mesh.extents
    if not MIN_EXTENT_MM <= ext.max() <= MAX_EXTENT_MM:
        return f"largest extent {ext.max():.1f} mm not in [{MIN_EXTENT_MM:g}, {MAX_EXTENT_MM:g}]"
    if ext.min() > GRIP_MAX_MM:
        return f"smallest extent {ext.min():.1f} mm > {GRIP_MAX_MM:g}"
    if mesh.body_count != 1:
        return f"{mesh.body_count} bodies"
    return None


def _attempt(family: str, values: dict) -> tuple[Any, bytes, trimesh.Trimesh] | None:
    fam = FAMILIES[family]
    dims = snap(fam.params(values))
    if fam.check(dims) is not None:
        return None
    stl, mesh = stl_bytes(fam.build(dims))
    if why_unsound(mesh) is not None:
        return None
    return dims, stl, mesh


@functools.lru_cache(maxsize=1024)
def _design_values(family: str, seed: int, design: int) -> tuple[tuple[str, Any], ...]:
    return tuple(_draw(family, seed, design, 0)[0].items())


def design_values(family: str, seed: int, design: int) -> dict[str, Any]:
    """The drawn values of one design (variant 0); its variants start from them."""
    return dict(_design_values(family, seed, design))


def _draw(family: str, seed: int, design: int, variant: int):
    space = FAMILIES[family].space
    if variant == 0:
        rng = seeds.rng_for(seed, family, "parts", "design", str(design))
        base = None
    else:
        base = design_values(family, seed, design)
        rng = seeds.rng_for(seed, family, "parts", "variant", str(design), str(variant))
    for _ in range(MAX_TRIES):
        values = draw_values(space, rng) if base is None else vary_values(space, base, rng)
        got = _attempt(family, values)
        if got is not None:
            return (values, *got)
    raise RuntimeError(f"{family} design {design} variant {variant}: no sound draw in {MAX_TRIES} tries")


def make_part(family: str, seed: int, design: int, variant: int) -> Part:
    """One part, a function of (seed, family, design, variant) alone."""
    if family not in FAMILIES:
        raise KeyError(f"no family {family!r} (families: {', '.join(FAMILIES)})")
    values, dims, stl, mesh = _draw(family, seed, design, variant)
    return Part(part_id(family, design, variant), group_id(family, design), family, design, variant, values, dims,
                stl, mesh)


def plan(per_family: int, families: list[str] | None = None, variants: int = VARIANTS) -> list[tuple[str, int, int]]:
    """(family, design, variant) of every part, family by family."""
    if per_family < 1 or variants < 1:
        raise ValueError("per_family and variants must be at least 1")
    names = list(families) if families else list(FAMILIES)
    unknown = [f for f in names if f not in FAMILIES]
    if unknown:
        raise ValueError(f"no family {unknown[0]!r} (families: {', '.join(FAMILIES)})")
    return [(f, k // variants, k % variants) for f in names for k in range(per_family)]


def make_parts(out: str | os.PathLike, per_family: int, seed: int, families: list[str] | None = None,
               variants: int = VARIANTS) -> list[Part]:
    """Write ``per_family`` parts of each family under ``out`` and their manifest.

    Files: ``out/<family>/<object_id>.stl`` (mm, bounding box centred), ``out/manifest.tsv``
    (object_id, path, sha256, units, source, license, class = the family, group = the family and
    design) and ``out/parts.json`` (every part's drawn values and built dimensions). The same
    arguments write the same bytes.
    """
    out = Path(out)
    parts = [make_part(f, seed, d, v) for f, d, v in plan(per_family, families, variants)]
    source = f"graspfactory make-parts --seed {seed}"
    rows = []
    for p in parts:
        path = out / p.family / f"{p.object_id}.stl"
        write_atomic(path, p.stl)
        rows.append((p.object_id, f"{p.family}/{p.object_id}.stl", hashlib.sha256(p.stl).hexdigest(), "mm", source,
                     LICENSE, p.family, p.group))
    table = io.StringIO()
    w = csv.writer(table, delimiter="\t", lineterminator="\n")
    w.writerow(MANIFEST_HEADER)
    w.writerows(rows)
    write_atomic(out / "manifest.tsv", table.getvalue())
    record = {"seed": seed, "per_family": per_family, "variants": variants,
              "parts": [{"object_id": p.object_id, "group": p.group, "family": p.family, "design": p.design,
                         "variant": p.variant, "values": p.values, "dims": asdict(p.dims),
                         "extents_mm": [round(float(e), 3) for e in p.mesh.extents]} for p in parts]}
    write_atomic(out / "parts.json", (json.dumps(record, indent=1, sort_keys=True) + "\n").encode())
    return parts
