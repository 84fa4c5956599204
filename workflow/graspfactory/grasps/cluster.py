"""cluster: agglomerative clustering of grasps in SE(3), and their representatives.

Distance (paper equation 1), with the two choices it leaves open made explicit::

    d(g1, g2) = ||t1 - t2|| + rotation_scale * arccos(|q1 . q2|)

- ``t`` is the tool centre point (the point between the pads, ``translation_point: tcp``) or the
  gripper base (``base``), in metres; ``rotation_scale`` is metres per radian (the paper's
  unscaled sum is ``rotation_scale: 1``). ``arccos(|q1.q2|)`` is half the relative rotation angle,
  as in the paper.
- ``symmetric``: a parallel-jaw gripper is the same grasp after a half turn about its approach
  axis, so d_sym(g1, g2) = min(d(g1, g2), d(g1, g2 Rz(pi))). The TCP lies on that axis, so only the
  rotation term changes.

Exact path (n <= ``exact_max``): the condensed distance matrix, scipy's linkage, the tree cut into
``N`` clusters (``fcluster(maxclust)``), and each cluster's medoid (the member with the least sum
of distances to the others) as its representative. Fewer than ``N`` grasps: every grasp is its own
cluster.

Scalable path (n > ``exact_max``): the matrix would not fit (100,000 grasps = 40 GB). The grasps
are embedded in R^15 where Euclidean distance tracks d (TCP position, the approach axis and, for
the symmetric metric, the sign-free outer product of the closing axis, scaled by
``rotation_scale``), split by seeded k-means into blocks, any block larger than ``exact_max`` split
again, and each block clustered exactly into a share of the ``N`` clusters proportional to its
size. Deterministic for a given seed; its quality against the exact path is measured in
``bench/bench_cluster.py``.

Order independence: the grasps are first put into a canonical order (a lexicographic sort of their
rounded poses), clustered in that order, and labels are numbered by each cluster's first member in
that order. Any permutation of the input gives the same clusters and the same representatives.
"""

from __future__ import annotations

import numpy as np
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.cluster.vq import kmeans2
from scipy.spatial.distance import pdist
from scipy.spatial.transform import Rotation

from ..grippers import Gripper
from ..store import Array

# q (x) Rz(pi) for scalar-last quaternions: (x, y, z, w) -> (y, -x, w, -z) up to sign.
_Q_RZ_PI_XYZW = np.array([0.0, 0.0, 1.0, 0.0])


def grasp_points_quats(poses: np.ndarray, widths: np.ndarray, gripper: Gripper,
                       translation_point: str) -> tuple[np.ndarray, np.ndarray]:
    """Translation used by the metric (n, 3) and unit quaternions ``quat_xyzw`` (n, 4)."""
    t = poses[:, :3, 3].copy()
    if translation_point == "tcp":
        t += gripper.tcp_z(widths)[:, None] * poses[:, :3, 2]
    quat_xyzw = Rotation.from_matrix(poses[:, :3, :3]).as_quat()
    return t, quat_xyzw


def half_turn(quat_xyzw: np.ndarray) -> np.ndarray:
    """The quaternion of each grasp turned by pi about its own z axis (q * Rz(pi))."""
    return (Rotation.from_quat(quat_xyzw) * Rotation.from_quat(_Q_RZ_PI_XYZW)).as_quat()


def pair_distance(t1, q1, t2, q2, rotation_scale: float, symmetric: bool) -> np.ndarray:
    """d between matching rows of (t1, q1) and (t2, q2)."""
    dot = np.abs(np.einsum("ij,ij->i", q1, q2))
    if symmetric:
        dot = np.maximum(dot, np.abs(np.einsum("ij,ij->i", q1, half_turn(q2))))
    return np.linalg.norm(t1 - t2, axis=1) + rotation_scale * np.arccos(np.clip(dot, 0.0, 1.0))


def condensed_distances(t: np.ndarray, q: np.ndarray, rotation_scale: float, symmetric: bool) -> np.ndarray:
    """The condensed (scipy ``pdist`` order) matrix of d, float64, n(n-1)/2 entries."""
    n = len(t)
    d = pdist(t)  # translation part, exact, in place of a second buffer
    qs = half_turn(q) if symmetric else None
    pos = 0
    for i in range(n - 1):
        m = n - 1 - i
        dot = np.abs(q[i + 1:] @ q[i])
        if symmetric:
            np.maximum(dot, np.abs(qs[i + 1:] @ q[i]), out=dot)
        np.clip(dot, 0.0, 1.0, out=dot)
        d[pos:pos + m] += rotation_scale * np.arccos(dot)
        pos += m
    return d


