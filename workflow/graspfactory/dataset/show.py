"""show: pictures of one object's evaluated grasps for one gripper.

Each grasp is drawn as its gripper's outline, placed exactly where the eval store's pose puts the
gripper (``object_from_gripper``, the gripper frame of :mod:`graspfactory.grippers`: origin at the
base, approach along +z, fingers closing along x), and coloured by its success probability ``p``
(the fraction of its trials that succeeded) on one stated colour map, :data:`COLORMAP`. The
outline, in the gripper's x-z plane (:func:`outline_segments`): a stem along the approach from
the base to the palm's front face, a bar across the palm's face between the fingers, and the two
fingers' inner faces at +-width/2 (where the pads touch the object) from the bar to the pads' tips,
the pads' depth following the width as ``collide`` places them (``Gripper.tcp_z``).

Three files, from one selection of the store's grasps (by label and failure reason,
:func:`select`):

- a rerun recording (``.rrd``, open with ``rerun FILE``): the object's mesh and one line strip
  entity per grasp, ``world/grasps/<row>`` (the row an ``audit`` takes), all static, and each
  grasp's label as a text log on the ``grasp`` timeline;
- a GLB (binary glTF, any 3D viewer or browser opens it; ``docs/viewer/index.html`` shows one
  without a network): the mesh and one node per grasp, ``grasp_<row>``, its outline as thin
  square bars with a material of p's colour; turned so that the object's +z is glTF's up (+y);
- a PNG rendered headlessly with matplotlib (no display, no GPU): the shaded mesh and the outlines
  depth-sorted together (the parts of an outline behind the object show faint), a colour bar with
  one step per possible ``p`` (``i / trials``).

Nothing time-dependent goes into the PNG or the GLB, so drawing the same store again gives the
same bytes; ``.rrd`` bytes are not reproducible (compare recordings by content).
"""

from __future__ import annotations

import os
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from ..errors import InputError
from ..grippers import Gripper, builtin_gripper_root, load_gripper
from ..physics.labels import FAILURES
from ..seeds import stable_hash
from ..store import partial_path, read_arrays, read_meta

#: the colour map of p (matplotlib's name): perceptually uniform and readable with the common
#: colour-vision deficiencies; p = 0 is dark violet, p = 1 yellow-green (the map is cut at
#: :data:`COLORMAP_TOP` so that p = 1 still stands out against a white page)
COLORMAP = "viridis"
COLORMAP_TOP = 0.9
#: what each file is called: ``<folder>/<gripper>/<object>.<suffix>``, or beside the store
FORMATS = ("rrd", "glb", "png")
LABELS = ("all", "success", "failure")
#: the PNG's default size (pixels) and view (degrees: azimuth about the object's +z from +x,
#: elevation above its x-y plane)
SIZE = (1200, 900)
VIEW = (-60.0, 25.0)
#: the object's colour (RGB 0-1) in every file
MESH_RGB = (0.72, 0.74, 0.78)


@dataclass
class Grasps:
    """The grasps drawn: rows of the eval store, poses, widths, success probability, robust
    label and its failure reason, and how many trials each p counts."""

    rows: np.ndarray  # (n,) int64
    object_from_gripper: np.ndarray  # (n, 4, 4) float64
    widths: np.ndarray  # (n,) float64, m
    p: np.ndarray  # (n,) float64
    success: np.ndarray  # (n,) bool
    failure: list[str]  # (n,)
    trials: int


@dataclass
class ShowResult:
    """What one store's drawing wrote: the files (format -> path), how many grasps the store has
    and how many were drawn, a one-line message, and the drawn grasps' failure reasons (reason ->
    count, ``none`` for the successes)."""

    files: dict[str, str]
    stored: int
    drawn: int
    message: str
    counts: dict = field(default_factory=dict)


# ------------------------------------------------------------------------------------ geometry
def palm_face_z(gripper: Gripper) -> float:
    """Depth (m, along +z) of the palm's front face: the farthest face of its boxes."""
    return float(max(b["center"][2] + 0.5 * b["size"][2] for b in gripper.spec["palm"]))


