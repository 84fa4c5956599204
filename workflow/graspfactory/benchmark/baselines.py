"""Baseline generators for ``graspfactory benchmark`` (entry points of the generator signature).

``graspfactory.benchmark.baselines:prior``, the floor: the sampler's prior, collision-free
antipodal candidates drawn at random, no simulation. What a grasp generator adds over it is what it
learned beyond "antipodal and not in the part".
"""

from __future__ import annotations

import numpy as np

from .. import seeds
from ..grippers import Gripper
from .metrics import collides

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
    kept_poses, kept_widths, total = [], [], 0
    for _ in range(MAX_ROUNDS):
        a, _ = sample_grasps({"repaired": mesh}, gripper, settings["sample"], {"repaired": rng})
        free = ~collides(mesh, gripper, a["object_from_gripper"], a["width"], settings["collide"])
        kept_poses.append(a["object_from_gripper"][free])
        kept_widths.append(a["width"][free])
        total += int(free.sum())
        if total >= n:
            break
    poses, widths = np.concatenate(kept_poses), np.concatenate(kept_widths)
    pick = rng.choice(len(poses), size=min(int(n), len(poses)), replace=False)
    return poses[pick], widths[pick]
