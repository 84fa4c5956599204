"""split: train / val / test by object (or by group of objects), stable when objects are added.

Each object draws one number ``u`` in [0, 1) from its own seed (config seed, object id, stage
"split"); the fractions cut [0, 1) into train | val | test. An object's split depends on nothing
but its id, the seed and the fractions, so it never changes because other objects joined or left.
The default fractions are the paper's 12,903 / 1,434 / 353 objects (Section 3.5).

An object of a group (the manifest's optional ``group`` column: the variants of one design, which
are near-copies) draws its number from the group's name in place of its id, so every object of a
group gets the same number and the same split, and no test object has a near-copy in training.
An object without a group draws by its id as before: a manifest without groups gives the same
split, and the same table, byte for byte.
"""

from __future__ import annotations

import os
from pathlib import Path

from .. import seeds
from ..store import partial_path
from .layout import SPLITS

PAPER_COUNTS = {"train": 12903, "val": 1434, "test": 353}


def split_key(config_seed: int, object_id: str) -> float:
    """The object's number in [0, 1)."""
    return float(seeds.rng_for(config_seed, object_id, "split").random())


def check_fractions(fractions: dict[str, float]) -> dict[str, float]:
    if set(fractions) != set(SPLITS):
        raise ValueError(f"split.fractions: need exactly {list(SPLITS)}, got {sorted(fractions)}")
    if any(v < 0 for v in fractions.values()) or abs(sum(fractions.values()) - 1.0) > 1e-6:
        raise ValueError(f"split.fractions: must be >= 0 and sum to 1, got {fractions}")
    return fractions


def assign(object_ids: list[str], fractions: dict[str, float], config_seed: int,
           groups: dict[str, str] | None = None) -> dict[str, tuple[str, float]]:
    """object_id -> (split, key).

    ``groups``: object_id -> its group (objects missing or mapped to "" have none). An object of a
    group takes the group's key, drawn from the group's name as an object's is from its id."""
    check_fractions(fractions)
    groups = groups or {}
    cuts, acc = [], 0.0
    for s in SPLITS:
        acc += fractions[s]
        cuts.append(acc)
    out = {}
    for oid in object_ids:
        u = split_key(config_seed, groups.get(oid) or oid)
        out[oid] = (next((s for s, c in zip(SPLITS, cuts) if u < c), SPLITS[-1]), u)
    return out


def write_split(object_ids: list[str], fractions: dict[str, float], config_seed: int, table: str | os.PathLike,
                lists_dir: str | os.PathLike, groups: dict[str, str] | None = None) -> dict[str, int]:
    """Write ``split.tsv`` (object_id, split, key, and group where any object has one) and one
    plain list per split; returns the counts."""
    groups = {o: (groups or {})[o] for o in object_ids if (groups or {}).get(o)}
    assigned = assign(object_ids, fractions, config_seed, groups)
    table, lists_dir = Path(table), Path(lists_dir)
    table.parent.mkdir(parents=True, exist_ok=True)
    lists_dir.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(table)
    if groups:
        tmp.write_text("object_id\tsplit\tkey\tgroup\n" + "".join(
            f"{o}\t{s}\t{u:.12f}\t{groups.get(o, '')}\n" for o, (s, u) in assigned.items()))
    else:
        tmp.write_text("object_id\tsplit\tkey\n" + "".join(f"{o}\t{s}\t{u:.12f}\n" for o, (s, u) in assigned.items()))
    counts = {}
    for s in SPLITS:
        ids = [o for o, (x, _) in assigned.items() if x == s]
        counts[s] = len(ids)
        t = partial_path(lists_dir / f"{s}.txt")
        t.write_text("".join(f"{o}\n" for o in ids))
        os.replace(t, lists_dir / f"{s}.txt")
    os.replace(tmp, table)
    return counts

#: The paper's proportions as fractions (the config's defaults).
PAPER_FRACTIONS = {s: n / sum(PAPER_COUNTS.values()) for s, n in PAPER_COUNTS.items()}
