# The paper's evaluation counts: 2000 grasps per object for the Franka Panda, 5000 for the 2F-85
# (Section 3.3). Everything else as config.yaml. Use: snakemake --cores all --configfile config.paper.yaml
# Cost on this project's 2-core machine: see README ("What the paper's counts cost").
seed: 0
manifest: data/objects/manifest.tsv
grippers: [franka_panda, robotiq_2f85]
cluster:
  n_clusters: {franka_panda: 2000, robotiq_2f85: 5000}
evaluate:
  max_grasps: {franka_panda: 2000, robotiq_2f85: 5000}
  robust: {trials: 5}     # K, as config.yaml: 5 simulations per grasp (README: what the paper's counts cost)
  # engine: mujoco        # 2.2x SAPIEN's trials per CPU second over whole jobs here (README: Engines; per-engine projection
  #                       # in "Throughput and the paper's scale"); mjx where the nodes have GPUs
