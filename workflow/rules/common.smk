# Helpers shared by the rules: the object list, the gripper list, parameters as JSON.
import json
import os

from graspfactory import __version__ as GF_VERSION
from graspfactory.objects import read_manifest
from graspfactory.physics.engines import job_resources

wildcard_constraints:
    object=r"[A-Za-z0-9][A-Za-z0-9_.\-]*",
    gripper=r"[A-Za-z0-9_]+",

OBJECTS = {e.object_id: e for e in read_manifest(config["manifest"])}
GRIPPERS = list(config["grippers"])

# Where evaluate runs. mjx steps many simulations as one batch on a GPU, so its evaluate jobs ask
# for one with Snakemake's `gpu` resource, which the SLURM executor turns into --gpus and the
# Kubernetes executor into an nvidia.com/gpu request; sapien and mujoco run on CPUs, and so does mjx
# pinned to JAX's CPU backend (evaluate.mjx.device: cpu): those name no GPU at all (not even gpu=0:
# the Kubernetes executor takes any `gpu` key for a GPU pod). A local run needs no --resources for
# it, since Snakemake limits only the resources its command line gives (README, "Running evaluation
# where the GPUs are").
# What each engine asks for is the engines package's (graspfactory.physics.engines.JOBS).
EVALUATE_THREADS, EVALUATE_GPU = job_resources(config["evaluate"])



def section_json(section):
    return json.dumps(config[section], sort_keys=True)


def object_source(wildcards):
    """The object's mesh file, relative to the working directory when it lies inside it, so that a
    storage plugin (the Kubernetes profile) maps it under its prefix like every other file."""
    path = OBJECTS[wildcards.object].path
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


def gripper_spec(wildcards):
    return os.path.join(config["gripper_dir"], wildcards.gripper, "gripper.yaml")


# The benchmark (rules/benchmark.smk): config["benchmark"], the baselines to score, their generators
BENCHMARK = config["benchmark"]
BASELINES = list(BENCHMARK["baselines"])
BENCHMARK_SEEDS = " ".join(str(s) for s in BENCHMARK["seeds"])
#: each baseline's generator: an entry point of the package, or the trained model's
BASELINE_ENTRY = {"prior": "graspfactory.benchmark.baselines:prior",
                  "retrieval": "graspfactory.benchmark.baselines:retrieval"}


def benchmark_inputs(wildcards):
    """The dataset and gripper a baseline is scored on, and the learned one's trained model."""
    inputs = {"store": f"results/dataset/{wildcards.gripper}.zarr", "spec": gripper_spec(wildcards)}
    if wildcards.baseline == "learned":
        inputs["model"] = f"results/benchmark/{wildcards.gripper}/model"
    return inputs


def benchmark_generator(wildcards, input):
    return f"{input.model}/generator.py:generate" if wildcards.baseline == "learned" else BASELINE_ENTRY[wildcards.baseline]