def rotation_dots(qa: np.ndarray, qb: np.ndarray, symmetric: bool) -> np.ndarray:
    """|qa_i . qb_j| for every pair, (k, n), clipped to [0, 1]: the cosine of half the rotation
    between grasps a_i and b_j; for the symmetric metric the larger of it and a_i turned half a
    turn about its approach axis (so arccos of it is the smaller half angle)."""
    dot = np.abs(qa @ qb.T)
    if symmetric:
        dot = np.maximum(dot, np.abs(half_turn(qa) @ qb.T))
    return np.clip(dot, 0.0, 1.0)


def cross_distances(ta: np.ndarray, qa: np.ndarray, tb: np.ndarray, qb: np.ndarray, rotation_scale: float,
                    symmetric: bool) -> np.ndarray:
    """d from every grasp of a (k,) to every grasp of b (n,): (k, n)."""
    dt = np.linalg.norm(ta[:, None, :] - tb[None, :, :], axis=2)
    return dt + rotation_scale * np.arccos(rotation_dots(qa, qb, symmetric))


def distances_to(t: np.ndarray, q: np.ndarray, i: np.ndarray | int, rotation_scale: float,
                 symmetric: bool) -> np.ndarray:
    """d from grasps ``i`` (k,) to all grasps: (k, n)."""
    i = np.atleast_1d(i)
    return cross_distances(t[i], q[i], t, q, rotation_scale, symmetric)


def medoids(t, q, labels: np.ndarray, n_labels: int, rotation_scale: float, symmetric: bool) -> np.ndarray:
    """Per label, the member with the least sum of distances to the other members (first on ties)."""
    out = np.zeros(n_labels, dtype=np.int64)
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(n_labels + 1))
    for c in range(n_labels):
        members = order[bounds[c]:bounds[c + 1]]
        if len(members) <= 2:
            out[c] = members[0]
            continue
        tm, qm = t[members], q[members]
        sums = np.zeros(len(members))
        for s in range(0, len(members), 1024):  # bounded memory for large clusters
            rows = np.arange(s, min(s + 1024, len(members)))
            sums[rows] = distances_to(tm, qm, rows, rotation_scale, symmetric).sum(axis=1)
        out[c] = members[int(np.argmin(sums))]
    return out


def _renumber(labels: np.ndarray) -> tuple[np.ndarray, int]:
    """Labels 0..k-1 numbered by first occurrence."""
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    return rank[inverse.ravel()].astype(np.int32), len(first)


def exact_labels(t, q, n_clusters: int, method: str, rotation_scale: float, symmetric: bool) -> np.ndarray:
    """Agglomerative labels of all grasps (in their given order), numbered by first occurrence."""
    n = len(t)
    if n <= n_clusters:
        return np.arange(n, dtype=np.int32)
    z = linkage(condensed_distances(t, q, rotation_scale, symmetric), method=method)
    return _renumber(fcluster(z, n_clusters, criterion="maxclust"))[0]


def embed(t, q, rotation_scale: float, symmetric: bool) -> np.ndarray:
    """R^15 features whose Euclidean distance tracks d (for the block split only)."""
    r = Rotation.from_quat(q).as_matrix()
    x, z = r[:, :, 0], r[:, :, 2]
    if symmetric:
        rot = np.concatenate([z, (x[:, :, None] * x[:, None, :]).reshape(-1, 9) / np.sqrt(2)], axis=1)
    else:
        rot = np.concatenate([z, r[:, :, 0], r[:, :, 1], np.zeros((len(t), 3))], axis=1)
    return np.concatenate([t, 0.5 * rotation_scale * rot], axis=1)


def split_blocks(feat: np.ndarray, cap: int, rng: np.random.Generator) -> list[np.ndarray]:
    """Seeded k-means blocks of at most ``cap`` rows (oversized blocks are split again)."""
    todo, done = [np.arange(len(feat))], []
    while todo:
        idx = todo.pop()
        if len(idx) <= cap:
            done.append(idx)
            continue
        k = int(np.ceil(len(idx) / cap)) + (1 if len(idx) > 2 * cap else 0)
        seed = int(rng.integers(2**31 - 1))
        _, lab = kmeans2(feat[idx], k, iter=20, minit="++", seed=seed)
        parts = [idx[lab == j] for j in range(k) if np.any(lab == j)]
        if len(parts) == 1:  # degenerate (all rows alike): split by order
            parts = np.array_split(idx, k)
        todo.extend(parts)
    done.sort(key=lambda b: b[0])
    return done


def allocate(sizes: np.ndarray, total: int) -> np.ndarray:
    """Clusters per block, proportional to size (largest remainder), at least 1, at most size."""
    sizes = np.asarray(sizes)
    share = sizes * total / sizes.sum()
    k = np.clip(np.floor(share).astype(np.int64), 1, sizes)
    rest = total - k.sum()
    for i in np.argsort(-(share - np.floor(share)), kind="stable"):
        if rest <= 0:
            break
        if k[i] < sizes[i]:
            k[i] += 1
            rest -= 1
    return k


