# graspfactory: CAD meshes -> simulated 6-DoF parallel-jaw grasps (the GraspFactory method).
#
#   snakemake --cores all                      # every object of config["manifest"], every gripper
#   snakemake --cores all --configfile my.yaml # your own objects (see README)
#
# Path grammar (one new output per object and stage; stores are never modified downstream):
#   results/objects/{object}/{stage}.zarr              import, repair, decimate
#   results/grasps/{gripper}/{object}/{stage}.zarr     candidates, collision_free, clusters
#   results/logs/{rule}/[{gripper}/]{object}.log
#   results/benchmarks/{rule}/[{gripper}/]{object}.tsv
#   results/report/objects.tsv                         status of every object, rejections with reasons
#   results/dataset/split.tsv, split/{split}.txt       train / val / test by object
#   results/dataset/{gripper}.zarr (+ .manifest.json)  the merged dataset and its artifact hashes
#   results/dataset/stats/{gripper}/                   per-object table, summary, plots (also in --report)
#   results/benchmark/{gripper}/{baseline}/, table.md  with config["benchmark"]["baselines"]: the scores

from snakemake.utils import min_version

from graspfactory.config import CONFIG_SCHEMA, validate

min_version("9.0")


configfile: "config.yaml"


# The package's validator (the schema as package data, libyaml, defaults filled in place, a
# one-line error naming the key): every job and every SLURM job step parses this file again.
validate(config, CONFIG_SCHEMA, "config")


include: "workflow/rules/common.smk"
include: "workflow/rules/mesh.smk"
include: "workflow/rules/grasps.smk"
include: "workflow/rules/dataset.smk"
include: "workflow/rules/benchmark.smk"


report: "workflow/report/workflow.rst"


rule all:
    input:
        "results/report/objects.tsv",
        "results/dataset/split.tsv",
        expand("results/dataset/{gripper}.zarr", gripper=GRIPPERS),
        expand("results/dataset/stats/{gripper}/summary.json", gripper=GRIPPERS),
        # the benchmark's tables, where config["benchmark"]["baselines"] names any
        expand("results/benchmark/{gripper}/table.md", gripper=GRIPPERS if BASELINES else []),
    default_target: True
