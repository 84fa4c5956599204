"""MJX end to end on one object's batch: trials per second and compile time, on a GPU where JAX
has one (the device machine) and on JAX's CPU backend otherwise, with the labels checked against
the MuJoCo C engine's on the same trials.

Two steps, because the GPU machine has neither the pipeline's packages nor its results:

    # here: one object's real trials (its stored grasps x K trials) and the mujoco engine's labels
    python bench/bench_mjx_gpu.py --prepare [--results results] [--objects hanger] [--grippers franka_panda]

    # there (or here): MJX on batches of N worlds (the prepared trials, repeated to fill N)
    python bench/bench_mjx_gpu.py [--sizes 512 2048 8192] [--json FILE]

``--prepare`` writes bench/out/gpu/<gripper>_<object>.npz (the convex parts, mass, every world's
pose, width and trial, the evaluate settings, the gripper's spec and the mujoco engine's outcome of
each trial). A run reads every such file and, per batch size, runs ``mjx.simulate_batch`` twice:
the first call compiles and runs, the second only runs (the compiled chunk is cached per model and
batch size). It reports the compile time apart from the run, trials and world-steps per second
end to end (the second call: model transfer, every chunk, the protocol's checks on the host), and
the share of the prepared trials whose label (success, failure) matches mujoco's.

On the device machine (Python 3.12, JAX with its CUDA plugin, no registry), with the wheels it
lacks carried in bench/out/gpu/wheels (mujoco-core, mujoco-mjx, trimesh; 18 MB):

    python3 -m pip install -q --no-deps --no-index --target /tmp/pp bench/out/gpu/wheels/*.whl && \\
      PYTHONPATH=/tmp/pp:workflow python3 bench/perf/bench_mjx_gpu.py --out $OUT

``--smoke``: both steps in one call, small: ``--prepare`` from ``_common.smoke_results`` on a box
(``_common.smoke_box_manifest``: one convex part; MJX's compile on a CPU grows with the parts, and
the default smoke object's eight take minutes; the Panda: 3 grasps x its robust trials) into
bench/out/smoke/gpu/, then one batch of 4 worlds on JAX's CPU backend (``evaluate.mjx.device:
cpu``), with no persistent compile cache. A box in a batch of 4 is the shape class the MJX unit
tests compile, so in their process (tests/unit/test_mjx.py runs this smoke) the run reuses that
compile.

The run's path imports only the standard library, NumPy, JAX, MuJoCo (MJX) and the package's
engine modules (from workflow/ on the path), in the functions that need them: the GPU machine has
no more. Prints a table and writes its JSON with ``_common.write_json`` (stamped; default
bench/results/mjx_gpu.json, ``--out DIR`` for DIR/mjx_gpu.json; ``--json FILE`` names the file
itself). Target (the engines issue): at
least 2,000 trials per second on one H100-class GPU, compile time reported apart.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(REPO / "workflow"))
from _common import OUT, parse, results_object, table, write_json  # noqa: E402  (the standard library only)

GPU_DIR = OUT / "gpu"
SMOKE_GPU_DIR = OUT / "smoke" / "gpu"
SMOKE_MJX = "box"  # the smoke's object: a box, one convex part (see --smoke)


def prepare(results: Path, objects: list[str], grippers: list[str], gpu_dir: Path = GPU_DIR) -> None:
    from graspfactory.grippers import load_gripper
    from graspfactory.physics.audit import stored_trials
    from graspfactory.physics.engines import mujoco
    from graspfactory.physics.labels import FAILURES
    from graspfactory.physics.stages import protocol_for
    from graspfactory.store import read_arrays, read_meta

    gpu_dir.mkdir(parents=True, exist_ok=True)
    for gname in grippers:
        gripper = load_gripper(REPO / "data" / "grippers" / gname)
        for oid in objects:
            store = results / "grasps" / gname / oid / "eval.zarr"
            meta = read_meta(store)
            params = dict(meta["params"], engine="mjx")
            a = read_arrays(store)
            obj = results_object(results, oid, params)
            poses, widths, trials, blocked = stored_trials(a, gripper)
            keep = np.flatnonzero(~blocked)  # a trial stopped with nothing between the pads is not simulated
            poses, widths, trials = poses[keep], widths[keep], [trials[i] for i in keep]
            out = mujoco.simulate_batch(obj, gripper, poses, widths, params, protocol_for(params, gripper),
                                        trials=trials)
            path = gpu_dir / f"{gname}_{oid}.npz"
            np.savez_compressed(
                path, hull_sizes=np.array([len(h) for h in obj.hulls]), hulls=np.concatenate(obj.hulls),
                mass=obj.mass, volume=obj.volume, com=obj.com, poses=poses, widths=widths,
                trials=np.array([[t.friction_scale, t.mass_scale, t.force_scale, *t.translation, *t.rotation]
                                 for t in trials]),
                params=json.dumps(params), gripper=json.dumps(gripper.spec),
                mujoco_success=np.array([o.success for o in out]),
                mujoco_failure=np.array([FAILURES.index(o.failure) for o in out]),
                mujoco_steps=mujoco.last_run["steps"])
            print(f"{path}: {len(trials)} trials of {oid} ({len(obj.hulls)} parts), mujoco success "
                  f"{np.mean([o.success for o in out]):.3f}")


def _load(path: Path):
    from graspfactory.grippers import Gripper
    from graspfactory.physics.protocol import ObjectModel
    from graspfactory.physics.robust import Trial

    z = np.load(path)
    hulls = np.split(z["hulls"], np.cumsum(z["hull_sizes"])[:-1])
    obj = ObjectModel(hulls, float(z["mass"]), float(z["volume"]), z["com"])
    spec = json.loads(str(z["gripper"]))
    gripper = Gripper(spec["name"], spec, path)
    trials = [Trial(float(r[0]), float(r[1]), float(r[2]), tuple(map(float, r[3:6])), tuple(map(float, r[6:9])))
              for r in z["trials"]]
    return obj, gripper, z["poses"], z["widths"], trials, json.loads(str(z["params"])), z


def run(sizes: list[int], only: list[str] | None = None, gpu_dir: Path = GPU_DIR,
        mjx_settings: dict | None = None) -> dict:
    """The prepared batches of ``gpu_dir`` at each size; ``mjx_settings`` override the prepared
    ``evaluate.mjx`` settings (the device, the compile cache). The JSON's payload."""
    import jax

    from graspfactory.physics.engines import mjx
    from graspfactory.physics.labels import FAILURES
    from graspfactory.physics.stages import protocol_for

    files = [f for f in sorted(gpu_dir.glob("*.npz")) if not only or f.stem in only]
    if not files:
        raise SystemExit(f"no prepared batches in {gpu_dir}: run with --prepare first")
    devices = [str(d) for d in jax.devices()]
    print("JAX", jax.__version__, "devices", devices)
    rows = []
    for f in files:
        obj, gripper, poses, widths, trials, params, z = _load(f)
        if mjx_settings:
            params = dict(params, mjx=dict(params.get("mjx") or {}, **mjx_settings))
        protocol = protocol_for(params, gripper)
        m = len(trials)
        for n in sizes:
            idx = np.arange(n) % m
            t0 = time.perf_counter()
            first = mjx.simulate_batch(obj, gripper, poses[idx], widths[idx], params, protocol,
                                       trials=[trials[i] for i in idx])
            t_first = time.perf_counter() - t0
            timing_first = dict(mjx.last_timing)
            t0 = time.perf_counter()
            again = mjx.simulate_batch(obj, gripper, poses[idx], widths[idx], params, protocol,
                                       trials=[trials[i] for i in idx])
            t_run = time.perf_counter() - t0
            timing = dict(mjx.last_timing)
            k = min(n, m)
            same = np.mean([(o.success, FAILURES.index(o.failure)) == (bool(z["mujoco_success"][i]), int(z["mujoco_failure"][i]))
                            for i, o in zip(range(k), again[:k])])
            repeat = all((a.success, a.failure) == (b.success, b.failure) for a, b in zip(first, again))
            rows.append({"batch": f.stem, "parts": len(obj.hulls), "worlds": n, "first_call_s": round(t_first, 2),
                         "compile_s": round(t_first - t_run, 2), "run_s": round(t_run, 2),
                         "trials_per_s": round(n / t_run, 1),
                         # world-steps: the chunked steps run times the worlds stepped
                         "world_steps_per_s": round(timing["steps"] * n / t_run, 1) if timing.get("steps") else None,
                         "agreement_mujoco": round(float(same), 4), "labels_repeat": repeat,
                         "timing_first": timing_first, "timing": timing})
            print(json.dumps(rows[-1]), flush=True)
    print(table(rows, ["batch", "parts", "worlds", "compile_s", "run_s", "trials_per_s", "world_steps_per_s",
                       "agreement_mujoco", "labels_repeat"]))
    return {"devices": devices, "jax": jax.__version__, "python": platform.python_version(), "rows": rows}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--prepare", action="store_true")
    ap.add_argument("--results", default=str(REPO / "results"))
    ap.add_argument("--objects", nargs="+", default=["hanger"])
    ap.add_argument("--grippers", nargs="+", default=["franka_panda"])
    ap.add_argument("--sizes", nargs="+", type=int, default=[512, 2048, 8192])
    ap.add_argument("--name", default="mjx_gpu", help="the JSON's name (NAME.json)")
    ap.add_argument("--json", default=None, help="the JSON's file (its folder and name: --out and --name)")
    ap.add_argument("--batches", nargs="*", default=None, help="only these prepared batches (GRIPPER_OBJECT)")
    args = parse(ap, argv, __file__)
    if args.json:
        json_path = Path(args.json)
        args.out, args.name = str(json_path.parent), json_path.name.removesuffix(".json")
    if args.smoke:  # both steps, one small object, a batch of 4 on the CPU
        from _common import smoke_box_manifest, smoke_results

        prepare(smoke_results(SMOKE_MJX, smoke_box_manifest()), [SMOKE_MJX], ["franka_panda"], SMOKE_GPU_DIR)
        payload = run([4], [f"franka_panda_{SMOKE_MJX}"], SMOKE_GPU_DIR, {"device": "cpu", "compile_cache": None})
    elif args.prepare:
        prepare(Path(args.results), args.objects, args.grippers)
        return
    else:
        payload = run(args.sizes, args.batches)
    print("json:", write_json(args.name, payload, args))


if __name__ == "__main__":
    main()
