# The benchmark's parts: 240 generated industrial parts (12 families x 20, 5 designs of 4 near-copy
# variants each), split by design so that no test part has a near-copy in training, and the
# grasp-generator benchmark on them: the learned baseline trained on the train split, the three
# baselines scored on the test split, their table in results/benchmark/franka_panda/table.md
# (docs/benchmark.md). Nothing is downloaded and nothing outside this checkout is read. Two
# commands, from the repository root:
#
#   graspfactory make-parts --out data/parts --per-family 20 --seed 0
#   snakemake --cores all --configfile config.benchmark.yaml
#
# Everything not set here is config.yaml's (Snakemake reads it first) or the schema's default.
# docs/parts.md describes the families, their ranges and the group split.
#
# Time on 2 cores, SAPIEN engine (evaluate.engine's default), the Franka Panda only: an ESTIMATE,
# about 85 minutes for the dataset, 130 with the benchmark. Per stage, each job's wall time and the
# stage's share of 2 cores for 240 parts:
#   import_object   ~2 s per part        ~4 min
#   repair          ~2 s                 ~4 min    (the parts are closed manifolds: kept as they are)
#   decimate        ~2 s                 ~4 min
#   decompose       ~7 s (3 to 20 s)     ~15 min   (CoACD; wheels with lightening holes the most)
#   sample          ~2 s                 ~4 min    (500 points)
#   collide         ~4 s                 ~8 min
#   cluster         ~4 s                 ~8 min
#   evaluate        ~16 s                ~33 min   (8 grasps x 5 trials, plus the recordings)
#   split, merge, stats, report          ~5 min    (once, over all parts)
#   train           ~70 s per model      ~3 min    (2 seeds x 2,000 steps, one core each)
#   benchmark       3 jobs               ~45 min   (44 test parts x 2 seeds x 10 grasps x 5 trials per
#                                                   baseline, ~0.3 CPU-s a trial as in evaluate, and
#                                                   each job decomposes the test parts again, ~7 s each)
# In all about 130 minutes, an estimate from the per-job costs above and not yet one measured run.
# How it was made: each stage run one by one with `graspfactory stage <name>`, as the rules run
# them, on four generated parts (wheel_000_00, bracket_000_00, joint_000_00, nut_000_00 at seed 0)
# at these settings, on this project's 2-core machine while another bench ran; then scaled by how
# much slower that machine was at that time than in the committed default run: the same stages on
# three default objects (wheel, hanger, strut, at config.yaml's settings) against the per-job times
# of bench/results/throughput.json (0.66 to 0.94 by stage; cluster, whose time follows the part
# more than the machine, unscaled). Adding robotiq_2f85 to grippers runs sample, collide, cluster
# and evaluate once more per part: about 50 minutes more.
seed: 0
manifest: data/parts/manifest.tsv      # where make-parts writes (git-ignored)
grippers: [franka_panda]
gripper_dir: data/grippers

sample:
  points: 500             # half of config.yaml's 1000: about half the candidates (1.5k to 5k collision-free per part)

evaluate:
  max_grasps: {franka_panda: 8}        # 8 representatives per part, each K = 5 trials: ~1,900 labelled grasps
  robust: {trials: 5, threshold: 0.5}

split:
  # by group (the manifest's group: one design and its variants); with 60 groups the counts are
  # drawn, not exact: at seed 0, 160 / 36 / 44 parts, the test split holding 11 of the 12 families
  fractions: {train: 0.7, val: 0.1, test: 0.2}

benchmark:
  baselines: [prior, retrieval, learned]   # the sampler's prior (the floor), retrieval, the learned generator
  grasps: 10              # per test part and seed (the paper's 100 would make the benchmark jobs about five hours)
  seeds: [0, 1]
