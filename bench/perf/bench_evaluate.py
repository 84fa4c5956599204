"""evaluate: grasps per second per core, simulation only and over whole jobs, and agreement of the
labels with high-accuracy references, on the default objects and on objects no setting was tuned on.

Object sets (``--objects``):

- ``default``: the thirteen default objects (data/objects/manifest.tsv). The evaluator's settings
  were tuned on their first representatives, so agreement here is the tuning set's.
- ``thingi10k-clean``: Thingi10K's clean meshes (../shared/validation/thingi10k-defects/clean, in
  mm), which played no part in tuning; ``--max-objects`` of them, evenly spaced in id order. They
  are boxes, wedges, tetrahedra and plates: convex, one part each. ``thingi10k-complex`` (or any
  other folder there, ``thingi10k-FOLDER``) takes that folder's meshes alike, non-convex ones
  among them; those the repair rejects are skipped.

Each object goes through the pipeline's own stage functions, as the workflow runs them (import,
repair, decimate, decompose, sample, collide, cluster, with the config's settings and seeds),
into bench/out/evaluate_objects/<set>/results/, laid out like a run's results/ (``--results DIR``
reads a finished run's stores instead, for the default set). Then, per object and gripper:

- **whole job**: ``graspfactory stage evaluate`` as the workflow's rule calls it (a fresh process,
  ``--threads 1``, --per-object representatives): start-up, loading, every grasp's robust trials
  (``evaluate.robust.trials``; ``whole_job_trials_per_cpu_s`` counts them), the recording's
  re-simulations and the store. Its grasps, and its nominal trials' labels, are what the rest of
  the bench uses: the agreement below is the nominal label's.
- **simulation only**: the same grasps simulated again in this process, timed alone (and checked
  to give the whole job's labels).
- **references**, each on the same grasps, agreement on the success label (and, for every run,
  the largest mean grip force of a grasp, ``max_mean_contact_force``, where a solver glitch shows):
  - ``derived``: the fast settings at half the time step, twice the velocity iterations and
    twice the position iterations or :data:`REFERENCE_ITERATIONS`, whichever is more (every other
    setting shared: PCM, contact offset, contact-check stride, the early end of closing);
  - ``independent_pcm_on`` / ``independent_pcm_off``: the same step and iterations, and also
    half the contact offset, contacts checked every step, closing run to the end of its ramp (no
    ``grip_hold``), with PCM on / off for both grippers.
  What every reference shares with the fast run: the hand and object model (masses, friction,
  drive gains, the finger armature, which models the gearbox and is not a numerical setting), the
  protocol and the success criteria (``max_slip``, ``contact_grace``: what counts as holding).
- **variants** (``--variants``, default all of :data:`VARIANTS`): the fast settings moved one at
  a time (each gripper's position iterations times 2 and 4, twice the velocity iterations, half
  the step), each simulated on the same grasps and held to the same references
  (``variants_summary``, with the fast run's own row first): whether the fast labels would
  converge by a cheaper step than the references', and at what cost.

``--set KEY=VALUE`` overrides an evaluate setting of the fast run (the references are derived from
it); ``--ref-set KEY=VALUE`` overrides a setting of every reference after that, for example
``--ref-set position_iterations=240 --ref-set velocity_iterations=8`` to hold a run to a fixed,
stronger reference. ``--references`` picks which references run.

    python bench/bench_evaluate.py [--objects default thingi10k-clean] [--per-object 12]
        [--max-objects 10] [--references derived independent_pcm_on independent_pcm_off]
        [--set KEY=VALUE ...] [--ref-set KEY=VALUE ...] [--results DIR] [--reuse] [--name evaluate]

``--smoke``: the default set on ``_common.smoke_results()`` (one object, its small config), the
first gripper, two grasps, the ``derived`` reference (unless ``--references`` names others);
scratch under bench/out/smoke/evaluate_objects/.

Single process: rates are per core, both per wall second (``*_per_s``) and per CPU second of the
process (``*_per_cpu_s``: this process's, or the job's user + system time), which a machine shared
with other work slows far less. Prints tables and writes bench/out/<name>.json. Targets: 10
grasps/s per core, 98% agreement.
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import (OUT, parse as parse_bench_args, prepare_object, results_object, smoke_config, smoke_results,  # noqa: E402
                     table, write_json)

from graspfactory.config import load_config  # noqa: E402
from graspfactory.grippers import load_gripper  # noqa: E402
from graspfactory.objects import read_manifest, write_manifest  # noqa: E402
from graspfactory.physics.stages import evaluate_grasps  # noqa: E402
from graspfactory.store import read_arrays, read_meta  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
THINGI = REPO.parent / "shared" / "validation" / "thingi10k-defects"
REFERENCES = ("derived", "independent_pcm_on", "independent_pcm_off")
#: the fewest position iterations a reference runs at (else twice the fast run's). A reference is
#: one only where its labels have stopped moving with its iterations. Measured on Thingi10K's
#: prism 96583 (12 of the 2F-85's grasps across its end faces, independent settings, PCM off):
#: 10, 5, 9, 12 and 12 held at 15, 30, 60, 120 and 240 iterations, every loss a grip that gave way
#: in the half turn under a load of about 0.4 N against a 64 N squeeze per pad; with PCM on, 12 at
#: 30, 120 and 240. Chosen on that convergence, after the 30-iteration reference's 80.8% on
#: Thingi10K had been seen (docs/decisions.md)
REFERENCE_ITERATIONS = 120


#: the fast settings moved one at a time (each gripper's position iterations times 2 and 4, twice
#: the velocity iterations, half the step), simulated on the same grasps and held to the same
#: references: whether the fast labels would converge by any one cheaper step than the references'
VARIANTS = ("position_x2", "position_x4", "velocity_x2", "half_step")


def _positions(fast: dict, f) -> dict:
    """``fast`` with ``f`` applied to every position-iteration count (each gripper's, or the one
    for all, and the default)."""
    pos = fast["position_iterations"]
    pos = {g: f(int(v)) for g, v in pos.items()} if isinstance(pos, dict) else f(int(pos))
    return dict(fast, position_iterations=pos, default_position_iterations=f(int(fast.get("default_position_iterations", 15))))


def variants(fast: dict, names) -> dict[str, dict]:
    out = {"position_x2": _positions(fast, lambda v: 2 * v),
           "position_x4": _positions(fast, lambda v: 4 * v),
           "velocity_x2": dict(fast, velocity_iterations=2 * fast["velocity_iterations"]),
           "half_step": dict(fast, dt=fast["dt"] / 2)}
    return {k: v for k, v in out.items() if k in names}


def references(fast: dict, grippers: list[str], ref_overrides: dict, names) -> dict[str, dict]:
    finer = dict(_positions(fast, lambda v: max(2 * v, REFERENCE_ITERATIONS)), dt=fast["dt"] / 2,
                 velocity_iterations=2 * fast["velocity_iterations"])
    independent = dict(finer, contact_offset=fast["contact_offset"] / 2, check_every=1, grip_hold=None)
    out = {"derived": finer,
           "independent_pcm_on": dict(independent, pcm={g: True for g in grippers}, default_pcm=True),
           "independent_pcm_off": dict(independent, pcm={g: False for g in grippers}, default_pcm=False)}
    out = {k: v for k, v in out.items() if k in names}
    if ref_overrides:
        out = {k: load_config(REPO / "config.yaml", overrides={"evaluate": dict(v, **ref_overrides)})["evaluate"]
               for k, v in out.items()}
    return out


def _git(*args) -> str:
    p = subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True)
    return p.stdout.strip()


def manifest_for(set_name: str, root: Path, max_objects: int) -> tuple[Path, list[str]]:
    if set_name == "default":
        path = REPO / "data/objects/manifest.tsv"
        return path, [e.object_id for e in read_manifest(path)]
    if set_name.startswith("thingi10k-") and (THINGI / set_name.removeprefix("thingi10k-")).is_dir():
        path = root / "manifest.tsv"
        folder = set_name.removeprefix("thingi10k-")
        write_manifest(THINGI / folder, path, "mm", source=f"Thingi10K (thingi10k-defects/{folder})")
        ids = [e.object_id for e in read_manifest(path)]
        if len(ids) > max_objects:  # evenly spaced in id order: boxes, plates, tetrahedra, wedges
            ids = [ids[i] for i in np.linspace(0, len(ids) - 1, max_objects).round().astype(int)]
        return path, ids
    raise SystemExit(f"unknown object set {set_name!r}")


def whole_job(res: Path, oid: str, gname: str, params: dict, n: int, seed: int,
              out_dir: Path) -> tuple[float, float, Path]:
    """The evaluate rule's command on one object (threads 1, n representatives); wall and CPU
    seconds (the child's user + system time)."""
    d = res / "grasps" / gname / oid
    out_dir.mkdir(parents=True, exist_ok=True)
    store, rec = out_dir / "eval.zarr", out_dir / "eval.rrd"
    for p in (store, rec):
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists():
            p.unlink()
    exe = Path(sys.executable).parent / "graspfactory"
    cmd = [str(exe), "stage", "evaluate", "--clusters", str(d / "clusters.zarr"), "--grasps", str(d / "collision_free.zarr"),
           "--convex", str(res / "objects" / oid / "convex.zarr"), "--mesh", str(res / "objects" / oid / "repair.zarr"),
           "--gripper", str(REPO / "data/grippers" / gname / "gripper.yaml"), "--object", oid, "--out", str(store),
           "--out-recording", str(rec), "--threads", "1",
           "--params", json.dumps(dict(params, max_grasps={gname: n})), "--seed", str(seed)]
    r0, t = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall, r1 = time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit(f"evaluate job failed ({gname} {oid}):\n{p.stderr[-3000:]}")
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime), store


