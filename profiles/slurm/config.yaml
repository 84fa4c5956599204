# SLURM (snakemake-executor-plugin-slurm): pip install -e ".[cluster]", then
#   snakemake --profile profiles/slurm --configfile my.yaml
# Set your account below and your partitions in partitions.yaml (the CPU one and the GPU one).
executor: slurm
jobs: 200                     # jobs in the queue at once
keep-going: true              # one failing object never stops the others
rerun-incomplete: true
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
# job, and 20 objects go into one submission.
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