def outline_segments(gripper: Gripper, widths: np.ndarray) -> np.ndarray:
    """The gripper's outline at each width, in the gripper frame.

    Four segments: the stem from the base (the origin) to the palm's front face, the bar across
    the palm's face from the left finger to the right, and the left and right fingers' inner faces
    (x = -+width/2) from the bar to the pads' tips (``tcp_z(width) + length/2``, the pads centred
    at the TCP depth, as ``collide`` places them).

    Parameters
    ----------
    widths : (n,) grasp widths (m)

    Returns
    -------
    (n, 4, 2, 3) float64: segment, end, xyz
    """
    w = np.minimum(np.atleast_1d(np.asarray(widths, dtype=np.float64)), gripper.max_width)
    n = len(w)
    zp = palm_face_z(gripper)
    tip = gripper.tcp_z(w) + 0.5 * float(gripper.spec["pad"]["length"])
    x = 0.5 * w
    z0, zpf = np.zeros(n), np.full(n, zp)

    def pt(px, pz):
        return np.stack([px, np.zeros(n), pz], axis=-1)

    segs = [(pt(z0, z0), pt(z0, zpf)), (pt(-x, zpf), pt(x, zpf)), (pt(-x, zpf), pt(-x, tip)), (pt(x, zpf), pt(x, tip))]
    return np.stack([np.stack(s, axis=1) for s in segs], axis=1)


