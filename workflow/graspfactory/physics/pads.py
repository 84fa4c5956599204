"""A pad's contact patch on the part and the twist it resists, engine-neutral: the pad's elastomer
as an elastic (Winkler) foundation over its face.

A real pad is an elastomer layer on a rigid finger. Pressed on a part, each point of its face
sinks as far as the part's surface lies beyond it, and presses back in proportion: p = k u, with
k = E / h (a layer of modulus E and thickness h on a rigid backing, free to bulge: Winkler's
foundation; K. L. Johnson, Contact Mechanics, 1985, sec. 5.9). The patch is where the part
reaches the pad's face within the layer's compression; its pressure follows the part's shape: a
flat face presses the whole overlap evenly, an edge a strip, a corner a small spot, a cylinder a
strip that widens with the force. Its resistance to twist is mu times the pressure's moment about
its centre, mu N r_t with r_t the patch's **lever** (:func:`patch`); its resistance to sliding is
mu N whatever the patch.

The engines' rigid contacts cannot make this lever: PhysX resists twist at the two friction
anchors farthest apart, MuJoCo at its contact points, both at a flat pad's corners
(``bench/studies/bench_anchors.py``). So an engine that takes the lever from here makes each
pad's friction one soft-finger contact at the patch's centre: linear friction mu N, twist friction
mu N r_t (``bench_anchors.py``, pads ``soft``).

The part's surface is sampled by rays from a grid of points on the pad's face along its outward
normal (:func:`gaps`) against the convex parts the engines simulate (``protocol.ObjectModel``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def gent_modulus(shore_a: float) -> float:
    """Pa: Young's modulus of a rubber of Shore A hardness ``shore_a``, by Gent's relation
    (A. N. Gent, Trans. Inst. Rubber Ind. 34, 1958): E = 0.0981 (56 + 7.66 S) /
    (0.137505 (254 - 2.54 S)) MPa."""
    s = float(shore_a)
    return 1e6 * 0.0981 * (56.0 + 7.66 * s) / (0.137505 * (254.0 - 2.54 * s))


#: the pads' hardness, Shore A: an estimate. No datasheet, manual or paper gives the Franka
#: fingertip's or the 2F-85 pad's elastomer (the 2F-85's is overmoulded, Menagerie's models call it
#: silicone); a gripper pad's elastomer lies between Shore A 40 and 80, 1.7 to 9.4 MPa by Gent
SHORE_A, SHORE_A_RANGE = 60.0, (40.0, 80.0)
#: Pa: E at :data:`SHORE_A` (3.62 MPa)
MODULUS = gent_modulus(SHORE_A)
#: m: the elastomer's thickness: an estimate, 1 to 3 mm (neither pad's is published; the pad box
#: of gripper.yaml, ``pad.thickness``, is the whole fingertip, not its elastomer)
LAYER, LAYER_RANGE = 0.002, (0.001, 0.003)
#: samples across the pad's width and along its length (:func:`face_grid`): numerical. At 32 x 32 a
#: uniformly pressed rectangle's lever is within 0.1 % of the analytic one (tests/test_pads.py);
#: an edge's strip is a few samples wide at 10 N
GRID = (32, 32)


@dataclass(frozen=True)
class Patch:
    """A pad's patch: ``center`` (y, z) on the pad's face (m, the pad link's frame), ``lever`` (m:
    its twist resistance over mu N), ``area`` (m^2), ``depth`` (m: the deepest compression),
    ``force`` (N: what it carries)."""

    center: np.ndarray
    lever: float
    area: float
    depth: float
    force: float


def face_grid(width: float, length: float, grid: tuple[int, int] = GRID) -> tuple[np.ndarray, float]:
    """Cell centres (n, 2: y across the width, z along the length, m) of a pad face centred at the
    origin, and each cell's area."""
    ny, nz = grid
    y = (np.arange(ny) + 0.5) / ny * width - width / 2
    z = (np.arange(nz) + 0.5) / nz * length - length / 2
    yy, zz = np.meshgrid(y, z, indexing="ij")
    return np.stack([yy.ravel(), zz.ravel()], axis=1), width * length / (ny * nz)


