"""How a family's dimensions and features are drawn: one :class:`Dim` per drawn quantity.

A family (:mod:`graspfactory.parts.families`) states its design space as a tuple of ``Dim``: a
range in millimetres or degrees, a ratio to another dimension, a count, a flag or a choice, each
with what it is and where its range comes from (``basis``: a standard, or :data:`ESTIMATE`, a
range chosen to span common parts of the kind, not taken from a standard). The docs' table of
ranges (docs/parts.md) is this data; a test checks that the page and the code agree.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: the basis of a range chosen by us to span common parts of the kind, not taken from a standard
ESTIMATE = "estimate"
#: the basis of a flag's probability or a choice's list, where no standard gives one: ours
CHOICE = "stated choice"
#: how far a variant's continuous dimensions lie from its design's: each is drawn again within
#: +-5% of the design's value (clipped to its range); its counts, flags and choices are the design's
VARIANT_JITTER = 0.05
#: the thinnest wall or ligament a draw may leave between two features, mm (an estimate: thinner
#: webs than this are rare in machined and cast parts, and stay well above the repair's tolerances)
MIN_WALL_MM = 1.5

UNITS = ("mm", "deg", "ratio", "count", "flag", "choice")
#: decimals a drawn value is rounded to, by unit (0.1 mm, 0.1 degree, 0.001 of a ratio)
DECIMALS = {"mm": 1, "deg": 1, "ratio": 3}


@dataclass(frozen=True)
class Dim:
    """One drawn quantity of a family.

    ``unit``: ``mm`` or ``deg`` (uniform in [low, high]), ``ratio`` (uniform in [low, high], a
    multiple of the dimension ``what`` names), ``count`` (an integer in [low, high]), ``flag``
    (true with probability ``p``) or ``choice`` (one of ``choices``, each equally likely).
    """

    name: str
    what: str
    low: float = 0.0
    high: float = 0.0
    unit: str = "mm"
    basis: str = ""       # default: ESTIMATE for a range or a count, CHOICE for a flag or a choice
    p: float = 0.5
    choices: tuple = ()

    def __post_init__(self):
        assert self.unit in UNITS, self.unit
        if not self.basis:
            object.__setattr__(self, "basis", CHOICE if self.unit in ("flag", "choice") else ESTIMATE)
        assert self.unit != "choice" or self.choices, self.name
        assert self.unit in ("flag", "choice") or self.low <= self.high, self.name

    @property
    def continuous(self) -> bool:
        return self.unit in DECIMALS

    def draw(self, rng: np.random.Generator) -> Any:
        if self.unit == "choice":
            return self.choices[int(rng.integers(len(self.choices)))]
        if self.unit == "flag":
            return bool(rng.random() < self.p)
        if self.unit == "count":
            return int(rng.integers(int(self.low), int(self.high) + 1))
        return round(float(rng.uniform(self.low, self.high)), DECIMALS[self.unit])

    def vary(self, value: Any, rng: np.random.Generator) -> Any:
        """A variant's value: a continuous one within +-VARIANT_JITTER of ``value``, clipped to the
        range; anything else unchanged."""
        if not self.continuous:
            return value
        v = value * (1.0 + float(rng.uniform(-VARIANT_JITTER, VARIANT_JITTER)))
        return round(min(max(v, self.low), self.high), DECIMALS[self.unit])

    def contains(self, value: Any) -> bool:
        if self.unit == "choice":
            return value in self.choices
        if self.unit == "flag":
            return isinstance(value, bool)
        if self.unit == "count":
            return isinstance(value, int) and self.low <= value <= self.high
        return self.low - 1e-9 <= value <= self.high + 1e-9

    def describe(self) -> str:
        """The range as the docs' table writes it."""
        if self.unit == "choice":
            return ", ".join(str(c) for c in self.choices)
        if self.unit == "flag":
            return f"p = {self.p:g}"
        if self.unit == "count":
            return f"{int(self.low)} to {int(self.high)}"
        unit = {"mm": " mm", "deg": " deg", "ratio": " x"}[self.unit]
        return f"{self.low:g} to {self.high:g}{unit}"


def draw_values(space: tuple[Dim, ...], rng: np.random.Generator) -> dict[str, Any]:
    """One value per dimension, drawn in the space's order."""
    return {d.name: d.draw(rng) for d in space}


def vary_values(space: tuple[Dim, ...], values: dict[str, Any], rng: np.random.Generator) -> dict[str, Any]:
    """A variant of a design's values (see :meth:`Dim.vary`)."""
    return {d.name: d.vary(values[d.name], rng) for d in space}