def outlines_in_object(gripper: Gripper, object_from_gripper: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """(n, 4, 2, 3) outline segments (:func:`outline_segments`) in the object frame."""
    s = outline_segments(gripper, widths)
    T = np.asarray(object_from_gripper, dtype=np.float64).reshape(-1, 4, 4)
    return np.einsum("nij,nsej->nsei", T[:, :3, :3], s) + T[:, None, None, :3, 3]


def colors(p: np.ndarray) -> np.ndarray:
    """(n, 4) uint8 RGBA of success probabilities on :data:`COLORMAP` (cut at :data:`COLORMAP_TOP`)."""
    from matplotlib import colormaps

    v = np.clip(np.asarray(p, dtype=np.float64), 0.0, 1.0) * COLORMAP_TOP
    return np.round(colormaps[COLORMAP](v) * 255).astype(np.uint8)


# ------------------------------------------------------------------------------------- reading
def select(success: np.ndarray, failure: np.ndarray, label: str = "all", failures: list[str] | tuple = (),
           limit: int | None = None) -> np.ndarray:
    """Rows to draw: every grasp, or those with the robust label ``label`` ("success" or
    "failure"), and (if given) whose failure reason is one of ``failures`` (names of
    :data:`~graspfactory.physics.labels.FAILURES`; implies failures); the first ``limit`` of them.

    Parameters
    ----------
    success : (n,) bool; failure : (n,) uint8 codes of FAILURES
    """
    if label not in LABELS:
        raise InputError(f"label {label!r}: one of {LABELS}")
    unknown = sorted(set(failures) - set(FAILURES[1:]))
    if unknown:
        raise InputError(f"failure reasons {unknown}: each one of {list(FAILURES[1:])}")
    success = np.asarray(success, dtype=bool)
    keep = np.ones(len(success), dtype=bool)
    if label == "success":
        if failures:
            raise InputError("a failure reason selects failures: not with label success")
        keep &= success
    elif label == "failure" or failures:
        keep &= ~success
    if failures:
        keep &= np.isin(np.asarray(failure), [FAILURES.index(f) for f in failures])
    rows = np.flatnonzero(keep)
    return rows[:limit] if limit is not None else rows


def read_grasps(eval_store: str | os.PathLike, rows: np.ndarray | None = None) -> tuple[Grasps, dict]:
    """The eval store's grasps (all, or ``rows``) and its provenance. A rejected object raises
    :class:`~graspfactory.errors.InputError`."""
    meta = read_meta(eval_store)
    if meta["status"] != "ok":
        raise InputError(f"{eval_store}: object {meta['object_id']!r} was rejected by {meta['rejected_by']}: "
                         f"{meta['reason']}")
    a = read_arrays(eval_store, ["object_from_gripper", "width", "success", "failure"]
                    + (["success_probability", "trial_success"] if _has(eval_store, "success_probability") else []))
    rows = np.arange(len(a["width"])) if rows is None else np.asarray(rows, dtype=np.int64)
    if "success_probability" in a:  # the robust label: p over the trials
        p, trials = a["success_probability"], int(a["trial_success"].shape[1])
    else:  # a store with the nominal trial only
        p, trials = a["success"].astype(np.float64), 1
    return Grasps(rows, a["object_from_gripper"][rows], a["width"][rows], p[rows], a["success"][rows],
                  [FAILURES[int(c)] for c in a["failure"][rows]], trials), meta


def _has(store, name: str) -> bool:
    return (Path(store) / name / "zarr.json").is_file()


def object_mesh(eval_store: str | os.PathLike, meta: dict, mesh: str | os.PathLike | None = None) -> trimesh.Trimesh:
    """The mesh the store's grasps were evaluated on, in the object frame (m): ``mesh`` (a mesh
    store or, for an ``evaluate-grasps`` store, a mesh file at the store's scale) if given; else
    the workflow's ``results/objects/<object>/repair.zarr`` beside the store, or the mesh file an
    ``evaluate-grasps`` store names."""
    from ..objects import load_mesh_file
    from ..stage import read_mesh

    src = meta.get("source")
    if mesh is not None:
        path = Path(mesh)
        if path.suffix == ".zarr":
            return read_mesh(path)
        if src is None:
            raise InputError(f"--mesh {path}: a workflow store's mesh is a mesh store (*.zarr, repair.zarr)")
        return load_mesh_file(path, float(src["scale"]), meta["object_id"])[0]
    if src is not None:
        path = Path(src["mesh"])
        if not path.exists():
            raise InputError(f"{eval_store}: its mesh {str(path)!r} is not there (run from where evaluate-grasps "
                             "ran, or give --mesh)")
        return load_mesh_file(path, float(src["scale"]), meta["object_id"])[0]
    from ..physics.audit import sibling_inputs

    repair = sibling_inputs(Path(eval_store), meta["object_id"])[1]
    if not repair.exists():
        raise InputError(f"{eval_store}: the object's mesh store {repair} is not there (the workflow's results/ "
                         "layout), give --mesh")
    return read_mesh(repair)


# ------------------------------------------------------------------------------------ the files
def _scale(mesh: trimesh.Trimesh, segments: np.ndarray) -> float:
    """The scene's size (m): the diagonal of the bounds of the mesh and the outlines."""
    pts = np.concatenate([np.asarray(mesh.vertices).reshape(-1, 3), segments.reshape(-1, 3)])
    return float(np.linalg.norm(pts.max(0) - pts.min(0))) if len(pts) else 1.0


def _bars(segments: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Each segment as a square bar (8 corners, 12 triangles): vertices (s*8, 3), faces (s*12, 3)."""
    a, b = segments[:, 0], segments[:, 1]
    d = b - a
    length = np.linalg.norm(d, axis=1, keepdims=True)
    d = np.where(length > 0, d / np.where(length > 0, length, 1.0), np.array([0.0, 0.0, 1.0]))
    helper = np.where(np.abs(d[:, 2:3]) < 0.9, np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    u = np.cross(d, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(d, u)
    corners = [(su, sv) for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    ring = np.stack([radius * (su * u + sv * v) for su, sv in corners], axis=1)  # (s, 4, 3)
    verts = np.concatenate([a[:, None] + ring, b[:, None] + ring], axis=1)  # (s, 8, 3)
    quad = []
    for k in range(4):
        i, j = k, (k + 1) % 4
        quad += [(i, j, 4 + j), (i, 4 + j, 4 + i)]
    quad += [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7)]
    quad = np.array(quad)
    faces = (quad[None] + 8 * np.arange(len(segments))[:, None, None]).reshape(-1, 3)
    return verts.reshape(-1, 3), faces


#: glTF is +y up; the object's +z becomes glTF's +y (a turn of -90 degrees about x)
GLTF_FROM_OBJECT = np.array([[1.0, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]])


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """sRGB colour components (0-1) to linear ones, as glTF's colour factors are."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _material(name: str, rgb, roughness: float):
    from trimesh.visual.material import PBRMaterial

    return PBRMaterial(name=name, baseColorFactor=[*srgb_to_linear(rgb), 1.0], metallicFactor=0.0,
                       roughnessFactor=roughness, doubleSided=True)


def write_glb(path: str | os.PathLike, mesh: trimesh.Trimesh, segments: np.ndarray, p: np.ndarray,
              rows: np.ndarray) -> Path:
    """The mesh (node ``object``) and each grasp's outline (node ``grasp_<row>``: thin square bars
    with a material of p's colour, ``p_<p>``, its sRGB colour made linear as glTF wants it) as a
    GLB, the object's +z up."""
    scene = trimesh.Scene()
    obj = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    obj.visual = trimesh.visual.TextureVisuals(material=_material("object", MESH_RGB, 0.8))
    scene.add_geometry(obj, node_name="object", geom_name="object", transform=GLTF_FROM_OBJECT)
    radius = 0.0025 * _scale(mesh, segments)
    rgb = colors(p)[:, :3] / 255.0
    for k, row in enumerate(rows):
        v, f = _bars(segments[k], radius)
        bar = trimesh.Trimesh(v, f, process=False)
        bar.visual = trimesh.visual.TextureVisuals(material=_material(f"p_{p[k]:.2f}", rgb[k], 0.6))
        scene.add_geometry(bar, node_name=f"grasp_{int(row)}", geom_name=f"grasp_{int(row)}", transform=GLTF_FROM_OBJECT)
    target = Path(path)
    tmp = partial_path(target, keep_suffix=True)
    tmp.write_bytes(scene.export(file_type="glb"))
    os.replace(tmp, target)
    return target


def recording_id(object_id: str, gripper: str) -> str:
    """The show recording's id, derived from object and gripper (not the evaluate recording's,
    so that opening both shows two recordings)."""
    key = f"show/{object_id}/{gripper}"
    return str(uuid.UUID(int=(stable_hash(key) << 64) | stable_hash(key[::-1])))


def write_rrd(path: str | os.PathLike, object_id: str, gripper: str, mesh: trimesh.Trimesh, g: Grasps,
              segments: np.ndarray, provenance: dict) -> Path:
    """The mesh (``world/object/mesh``) and each grasp's outline (``world/grasps/<row>``: line
    strips, coloured by p, labelled) static; each grasp's label (``label``: success, failure,
    success_probability) as a text log on the ``grasp`` timeline (``sim_time`` 0, as the evaluate
    recordings have it); provenance as recording properties."""
    import rerun as rr

    target = Path(path)
    tmp = partial_path(target, keep_suffix=True)
    rec = rr.RecordingStream("graspfactory", recording_id=recording_id(object_id, gripper), send_properties=True)
    rec.save(str(tmp))
    rec.set_log_time_enabled(False)
    rec.send_recording_name(f"{object_id} / {gripper}: grasps by success probability")
    rec.send_property("graspfactory", rr.AnyValues(**{k: str(v) for k, v in provenance.items()}))
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    m = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    rec.log("world/object/mesh", rr.Mesh3D(vertex_positions=np.asarray(m.vertices, np.float32),
                                           triangle_indices=np.asarray(m.faces, np.uint32),
                                           vertex_normals=np.asarray(m.vertex_normals, np.float32),
                                           albedo_factor=[*(int(255 * c) for c in MESH_RGB), 255]), static=True)
    rgba = colors(g.p)
    radius = 0.002 * _scale(mesh, segments)
    for k, row in enumerate(g.rows):
        s = segments[k]
        # two strips: the U of the fingers and the bar, and the stem
        strips = [np.stack([s[2, 1], s[2, 0], s[3, 0], s[3, 1]]), s[0]]
        text = f"row {int(row)}: p={g.p[k]:.2f}, {'success' if g.success[k] else g.failure[k]}"
        rec.log(f"world/grasps/{int(row)}", rr.LineStrips3D(strips, radii=radius, colors=[rgba[k], rgba[k]],
                                                            labels=[text, text], show_labels=False), static=True)
    for k, row in enumerate(g.rows):
        rec.set_time("grasp", sequence=int(row))
        rec.set_time("sim_time", duration=0.0)
        label = {"success": bool(g.success[k]), "failure": g.failure[k],
                 "success_probability": round(float(g.p[k]), 4)}
        rec.log("label", rr.TextLog(", ".join(f"{a}={b}" for a, b in label.items()),
                                    level="INFO" if g.success[k] else "WARN"))
    rec.flush()
    rec.disconnect()
    os.replace(tmp, target)
    return target


def _view_axes(view: tuple[float, float]) -> np.ndarray:
    """(3, 3) rows: the screen's right, up, and toward the viewer, in the object frame."""
    az, el = np.radians(view[0]), np.radians(view[1])
    toward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.array([-np.sin(az), np.cos(az), 0.0])
    up = np.cross(toward, right)
    return np.stack([right, up, toward])


def write_png(path: str | os.PathLike, mesh: trimesh.Trimesh, segments: np.ndarray, p: np.ndarray, trials: int,
              title: str, size: tuple[int, int] = SIZE, view: tuple[float, float] = VIEW) -> Path:
    """The shaded mesh and the outlines, rendered headlessly (matplotlib's Agg canvas, orthographic,
    the object's +z up) in one depth-sorted set of polygons, so that the object hides what lies
    behind it; the hidden parts of the outlines show faint through it. A colour bar gives
    :data:`COLORMAP`'s colour of each possible p (``i / trials``). ``size``: (width, height) px."""
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.figure import Figure

    W, H = int(size[0]), int(size[1])
    dpi = 100
    fig = Figure(figsize=(W / dpi, H / dpi), dpi=dpi, facecolor="white")
    bar_w = 0.14  # the colour bar's share of the width
    ax = fig.add_axes((0.0, 0.0, 1.0 - bar_w, 0.93))
    ax.set_axis_off()
    R = _view_axes(view)
    V, F = np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)
    if len(F):
        # long triangles (a cylinder's side) sort badly by their centres: split them to at most
        # 1/40 of the object's size first
        V, F = trimesh.remesh.subdivide_to_size(V, F, max_edge=float(np.linalg.norm(np.ptp(V, axis=0))) / 40,
                                                max_iter=8)
    segs = segments.reshape(-1, 4, 2, 3)
    n = len(segs)
    pts = np.concatenate([V, segs.reshape(-1, 3)]) @ R.T
    lo, hi = (pts.min(0), pts.max(0)) if len(pts) else (np.zeros(3) - 1, np.zeros(3) + 1)
    pw, ph = W * (1.0 - bar_w), H * 0.93
    span = max(hi[0] - lo[0], 1e-9, (hi[1] - lo[1]) * pw / ph)
    px = 0.9 * pw / span  # pixels per metre, 5% margin each side
    mid = 0.5 * (lo + hi)

    def screen(x):
        y = x @ R.T - mid
        return np.stack([pw / 2 + px * y[..., 0], ph / 2 + px * y[..., 1]], -1), y[..., 2]

    polys, depth, fill, edge = [], [], [], []
    if len(F):
        tri = V[F]
        s2, d = screen(tri)
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-30)
        light = R[2] + 0.6 * R[1] - 0.3 * R[0]
        light /= np.linalg.norm(light)
        shade = 0.35 + 0.65 * np.abs(normal @ light)  # two-sided: the mesh is closed, its normals may not be
        rgb = np.clip(np.asarray(MESH_RGB)[None] * shade[:, None], 0, 1)
        polys += list(s2)
        depth += list(d.mean(1))
        face = np.c_[rgb, np.ones(len(rgb))]
        fill += list(face)
        edge += list(face)
    rgba = colors(p).astype(np.float64) / 255.0
    ghost, ghost_c = [], []
    if n:
        # each segment in short pieces, each a quad in screen space, so that the sort by depth
        # interleaves them with the triangles they pass
        pieces = 24
        t = np.linspace(0.0, 1.0, pieces + 1)
        a, b = segs[:, :, 0], segs[:, :, 1]
        line = a[:, :, None] + (b - a)[:, :, None] * t[None, None, :, None]  # (n, 4, pieces+1, 3)
        s2, d = screen(line)
        half = 1.6  # px: the line's half width
        for i in range(n):
            for j in range(4):
                q0, q1 = s2[i, j, :-1], s2[i, j, 1:]
                dd = q1 - q0
                ln = np.linalg.norm(dd, axis=1, keepdims=True)
                if not np.any(ln > 0):
                    continue
                nrm = np.c_[-dd[:, 1], dd[:, 0]] / np.maximum(ln, 1e-9)
                ext = dd / np.maximum(ln, 1e-9) * half * 0.5
                quads = np.stack([q0 - ext + half * nrm, q1 + ext + half * nrm, q1 + ext - half * nrm,
                                  q0 - ext - half * nrm], axis=1)
                dm = 0.5 * (d[i, j, :-1] + d[i, j, 1:])
                polys += list(quads)
                depth += list(dm + 1e-4 * span)  # a hair toward the viewer: a finger on the surface shows
                c = rgba[i]
                fill += [c] * len(quads)
                edge += [c] * len(quads)
                ghost += list(quads)
                ghost_c += [np.r_[c[:3], 0.28]] * len(quads)
    if ghost:
        ax.add_collection(PolyCollection(ghost, facecolors=ghost_c, edgecolors="none", zorder=3))
    if polys:
        order = np.argsort(depth, kind="stable")  # far first
        ax.add_collection(PolyCollection([polys[k] for k in order], facecolors=[fill[k] for k in order],
                                         edgecolors=[edge[k] for k in order], linewidths=0.4, zorder=2,
                                         antialiaseds=True))
    ax.set_xlim(0, pw)
    ax.set_ylim(0, ph)
    ax.set_aspect("equal")
    fig.text(0.01, 0.985, title, ha="left", va="top", fontsize=13)
    fig.text(0.01, 0.945, f"view: azimuth {view[0]:g} deg, elevation {view[1]:g} deg; object +z up; each grasp: "
             "stem, palm bar, the fingers' inner faces", ha="left", va="top", fontsize=9, color="0.35")
    # the colour bar: one step per possible p
    k = max(int(trials), 1)
    levels = np.arange(k + 1) / k
    cmap = ListedColormap(colors(levels).astype(np.float64) / 255.0)
    bounds = np.r_[-0.5 / k, (levels[:-1] + levels[1:]) / 2, 1 + 0.5 / k]
    cax = fig.add_axes((1.0 - bar_w + 0.03, 0.15, 0.025, 0.65))
    from matplotlib.cm import ScalarMappable

    cb = fig.colorbar(ScalarMappable(norm=BoundaryNorm(bounds, k + 1), cmap=cmap), cax=cax, ticks=levels)
    cb.ax.set_yticklabels([f"{v:.2f}" for v in levels])
    cb.set_label(f"success probability ({k} trials)", fontsize=10)
    return save_png(fig, path)


