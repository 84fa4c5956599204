"""decompose: convex parts of the repaired mesh for the simulator (CoACD, seeded, within an effort bound).

Two passes, cheapest first:

1. a part that is convex already, or nearly (its convex hull lies within the surface bound of the
   mesh everywhere), gets its convex hull as its one part: no search;
2. otherwise CoACD (Wei et al. 2022, "Approximate Convex Decomposition for 3D Meshes with Collision-
   Aware Concavity and Tree Search") with the config's settings. Its manifold preprocessing is off:
   the repaired mesh is a closed manifold already, and CoACD's own preprocessing remeshes it on a
   voxel grid (preprocess_resolution), which moves the surface.

CoACD with a fixed seed is deterministic; it runs on vertex arrays in a child process on one thread
(:func:`run_coacd`), stopped by a count of its part evaluations (never by a clock), and the
shapes are built from those arrays (SAPIEN's own file-based CoACD path crashed on parts of ~2 cm).

Either way the parts' union is measured against the repaired mesh (:func:`union_distance`): the
boolean union of the hulls (manifold3d) is sampled against the mesh's surface, both ways, and the
figures (mm) go into the decompose store's record, with whether they are within the bound where
fingers touch (:func:`within_bound`: the 99th percentile and the largest distance, not the mean: a
part bridging a groove puts material where none is). An object out of bound is simulated on its
exact surface where the engine can (or on a copy that PhysX's SDF can take: :func:`sdf_copy`), or
flagged, or rejected (:data:`OUT_OF_BOUND`): never silently.
"""

from __future__ import annotations

import json
import os
import queue
import re
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import manifold3d
import numpy as np
import trimesh
from scipy.spatial import ConvexHull

from ..mesh.bodies import one_solid, overlapping_bodies
from ..mesh.metrics import closest_on_faces, point_to_mesh
from ..errors import Rejection
from ..store import Array
from .protocol import inertia_per_kg


#: PhysX cooks a convex mesh with at most this many vertices (its vertexLimit, 255).
PHYSX_HULL_VERTICES = 255
#: a sample this near another surface lies on it, whichever side rounding puts it (m)
ON_SURFACE_M = 1e-6
#: how far :func:`sdf_copy` moves a vertex where the mesh touches itself, into its own sheet (m):
#: far above float32's rounding of a part's coordinates (about 1e-8 m at 0.1 m: PhysX welded
#: Thingi10K's 49883 at its float32-equal vertices), far below the surface bound (1 mm) and the
#: SDF's spacing (1 mm). Measured: SAPIEN cooks and steps the copies of 49883, 49884 and 49220
#: (0.2 CPU-s a trial), whose meshes it could not
DETOUCH_M = 1e-5


def hull_union(hulls: list[np.ndarray]) -> trimesh.Trimesh:
    """The boolean union of the convex hulls of ``hulls`` (vertex arrays) as one mesh."""
    parts = [manifold3d.Manifold.hull_points(np.ascontiguousarray(h, dtype=np.float64)) for h in hulls]
    union = manifold3d.Manifold.batch_boolean(parts, manifold3d.OpType.Add) if len(parts) > 1 else parts[0]
    m = union.to_mesh()
    return trimesh.Trimesh(np.asarray(m.vert_properties[:, :3], dtype=np.float64),
                           np.asarray(m.tri_verts, dtype=np.int64), process=False)


