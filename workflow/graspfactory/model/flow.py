"""A small grasp generator: a point-cloud encoder and a conditional flow over the grasp.

The object is its surface points, centred on their mean (no scaling: a grasp's width is metric).
A PointNet encoder (Qi et al. 2017: a shared per-point MLP, then the maximum over the points)
gives a global feature z. A grasp is a vector x of 10 numbers: its TCP (the pads' centre,
``Gripper.tcp_z`` along the approach) relative to the points' mean, in units of
:data:`TRANSLATION_SCALE`; the first two columns of its rotation (the continuous 6-D
representation, Zhou et al. 2019); and its width, from -1 (shut) to 1 (``max_width``). A velocity
field v(x, t, z) is trained by conditional flow matching (Lipman et al. 2023, the straight path):
x_t = (1 - t) x_0 + t x_1, x_0 standard normal noise, x_1 a successful grasp of the object, the
target velocity x_1 - x_0. A grasp is drawn by integrating dx/dt = v from noise at t = 0 to
t = 1 (:data:`SAMPLE_STEPS` Euler steps), its rotation made orthonormal by Gram-Schmidt.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from ..grippers import Gripper

#: m: a TCP's offset from the points' mean is learnt in these units
TRANSLATION_SCALE = 0.05
#: the grasp vector's length: TCP (3), two rotation columns (6), width (1)
GRASP_DIM = 10
#: Euler steps from noise to a grasp when sampling
SAMPLE_STEPS = 32
#: the time embedding's frequencies (sin and cos each)
TIME_FREQUENCIES = 8


class GraspFlow(nn.Module):
    """The encoder and the velocity field; ``feature`` the global feature's size, ``hidden`` the
    velocity MLP's width."""

    def __init__(self, feature: int = 256, hidden: int = 256):
        super().__init__()
        self.hyper = {"feature": int(feature), "hidden": int(hidden)}
        self.encoder = nn.Sequential(nn.Linear(3, 64), nn.ReLU(), nn.Linear(64, 128), nn.ReLU(),
                                     nn.Linear(128, feature))
        inputs = GRASP_DIM + 2 * TIME_FREQUENCIES + feature
        self.velocity = nn.Sequential(nn.Linear(inputs, hidden), nn.SiLU(), nn.Linear(hidden, hidden), nn.SiLU(),
                                      nn.Linear(hidden, hidden), nn.SiLU(), nn.Linear(hidden, GRASP_DIM))

    def encode(self, points: torch.Tensor) -> torch.Tensor:
        """(B, P, 3) centred points (m) -> (B, feature)."""
        return self.encoder(points / TRANSLATION_SCALE).max(dim=1).values

    def forward(self, x: torch.Tensor, t: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """The velocity at (N, 10) grasps ``x``, times ``t`` (N,), features ``z`` (N, feature)."""
        freqs = torch.arange(TIME_FREQUENCIES, dtype=x.dtype, device=x.device)
        angle = t[:, None] * (2.0 ** freqs)[None] * math.pi
        return self.velocity(torch.cat([x, torch.sin(angle), torch.cos(angle), z], dim=1))


def encode_grasps(poses: np.ndarray, widths: np.ndarray, centre: np.ndarray, gripper: Gripper) -> np.ndarray:
    """(n, 4, 4) object_from_gripper and (n,) widths (m) -> (n, 10) grasp vectors (see the module)."""
    poses = np.asarray(poses, dtype=np.float64)
    widths = np.asarray(widths, dtype=np.float64)
    R = poses[:, :3, :3]
    tcp = poses[:, :3, 3] + R[:, :, 2] * np.asarray(gripper.tcp_z(widths))[:, None]
    w = 2.0 * widths / gripper.max_width - 1.0
    return np.concatenate([(tcp - centre) / TRANSLATION_SCALE, R[:, :, 0], R[:, :, 1], w[:, None]], axis=1)


def decode_grasps(x: np.ndarray, centre: np.ndarray, gripper: Gripper) -> tuple[np.ndarray, np.ndarray]:
    """(n, 10) grasp vectors -> (poses (n, 4, 4) object_from_gripper, widths (n,) m within the
    gripper's range); the rotation by Gram-Schmidt on its two columns (a degenerate pair, parallel
    or zero, takes the nearest axes that are not)."""
    x = np.asarray(x, dtype=np.float64)
    a, b = x[:, 3:6], x[:, 6:9]
    e1 = a / np.maximum(np.linalg.norm(a, axis=1, keepdims=True), 1e-9)
    b = b - (e1 * b).sum(axis=1, keepdims=True) * e1
    small = np.linalg.norm(b, axis=1) < 1e-9
    if small.any():  # any direction orthogonal to e1
        helper = np.where(np.abs(e1[small, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
        b[small] = np.cross(e1[small], helper)
    e2 = b / np.linalg.norm(b, axis=1, keepdims=True)
    e3 = np.cross(e1, e2)
    R = np.stack([e1, e2, e3], axis=2)
    widths = np.clip((x[:, 9] + 1.0) / 2.0 * gripper.max_width, gripper.min_width, gripper.max_width)
    tcp = centre + x[:, :3] * TRANSLATION_SCALE
    poses = np.tile(np.eye(4), (len(x), 1, 1))
    poses[:, :3, :3] = R
    poses[:, :3, 3] = tcp - R[:, :, 2] * np.asarray(gripper.tcp_z(widths))[:, None]
    return poses, widths


@torch.no_grad()
def sample(model: GraspFlow, points: np.ndarray, n: int, seed: int, gripper: Gripper,
           steps: int = SAMPLE_STEPS) -> tuple[np.ndarray, np.ndarray]:
    """``n`` grasps for an object given as (P, 3) surface points (m, its frame), drawn from noise
    seeded by ``seed``: (poses (n, 4, 4) object_from_gripper, widths (n,) m)."""
    model.eval()
    points = np.asarray(points, dtype=np.float64)
    centre = points.mean(axis=0)
    z = model.encode(torch.as_tensor(points - centre, dtype=torch.float32)[None])
    g = torch.Generator().manual_seed(int(seed))
    x = torch.randn(int(n), GRASP_DIM, generator=g)
    zs = z.expand(int(n), -1)
    for i in range(steps):
        t = torch.full((int(n),), i / steps)
        x = x + model(x, t, zs) / steps
    return decode_grasps(x.double().numpy(), centre, gripper)
