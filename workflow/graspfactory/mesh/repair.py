"""repair: a closed, consistently oriented manifold by the least change that gives one.

A cascade, least change first; each object takes the first step whose result is a closed manifold
within every tolerance, and the record says which (``record["step"]``) and how far the result is
from the input. A closed manifold (:func:`~graspfactory.mesh.metrics.is_closed_manifold`) is one
body by body: each body (faces connected by edges) encloses a volume and is wound outward, or
inward as a cavity inside another body.

1. ``kept``: the input is already a closed, consistently wound manifold; it is passed on as it is.
2. ``light``: fixes that move no surface. Vertices closer than ``merge_tolerance_rel`` of the
   diagonal are merged, degenerate and duplicate faces dropped, the winding made consistent and
   outward body by body (:func:`orient_outward`); if the mesh is still open, MeshFix (Attene 2010,
   through ``pymeshfix``) fills the holes and, where needed, cleans the faces around non-manifold
   and self-intersecting spots. Bodies of no volume (MeshFix closes an open sheet as two layers
   back to back) are dropped and the record says how many, with their faces and area
   (``bodies_dropped``). The result is accepted only if the input's samples still lie on it
   (``light_tolerance_rel``, ``light_max_removed_fraction``), except those on a dropped body of
   no volume: a zero-thickness sheet encloses no solid, and what its loss costs is measured by
   the same checks as any step's, against the whole input, sheets included (Chamfer, Hausdorff,
   offsets, bounding-box growth); the record then says how much of the input lay on them and why
   the result was accepted (``bodies_dropped.input_surface_on_them``, ``bodies_dropped.why``).
3. ``remesh``: the paper's remesh (Huang et al. 2018, "Robust Watertight Manifold Surface Generation
   via Surface Wrapping", point-cloud-utils' ``make_mesh_watertight``) at a resolution derived from
   the part's own feature size (:func:`feature_size`), then every vertex of the result that lies
   within ``project_max_cells`` octree cells of the input is projected onto the input's surface, so
   that the remesh's shell offset (about one cell: 1.1-1.5 mm on a 7 cm part at a fixed 20,000
   leaves) does not remain. Vertices further away span holes wider than that and stay where the
   remesh put them: that is new surface (a cap), and the record says how much. Vertices within
   reach that the projection holds back short of the input (at sharp edges) are not new surface:
   they are offered instead the input's point under their neighbours' centroid
   (``project_relax_iterations`` rounds), so that they slide along the surface onto the edge; those
   still held back stay in every check, and the record counts them (``vertices_held_back``) and
   how far they stayed (``held_back_distance_m``). If the remesh comes
   back as a two-sided shell around an open surface (its holes are wider than the cells: area ratio
   above ``max_area_ratio``), it is retried at the coarser resolutions of ``RESOLUTION_BACKOFF``.
4. rejection, with the reason and the figures of the last step tried.

An accepted result whose bodies overlap is then made one solid (:func:`unite_bodies`): a part is
its bodies' union, not their sum.

Every result is measured against the input (:func:`check`): Chamfer and Hausdorff distance relative
to the diagonal, the signed offset in millimetres of the result's surface outside and inside the
input (:func:`~graspfactory.mesh.metrics.surface_offsets`), the bounding-box growth in each of the
six directions (:func:`~graspfactory.mesh.metrics.bbox_growth`) and the volume change where the
input encloses one. Bounding-box growth above ``max_bbox_growth_mm`` is accepted only where it comes
from new surface (a cap over a hole of the input), and the record then says so in ``bbox_growth_why``.
"""

from __future__ import annotations

import numpy as np
import point_cloud_utils as pcu
import pymeshfix
import trimesh
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..errors import Rejection
from .bodies import one_solid, overlapping_bodies
from .metrics import (bbox_growth, body_figures, body_problems, cavities, closest_points, flat_bodies, is_closed_manifold, mesh_record,
                      surface_distance, surface_offsets)

STAGE = "repair"
#: Fractions of the feature-size resolution tried in turn when the remesh gives a two-sided shell:
#: coarser cells close wider holes.
RESOLUTION_BACKOFF = (1.0, 0.25, 0.0625)
#: Steps of the cascade, least change first.
STEPS = ("kept", "light", "remesh")