def cluster_grasps(poses: np.ndarray, widths: np.ndarray, gripper: Gripper, params: dict,
                   n_clusters: int, rng: np.random.Generator) -> dict:
    """Cluster grasps and choose representatives.

    Parameters
    ----------
    poses : (n, 4, 4) float64 ``object_from_gripper``
    widths : (n,) float64

    Returns
    -------
    dict with labels (n,) int32, representatives (k,) int64 (indices into the input, one per label,
    in label order), method ("exact" | "two-level" | "all"), blocks (number of exact sub-problems)
    """
    n = len(poses)
    if n == 0:
        return {"labels": np.zeros(0, np.int32), "representatives": np.zeros(0, np.int64),
                "method": "none", "blocks": 0}
    t, q = grasp_points_quats(poses, widths, gripper, params["translation_point"])
    q *= np.where(q[:, 3:4] < 0, -1.0, 1.0)  # one sign per rotation, for the canonical order
    canon = np.lexsort(np.round(np.concatenate([t, q], axis=1), 9).T[::-1])
    t, q = t[canon], q[canon]
    s, sym, method = params["rotation_scale"], params["symmetric"], params["linkage"]
    if n <= n_clusters:
        labels_c, how, blocks = np.arange(n, dtype=np.int32), "all", 0
    elif n <= params["exact_max"]:
        labels_c, how, blocks = exact_labels(t, q, n_clusters, method, s, sym), "exact", 1
    else:
        parts = split_blocks(embed(t, q, s, sym), params["exact_max"], rng)
        ks = allocate(np.array([len(b) for b in parts]), n_clusters)
        labels_c = np.zeros(n, dtype=np.int64)
        offset = 0
        for b, k in zip(parts, ks):
            labels_c[b] = exact_labels(t[b], q[b], int(k), method, s, sym) + offset
            offset += int(k)
        labels_c, _ = _renumber(labels_c)
        how, blocks = "two-level", len(parts)
    n_labels = int(labels_c.max()) + 1
    reps_c = medoids(t, q, labels_c, n_labels, s, sym)
    labels = np.empty(n, dtype=np.int32)
    labels[canon] = labels_c
    return {"labels": labels, "representatives": canon[reps_c].astype(np.int64), "method": how,
            "blocks": blocks}


def coverage(poses, widths, gripper, params, representatives: np.ndarray, chunk: int = 2048) -> dict:
    """Distance from every grasp to its nearest representative: max (covering radius) and mean."""
    t, q = grasp_points_quats(poses, widths, gripper, params["translation_point"])
    best = np.full(len(t), np.inf)
    for s in range(0, len(representatives), chunk):
        d = distances_to(t, q, representatives[s:s + chunk], params["rotation_scale"], params["symmetric"])
        best = np.minimum(best, d.min(axis=0))
    return {"max": float(best.max()) if len(best) else 0.0, "mean": float(best.mean()) if len(best) else 0.0}


def n_clusters_for(params: dict, gripper_name: str) -> int:
    return int(params["n_clusters"].get(gripper_name, params["default_n_clusters"]))


def cluster_stage_arrays(poses, widths, gripper: Gripper, params: dict,
                         rng: np.random.Generator) -> tuple[dict[str, Array], dict]:
    """The cluster stage: arrays for clusters.zarr and the record."""
    k = n_clusters_for(params, gripper.name)
    res = cluster_grasps(poses, widths, gripper, params, k, rng)
    reps = res["representatives"]
    sizes = np.bincount(res["labels"], minlength=len(reps)).astype(np.int64) if len(reps) else np.zeros(0, np.int64)
    cov = coverage(poses, widths, gripper, params, reps) if len(reps) else {"max": 0.0, "mean": 0.0}
    arrays = {
        "labels": Array(res["labels"], ("grasp",), None,
                        {"description": "cluster of each collision-free grasp"}),
        "representatives": Array(reps, ("cluster",), None,
                                 {"description": "index into collision_free.zarr of each cluster's medoid"}),
        "cluster_size": Array(sizes, ("cluster",)),
    }
    record = {"grasps": int(len(poses)), "clusters_asked": k, "clusters": int(len(reps)),
              "method": res["method"], "blocks": res["blocks"], "linkage": params["linkage"],
              "distance": ("||t1 - t2|| + rotation_scale * arccos(|q1.q2|)"
                           + (", min over g2 and g2 Rz(pi)" if params["symmetric"] else "")),
              "translation_point": params["translation_point"], "rotation_scale_m_per_rad": params["rotation_scale"],
              "distance_to_representative": cov}
    return arrays, record
