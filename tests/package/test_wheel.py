"""The package installs: a wheel built from this checkout, installed in a fresh virtual
environment outside the repository (its pinned dependencies hard-linked from the environment the
tests run in, which the README's install resolved from the index, and ``pip check`` holding them
to the wheel's requirements; installed from the index where no hard link can be made), runs
``evaluate-grasps`` on the example the package ships and ``audit`` on its output, with no path
into the checkout anywhere.

The wheel is built the way ``python -m build`` builds one: an sdist first (what MANIFEST.in and
setup.py put in it), then the wheel from the unpacked sdist, so a file the sdist forgets is a
file the installed package misses. Installing downloads the dependencies from the package index
unless pip's cache holds them (about 3.5 minutes with an empty cache on 2 cores), where it has to.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import time
from pathlib import Path

import pytest

from conftest import check_grasp_recording

REPO = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


def _run(cmd, cwd, env, check=True, timeout=1800):
    p = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    if check:
        assert p.returncode == 0, f"{cmd}: exit {p.returncode}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return p


def _inside(path, root) -> bool:
    return Path(path).resolve().is_relative_to(Path(root).resolve())


def _link_dependencies(root: Path) -> bool:
    """Hard links to every distribution installed in this test's environment, except graspfactory
    itself (its editable install: the dist-info, the path hook and its finder), in the fresh
    environment's site-packages (made without pip: pip and setuptools come linked too). The checkout's README install
    has already resolved and installed the same pinned requirements from the index; copying them
    took about 80 of this test's 130 CPU-seconds on 2 cores. False where hard links cannot be made
    (another file system): the caller then installs from the index."""
    src = Path(sysconfig.get_paths()["purelib"])
    dst = Path(sysconfig.get_paths(vars={"base": str(root), "platbase": str(root)})["purelib"])
    if not dst.is_dir():
        return False
    own = ("graspfactory", "__editable__", "_graspfactory")
    present = {p.name.split("-")[0].lower() for p in dst.glob("*.dist-info")}  # venv's pip (and setuptools)
    names = [p for p in sorted(src.iterdir()) if not p.name.startswith(own) and not (dst / p.name).exists()
             and not (p.name.endswith(".dist-info") and p.name.split("-")[0].lower() in present)]
    try:
        for p in names:
            if p.is_dir():
                shutil.copytree(p, dst / p.name, symlinks=True, copy_function=os.link)
            else:
                os.link(p, dst / p.name)
    except OSError:
        shutil.rmtree(root)
        subprocess.run([sys.executable, "-m", "venv", str(root)], check=True)
        return False
    return True


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    """A fresh virtual environment outside the checkout with the built wheel installed."""
    tmp = tmp_path_factory.mktemp("wheel")
    assert not _inside(tmp, REPO)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    dist = tmp / "dist"
    # the sdist is built from the checkout's tracked files alone, as CI's clean clone has them: an
    # egg-info left by an editable install would otherwise hand setuptools an old file list
    # (SOURCES.txt) that hides a file MANIFEST.in forgets
    clean = tmp / "checkout"
    for rel in _run(["git", "ls-files", "-z"], REPO, env).stdout.split("\0"):
        if rel and (REPO / rel).is_file():
            (clean / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / rel, clean / rel)
    _run([sys.executable, "-c", f"from setuptools import build_meta; build_meta.build_sdist({str(dist)!r})"], clean, env)
    (sdist,) = dist.glob("graspfactory-*.tar.gz")
    with tarfile.open(sdist) as t:
        t.extractall(tmp / "src", filter="data")
    (src,) = (tmp / "src").iterdir()
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", dist, src], tmp, env)
    (wheel,) = dist.glob("graspfactory-*.whl")
    root = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", root], tmp, env)  # pip too is linked, or installed below
    t0 = time.perf_counter()
    py = root / "bin" / "python"
    if _link_dependencies(root):
        # the wheel alone, then pip's own check that every requirement it pins is met
        _run([py, "-m", "pip", "install", "-q", "--no-compile", "--no-deps", wheel], tmp, env)
        _run([py, "-m", "pip", "check"], tmp, env)
        how = "its dependencies linked from this environment, pip check passed"
    else:
        # --no-compile: no bytecode for the dependencies' every module (about 16 CPU-seconds of the
        # install on 2 cores); Python compiles what the tests import as it imports it
        _run([py, "-m", "pip", "install", "-q", "--no-compile", wheel], tmp, env)
        how = "with its dependencies from the index or pip's cache"
    print(f"\ninstalled {wheel.name} ({how}) in {time.perf_counter() - t0:.0f} s")
    work = tmp / "work"
    work.mkdir()
    return root, work, dict(env, PATH=f"{root / 'bin'}{os.pathsep}{env.get('PATH', '')}")


def test_the_wheel_runs_evaluate_grasps_and_audit_outside_the_checkout(venv):
    root, work, env = venv
    py, exe = root / "bin" / "python", root / "bin" / "graspfactory"
    probe = _run([py, "-c", "import json, sys, graspfactory\n"
                  "from importlib.resources import files\n"
                  "from graspfactory.grippers import find_gripper\n"
                  "print(json.dumps({'file': graspfactory.__file__, 'path': sys.path, 'prefix': sys.prefix,\n"
                  "  'examples': str(files('graspfactory') / 'examples'), 'panda': str(find_gripper('franka_panda')),\n"
                  "  'schemas': str(files('graspfactory') / 'schemas'), 'meta_path': [repr(f) for f in sys.meta_path]}))"],
                 work, env)
    info = json.loads(probe.stdout)
    assert _inside(info["file"], root) and _inside(info["prefix"], root)
    assert not [p for p in info["path"] if p and _inside(p, REPO)], info["path"]
    assert not [f for f in info["meta_path"] if "editable" in f.lower()], info["meta_path"]
    for key in ("examples", "panda", "schemas"):
        assert _inside(info[key], root), (key, info[key])
    assert not list(Path(root).rglob("__editable__*"))

    h = _run([exe, "--help"], work, env).stdout
    assert "exit codes:" in h and "stage" in h and "evaluate-grasps" in h
    assert _run([exe, "--version"], work, env).stdout.strip().startswith("graspfactory ")

    ex = Path(info["examples"])
    p = _run([exe, "evaluate-grasps", "--grasps", ex / "box_grasps.npz", "--mesh", ex / "box.obj", "--units", "mm",
              "--gripper", "franka_panda", "--mass", "0.2", "--out", "eval.zarr"], work, env)
    assert "libvulkan" not in p.stderr and "Warning:" not in p.stderr, p.stderr
    summary = json.loads(p.stdout)
    assert summary["evaluated"] == 3 and summary["successes"] == 2 and summary["failures"]["no_contact"] == 1
    labels = json.loads(_run([py, "-c", "import json\n"
                              "from graspfactory.store import read_arrays, read_meta\n"
                              "from graspfactory.physics.labels import FAILURES\n"
                              "a, m = read_arrays('eval.zarr'), read_meta('eval.zarr')\n"
                              "print(json.dumps({'success': a['success'].tolist(), 'gripper': m['gripper'],\n"
                              "  'failure': [FAILURES[int(f)] for f in a['failure']], 'trials': a['trial_success'].shape[1]}))"],
                             work, env).stdout)
    assert labels["success"] == [True, True, False] and labels["failure"] == ["none", "none", "no_contact"]
    assert labels["gripper"] == "franka_panda"

    # audit: the built-in gripper the store names, the mesh where the store says; a success and a failure
    for grasp, stored in ((0, "'success': True, 'failure': 'none'"), (2, "'success': False, 'failure': 'no_contact'")):
        a = _run([exe, "audit", "eval.zarr", str(grasp)], work, env)
        assert f"stored {{{stored}" in a.stdout and f"re-simulated {{{stored}" in a.stdout, a.stdout
        assert a.stdout.rstrip().endswith(f"reproduced; recording eval.zarr.audit-{grasp}.rrd"), a.stdout
        assert "libvulkan" not in a.stderr, a.stderr
        check_grasp_recording(work / f"eval.zarr.audit-{grasp}.rrd", grasp, grasp == 0, "none" if grasp == 0 else "no_contact")
    # a stored outcome the simulation does not give: reported, exit 1
    _run([py, "-c", "import zarr; zarr.open_array('eval.zarr/trial_success', mode='r+')[0, 0] = False"], work, env)
    a = _run([exe, "audit", "eval.zarr", "0", "--out", "again.rrd"], work, env, check=False)
    assert a.returncode == 1 and "DIFFERENT" in a.stdout, a.stdout + a.stderr
    # a bad config: one line naming the key and the constraint, exit 2
    (work / "bad.yaml").write_text("evaluate:\n  friction: -1\n")
    b = _run([exe, "evaluate-grasps", "--grasps", ex / "box_grasps.npz", "--mesh", ex / "box.obj", "--units", "mm",
              "--gripper", "franka_panda", "--config", "bad.yaml", "--out", "bad.zarr"], work, env, check=False)
    assert b.returncode == 2 and b.stderr.strip().splitlines() == [
        "graspfactory: error: invalid config bad.yaml: evaluate/friction: -1 is less than the minimum of 0 "
        "(schema: minimum)"], b.stderr