def _outside(points: np.ndarray, mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """(whether each point lies outside ``mesh``, its distance to the surface). Inside or outside:
    the side of the closest face's plane (exact away from edges; at an edge or a corner the point
    is within the distance to it anyway)."""
    closest, d, fid = closest_on_faces(points, mesh)
    return np.einsum("ij,ij->i", points - closest, np.asarray(mesh.face_normals)[fid]) > 0, d


def _both_ways(mesh: trimesh.Trimesh, parts: trimesh.Trimesh, n: int, rng: np.random.Generator,
               mesh_inside: bool = True) -> tuple[np.ndarray, int]:
    """m: the distances of ``n`` area-weighted samples on ``mesh`` to ``parts``' surface (where the
    parts lack material, or add it over the surface) and of ``n`` samples on ``parts`` to the mesh's
    surface, those that lie outside the mesh (phantom material), and how many samples on ``parts``
    lay inside the mesh and were left out: the faces where two parts abut without overlapping (a
    cut's two sides, a gap of micrometres, up to centimetres from the surface inside the material)
    belong to the union's boundary but no finger can reach them.

    ``mesh_inside`` False: the mesh's samples that lie inside ``parts`` are left out too (and
    counted with the others): the faces of a mesh's body that lie inside another of its bodies
    (:func:`sdf_copy`), which no finger reaches either; where ``parts`` adds material over the
    mesh's surface, its own samples outside the mesh still measure it."""
    pa, _ = trimesh.sample.sample_surface(mesh, n, seed=rng)
    pb, _ = trimesh.sample.sample_surface(parts, n, seed=rng)
    outside, d = _outside(pb, mesh)
    if mesh_inside:
        return np.concatenate([point_to_mesh(pa, parts), d[outside]]), int((~outside).sum())
    a_outside, da = _outside(pa, parts)
    keep = a_outside | (da <= ON_SURFACE_M)  # on the copy's surface: the side is rounding's
    return np.concatenate([da[keep], d[outside]]), int((~outside).sum() + (~keep).sum())


def _figures(d: np.ndarray, inside: int, mesh: trimesh.Trimesh) -> dict:
    return {"samples": int(len(d)), "parts_samples_inside": inside, "chamfer_mm": 1000.0 * float(d.mean()),
            "p95_mm": 1000.0 * float(np.percentile(d, 95)), "p99_mm": 1000.0 * float(np.percentile(d, 99)),
            "hausdorff_mm": 1000.0 * float(d.max()), "hausdorff_rel": float(d.max()) / float(np.linalg.norm(mesh.extents))}


def union_distance(mesh: trimesh.Trimesh, hulls: list[np.ndarray], n: int, rng: np.random.Generator) -> dict:
    """How far the surface of the parts' union lies from the mesh's: ``n`` samples on each
    surface, measured to the other, the union's own only where they lie outside the mesh
    (``samples``: those counted, ``parts_samples_inside``: the union's left out; see
    :func:`_both_ways`).

    Returns ``chamfer_mm`` (mean), ``p95_mm``, ``p99_mm`` (percentiles of all samples' distances),
    ``hausdorff_mm`` (their largest) and ``hausdorff_rel`` (of the mesh's bounding-box diagonal),
    and the union's volume.
    """
    union = hull_union(hulls)
    return {**_figures(*_both_ways(mesh, union, n, rng), mesh), "union_volume_m3": float(union.volume)}


def surface_bound(params: dict) -> dict:
    """The bound on the union's distance to the surface, in mm: its 99th percentile and its
    largest, on ``distance_samples`` samples each way."""
    return {"p99_mm": float(params["max_p99_mm"]), "hausdorff_mm": float(params["max_surface_mm"])}


def within_bound(surface: dict, params: dict) -> bool:
    """Whether figures of :func:`union_distance` meet :func:`surface_bound`."""
    return all(surface[k] <= v for k, v in surface_bound(params).items())


def convex_enough(mesh: trimesh.Trimesh, params: dict, rng: np.random.Generator) -> np.ndarray | None:
    """The mesh's convex hull's vertices when that hull lies within the surface bound of the mesh
    (:func:`within_bound`) and has at most PhysX's 255 vertices, else None."""
    hull = mesh.convex_hull
    if len(hull.vertices) > PHYSX_HULL_VERTICES:
        return None  # PhysX would cook it down to its limit, so it would no longer be this hull
    if within_bound(_figures(*_both_ways(mesh, hull, params["distance_samples"], rng), mesh), params):
        return np.asarray(hull.vertices, dtype=np.float64)
    return None


def solid(points: np.ndarray) -> bool:
    """Whether points span a solid: CoACD can return a part of flat points (measured on the ABC
    part), which has no volume, gives no engine a shape and no mass, and is left out (the union's
    distance to the surface still measures what the rest covers)."""
    if len(points) < 4:
        return False
    centred = points - points.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    return bool(sv[2] > 1e-9 * max(sv[0], 1e-30))


def _hull(points: np.ndarray) -> tuple[np.ndarray, float]:
    h = ConvexHull(points)
    return points[h.vertices], float(h.volume)


def hull_vertex_cap(params: dict) -> int:
    """The most vertices a hull from CoACD or the merge may have: ``max_ch_vertex`` or PhysX's 255,
    whichever is smaller."""
    return int(min(params["max_ch_vertex"], PHYSX_HULL_VERTICES))


def merge_hulls(hulls: list[np.ndarray], max_parts: int, max_added: float,
                max_vertices: int = PHYSX_HULL_VERTICES, max_forced: float = np.inf) -> list[np.ndarray]:
    """Greedy merge of convex parts: the pair whose merged hull adds the least volume over the two
    parts' (``vol(hull(A+B)) - vol(A) - vol(B)``; overlapping parts add little or less than nothing)
    is merged, while more than ``max_parts`` parts remain (-1: no cap) and that volume is under
    ``max_forced``, or while the least added volume is under ``max_added`` (m^3). A pair whose
    merged hull would have more than ``max_vertices`` vertices is never merged (PhysX cooks at most
    255, CoACD cuts at ``max_ch_vertex``), so the merge may stop above ``max_parts``: with the
    cheap merges barred by the cap, the next ones would bridge concavities (the elbow joint: one
    merge added 54% of its volume before ``max_forced``). Only neighbours (bounding boxes within 1%
    of the largest part's size) are candidates, until none are left; then every pair. Deterministic: ties go to
    the lowest indices.

    This replaces CoACD's own merge pass, which evaluates its concavity metric for every pair of
    parts and took 75% of CoACD's time on the default top plate (measured: 75 of 100 s).
    """
    parts = [_hull(np.asarray(h, dtype=np.float64)) for h in hulls]
    n = len(parts)
    alive = list(range(n))
    cost = {}
    known = {}  # every pair's merge computed so far, None where its hull has too many vertices

    def pair_cost(i, j):
        if (i, j) not in known:
            pts, vol = _hull(np.concatenate([parts[i][0], parts[j][0]]))
            known[(i, j)] = None if len(pts) > max_vertices else (vol - parts[i][1] - parts[j][1], pts, vol)
        return known[(i, j)]

    def add(i, j):
        c = pair_cost(i, j)
        if c is not None:
            cost[(i, j)] = c

    boxes = [(p[0].min(axis=0), p[0].max(axis=0)) for p in parts]
    span = max((float(np.linalg.norm(hi - lo)) for lo, hi in boxes), default=0.0)
    gap = 0.01 * span

    def near(i, j):  # bounding boxes within 1% of the largest part's size: neighbours
        return bool(np.all(boxes[i][0] <= boxes[j][1] + gap) and np.all(boxes[j][0] <= boxes[i][1] + gap))

    for a in range(n):
        for b in range(a + 1, n):
            if near(a, b):
                add(a, b)
    while len(alive) > 1:
        if not cost:  # no neighbours left that may merge: every pair
            for ai, a in enumerate(alive):
                for b in alive[ai + 1:]:
                    add(a, b)
            if not cost:  # every merge left would break the vertex cap
                break
        (i, j), (c, pts, vol) = min(cost.items(), key=lambda kv: (kv[1][0], kv[0]))
        if not ((max_parts > 0 and len(alive) > max_parts and c < max_forced) or c < max_added):
            break
        parts.append((pts, vol))
        boxes.append((pts.min(axis=0), pts.max(axis=0)))
        k = len(parts) - 1
        alive = [x for x in alive if x not in (i, j)]
        cost = {key: v for key, v in cost.items() if i not in key and j not in key}
        for x in alive:
            if near(x, k):
                add(x, k)
        alive.append(k)
    return [parts[x][0] for x in sorted(alive)]


#: fast-simplification's default aggressiveness, for the decimated copies CoACD cuts (:func:`coacd_input`) and
#: the simulator collides (:func:`simulated_surface`)
DECIMATE_AGGRESSION = 7.0


def closed_decimation(mesh: trimesh.Trimesh, faces: int) -> trimesh.Trimesh | None:
    """A quadric-decimated copy of about ``faces`` faces that is a closed manifold, or None. Where
    the decimation pinches the surface (an edge of four faces: measured on GRASPA's tomato soup,
    potted meat and master chef cans at every target from 5,000 to 20,000 faces, each a handful of
    edges), pymeshfix cuts the faces around the pinch and closes the hole; the caller judges the
    copy against the mesh either way."""
    import pymeshfix

    from ..mesh.decimate import quadric_decimate
    from ..mesh.metrics import is_closed_manifold

    small = quadric_decimate(mesh, 1.0 - faces / len(mesh.faces), DECIMATE_AGGRESSION)
    if is_closed_manifold(small):
        return small
    fix = pymeshfix.MeshFix(np.asarray(small.vertices, dtype=np.float64), np.asarray(small.faces, dtype=np.int32))
    fix.repair()
    fixed = trimesh.Trimesh(np.asarray(fix.points, dtype=np.float64), np.asarray(fix.faces, dtype=np.int64), process=False)
    return fixed if is_closed_manifold(fixed) else None


def coacd_input(mesh: trimesh.Trimesh, params: dict) -> trimesh.Trimesh:
    """The mesh CoACD cuts: the mesh itself, or, above ``max_faces`` faces, a quadric-decimated
    closed copy of that many faces (:func:`closed_decimation`; CoACD's time grows faster than
    its faces: measured on GRASPA's pear scan, 20,000 faces 9.4 CPU-s, 10,000 2.4, 6,000 1.1, on one
    thread). The parts are judged against the mesh itself either way."""
    n = len(mesh.faces)
    if params["max_faces"] <= 0 or n <= params["max_faces"]:
        return mesh
    small = closed_decimation(mesh, params["max_faces"])
    return mesh if small is None else small


#: CoACD in a child process (its own OpenMP runtime on one thread, so that its CPU time is one
#: thread's and its result cannot depend on the machine's cores), on each body in turn, logging
#: each iteration's waiting pool: the parts it is about to evaluate (cut, or keep as convex enough)
_COACD_CHILD = """
import json, sys
import numpy as np, coacd
src, dst, kw = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
m = np.load(src)
coacd.set_log_level("info")
v, body = [], []
for i in range(int(m["bodies"])):
    for p in coacd.run_coacd(coacd.Mesh(m[f"vertices{i}"], m[f"faces{i}"]), **kw):
        v.append(np.asarray(p[0], dtype=np.float64))
        body.append(i)
    sys.stdout.flush()
np.savez(dst, vertices=np.concatenate(v) if v else np.zeros((0, 3)), ends=np.cumsum([len(p) for p in v], dtype=np.int64),
         body=np.asarray(body, dtype=np.int64))
"""
_POOL = re.compile(r"waiting pool: (\d+)")


class CoacdStalled(RuntimeError):
    """CoACD worked ``decompose.stall_cpu_s`` CPU seconds without printing a line."""


def _cpu_s(pid: int) -> float | None:
    """A live process's CPU seconds (user and system) from /proc; None where that is not there
    (not Linux, or the process has ended)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def run_coacd(bodies: list[trimesh.Trimesh], params: dict, seed: int, threshold: float,
              max_evaluations: int, stall_cpu_s: float = 8.0) -> tuple[list[np.ndarray] | None, int]:
    """CoACD's parts of each of ``bodies`` (vertex arrays, in the bodies' order) at
    ``threshold``, run in a child process on one thread (:data:`_COACD_CHILD`), and how many part
    evaluations it made in all; None for the parts where it would make more than
    ``max_evaluations``: it is stopped at the iteration that would pass them. CoACD's time follows
    its evaluations (each a tree search over cuts: 10 to 40 ms at the default search settings on
    this project's machine, more on a part of many faces; Thingi10K's 49889, 56 faces, needs 1,211
    of them), and the stop depends on their count alone, never on a clock, so the parts are the
    same bytes on any machine. A stall guard stops a CoACD that works ``stall_cpu_s`` CPU seconds
    (its own, read from /proc, so a loaded machine does not trip it) without printing a line, and
    raises :class:`CoacdStalled`: it prints a line as it finishes each part, and the longest gap
    measured is one evaluation of a whole 10,000-face mesh (GRASPA's pear: 2.2 s); on the tray of
    Thingi10K's fragmented/49884, which touches itself along its rim, one evaluation ran for
    minutes. Without /proc the guard is off."""
    kw = {"threshold": float(threshold), "max_convex_hull": params["max_convex_hull"] if params["merge"] == "coacd" else -1,
          "preprocess_mode": params["preprocess_mode"], "preprocess_resolution": params["preprocess_resolution"],
          "resolution": params["resolution"], "mcts_iterations": params["mcts_iterations"],
          "mcts_nodes": params["mcts_nodes"], "mcts_max_depth": params["mcts_max_depth"],
          "max_ch_vertex": hull_vertex_cap(params), "decimate": True, "merge": params["merge"] == "coacd",
          "seed": int(seed)}
    with tempfile.TemporaryDirectory(prefix="graspfactory-coacd-") as tmp:
        src, dst = Path(tmp) / "mesh.npz", Path(tmp) / "parts.npz"
        arrays = {"bodies": len(bodies)}
        for i, b in enumerate(bodies):
            arrays[f"vertices{i}"] = np.asarray(b.vertices, dtype=np.float64)
            arrays[f"faces{i}"] = np.asarray(b.faces, dtype=np.int64)
        np.savez(src, **arrays)
        env = dict(os.environ, OMP_NUM_THREADS="1")
        proc = subprocess.Popen([sys.executable, "-c", _COACD_CHILD, str(src), str(dst), json.dumps(kw)],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        lines: queue.Queue = queue.Queue()
        reader = threading.Thread(target=lambda: [lines.put(x) for x in proc.stdout] + [lines.put(None)], daemon=True)
        reader.start()
        evaluations, stopped, tail = 0, False, []
        since = _cpu_s(proc.pid)  # the child's CPU seconds at its last line
        while True:
            try:
                line = lines.get(timeout=0.25)
            except queue.Empty:
                used = _cpu_s(proc.pid)
                if used is not None and since is not None and used - since > stall_cpu_s:
                    proc.kill()  # it works on without a line: CoACD hangs inside one evaluation
                    proc.wait()
                    raise CoacdStalled(f"CoACD worked {stall_cpu_s:g} CPU-s without a line, after {evaluations} "
                                       "part evaluations")
                continue
            since = _cpu_s(proc.pid)
            if line is None:
                break
            tail = (tail + [line])[-20:]
            m = _POOL.search(line)
            if m and not stopped:
                if evaluations + int(m.group(1)) > max_evaluations:
                    stopped = True
                    proc.kill()
                else:
                    evaluations += int(m.group(1))
        rc = proc.wait()
        if stopped:
            return None, evaluations
        if rc != 0 or not dst.exists():
            raise RuntimeError(f"CoACD failed (exit {rc}): {''.join(tail)[-1500:]}")
        out = np.load(dst)
        v, ends = out["vertices"], out["ends"]
        return (np.split(v, ends[:-1]) if len(ends) else []), evaluations


def bodies_to_cut(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    """The closed bodies CoACD cuts one by one: each body of a mesh of several (CoACD on the whole
    cuts the overlaps of solids that the union makes anyway: the ABC part's three overlapping solids
    took 11.5 CPU-s whole, 291 evaluations, and 1.9 body by body, 61, their parts' 99th percentile
    distance 9.8 and 1.9 mm), or the mesh itself where it has one body or a cavity (a body wound
    inward inside another, which is no solid on its own)."""
    if mesh.body_count < 2:
        return [mesh]
    bodies = mesh.split(only_watertight=False)
    if any(float(b.volume) <= 0 for b in bodies):
        return [mesh]
    return list(bodies)


def coacd_parts(mesh: trimesh.Trimesh, params: dict, seed: int, runs: list | None = None) -> list[np.ndarray]:
    """CoACD's parts of ``mesh`` (:func:`coacd_input`), body by body (:func:`bodies_to_cut`; CoACD
    keeps a body that is convex enough whole, in one evaluation), within an effort bound: at the
    config's threshold with at most ``max_evaluations`` part evaluations in all; where that would
    take more, at twice the threshold (fewer cuts) with at most a quarter as many; where that too
    would, or where CoACD stalls (:class:`CoacdStalled`), each body's convex hull, which the bound
    then judges like any parts. Each run (threshold, evaluations, whether it was stopped, why it
    stalled) is appended to ``runs``."""
    cut = bodies_to_cut(coacd_input(mesh, params))
    cap = int(params["max_evaluations"])
    for threshold, limit in ((params["threshold"], cap), (2.0 * params["threshold"], max(cap // 4, 1))):
        run = {"threshold": float(threshold), "bodies": len(cut), "max_evaluations": limit}
        try:
            parts, n = run_coacd(cut, params, seed, threshold, limit, params["stall_cpu_s"])
        except CoacdStalled as e:
            if runs is not None:
                runs.append(dict(run, stopped=True, stalled=str(e)))
            break
        if runs is not None:
            runs.append(dict(run, evaluations=n, stopped=parts is None))
        if parts is not None:
            return parts
    return [capped_hull(np.asarray(b.convex_hull.vertices, dtype=np.float64), hull_vertex_cap(params)) for b in cut]


def capped_hull(points: np.ndarray, cap: int) -> np.ndarray:
    """The vertices of a hull of at most ``cap`` of ``points``' hull vertices: the farthest-point
    sample of them (the first the farthest from their centroid, each next the farthest from those
    taken), a hull inside the whole one, which the bound then judges like any parts."""
    v = _hull(points)[0]
    if len(v) <= cap:
        return v
    take = [int(np.argmax(np.linalg.norm(v - v.mean(axis=0), axis=1)))]
    d = np.linalg.norm(v - v[take[0]], axis=1)
    while len(take) < cap:
        take.append(int(np.argmax(d)))
        d = np.minimum(d, np.linalg.norm(v - v[take[-1]], axis=1))
    return _hull(v[sorted(take)])[0]


def decompose(mesh: trimesh.Trimesh, params: dict, seed: int, runs: list | None = None) -> list[np.ndarray]:
    """Convex parts (vertex arrays, object frame) of a watertight mesh; CoACD's runs (see
    :func:`coacd_parts`) appended to ``runs`` where given."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 1]))
    if params["convex_first"]:
        hull = convex_enough(mesh, params, rng)
        if hull is not None:
            return [hull]
    cap = hull_vertex_cap(params)
    hulls = [h for h in coacd_parts(mesh, params, seed, runs) if solid(h)]
    if params["merge"] == "volume":
        hulls = merge_hulls(hulls, params["max_convex_hull"], params["merge_added_volume_rel"] * float(mesh.volume), cap,
                            params["merge_forced_max_added_rel"] * float(mesh.volume))
    over = [len(h) for h in hulls if len(h) > cap]
    if over:  # CoACD decimates each hull to max_ch_vertex itself; its own merge pass is not known to
        raise RuntimeError(f"decompose: hulls of {over} vertices, over the cap of {cap}")
    return hulls


