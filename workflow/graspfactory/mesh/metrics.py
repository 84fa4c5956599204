"""Mesh descriptions and distances, recorded by the mesh stages and read by the stats stage."""

from __future__ import annotations

import numpy as np
import point_cloud_utils as pcu
import trimesh


#: A body (connected set of faces) whose |volume| / area, its mean half-thickness, is below this
#: fraction of the mesh's bounding-box diagonal encloses no volume: an open sheet closed as two
#: triangle layers back to back (MeshFix does that). Measured on the light step's results of the
#: Thingi10K defect meshes: such bodies are at 1e-17, every real body at 4e-4 or more.
FLAT_BODY_REL = 1.0e-6


def body_labels(mesh: trimesh.Trimesh) -> np.ndarray:
    """Each face's body: connected components of faces sharing an edge, (n_faces,)."""
    return trimesh.graph.connected_component_labels(mesh.face_adjacency, node_count=len(mesh.faces))


def body_figures(mesh: trimesh.Trimesh, labels: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per body: face labels, signed volume (m^3; negative = inside out, or a cavity) and area (m^2)."""
    lab = body_labels(mesh) if labels is None else labels
    tri = np.asarray(mesh.vertices, dtype=np.float64)[np.asarray(mesh.faces)]
    vol = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
    n = int(lab.max()) + 1 if len(lab) else 0
    return lab, np.bincount(lab, vol, minlength=n), np.bincount(lab, mesh.area_faces, minlength=n)


def flat_bodies(volume: np.ndarray, area: np.ndarray, diagonal: float) -> np.ndarray:
    """Which bodies enclose no volume (:data:`FLAT_BODY_REL`)."""
    return np.abs(volume) <= FLAT_BODY_REL * diagonal * area


def winding_number(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray, chunk: int = 250_000) -> np.ndarray:
    """Generalised winding number of closed triangle surfaces at ``points`` (sum of the triangles'
    signed solid angles / 4 pi; Van Oosterom and Strackee 1983): 1 inside an outward-wound closed
    surface, -1 inside an inward-wound one, 0 outside. Exact arithmetic, no rays: deterministic."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    tri = np.asarray(vertices, dtype=np.float64)[np.asarray(faces)]
    out = np.zeros(len(points))
    step = max(1, chunk // max(len(tri), 1))
    for s in range(0, len(points), step):
        r = tri[None, :, :, :] - points[s:s + step, None, None, :]
        a, b, c = r[:, :, 0], r[:, :, 1], r[:, :, 2]
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("pfi,pfi->pf", a, b) * lc + np.einsum("pfi,pfi->pf", a, c) * lb
               + np.einsum("pfi,pfi->pf", b, c) * la)
        out[s:s + step] = 2.0 * np.arctan2(det, den).sum(axis=1) / (4.0 * np.pi)
    return out


def cavities(mesh: trimesh.Trimesh, labels: np.ndarray, volume: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """Which of the ``candidates`` bodies (boolean per body; inside-out ones) are cavities: lie
    inside a body of positive volume (the winding number of the positive bodies at a point of the
    candidate's surface, the centroid of its largest face, is above one half)."""
    out = np.zeros(len(volume), dtype=bool)
    idx = np.flatnonzero(candidates)
    positive = volume > 0
    if not len(idx) or not positive.any():
        return out
    faces = np.asarray(mesh.faces)
    area = mesh.area_faces
    pts = []
    for b in idx:
        f = np.flatnonzero(labels == b)
        pts.append(mesh.triangles_center[f[np.argmax(area[f])]])
    w = winding_number(np.array(pts), mesh.vertices, faces[positive[labels]])
    out[idx] = w > 0.5
    return out


def body_problems(mesh: trimesh.Trimesh) -> dict:
    """Per-body checks of a watertight mesh: ``flat`` (bodies of no volume), ``inside_out``
    (negative volume and not a cavity of a positive body) and ``cavities``, as counts."""
    lab, vol, area = body_figures(mesh)
    flat = flat_bodies(vol, area, float(np.linalg.norm(mesh.extents)))
    negative = (vol < 0) & ~flat
    cav = cavities(mesh, lab, np.where(flat, 0.0, vol), negative)
    return {"bodies": int(len(vol)), "flat": int(flat.sum()), "inside_out": int((negative & ~cav).sum()),
            "cavities": int(cav.sum())}


def is_closed_manifold(mesh: trimesh.Trimesh) -> bool:
    """Watertight (every edge shared by exactly two faces), consistently wound, positive volume,
    and so body by body: every body encloses a volume (none is a flat sheet of two layers back to
    back) and is wound outward, unless it is a cavity inside another body (wound inward)."""
    if not (len(mesh.faces) and mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0):
        return False
    b = body_problems(mesh)
    return b["flat"] == 0 and b["inside_out"] == 0


def mesh_record(mesh: trimesh.Trimesh) -> dict:
    """Counts and geometry of one mesh (lengths in metres)."""
    edges = mesh.edges_unique_length
    closed = is_closed_manifold(mesh)
    return {
        "faces": int(len(mesh.faces)),
        "vertices": int(len(mesh.vertices)),
        "bodies": int(mesh.body_count),
        "watertight": bool(mesh.is_watertight),
        "winding_consistent": bool(mesh.is_winding_consistent),
        "volume_m3": float(mesh.volume) if closed else None,
        "area_m2": float(mesh.area),
        "bbox_min": mesh.bounds[0].tolist(),
        "bbox_max": mesh.bounds[1].tolist(),
        "bbox_diagonal": float(np.linalg.norm(mesh.extents)),
        "edge_length_mean": float(edges.mean()) if len(edges) else 0.0,
        "edge_length_std": float(edges.std()) if len(edges) else 0.0,
    }


def closest_on_faces(points: np.ndarray, mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each point's closest point on ``mesh``'s surface, (n, 3), its distance (m), (n,), and the
    face it lies on, (n,)."""
    d, fid, bc = pcu.closest_points_on_mesh(np.ascontiguousarray(points, dtype=np.float64),
                                            np.ascontiguousarray(mesh.vertices, dtype=np.float64),
                                            np.ascontiguousarray(mesh.faces, dtype=np.int32))
    # pcu squeezes the arrays of a single point: keep them (n, ...) for any n
    fid, bc = np.asarray(fid).reshape(-1), np.asarray(bc).reshape(-1, 3)
    tri = np.asarray(mesh.vertices)[np.asarray(mesh.faces)[fid]]
    return np.einsum("ij,ijk->ik", bc, tri), np.asarray(d, dtype=np.float64).reshape(-1), fid


def closest_points(points: np.ndarray, mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """Each point's closest point on ``mesh``'s surface, (n, 3), and its distance (m), (n,)."""
    return closest_on_faces(points, mesh)[:2]


def point_to_mesh(points: np.ndarray, mesh: trimesh.Trimesh) -> np.ndarray:
    """Distances (m) from points to ``mesh``'s surface."""
    return closest_points(points, mesh)[1]


def surface_distance(a: trimesh.Trimesh, b: trimesh.Trimesh, n: int, rng: np.random.Generator,
                     scale: float | None = None) -> dict:
    """Symmetric surface distances between two meshes from ``n`` area-weighted samples on each.

    Returns ``chamfer`` (mean of the two mean point-to-surface distances), ``hausdorff`` (the
    larger of the two maxima), both in metres and relative to ``scale`` (default: ``a``'s
    bounding-box diagonal).
    """
    pa, _ = trimesh.sample.sample_surface(a, n, seed=rng)
    pb, _ = trimesh.sample.sample_surface(b, n, seed=rng)
    dab = point_to_mesh(pa, b)
    dba = point_to_mesh(pb, a)
    scale = float(scale if scale is not None else np.linalg.norm(a.extents))
    chamfer = 0.5 * (dab.mean() + dba.mean())
    hausdorff = max(dab.max(), dba.max())
    return {"chamfer_m": float(chamfer), "hausdorff_m": float(hausdorff),
            "chamfer_rel": float(chamfer / scale), "hausdorff_rel": float(hausdorff / scale)}


def surface_offsets(out: trimesh.Trimesh, reference: trimesh.Trimesh, n: int, rng: np.random.Generator,
                    exclude_faces: np.ndarray | None = None) -> dict:
    """How far ``out``'s surface lies outside and inside ``reference``'s, in millimetres.

    ``n`` area-weighted samples on ``out`` (leaving out the faces flagged in ``exclude_faces``: new
    surface, such as a cap over a hole, which has no reference surface beside it) are matched to
    their closest point on ``reference``; the signed offset is that distance, positive where the
    sample lies outward of it along ``out``'s outward normal (the side of a closed, consistently
    wound result is well defined where the reference's may not be: an open or inconsistently wound
    input). A remesh's shell offset shows as a positive offset everywhere.

    Returns ``outside_p50/p95/p99/max`` and ``inside_p50/p95/p99/max`` (mm, >= 0),
    ``mean_signed`` (mm) and ``samples``.
    """
    m = out
    if exclude_faces is not None and exclude_faces.any():
        keep = ~np.asarray(exclude_faces, dtype=bool)
        if not keep.any():
            return {f"{s}_{q}": 0.0 for s in ("outside", "inside") for q in ("p50", "p95", "p99", "max")} | \
                {"mean_signed": 0.0, "samples": 0}
        m = trimesh.Trimesh(out.vertices, out.faces[keep], process=False)
    pts, fid = trimesh.sample.sample_surface(m, n, seed=rng)
    q, d = closest_points(pts, reference)
    signed = np.sign(np.einsum("ij,ij->i", pts - q, m.face_normals[fid])) * np.asarray(d)
    signed_mm = 1000.0 * signed
    outside, inside = np.maximum(signed_mm, 0.0), np.maximum(-signed_mm, 0.0)
    fig = {}
    for side, x in (("outside", outside), ("inside", inside)):
        fig.update({f"{side}_p50": float(np.percentile(x, 50)), f"{side}_p95": float(np.percentile(x, 95)),
                    f"{side}_p99": float(np.percentile(x, 99)), f"{side}_max": float(x.max())})
    return {**fig, "mean_signed": float(signed_mm.mean()), "samples": int(n)}


def bbox_growth(reference: trimesh.Trimesh, out: trimesh.Trimesh) -> dict:
    """Growth of ``out``'s axis-aligned bounding box over ``reference``'s, per direction (mm;
    negative = shrank): ``-x, -y, -z`` (how far the minimum moved down), ``+x, +y, +z`` (how far
    the maximum moved up) and their ``max``."""
    lo = 1000.0 * (reference.bounds[0] - out.bounds[0])
    hi = 1000.0 * (out.bounds[1] - reference.bounds[1])
    g = {f"-{a}": float(x) for a, x in zip("xyz", lo)}
    g.update({f"+{a}": float(x) for a, x in zip("xyz", hi)})
    g["max"] = float(max(lo.max(), hi.max()))
    return g
