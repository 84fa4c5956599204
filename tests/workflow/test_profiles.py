"""Cluster profiles parse and plan the whole DAG (no cluster needed for a dry run)."""

from __future__ import annotations

import logging
import re
import shutil
import subprocess

import pytest
import yaml

from conftest import ENV, REPO, SNAKEMAKE


def test_every_profile_is_valid_yaml():
    profiles = sorted((REPO / "profiles").glob("*/config.yaml"))
    assert {p.parent.name for p in profiles} >= {"default", "slurm", "kubernetes"}
    for p in profiles:
        assert isinstance(yaml.safe_load(p.read_text()), dict), p


EXPECTED = {"import_object": 13, "repair": 13, "decimate": 13, "decompose": 13, "sample": 26, "collide": 26,
            "cluster": 26, "evaluate": 26, "report": 1, "split": 1, "merge": 2, "stats": 2}


def check_plan(out: str) -> None:
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", out, flags=re.M))
    for rule, n in EXPECTED.items():
        assert int(counts.get(rule, -1)) == n, (rule, counts)
    assert "per_object" in out  # light stages are grouped per object


def planned_jobs(out: str) -> list[tuple[str, dict[str, str], int]]:
    """(rule, resources, threads) of every job a dry run lists, the members of group jobs included."""
    jobs, rule, threads = [], None, 1
    for line in out.splitlines():
        if m := re.match(r"\s*(?:local)?rule (\w+):$", line):
            rule, threads = m.group(1), 1
        elif (m := re.match(r"\s*threads: (\d+)$", line)) and rule:
            threads = int(m.group(1))
        elif (m := re.match(r"\s*resources: (.*)$", line)) and rule:
            jobs.append((rule, dict(kv.split("=", 1) for kv in m.group(1).split(", ")), threads))
            rule = None
    return jobs


def slurm_dry_run(wd, config: dict) -> str:
    # a fresh working directory, so every job is planned
    (wd / "config.yaml").write_text(yaml.safe_dump({
        "manifest": str(REPO / "data/objects/manifest.tsv"), "gripper_dir": str(REPO / "data/grippers"), **config}))
    p = subprocess.run(SNAKEMAKE + ["--profile", str(REPO / "profiles/slurm"), "-n", "--directory", str(wd)],
                       cwd=wd, env=ENV, capture_output=True, text=True)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    return out


@pytest.mark.slow  # a dry run of the default objects' whole DAG: 12 to 21 s on 2 cores
@pytest.mark.workflow  # a Snakemake dry run of the default objects
def test_slurm_dry_run_plans_the_whole_dag_in_object_groups(tmp_path):
    out = slurm_dry_run(tmp_path, {})
    check_plan(out)
    jobs = planned_jobs(out)
    assert len(jobs) == sum(EXPECTED.values()) + 1  # and the target rule, all
    # the default engine (sapien) runs on CPUs: no job names a GPU
    assert not [(rule, res) for rule, res, _ in jobs if "gpu" in res or "gpu_model" in res or "gres" in res]


class Resources(dict):
    """A job's resources as the SLURM plugin reads them: .get(name) and .name."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


class PlannedJob:
    """What the SLURM plugin reads of a job to submit it: its name, threads and resources."""

    def __init__(self, rule: str, resources: dict[str, str], threads: int):
        self.name, self.threads = rule, threads
        self.resources = Resources({k: int(v) if v.isdigit() else v for k, v in resources.items()})


@pytest.mark.slow  # a dry run of the default objects' whole DAG: 12 to 21 s on 2 cores
@pytest.mark.workflow  # a Snakemake dry run of the default objects
@pytest.mark.parametrize("mjx, on_gpu", [({}, True), ({"device": "cpu"}, False)], ids=["mjx", "mjx-on-cpu"])
def test_slurm_puts_evaluate_on_the_gpu_partition_with_mjx_and_everything_else_on_cpus(tmp_path, mjx, on_gpu):
    """With evaluate.engine: mjx (on JAX's default device, a GPU where there is one) each evaluate job
    asks for one GPU, which the plugin submits as --gpus=1, and no other job does; the plugin's
    partition selection, from the profile's partitions.yaml, then sends evaluate to the GPU partition
    and every other job to the CPU one. mjx pinned to the CPU asks for no GPU."""
    from snakemake_executor_plugin_slurm.partitions import get_best_partition, read_partition_file
    from snakemake_executor_plugin_slurm.utils import set_gres_string

    out = slurm_dry_run(tmp_path, {"evaluate": {"engine": "mjx", "mjx": mjx}})
    check_plan(out)
    jobs = [PlannedJob(*job) for job in planned_jobs(out)]
    evaluate = [j for j in jobs if j.name == "evaluate"]
    assert len(evaluate) == EXPECTED["evaluate"]
    for j in jobs:
        gpu = on_gpu and j.name == "evaluate"
        assert (j.resources.get("gpu") == 1) if gpu else ("gpu" not in j.resources), (j.name, j.resources)
        assert "gres" not in j.resources and "gpu_model" not in j.resources
        assert set_gres_string(j) == (" --gpus=1" if gpu else ""), j.name
    partitions = read_partition_file(REPO / "profiles/slurm/partitions.yaml")
    log = logging.getLogger("slurm-partitions")
    chosen = {(j.name, get_best_partition(partitions, j, log)) for j in jobs}
    gpu_rules = {"evaluate"} if on_gpu else set()
    assert chosen == {(r, "CHANGE_ME_GPU" if r in gpu_rules else "CHANGE_ME") for r in {j.name for j in jobs}}


def test_kubernetes_profile_names_the_gpu_maker_for_evaluate():
    """The Kubernetes plugin refuses a job with a `gpu` resource but no gpu_manufacturer, and reads
    gpu_manufacturer only beside a `gpu`: the profile sets it for evaluate, for the mjx engine."""
    profile = yaml.safe_load((REPO / "profiles/kubernetes/config.yaml").read_text())
    assert profile["set-resources"]["evaluate"]["gpu_manufacturer"] in ("nvidia", "amd")
    assert all("gpu" not in res for res in profile["set-resources"].values())
    assert "gpu" not in profile.get("default-resources", {})


@pytest.mark.slow  # a dry run of the default objects' whole DAG: 12 to 21 s on 2 cores
@pytest.mark.workflow  # a Snakemake dry run of the default objects
def test_kubernetes_dry_run_plans_the_whole_dag_through_storage(tmp_path):
    """Pods share no file system: every file goes through the fs storage plugin under its prefix
    (here a folder standing for the persistent volume), the objects and grippers included."""
    wd, storage = tmp_path / "wd", tmp_path / "volume"
    for d in (wd, storage):
        shutil.copytree(REPO / "data", d / "data")
    (wd / "config.yaml").write_text(yaml.safe_dump({"manifest": "data/objects/manifest.tsv",
                                                    "gripper_dir": "data/grippers"}))
    p = subprocess.run(SNAKEMAKE + ["--profile", str(REPO / "profiles/kubernetes"), "-n", "--directory", str(wd),
                                    "--default-storage-prefix", str(storage)],
                       cwd=wd, env=ENV, capture_output=True, text=True)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    check_plan(out)
    assert f"{storage}/results/dataset/franka_panda.zarr (send to storage)" in out
    assert f"{storage}/data/objects/axle.stl (retrieve from storage)" in out
