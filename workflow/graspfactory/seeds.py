"""Per-object, per-stage seeds.

A result never depends on job order, ``--cores`` or which other objects are in the run: each job's
generator comes from ``SeedSequence([config_seed, stable_hash(object_id), stage_id, ...])``.
"""

from __future__ import annotations

import hashlib

import numpy as np

#: Fixed stage ids; never renumber (that would change every dataset's bytes).
STAGE_IDS = {
    "import": 1,
    "repair": 2,
    "decimate": 3,
    "sample": 4,
    "collide": 5,
    "cluster": 6,
    "evaluate": 7,
    "split": 8,
    "stats": 9,
    "training": 10,
    "acronym_sdf": 11,
    "benchmark": 12,
    "parts": 13,
}


def stable_hash(text: str) -> int:
    """A 64-bit hash of ``text`` that is the same on every machine and Python run."""
    return int.from_bytes(hashlib.sha256(text.encode("utf-8")).digest()[:8], "little")


def seed_sequence(config_seed: int, object_id: str, stage: str, *extra: str) -> np.random.SeedSequence:
    """The seed sequence of one (object, stage[, gripper, ...]) job."""
    entropy = [int(config_seed), stable_hash(object_id), STAGE_IDS[stage]]
    entropy += [stable_hash(e) for e in extra]
    return np.random.SeedSequence(entropy)


def rng_for(config_seed: int, object_id: str, stage: str, *extra: str) -> np.random.Generator:
    """A fresh generator for one job."""
    return np.random.default_rng(seed_sequence(config_seed, object_id, stage, *extra))


def int_seed_for(config_seed: int, object_id: str, stage: str, *extra: str) -> int:
    """A non-negative 31-bit int seed, for C++ libraries that take an int."""
    state = seed_sequence(config_seed, object_id, stage, *extra).generate_state(1, dtype=np.uint32)
    return int(state[0] & 0x7FFFFFFF)
