"""Baseline generators for ``graspfactory benchmark`` (entry points of the generator signature).

- ``graspfactory.benchmark.baselines:prior``, the floor: the sampler's prior, collision-free
  antipodal candidates drawn at random, no simulation. What a grasp generator adds over it is what
  it learned beyond "antipodal and not in the part".
- ``graspfactory.benchmark.baselines:retrieval``: the successful grasps of the training parts most
  like the object (by a shape descriptor), carried over by aligning their principal frames and
  kept where they do not collide. What a generator adds over it is more than a lookup.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import seeds
from ..errors import InputError
from ..grippers import Gripper
from .metrics import collides


def _free_draw(batches, n: int, rng: np.random.Generator, mesh, gripper: Gripper, collide: dict,
               in_order: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """``n`` grasps drawn at random (without replacement; all of them where fewer are kept) among
    those of ``batches`` (an iterable of (poses, widths), taken one at a time until ``n`` are kept)
    that :func:`~.metrics.collides` finds free on ``mesh``; ``in_order``: the drawn ones in the
    order they were kept (the nearest batch first)."""
    kept_poses, kept_widths, total = [], [], 0
    for poses, widths in batches:
        free = ~collides(mesh, gripper, poses, widths, collide)
        kept_poses.append(poses[free])
        kept_widths.append(widths[free])
        total += int(free.sum())
        if total >= n:
            break
    poses, widths = np.concatenate(kept_poses), np.concatenate(kept_widths)
    pick = rng.choice(len(poses), size=min(int(n), len(poses)), replace=False)
    if in_order:
        pick = np.sort(pick)
    return poses[pick], widths[pick]


#: sampler rounds at most before the prior gives what it has (a part with few collision-free
#: candidates); each round is one run of the sampler at the dataset's ``sample`` settings
MAX_ROUNDS = 8


def prior(points: np.ndarray, n: int, seed: int, *, mesh, gripper: Gripper, config: dict,
          object_id: str = "object") -> tuple[np.ndarray, np.ndarray]:
    """``n`` collision-free antipodal candidates drawn uniformly at random, unsimulated.

    The candidates are the sample stage's (:func:`graspfactory.grasps.sample.sample_grasps` on the
    mesh, at the dataset's ``sample`` settings; on the repaired mesh only, as the dataset keeps no
    decimated copy), kept where :func:`~.metrics.collides` finds no collision at the dataset's
    ``collide.clearance`` (the check the benchmark's collision rate counts), the sampler run again
    until at least ``n`` are kept (at most :data:`MAX_ROUNDS` times; fewer are returned where fewer
    are found). ``points`` is not used: the prior sees the mesh. Seeded by ``seed`` and the object.

    Returns
    -------
    poses : (k, 4, 4) float64 ``object_from_gripper``, k = n unless fewer were found
    widths : (k,) float64, the contact distance (m), as the dataset's grasps
    """
    from ..grasps.sample import sample_grasps
    from .run import dataset_settings

    settings = dataset_settings(config, gripper.name, ("sample", "collide"))
    rng = seeds.rng_for(int(seed), object_id, "benchmark", gripper.name, "prior")

    def rounds():
        for _ in range(MAX_ROUNDS):
            a, _ = sample_grasps({"repaired": mesh}, gripper, settings["sample"], {"repaired": rng})
            yield a["object_from_gripper"], a["width"]

    return _free_draw(rounds(), n, rng, mesh, gripper, settings["collide"])


#: the retrieval's shape descriptor: surface points per object, and the bins of their pairwise
#: distances' histogram (D2, Osada et al. 2002), up to the object's principal-box diagonal
D2_POINTS, D2_BINS = 512, 16
#: training objects whose grasps the retrieval carries over, nearest first, until it has n
NEIGHBOURS = 3
#: the four turns that map a principal frame onto itself (its axes' signs, two at a time)
FLIPS = tuple(np.diag(s) for s in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)))
_INDEX: dict = {}


@dataclass(frozen=True)
class Shape:
    """An object's principal frame and its shape descriptor (:func:`shape`)."""

    frame: np.ndarray  # (4, 4) object_from_principal: the centre of mass, the principal axes
    points: np.ndarray  # (D2_POINTS, 3) surface points in the principal frame
    descriptor: np.ndarray  # log of the principal box's sides (3, m) and the D2 histogram (D2_BINS)


def shape(mesh, rng: np.random.Generator) -> Shape:
    """The principal frame (the centre of mass; the axes of inertia, the smallest moment first, a
    right-handed frame) and the descriptor: the log of the sides of the box the surface spans in
    that frame (so size counts: a grasp's width does not scale), and the histogram of distances
    between surface points over that box's diagonal (the shape, whatever its orientation)."""
    import trimesh

    centre = np.asarray(mesh.center_mass if mesh.is_volume else mesh.centroid, dtype=np.float64)
    _, axes = np.linalg.eigh(np.asarray(mesh.moment_inertia, dtype=np.float64))
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    pts = np.asarray(trimesh.sample.sample_surface(mesh, D2_POINTS, seed=rng)[0], dtype=np.float64)
    local = (pts - centre) @ axes
    sides = np.maximum(local.max(axis=0) - local.min(axis=0), 1e-6)
    diagonal = float(np.linalg.norm(sides))
    iu = np.triu_indices(len(local), 1)
    d = np.linalg.norm(local[:, None] - local[None], axis=-1)[iu]
    hist = np.histogram(d, bins=D2_BINS, range=(0.0, diagonal))[0] / len(d)
    frame = np.eye(4)
    frame[:3, :3], frame[:3, 3] = axes, centre
    return Shape(frame, local, np.concatenate([np.log(sides), hist]))


def shape_distance(a: Shape, b: Shape) -> float:
    """L1 between the descriptors: the principal sides' log ratios plus the D2 histograms'
    difference (both without units)."""
    return float(np.abs(a.descriptor - b.descriptor).sum())


def alignment(query: Shape, source: Shape) -> np.ndarray:
    """(4, 4) query_from_source: the source's principal frame onto the query's, turned by the one
    of :data:`FLIPS` whose surface points lie nearest the query's (the mean of the two directed
    nearest-point distances)."""
    from scipy.spatial import cKDTree

    tq, ts = cKDTree(query.points), cKDTree(source.points)
    best, best_d = None, np.inf
    for D in FLIPS:
        moved = source.points @ D.T
        d = tq.query(moved)[0].mean() + ts.query(query.points @ D)[0].mean()
        if d < best_d - 1e-12:
            best, best_d = D, d
    turn = np.eye(4)
    turn[:3, :3] = best
    return query.frame @ turn @ np.linalg.inv(source.frame)


def _index(dataset, gripper: Gripper, seed: int) -> list[tuple[str, Shape, np.ndarray, np.ndarray]]:
    """Every training object with successful evaluated grasps: (object id, its shape, those grasps'
    poses and widths). Built once per dataset, gripper and seed in a process."""
    key = (id(dataset), str(getattr(dataset, "path", "")), gripper.name, int(seed))
    if key not in _INDEX:
        entries = []
        for oid in dataset.split("train"):
            obj = dataset.object(oid)
            poses, widths = obj.successful_grasps()
            if len(poses):
                rng = seeds.rng_for(int(seed), oid, "benchmark", "retrieval", "shape")
                entries.append((oid, shape(obj.mesh(), rng), poses, widths))
        _INDEX.clear()  # one dataset at a time
        _INDEX[key] = entries
    return _INDEX[key]


def retrieval(points: np.ndarray, n: int, seed: int, *, mesh, gripper: Gripper, config: dict, dataset,
              object_id: str = "object") -> tuple[np.ndarray, np.ndarray]:
    """The successful grasps of the nearest training objects by shape (:func:`shape_distance`),
    carried over by aligning their principal frames (:func:`alignment`) and kept where
    :func:`~.metrics.collides` finds them free on this object (at the dataset's ``collide``
    settings), nearest object first, up to :data:`NEIGHBOURS` objects, ``n`` drawn at random
    from what is kept (fewer where fewer are). Reads the dataset's train split only; ``points`` is
    not used (the retrieval sees the mesh, as the prior does). Seeded by ``seed`` and the object.

    Returns
    -------
    poses : (k, 4, 4) float64 ``object_from_gripper``; widths : (k,) float64, the training grasps'
    contact distances (m)
    """
    from .run import dataset_settings

    settings = dataset_settings(config, gripper.name, ("seed", "collide"))
    index = _index(dataset, gripper, settings["seed"])
    if not index:
        raise InputError("retrieval: the dataset's train split has no object with a successful evaluated grasp")
    query = shape(mesh, seeds.rng_for(settings["seed"], object_id, "benchmark", "retrieval", "shape"))
    order = sorted(range(len(index)), key=lambda i: (shape_distance(query, index[i][1]), index[i][0]))
    carried = ((alignment(query, index[i][1])[None] @ index[i][2], index[i][3]) for i in order[:NEIGHBOURS])
    rng = seeds.rng_for(int(seed), object_id, "benchmark", gripper.name, "retrieval")
    return _free_draw(carried, n, rng, mesh, gripper, settings["collide"], in_order=True)