#: what an object whose parts stay out of the surface bound gets (``decompose.out_of_bound``):
#: ``surface``: the engines that collide a moving body's exact surface simulate the repaired mesh
#: itself (SAPIEN: PhysX's SDF of the triangle mesh), the others the parts, flagged; ``parts``:
#: every engine simulates the parts, and the object's labels are flagged; ``reject``: the object
#: is rejected with its figures
OUT_OF_BOUND = ("surface", "parts", "reject")


def hull_arrays(hulls: list[np.ndarray], mesh: trimesh.Trimesh, params: dict | None = None,
                seed: int = 0, object_id: str = "?", runs: list | None = None) -> tuple[dict[str, Array], dict]:
    """Hulls as flat vertices with exclusive cumulative ends, plus the mesh's mass properties (its
    volume, centre of mass and inertia per kg, which the engines give the body whatever the parts'
    overlap: ``hull_volume_ratio`` is the parts' volume sum over the mesh's) and,
    with ``params``, the union's surface distance to the mesh (``surface``), its bound, whether it
    is within it, and the representation the simulators get (``representation``: ``parts``, or
    ``surface``, with ``surface_for`` saying why: ``bound``, an object out of bound under
    ``out_of_bound: surface``, or ``cost``, an object within it but of more than
    ``surface_above_parts`` parts, whatever ``out_of_bound``, whose simulated surface is the mesh
    within ``surface_max_faces`` faces or its first decimation, else ``surface_not_cheaper``;
    out of bound under ``reject``, a :class:`~graspfactory.errors.Rejection`); with ``runs``, CoACD's runs
    (``coacd_runs``: :func:`coacd_parts`; empty where the convex hull was enough)."""
    ends = np.cumsum([len(h) for h in hulls]).astype(np.int64)
    verts = np.concatenate(hulls) if hulls else np.zeros((0, 3))
    hull_volume = float(sum(trimesh.convex.convex_hull(h).volume for h in hulls))
    record = {"parts": len(hulls), "mesh_volume_m3": float(mesh.volume),
              "hull_volume_ratio": hull_volume / float(mesh.volume),
              "center_mass": np.asarray(mesh.center_mass).tolist(),
              "inertia_per_kg_m2": inertia_per_kg(mesh).tolist()}
    if runs is not None:
        record["coacd_runs"] = list(runs)
    if params is not None and hulls:
        rng = np.random.default_rng(np.random.SeedSequence([int(seed), 2]))
        surface = union_distance(mesh, hulls, params["distance_samples"], rng)
        record["surface"] = surface
        record["surface_bound_mm"] = surface_bound(params)
        record["surface_within_bound"] = within_bound(surface, params)
        record["representation"] = "parts"
        base = None  # what the SDF gets: the mesh, or a copy it can take (sdf_copy)
        within = record["surface_within_bound"]
        if not within and params["out_of_bound"] == "reject":
            raise Rejection(object_id, "decompose",
                            f"the convex parts' union lies {surface['p99_mm']:.2f} mm (99th percentile) and "
                            f"{surface['hausdorff_mm']:.2f} mm (largest) from the surface, over the bound of "
                            f"{params['max_p99_mm']} and {params['max_surface_mm']} mm "
                            "(decompose.out_of_bound: reject)", record)
        cost_cap = int(params["surface_above_parts"])
        if within and cost_cap > 0 and len(hulls) > cost_cap:
            record["surface_for"] = "cost"  # within the bound, but more parts than the surface costs
        elif not within and params["out_of_bound"] == "surface":
            record["surface_for"] = "bound"
        if record.get("surface_for"):
            why = sdf_unsuitable(mesh)
            if why:
                base, fixed = sdf_copy(mesh, params, rng)
                if base is None:
                    record["surface_unsuitable"] = f"{why} ({fixed['why']}): simulated on the parts{_flag(within)}"
                    record.pop("surface_for")
                else:
                    record["representation"], record["sdf_copy"] = "surface", dict(fixed, because=why)
            else:
                record["representation"] = "surface"
    arrays = {"hull_vertices": Array(verts, ("vertex", "xyz"), "m"),
              "hull_ends": Array(ends, ("hull",), None, {"description": "exclusive cumulative ends into hull_vertices"})}
    if record.get("representation") == "surface":
        surface, record["simulated_surface"] = simulated_surface(mesh, params, rng, base)
        cap, simulated = int(params["surface_max_faces"]), record["simulated_surface"]
        if record["surface_for"] == "cost" and 0 < cap < simulated["faces"] and (
                not simulated["decimated"] or simulated["tried"]):
            # chosen for its cost, a surface the cap's decimation could not give costs more than the parts
            record["representation"] = "parts"
            record.pop("sdf_copy", None)
            record.pop("surface_for")
            record["surface_not_cheaper"] = (f"its simulated surface has {record['simulated_surface']['faces']} "
                                             f"faces, over surface_max_faces ({cap}): simulated on the parts")
            surface = None
        elif record["simulated_surface"].get("too_dense"):
            record["representation"] = "parts"
            record.pop("surface_for")
            copied = record.pop("sdf_copy", None)
            record["surface_unsuitable"] = ((f"{copied['because']}; its copy " if copied else "its surface ")
                                            + f"has {record['simulated_surface']['faces']} faces, over 4 x "
                                            "surface_max_faces, and no decimated copy lies within the bound: "
                                            f"simulated on the parts{_flag(record['surface_within_bound'])}")
        elif surface is not None:
            arrays["surface_vertices"] = Array(np.asarray(surface.vertices, dtype=np.float64), ("surface_vertex", "xyz"), "m",
                                               {"description": "the simulated surface (simulated_surface in the record)"})
            arrays["surface_faces"] = Array(np.asarray(surface.faces, dtype=np.int64), ("surface_face", "corner"), None)
    return arrays, record