def orient_outward(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Consistent winding with outward normals, body by body: the whole mesh is turned if its
    volume is negative, then each body (faces connected by edges) of negative volume is turned
    unless it is a cavity inside a body of positive volume. Bodies of no volume are left as they
    are (:func:`drop_flat_bodies`). A closed manifold comes back unchanged."""
    trimesh.repair.fix_winding(mesh)
    if not mesh.is_watertight:
        return mesh
    if mesh.volume < 0:
        mesh.invert()
    lab, vol, area = body_figures(mesh)
    if len(vol) < 2:
        return mesh
    flat = flat_bodies(vol, area, float(np.linalg.norm(mesh.extents)))
    negative = (vol < 0) & ~flat
    turn = negative & ~cavities(mesh, lab, np.where(flat, 0.0, vol), negative)
    if turn.any():
        faces = np.asarray(mesh.faces).copy()
        sel = turn[lab]
        faces[sel] = faces[sel][:, ::-1]
        mesh.faces = faces
    return mesh


def drop_flat_bodies(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, np.ndarray, dict | None]:
    """Drop the bodies that enclose no volume (two triangle layers back to back: MeshFix closes an
    open sheet so; :data:`~graspfactory.mesh.metrics.FLAT_BODY_REL`). Returns the mesh, the mask of
    the faces kept and what was dropped (``bodies``, ``faces``, ``area_m2``), or None when nothing
    was; :func:`dropped_sheets` gives the dropped faces themselves."""
    if not len(mesh.faces) or not mesh.is_watertight:
        return mesh, np.ones(len(mesh.faces), dtype=bool), None
    lab, vol, area = body_figures(mesh)
    flat = flat_bodies(vol, area, float(np.linalg.norm(mesh.extents)))
    if not flat.any():
        return mesh, np.ones(len(mesh.faces), dtype=bool), None
    keep = ~flat[lab]
    out = trimesh.Trimesh(mesh.vertices, np.asarray(mesh.faces)[keep], process=False)
    out.remove_unreferenced_vertices()
    info = {"bodies": int(flat.sum()), "faces": int((~keep).sum()), "area_m2": float(area[flat].sum())}
    return out, keep, info


def dropped_sheets(mesh: trimesh.Trimesh, keep: np.ndarray) -> trimesh.Trimesh | None:
    """The faces of ``mesh`` that :func:`drop_flat_bodies` dropped (``~keep``), as a mesh."""
    if keep.all():
        return None
    out = trimesh.Trimesh(mesh.vertices, np.asarray(mesh.faces)[~keep], process=False)
    out.remove_unreferenced_vertices()
    return out


def dropped_words(info: dict) -> str:
    return f"dropped {info['bodies']} bodies of no volume ({info['faces']} faces, {info['area_m2'] * 1e6:.1f} mm^2)"


# ----------------------------------------------------------------------------------------- step 2
def merge_close_vertices(mesh: trimesh.Trimesh, tolerance: float) -> trimesh.Trimesh:
    """Merge vertices closer than ``tolerance`` (m), drop degenerate and duplicate faces.

    Vertices are grouped by connected components of the "closer than tolerance" graph and each
    group keeps its lowest-index vertex's position, so no vertex moves by more than the group's
    extent and the result does not depend on any ordering but the input's.
    """
    v = np.asarray(mesh.vertices, dtype=np.float64)
    pairs = cKDTree(v).query_pairs(tolerance, output_type="ndarray") if tolerance > 0 else np.zeros((0, 2), int)
    n = len(v)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    first = np.full(label.max() + 1, n, dtype=np.int64)
    np.minimum.at(first, label, np.arange(n))
    faces = first[label][np.asarray(mesh.faces)]
    out = trimesh.Trimesh(v, faces, process=False, validate=False)
    out.update_faces(out.nondegenerate_faces(height=tolerance * 1e-3))
    out.update_faces(out.unique_faces())
    out.remove_unreferenced_vertices()
    return out


def meshfix(mesh: trimesh.Trimesh, clean: bool) -> trimesh.Trimesh:
    """MeshFix (Attene 2010): fill every hole; with ``clean``, also remove the faces around
    non-manifold, degenerate and self-intersecting spots and fill what that opens. MeshFix is
    deterministic (no random draws)."""
    tm = pymeshfix.PyTMesh()
    tm.set_quiet(True)
    tm.load_array(np.ascontiguousarray(mesh.vertices, dtype=np.float64),
                  np.ascontiguousarray(mesh.faces, dtype=np.int32))
    tm.fill_small_boundaries(0, True)
    if clean:
        tm.clean(10, 3)
    v, f = tm.return_arrays()
    return trimesh.Trimesh(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64), process=False)


def light_fix(mesh: trimesh.Trimesh, params: dict, diagonal: float
              ) -> tuple[trimesh.Trimesh, list[str], dict | None, trimesh.Trimesh | None]:
    """Step 2: the fixes that move no surface, in order; returns the first closed manifold (or
    the last attempt), the list of fixes applied, the bodies of no volume dropped (None if none;
    :func:`drop_flat_bodies`: MeshFix closes an open sheet into two layers back to back) and
    their faces as a mesh (None if none)."""
    done = []
    sheets = []
    out = merge_close_vertices(mesh, params["merge_tolerance_rel"] * diagonal)
    if len(out.vertices) != len(mesh.vertices) or len(out.faces) != len(mesh.faces):
        done.append(f"merged {len(mesh.vertices) - len(out.vertices)} vertices, "
                    f"dropped {len(mesh.faces) - len(out.faces)} degenerate or duplicate faces")
    orient_outward(out)
    done.append("winding made consistent and outward, body by body")
    before = out
    out, keep, dropped = drop_flat_bodies(out)
    if dropped:
        done.append(dropped_words(dropped))
        sheets.append(dropped_sheets(before, keep))

    def joined(extra=None):
        s = sheets + ([extra] if extra is not None else [])
        return trimesh.util.concatenate(s) if s else None

    if is_closed_manifold(out):
        return out, done, dropped, joined()
    for clean in (False, True):
        fixed0 = orient_outward(meshfix(out, clean))
        fixed, keep, d = drop_flat_bodies(fixed0)
        if is_closed_manifold(fixed):
            done.append("MeshFix: holes filled" + (", faces around non-manifold and self-intersecting spots "
                                                    "removed and refilled" if clean else ""))
            more = None
            if d:
                done.append("after MeshFix, " + dropped_words(d))
                dropped = d if dropped is None else {k: dropped[k] + d[k] for k in dropped}
                more = dropped_sheets(fixed0, keep)
            return fixed, done, dropped, joined(more)
    return fixed, done + ["MeshFix gave no closed manifold"], dropped, joined()


# ----------------------------------------------------------------------------------------- step 3
def feature_size(mesh: trimesh.Trimesh, n: int, percentile: float, rng: np.random.Generator) -> float | None:
    """The part's feature size (m): a low percentile of its local thickness and gap width.

    From ``n`` area-weighted surface samples, a ray is cast along each face normal both ways
    (inward: the wall's thickness; outward: the width of the gap to the facing surface); the
    shorter hit of each sample counts. Normals of an inconsistently wound input may point either
    way, hence both. Returns None where no ray hits (a single open sheet).
    """
    pts, fid = trimesh.sample.sample_surface(mesh, n, seed=rng)
    nrm = mesh.face_normals[fid]
    eps = 1e-6 * float(np.linalg.norm(mesh.extents))
    best = np.full(len(pts), np.inf)
    for sign in (-1.0, 1.0):
        d = sign * nrm
        loc, ray, _ = mesh.ray.intersects_location(pts + eps * d, d, multiple_hits=False)
        if len(ray):
            dist = np.linalg.norm(loc - pts[ray], axis=1)
            np.minimum.at(best, ray, dist)
    best = best[np.isfinite(best) & (best > 10 * eps)]
    return float(np.percentile(best, percentile)) if len(best) else None


def remesh_resolution(mesh: trimesh.Trimesh, params: dict, rng: np.random.Generator) -> tuple[int, dict]:
    """Octree leaves for the remesh from the part's feature size: cells of
    ``feature / cells_per_feature``, so that a wall or gap of the feature size spans that many
    cells (leaves ~ area / cell^2, measured: the remesh's cells are about sqrt(area / leaves)),
    clipped to ``[min_resolution, max_resolution]``."""
    feat = feature_size(mesh, params["feature_samples"], params["feature_percentile"], rng)
    area = float(mesh.area)
    if feat is None:
        res = params["max_resolution"]
    else:
        cell = feat / params["cells_per_feature"]
        res = int(np.clip(area / max(cell, 1e-12) ** 2, params["min_resolution"], params["max_resolution"]))
    return res, {"feature_size_m": feat, "resolution": res}


def remesh_watertight(mesh: trimesh.Trimesh, resolution: int, seed: int) -> trimesh.Trimesh:
    """Huang et al. 2018 watertight manifold remesh (deterministic for a given seed)."""
    v, f = pcu.make_mesh_watertight(np.ascontiguousarray(mesh.vertices, dtype=np.float64),
                                    np.ascontiguousarray(mesh.faces, dtype=np.int32),
                                    resolution=int(resolution), seed=int(seed))
    # No vertex merging or degenerate-face removal here: the projection step can make distinct
    # vertices coincide, and merging them would turn the topologically manifold result into a
    # non-manifold one.
    out = trimesh.Trimesh(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64), process=False)
    out.remove_unreferenced_vertices()
    return orient_outward(out)


def _folded(x: np.ndarray, faces: np.ndarray, n0: np.ndarray) -> np.ndarray:
    """Faces of vertex positions ``x`` whose normal turned against ``n0`` (folded over)."""
    t = x[faces]
    c = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return np.einsum("ij,ij->i", c, n0) < 0


def _move_unfolded(v: np.ndarray, prop: np.ndarray, faces: np.ndarray, n0: np.ndarray,
                   vertex_faces: np.ndarray) -> np.ndarray:
    """``prop`` with the vertices of every folded triangle put back to ``v``, until none folds
    (``v`` folds none; only the faces of a moved vertex, ``vertex_faces``, can)."""
    prop = prop.copy()
    while True:
        vf = vertex_faces[(prop != v).any(axis=1)].ravel()
        near = np.unique(vf[vf >= 0])
        bad = near[_folded(prop, faces[near], n0[near])]
        if not len(bad):
            return prop
        idx = np.unique(faces[bad])
        moved = idx[(prop[idx] != v[idx]).any(axis=1)]
        if not len(moved):  # cannot happen from a valid state; stay where we were
            return v.copy()
        prop[moved] = v[moved]


def project_onto(remeshed: trimesh.Trimesh, target: trimesh.Trimesh, max_distance: float,
                 targets: tuple[float, ...] = (1.0, 0.5, 0.75, 0.875, 0.9375, 1.0),
                 relax_iterations: int = 0, tolerance: float = 0.0,
                 ) -> tuple[trimesh.Trimesh, np.ndarray, np.ndarray]:
    """Move each vertex of ``remeshed`` within ``max_distance`` of ``target`` onto its closest
    point of ``target``'s surface, as far as no triangle folds over.

    A vertex moves a fraction ``alpha`` of the way. In rounds, every vertex not yet there is
    offered the round's fraction (``targets``: all the way first, then part of it for those held
    back); where that turns a triangle's normal against the remesh's (it folds over: at sharp
    edges, where neighbouring vertices land on different faces), the vertices of that triangle
    keep their last fraction, until no triangle folds.

    Then, for up to ``relax_iterations`` rounds, each vertex still held back (within
    ``max_distance`` but further than ``tolerance`` from the target) is offered the target's
    surface point closest to the centroid of its neighbours (all the way, half, a quarter), again
    as far as no triangle folds: at a sharp or free edge of the target a vertex's own closest
    point lies beyond its neighbours' (its triangles would fold), the point under its neighbours'
    centroid does not, so the vertex slides along the surface onto the edge instead of staying off
    it. The connectivity is untouched, so the result is as closed and manifold as the remesh
    (triangles may collapse to zero area, never turn over).

    Returns the mesh, each vertex's remaining distance to the target's surface (m; the full
    distance for those beyond ``max_distance``) and which vertices were within ``max_distance``
    (the others span a hole; those within it but not all the way there were held back).
    """
    v0 = np.asarray(remeshed.vertices, dtype=np.float64)
    faces = np.asarray(remeshed.faces)
    q, d = closest_points(v0, target)
    reach = d <= max_distance
    n0 = remeshed.face_normals
    alpha = np.zeros(len(v0))

    def at(a):
        return v0 + a[:, None] * (q - v0)

    for goal in targets:
        prop = np.where(reach, np.maximum(alpha, goal), alpha)
        while True:
            bad = _folded(at(prop), faces, n0)
            if not bad.any():
                break
            idx = np.unique(faces[bad])
            moved = idx[prop[idx] != alpha[idx]]
            if not len(moved):  # cannot happen from a valid state; stay where we were
                prop = alpha.copy()
                break
            prop[moved] = alpha[moved]
        alpha = prop
    v = at(alpha)
    left = (1.0 - alpha) * d
    if relax_iterations > 0:
        n = len(v)
        e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
        adj = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
        adj = ((adj + adj.T) > 0).astype(np.float64).tocsr()
        deg = np.maximum(np.asarray(adj.sum(axis=1)).ravel(), 1.0)
        vertex_faces = trimesh.Trimesh(v, faces, process=False).vertex_faces  # (n, k), -1 padded
        for _ in range(relax_iterations):
            held = np.flatnonzero(reach & (left > tolerance))
            if not len(held):
                break
            goal_pos, _ = closest_points((adj[held] @ v) / deg[held, None], target)
            any_moved = False
            for frac in (1.0, 0.5, 0.25):
                cand = v[held] + frac * (goal_pos - v[held])
                # a vertex only moves closer to the target (a centroid over a thin wall may have its
                # closest point on the far side; part of the way there is off the surface)
                cand_left = closest_points(cand, target)[1]
                closer = cand_left < left[held]
                prop = v.copy()
                prop[held[closer]] = cand[closer]
                new = _move_unfolded(v, prop, faces, n0, vertex_faces)
                moved = (new[held] != v[held]).any(axis=1)
                left[held[moved]] = cand_left[moved]
                any_moved |= bool(moved.any())
                v = new
            if not any_moved:
                break
    return trimesh.Trimesh(v, faces, process=False), left, reach


def remesh(mesh: trimesh.Trimesh, params: dict, seed: int, rng: np.random.Generator,
           record: dict) -> tuple[trimesh.Trimesh, np.ndarray | None]:
    """Step 3: remesh at the feature-size resolution (backing off while the result is a two-sided
    shell), then project onto the input. Returns the mesh and its faces that are new surface."""
    base, info = remesh_resolution(mesh, params, rng)
    record["remesh"] = info
    attempts = record["remesh"]["attempts"] = []
    for factor in RESOLUTION_BACKOFF:
        res = max(params["min_resolution"] // 4, int(base * factor))
        out = remesh_watertight(mesh, res, seed)
        ratio = out.area / max(mesh.area, 1e-300)
        attempts.append({"resolution": res, "area_ratio": float(ratio)})
        if ratio <= params["max_area_ratio"]:
            break
    else:
        raise Rejection(record["object_id"], STAGE, "the remesh came back as a two-sided shell around an open "
                        f"surface at every resolution tried (area ratio {ratio:.2f} > {params['max_area_ratio']}): "
                        "its holes are wider than the octree cells", record)
    record["remesh"]["resolution_used"] = res
    if not params["project"]:
        return out, None
    cell = float(np.sqrt(out.area / res))
    out, left, reach = project_onto(out, mesh, params["project_max_cells"] * cell,
                                    relax_iterations=params["project_relax_iterations"],
                                    tolerance=params["light_tolerance_rel"] * float(np.linalg.norm(mesh.extents)))
    # New surface is only what spans a hole in the input: faces with a vertex beyond the projection's
    # reach. A vertex within reach that the projection held back short of the input (at a sharp edge,
    # where its neighbours land on different faces) is not new surface: its faces stay in every check
    # (distances, offsets, bounding box), and the record counts such vertices and how far they stayed.
    on = left <= params["light_tolerance_rel"] * float(np.linalg.norm(mesh.extents))
    held = reach & ~on
    new_faces = ~reach[out.faces].all(axis=1)
    hd = left[held]
    record["remesh"].update({"cell_m": cell, "vertices_on_input": int(on.sum()),
                             "vertices_over_holes": int((~reach).sum()),
                             "vertices_held_back": int(held.sum()),
                             "held_back_distance_m": {"p95": float(np.percentile(hd, 95)) if len(hd) else 0.0,
                                                      "max": float(hd.max()) if len(hd) else 0.0},
                             "largest_distance_left_m": float(left.max()) if len(left) else 0.0})
    return out, new_faces


# ------------------------------------------------------------------------------------------ check
def new_surface_faces(out: trimesh.Trimesh, mesh: trimesh.Trimesh, tolerance: float) -> np.ndarray:
    """Faces of ``out`` that are not faces of ``mesh`` (hole patches of the light step): faces with
    a vertex at no input vertex's position, or whose three corners form no input face. Positions
    within ``tolerance`` count as one (an STL's per-face vertex copies are one vertex)."""
    vin = np.asarray(mesh.vertices)
    tree = cKDTree(vin)
    pairs = tree.query_pairs(tolerance, output_type="ndarray")
    n = len(vin)
    _, label = connected_components(coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)),
                                    directed=False)
    key_in = {tuple(k) for k in np.sort(label[np.asarray(mesh.faces)], axis=1).tolist()}
    d, idx = tree.query(np.asarray(out.vertices))
    known = d <= tolerance
    fo = np.asarray(out.faces)
    keys = np.sort(label[idx][fo], axis=1).tolist()
    return np.array([not (known[f].all() and tuple(k) in key_in) for f, k in zip(fo, keys)], dtype=bool)


def check(mesh: trimesh.Trimesh, out: trimesh.Trimesh, new_faces: np.ndarray | None, params: dict,
          input_closed: bool, rng: np.random.Generator, light: bool = False,
          sheets: trimesh.Trimesh | None = None) -> tuple[dict, list[str]]:
    """Measure ``out`` against the input; return the figures and the tolerances it breaks.

    ``distance_to_input`` is the symmetric distance of the whole result; the bounds apply to
    ``distance_on_input``, which leaves the new surface (caps over holes, which no input surface
    lies beside) out of the result's samples; the new surface is bounded by its share of the area
    instead. ``light``: also require that the input's surface stays on the result, except where
    it lay on ``sheets`` (the bodies of no volume the light step dropped: a zero-thickness sheet
    encloses no solid): those samples are counted apart, and how much shape their loss costs is
    what the distance, offset and bounding-box checks measure, all against the whole input.
    """
    figures = {}
    problems = []
    diagonal = float(np.linalg.norm(mesh.extents))
    if light:
        pts = trimesh.sample.sample_surface(mesh, params["distance_samples"], seed=rng)[0]
        d = closest_points(pts, out)[1]
        bound = params["light_tolerance_rel"] * diagonal
        away = d > bound
        on_sheets = np.zeros(len(d), dtype=bool)
        if sheets is not None and away.any():
            on_sheets[away] = closest_points(pts[away], sheets)[1] <= bound
        moved = away & ~on_sheets
        off = float(np.mean(moved))
        dm = float(d[moved].max()) if moved.any() else 0.0
        figures["input_surface_moved"] = {"max_m": dm, "fraction_off": off,
                                          "fraction_on_dropped_bodies": float(np.mean(on_sheets)),
                                          "max_m_on_dropped_bodies": float(d[on_sheets].max()) if on_sheets.any() else 0.0}
        if off > params["light_max_removed_fraction"]:
            problems.append(f"the light fixes moved or removed {off:.1%} of the input's surface by more than "
                            f"{bound * 1000:.3f} mm (up to {dm * 1000:.2f} mm) > {params['light_max_removed_fraction']:.1%}"
                            + (f" ({np.mean(on_sheets):.1%} more lay on the dropped bodies of no volume)" if on_sheets.any() else ""))
    figures["distance_to_input"] = surface_distance(mesh, out, params["distance_samples"], rng)
    has_new = new_faces is not None and bool(np.any(new_faces))
    on_input = trimesh.Trimesh(out.vertices, out.faces[~new_faces], process=False) if has_new else out
    if len(on_input.faces) == 0:
        return figures, ["no surface of the result lies on the input"]
    dist = surface_distance(mesh, on_input, params["distance_samples"], rng, scale=diagonal) if has_new \
        else figures["distance_to_input"]
    figures["distance_on_input"] = dist
    off = surface_offsets(out, mesh, params["distance_samples"], rng, exclude_faces=new_faces)
    figures["offset_mm"] = off
    grow = bbox_growth(mesh, out)
    figures["bbox_growth_mm"] = grow
    new_fraction = float(out.area_faces[new_faces].sum() / out.area) if has_new else 0.0
    figures["new_surface_fraction"] = new_fraction
    if new_fraction > params["max_new_surface_fraction"]:
        problems.append(f"{new_fraction:.0%} of the surface is new (caps over holes) > {params['max_new_surface_fraction']:.0%}")
    if dist["hausdorff_rel"] > params["max_hausdorff_rel"]:
        problems.append(f"Hausdorff distance {dist['hausdorff_rel']:.4f} of the diagonal > {params['max_hausdorff_rel']}")
    if dist["chamfer_rel"] > params["max_chamfer_rel"]:
        problems.append(f"Chamfer distance {dist['chamfer_rel']:.4f} of the diagonal > {params['max_chamfer_rel']}")
    for side in ("outside", "inside"):
        if off[f"{side}_p95"] > params["max_offset_mm"]:
            problems.append(f"the surface lies {off[f'{side}_p95']:.3f} mm {side} the input (95th percentile) "
                            f"> {params['max_offset_mm']} mm")
    worst = max(grow["max"], 0.0)
    if worst > params["max_bbox_growth_mm"]:
        # Growth is acceptable only where new surface (a cap over a hole) makes it: the box of the
        # surface that lies on the input must stay within the bound.
        kept_grow = max(bbox_growth(mesh, on_input)["max"], 0.0) if has_new else worst
        if kept_grow <= params["max_bbox_growth_mm"]:
            figures["bbox_growth_why"] = (
                f"the box grows {worst:.3f} mm only through new surface (caps over holes, "
                f"{new_fraction:.1%} of the area); the surface on the input grows {kept_grow:.3f} mm at most")
        else:
            problems.append(f"the bounding box grows {kept_grow:.3f} mm > {params['max_bbox_growth_mm']} mm")
    volume_change = abs(out.volume - mesh.volume) / mesh.volume if input_closed else None
    figures["volume_change"] = volume_change
    if volume_change is not None and volume_change > params["max_volume_change"]:
        problems.append(f"volume changed by {volume_change:.1%} > {params['max_volume_change']:.0%}")
    return figures, problems


# ----------------------------------------------------------------------------------------- repair
def repair(mesh: trimesh.Trimesh, params: dict, object_id: str, seed: int,
           rng: np.random.Generator) -> tuple[trimesh.Trimesh, dict]:
    """Repair one imported mesh by the cascade of the module docstring.

    Parameters
    ----------
    mesh : the canonical imported mesh (metres)
    params : the config's ``repair`` section
    seed : int seed of the remesh; ``rng`` draws the feature-size and distance samples

    Returns
    -------
    mesh, record : the closed manifold and its record: ``step`` (kept, light or remesh),
        ``method`` (in words), ``steps_tried`` (each step's problems), the mesh metrics, the
        distances, offsets and bounding-box growth against the input.

    Raises
    ------
    Rejection : when no step gives a closed manifold within the tolerances; its record holds
        every step's figures.
    """
    before = mesh_record(mesh)
    diagonal = before["bbox_diagonal"]
    input_closed = is_closed_manifold(mesh)
    record = {"object_id": object_id, "input": before, "steps_tried": []}
    tried = record["steps_tried"]

    def accept(step, out, new_faces, method, dropped=None, sheets=None):
        # bodies of no volume go (the light step drops its own before MeshFix sees them): the record
        # says how many and their area; the checks then see the input's surface they covered as gone
        out, keep, more = drop_flat_bodies(out)
        if more:
            method += "; " + dropped_words(more)
            dropped = more if dropped is None else {k: dropped[k] + more[k] for k in dropped}
            new_faces = new_faces[keep] if new_faces is not None else None
        entry = {"step": step}
        if dropped:
            entry["bodies_dropped"] = dict(dropped, area_fraction_of_input=dropped["area_m2"] / max(mesh.area, 1e-300))
        if not is_closed_manifold(out):
            why = f"watertight={out.is_watertight}, winding={out.is_winding_consistent}"
            if out.is_watertight and len(out.faces):
                b = body_problems(out)
                why += f", {b['bodies']} bodies: {b['flat']} of no volume, {b['inside_out']} inside out"
            tried.append({**entry, "problems": [f"no closed manifold ({why})"]})
            return None
        figures, problems = check(mesh, out, new_faces, params, input_closed, rng, light=step == "light",
                                  sheets=sheets)
        moved = figures.get("input_surface_moved", {})
        if dropped and moved.get("fraction_on_dropped_bodies"):
            dist, grow = figures["distance_on_input"], figures["bbox_growth_mm"]["max"]
            entry["bodies_dropped"]["input_surface_on_them"] = moved["fraction_on_dropped_bodies"]
            entry["bodies_dropped"]["why"] = (
                f"{moved['fraction_on_dropped_bodies']:.1%} of the input's surface lay on bodies of no volume "
                f"(zero-thickness sheets, up to {moved['max_m_on_dropped_bodies'] * 1000:.2f} mm from the result), "
                "which enclose no solid; their loss is measured against the whole input: Chamfer "
                f"{dist['chamfer_rel']:.5f} and Hausdorff {dist['hausdorff_rel']:.4f} of the diagonal, offsets "
                f"{figures['offset_mm']['outside_p95']:.3f} / {figures['offset_mm']['inside_p95']:.3f} mm outside / inside "
                f"(p95), bounding-box growth {grow:.3f} mm" + (", all within bounds" if not problems else ""))
        tried.append({**entry, "problems": problems, **figures})
        if problems:
            return None
        record.update({"step": step, "method": method, **figures})
        if dropped:
            record["bodies_dropped"] = entry["bodies_dropped"]
        record.update(mesh_record(out))
        return out

    result = None
    if input_closed and params["skip_if_watertight"]:
        result = accept("kept", orient_outward(mesh.copy()), None, "kept (already a closed, consistently wound manifold)")
    if result is None and params["light_fix"]:
        fixed, done, dropped, sheets = light_fix(mesh, params, diagonal)
        # MeshFix's output vertices differ from the input's by up to ~1e-6 m (measured): match within
        # the light step's own tolerance
        new = new_surface_faces(fixed, mesh, params["light_tolerance_rel"] * diagonal) if len(fixed.faces) else None
        result = accept("light", fixed, new, "light fixes: " + "; ".join(done), dropped, sheets)
        if result is not None:
            record["light_fixes"] = done
    if result is None:
        out, new = remesh(mesh, params, seed, rng, record)
        result = accept("remesh", out, new, "manifold remesh (Huang et al. 2018)" +
                        (", projected onto the input" if params["project"] else ""))
    if result is None:
        last = tried[-1]
        raise Rejection(object_id, STAGE, f"no step of the repair gave a closed manifold within tolerance; "
                        f"{last['step']}: " + "; ".join(last["problems"]), record)
    result = unite_bodies(result, record)
    del record["object_id"]
    return result, record


def unite_bodies(mesh: trimesh.Trimesh, record: dict) -> trimesh.Trimesh:
    """The accepted result made one solid where its bodies overlap (:func:`~.bodies.one_solid`):
    the part is their union, whose mass properties count no overlap twice and whose surface has no
    faces inside the material. The step's checks measured the result before this (the input's
    faces inside another body are then gone by design); ``record["bodies_united"]`` gives the pairs
    that overlapped and the volume before and after, or why the union was not taken."""
    pairs = overlapping_bodies(mesh)
    if not pairs:
        return mesh
    united, info = one_solid(mesh)
    if united is None or not is_closed_manifold(united):
        record["bodies_united"] = {"overlapping_pairs": pairs, "why": info.get("why", "their union is not a closed manifold")}
        return mesh
    record["bodies_united"] = {"overlapping_pairs": pairs, **info, "volume_before_m3": float(mesh.volume),
                               "volume_m3": float(united.volume)}
    record["method"] += f"; {pairs} pairs of overlapping bodies made one solid"
    record.update(mesh_record(united))
    return united
