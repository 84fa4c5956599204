"""The solid-modelling primitives every part is built from (manifold3d CSG), in millimetres.

Boolean results from manifold3d are closed, consistently wound manifolds by construction. These
primitives are the ones the thirteen default objects were first written with
(``data/objects/make_default_objects.py``): their arguments and their order of operations are
kept exactly, so that the default objects' STL files keep their bytes (their sha256 is in
``data/objects/manifest.tsv``; a test checks it).
"""

from __future__ import annotations

import numpy as np
import trimesh
from manifold3d import CrossSection, Manifold

#: segments of a full circle (a revolved profile gets twice as many)
SEG = 48


def cyl(h: float, r: float, seg: int = SEG, center: bool = False) -> Manifold:
    """A cylinder along +z of height ``h`` and radius ``r`` (from z = 0, or centred)."""
    return Manifold.cylinder(h, r, r, seg, center)


def cone(h: float, r_low: float, r_high: float, seg: int = SEG) -> Manifold:
    """A truncated cone along +z from radius ``r_low`` at z = 0 to ``r_high`` at z = ``h``."""
    return Manifold.cylinder(h, r_low, r_high, seg, False)


def hex_prism(across_flats: float, h: float) -> Manifold:
    """A hexagonal prism along +z from z = 0, two flats parallel to x."""
    r = across_flats / 2 / np.cos(np.pi / 6)
    return Manifold.cylinder(h, r, r, 6).rotate([0, 0, 30])


def box(x: float, y: float, z: float, center: bool = True) -> Manifold:
    """An axis-aligned box, centred on the origin (or from the origin)."""
    return Manifold.cube([x, y, z], center)


def polygon(points) -> CrossSection:
    """A cross-section from one counter-clockwise outline ((k, 2) points, mm)."""
    return CrossSection([np.asarray(points, dtype=np.float64)])


def to_trimesh(m: Manifold) -> trimesh.Trimesh:
    """The solid as a trimesh mesh (vertices merged); fails unless it is a closed manifold."""
    mesh = m.to_mesh()
    v = np.asarray(mesh.vert_properties)[:, :3].astype(np.float64)
    f = np.asarray(mesh.tri_verts).astype(np.int64)
    out = trimesh.Trimesh(v, f, process=True)
    assert out.is_watertight and out.volume > 0, "CSG result must be a closed manifold"
    return out


def stl_bytes(m: Manifold) -> tuple[bytes, trimesh.Trimesh]:
    """Binary STL of the solid with its bounding box centred on the origin, and the mesh written."""
    mesh = to_trimesh(m)
    mesh.apply_translation(-mesh.bounds.mean(axis=0))  # centre the bounding box
    return trimesh.exchange.stl.export_stl(mesh), mesh