def hull_equations(vertices: np.ndarray) -> np.ndarray:
    """A convex part's half-spaces (m, 4): rows (n, b) with n . x + b <= 0 inside."""
    from scipy.spatial import ConvexHull

    eq = np.asarray(ConvexHull(np.asarray(vertices, dtype=np.float64)).equations)
    # a flat facet comes as several triangles, each with the facet's plane: one row per plane
    # (the same half-spaces, so the same gaps, for fewer rows)
    _, first = np.unique(np.round(eq, 12), axis=0, return_index=True)
    return eq[np.sort(first)]


def gaps(hulls: list[np.ndarray], origins: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """How far (m) each ray from ``origins`` (n, 3) along the unit ``direction`` goes before it
    enters any of the convex ``hulls`` (their :func:`hull_equations`); negative where its origin
    is inside one (by how far back it entered), inf where it meets none."""
    best = np.full(len(origins), np.inf)
    for _, planes in stack(hulls):
        best = np.minimum(best, _stacked_gaps(planes, origins, direction))
    return best


#: :func:`stack` pads a hull's planes to at most this many times its own count (numerical: the
#: padded rows cost as much as real ones, a group costs a few numpy calls)
PAD_WASTE = 1.5


def stack(hulls: list[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
    """The ``hulls``' half-spaces in groups of hulls with about as many planes: each group's
    hulls (their indices) and their planes in one array (hulls, most planes, 4), a hull with
    fewer planes filled with rows that bound nothing (0 . x - 1 <= 0: every ray lies inside,
    neither entering nor leaving; a zero normal marks them)."""
    counts = np.array([len(eq) for eq in hulls])
    groups, start = [], None
    for i in np.argsort(counts, kind="stable"):
        if start is None or counts[i] > PAD_WASTE * start:
            groups.append([])
            start = counts[i]
        groups[-1].append(i)
    out = []
    for idx in groups:
        planes = np.zeros((len(idx), counts[idx[-1]], 4))
        planes[:, :, 3] = -1.0
        for row, i in enumerate(idx):
            planes[row, :counts[i]] = hulls[i]
        out.append((np.array(idx), planes))
    return out


def _stacked_gaps(eq: np.ndarray, origins: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """:func:`gaps` on one group of :func:`stack` (its planes, hulls by rows), every hull at
    once: a ray enters a convex hull at its last entering plane, leaves it at its first leaving
    one."""
    o = np.asarray(origins, dtype=np.float64)
    u = np.asarray(direction, dtype=np.float64)
    n, b = eq[..., :3], eq[..., 3:]
    nu = n @ u  # (hulls, planes)
    s = n @ o.T + b  # (hulls, planes, rays): > 0 outside the plane
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -s / nu[..., None]
    t_in = np.where((nu < 0)[..., None], t, -np.inf).max(axis=1)  # (hulls, rays)
    t_out = np.where((nu > 0)[..., None], t, np.inf).min(axis=1)
    hit = (t_in <= t_out) & (t_out >= 0)
    parallel = (np.abs(nu) <= 1e-15) & n.any(axis=-1)
    if parallel.any():  # a ray parallel to a plane it lies outside never enters
        hit &= ~(parallel[..., None] & (s > 0)).any(axis=1)
    return np.where(hit, t_in, np.inf).min(axis=0)


def _nearest_first(yz: np.ndarray, g: np.ndarray) -> tuple:
    """The cells that see the part (``g`` finite), nearest first: their centres, their gaps
    beyond the nearest (m), those gaps' running sum and each one's next (inf after the last)."""
    g = np.asarray(g, dtype=np.float64)
    seen = np.flatnonzero(np.isfinite(g))
    order = seen[np.argsort(g[seen], kind="stable")]
    rel = g[order] - (g[order[0]] if len(order) else 0.0)
    return yz[order], rel, np.cumsum(rel), np.append(rel[1:], np.inf)


def _least_lever(cell_area: float) -> float:
    """m: a square cell of side s pressed evenly: its mean distance from its centre, 0.3826 s (a
    patch smaller than a cell is resolved no finer)."""
    return 0.3826 * float(np.sqrt(cell_area))


def _solve(nearest: tuple, cell_area: float, force: float, modulus: float, layer: float) -> Patch:
    """The Winkler foundation (stiffness E / h per area) pressed by ``force`` onto the part the
    cells see (:func:`_nearest_first`): each cell in contact sinks by d less its gap, with
    (E / h) * cell area * the sum of the sinkings = force; with the j nearest cells in contact,
    d = (force h / (E a) + the sum of their gaps) / j, the first j whose d lies below the next gap."""
    yz, rel, csum, nxt = nearest
    if force <= 0 or not len(rel):
        return Patch(np.zeros(2), 0.0, 0.0, 0.0, 0.0)
    need = force * layer / (modulus * cell_area)  # the sum of the sinkings, m
    d = (need + csum) / np.arange(1, len(rel) + 1)
    k = int(np.argmax(d <= nxt))
    depth = float(d[k])
    w = depth - rel[:k + 1]  # the compressions of the cells in contact (nearest first)
    total = float(w.sum())
    c = (w @ yz[:k + 1]) / total
    r = np.sqrt(((yz[:k + 1] - c) ** 2).sum(axis=1))
    lever = max(float(w @ r) / total, _least_lever(cell_area))
    return Patch(c, lever, float(cell_area * np.count_nonzero(w > 0)), depth, float(force))


def patch(yz: np.ndarray, g: np.ndarray, cell_area: float, force: float,
          modulus: float = MODULUS, layer: float = LAYER) -> Patch:
    """The patch of a pad whose face cells (``yz``, :func:`face_grid`) see the part ``g`` beyond
    them (m, inf: nowhere), pressed with ``force``: its centre (the pressure's), its lever about
    that centre (at least a single cell's), area and depth (the deepest compression)."""
    return _solve(_nearest_first(yz, g), cell_area, force, modulus, layer)


def pad_patch(hulls: list[np.ndarray], width: float, length: float, force: float,
              modulus: float = MODULUS, layer: float = LAYER, grid: tuple[int, int] = GRID) -> Patch:
    """The patch of a pad on a part whose convex ``hulls`` are given in the pad's frame (its
    inner face at x = 0 centred at the origin, its normal into the pad along +x, the part at
    x < 0; y across the pad's width, z along its length), pressed with ``force`` N."""
    yz, a = face_grid(width, length, grid)
    origins = np.column_stack([np.zeros(len(yz)), yz])
    return patch(yz, gaps(hulls, origins, np.array([-1.0, 0.0, 0.0])), a, force, modulus, layer)


def uniform_rectangle_lever(half_a: float, half_b: float) -> float:
    """m: the twist lever of a rectangle of half sides A and B pressed evenly, about its centre:
    [2ABd + A^3 ln((B + d)/A) + B^3 ln((A + d)/B)] / (6AB), d = sqrt(A^2 + B^2)."""
    A, B = float(half_a), float(half_b)
    d = np.hypot(A, B)
    return float((2 * A * B * d + A**3 * np.log((B + d) / A) + B**3 * np.log((A + d) / B)) / (6 * A * B))


#: m: the rays start this far behind the pad's face (inside the pad), so that a part pressed into
#: the face is met where it enters, not where it leaves (an engine's contact sinks by a fraction of
#: a millimetre; a part deeper than this is met only behind it)
BEHIND = 0.005
#: m: a pad that moved across its face by less than this since its gaps were found keeps them
#: (numerical: a tenth of the pad's smallest cell; across a flat face the gaps do not change)
REUSE_SHIFT = 5e-5
#: m: ... and that turned by so little that its face's farthest cell moved less than this along
#: the normal. Numerical: a face's compression is 17 um at 10 N on the Panda's pad (E = 3.62 MPa,
#: a 2 mm layer; 60 um at 35 N), so a tilt of this much changes its pressure by 3 % at most; a
#: turn's tolerance in degrees would not say so (0.2 degrees tilts a pad's corner by 50 um, the
#: whole compression)
REUSE_GAP = 5e-7
#: a pad that has not moved keeps its patch while its force stays within this share of the force
#: the patch was found for (numerical: a face's lever does not depend on the force, a cylinder's
#: strip widens as its cube root, 0.7 % here)
REUSE_FORCE = 0.02


class SoftPad:
    """One pad's patch on a part as the part moves: the part's convex ``hulls`` (vertices, its own
    frame) or its ``mesh`` (vertices, faces: a part simulated on its exact surface); the pad's
    face in its link's frame at the origin, x (``sign`` x, the closing axis outward for ``sign``
    +1) into the pad, y across its width, z along its length (``gripper.pad_link_boxes``)."""

    def __init__(self, width: float, length: float, sign: float, hulls: list | None = None, mesh=None,
                 modulus: float = MODULUS, layer: float = LAYER, grid: tuple[int, int] = GRID):
        self.width, self.length, self.sign = float(width), float(length), float(sign)
        self.modulus, self.layer = float(modulus), float(layer)
        self.yz, self.cell = face_grid(width, length, grid)
        # the face's cells in the link's frame: behind the face, the rays outward (towards the part)
        self.origins = np.column_stack([np.full(len(self.yz), self.sign * BEHIND), self.yz])
        self.direction = np.array([-self.sign, 0.0, 0.0])
        self.reach = 0.5 * float(np.hypot(width, length))  # how far from the face's axis a cell's ray lies
        if mesh is not None:
            import trimesh

            self.mesh = trimesh.Trimesh(*mesh, process=False)
            # what trimesh's intersects_location reads on every call, read once: each face's
            # plane (a corner and the normal), and its embree scene where it has one
            self._planes = (self.mesh.triangles[:, 0, :].copy(), self.mesh.face_normals.copy())
            self._scene = getattr(self.mesh.ray, "_scene", None)
        else:
            self.mesh = None
            vs = [np.asarray(v, dtype=np.float64) for v in hulls]
            self.groups = stack([hull_equations(v) for v in vs])
            # each hull's bounding sphere: centre (h, 3), radius (h,)
            self.centres = np.array([v.mean(axis=0) for v in vs])
            self.radii = np.array([float(np.linalg.norm(v - c, axis=1).max()) for v, c in zip(vs, self.centres)])
        self._pose, self._g, self._sorted, self._last = None, None, None, None

    def gaps(self, object_from_pad: np.ndarray) -> np.ndarray:
        """m: how far each cell of the face sees the part beyond it (inf: nowhere)."""
        T = np.asarray(object_from_pad, dtype=np.float64)
        if self._pose is not None:
            # the pad's move since its gaps were found, in its own frame: along its normal (x) a
            # cell's ray stays on its line, so its gap changes by the move and the patch (which
            # reads the gaps beyond the nearest) not at all; across the face or turned, it keeps
            # them within REUSE_SHIFT and REUSE_GAP (a turn of a radians moves the rotation's
            # entries by at most a, and a point at r from the face's centre by at most a r)
            R0 = self._pose[:3, :3]
            turn = np.abs(R0.T @ T[:3, :3] - np.eye(3)).max()
            move = R0.T @ (T[:3, 3] - self._pose[:3, 3])
            if turn * self.reach < REUSE_GAP and abs(move[1]) < REUSE_SHIFT and abs(move[2]) < REUSE_SHIFT:
                return self._g + self.sign * move[0]
        o = self.origins @ T[:3, :3].T + T[:3, 3]
        u = T[:3, :3] @ self.direction
        if self.mesh is not None:
            g = self._mesh_gaps(o, u)
        else:
            # the parts whose bounding spheres reach the rays' prism (its axis through the face's
            # centre along the rays, at any distance: so that a move along the normal keeps them)
            d = self.centres - T[:3, 3]
            near = np.linalg.norm(d - np.outer(d @ u, u), axis=1) <= self.radii + self.reach
            g = np.full(len(o), np.inf)
            for idx, planes in self.groups:
                if near[idx].any():
                    g = np.minimum(g, _stacked_gaps(planes[near[idx]], o, u))
        self._pose, self._g, self._last = T.copy(), g - BEHIND, None
        self._sorted = _nearest_first(self.yz, self._g)  # for the depth's search (:meth:`patch`)
        return self._g

    def _mesh_gaps(self, o: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The rays' first hits on the exact surface, as trimesh's ``intersects_location`` (first
        hits only) finds them, to the bit: embree gives each ray's face, the face's plane its
        point. Without embree, trimesh's own call."""
        import trimesh

        g = np.full(len(o), np.inf)
        if self._scene is None:
            loc, ray, _ = self.mesh.ray.intersects_location(o, np.tile(u, (len(o), 1)), multiple_hits=False)
        else:
            d = np.tile(trimesh.util.unitize(u[None]), (len(o), 1))  # trimesh unitizes each row
            face = self._scene.run(o, d)
            ray = np.flatnonzero(face != -1)
            face = face[ray]
            loc, valid = trimesh.intersections.planes_lines(self._planes[0][face], self._planes[1][face], o[ray], d[ray])
            ray = ray[valid]
        if len(ray):
            g[ray] = (loc - o[ray]) @ u
        return g

    def patch(self, object_from_pad: np.ndarray, force: float) -> Patch:
        """:func:`patch` on :meth:`gaps` with the pad at ``object_from_pad``, pressed by ``force``
        N (its ``center`` (y, z) in the link's frame): the cells sorted once per pose, the patch
        kept while the pad has not moved and the force is within :data:`REUSE_FORCE`."""
        self.gaps(object_from_pad)  # found again, it forgets the last patch
        if force <= 0:
            return Patch(np.zeros(2), 0.0, 0.0, 0.0, 0.0)
        last = self._last
        if last is not None and abs(force - last.force) <= REUSE_FORCE * last.force:
            return last
        self._last = _solve(self._sorted, self.cell, force, self.modulus, self.layer)
        return self._last


def hand_pads(gripper, obj=None, surface: bool = False, hulls: list | None = None) -> list[SoftPad]:
    """The hand's two pads (left, right, as the hand description orders them: ``sign`` -1, +1) on
    the object ``obj`` (``protocol.ObjectModel``): its exact surface where ``surface`` (an engine
    simulating it there), else its convex parts; or on ``hulls`` (vertices), for a bench's part."""
    pad = gripper.spec["pad"]
    geometry = {"mesh": obj.simulated_mesh()} if surface else {"hulls": obj.hulls if hulls is None else hulls}
    return [SoftPad(pad["width"], pad["length"], sign, **geometry) for sign in (-1.0, 1.0)]


@dataclass(frozen=True)
class Friction:
    """A soft pad's friction as an engine applies it: at ``center`` (y, z on the pad's face, m,
    the pad link's frame), at most ``slide`` N along the face and ``twist`` N m about its normal;
    ``lever`` (m) the patch's."""

    center: tuple
    slide: float
    twist: float
    lever: float


#: a pad that carries no force: no friction, at its face's centre
NO_FRICTION = Friction((0.0, 0.0), 0.0, 0.0, 0.0)


def friction(pad: SoftPad, object_from_pad: np.ndarray, force: float, mu: float) -> Friction:
    """The friction of ``pad`` at ``object_from_pad`` (the pad link's frame in the part's), its box
    pressed by ``force`` N (the normal force the engine's contact carried on the last step), with
    Coulomb coefficient ``mu``: one soft-finger contact at the patch's centre, mu N along the face
    and mu N r_t about the normal (:meth:`SoftPad.patch`). Both engines apply it (a PhysX D6 drive,
    MuJoCo velocity actuators), each limiting the two directions along the face on their own."""
    if force <= 0:
        return NO_FRICTION
    pt = pad.patch(object_from_pad, force)
    slide = float(mu) * float(force)
    return Friction((float(pt.center[0]), float(pt.center[1])), slide, slide * pt.lever, pt.lever)
