"""The decompose and evaluate stages, the audit of one grasp, and evaluating outside grasp sets."""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .. import seeds
from ..errors import Rejection
from ..grippers import Gripper, load_gripper
from ..stage import read_mesh, run_stage
from ..store import Array, partial_path, read_arrays, read_meta
from .decompose import decompose, hull_arrays, read_hulls, read_surface
from .engines import EngineModelError, engine, engine_info, engine_name
from .labels import FAILURES
from .protocol import (MOTION, ObjectModel, Outcome, below_support, not_simulated_collision, object_mass,
                       open_width, per_gripper, phase_names)
from .robust import RobustLabel, apply, pose_delta, settings, trials_for

LABEL_FIELDS = ("failure_phase", "failure_time", "closed_width", "slip_translation", "slip_rotation",
                *MOTION, "contact_duration", "mean_contact_force")
#: the figures stored for every trial (beside its outcome and settings)
TRIAL_FIGURES = ("failure_time", "mean_contact_force")
UNITS = {"failure_time": "s", "closed_width": "m", "slip_translation": "m", "slip_rotation": "rad",
         "motion_closing_linear": "m", "motion_closing_angular": "rad", "motion_perturb_linear": "m",
         "motion_perturb_angular": "rad", "contact_duration": "s", "mean_contact_force": "N"}


def run_decompose(src: str, object_id: str, out: str, params: dict, config_seed: int) -> dict:
    seed = seeds.int_seed_for(config_seed, object_id, "evaluate", "decompose")

    def compute():
        mesh, runs = read_mesh(src), []
        return hull_arrays(decompose(mesh, params, seed, runs), mesh, params, seed, object_id, runs)

    return run_stage(out=out, stage="decompose", object_id=object_id, params=params,
                     inputs={"repair": src}, compute=compute, seed=seed)


def object_model(convex_store: str, mesh_store: str | None, params: dict) -> ObjectModel:
    meta = read_meta(convex_store)
    convex_arrays = read_arrays(convex_store)
    hulls = read_hulls(convex_arrays)
    volume = float(meta["record"]["mesh_volume_m3"])
    if "inertia_per_kg_m2" not in meta["record"]:
        raise ValueError(f"{convex_store}: a decompose store from before the part's inertia was recorded "
                         "(record.inertia_per_kg_m2); rebuild it (snakemake --forcerun decompose)")
    rec = meta["record"]
    representation = rec.get("representation", "parts")
    if representation == "surface" and not mesh_store:
        raise ValueError(f"{convex_store}: the object is simulated on its exact surface "
                         "(record.representation: surface), so its repaired mesh is needed")
    m = read_mesh(mesh_store) if mesh_store else None
    return ObjectModel(hulls, object_mass(params, volume), volume, np.asarray(rec["center_mass"]),
                       None if m is None else m.vertices, None if m is None else m.faces,
                       inertia_per_kg=np.asarray(rec["inertia_per_kg_m2"]), representation=representation,
                       parts_within_bound=rec.get("surface_within_bound"), surface_mesh=read_surface(convex_arrays))


def representation_record(obj: ObjectModel, params: dict) -> dict:
    """What ``evaluate.engine`` simulated of the object (``simulated_as``: ``parts`` or
    ``surface``), whether the parts were within the surface bound, and whether the labels are
    flagged (``flagged``: the engine simulated parts out of the bound)."""
    exact = bool(getattr(engine(engine_name(params)), "EXACT_SURFACE", False))
    return {"simulated_as": obj.simulated_as(exact), "parts_within_bound": obj.parts_within_bound,
            "flagged": obj.flagged(exact)}


def parts_figures(decompose_record: dict) -> dict:
    """For the evaluate record: the parts' distance to the surface (mm) from the decompose record,
    why the exact surface was not simulated where it was unsuitable or, within the bound, no
    cheaper than the parts, and, where the SDF took a copy
    of the mesh in its place (``decompose.sdf_copy``), why and how far that copy lies from it."""
    out = {"parts_surface_mm": {k: decompose_record.get("surface", {}).get(k) for k in ("p99_mm", "hausdorff_mm")}}
    for key in ("surface_unsuitable", "surface_not_cheaper"):
        if decompose_record.get(key):
            out[key] = decompose_record[key]
    if decompose_record.get("sdf_copy"):
        out["sdf_copy"] = {k: decompose_record["sdf_copy"][k] for k in ("because", "p99_mm", "hausdorff_mm")}
    return out


