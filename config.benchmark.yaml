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
# Time on 2 cores, SAPIEN engine (evaluate.engine's default), the Franka Panda only: measured, per
# rule, in docs/parts.md (bench/results/benchmark_run.json, from one run of this config). Adding
# robotiq_2f85 to grippers runs sample, collide, cluster, evaluate and the benchmark once more.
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