def _flag(within: bool) -> str:
    """How a record's reason ends where an object is simulated on its parts: flagged where they
    are out of the bound."""
    return "" if within else ", flagged"


def self_touching(mesh: trimesh.Trimesh) -> int:
    """How many vertices share their float32 position with another vertex: where a closed mesh
    touches itself (two sheets meeting at a point or an edge, kept apart by separate vertices).
    PhysX welds them on loading, and its SDF of the welded, non-manifold mesh is not defined there
    ("Mesh is not suitable for SDF", measured on Thingi10K's 49883)."""
    return int(len(_touching_vertices(mesh)[0]))


def sdf_unsuitable(mesh: trimesh.Trimesh) -> str:
    """Why PhysX's SDF of this closed mesh would not be defined everywhere, or "" where it is: the
    mesh touches itself (:func:`self_touching`), or has faces of no area, which PhysX's loading
    drops, leaving holes ("Input mesh is not watertight"; stepping such an SDF took minutes on
    Thingi10K's 96590 and 49220)."""
    touching = self_touching(mesh)
    if touching:
        return (f"the mesh touches itself at {touching} vertices, which PhysX welds into a non-manifold mesh "
                "whose signed distance is not defined there")
    flat = int((np.asarray(mesh.area_faces) <= 1e-12 * max(float(mesh.area), 1e-30)).sum())
    if flat:
        return f"the mesh has {flat} faces of no area, which PhysX drops, leaving holes in its signed distance field"
    overlap = overlapping_bodies(mesh)
    if overlap:
        return (f"{overlap} pairs of the mesh's closed bodies overlap, where a signed distance by inside and "
                "outside is not defined")
    return ""