def protocol_for(params: dict, gripper: Gripper) -> dict:
    try:
        return params["protocols"][gripper.name]
    except KeyError:
        raise ValueError(f"evaluate.protocols has no protocol for gripper {gripper.name!r}; "
                         f"add one (have: {sorted(params['protocols'])})") from None


def evaluate_grasps(obj: ObjectModel, gripper: Gripper, poses: np.ndarray, widths: np.ndarray, params: dict,
                    workers: int = 1, keep_trajectory: bool = False, trials: list | None = None) -> list[Outcome]:
    """Simulate every grasp (at the nominal settings, or each in its own ``trials[i]``, one
    :class:`~.robust.Trial`) in ``evaluate.engine``; the result does not depend on ``workers``
    (SAPIEN: one fresh scene each, in processes; the batched engines: one world each, in one
    batch). ``keep_trajectory`` also returns each grasp's states (for recordings)."""
    return engine(engine_name(params)).simulate_batch(obj, gripper, np.asarray(poses), np.asarray(widths), params,
                                                      protocol_for(params, gripper), trials=trials,
                                                      workers=max(1, int(workers)), keep_trajectory=keep_trajectory)


#: what a hand that would start below a support plane does (``evaluate_robust``'s ``support_mode``;
#: the first is the default)
SUPPORT_MODES = ("stop", "collision")
#: "stop": the least cosine between a hand's approach and the plane's inward normal at which the
#: hand is moved back along its approach. A stated choice: an approach within 15 degrees of the
#: table's plane meets it with the fingers' sides and would slide along it rather than stop
#: (moving it back would take it 3.9 times the depth or more along the table); such a trial is an
#: ``initial_collision``.
MIN_APPROACH_COS = float(np.cos(np.radians(75.0)))


@dataclass
class Starts:
    """Where each trial's hand starts, per trial in grasp-major order: the base pose handed to the
    engine (which still applies the trial's own pose error), whether the trial is an
    ``initial_collision`` without simulating, how far below the support plane the hand would have
    been at its pose (m, 0 without one), how far the plane alone moved it back (m), and how far
    short of its pose, along its approach, it stopped (m: the first contact with the part or the
    plane on its way in, plus ``stop_gap``; 0 where it reaches its pose)."""

    poses: np.ndarray
    blocked: np.ndarray
    depth: np.ndarray
    shift: np.ndarray
    stop: np.ndarray


def approach_settings(params: dict) -> dict:
    """``evaluate.approach`` as the config schema filled it in; off for settings from before it (a
    store's params without the key are replayed as they were made)."""
    return params.get("approach") or {"enabled": False}


def not_simulated(stop: float, failure: str) -> bool:
    """Whether a stored trial was never simulated: its hand stopped short of its pose and it is an
    ``initial_collision`` (nothing between its pads when it stopped; :func:`trial_starts`)."""
    return stop > 0 and failure == "initial_collision"


