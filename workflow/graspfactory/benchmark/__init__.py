"""``graspfactory benchmark``: score any grasp generator on a dataset's objects with the dataset's
own protocol and settings, so that a score is comparable with its labels.

- :mod:`.run`: the command's work (:func:`~.run.run_benchmark`), the dataset's settings, generators
  and predictions folders;
- :mod:`.metrics`: success interval, collision, coverage, earth mover's distance;
- :mod:`.table`: the markdown tables (the paper's ``tab:sim-results`` shape);
- :mod:`.baselines`: generators to compare with (``prior``, the sampler's prior: the floor).

The benchmark reads the dataset (:mod:`graspfactory.dataset`) and reuses the stages' own pieces
(sample, collide, the clustering metric, ``evaluate-grasps``); no stage imports it.
"""

#: grasps scored per object and seed (the paper's 100 per object)
DEFAULT_GRASPS = 100
#: the generator's seeds (the paper's two rounds)
DEFAULT_SEEDS = (0, 1)
#: surface points per object handed to a generator (GraspDataset's default ``n_points``)
DEFAULT_POINTS = 1024