def sdf_copy(mesh: trimesh.Trimesh, params: dict, rng: np.random.Generator) -> tuple[trimesh.Trimesh | None, dict]:
    """A copy of a closed mesh that PhysX's SDF can take where the mesh cannot (:func:`sdf_unsuitable`):

    - its bodies made one solid (:func:`~graspfactory.mesh.bodies.one_solid`: the union of its
      outward bodies less its cavities), which leaves out the faces of a body inside another and,
      by manifold3d's own processing, faces of no area;
    - where it then touches itself, each such vertex moved :data:`DETOUCH_M` along the line from
      the centroid of the other sheets' neighbours to its own: the sheets part, whether they meet
      as two solids or as two cavities, at a convex or a reflex vertex.

    The copy is kept only where the SDF can take it and it lies within the surface bound of the
    mesh (:func:`within_bound`; the mesh's samples inside the copy are left out, :func:`_both_ways`).
    Returns (the copy or None; the record: what was done, its distance to the mesh or why not)."""
    copy, done = one_solid(mesh)
    if copy is None:
        return None, done
    done["moved_vertices"] = 0
    touching, group = _touching_vertices(copy)
    if len(touching):
        v = np.array(copy.vertices)
        neighbours = copy.vertex_neighbors
        ring = np.array([v[neighbours[i]].mean(axis=0) for i in touching])  # where each vertex's own sheet lies
        # away from the other sheets' rings (the mean of the others at its point), towards its own:
        # apart at a convex or a reflex vertex, whether two solids or two cavities meet there
        g = np.unique(group[touching], return_inverse=True)[1].reshape(-1)
        total, count = np.zeros((g.max() + 1, 3)), np.bincount(g)
        np.add.at(total, g, ring)
        away = ring - (total[g] - ring) / (count[g] - 1)[:, None]
        norm = np.linalg.norm(away, axis=1, keepdims=True)
        v[touching] += away / np.where(norm > 0, norm, 1.0) * np.minimum(DETOUCH_M, 0.1 * norm)
        copy = trimesh.Trimesh(v, copy.faces, process=False)
        done["moved_vertices"] = len(touching)
    why = sdf_unsuitable(copy)
    if why:
        return None, dict(done, why=f"its copy is not suitable either: {why}")
    figures = _figures(*_both_ways(mesh, copy, params["distance_samples"], rng, mesh_inside=False), mesh)
    done.update({k: figures[k] for k in ("p99_mm", "hausdorff_mm")}, faces=int(len(copy.faces)))
    if not within_bound(figures, params):
        return None, dict(done, why="its copy lies out of the surface bound")
    return copy, done


