"""audit: re-simulate one stored grasp deterministically, check its label, write its recording."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..grippers import builtin_gripper_root, load_gripper
from ..store import read_arrays, read_meta, store_digest
from .labels import FAILURES
from .record import Recorder
from .protocol import not_simulated_collision
from .robust import NOMINAL, Trial
from .stages import TRIAL_FIGURES, evaluate_grasps, not_simulated, object_model, stopped_base, trial_starts

log = logging.getLogger("graspfactory")


@dataclass(frozen=True)
class AuditResult:
    """What an audit found: ``same`` (true, and the result is truthy, when the trial's stored
    outcome is reproduced), the stored and the re-simulated outcome, the recording written, and
    a one-line ``message`` saying so."""

    same: bool
    stored: dict
    again: dict
    recording: str
    message: str

    def __bool__(self) -> bool:
        return self.same


def sibling_inputs(eval_store: Path, object_id: str) -> tuple[Path, Path]:
    """convex.zarr and repair.zarr of the object, from the path grammar of results/."""
    results = eval_store.resolve().parents[3]
    return results / "objects" / object_id / "convex.zarr", results / "objects" / object_id / "repair.zarr"


def _external_model(store: Path, meta: dict, mesh_path: str | None):
    """The object of an ``evaluate-grasps`` store, rebuilt as that command built it."""
    from .external import external_mesh, external_object

    src = meta["source"]
    mesh_path = mesh_path or src["mesh"]
    if not Path(mesh_path).exists():
        raise InputError(f"{store}: its mesh {mesh_path!r} is not there (run from where evaluate-grasps ran, "
                         "or give --mesh)")
    if store_digest(mesh_path) != meta["inputs"]["mesh"]:
        log.warning("audit: mesh (%s) changed since the evaluation; the label may not reproduce", mesh_path)
    repaired, hulls, record = external_mesh(mesh_path, src["scale"], src["repair"], src["decompose"], meta["seed"])
    return external_object(repaired, hulls, meta["params"], record)


def stored_trial(a: dict, grasp: int, trial: int) -> Trial:
    """Trial ``trial`` of row ``grasp`` as the eval store recorded it (stores from before the
    robust label hold the nominal trial only)."""
    if "trial_success" not in a:
        if trial:
            raise InputError(f"this store has the nominal trial only (no trial {trial})")
        return NOMINAL
    k = a["trial_success"].shape[1]
    if not 0 <= trial < k:
        raise InputError(f"trial {trial} out of range (0..{k - 1})")
    return Trial(float(a["trial_friction_scale"][grasp, trial]), float(a["trial_mass_scale"][grasp, trial]),
                 float(a["trial_force_scale"][grasp, trial]), tuple(float(v) for v in a["trial_translation"][grasp, trial]),
                 tuple(float(v) for v in a["trial_rotation"][grasp, trial]))


def stored_trials(a: dict, gripper, n: int | None = None) -> tuple[np.ndarray, np.ndarray, list[Trial], np.ndarray]:
    """Every stored trial of the first ``n`` grasps (all without), grasp by grasp, the nominal
    trial first, as an engine's batch takes them: their start poses (each grasp's pose, moved back
    along its approach by the trial's stored ``trial_approach_stop``, as ``trial_starts`` put it),
    widths and :class:`Trial` s, and which trials were not simulated (they stopped with nothing
    between the pads: stored as ``initial_collision``)."""
    if "support" in a:
        raise InputError("this store's grasps stood on a table (evaluate-grasps' support): its trials start where "
                         "stages.trial_starts puts them against it; audit replays them one by one")
    n = len(a["width"]) if n is None else int(n)
    k = a["trial_success"].shape[1] if "trial_success" in a else 1
    trials = [stored_trial(a, i, j) for i in range(n) for j in range(k)]
    poses, widths = np.repeat(a["object_from_gripper"][:n], k, axis=0), np.repeat(a["width"][:n], k)
    stop = a["trial_approach_stop"][:n].reshape(-1) if "trial_approach_stop" in a else np.zeros(len(trials))
    failures = a["trial_failure"][:n].reshape(-1) if "trial_failure" in a else np.zeros(len(trials), np.uint8)
    blocked = np.array([not_simulated(float(s), FAILURES[int(f)]) for s, f in zip(stop, failures)], dtype=bool)
    poses = np.array([stopped_base(p, t, gripper, float(w), float(s)) for p, t, w, s in zip(poses, trials, widths, stop)]) \
        if len(trials) else poses
    return poses, widths, trials, blocked


def audit(eval_path: str, grasp: int, gripper_dir: str | None = None, out: str | None = None,
          view: bool = False, mesh: str | None = None, trial: int = 0) -> AuditResult:
    """Re-simulate trial ``trial`` (0: the nominal one) of row ``grasp`` of an eval store and write
    its recording (``out``; default beside the store); the result is truthy when that trial's
    stored outcome is reproduced. ``gripper_dir``: the gripper's folder (default: the built-in
    gripper the store names). Raises :class:`~graspfactory.errors.InputError` when the store
    cannot be audited (a rejected object, a grasp or trial out of range, its mesh not found).

    The store is the workflow's (``results/grasps/<gripper>/<object>/eval.zarr``, whose object
    stores lie beside it) or one written by ``evaluate-grasps`` (its object is rebuilt from the
    mesh it names, or ``mesh``).
    """
    store = Path(eval_path)
    meta = read_meta(store)
    if meta["status"] != "ok":
        raise InputError(f"{store}: object {meta['object_id']!r} was rejected by {meta['rejected_by']}: {meta['reason']}")
    params = meta["params"]
    gripper = load_gripper(gripper_dir or builtin_gripper_root() / meta["gripper"])
    a = read_arrays(store)
    if not 0 <= grasp < len(a["success"]):
        raise InputError(f"{store}: grasp {grasp} out of range (0..{len(a['success']) - 1})")
    if "source" in meta:
        obj = _external_model(store, meta, mesh)
    elif "convex" not in meta["inputs"]:
        raise InputError(f"{store}: written by an evaluate-grasps that did not yet record its mesh; "
                         "evaluate the grasps again to audit them")
    else:
        convex, mesh_store = sibling_inputs(store, meta["object_id"])
        for name, path in (("convex", convex), ("mesh", mesh_store)):
            if store_digest(path) != meta["inputs"][name]:
                log.warning("audit: %s (%s) changed since the evaluation; the label may not reproduce", name, path)
        obj = object_model(str(convex), str(mesh_store), params)
    t = stored_trial(a, grasp, trial)
    width = float(a["width"][grasp])
    # where this trial's hand started: come in along its approach (and, for evaluate-grasps, against the
    # table the object stood on), found again as the evaluation found it
    support = a["support"][grasp][None] if "support" in a else None
    st = trial_starts(obj, gripper, a["object_from_gripper"][grasp][None], np.array([width]), params, [[t]], support)
    pose, blocked, stop = st.poses[0], bool(st.blocked[0]), float(st.stop[0])
    if "trial_approach_stop" in a and abs(stop - float(a["trial_approach_stop"][grasp, trial])) > 1e-9:
        log.warning("audit: the hand now stops %.4f m short of the pose, the store says %.4f m", stop,
                    float(a["trial_approach_stop"][grasp, trial]))
    o = not_simulated_collision() if blocked else \
        evaluate_grasps(obj, gripper, pose[None], np.array([width]), params, keep_trajectory=True, trials=[t])[0]
    if "trial_success" in a:
        stored = {"success": bool(a["trial_success"][grasp, trial]),
                  "failure": FAILURES[int(a["trial_failure"][grasp, trial])]}
        stored.update({f: repr(float(a[f"trial_{f}"][grasp, trial])) for f in TRIAL_FIGURES if f"trial_{f}" in a})
    else:
        stored = {"success": bool(a["success"][grasp]), "failure": FAILURES[int(a["failure"][grasp])]}
    again = {"success": o.success, "failure": o.failure}
    again.update({f: repr(float(getattr(o, f))) for f in TRIAL_FIGURES if f in stored})
    out = out or f"{store}.audit-{grasp}{f'-trial{trial}' if trial else ''}.rrd"
    rec = Recorder(out, meta["object_id"], meta["gripper"], obj.vertices, obj.faces,
                   {"audit_of": str(store), "grasp": grasp, "trial": trial, "stored": str(stored)})
    rec.log_grasp(grasp, {**again, "phase": o.failure_phase, "time": round(o.failure_time, 4)}, o.trajectory)
    rec.close()
    same = stored == again
    robust = ""
    if "success_probability" in a:
        robust = (f" (the grasp: p = {float(a['success_probability'][grasp]):.2f} over {a['trial_success'].shape[1]} "
                  f"trials, label {'success' if a['success'][grasp] else FAILURES[int(a['failure'][grasp])]})")
    message = (f"{meta['object_id']} / {meta['gripper']} grasp {grasp} trial {trial}{robust}: stored {stored}, "
               f"re-simulated {again}: {'reproduced' if same else 'DIFFERENT'}; recording {out}")
    if view:
        import rerun as rr

        rr.init("graspfactory-audit", spawn=True)
        rr.log_file_from_path(out)
    return AuditResult(same, stored, again, str(out), message)
