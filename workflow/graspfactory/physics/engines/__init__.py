"""Physics engines behind one protocol (``physics/protocol.py``): each module builds a scene from
the gripper and the object's convex parts and steps it; the protocol judges what it sees.

- ``sapien``: SAPIEN 3 (PhysX 5, CPU), one fresh PhysX scene per trial, the trials stepped in
  groups (one ``protocol.BatchRun`` per group), the groups spread over processes.
- ``mujoco``: MuJoCo's C engine on the CPU, one model per object and gripper, every trial of every
  grasp a world of one batch (``mujoco.batch``, threads).
- ``mjx``: MuJoCo XLA on JAX, the same model and batch as ``mujoco``, on a GPU where JAX has one
  and on JAX's CPU backend where it has not.

Every engine has ``simulate_batch(obj, gripper, poses, widths, params, protocol, trials, workers,
keep_trajectory)`` and no step loop of its own beyond driving ``BatchRun``: the protocol's checks
and outcomes are ``protocol.py``'s. Adding an engine is adding a module here with
``simulate_batch`` (and naming it in ``ENGINES``, :data:`JOBS` and the config schema's
``evaluate.engine``). Nothing outside this package names an engine but to look it up.
"""

from __future__ import annotations

import importlib

ENGINES = ("sapien", "mujoco", "mjx")
#: ``evaluate.engine`` when a config or a store does not name one (stores from before the
#: setting were SAPIEN's)
DEFAULT = "sapien"
#: what one evaluate job asks of the machine, per engine (the workflow's rule reads it through
#: :func:`job_resources`). sapien and mujoco: one core per job, so that two objects' jobs run side
#: by side (a SAPIEN job on 2 worker processes ran at 1.6 times its speed on 1, measured on the
#: hanger: 36.5 s against 58.4 s, so two 1-core jobs get more done; labels do not depend on the
#: workers). mjx steps on a GPU unless pinned to JAX's CPU backend (``evaluate.mjx.device: cpu``),
#: and two CPU threads are enough to feed it.
JOBS = {"sapien": {"threads": 1, "gpu": False}, "mujoco": {"threads": 1, "gpu": False},
        "mjx": {"threads": 2, "gpu": True}}


class EngineModelError(ValueError):
    """The engine cannot build or step this object's model (a convex part MuJoCo cannot take, a
    feature MJX lacks): the evaluate stage rejects the object with the reason."""


def engine(name: str):
    """The engine module ``name`` (imported on first use: each engine's package is optional)."""
    if name not in ENGINES:
        raise ValueError(f"evaluate.engine: unknown engine {name!r} (have: {', '.join(ENGINES)})")
    return importlib.import_module(f"{__name__}.{name}")


def engine_name(params: dict) -> str:
    """The engine an ``evaluate`` section (or a store's params) names, :data:`DEFAULT` if none."""
    return params.get("engine") or DEFAULT


def job_resources(evaluate: dict) -> tuple[int, dict]:
    """(threads, Snakemake resources) of one evaluate job for the config's ``evaluate`` section:
    ``{"gpu": 1}`` where the engine steps on a GPU, nothing otherwise (not even ``gpu=0``: the
    Kubernetes executor takes any ``gpu`` key for a GPU pod)."""
    name = engine_name(evaluate)
    job = JOBS[name]
    device = ((evaluate.get(name) or {}).get("device") or "gpu") if job["gpu"] else "cpu"
    return job["threads"], ({"gpu": 1} if device.split(":")[0] != "cpu" else {})


def engine_info(name: str) -> dict:
    """The engine and its library's version, stored with the labels."""
    from importlib.metadata import version

    packages = {"sapien": ["sapien"], "mujoco": ["mujoco-core"], "mjx": ["mujoco-core", "mujoco-mjx", "jax", "jaxlib"]}
    return {"name": name, "versions": {p: version(p) for p in packages[name]}}