def bench_set(set_name: str, args, cfg: dict, refs: dict[str, dict], checkpoint=lambda rows: None,
              fast_variants: dict[str, dict] | None = None) -> tuple[list[dict], dict]:
    fast = cfg["evaluate"]
    root = (OUT / "smoke" if args.smoke else OUT) / "evaluate_objects" / set_name
    if args.results and set_name == "default":
        res, manifest, prep = Path(args.results), None, {}
        ids = sorted(p.name for p in (res / "objects").iterdir())
    else:
        if root.exists() and not args.reuse:
            shutil.rmtree(root)
        root.mkdir(parents=True, exist_ok=True)
        res = root / "results"
        manifest, ids = manifest_for(set_name, root, args.max_objects)
        prep = {}
        for oid in ids:
            t = prepare_object(manifest, oid, res, cfg, args.reuse)
            prep[oid] = t
            print(f"  [{set_name}] prepared {oid}: " + ", ".join(f"{k} {v:.1f} s" for k, v in t.items()),
                  file=sys.stderr, flush=True)
    rows = []
    for gname in cfg["grippers"]:
        gripper = load_gripper(REPO / "data/grippers" / gname)
        for oid in ids:
            d = res / "grasps" / gname / oid
            if read_meta(d / "clusters.zarr")["status"] != "ok" or read_meta(res / "objects" / oid / "convex.zarr")["status"] != "ok":
                rows.append({"set": set_name, "gripper": gname, "object": oid, "grasps": 0, "skipped": "rejected upstream"})
                continue
            n_reps = len(read_arrays(d / "clusters.zarr", ["representatives"])["representatives"])
            n = min(args.per_object, n_reps)
            if n == 0:
                rows.append({"set": set_name, "gripper": gname, "object": oid, "grasps": 0,
                             "skipped": "no collision-free grasps"})
                continue
            job_s, job_cpu, store = whole_job(res, oid, gname, fast, n, cfg["seed"], root / "jobs" / gname / oid)
            ev = read_arrays(store, ["object_from_gripper", "width", "nominal_success", "trial_success"])
            k_trials = int(ev["trial_success"].shape[1])  # the job runs every grasp's robust trials
            P, W = ev["object_from_gripper"], ev["width"]
            obj = results_object(res, oid, fast)
            t, c = time.perf_counter(), time.process_time()
            lab_fast = evaluate_grasps(obj, gripper, P, W, fast, workers=1)
            sim_s, sim_cpu = time.perf_counter() - t, time.process_time() - c
            ok_fast = np.array([x.success for x in lab_fast])
            # the same code gives the same labels in the job and here; a difference means the
            # code changed under the bench (a shared working tree), and the row says so
            match = bool(np.array_equal(ok_fast, ev["nominal_success"].astype(bool)))
            if not match:
                print(f"  WARNING {gname} {oid}: the in-process labels differ from the job's", file=sys.stderr)
            row = {"set": set_name, "gripper": gname, "object": oid, "grasps": n, "hulls": len(obj.hulls),
                   "sim_per_s": n / sim_s, "sim_s": sim_s, "whole_job_s": job_s, "whole_job_per_s": n / job_s,
                   "sim_cpu_s": sim_cpu, "sim_per_cpu_s": n / sim_cpu, "whole_job_cpu_s": job_cpu,
                   "whole_job_per_cpu_s": n / job_cpu, "trials": k_trials,
                   "whole_job_trials_per_cpu_s": n * k_trials / job_cpu,
                   # beyond the job's simulations (K per grasp, each about as long as the nominal one)
                   "job_overhead_s": job_s - k_trials * sim_s, "job_overhead_cpu_s": job_cpu - k_trials * sim_cpu, "job_labels_match": match, "success_rate": float(ok_fast.mean()),
                   "max_mean_contact_force": float(np.nanmax([x.mean_contact_force for x in lab_fast]))}
            ref_ok = {}
            for rname, rparams in refs.items():
                t, c = time.perf_counter(), time.process_time()
                lab = evaluate_grasps(obj, gripper, P, W, rparams, workers=1)
                row[f"{rname}_per_s"] = n / (time.perf_counter() - t)
                row[f"{rname}_per_cpu_s"] = n / (time.process_time() - c)
                ok = np.array([x.success for x in lab])
                row[f"{rname}_agreement"] = float(np.mean(ok == ok_fast))
                row[f"{rname}_success_rate"] = float(ok.mean())
                row[f"{rname}_max_mean_contact_force"] = float(np.nanmax([x.mean_contact_force for x in lab]))
                row[f"{rname}_disagree"] = [int(i) for i in np.nonzero(ok != ok_fast)[0]]
                ref_ok[rname] = ok
            for vname, vparams in (fast_variants or {}).items():
                c = time.process_time()
                lab = evaluate_grasps(obj, gripper, P, W, vparams, workers=1)
                cpu = time.process_time() - c
                ok = np.array([x.success for x in lab])
                v = {"cpu_s": cpu, "success_rate": float(ok.mean()),
                     "max_mean_contact_force": float(np.nanmax([x.mean_contact_force for x in lab])),
                     "differs_from_fast": [int(i) for i in np.nonzero(ok != ok_fast)[0]]}
                for rname, rok in ref_ok.items():
                    v[f"{rname}_agreement"] = float(np.mean(ok == rok))
                    v[f"{rname}_disagree"] = [int(i) for i in np.nonzero(ok != rok)[0]]
                row.setdefault("variants", {})[vname] = v
            print(f"  [{set_name}] {gname} {oid}: {n} grasps, sim {n / sim_s:.1f}/s, whole job {job_s:.1f} s; "
                  + ", ".join(f"{r} {row[f'{r}_agreement']:.2f}" for r in refs), file=sys.stderr, flush=True)
            rows.append(row)
            checkpoint(rows)
    return rows, {"objects": ids, "prepare_s": prep, "results": str(res)}