def trial_starts(obj: ObjectModel, gripper: Gripper, poses: np.ndarray, widths: np.ndarray, params: dict,
                 trials: list[list], support: np.ndarray | None = None, mode: str = SUPPORT_MODES[0]) -> Starts:
    """Each trial's start, with the trial's own pose error and grip: the hand comes in open along
    its approach and stops where it first meets the part (``evaluate.approach``;
    :mod:`~graspfactory.grasps.approach`, against what the engine simulates) or a support plane
    (``support[i]``, a table the object stood on; :func:`~.protocol.below_support`).

    The part: a hand whose path meets it starts ``stop_gap`` before that first contact and closes
    from there; where nothing of the part then lies between its pads (it met the part with a
    fingertip or the palm before the pads straddled anything), it cannot grasp: an
    ``initial_collision``, not simulated.

    The plane, ``mode`` ``"stop"``: a hand that would start below it is moved back along its
    approach until it touches it, and is simulated from there; one whose approach meets the plane
    within 15 degrees of it (:data:`MIN_APPROACH_COS`) or leads out of it (it would have come
    through the table) is an ``initial_collision`` when it starts deeper than
    ``penetration_tolerance``. ``"collision"``: any hand that starts below it beyond
    ``penetration_tolerance`` is an ``initial_collision``. ``support``: (4,) for every grasp or
    (n, 4), one per grasp, or None."""
    if mode not in SUPPORT_MODES:
        raise ValueError(f"support mode {mode!r}: one of {SUPPORT_MODES}")
    n_grasps = len(poses)
    if not (len(trials) == len(widths) == n_grasps):
        raise ValueError(f"{n_grasps} poses, {len(widths)} widths and {len(trials)} trial lists: one each per grasp")
    flat = [(t, p, float(w)) for ts, p, w in zip(trials, poses, widths, strict=True) for t in ts]
    n = len(flat)
    if not n:
        return Starts(np.zeros((0, 4, 4)), np.zeros(0, bool), np.zeros(0), np.zeros(0), np.zeros(0))
    starts = [apply(t, obj, gripper, p, w, params) for t, p, w in flat]
    T = np.array([st[2] for st in starts])  # the trial's hand pose, its pose error applied
    opened = np.array([open_width(st[1], f[2], st[3]) for st, f in zip(starts, flat)])
    base = np.array([f[1] for f in flat])
    tol = float(params["penetration_tolerance"])
    depth, shift, blocked = np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool)
    if support is not None:
        planes = np.repeat(np.broadcast_to(np.asarray(support, dtype=np.float64), (n_grasps, 4)),
                           [len(ts) for ts in trials], axis=0)
        depth = below_support(gripper, T, opened, planes)
        if mode == "collision":
            blocked = depth > tol
        else:
            # how fast the hand sinks into the plane per metre along its approach (gripper z)
            toward = -np.einsum("ni,ni->n", planes[:, :3], T[:, :3, 2])
            moved = (depth > 0) & (toward >= MIN_APPROACH_COS)
            shift = np.where(moved, depth / np.where(moved, toward, 1.0), 0.0)
            blocked = (depth > tol) & ~moved
    ap = approach_settings(params)
    part = np.zeros(n)
    if ap["enabled"]:
        from ..grasps.approach import Solid, stops, straddles

        solid = Solid.of_model(obj, bool(getattr(engine(engine_name(params)), "EXACT_SURFACE", False)))
        part = stops(solid, gripper, T, opened, float(ap["resolution"]))
    stop = np.maximum(shift, part)
    stop = np.where(part > 0, stop + float(ap.get("stop_gap", 0.0)), stop)
    out = base.copy()
    for i in np.flatnonzero((stop > 0) & ~blocked):
        out[i] = _moved_back(base[i], T[i], stop[i])
        if part[i] > 0:
            S = np.eye(4)
            S[2, 3] = -stop[i]
            if not straddles(solid, gripper, T[i] @ S, float(opened[i])):
                blocked[i] = True
    return Starts(out, blocked, depth, shift, stop)


def _moved_back(base: np.ndarray, T: np.ndarray, stop: float) -> np.ndarray:
    """The base pose that makes the engine start the hand at ``T`` moved ``stop`` back along its
    approach: the engine starts it at base @ D (D: the trial's pose error, T = base @ D), and
    base' @ D = T @ S."""
    S = np.eye(4)
    S[2, 3] = -float(stop)
    return T @ S @ np.linalg.inv(np.linalg.inv(base) @ T)


def stopped_base(pose: np.ndarray, trial, gripper: Gripper, width: float, stop: float) -> np.ndarray:
    """The base pose a stored trial ran from: its grasp's ``pose`` moved back by its stored stop
    (``trial_approach_stop``) along the trial's approach (its pose error applied, as
    :func:`trial_starts` moved it)."""
    if stop <= 0:
        return np.asarray(pose, dtype=np.float64)
    T = np.asarray(pose, dtype=np.float64) @ pose_delta(trial, float(gripper.tcp_z(width)))
    return _moved_back(pose, T, stop)


def evaluate_robust(obj: ObjectModel, gripper: Gripper, poses: np.ndarray, widths: np.ndarray, params: dict,
                    trials: list[list], workers: int = 1, support: np.ndarray | None = None,
                    support_mode: str = SUPPORT_MODES[0], starts: Starts | None = None) -> list[RobustLabel]:
    """Every trial of every grasp (``trials[i]``: grasp i's, :func:`~.robust.trials_for`), each in
    a fresh scene, in one pool: the labels do not depend on ``workers``. Each trial starts where
    :func:`trial_starts` puts it (its hand come in along its approach; ``support``: (n, 4) per
    grasp, a plane the object stood on, or None; ``support_mode``: what a hand that would start
    below it does); a trial it blocks is an ``initial_collision`` without being simulated. Each
    label's ``stops`` are its trials' stop distances. ``starts``: those :func:`trial_starts` gave
    for these arguments, where the caller needs them too (they are found once)."""
    k = [len(t) for t in trials]
    flat = [t for ts in trials for t in ts]
    st = trial_starts(obj, gripper, poses, widths, params, trials, support, support_mode) if starts is None else starts
    flat_poses, blocked = st.poses, st.blocked
    flat_widths = np.repeat(np.asarray(widths), k)
    run = np.flatnonzero(~blocked)
    simulated = evaluate_grasps(obj, gripper, flat_poses[run], flat_widths[run], params, workers,
                                trials=[flat[i] for i in run]) if len(run) else []
    outcomes = [not_simulated_collision() for _ in flat]
    for i, o in zip(run, simulated):
        outcomes[i] = o
    out, i = [], 0
    for ts in trials:
        out.append(RobustLabel(list(ts), outcomes[i:i + len(ts)], [float(x) for x in st.stop[i:i + len(ts)]]))
        i += len(ts)
    return out


