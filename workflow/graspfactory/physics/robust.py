"""The robust label: each grasp in K seeded trials, p = the fraction of them that succeed.

Trial 0 runs at the nominal settings. Trials 1..K-1 each draw what a real robot does not know
exactly (``evaluate.robust`` in the config, its sources in the schema):

- friction: the nominal coefficient times (1 + ``friction_sigma_rel`` z);
- mass: the object's mass times (1 + ``mass_sigma_rel`` z);
- grip force: the gripper's ``closing_force`` times (1 + ``force_sigma_rel`` z);
- the hand's pose relative to the object: a translation with ``translation_sigma`` (m) per axis
  and a rotation vector with ``rotation_sigma_deg`` per axis, both in the gripper frame and
  about the TCP (the pad centre at the grasp's width), so that a rotation tilts the grasp about
  the point it holds rather than swinging the TCP on the hand's 10 cm lever.

Every z is a standard normal clipped to +-3 (no draw is beyond 3 sigma, so no factor reaches 0
at the documented sigmas). A trial's draws come from a generator seeded by the config seed, the
object, the gripper and the grasp's own index (``collision_free.zarr``'s row), so a grasp keeps
its trials whatever else is evaluated, in whatever order or number of workers.

The label: ``success = p >= threshold``. A grasp that is not a success names the failure most of
its failed trials had (ties: the nominal trial's if it is among them, else the first in
:data:`FAILURES` order); the phase, time and figures stored beside it are the nominal trial's.
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .. import seeds
from ..grippers import Gripper
from .labels import FAILURES

#: the settings of params without ``robust`` (stores and calls from before it): the nominal trial alone
DEFAULTS = {"trials": 1, "threshold": 0.5, "friction_sigma_rel": 0.0, "mass_sigma_rel": 0.0,
            "force_sigma_rel": 0.0, "translation_sigma": 0.0, "rotation_sigma_deg": 0.0}
CLIP = 3.0


@dataclass(frozen=True)
class Trial:
    """One trial's settings, relative to the nominal ones."""

    friction_scale: float = 1.0
    mass_scale: float = 1.0
    force_scale: float = 1.0
    translation: tuple = (0.0, 0.0, 0.0)  # m, gripper frame
    rotation: tuple = (0.0, 0.0, 0.0)  # rotation vector (rad), gripper frame, about the TCP

    @property
    def nominal(self) -> bool:
        return self == NOMINAL


NOMINAL = Trial()


def settings(params: dict) -> dict:
    """``evaluate.robust`` with its defaults filled in."""
    return {**DEFAULTS, **(params.get("robust") or {})}


def draw_trials(params: dict, rng: np.random.Generator) -> list[Trial]:
    """K trials for one grasp: the nominal one, then K - 1 draws."""
    r = settings(params)
    k = int(r["trials"])
    out = [NOMINAL]
    for _ in range(k - 1):
        z = np.clip(rng.standard_normal(9), -CLIP, CLIP)
        out.append(Trial(
            friction_scale=float(1.0 + r["friction_sigma_rel"] * z[0]),
            mass_scale=float(1.0 + r["mass_sigma_rel"] * z[1]),
            force_scale=float(1.0 + r["force_sigma_rel"] * z[2]),
            translation=tuple(float(v) for v in r["translation_sigma"] * z[3:6]),
            rotation=tuple(float(v) for v in np.deg2rad(r["rotation_sigma_deg"]) * z[6:9])))
    return out


def trials_for(params: dict, config_seed: int, object_id: str, gripper: str, grasp_ids) -> list[list[Trial]]:
    """Each grasp's trials, seeded by its own index (see the module docstring)."""
    return [draw_trials(params, seeds.rng_for(config_seed, object_id, "evaluate", gripper, "trials", str(int(g))))
            for g in grasp_ids]


def apply(trial: Trial, obj, gripper: Gripper, pose: np.ndarray, width: float, params: dict):
    """The object, gripper, grasp pose and settings of one trial."""
    if trial.nominal:
        return obj, gripper, pose, params
    if trial.mass_scale != 1.0:
        obj = dataclasses.replace(obj, mass=obj.mass * trial.mass_scale)
    if trial.force_scale != 1.0:
        gripper = dataclasses.replace(gripper, spec={**gripper.spec,
                                                      "closing_force": gripper.spec["closing_force"] * trial.force_scale})
    if trial.friction_scale != 1.0:
        params = {**params, "friction": params["friction"] * trial.friction_scale}
    return obj, gripper, pose @ pose_delta(trial, float(gripper.tcp_z(width))), params


def pose_delta(trial: Trial, tcp_z: float) -> np.ndarray:
    """gripper_from_perturbed-gripper: rotate about the TCP, then translate (gripper frame)."""
    D = np.eye(4)
    D[:3, :3] = Rotation.from_rotvec(trial.rotation).as_matrix()
    tcp = np.array([0.0, 0.0, tcp_z])
    D[:3, 3] = tcp - D[:3, :3] @ tcp + np.asarray(trial.translation)
    return D


def robust_failure(failures: list[str], nominal: str) -> str:
    """The failure most failed trials had (ties: the nominal's, else FAILURES order)."""
    counts = Counter(f for f in failures if f != "none")
    if not counts:
        return "none"
    top = max(counts.values())
    tied = [f for f in FAILURES if counts.get(f) == top]
    return nominal if nominal in tied else tied[0]


@dataclass
class RobustLabel:
    """One grasp's trials and its label."""

    trials: list[Trial]
    outcomes: list  # Outcome per trial; outcomes[0] is the nominal trial's
    #: m per trial: how far short of its pose, along its approach, the hand started (the first
    #: contact on its way in, with the stop gap; 0 where it reached its pose)
    stops: list = dataclasses.field(default_factory=list)

    @property
    def probability(self) -> float:
        return float(np.mean([o.success for o in self.outcomes]))

    def success(self, threshold: float) -> bool:
        return self.probability >= threshold

    def failure(self, threshold: float) -> str:
        if self.success(threshold):
            return "none"
        return robust_failure([o.failure for o in self.outcomes if not o.success], self.outcomes[0].failure)