def summarise_variants(rows: list[dict], refs) -> list[dict]:
    """Per set, gripper and setting (the fast run itself first, then each variant): the grasps'
    agreement with each reference, CPU-s per grasp (simulation alone), the largest mean grip."""
    out = []
    for key in sorted({(r["set"], r["gripper"]) for r in rows}):
        sel = [r for r in rows if (r["set"], r["gripper"]) == key and r["grasps"] and "variants" in r]
        if not sel:
            continue
        tot = sum(r["grasps"] for r in sel)
        # the fast run's own figures, read as one more variant of each row
        runs = [{"fast": {"cpu_s": r["sim_cpu_s"], "success_rate": r["success_rate"],
                          "max_mean_contact_force": r["max_mean_contact_force"], "differs_from_fast": [],
                          **{f"{n}_agreement": r[f"{n}_agreement"] for n in refs}}, **r["variants"]} for r in sel]
        for vname in runs[0]:
            vs = [run[vname] for run in runs]
            v = {"set": key[0], "gripper": key[1], "variant": vname, "grasps": tot,
                 "cpu_s_per_grasp": sum(x["cpu_s"] for x in vs) / tot,
                 "success_rate": sum(x["success_rate"] * r["grasps"] for x, r in zip(vs, sel)) / tot,
                 "max_mean_contact_force": max(x["max_mean_contact_force"] for x in vs),
                 "differs_from_fast": sum(len(x["differs_from_fast"]) for x in vs)}
            for rname in refs:
                v[f"{rname}_agreement"] = sum(x[f"{rname}_agreement"] * r["grasps"] for x, r in zip(vs, sel)) / tot
            out.append(v)
    return out