def robust_arrays(labels: list[RobustLabel], params: dict, protocol: dict) -> dict[str, Array]:
    """The eval store's arrays: the robust label (``success``, ``failure``,
    ``success_probability``), the nominal trial's label and figures, and every trial's settings
    and outcome (``trial_*``, (grasp, trial))."""
    thr, k = _threshold_trials(params)
    arrays = outcome_arrays([lb.outcomes[0] for lb in labels], protocol)
    arrays["nominal_success"] = Array(arrays["success"].data.copy(), ("grasp",), None,
                                      {"description": "trial 0 (nominal settings) succeeded"})
    arrays["nominal_failure"] = Array(arrays["failure"].data.copy(), ("grasp",), None,
                                      {"values": list(FAILURES), "description": "trial 0's failure"})
    n = len(labels)
    p = np.array([lb.probability for lb in labels], dtype=np.float64)
    arrays["success_probability"] = Array(p, ("grasp",), None,
                                          {"trials": k, "description": "fraction of the grasp's trials that succeeded"})
    arrays["success"] = Array(np.array([lb.success(thr) for lb in labels], dtype=bool), ("grasp",), None,
                              {"threshold": thr, "description": "success_probability >= threshold"})
    arrays["failure"] = Array(np.array([FAILURES.index(lb.failure(thr)) for lb in labels], dtype=np.uint8), ("grasp",),
                              None, {"values": list(FAILURES),
                                     "description": "none for a success; else the most frequent failure of its trials"})
    ts = [lb.trials for lb in labels]
    os_ = [lb.outcomes for lb in labels]
    trial = ("grasp", "trial")
    arrays["trial_success"] = Array(np.array([[o.success for o in x] for x in os_], dtype=bool).reshape(n, k), trial)
    arrays["trial_failure"] = Array(np.array([[FAILURES.index(o.failure) for o in x] for x in os_],
                                             dtype=np.uint8).reshape(n, k), trial, None, {"values": list(FAILURES)})
    # two figures per trial, so that ``audit --trial`` checks more than the label
    for f in TRIAL_FIGURES:
        arrays[f"trial_{f}"] = Array(np.array([[getattr(o, f) for o in x] for x in os_], dtype=np.float64).reshape(n, k),
                                     trial, UNITS[f])
    for f in ("friction_scale", "mass_scale", "force_scale"):
        arrays[f"trial_{f}"] = Array(np.array([[getattr(t, f) for t in x] for x in ts], dtype=np.float64).reshape(n, k),
                                     trial, None, {"description": f"trial's {f.split('_')[0]} / the nominal"})
    stops = np.array([lb.stops or [0.0] * len(lb.outcomes) for lb in labels], dtype=np.float64).reshape(n, k)
    arrays["trial_approach_stop"] = Array(stops, trial, "m", {
        "description": "how far short of its pose, along its approach, the trial's hand started: the first contact "
                       "on its way in (the part or the support plane) plus evaluate.approach.stop_gap; 0 where it "
                       "reached its pose"})
    arrays["trial_translation"] = Array(np.array([[t.translation for t in x] for x in ts], dtype=np.float64)
                                        .reshape(n, k, 3), trial + ("xyz",), "m", {"description": "hand offset, gripper frame"})
    arrays["trial_rotation"] = Array(np.array([[t.rotation for t in x] for x in ts], dtype=np.float64).reshape(n, k, 3),
                                     trial + ("xyz",), "rad",
                                     {"description": "hand rotation vector, gripper frame, about the TCP"})
    return arrays


def _threshold_trials(params: dict) -> tuple[float, int]:
    r = settings(params)
    return float(r["threshold"]), int(r["trials"])


