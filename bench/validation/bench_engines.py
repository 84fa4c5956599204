"""The physics engines side by side: the same trials in SAPIEN, MuJoCo (C, CPU) and MJX, their
labels' agreement, the correlation of their success probabilities, their speed, and each engine
held to its own high-accuracy reference.

    python bench/validation/bench_engines.py [--results results] [--objects a b ...] [--max-grasps N]
        [--mjx-objects a b ...] [--mjx-grasps 8] [--mujoco JSON]
        [--graspa sapien=graspa mujoco=graspa_mujoco] [--acronym sapien=acronym400 mujoco=acronym400_mujoco]
        [--name engines]

- **Default objects** (``--results``: a finished SAPIEN run's results/, e.g. the README's first
  command): for every object and gripper, every stored trial of every evaluated grasp (the trials'
  settings as the eval store recorded them) runs again in ``mujoco`` (one batch per object and
  gripper, one thread). Reported: agreement on each trial's label and on the robust label
  (``success``), Pearson and Spearman correlation of p, both engines' success rates and failure
  reasons, and MuJoCo's trials and world-steps per CPU second (model compilation apart).
- **MuJoCo's own reference**: the nominal trials again at half the time step (``check_every``
  doubled, so the checks fall at the same times) and twice the solver and line-search iterations;
  agreement of the nominal label (target: 98%).
- **MJX** (``--mjx-objects``; JAX's CPU backend here): the first ``--mjx-grasps`` grasps' trials
  of those objects in ``mjx`` against ``mujoco`` on the same trials: label agreement, the largest
  closed-width difference, and compile and run times; and MJX against its own reference (those
  grasps' nominal trials at half the step and twice the iterations, as MuJoCo's).
- **Real robot and ACRONYM**: the JSONs of ``bench_graspa.py --engine E --name RUN`` and
  ``bench_acronym_evaluate.py --engine E --name RUN`` runs, one per engine, read from where those
  runs wrote them (bench/results/RUN.json, or the ``--out`` folder), and the ACRONYM runs' eval
  stores from their scratch folder (bench/out/RUN_<object>_eval.zarr; for ``--smoke``, the
  ``--out`` folder, default bench/out/smoke/): AUROC of p per engine, and agreement and p
  correlation between the engines on the same grasps.

``--smoke`` (seconds, what the tests run): ``_common.smoke_results()`` (one small object, both
grippers) as ``--results``, its first 2 evaluated grasps per gripper (``SMOKE``; explicit options
still win), MJX only if asked for; ``--graspa``/``--acronym`` read smoke runs of those benches
from the same ``--out`` folder.

Prints tables and writes bench/results/NAME.json. Targets (the engines issue): mujoco at least 40
trials per second per core, 98% agreement with its reference, 90% robust-label agreement with
SAPIEN on the default objects, real-robot AUROC within 0.05 of SAPIEN's.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy.stats import pearsonr, spearmanr

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import OUT, RESULTS, parse, results_object, smoke_results, table, write_json  # noqa: E402

from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.physics.audit import stored_trials  # noqa: E402
from graspfactory.physics.protocol import not_simulated_collision  # noqa: E402
from graspfactory.physics.engines import engine  # noqa: E402
from graspfactory.physics.labels import FAILURES  # noqa: E402
from graspfactory.physics.stages import protocol_for  # noqa: E402
from graspfactory.store import read_arrays, read_meta  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
GRIPPERS = ("franka_panda", "robotiq_2f85")
#: what --smoke changes (explicit options still win); --results defaults to smoke_results()
SMOKE = {"max_grasps": 2}


def _corr(a, b) -> dict:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if len(a) < 3 or a.std() == 0 or b.std() == 0:
        return {"pearson": None, "spearman": None}
    return {"pearson": float(pearsonr(a, b).statistic), "spearman": float(spearmanr(a, b).statistic)}


def _failures(outcomes) -> dict:
    out = {}
    for o in outcomes:
        if not o.success:
            out[o.failure] = out.get(o.failure, 0) + 1
    return out


def reference_params(params: dict) -> dict:
    """MuJoCo's high-accuracy reference: half the step, the same check times, twice the iterations."""
    mj = engine("mujoco").settings(params)
    ref = dict(mj, dt=mj["dt"] / 2, check_every=2 * mj["check_every"], iterations=2 * mj["iterations"],
               ls_iterations=2 * mj["ls_iterations"])
    return dict(params, mujoco=ref)


