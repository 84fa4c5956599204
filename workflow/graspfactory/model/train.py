"""``graspfactory train``: the learned generator (:mod:`.flow`) trained on a dataset's train split.

One model per seed (``OUT/seed<k>/``): the seed draws the initial weights, each step's objects,
points, grasps and noise, so a seed is one training run and two seeds show the training's spread
(the benchmark scores each seed's model under its own seed). Each run writes:

- ``model.pt``: the checkpoint (weights, optimiser state, step, the loss of every step, the
  hyperparameters, the gripper, and the dataset's identity: its path and sha256), written
  atomically every ``checkpoint_every`` steps and at the end; ``--resume`` goes on from it to
  ``steps`` (the same weights as an uninterrupted run: every step's draw is seeded by the step);
- ``loss.png``: the loss per step and its running mean.

And ``OUT/generator.py``, the entry point ``graspfactory benchmark --generator
OUT/generator.py:generate`` calls: each seed's model from its checkpoint.

Training runs on the CPU, in ``threads`` threads (1 by default: PyTorch's CPU kernels give the
same bytes at one thread count, not across counts).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .. import __version__, seeds
from ..errors import InputError
from ..grippers import Gripper

log = logging.getLogger(__name__)

FORMAT = "graspfactory-flow/1"
#: what each step draws: objects, surface points per object, successful grasps per object
DEFAULTS = {"steps": 2000, "batch_objects": 8, "points": 512, "grasps": 32, "lr": 1e-3, "weight_decay": 1e-4,
            "feature": 256, "hidden": 256, "checkpoint_every": 200}

GENERATOR_PY = '''"""The generator graspfactory train wrote: each seed's model from OUT/seed<k>/model.pt.

    graspfactory benchmark DATASET --gripper GRIPPER --generator {path}:generate --seeds {seeds}
"""
from pathlib import Path

from graspfactory.model.train import generator_for

generate = generator_for(Path(__file__).resolve().parent)
'''


def dataset_identity(path: Path) -> dict:
    """The dataset's path and sha256: its manifest's ``store_sha256`` where the workflow wrote one
    beside it, else the store's own digest."""
    from ..dataset.load import manifest_of
    from ..store import store_digest

    found = manifest_of(path)
    if found and found[1].get("store_sha256"):
        return {"path": str(path), "sha256": found[1]["store_sha256"], "from": found[0].name}
    return {"path": str(path), "sha256": store_digest(path), "from": "store"}


def _objects(ds, gripper: Gripper) -> list[dict]:
    """The train split's objects with successful evaluated grasps: mesh arrays, those grasps."""
    out = []
    for oid in ds.split("train"):
        obj = ds.object(oid)
        poses, widths = obj.successful_grasps()
        if len(poses):
            out.append({"object_id": oid, "vertices": np.asarray(obj.vertices, np.float64),
                        "faces": np.asarray(obj.faces), "poses": poses, "widths": widths})
    if not out:
        raise InputError("train: the dataset's train split has no object with a successful evaluated grasp")
    return out


def _batch(objects: list[dict], gripper: Gripper, hp: dict, seed: int, step: int):
    """Step ``step``'s draw: (points (B, P, 3), grasps (B, G, 10)) as float32 arrays."""
    from ..dataset.training import sample_surface
    from .flow import encode_grasps

    rng = seeds.rng_for(int(seed), "model", "training", "step", str(int(step)))
    pick = rng.choice(len(objects), size=hp["batch_objects"], replace=len(objects) < hp["batch_objects"])
    pts, xs = [], []
    for i in pick:
        o = objects[i]
        p = sample_surface(o["vertices"], o["faces"], hp["points"], rng)
        c = p.mean(axis=0)
        g = rng.choice(len(o["poses"]), size=hp["grasps"], replace=len(o["poses"]) < hp["grasps"])
        pts.append(p - c)
        xs.append(encode_grasps(o["poses"][g], o["widths"][g], c, gripper))
    return np.stack(pts).astype(np.float32), np.stack(xs).astype(np.float32)


def _save(path: Path, state: dict) -> None:
    import torch

    tmp = path.with_name(path.name + ".partial")
    torch.save(state, tmp)
    os.replace(tmp, path)