def robust_summary(labels: list[RobustLabel], params: dict) -> dict:
    """The record's label figures: robust and nominal success, p's distribution, failures."""
    thr, k = _threshold_trials(params)
    p = np.array([lb.probability for lb in labels])
    ok = [lb.success(thr) for lb in labels]
    failures = [lb.failure(thr) for lb in labels]
    summary = {"evaluated": len(labels), "trials": k, "threshold": thr,
               "successes": int(sum(ok)), "success_rate": float(np.mean(ok)) if labels else None,
               "failures": {f: failures.count(f) for f in FAILURES if f != "none"},
               "nominal_successes": int(sum(lb.outcomes[0].success for lb in labels)),
               "mean_success_probability": float(p.mean()) if labels else None,
               # how many grasps have each possible p (i / K successes, i = 0..K)
               "success_probability_counts": np.bincount(np.rint(p * k).astype(int), minlength=k + 1).tolist(),
               "trial_failures": {f: sum(o.failure == f for lb in labels for o in lb.outcomes)
                                  for f in FAILURES if f != "none"},
               "approach": approach_summary(labels)}
    return summary


def approach_summary(labels: list[RobustLabel]) -> dict:
    """How the trials' hands came in: how many stopped short of their pose, how many of those
    could not grasp (nothing between the pads: ``initial_collision``), and the stop distances'
    median, 95th percentile and largest (mm) over the trials that stopped."""
    stops = np.array([x for lb in labels for x in (lb.stops or [0.0] * len(lb.outcomes))], dtype=np.float64)
    failed = [o.failure for lb in labels for o in lb.outcomes]
    stopped = stops > 0
    mm = 1e3 * stops[stopped]
    return {"trials": int(len(stops)), "stopped": int(stopped.sum()),
            "stopped_blocked": int(sum(f == "initial_collision" for f, s in zip(failed, stopped) if s)),
            "stop_mm_median": float(np.median(mm)) if len(mm) else None,
            "stop_mm_p95": float(np.percentile(mm, 95)) if len(mm) else None,
            "stop_mm_max": float(mm.max()) if len(mm) else None}


def outcome_arrays(outcomes: list[Outcome], protocol: dict) -> dict[str, Array]:
    n = len(outcomes)
    arrays = {
        "success": Array(np.array([o.success for o in outcomes], dtype=bool), ("grasp",)),
        "failure": Array(np.array([FAILURES.index(o.failure) for o in outcomes], dtype=np.uint8), ("grasp",), None,
                         {"values": list(FAILURES)}),
    }
    for f in LABEL_FIELDS:
        dtype = np.int8 if f == "failure_phase" else np.float64
        arrays[f] = Array(np.array([getattr(o, f) for o in outcomes], dtype=dtype).reshape(n), ("grasp",), UNITS.get(f),
                          {"phases": phase_names(protocol["phases"])} if f == "failure_phase" else {})
    return arrays


def choose(n_reps: int, k: int, rng: np.random.Generator) -> np.ndarray:
    """Which representatives to evaluate: all, or a seeded random subset in sorted order."""
    if n_reps <= k:
        return np.arange(n_reps)
    return np.sort(rng.choice(n_reps, size=k, replace=False))


def recorded_sample(outcomes: list[Outcome], per_reason: int) -> list[int]:
    """The first ``per_reason`` successes and the first ``per_reason`` failures of each reason."""
    picked, counts = [], {}
    for i, o in enumerate(outcomes):
        key = "success" if o.success else o.failure
        if counts.get(key, 0) < per_reason:
            counts[key] = counts.get(key, 0) + 1
            picked.append(i)
    return picked