def default_objects(results: Path, objects, max_grasps: int | None, mjx_objects, mjx_grasps: int,
                    mujoco_overrides: dict | None = None) -> dict:
    mj = engine("mujoco")
    rows, mjx_rows = [], []
    totals = {"trials": 0, "cpu_s": 0.0, "steps": 0, "trial_agree": 0, "robust_agree": 0, "grasps": 0,
              "ref_agree": 0}
    p_sapien, p_mujoco = [], []
    for gname in GRIPPERS:
        gripper = load_gripper(REPO / "data" / "grippers" / gname)
        for store in sorted((results / "grasps" / gname).glob("*/eval.zarr")):
            oid = store.parent.name
            if objects and oid not in objects:
                continue
            meta = read_meta(store)
            if meta["status"] != "ok":
                continue
            params = dict(meta["params"], engine="mujoco")
            if mujoco_overrides:
                params["mujoco"] = {**engine("mujoco").settings(params), **mujoco_overrides}
            a = read_arrays(store)
            n = len(a["success"]) if max_grasps is None else min(max_grasps, len(a["success"]))
            k = a["trial_success"].shape[1]
            obj = results_object(results, oid, params)
            poses, widths, trials, blocked = stored_trials(a, gripper, n)
            protocol = protocol_for(params, gripper)
            c0 = time.process_time()
            run = np.flatnonzero(~blocked)  # a trial stopped with nothing between the pads is not simulated
            out = [not_simulated_collision() for _ in trials]
            for i, o in zip(run, mj.simulate_batch(obj, gripper, poses[run], widths[run], params, protocol,
                                                   trials=[trials[i] for i in run], workers=1)):
                out[i] = o
            cpu = time.process_time() - c0
            stats = dict(mj.last_run)
            ts = np.array([o.success for o in out]).reshape(n, k)
            sa = a["trial_success"][:n]
            p = ts.mean(axis=1)
            thr = float(meta["params"]["robust"]["threshold"]) if "robust" in meta["params"] else 0.5
            robust = p >= thr
            # MuJoCo's reference on the nominal trials
            ref = mj.simulate_batch(obj, gripper, a["object_from_gripper"][:n], a["width"][:n],
                                    reference_params(params), protocol, trials=None, workers=1)
            ref_ok = np.array([o.success for o in ref])
            rows.append({"gripper": gname, "object": oid, "parts": len(obj.hulls), "grasps": n, "trials": n * k,
                         "sapien_trial_success": float(sa.mean()), "mujoco_trial_success": float(ts.mean()),
                         "trial_agreement": float((ts == sa).mean()),
                         "sapien_success": float(a["success"][:n].mean()), "mujoco_success": float(robust.mean()),
                         "robust_agreement": float((robust == a["success"][:n]).mean()),
                         "mean_p_sapien": float(a["success_probability"][:n].mean()), "mean_p_mujoco": float(p.mean()),
                         "reference_agreement": float((ref_ok == ts[:, 0]).mean()),
                         "trials_per_cpu_s": n * k / max(cpu - stats["model_s"], 1e-9),
                         "steps_per_cpu_s": stats["steps"] / max(cpu - stats["model_s"], 1e-9),
                         "model_s": stats["model_s"], "cpu_s": cpu,
                         "sapien_failures": {f: int((a["trial_failure"][:n] == FAILURES.index(f)).sum())
                                             for f in FAILURES if f != "none" and (a["trial_failure"][:n] == FAILURES.index(f)).any()},
                         "mujoco_failures": _failures(out)})
            print(f"{gname} {oid}: {rows[-1]['trial_agreement']:.3f} trial, {rows[-1]['robust_agreement']:.3f} robust, "
                  f"ref {rows[-1]['reference_agreement']:.3f}, {rows[-1]['trials_per_cpu_s']:.1f} trials/cpu-s", flush=True)
            p_sapien += a["success_probability"][:n].tolist()
            p_mujoco += p.tolist()
            totals["trials"] += n * k
            totals["cpu_s"] += cpu - stats["model_s"]
            totals["steps"] += stats["steps"]
            totals["trial_agree"] += int((ts == sa).sum())
            totals["robust_agree"] += int((robust == a["success"][:n]).sum())
            totals["grasps"] += n
            totals["ref_agree"] += int((ref_ok == ts[:, 0]).sum())
            if oid in (mjx_objects or []):
                mjx_rows.append(mjx_against_mujoco(obj, gripper, poses, widths, trials, params, protocol,
                                                   min(mjx_grasps, n) * k, out, oid, k))
    summary = {"trials": totals["trials"], "grasps": totals["grasps"],
               "trial_agreement": totals["trial_agree"] / max(totals["trials"], 1),
               "robust_agreement": totals["robust_agree"] / max(totals["grasps"], 1),
               "reference_agreement": totals["ref_agree"] / max(totals["grasps"], 1),  # one nominal trial per grasp
               "trials_per_cpu_s": totals["trials"] / max(totals["cpu_s"], 1e-9),
               "steps_per_cpu_s": totals["steps"] / max(totals["cpu_s"], 1e-9),
               "p_correlation": _corr(p_sapien, p_mujoco)}
    return {"rows": rows, "summary": summary, "mjx": mjx_rows}