def _plot(losses: list[float], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    y = np.asarray(losses, dtype=np.float64)
    k = max(1, len(y) // 50)
    mean = np.convolve(y, np.ones(k) / k, mode="valid")
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    ax.plot(np.arange(1, len(y) + 1), y, lw=0.6, alpha=0.4, label="each step")
    ax.plot(np.arange(k, len(y) + 1), mean, lw=1.6, label=f"mean of {k}")
    ax.set_xlabel("step")
    ax.set_ylabel("loss (velocity MSE)")
    ax.set_yscale("log")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = path.with_name(path.name + ".partial.png")
    fig.savefig(tmp, metadata={"Software": None})
    plt.close(fig)
    os.replace(tmp, path)


def _progress(step: int, total: int, loss: float, t0: float, start: int) -> None:
    rate = (step - start) / max(time.perf_counter() - t0, 1e-9)
    line = f"train: step {step}/{total}  loss {loss:.4f}  {rate:.1f} steps/s"
    if sys.stderr.isatty():
        print("\r" + line, end="" if step < total else "\n", file=sys.stderr, flush=True)
    elif step == total or step % max(1, total // 10) == 0:
        print(line, file=sys.stderr, flush=True)


def train_one(ds, dataset_path: Path, gripper: Gripper, out: Path, seed: int, hp: dict, resume: bool = False) -> dict:
    """One seed's run into ``out`` (see the module); returns its summary."""
    import torch

    from .flow import GraspFlow

    out.mkdir(parents=True, exist_ok=True)
    ckpt = out / "model.pt"
    objects = _objects(ds, gripper)
    ident = dataset_identity(dataset_path)
    torch.manual_seed(int(seed))
    model = GraspFlow(hp["feature"], hp["hidden"])
    opt = torch.optim.AdamW(model.parameters(), lr=hp["lr"], weight_decay=hp["weight_decay"])
    losses: list[float] = []
    step = 0
    if ckpt.exists():
        if not resume:
            raise InputError(f"train: {ckpt} exists: --resume to go on from it, or another --out")
        state = torch.load(ckpt, weights_only=False)
        for key, want in (("format", FORMAT), ("gripper", gripper.name), ("seed", int(seed))):
            if state.get(key) != want:
                raise InputError(f"train: {ckpt}: its {key} is {state.get(key)!r}, not {want!r}")
        if state["dataset"]["sha256"] != ident["sha256"]:
            raise InputError(f"train: {ckpt} was trained on another dataset (sha256 {state['dataset']['sha256'][:12]}"
                             f", this one {ident['sha256'][:12]})")
        changed = [k for k in DEFAULTS if k not in ("steps", "checkpoint_every") and state["hyper"][k] != hp[k]]
        if changed:
            raise InputError(f"train: {ckpt} was trained with other settings: {', '.join(changed)}")
        model.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        step, losses = int(state["step"]), list(state["losses"])
    start, t0 = step, time.perf_counter()

    def state_now() -> dict:
        return {"format": FORMAT, "model": model.state_dict(), "optimizer": opt.state_dict(), "step": step,
                "losses": losses, "hyper": dict(hp), "model_hyper": model.hyper, "gripper": gripper.name,
                "gripper_max_width": gripper.max_width, "seed": int(seed), "dataset": ident,
                "train_objects": [o["object_id"] for o in objects], "code_version": __version__,
                "torch_version": torch.__version__}

    model.train()
    while step < hp["steps"]:
        pts, x1 = _batch(objects, gripper, hp, seed, step)
        g = torch.Generator().manual_seed(seeds.stable_hash(f"{int(seed)}/noise/{step}") % (2**63))
        B, G = x1.shape[:2]
        x1 = torch.from_numpy(x1).reshape(B * G, -1)
        x0 = torch.randn(x1.shape, generator=g)
        t = torch.rand(B * G, generator=g)
        z = model.encode(torch.from_numpy(pts)).repeat_interleave(G, dim=0)
        xt = (1 - t[:, None]) * x0 + t[:, None] * x1
        loss = ((model(xt, t, z) - (x1 - x0)) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        step += 1
        losses.append(loss.item())
        _progress(step, hp["steps"], losses[-1], t0, start)
        if step % hp["checkpoint_every"] == 0 or step == hp["steps"]:
            _save(ckpt, state_now())
    if start == step:  # nothing left to train: the checkpoint as it is
        _save(ckpt, state_now())
    _plot(losses, out / "loss.png", f"{gripper.name}, seed {seed}: {len(objects)} training objects")
    return {"seed": int(seed), "checkpoint": str(ckpt), "steps": step, "trained_steps": step - start,
            "seconds": time.perf_counter() - t0, "final_loss": float(np.mean(losses[-max(1, len(losses) // 20):])),
            "checkpoint_bytes": ckpt.stat().st_size, "train_objects": len(objects)}


def train(dataset: str | os.PathLike, gripper: Gripper, out: str | os.PathLike, seeds_: Sequence[int] = (0, 1),
          resume: bool = False, threads: int = 1, **settings) -> dict:
    """Train one model per seed on ``dataset``'s train split (:func:`train_one`) into
    ``out/seed<k>/``, write ``out/generator.py`` and ``out/train.json``; ``settings`` override
    :data:`DEFAULTS`. Returns what ``train.json`` holds."""
    import torch

    from ..dataset.load import load

    unknown = set(settings) - set(DEFAULTS)
    if unknown:
        raise InputError(f"train: unknown settings {', '.join(sorted(unknown))}")
    hp = {**DEFAULTS, **{k: v for k, v in settings.items() if v is not None}}
    for k in ("steps", "batch_objects", "points", "grasps", "feature", "hidden", "checkpoint_every"):
        if int(hp[k]) < 1:
            raise InputError(f"train: --{k.replace('_', '-')} {hp[k]} must be at least 1")
        hp[k] = int(hp[k])
    torch.set_num_threads(int(threads))
    path = Path(dataset)
    ds = load(path)
    if ds.gripper and ds.gripper != gripper.name:
        raise InputError(f"train: {path} holds {ds.gripper} grasps, not {gripper.name}")
    out = Path(out)
    runs = [train_one(ds, path, gripper, out / f"seed{int(s)}", int(s), hp, resume) for s in seeds_]
    gen = out / "generator.py"
    gen.write_text(GENERATOR_PY.format(path=gen, seeds=" ".join(str(int(s)) for s in seeds_)))
    record = {"format": FORMAT, "dataset": dataset_identity(path), "gripper": gripper.name, "settings": hp,
              "threads": int(threads), "runs": runs, "generator": f"{gen}:generate", "code_version": __version__}
    (out / "train.json").write_text(json.dumps(record, indent=1) + "\n")
    return record


_MODELS: dict = {}


def generator_for(folder: str | os.PathLike):
    """The generator entry point over ``folder``'s models: ``generate(points, n, seed, gripper=)``
    samples the model of ``folder/seed<seed>/model.pt`` with noise seeded by ``seed`` and the
    points."""
    folder = Path(folder)

    def generate(points, n, seed, *, gripper: Gripper):
        import torch

        from .flow import GraspFlow, sample

        ckpt = folder / f"seed{int(seed)}" / "model.pt"
        if not ckpt.is_file():
            have = sorted(p.parent.name for p in folder.glob("seed*/model.pt"))
            raise InputError(f"no model for seed {seed} in {folder} (trained: {', '.join(have) or 'none'})")
        key = (str(ckpt), ckpt.stat().st_mtime_ns)
        if key not in _MODELS:
            state = torch.load(ckpt, weights_only=False)
            if state.get("gripper") != gripper.name:
                raise InputError(f"{ckpt} was trained for {state.get('gripper')}, not {gripper.name}")
            model = GraspFlow(**state["model_hyper"])
            model.load_state_dict(state["model"])
            _MODELS[key] = model
        points = np.asarray(points, dtype=np.float64)
        noise = seeds.stable_hash(f"{int(seed)}/{hashlib.sha256(points.tobytes()).hexdigest()}") % (2**63)
        return sample(_MODELS[key], points, int(n), noise, gripper)

    return generate
