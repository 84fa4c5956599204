"""Shared fixtures and helpers: paths to the repository, its data and the external validation data;
the analytic physics cases (a box and a grasp across its faces), a hand's collision boxes as corners,
and how the tests run Snakemake. Test modules import the helpers from here (``from conftest import
box_model``), never from one another."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

REPO = Path(__file__).resolve().parent.parent
VALIDATION = Path(os.environ.get("GRASPFACTORY_VALIDATION", REPO.parent / "shared" / "validation"))
GRIPPERS = REPO / "data" / "grippers"


def require_validation(*parts: str) -> Path:
    """A path in ../shared/validation; missing data fails in CI and skips elsewhere."""
    p = VALIDATION.joinpath(*parts)
    if not p.exists():
        if os.environ.get("CI"):
            pytest.fail(f"validation data missing: {p}")
        pytest.skip(f"validation data missing: {p}")
    return p


@pytest.fixture(scope="session")
def panda():
    from graspfactory.grippers import load_gripper

    return load_gripper(GRIPPERS / "franka_panda")


@pytest.fixture(scope="session")
def robotiq():
    from graspfactory.grippers import load_gripper

    return load_gripper(GRIPPERS / "robotiq_2f85")


@pytest.fixture(scope="session")
def config():
    from graspfactory.config import load_config

    return load_config()


def annulus(r_in: float, r_out: float, height: float, sections: int = 64) -> trimesh.Trimesh:
    return trimesh.creation.annulus(r_min=r_in, r_max=r_out, height=height, sections=sections)


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


# ------------------------------------------------------------------------------- physics helpers
def box_model(extents=(0.05, 0.03, 0.04), mass=0.2):
    """A box (m) as the engines' object model: one convex part, centred at the origin."""
    from graspfactory.physics.protocol import ObjectModel

    b = trimesh.creation.box(extents)
    return ObjectModel([b.vertices], mass, b.volume, np.zeros(3), b.vertices, b.faces)


def face_grasp(gripper, width, yaw=0.0, offset=(0.0, 0.0, 0.0)):
    """Fingers closing along object x (rotated by yaw about z), approaching along object +z,
    TCP at the object centre + offset."""
    T = np.eye(4)
    T[:3, :3] = trimesh.transformations.rotation_matrix(yaw, [0, 0, 1])[:3, :3]
    T[:3, 3] = np.asarray(offset) - float(gripper.tcp_z(width)) * T[:3, 2]
    return T


def box_corners(center, size, rotation) -> np.ndarray:
    """A box's 8 corners, in a fixed order whatever its axes' order and signs."""
    signs = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], dtype=np.float64)
    p = np.asarray(center) + (signs * np.asarray(size) / 2) @ np.asarray(rotation).T
    return p[np.lexsort(np.round(p, 6).T[::-1])]


def collide_corners(gripper, width) -> np.ndarray:
    """Every collision box of ``collide`` at an opening (no clearance), as corners, sorted; the
    cranks as the hand starts (not their ``_closed`` copies at the grasp width)."""
    c, s, R = gripper.collision_box_arrays(np.array([width]))
    names = gripper.part_names()
    boxes = [box_corners(c[0, j], s[0, j], R[0, j]) for j in range(c.shape[1])
             if np.all(s[0, j] > 0) and not names[j].endswith("_closed")]
    return np.stack(sorted(boxes, key=lambda b: tuple(np.round(b.mean(axis=0), 6))))


# ------------------------------------------------------------------------------------- Snakemake
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile")]
#: the venv's bin first, so that the rules' ``graspfactory`` is this checkout's
ENV = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")


def snakemake(args, cwd, check=True, **kw) -> subprocess.CompletedProcess:
    """Snakemake on the repository's Snakefile in ``cwd``; a failure (with ``check``) shows its output."""
    p = subprocess.run(SNAKEMAKE + list(args), cwd=cwd, env=ENV, capture_output=True, text=True, **kw)
    if check and p.returncode != 0:
        raise AssertionError(f"snakemake {args} failed:\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}")
    return p