def mjx_against_mujoco(obj, gripper, poses, widths, trials, params, protocol, n, mujoco_out, oid, k: int = 1) -> dict:
    try:
        mjx = engine("mjx")
    except ImportError as e:
        return {"object": oid, "gripper": gripper.name, "error": f"mjx not importable: {e}"}
    w0 = time.perf_counter()
    out = mjx.simulate_batch(obj, gripper, poses[:n], widths[:n], dict(params, engine="mjx"), protocol,
                             trials=trials[:n], workers=1)
    wall = time.perf_counter() - w0
    ref = mujoco_out[:n]
    same = [(o.success, o.failure) == (r.success, r.failure) for o, r in zip(out, ref)]
    dw = [abs(o.closed_width - r.closed_width) for o, r in zip(out, ref)
          if np.isfinite(o.closed_width) and np.isfinite(r.closed_width)]
    row = {"object": oid, "gripper": gripper.name, "trials": n, "agreement": float(np.mean(same)),
           "max_closed_width_diff_mm": 1e3 * float(max(dw)) if dw else None, "wall_s": wall,
           "timing": dict(getattr(mjx, "last_timing", {}))}
    # MJX's own reference, as MuJoCo's: the nominal trials (each grasp's first) at half the step
    # and twice the iterations
    nominal = np.arange(0, n, k)
    w1 = time.perf_counter()
    ref_out = mjx.simulate_batch(obj, gripper, poses[nominal], widths[nominal], dict(reference_params(params), engine="mjx"),
                                 protocol, trials=None, workers=1)
    row["reference_grasps"] = len(nominal)
    row["reference_agreement"] = float(np.mean([a.success == out[i].success for a, i in zip(ref_out, nominal)]))
    row["reference_wall_s"] = time.perf_counter() - w1
    print(f"mjx {gripper.name} {oid}: {row['agreement']:.3f} agreement with mujoco on {n} trials, {wall:.1f} s; "
          f"{row['reference_agreement']:.3f} with its own reference on {len(nominal)} nominal trials", flush=True)
    return row


def _runs(specs) -> dict[str, str]:
    return dict(s.split("=", 1) for s in specs or [])


def runs_folder(args) -> Path:
    """Where the other benches' runs wrote their JSON: the --out folder, else bench/results/ (a
    smoke run's: bench/out/smoke/), as ``_common.write_json`` puts them."""
    return Path(args.out) if args.out else (OUT / "smoke" if args.smoke else RESULTS)


def scratch_folder(args) -> Path:
    """Where the ACRONYM runs keep their eval stores: bench/out/, or for --smoke the --out folder
    (default bench/out/smoke/), as ``bench_acronym_evaluate.scratch`` puts them."""
    if args.smoke:
        return Path(args.out) if args.out else OUT / "smoke"
    return OUT


def real_robot(specs, folder: Path) -> dict:
    """AUROC of p per engine on the GRASPA runs (their JSONs in ``folder``), and the engines'
    agreement on the same grasps."""
    runs = {e: json.loads((folder / f"{name}.json").read_text()) for e, name in _runs(specs).items()}
    out = {"per_engine": {}, "pairs": {}}
    for e, r in runs.items():
        ov = r["overall"]
        out["per_engine"][e] = {"grasps": r["grasps"], "auroc_p": ov["grasped"]["p"], "auroc_success": ov["grasped"]["success"],
                                "auroc_nominal": ov["grasped"]["nominal_success"], "our_rate": ov["our_rate"],
                                "real_rate": ov["real_rate"], "auroc_p_stability": ov["stability_1"]["p"],
                                "spearman_rho": r.get("spearman_rho"), "code": r.get("code", {}).get("commit")}
    names = list(runs)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            pa, pb = runs[a]["per_grasp"], runs[b]["per_grasp"]
            sa, sb = np.array(pa["success"]), np.array(pb["success"])
            out["pairs"][f"{a}-{b}"] = {"robust_agreement": float((sa == sb).mean()),
                                        "p": _corr(pa["success_probability"], pb["success_probability"]),
                                        "auroc_p_difference": None if None in (out["per_engine"][a]["auroc_p"], out["per_engine"][b]["auroc_p"])
                                        else out["per_engine"][a]["auroc_p"] - out["per_engine"][b]["auroc_p"]}
    return out