def save_png(fig, path: str | os.PathLike) -> Path:
    """A matplotlib figure drawn on the Agg canvas and written as a PNG under a temporary name,
    then renamed. 256 colours, no dithering: a third of the bytes of the full-colour image, no
    visible change (the pictures are a few flat colours and the mesh's greys); Pillow comes with
    matplotlib."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    img = Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3]).quantize(
        colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    target = Path(path)
    tmp = partial_path(target, keep_suffix=True)
    img.save(tmp, format="PNG", optimize=True)
    os.replace(tmp, target)
    return target


def _pose_matrix(pose: np.ndarray) -> np.ndarray:
    """(4, 4) from a recorded pose: xyz, then the quaternion xyzw."""
    from scipy.spatial.transform import Rotation

    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(pose[3:7]).as_matrix()
    T[:3, 3] = pose[:3]
    return T


#: a box's six faces as corner indices into :func:`_box_corners`' eight
BOX_FACES = ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3))


def _box_corners(half: np.ndarray, centre: np.ndarray, quat_xyzw: np.ndarray, T: np.ndarray) -> np.ndarray:
    """The eight corners (world frame) of a box of a link at pose ``T``."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64)
    local = _pose_matrix(np.r_[centre, quat_xyzw])
    c = (signs * half) @ local[:3, :3].T + local[:3, 3]
    return c @ T[:3, :3].T + T[:3, 3]


