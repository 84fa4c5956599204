# SLURM (snakemake-executor-plugin-slurm): pip install -e ".[cluster]", then
#   snakemake --profile profiles/slurm --configfile my.yaml
# Set your account and partition below (or with --default-resources on the command line).
executor: slurm
jobs: 200                     # jobs in the queue at once
keep-going: true              # one failing object never stops the others
rerun-incomplete: true
latency-wait: 60              # shared file systems are slow to show new files
printshellcmds: false
default-resources:
  slurm_account: "CHANGE_ME"
  slurm_partition: "CHANGE_ME"
  mem_mb: 2000
  runtime: 30                 # minutes
# Heavier stages: evaluation gets 8 cores per job (worker processes, one scene per grasp).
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