def summarise(rows: list[dict], refs) -> list[dict]:
    out = []
    for key in sorted({(r["set"], r["gripper"]) for r in rows}):
        sel = [r for r in rows if (r["set"], r["gripper"]) == key and r["grasps"]]
        if not sel:
            continue
        tot = sum(r["grasps"] for r in sel)
        s = {"set": key[0], "gripper": key[1], "objects": len(sel), "grasps": tot,
             "sim_per_s": tot / sum(r["sim_s"] for r in sel),
             "whole_job_per_s": tot / sum(r["whole_job_s"] for r in sel),
             "sim_per_cpu_s": tot / sum(r["sim_cpu_s"] for r in sel),
             "whole_job_per_cpu_s": tot / sum(r["whole_job_cpu_s"] for r in sel),
             "job_overhead_s_mean": float(np.mean([r["job_overhead_s"] for r in sel])),
             "job_overhead_cpu_s_mean": float(np.mean([r["job_overhead_cpu_s"] for r in sel])),
             "success_rate": sum(r["success_rate"] * r["grasps"] for r in sel) / tot,
             "max_mean_contact_force": max(r["max_mean_contact_force"] for r in sel),
             "jobs_whose_labels_differ": sum(not r["job_labels_match"] for r in sel)}
        for rname in refs:
            s[f"{rname}_agreement"] = sum(r[f"{rname}_agreement"] * r["grasps"] for r in sel) / tot
            s[f"{rname}_disagreements"] = int(sum(len(r[f"{rname}_disagree"]) for r in sel))
            s[f"{rname}_per_s"] = tot / sum(r["grasps"] / r[f"{rname}_per_s"] for r in sel)
            s[f"{rname}_per_cpu_s"] = tot / sum(r["grasps"] / r[f"{rname}_per_cpu_s"] for r in sel)
            s[f"{rname}_max_mean_contact_force"] = max(r[f"{rname}_max_mean_contact_force"] for r in sel)
        out.append(s)
    return out


