"""The benchmark's metrics, each written once: the Wilson interval of a success rate, whether a
prediction collides with the part, coverage of the dataset's successful grasps, and the earth
mover's distance between two grasp sets in the clustering stage's SE(3) metric.

The SE(3) pieces are the clustering stage's own (:mod:`graspfactory.grasps.cluster`): the TCP and
quaternions of :func:`~graspfactory.grasps.cluster.grasp_points_quats`, the rotation term of
:func:`~graspfactory.grasps.cluster.rotation_dots` (with the half turn about the approach for a
symmetric gripper) and the distance of :func:`~graspfactory.grasps.cluster.cross_distances`.
"""

from __future__ import annotations

import math

import numpy as np

from ..grasps.cluster import cross_distances, grasp_points_quats, rotation_dots
from ..grippers import Gripper

#: z of a two-sided 95% normal interval: ``scipy.stats.norm.ppf(0.975)``
Z95 = 1.959963984540054
#: m: a dataset grasp is covered by a prediction whose TCP lies within this distance of its TCP
#: (the benchmark's definition in issue 32, a stated choice)
COVERAGE_DISTANCE = 0.02
#: degrees: ... and whose orientation lies within this geodesic angle of its (likewise)
COVERAGE_ANGLE_DEG = 30.0
#: reference grasps compared at once in :func:`coverage` (bounded memory for large sets)
_CHUNK = 1024


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float] | None:
    """The Wilson score interval of a binomial proportion (Wilson 1927): ``successes`` of ``n``
    trials, at the two-sided level of ``z`` (95% by default). Unlike the normal approximation it
    stays inside [0, 1] and is not empty at 0 or n successes. None for ``n == 0``.

    ``(p + z^2 / 2n -+ z sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n)``, ``p = successes / n``.
    """
    n = int(n)
    if n <= 0:
        return None
    k = int(successes)
    if not 0 <= k <= n:
        raise ValueError(f"{k} successes of {n} trials")
    p = k / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # exact at the ends (the formula gives them up to round-off)
    return (0.0 if k == 0 else max(0.0, centre - half), 1.0 if k == n else min(1.0, centre + half))


def collides(mesh, gripper: Gripper, poses: np.ndarray, widths: np.ndarray, collide_params: dict) -> np.ndarray:
    """(n,) bool: the prediction collides with the part, by the collide stage's own check
    (:func:`graspfactory.grasps.collide.collide` at the dataset's ``collide.clearance``) and the
    approach check where the dataset's ``collide.approach`` is on
    (:func:`~graspfactory.grasps.collide.blocked_on_approach`: the hand meets the part on its way in).

    Parameters
    ----------
    mesh : trimesh.Trimesh, the dataset's repaired mesh (m)
    poses : (n, 4, 4) float64 ``object_from_gripper``
    widths : (n,) float64 openings (m)
    """
    from ..grasps.collide import blocked_on_approach, collide  # python-fcl, which the metrics need only here

    poses, widths = np.asarray(poses, np.float64), np.asarray(widths, np.float64)
    clearance = float(collide_params["clearance"])
    out = collide(mesh, gripper, poses, widths, clearance)[0] != 0
    if collide_params.get("approach", False):
        free = np.flatnonzero(~out)
        out[free] = blocked_on_approach(mesh, gripper, poses[free], widths[free], clearance)
    return out


def coverage(reference_poses: np.ndarray, reference_widths: np.ndarray, predicted_poses: np.ndarray,
             predicted_widths: np.ndarray, gripper: Gripper, distance: float = COVERAGE_DISTANCE,
             angle_deg: float = COVERAGE_ANGLE_DEG) -> tuple[float | None, int]:
    """The share of the reference grasps (the dataset's successful ones) that some prediction (the
    successful ones) covers: its TCP within ``distance`` (m) of the reference's TCP and its
    orientation within ``angle_deg`` of the reference's, the geodesic angle ``2 arccos |q1.q2|``,
    taking the smaller over the prediction and the prediction turned half a turn about its
    approach where the gripper's spec declares it symmetric (``symmetric``).

    Parameters
    ----------
    reference_poses : (m, 4, 4) float64 ``object_from_gripper``
    reference_widths : (m,) float64 (m): the TCP depends on it for a four-bar hand
    predicted_poses : (k, 4, 4) float64
    predicted_widths : (k,) float64

    Returns
    -------
    coverage : float in [0, 1], or None where there is no reference grasp
    covered : how many reference grasps are covered
    """
    m = len(reference_poses)
    if m == 0:
        return None, 0
    if len(predicted_poses) == 0:
        return 0.0, 0
    tr, qr = grasp_points_quats(np.asarray(reference_poses, np.float64), np.asarray(reference_widths, np.float64),
                                gripper, "tcp")
    tp, qp = grasp_points_quats(np.asarray(predicted_poses, np.float64), np.asarray(predicted_widths, np.float64),
                                gripper, "tcp")
    covered = np.zeros(m, bool)
    max_angle = np.radians(angle_deg)
    for s in range(0, m, _CHUNK):
        e = min(s + _CHUNK, m)
        near = np.linalg.norm(tr[s:e, None, :] - tp[None, :, :], axis=2) <= distance
        turned = 2.0 * np.arccos(rotation_dots(qr[s:e], qp, gripper.symmetric)) <= max_angle
        covered[s:e] = np.any(near & turned, axis=1)
    return float(covered.mean()), int(covered.sum())


def emd(poses_a: np.ndarray, widths_a: np.ndarray, poses_b: np.ndarray, widths_b: np.ndarray, gripper: Gripper,
        cluster_params: dict, rng: np.random.Generator) -> tuple[float | None, int]:
    """The earth mover's distance between two grasp sets in the clustering stage's metric
    (``cluster.translation_point``, ``rotation_scale`` metres per radian, ``symmetric``; paper
    equation 1): both sets cut to the smaller one's size s by a seeded random subset of each, then
    the mean cost of the exact least-cost one-to-one matching of the two (``scipy.optimize.
    linear_sum_assignment``), in metres. For equal-size sets of equal weights this matching is the
    earth mover's distance exactly.

    Returns (the distance, or None where either set is empty; s, the pairs matched).
    """
    from scipy.optimize import linear_sum_assignment

    s = min(len(poses_a), len(poses_b))
    if s == 0:
        return None, 0
    ia = np.sort(rng.choice(len(poses_a), size=s, replace=False))
    ib = np.sort(rng.choice(len(poses_b), size=s, replace=False))
    point = cluster_params["translation_point"]
    ta, qa = grasp_points_quats(np.asarray(poses_a, np.float64)[ia], np.asarray(widths_a, np.float64)[ia], gripper, point)
    tb, qb = grasp_points_quats(np.asarray(poses_b, np.float64)[ib], np.asarray(widths_b, np.float64)[ib], gripper, point)
    cost = cross_distances(ta, qa, tb, qb, float(cluster_params["rotation_scale"]), bool(cluster_params["symmetric"]))
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].mean()), int(s)
