# Helpers shared by the rules: the object list, the gripper list, parameters as JSON.
import json
import os

from graspfactory import __version__ as GF_VERSION
from graspfactory.objects import read_manifest

wildcard_constraints:
    object=r"[A-Za-z0-9][A-Za-z0-9_.\-]*",
    gripper=r"[A-Za-z0-9_]+",

OBJECTS = {e.object_id: e for e in read_manifest(config["manifest"])}
GRIPPERS = list(config["grippers"])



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


def dataset_inputs(wildcards):
    """Every per-object artifact the merge reads, for one gripper (rejected objects included)."""
    objs = sorted(OBJECTS)
    per_object = expand("results/objects/{object}/{stage}.zarr", object=objs, stage=["import", "repair", "decimate"])
    per_grasp = expand("results/grasps/{gripper}/{object}/{stage}.zarr", gripper=wildcards.gripper, object=objs,
                       stage=["candidates", "collision_free", "clusters", "eval"])
    return per_object + per_grasp