def _touching_vertices(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """The vertices that share their float32 position with another (:func:`self_touching`), and
    every vertex's position id (equal for vertices at one float32 position)."""
    v = np.asarray(mesh.vertices, dtype=np.float32)
    _, inverse, counts = np.unique(v, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    return np.flatnonzero(counts[inverse] > 1), inverse


def simulated_surface(mesh: trimesh.Trimesh, params: dict, rng: np.random.Generator,
                      base: trimesh.Trimesh | None = None) -> tuple[trimesh.Trimesh | None, dict]:
    """The triangle mesh an engine simulates as the exact surface: the mesh itself (or ``base``, a
    copy the SDF takes in its place: :func:`sdf_copy`), or, where that has more than
    ``surface_max_faces`` faces, a closed quadric-decimated copy (:func:`closed_decimation`) of that
    many, or of twice or four times as many where the smaller is not within the surface bound of
    the mesh (:func:`within_bound`, the same samples both ways; a decimated ``base`` is judged
    against the mesh without its faces inside ``base``, and against ``base`` both ways). Where the
    surface has more than four times ``surface_max_faces`` and no copy is within the bound, the
    record says ``too_dense`` (its whole surface would cost a contact point per vertex near a pad).
    PhysX makes a contact point per mesh vertex near a pad, and its step's time
    follows them (measured on GRASPA's scissors scan, 65,536 faces: 279 contact points per check and
    0.86 CPU-s per trial; 15 and 0.17 on its convex parts). Returns (the copy, or None for the mesh
    itself; the record: faces, the copy's distance to the mesh, and the copies tried before it)."""
    start = mesh if base is None else base
    n = len(start.faces)
    cap = int(params["surface_max_faces"])
    undecimated = {"faces": n, "decimated": False, **({} if base is None else {"copy": "sdf_copy"})}
    if cap <= 0 or n <= cap:
        return base, undecimated
    tried = []
    for faces in (cap, 2 * cap, 4 * cap):  # the smallest copy within the bound (a fine feature may need more faces)
        if faces >= n:
            break
        small = closed_decimation(start, faces)
        if small is None or sdf_unsuitable(small):
            tried.append({"faces": faces, "why": "not a closed manifold the SDF can take"})
            continue
        figures = _figures(*_both_ways(mesh, small, params["distance_samples"], rng, mesh_inside=base is None), mesh)
        if base is not None:  # and against the copy both ways: a decimation that bridges a groove of it is out
            to_base = _figures(*_both_ways(base, small, params["distance_samples"], rng), base)
            figures = {k: max(figures[k], to_base[k]) for k in ("p99_mm", "hausdorff_mm")}
        dist = {k: figures[k] for k in ("p99_mm", "hausdorff_mm")}
        if within_bound(figures, params):
            return small, {"faces": int(len(small.faces)), "decimated": True, **dist, "tried": tried}
        tried.append({"faces": faces, "why": "out of the bound", **dist})
    out = dict(undecimated, why="no decimated copy was a closed manifold within the bound", tried=tried)
    if n > 4 * cap:  # its whole surface would cost a contact point per vertex near a pad
        out["too_dense"] = True
    return base, out


def read_surface(arrays: dict) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices, faces) of the simulated surface where the decompose store (or
    :func:`hull_arrays`' arrays) holds a copy of its own."""
    if "surface_vertices" not in arrays:
        return None
    data = [getattr(arrays[k], "data", arrays[k]) for k in ("surface_vertices", "surface_faces")]
    return data[0], data[1]


def read_hulls(arrays: dict[str, np.ndarray]) -> list[np.ndarray]:
    v, ends = arrays["hull_vertices"], arrays["hull_ends"]
    assert len(ends) == 0 or v.shape[0] == ends[-1], "hull_vertices and hull_ends disagree"
    return np.split(v, ends[:-1]) if len(ends) else []
