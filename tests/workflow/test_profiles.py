"""Cluster profiles parse and plan the whole DAG (no cluster needed for a dry run)."""

from __future__ import annotations

import re
import shutil
import subprocess

import yaml

from conftest import REPO
from test_workflow import ENV, SNAKEMAKE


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


def test_slurm_dry_run_plans_the_whole_dag_in_object_groups(tmp_path):
    # a fresh working directory, so every job is planned
    (tmp_path / "config.yaml").write_text(yaml.safe_dump({
        "manifest": str(REPO / "data/objects/manifest.tsv"), "gripper_dir": str(REPO / "data/grippers")}))
    p = subprocess.run(SNAKEMAKE + ["--profile", str(REPO / "profiles/slurm"), "-n", "--directory", str(tmp_path)],
                       cwd=tmp_path, env=ENV, capture_output=True, text=True)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    check_plan(out)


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
