# SLURM (snakemake-executor-plugin-slurm): pip install -e ".[cluster]", then
#   snakemake --profile profiles/slurm --configfile my.yaml
# What to set for your cluster (docs/cluster.md, "SLURM"). The tests run a copy of this profile on
# a real one-node SLURM with exactly these edits (tests/conftest.py, small_node_profile):
#   1. the account: slurm_account below, or `slurm-no-account: true` where the cluster has none;
#   2. the partitions, in partitions.yaml;
#   3. the status command (slurm-status-command below): squeue where accounting is off;
#   4. on nodes with fewer CPUs than set-threads asks for (8), evaluate's and merge's threads and
#      cpus_per_task, and group-components to fit the node (below).
executor: slurm
jobs: 200                     # jobs in the queue at once
keep-going: true              # one failing object never stops the others
rerun-incomplete: true
# How Snakemake learns that a job has ended. `sacct` asks SLURM's accounting database: right where
# the cluster runs slurmdbd (`sacct -X` lists your recent jobs). Where accounting is off
# (`scontrol show config` says AccountingStorageType = accounting_storage/none), sacct knows no job
# and Snakemake waits forever after SLURM has run them all: set `squeue` there. squeue sees a job for
# MinJobAge seconds after it ends (300 by default; `scontrol show config | grep MinJobAge`), and the
# plugin falls back to sacct where MinJobAge is under 3 x slurm-init-seconds-before-status-checks
# (40 s by default), so MinJobAge must be at least 120 s for squeue.
slurm-status-command: sacct
latency-wait: 60              # shared file systems are slow to show new files
printshellcmds: false
default-resources:
  slurm_account: "CHANGE_ME"
  mem_mb: 2000
  runtime: 30                 # minutes
# Partitions: the plugin picks one per job from partitions.yaml. A job that asks for a GPU (evaluate
# with evaluate.engine: mjx, whose rule sets Snakemake's `gpu` resource; the plugin submits it with
# --gpus=1) can only go to a partition with max_gpu > 0; every other job goes to the CPU partition.
# The GPU request is the rule's, not this profile's: a profile cannot see the config, and a `gpu`
# here would put evaluate on a GPU whatever the engine. A slurm_partition in default-resources or
# set-resources would override the choice for the jobs it covers.
slurm-partition-config: partitions.yaml
# Heavier stages: evaluation gets 8 cores per job (worker processes, one scene per grasp). These
# apply whatever the engine (the profile cannot see it): on mjx too, evaluate has 8 CPUs beside its GPU.
set-threads:
  evaluate: 8
  merge: 8
set-resources:
  decompose: {mem_mb: 4000, runtime: 60}
  cluster: {mem_mb: 8000, runtime: 30}
  evaluate: {mem_mb: 8000, runtime: 240, cpus_per_task: 8}
  merge: {mem_mb: 16000, runtime: 600, cpus_per_task: 8}   # one job per gripper, reads every object
# One job per object for the light per-object stages, instead of 7 tiny jobs per object and
# gripper: the mesh stages and the grasp stages of one object (both grippers) run as one group
# job, and group-components objects go into one submission. A group job runs its members one after
# another on one CPU, about 32 CPU-seconds per default object (bench/results/throughput.json: the
# stages import to cluster, both grippers), so 20 objects make a job of about 11 minutes: few enough submissions
# for the scheduler, short enough to start soon in a busy queue. On a small cluster (few nodes, short
# queue) use fewer: 1 runs one object per job, as many at once as the nodes have CPUs.
groups:
  import_object: per_object
  repair: per_object
  decimate: per_object
  decompose: per_object
  sample: per_object
  collide: per_object
  cluster: per_object
group-components:
  per_object: 20
