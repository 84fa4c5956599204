"""The run's summary: one row per (object, gripper) with its status and, if rejected, why; and,
for an evaluated one, what the engine simulated (the repaired mesh's exact ``surface`` or its convex
``parts``), how far the parts' union lies from the surface (99th percentile and largest, mm), and
whether its labels are flagged (simulated on parts out of the bound: ``decompose.max_p99_mm``,
``max_surface_mm``), and why."""

from __future__ import annotations

import csv
import os
from pathlib import Path

from .store import partial_path, read_meta

COLUMNS = ("object_id", "gripper", "stage", "status", "rejected_by", "reason", "simulated_as", "parts_p99_mm",
           "parts_max_mm", "flagged", "why_flagged")


def _mm(x) -> str:
    return "" if x is None else f"{float(x):.2f}"


def why_flagged(rec: dict) -> str:
    """Why an evaluate record's labels are flagged: the engine took the parts out of the bound."""
    if not rec.get("flagged"):
        return ""
    if rec.get("surface_unsuitable"):
        return rec["surface_unsuitable"]
    engine = (rec.get("engine") or {}).get("name", "")
    return f"the parts are out of the surface bound and {engine or 'the engine'} simulated them"


def write_report(stores: list[str | os.PathLike], out: str | os.PathLike) -> list[dict]:
    """Read each store's provenance and write the summary TSV; returns its rows."""
    rows = []
    for s in stores:
        meta = read_meta(s)
        rows.append({"object_id": meta["object_id"], "gripper": meta.get("gripper") or "",
                     "stage": meta["stage"], "status": meta["status"],
                     "rejected_by": meta.get("rejected_by") or "",
                     "reason": (meta.get("reason") or "").replace("\t", " ").replace("\n", " ")})
        rec = (meta.get("record") or {}) if meta["status"] == "ok" else {}
        dist = rec.get("parts_surface_mm") or {}
        rows[-1].update({"simulated_as": rec.get("simulated_as", ""), "parts_p99_mm": _mm(dist.get("p99_mm")),
                         "parts_max_mm": _mm(dist.get("hausdorff_mm")),
                         "flagged": {True: "yes", False: "no"}.get(rec.get("flagged"), ""),
                         "why_flagged": why_flagged(rec)})
    rows.sort(key=lambda r: (r["object_id"], r["gripper"]))
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(out)
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS, delimiter="\t", lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, out)
    return rows
