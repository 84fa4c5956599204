"""The learned baseline generator (graspfactory.model): its grasp vectors, a smoke training run
with checkpoints and resume, and its entry point scored by the benchmark."""

from __future__ import annotations

import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from conftest import face_grasp  # noqa: E402
from graspfactory.cli import main  # noqa: E402
from graspfactory.errors import InputError  # noqa: E402
from graspfactory.grippers import find_gripper, load_gripper  # noqa: E402
from graspfactory.model.flow import GraspFlow, decode_grasps, encode_grasps, sample  # noqa: E402
from graspfactory.model.train import train  # noqa: E402
from test_benchmark import G, dataset  # noqa: E402,F401 -- the benchmark's small dataset, its fixture

#: a training run the tests can afford: a few steps of a narrow model
SMALL = {"batch_objects": 2, "points": 64, "grasps": 8, "feature": 32, "hidden": 32}


@pytest.mark.parametrize("grip", ["panda", "robotiq"])
def test_a_grasp_is_its_vector_and_back(grip, request):
    """Poses and widths to grasp vectors and back are the same grasps (the 2F-85's TCP depth
    follows its width); widths beyond the gripper's range come back clipped to it; a degenerate
    rotation comes back a rotation."""
    g = request.getfixturevalue(grip)
    rng = np.random.default_rng(0)
    widths = rng.uniform(0.005, g.max_width - 0.005, 20)
    poses = np.stack([face_grasp(g, w, a) for w, a in zip(widths, rng.uniform(0, 2 * np.pi, 20))])
    poses[:, :3, 3] += rng.normal(0, 0.01, (20, 3))
    centre = np.array([0.01, -0.02, 0.03])
    x = encode_grasps(poses, widths, centre, g)
    assert x.shape == (20, 10)
    back, w = decode_grasps(x, centre, g)
    np.testing.assert_allclose(back, poses, atol=1e-9)
    np.testing.assert_allclose(w, widths, atol=1e-12)
    x[0, 9], x[1, 9] = 5.0, -5.0
    x[2, 3:9] = [1, 0, 0, 2, 0, 0]  # parallel columns
    back, w = decode_grasps(x, centre, g)
    assert w[0] == g.max_width and w[1] == g.min_width
    R = back[2, :3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_training_writes_checkpoints_resumes_to_the_same_weights_and_its_generator_is_scored(dataset, tmp_path):  # noqa: F811
    """Two seeds' runs of 6 steps (checkpoints every 3): each checkpoint holds the weights, the
    optimiser, the step, every step's loss and the dataset's sha256; a run of 4 steps resumed to 6
    has the weights of the run of 6, to the bit; an existing checkpoint is not overwritten without
    --resume; the seeds differ; the generator the run wrote samples seeded grasps of the right
    shapes, and the benchmark scores it under both seeds."""
    g = load_gripper(find_gripper(G))
    out = tmp_path / "model"
    record = train(dataset, g, out, seeds_=(0, 1), steps=6, checkpoint_every=3, **SMALL)
    assert [r["steps"] for r in record["runs"]] == [6, 6] and record["generator"] == f"{out / 'generator.py'}:generate"
    state = torch.load(out / "seed0" / "model.pt", weights_only=False)
    assert state["step"] == 6 and len(state["losses"]) == 6 and state["gripper"] == G and state["seed"] == 0
    assert state["dataset"]["sha256"] and state["train_objects"] == ["box_train"]
    assert (out / "seed0" / "loss.png").stat().st_size > 0 and json.loads((out / "train.json").read_text())["runs"]
    other = torch.load(out / "seed1" / "model.pt", weights_only=False)
    assert not torch.equal(state["model"]["encoder.0.weight"], other["model"]["encoder.0.weight"])
    # interrupted at 4, resumed to 6: the same weights
    part = tmp_path / "part"
    train(dataset, g, part, seeds_=(0,), steps=4, checkpoint_every=3, **SMALL)
    with pytest.raises(InputError, match="exists: --resume"):
        train(dataset, g, part, seeds_=(0,), steps=6, checkpoint_every=3, **SMALL)
    with pytest.raises(InputError, match="other settings: grasps"):
        train(dataset, g, part, seeds_=(0,), steps=6, resume=True, **{**SMALL, "grasps": 9})
    train(dataset, g, part, seeds_=(0,), steps=6, checkpoint_every=3, resume=True, **SMALL)
    resumed = torch.load(part / "seed0" / "model.pt", weights_only=False)
    assert resumed["losses"] == state["losses"]
    assert all(torch.equal(resumed["model"][k], state["model"][k]) for k in state["model"])
    # sampling: seeded, shaped, within the gripper's widths
    model = GraspFlow(**state["model_hyper"])
    model.load_state_dict(state["model"])
    pts = np.random.default_rng(0).uniform(-0.02, 0.02, (64, 3))
    p1, w1 = sample(model, pts, 5, 7, g)
    p2, _ = sample(model, pts, 5, 7, g)
    assert p1.shape == (5, 4, 4) and np.array_equal(p1, p2) and np.all((w1 >= 0) & (w1 <= g.max_width))
    bench = tmp_path / "bench"
    rc = main(["benchmark", str(dataset), "--gripper", G, "--generator", record["generator"], "--grasps", "2",
               "--objects", "box", "--out", str(bench)])
    assert rc == 0
    box = json.loads((bench / "benchmark.json").read_text())["objects"]["box"]
    assert box["status"] == "ok" and box["grasps"] == 4 and set(box["seeds"]) == {"0", "1"}
