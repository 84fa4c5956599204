# Kubernetes (snakemake-executor-plugin-kubernetes): pip install -e ".[cluster]", then
#   snakemake --profile profiles/kubernetes --configfile my.yaml
#
# Kubernetes pods share no file system with the submitting machine, so every input and output
# goes through a storage plugin. This profile uses snakemake-storage-plugin-fs on a persistent
# volume mounted at the same path in the pods and on the submit host: put your manifest, meshes
# and data/grippers/ under the prefix (relative paths as in config.yaml), and results/ appears
# there. For S3 or GCS, swap the two storage lines for that plugin's provider and prefix.
executor: kubernetes
jobs: 200
keep-going: true               # one failing object never stops the others
rerun-incomplete: true
latency-wait: 60
kubernetes-namespace: "CHANGE_ME"
kubernetes-persistent-volumes: ["CHANGE_ME-pvc:/data/graspfactory"]   # <claim name>:<mount path>
default-storage-provider: fs
default-storage-prefix: /data/graspfactory
# An image with graspfactory installed (pip install . on python:3.11, or conda from
# envs/graspfactory.yaml); the executor's default image has only Snakemake.
container-image: "CHANGE_ME/graspfactory:0.2.0"
default-resources:
  mem_mb: 2000
  runtime: 30                  # minutes
# Evaluation gets 8 cores per job (SAPIEN runs one scene per grasp in worker processes), whatever
# the engine: a profile cannot see the config. With evaluate.engine: mjx the evaluate rule also
# sets Snakemake's `gpu` resource; the executor then requests that many nvidia.com/gpu (amd.com/gpu
# with gpu_manufacturer: amd) and tolerates the taint nvidia.com/gpu=present:NoSchedule. It refuses
# a `gpu` without gpu_manufacturer and reads gpu_manufacturer only beside a `gpu`, so the other
# engines' pods stay CPU pods, kept off the GPU nodes where those carry that taint. For mjx the
# image must hold JAX's CUDA build.
set-threads:
  evaluate: 8
  merge: 8
set-resources:
  decompose: {mem_mb: 4000, runtime: 60}
  cluster: {mem_mb: 8000, runtime: 30}
  evaluate: {mem_mb: 8000, runtime: 240, gpu_manufacturer: nvidia}   # nvidia or amd
  merge: {mem_mb: 16000, runtime: 600}
# One pod per group of objects for the light per-object stages (as in the SLURM profile).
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