def write_frames_png(path: str | os.PathLike, recording: dict, grasp: int, count: int = 6,
                     size: tuple[int, int] = (1500, 1000), view: tuple[float, float] = VIEW) -> Path:
    """``count`` frames of one recorded grasp (``recording``: :func:`~graspfactory.physics.record.read_recording`),
    at evenly spaced times from its start to its end, side by side in one PNG: the object's mesh
    (grey) and the hand's boxes (the pads orange, the other links blue) where the recording put them,
    in one view and one scale for every frame (world frame, orthographic, +z up, depth-sorted like
    :func:`write_png`; each frame centred on the object, the scale the one that shows the object
    and the pads in every frame), each frame with its time and the object's displacement from its start, in
    the world and in the palm's frame (what the grip let slip). The title is the grasp's recorded
    label. For looking at a label without a viewer."""
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    if grasp not in recording["grasps"]:
        has = sorted(recording["grasps"])
        raise InputError(f"the recording has no grasp {grasp} " + (f"(it has {has})" if has else
                         "(it has none: an object rejected before evaluate, or one with no grasp to simulate)"))
    g = recording["grasps"][grasp]
    if not len(g["time"]):
        raise InputError(f"grasp {grasp} was not simulated (its label alone is recorded: {g['label']})")
    V0, F = recording["mesh"]
    if len(F):
        V0, F = trimesh.remesh.subdivide_to_size(V0, F, max_edge=float(np.linalg.norm(np.ptp(V0, axis=0))) / 30,
                                                 max_iter=6)
    picks = np.unique(np.linspace(0, len(g["time"]) - 1, max(int(count), 1)).round().astype(int))
    R = _view_axes(view)
    light = R[2] + 0.6 * R[1] - 0.3 * R[0]
    light /= np.linalg.norm(light)
    frames, centres, near = [], [], []  # per frame: (polygons in world, colours); its centre; what must show
    for k in picks:
        T = _pose_matrix(g["object"][k])
        tri = (V0 @ T[:3, :3].T + T[:3, 3])[F]
        polys, rgb = list(tri), []
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-30)
        rgb += list(np.clip(np.asarray(MESH_RGB)[None] * (0.35 + 0.65 * np.abs(normal @ light))[:, None], 0, 1))
        for name, (half, centres_, quats) in g["boxes"].items():
            if name not in g["links"]:
                continue
            L = _pose_matrix(g["links"][name][k])
            touching = "pad" in name or "finger" in name
            base = np.array([0.95, 0.55, 0.2]) if touching else np.array([0.3, 0.5, 0.85])
            for h, c, q in zip(half, centres_, quats):
                corners = _box_corners(h, c, q, L)
                if touching:
                    near.append(corners - T[:3, 3])
                for face in BOX_FACES:
                    quad = corners[list(face)]
                    n = np.cross(quad[1] - quad[0], quad[2] - quad[0])
                    n /= max(float(np.linalg.norm(n)), 1e-30)
                    polys.append(quad)
                    rgb.append(np.clip(base * (0.45 + 0.55 * abs(float(n @ light))), 0, 1))
        frames.append((polys, rgb))
        centres.append(T[:3, 3])
        near.append(tri.reshape(-1, 3) - T[:3, 3])
    # every frame centred on the object, at one scale that shows the object and the pads in each
    every = np.concatenate(near) @ R.T
    lo, hi = every.min(0), every.max(0)
    W, H = int(size[0]), int(size[1])
    cols = min(len(frames), int(np.ceil(np.sqrt(len(frames) * W / H / 1.3))))
    rows_ = int(np.ceil(len(frames) / cols))
    fig = Figure(figsize=(W / 100, H / 100), dpi=100, facecolor="white")
    top = 0.92
    pw, ph = W / cols, H * top / rows_
    span = max(hi[0] - lo[0], (hi[1] - lo[1]) * pw / ph, 1e-9)
    scale = 0.9 * pw / span
    palm = next((n for n in ("palm", "hand") if n in g["links"]), next(iter(g["links"]), None))

    def in_palm(k):  # the object's position in the palm's frame (the grip's slip, not the lift)
        if palm is None:
            return g["object"][k, :3]
        P = _pose_matrix(g["links"][palm][k])
        return P[:3, :3].T @ (g["object"][k, :3] - P[:3, 3])

    start, start_rel = g["object"][picks[0], :3], in_palm(picks[0])
    for i, (k, (polys, rgb)) in enumerate(zip(picks, frames)):
        r, c = divmod(i, cols)
        ax = fig.add_axes((c / cols, top - (r + 1) * top / rows_, 1 / cols, top / rows_))
        ax.set_axis_off()
        mid = centres[i] @ R.T + 0.5 * (lo + hi)
        screen = [(q @ R.T - mid) for q in polys]
        depth = np.array([s_[:, 2].mean() for s_ in screen])
        order = np.argsort(depth, kind="stable")
        xy = [np.c_[pw / 2 + scale * screen[j][:, 0], ph / 2 + scale * screen[j][:, 1]] for j in order]
        colours = [np.r_[rgb[j], 1.0] for j in order]
        ax.add_collection(PolyCollection(xy, facecolors=colours, edgecolors=colours, linewidths=0.3))
        ax.set_xlim(0, pw)
        ax.set_ylim(0, ph)
        ax.set_aspect("equal")
        ax.set_clip_on(True)
        moved = 1000 * float(np.linalg.norm(g["object"][k, :3] - start))
        slip = 1000 * float(np.linalg.norm(in_palm(k) - start_rel))
        ax.text(0.03, 0.97, f"t = {g['time'][k]:.2f} s; the object moved {moved:.1f} mm, {slip:.1f} mm in the palm's frame",
                transform=ax.transAxes, ha="left", va="top", fontsize=9)
    props = recording["properties"]
    name = " / ".join(str(props[k]) for k in ("object_id", "gripper") if props.get(k))
    fig.text(0.01, 0.99, f"{name + ', ' if name else ''}grasp {grasp}: {g['label']}", ha="left", va="top", fontsize=11)
    fig.text(0.01, 0.955, f"world frame, +z up, each frame centred on the object; view azimuth {view[0]:g} deg, "
             f"elevation {view[1]:g} deg; grey: the object's mesh; orange: pads and fingers; blue: the other links",
             ha="left", va="top", fontsize=8, color="0.35")
    return save_png(fig, path)