def run_evaluate(clusters: str, grasps: str, convex: str, mesh_store: str, gripper_dir: str, object_id: str,
                 out: str, recording: str, params: dict, config_seed: int, threads: int = 1) -> dict:
    gripper = load_gripper(gripper_dir)
    workers = params["workers"] or threads
    protocol = protocol_for(params, gripper)

    def compute():
        reps = read_arrays(clusters, ["representatives"])["representatives"]
        g = read_arrays(grasps, ["object_from_gripper", "width"])
        k = int(per_gripper(params, "max_grasps", gripper.name))
        chosen = reps[choose(len(reps), k, seeds.rng_for(config_seed, object_id, "evaluate", gripper.name))]
        obj = object_model(convex, mesh_store, params)
        poses, widths = g["object_from_gripper"][chosen], g["width"][chosen]
        try:
            labels = evaluate_robust(obj, gripper, poses, widths, params,
                                     trials_for(params, config_seed, object_id, gripper.name, chosen), workers)
        except EngineModelError as e:  # named once, whether or not the engine's message names itself
            prefix = f"engine {engine_name(params)}: "
            raise Rejection(object_id, "evaluate", str(e) if str(e).startswith(prefix) else prefix + str(e)) from e
        arrays = robust_arrays(labels, params, protocol)
        arrays["grasp_index"] = Array(chosen.astype(np.int64), ("grasp",), None,
                                      {"description": "index into collision_free.zarr"})
        arrays["object_from_gripper"] = Array(poses, ("grasp", "row", "col"), "m")
        arrays["width"] = Array(widths, ("grasp",), "m")
        record = robust_summary(labels, params)
        record.update({"mass_kg": obj.mass, "friction": params["friction"], "center_mass": obj.com.tolist(),
                       "representatives": int(len(reps)), "engine": engine_info(engine_name(params)),
                       **representation_record(obj, params), **parts_figures(read_meta(convex)["record"])})
        write_recording(recording, object_id, gripper, obj, poses, widths, [lb.outcomes[0] for lb in labels], params,
                        workers, [lb.probability for lb in labels], [lb.stops[0] if lb.stops else 0.0 for lb in labels])
        return arrays, record

    meta = run_stage(out=out, stage="evaluate", object_id=object_id, params=params, gripper=gripper.name,
                     inputs={"clusters": clusters, "grasps": grasps, "convex": convex, "mesh": mesh_store,
                             "gripper": gripper.path}, compute=compute, seed=config_seed)
    if meta["status"] != "ok" and not Path(recording).exists():
        _empty_recording(recording, object_id, gripper, meta)
    return meta


def write_recording(path, object_id, gripper, obj, poses, widths, outcomes, params, workers: int = 1,
                    probabilities=None, stops=None) -> list[int]:
    """Re-simulate the recorded sample of nominal trials (in ``workers`` processes) with its
    states, each from where its hand started (``stops``: the nominal trials' stop distances,
    :func:`trial_starts`; none: at their poses), check each label against the first run, and
    write the recording (with each grasp's success probability over its trials, where given). A
    nominal trial whose hand stopped with nothing between its pads was not simulated: its label
    alone is recorded."""
    from .record import Recorder
    from .robust import NOMINAL

    stops = np.zeros(len(outcomes)) if stops is None else np.asarray(stops, dtype=np.float64)
    picked = recorded_sample(outcomes, params["record_per_reason"])
    blocked = {i for i in picked if not_simulated(stops[i], outcomes[i].failure)}
    run = [i for i in picked if i not in blocked]
    starts = np.array([stopped_base(poses[i], NOMINAL, gripper, float(widths[i]), float(stops[i])) for i in run])
    again = dict(zip(run, evaluate_grasps(obj, gripper, starts, widths[run], params, workers, keep_trajectory=True)
                     if run else []))
    for i in blocked:
        again[i] = not_simulated_collision()
    tmp = str(partial_path(path))
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    rec = Recorder(tmp, object_id, gripper.name, obj.vertices, obj.faces,
                   {"object_id": object_id, "gripper": gripper.name, "friction": params["friction"],
                    "mass_kg": obj.mass, "dt": params["dt"]})
    for i, o in ((i, again[i]) for i in picked):
        if (o.success, o.failure) != (outcomes[i].success, outcomes[i].failure):
            raise RuntimeError(f"{object_id} ({gripper.name}): grasp {i} simulated again gave {o.failure!r}, "
                               f"first {outcomes[i].failure!r}: the simulation is not deterministic")
        label = {"success": o.success, "failure": o.failure, "phase": o.failure_phase, "time": round(o.failure_time, 4)}
        if probabilities is not None:
            label["success_probability"] = round(float(probabilities[i]), 4)
        rec.log_grasp(i, label, o.trajectory)
    rec.close()
    os.replace(tmp, path)
    return picked


def _empty_recording(path, object_id, gripper, meta):
    from .record import Recorder

    tmp = str(partial_path(path))
    rec = Recorder(tmp, object_id, gripper.name, np.zeros((0, 3)), np.zeros((0, 3), int),
                   {"status": meta["status"], "reason": meta.get("reason")})
    rec.close()
    os.replace(tmp, path)


def outcome_dict(o: Outcome) -> dict:
    d = asdict(o)
    d.pop("trajectory")
    return d