def acronym(specs, folder: Path, scratch: Path) -> dict:
    """AUROC of p per engine and object on the ACRONYM runs (their JSONs in ``folder``, their eval
    stores in ``scratch``), and the engines' agreement."""
    runs = _runs(specs)
    out = {"per_engine": {}, "pairs": {}}
    for e, name in runs.items():
        r = json.loads((folder / f"{name}.json").read_text())
        out["per_engine"][e] = {k: {"auroc_p": v.get("auroc_p"), "robust_success": v.get("robust_success"),
                                    "grasps": v.get("grasps")} for k, v in r.get("auroc_against_flex", {}).items()}
    names = list(runs)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            for obj in out["per_engine"][a]:
                sa_path, sb_path = scratch / f"{runs[a]}_{obj}_eval.zarr", scratch / f"{runs[b]}_{obj}_eval.zarr"
                if not (sa_path.exists() and sb_path.exists()):
                    continue
                x, y = read_arrays(sa_path), read_arrays(sb_path)
                out["pairs"][f"{a}-{b} {obj}"] = {"robust_agreement": float((x["success"] == y["success"]).mean()),
                                                  "trial_agreement": float((x["trial_success"] == y["trial_success"]).mean()),
                                                  "p": _corr(x["success_probability"], y["success_probability"])}
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results", default=None, help="a finished SAPIEN run's results/ ('' for none; default: "
                                                    "results/, with --smoke _common.smoke_results())")
    ap.add_argument("--objects", nargs="+", default=None)
    ap.add_argument("--max-grasps", type=int, default=None, help="per object and gripper (default: all evaluated)")
    ap.add_argument("--mjx-objects", nargs="*", default=[])
    ap.add_argument("--mjx-grasps", type=int, default=8)
    ap.add_argument("--graspa", nargs="*", default=None, metavar="ENGINE=RUN")
    ap.add_argument("--acronym", nargs="*", default=None, metavar="ENGINE=RUN")
    ap.add_argument("--mujoco", default=None, metavar="JSON",
                    help='evaluate.mujoco settings over the config\'s, e.g. \'{"solimp": [0.95, 0.99, 0.001]}\'')
    ap.add_argument("--name", default="engines")
    if "--smoke" in (sys.argv[1:] if argv is None else argv):
        ap.set_defaults(**SMOKE)
    args = parse(ap, argv, __file__)
    if args.results is None:
        args.results = str(smoke_results() if args.smoke else REPO / "results")
    payload = {}
    results = Path(args.results)
    if args.results and (results / "grasps").exists():
        overrides = json.loads(args.mujoco) if args.mujoco else None
        d = default_objects(results, args.objects, args.max_grasps, args.mjx_objects, args.mjx_grasps, overrides)
        payload["default_objects"] = d
        payload["mujoco_overrides"] = overrides
        print(table(d["rows"] or [{}], ["gripper", "object", "parts", "trials", "sapien_trial_success", "mujoco_trial_success",
                                "trial_agreement", "robust_agreement", "mean_p_sapien", "mean_p_mujoco",
                                "reference_agreement", "trials_per_cpu_s", "model_s"]))
        print("default objects, all:", json.dumps(d["summary"]))
        if d["mjx"]:
            print(table(d["mjx"], ["gripper", "object", "trials", "agreement", "max_closed_width_diff_mm", "wall_s",
                                   "reference_grasps", "reference_agreement"]))
    if args.graspa:
        payload["graspa"] = real_robot(args.graspa, runs_folder(args))
        print("real robot (GRASPA):", json.dumps(payload["graspa"], indent=1))
    if args.acronym:
        payload["acronym"] = acronym(args.acronym, runs_folder(args), scratch_folder(args))
        print("ACRONYM:", json.dumps(payload["acronym"], indent=1))
    print("json:", write_json(args.name, payload, args))


if __name__ == "__main__":
    main()