# --------------------------------------------------------------------------------------- show
def output_paths(eval_store: str | os.PathLike, meta: dict, out: str | os.PathLike | None,
                 formats=FORMATS) -> dict[str, Path]:
    """Where each file goes: ``<out>/<gripper>/<object>.<format>``, or beside the store,
    ``<eval>.show.<format>``."""
    if out is None:
        return {f: Path(f"{eval_store}.show.{f}") for f in formats}
    folder = Path(out) / meta["gripper"]
    return {f: folder / f"{meta['object_id']}.{f}" for f in formats}


def show(eval_store: str | os.PathLike, out: str | os.PathLike | None = None, label: str = "all",
         failures: list[str] | tuple = (), limit: int | None = None, gripper: str | os.PathLike | None = None,
         mesh: str | os.PathLike | None = None, formats=FORMATS, size: tuple[int, int] = SIZE,
         view: tuple[float, float] = VIEW) -> ShowResult:
    """Draw one eval store's grasps (those :func:`select` keeps) into a rerun recording, a GLB
    and a PNG (``formats``; paths from :func:`output_paths`).

    ``gripper``: its folder (default: the built-in gripper the store names); ``mesh``: see
    :func:`object_mesh`. A rejected object raises :class:`~graspfactory.errors.InputError`.
    """
    bad = sorted(set(formats) - set(FORMATS))
    if bad:
        raise InputError(f"formats {bad}: each one of {FORMATS}")
    meta = read_meta(eval_store)
    if meta["status"] != "ok":
        raise InputError(f"{eval_store}: object {meta['object_id']!r} was rejected by {meta['rejected_by']}: "
                         f"{meta['reason']}")
    a = read_arrays(eval_store, ["success", "failure"])
    rows = select(a["success"], a["failure"], label, failures, limit)
    g, meta = read_grasps(eval_store, rows)
    grip = load_gripper(gripper or builtin_gripper_root() / meta["gripper"])
    m = object_mesh(eval_store, meta, mesh)
    segments = outlines_in_object(grip, g.object_from_gripper, g.widths)
    paths = output_paths(eval_store, meta, out, formats)
    for p in paths.values():
        p.parent.mkdir(parents=True, exist_ok=True)
    what = "all" if label == "all" and not failures else (", ".join(failures) if failures else label)
    n_ok = int(g.success.sum())
    if "png" in paths:
        title = (f"{meta['object_id']} / {grip.name}: {len(rows)} of {len(a['success'])} grasps ({what}); "
                 f"{n_ok} success, {len(rows) - n_ok} failure")
        write_png(paths["png"], m, segments, g.p, g.trials, title, size, view)
    if "glb" in paths:
        write_glb(paths["glb"], m, segments, g.p, g.rows)
    if "rrd" in paths:
        prov = {"eval": str(eval_store), "object_id": meta["object_id"], "gripper": grip.name, "label": label,
                "failures": ",".join(failures), "limit": limit, "colormap": f"{COLORMAP} (0..{COLORMAP_TOP})",
                "code_version": meta.get("code_version")}
        write_rrd(paths["rrd"], meta["object_id"], grip.name, m, g, segments, prov)
    files = {f: str(p) for f, p in paths.items()}
    msg = (f"{meta['object_id']} / {grip.name}: drew {len(rows)} of {len(a['success'])} grasps ({what}) -> "
           + ", ".join(files.values()))
    counts = {f: g.failure.count(f) for f in FAILURES}
    return ShowResult(files, len(a["success"]), len(rows), msg, counts=counts)
