# SLURM partitions for the plugin's partition selection (slurm-partition-config in config.yaml):
# rename the two to your cluster's (`sinfo -s` lists them). The plugin sends a job that asks for a
# GPU (evaluate with evaluate.engine: mjx) only to a partition whose max_gpu covers it, and every
# other job to the partition it fits best, where a GPU partition loses 1 from its score for a job
# without a GPU. If the GPU nodes are in the same partition as the CPU nodes, list that partition
# alone, with its max_gpu.
#
# Limits (max_runtime in minutes, max_mem_mb, max_threads, max_cpus_per_task, ...) are optional. A
# partition with a limit a job exceeds is never chosen for it; within the limits, each limit adds the
# job's share of it to the score, so give the CPU partition the limits you give the GPU one, or a
# CPU job may score higher on the GPU partition than the penalty of 1.
partitions:
  CHANGE_ME: {}
  CHANGE_ME_GPU:
    max_gpu: 1                # GPUs a job may ask for there (evaluate asks for 1)
