"""Physics engines behind one protocol (``physics/protocol.py``): each module builds a scene from
the gripper and the object's convex parts and steps it; the protocol judges what it sees.

- ``sapien``: SAPIEN 3 (PhysX 5, CPU), one fresh scene per trial, trials spread over processes.
- ``mujoco``: MuJoCo's C engine on the CPU, one model per object and gripper, every trial of every
  grasp a world of one batch (``mujoco.batch``, threads).
- ``mjx``: MuJoCo XLA on JAX, the same model and batch as ``mujoco``, on a GPU where JAX has one
  and on JAX's CPU backend where it has not.

Adding an engine is adding a module here with ``simulate_batch`` (and naming it in ``ENGINES``
and the config schema's ``evaluate.engine``).
"""

from __future__ import annotations

import importlib

ENGINES = ("sapien", "mujoco", "mjx")


class EngineModelError(ValueError):
    """The engine cannot build or step this object's model (a convex part MuJoCo cannot take, a
    feature MJX lacks): the evaluate stage rejects the object with the reason."""


def engine(name: str):
    """The engine module ``name`` (imported on first use: each engine's package is optional)."""
    if name not in ENGINES:
        raise ValueError(f"evaluate.engine: unknown engine {name!r} (have: {', '.join(ENGINES)})")
    return importlib.import_module(f"{__name__}.{name}")


def engine_info(name: str) -> dict:
    """The engine and its library's version, stored with the labels."""
    from importlib.metadata import version

    packages = {"sapien": ["sapien"], "mujoco": ["mujoco-core"], "mjx": ["mujoco-core", "mujoco-mjx", "jax", "jaxlib"]}
    return {"name": name, "versions": {p: version(p) for p in packages[name]}}