def main(argv: list[str] | None = None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--objects", nargs="+", default=["default", "thingi10k-clean"],
                    help="default, or thingi10k-FOLDER for a folder of thingi10k-defects (clean, complex, ...)")
    ap.add_argument("--per-object", type=int, default=12, help="grasps per object and gripper")
    ap.add_argument("--max-objects", type=int, default=10, help="objects of a thingi10k set (evenly spaced)")
    ap.add_argument("--variants", nargs="+", default=None, choices=[*VARIANTS, "none"],
                    help=f"the fast settings moved one at a time; default: all ({', '.join(VARIANTS)}); "
                         "with --smoke, half_step")
    ap.add_argument("--references", nargs="+", default=None, choices=list(REFERENCES),
                    help=f"default: all ({', '.join(REFERENCES)}); with --smoke, derived")
    ap.add_argument("--results", default=None, help="a finished run's results/ for the default set (no preparation)")
    ap.add_argument("--reuse", action="store_true", help="keep the prepared stores of an earlier run of this bench")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override an evaluate setting (VALUE is read as JSON)")
    ap.add_argument("--ref-set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a setting of every reference (after it is derived from the fast run)")
    ap.add_argument("--name", default="evaluate", help="name of the JSON written under bench/out/")
    args = parse_bench_args(ap, argv, __file__)

    def parse(pairs):
        out = {}
        for kv in pairs:
            key, _, value = kv.partition("=")
            out[key] = json.loads(value)
        return out

    overrides, ref_overrides = parse(args.set), parse(args.ref_set)
    cfg = load_config(REPO / "config.yaml")
    if overrides:  # validated like any config
        cfg = load_config(REPO / "config.yaml", overrides={"evaluate": dict(cfg["evaluate"], **overrides)})
    if args.smoke:  # the smoke results' one object and config, one gripper, two grasps, one reference
        small = smoke_config()
        cfg = dict(small, evaluate=dict(small["evaluate"], **overrides), grippers=small["grippers"][:1])
        args.objects, args.results = ["default"], str(smoke_results())
        args.per_object = min(args.per_object, 2)
        args.references = args.references or ["derived"]
        args.variants = args.variants or ["half_step"]
    args.references = args.references or list(REFERENCES)
    refs = references(cfg["evaluate"], list(cfg["grippers"]), ref_overrides, args.references)
    fast_variants = variants(cfg["evaluate"], [] if args.variants == ["none"] else (args.variants or VARIANTS))
    code = {"commit": _git("rev-parse", "HEAD"),
            "workflow_uncommitted": _git("status", "--porcelain", "--", "workflow").splitlines(),
            "decompose_last_commit": _git("log", "-1", "--format=%h %s", "--", "workflow/graspfactory/physics/decompose.py"),
            "note": "at the bench's start; this process's imports are from then, each whole job's from its own start"}
    rows, sets, partial = [], {}, []
    for set_name in args.objects:
        # the rows so far, after each object, in <name>.partial.json (a long run stopped early keeps them)
        r, info = bench_set(set_name, args, cfg, refs, lambda new, done=list(rows): partial.append(write_json(
            f"{args.name}.partial", {"rows": done + new, "code": code, "fast": cfg["evaluate"], "references": refs}, args)),
            fast_variants)
        rows += r
        sets[set_name] = info
    cols = ["set", "gripper", "object", "grasps", "hulls", "sim_per_s", "sim_per_cpu_s", "whole_job_per_s",
            "whole_job_per_cpu_s", "job_overhead_s",
            "success_rate"] + [f"{r}_agreement" for r in refs]
    print(table([r for r in rows if r["grasps"]], cols))
    summary = summarise(rows, refs)
    by_variant = summarise_variants(rows, refs)
    print()
    print(table(summary, ["set", "gripper", "objects", "grasps", "sim_per_s", "sim_per_cpu_s", "whole_job_per_s",
                          "whole_job_per_cpu_s", "job_overhead_s_mean",
                          "success_rate"] + [f"{r}_agreement" for r in refs] + [f"{r}_per_s" for r in refs]))
    if by_variant:
        print()
        print(table(by_variant, ["set", "gripper", "variant", "grasps", "cpu_s_per_grasp", "success_rate",
                                 "max_mean_contact_force", "differs_from_fast"] + [f"{r}_agreement" for r in refs]))
    print("json:", write_json(args.name, {"rows": rows, "summary": summary, "variants_summary": by_variant,
                                          "variants": fast_variants, "fast": cfg["evaluate"], "references": refs,
                                          "sets": sets, "per_object": args.per_object, "code": code,
                                          "note": "whole_job: `graspfactory stage evaluate` in a fresh process, --threads 1, "
                                                  "per_object grasps: start-up, loading, labels, recording "
                                                  "re-simulations, store; sim: evaluate_grasps alone"}, args))
    for p in set(partial):  # where write_json put it (--out, --smoke)
        p.unlink(missing_ok=True)


if __name__ == "__main__":
    main()
