"""The bodies of a closed mesh as solids (manifold3d): which of them overlap, and the one solid
they make together.

A closed mesh may hold several bodies (faces connected by edges), each wound outward (a solid) or
inward (a cavity inside a solid). Where two solids overlap (CAD exports that keep a part's
features as separate solids: the ABC part's three; Thingi10K's 54227), the mesh's own volume,
centre of mass and inertia count the overlap twice, and the faces of one body inside another are
surface that no finger can reach. ``repair`` makes such a mesh one solid (:func:`one_solid`), and
``decompose`` does the same for a copy PhysX's signed distance field can take.
"""

from __future__ import annotations

import manifold3d
import numpy as np
import trimesh


def _solid(body: trimesh.Trimesh, flip: bool = False) -> manifold3d.Manifold:
    faces = np.asarray(body.faces)
    return manifold3d.Manifold(manifold3d.Mesh(np.asarray(body.vertices, np.float32),
                                               np.ascontiguousarray(faces[:, ::-1] if flip else faces, dtype=np.uint32)))


def _bodies(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    return list(mesh.split(only_watertight=False)) if mesh.body_count > 1 else [mesh]


def overlapping_bodies(mesh: trimesh.Trimesh, max_bodies: int = 64) -> int:
    """How many pairs of the mesh's outward bodies (its solids, not its cavities) overlap by more
    than a millionth of its volume: one solid inside another (Thingi10K's 61459, whose SDF PhysX
    stepped for minutes without end) or the ABC part's three solids. Above ``max_bodies`` bodies
    every pair is counted as overlapping (not checked: the check grows with their square)."""
    bodies = [b for b in _bodies(mesh) if float(b.volume) > 0] if mesh.body_count > 1 else []
    if len(bodies) < 2:
        return 0
    if len(bodies) > max_bodies:
        return len(bodies) * (len(bodies) - 1) // 2
    solids = [_solid(b) for b in bodies]
    boxes = [b.bounds for b in bodies]
    tol = 1e-6 * abs(float(mesh.volume))
    n = 0
    for i in range(len(solids)):
        for j in range(i + 1, len(solids)):
            if np.all(boxes[i][0] <= boxes[j][1]) and np.all(boxes[j][0] <= boxes[i][1]) \
                    and (solids[i] ^ solids[j]).volume() > tol:
                n += 1
    return n


def one_solid(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh | None, dict]:
    """The mesh's bodies made one solid with manifold3d: the union of its outward bodies less its
    cavities (the inward ones). Faces of a body inside another are gone, and manifold3d's own
    processing drops faces of no area. Returns (the solid, or None where manifold3d cannot take a
    body or no body is wound outward; the record: ``bodies``, ``cavities``, or ``why``)."""
    solids, cavities = [], []
    bodies = _bodies(mesh)
    for b in bodies:
        inward = float(b.volume) < 0
        m = _solid(b, flip=inward)
        if m.status() != manifold3d.Error.NoError:
            return None, {"why": f"manifold3d cannot take a body of it ({m.status().name})"}
        (cavities if inward else solids).append(m)
    if not solids:
        return None, {"why": "no body of it is wound outward"}
    one = manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add) if len(solids) > 1 else solids[0]
    if cavities:
        one = one - (manifold3d.Manifold.batch_boolean(cavities, manifold3d.OpType.Add) if len(cavities) > 1 else cavities[0])
    out = one.to_mesh()
    solid = trimesh.Trimesh(np.asarray(out.vert_properties[:, :3], dtype=np.float64),
                            np.asarray(out.tri_verts, dtype=np.int64), process=False)
    return solid, {"bodies": len(bodies), "cavities": len(cavities)}
