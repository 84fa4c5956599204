"""stats: per-object and per-dataset figures of a merged dataset, and the paper's plots.

Plots (PNG and SVG, byte-stable: no dates, fixed SVG ids):

- ``mesh_metrics``: density curves of triangles, vertices, and edge-length mean and std (the
  paper's Appendix figure), optionally over other datasets' metrics (``graspfactory mesh-metrics``);
- ``coverage``: gripper positions of the successful grasps around a few objects;
- ``success_rate``: the distribution of per-object success rates, beside that of the grasps'
  success probability (the fraction of each grasp's trials that held).
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .. import seeds
from ..store import partial_path
from .layout import FAILURE_VALUES, SPLITS
from .load import Dataset

METRICS = ("triangles", "vertices", "edge_length_mean", "edge_length_std")
METRIC_LABELS = {"triangles": "number of triangles", "vertices": "number of vertices",
                 "edge_length_mean": "edge length mean (m)", "edge_length_std": "edge length std (m)"}
OBJECT_COLUMNS = ("object_id", "status", "split", "triangles", "vertices", "edge_length_mean", "edge_length_std",
                  "candidates", "collision_free", "evaluated", "successes", "success_rate", "nominal_success_rate",
                  "mean_success_probability", "success_probability_q25", "success_probability_median",
                  "rejected_by", "reason")


def grasp_labels(ds: Dataset) -> dict[str, np.ndarray]:
    """The label arrays of every grasp (one value each: cheap beside the poses), read once for
    :func:`object_table`, :func:`summary` and the plots."""
    return {k: np.asarray(ds._arrays[f"grasps/{k}"][...]) for k in ("evaluated", "success_probability", "nominal_success")}


def object_table(ds: Dataset, labels: dict[str, np.ndarray] | None = None) -> list[dict[str, Any]]:
    """One row per object of the dataset, then one per rejected object (``labels``:
    :func:`grasp_labels`, read here when not given)."""
    t = ds.objects
    g = grasp_labels(ds) if labels is None else labels
    rows = []
    for i, oid in enumerate(ds.object_ids):
        ev, ok = int(t["evaluated"][i]), int(t["successes"][i])
        rs = ds.rows(i)  # an object's grasps are one contiguous slice
        ev_rows = g["evaluated"][rs]
        p, nominal = g["success_probability"][rs][ev_rows].astype(np.float64), g["nominal_success"][rs][ev_rows]
        rows.append({"object_id": oid, "status": "ok", "split": str(t["split"][i]),
                     **{m: t[m][i].item() for m in METRICS},
                     "candidates": int(t["candidates"][i]), "collision_free": int(t["collision_free"][i]),
                     "evaluated": ev, "successes": ok, "success_rate": ok / ev if ev else None,
                     "nominal_success_rate": float(nominal.mean()) if ev else None,
                     "mean_success_probability": float(p.mean()) if ev else None,
                     # p's distribution over the object's grasps (with K trials, p is i / K)
                     **({f"success_probability_{q}": float(np.quantile(p, v)) for q, v in (("q25", 0.25), ("median", 0.5))}
                        if ev else {}),
                     "rejected_by": "", "reason": ""})
    for r in ds.meta["record"].get("rejected", []):
        rows.append({"object_id": r["object_id"], "status": "rejected", "rejected_by": r["rejected_by"],
                     "reason": r["reason"]})
    return rows


def _quantiles(x: np.ndarray) -> dict[str, float] | None:
    if not len(x):
        return None
    q = np.quantile(x, [0.0, 0.25, 0.5, 0.75, 1.0])
    return {"min": float(q[0]), "q25": float(q[1]), "median": float(q[2]), "q75": float(q[3]), "max": float(q[4]),
            "mean": float(np.mean(x))}


def summary(ds: Dataset, rows: list[dict[str, Any]], labels: dict[str, np.ndarray] | None = None) -> dict[str, Any]:
    """The dataset's figures: counts, success, failures by reason, rejections, mesh-metric quantiles."""
    ok = [r for r in rows if r["status"] == "ok"]
    rej = [r for r in rows if r["status"] != "ok"]
    failures = np.asarray(ds._arrays["grasps/failure"][...])
    codes, counts = np.unique(failures, return_counts=True)
    ev = sum(r["evaluated"] for r in ok)
    succ = sum(r["successes"] for r in ok)
    rates = np.array([r["success_rate"] for r in ok if r["success_rate"] is not None])
    g = grasp_labels(ds) if labels is None else labels
    p = g["success_probability"][g["evaluated"]].astype(np.float64)
    values, n_p = np.unique(np.round(p, 6), return_counts=True)
    by_stage: dict[str, int] = {}
    for r in rej:
        by_stage[r["rejected_by"]] = by_stage.get(r["rejected_by"], 0) + 1
    return {
        "gripper": ds.gripper,
        "objects": len(ok), "rejected": len(rej), "rejected_by_stage": by_stage,
        "rejections": [{k: r[k] for k in ("object_id", "rejected_by", "reason")} for r in rej],
        "split": {s: sum(r["split"] == s for r in ok) for s in SPLITS},
        "candidates": sum(r["candidates"] for r in ok), "collision_free": sum(r["collision_free"] for r in ok),
        "negatives": int(ds.ends["negative_ends"][-1]) if len(ok) else 0,
        "evaluated": ev, "successes": succ, "success_rate": succ / ev if ev else None,
        "object_success_rate": _quantiles(rates),
        "nominal_success_rate": float(g["nominal_success"][g["evaluated"]].mean()) if ev else None,
        "success_probability": _quantiles(p),
        # how many evaluated grasps have each success probability (K trials: i / K, i = 0..K)
        "success_probability_counts": {f"{v:.4g}": int(c) for v, c in zip(values, n_p)},
        "failures": {FAILURE_VALUES[int(c)]: int(n) for c, n in zip(codes, counts)},
        "approach": approach_summary(ds),
        "mesh": {m: _quantiles(np.array([r[m] for r in ok], dtype=float)) for m in METRICS},
    }


def approach_summary(ds: Dataset) -> dict[str, Any]:
    """How the evaluated grasps' hands came in (the protocol's approach): how many grasps' nominal
    trial stopped short of its pose, how many trials did in all, and the nominal stops' quantiles
    (mm) over those that stopped."""
    ev = np.asarray(ds._arrays["grasps/evaluated"][...], bool)
    stop = np.asarray(ds._arrays["grasps/approach_stop"][...], np.float64)[ev]
    stopped = np.asarray(ds._arrays["grasps/approach_stopped"][...], np.int64)[ev]
    trials = np.asarray(ds._arrays["grasps/trials"][...], np.int64)[ev]
    return {"nominal_stopped": int((stop > 0).sum()), "trials_stopped": int(stopped.sum()), "trials": int(trials.sum()),
            "nominal_stop_mm": _quantiles(1e3 * stop[stop > 0])}


def read_metrics_tsv(path: str | os.PathLike) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    missing = set(METRICS) - set(rows[0] if rows else {})
    if missing:
        raise ValueError(f"{path}: overlay metrics need columns {sorted(missing)}")
    return {m: np.array([float(r[m]) for r in rows]) for m in METRICS}


def write_tsv(path: str | os.PathLike, rows: list[dict[str, Any]], columns: tuple[str, ...]) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(path)
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, columns, delimiter="\t", lineterminator="\n", extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: _fmt(r.get(k)) for k in columns})
    os.replace(tmp, path)


def _fmt(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v).replace("\t", " ").replace("\n", " ")


# --- plots ------------------------------------------------------------------------------------------
# What a reader needs to read each picture alone: the gripper in the title, units on the axes, the
# counts on the bars, and bars where the values are (p takes only the values k / K of K trials).

# the plots' axes: edge lengths in mm (a mesh's edges are millimetres to centimetres long; the
# arrays and tables stay in metres), counts on a log axis, one decade per unit of log10
_PLOT_AXES = {"triangles": ("number of triangles", 1.0, True), "vertices": ("number of vertices", 1.0, True),
              "edge_length_mean": ("mean edge length (mm)", 1e3, False),
              "edge_length_std": ("std of edge lengths (mm)", 1e3, False)}
_RUG_MAX = 300  # up to this many values, each is drawn as a tick under its curve
_SUCCESS, _FAILURE, _UNSIMULATED = "#2a7f62", "#c4532d", "0.55"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"svg.hashsalt": "graspfactory", "svg.fonttype": "none", "font.size": 9})
    return plt


def _save(fig, stem: Path) -> list[Path]:
    out = []
    for ext, md in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
        p = stem.with_suffix(f".{ext}")
        tmp = partial_path(p, keep_suffix=True)
        fig.savefig(tmp, dpi=110, metadata=md)
        os.replace(tmp, p)
        out.append(p)
    return out


def _clean(x: np.ndarray, log: bool) -> np.ndarray:
    x = np.asarray(x, float)
    x = x[np.isfinite(x) & ((x > 0) if log else True)]
    return np.log10(x) if log else x


def gaussian_density(v: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """A Gaussian kernel density estimate of the samples ``v`` (1-D) on ``grid``, with Scott's
    bandwidth (the sample standard deviation times n^(-1/5)): what ``scipy.stats.gaussian_kde``
    gives in one dimension, without importing scipy.stats (about 1 CPU-s in every stats job)."""
    v = np.asarray(v, dtype=np.float64)
    h = float(np.std(v, ddof=1)) * len(v) ** (-0.2)
    z = (np.asarray(grid, dtype=np.float64)[:, None] - v[None, :]) / h
    return np.exp(-0.5 * z * z).sum(axis=1) / (len(v) * h * np.sqrt(2.0 * np.pi))


def _density(ax, x: np.ndarray, label: str, log: bool, span: tuple[float, float], color: str) -> None:
    """A Gaussian KDE of ``x`` over ``span`` (log10 units where ``log``), and, for a few values, a
    tick per value at the foot of the axes (a curve through 13 points says less than the 13 points)."""
    v = _clean(x, log)
    if len(v) == 0:
        return
    label = f"{label} (n={len(v)})"
    if len(v) < 2 or np.ptp(v) == 0:
        ax.axvline(10 ** v[0] if log else v[0], color=color, label=label)
    else:
        grid = np.linspace(span[0], span[1], 256)
        ax.plot(10 ** grid if log else grid, gaussian_density(v, grid), color=color, label=label)
    if len(v) <= _RUG_MAX:
        ax.plot(10 ** v if log else v, np.full(len(v), 0.03), "|", color=color, ms=7, mew=0.8,
                transform=ax.get_xaxis_transform(), clip_on=False)


def plot_mesh_metrics(ours: dict[str, np.ndarray], name: str, stem: Path,
                      overlays: dict[str, dict[str, np.ndarray]] | None = None, title: str | None = None) -> list[Path]:
    """Density curves of the four mesh metrics (``ours`` and each overlay, in metres as stored);
    drawn with edge lengths in mm, counts on a log axis (density per decade), a tick per value
    where there are few."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(12, 3.3))
    sets_all = {name: ours, **(overlays or {})}
    for ax, m in zip(axes, METRICS):
        xlabel, scale, log = _PLOT_AXES[m]
        sets = {k: np.asarray(o[m], float) * scale for k, o in sets_all.items()}
        allv = np.concatenate([_clean(x, log) for x in sets.values()] + [np.zeros(0)])
        pad = 0.1 * (np.ptp(allv) if len(allv) else 1.0)
        span = (allv.min() - pad, allv.max() + pad) if len(allv) else (0.0, 1.0)
        if not log:
            span = (max(span[0], 0.0), span[1])  # a length is not negative: the curve stops at 0
        for i, (label, x) in enumerate(sets.items()):
            _density(ax, x, label, log, span, f"C{i}")
        if log:
            ax.set_xscale("log")
        ax.set_ylim(bottom=0)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("density (per decade)" if log else "density (1/mm)")
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        axes[0].legend(handles, labels, fontsize=7, loc="best")
    n = len(_clean(ours[METRICS[0]], True))
    fig.suptitle(title or f"{name}: the repaired meshes of {n} objects", fontsize=10)
    fig.tight_layout()
    paths = _save(fig, stem)
    plt.close(fig)
    return paths


def coverage_objects(ds: Dataset, k: int, config_seed: int) -> list[str]:
    """A seeded draw of ``k`` objects that have successful grasps (sorted)."""
    with_success = [o for o, s in zip(ds.object_ids, ds.objects["successes"]) if s > 0]
    if len(with_success) <= k:
        return with_success
    rng = seeds.rng_for(config_seed, ds.gripper or "dataset", "stats", "coverage")
    return sorted(rng.choice(with_success, size=k, replace=False).tolist())


def plot_coverage(ds: Dataset, object_ids: list[str], stem: Path) -> list[Path]:
    """Around each object (true aspect, metres as stored): the hand origin of every simulated
    grasp, green where it held and red where it failed, a line from it to the grasp centre (the
    midpoint of its contact pair), and a thinned grey sample of the collision-free grasps that were
    not simulated."""
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    plt = _pyplot()
    n = max(1, len(object_ids))
    fig = plt.figure(figsize=(max(3.2 * n, 5.0), 4.1))
    for j, oid in enumerate(object_ids):
        o = ds.object(oid)
        ax = fig.add_subplot(1, n, j + 1, projection="3d")
        v, f = o.vertices, o.faces
        ax.plot_trisurf(v[:, 0], v[:, 1], v[:, 2], triangles=f, color="0.75", alpha=0.5, linewidth=0,
                        rasterized=True)
        pos = o.poses[:, :3, 3]
        centre = o.grasps["contact_points"].mean(axis=1)
        ev, ok = o.evaluated.astype(bool), o.success.astype(bool)
        free = np.flatnonzero(~ev)[:: max(1, int(np.sum(~ev)) // 1500)]  # a thinned, fixed subset
        ax.scatter(*pos[free].T, s=0.5, c=_UNSIMULATED, alpha=0.35, depthshade=False, rasterized=True)
        for mask, color in ((ev & ~ok, _FAILURE), (ok, _SUCCESS)):
            if mask.any():
                ax.add_collection3d(Line3DCollection(np.stack([pos[mask], centre[mask]], axis=1), colors=color,
                                                     linewidths=0.6, alpha=0.7))
                ax.scatter(*pos[mask].T, s=7, c=color, depthshade=False)
        half = float(np.abs(np.concatenate([v, pos])).max())
        ax.set(xlim=(-half, half), ylim=(-half, half), zlim=(-half, half))
        ax.set_box_aspect((1, 1, 1), zoom=1.25)  # the default box squashes z
        ax.set_title(f"{oid}\n{int(ok.sum())} of {int(ev.sum())} simulated held; "
                     f"{int(np.sum(~ev)):,} not simulated\nview: a cube {2e3 * half:.0f} mm wide", fontsize=8, pad=0)
        ax.set_axis_off()
    if object_ids:
        handles = [Line2D([], [], ls="-", marker="o", ms=4, lw=0.8, color=_SUCCESS, label="simulated, held (success)"),
                   Line2D([], [], ls="-", marker="o", ms=4, lw=0.8, color=_FAILURE, label="simulated, failed"),
                   Line2D([], [], ls="", marker="o", ms=3, color=_UNSIMULATED,
                          label="collision-free, not simulated (thinned)")]
        fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=7, frameon=False)
    fig.suptitle(f"{ds.gripper or 'dataset'}: the grasps around {len(object_ids)} of its {len(ds)} objects\n"
                 "a dot at the hand's origin, a line to the grasp centre", fontsize=9)
    fig.subplots_adjust(left=0, right=1, bottom=0.06, top=0.78, wspace=0)  # tight_layout misplaces 3D axes
    paths = _save(fig, stem)
    plt.close(fig)
    return paths


def success_probability_bars(ax, probabilities: np.ndarray, trials: np.ndarray | int | None = None,
                             threshold: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Draw the grasps' success probability as one bar per value it can take, into ``ax``.

    With K trials a grasp's p is k / K, k = 0..K: each of those values gets a bar (of height 0
    where no grasp has it), centred on the value, so p = 0 and p = 1 are bars like the others.

    Parameters
    ----------
    probabilities : (n,) float
        The evaluated grasps' success probabilities.
    trials : (n,) int, or int, or None
        The trials behind each p (``grasps/trials``); a mix of K gives the union of their values.
        None: bars only at the values that occur.
    threshold : float, optional
        ``success = p >= threshold``: bars of successes and of failures in two colours.

    Returns
    -------
    values : (m,) float64
        The bars' positions, ascending.
    counts : (m,) int64
        The grasps at each value (the bars' heights).
    """
    from fractions import Fraction

    p = np.asarray(probabilities, np.float64).ravel()
    if trials is None:
        keys = [Fraction(float(x)).limit_denominator(10_000) for x in p]
        possible = set(keys)
    else:
        t = np.broadcast_to(np.asarray(trials, np.int64), p.shape)
        if (t < 1).any():
            raise ValueError("every grasp drawn needs at least one trial (pass the evaluated grasps only)")
        k = np.rint(p * t).astype(np.int64)
        if len(p) and np.abs(p * t - k).max() > 1e-3:
            raise ValueError("a success probability is not k / K of its K trials")
        keys = [Fraction(int(a), int(b)) for a, b in zip(k, t)]
        possible = {Fraction(i, int(K)) for K in np.unique(t) for i in range(int(K) + 1)}
    order = sorted(possible)
    index = {q: i for i, q in enumerate(order)}
    counts = np.zeros(len(order), np.int64)
    for q in keys:
        counts[index[q]] += 1
    values = np.array([float(q) for q in order], np.float64)
    gap = float(np.diff(values).min()) if len(values) > 1 else 1.0
    width = min(0.8 * gap, 0.2)
    if threshold is None:
        ax.bar(values, counts, width=width, color=_SUCCESS)
    else:
        held = values >= threshold
        for mask, color, label in ((~held, _FAILURE, f"failure (p < {threshold:g})"),
                                   (held, _SUCCESS, f"success (p \u2265 {threshold:g})")):
            if mask.any():
                ax.bar(values[mask], counts[mask], width=width, color=color, label=label)
        ax.legend(fontsize=7, loc="upper left", frameon=False)
    if len(values) <= 25:
        for c in ax.containers:
            ax.bar_label(c, fontsize=7, padding=1)
        if len(values) <= 11:
            ax.set_xticks(values, [f"{v:.3g}" for v in values])
    ax.set_xlim(min(-width, values.min() - width) if len(values) else -0.1,
                max(1 + width, values.max() + width) if len(values) else 1.1)
    ax.margins(y=0.12)
    return values, counts


def object_success_rate_bars(ax, rates: np.ndarray, object_ids: list[str] | None = None,
                             successes: np.ndarray | None = None, evaluated: np.ndarray | None = None) -> None:
    """Each object's success rate (its successes / its simulated grasps): for up to 40 named
    objects one bar each with ``successes/evaluated`` beside it, else a histogram of bins 0.05 wide
    centred on 0, 0.05, ..., 1 (so that rate 1, the most common, is a bar of its own)."""
    rates = np.asarray(rates, np.float64)
    if object_ids is not None and len(object_ids) == len(rates) and 0 < len(rates) <= 40:
        y = np.arange(len(rates))[::-1]
        ax.barh(y, rates, height=0.7, color=_SUCCESS)
        ax.set_yticks(y, object_ids, fontsize=7)
        if successes is not None and evaluated is not None:
            for yi, r, s, e in zip(y, rates, successes, evaluated):
                ax.text(r + 0.01, yi, f"{int(s)}/{int(e)}", va="center", fontsize=6)
        ax.set_xlim(0, 1.12)
        ax.set_xticks(np.linspace(0, 1, 6))
        ax.set_xlabel("success rate (successes / simulated grasps)")
    else:
        ax.hist(rates, bins=np.linspace(-0.025, 1.025, 22), color=_SUCCESS, rwidth=0.9)
        for c in ax.containers:
            ax.bar_label(c, labels=[f"{int(h)}" if h else "" for h in c.datavalues], fontsize=7, padding=1)
        ax.set_xlabel("success rate per object (bins 0.05 wide, centred)")
        ax.set_ylabel("objects")
        ax.margins(y=0.12)


def plot_success_rates(rates: np.ndarray, gripper: str, stem: Path, probabilities: np.ndarray | None = None, *,
                       trials: np.ndarray | int | None = None, threshold: float | None = None,
                       object_ids: list[str] | None = None, successes: np.ndarray | None = None,
                       evaluated: np.ndarray | None = None) -> list[Path]:
    """Left: each object's success rate (:func:`object_success_rate_bars`). Right: the evaluated
    grasps' success probability, one bar per k / K (:func:`success_probability_bars`)."""
    plt = _pyplot()
    rates = np.asarray(rates, np.float64)
    named = object_ids is not None and 0 < len(rates) <= 40
    fig, axes = plt.subplots(1, 2, figsize=(10, max(3.4, 0.9 + 0.17 * len(rates)) if named else 3.4),
                             gridspec_kw={"width_ratios": (1, 1.2)})
    object_success_rate_bars(axes[0], rates, object_ids, successes, evaluated)
    axes[0].set_title(f"success rate of each of {len(rates)} objects", fontsize=9)
    p = np.asarray(probabilities if probabilities is not None else [], dtype=np.float64)
    values, _ = success_probability_bars(axes[1], p, trials, threshold)
    ks = np.unique(np.asarray(trials)) if trials is not None and len(p) else np.zeros(0, int)
    of = f"{int(ks[0])} trials" if len(ks) == 1 else "its trials"
    axes[1].set(xlabel=f"success probability p (fraction of {of} held)", ylabel="grasps")
    axes[1].set_title(f"success probability of each of {len(p)} simulated grasps", fontsize=9)
    fig.suptitle(f"{gripper or 'dataset'}: grasp success in simulation", fontsize=10)
    fig.tight_layout()
    paths = _save(fig, stem)
    plt.close(fig)
    return paths


def run_stats(dataset: str | os.PathLike, out_dir: str | os.PathLike, params: dict, config_seed: int) -> dict:
    """Write objects.tsv, summary.json and the three plots for one merged dataset."""
    ds = Dataset(dataset)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    g = grasp_labels(ds)
    rows = object_table(ds, g)
    write_tsv(out / "objects.tsv", rows, OBJECT_COLUMNS)
    s = summary(ds, rows, g)
    tmp = partial_path(out / "summary.json")
    tmp.write_text(json.dumps(s, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, out / "summary.json")
    ok = [r for r in rows if r["status"] == "ok"]
    ours = {m: np.array([r[m] for r in ok], dtype=float) for m in METRICS}
    overlays = {name: read_metrics_tsv(p) for name, p in params.get("overlay", {}).items()}
    who = ds.gripper or "dataset"
    plot_mesh_metrics(ours, "graspfactory", out / "mesh_metrics", overlays,
                      title=f"{who}: the repaired meshes of its {len(ok)} objects")
    plot_coverage(ds, coverage_objects(ds, params["coverage_objects"], config_seed), out / "coverage")
    rated = [r for r in ok if r["success_rate"] is not None]
    ev = g["evaluated"]
    plot_success_rates(np.array([r["success_rate"] for r in rated]), ds.gripper, out / "success_rate",
                       g["success_probability"][ev], trials=np.asarray(ds._arrays["grasps/trials"][...])[ev],
                       threshold=ds.meta.get("config", {}).get("evaluate", {}).get("robust", {}).get("threshold"),
                       object_ids=[r["object_id"] for r in rated], successes=[r["successes"] for r in rated],
                       evaluated=[r["evaluated"] for r in rated])
    return s


def mesh_metrics_rows(paths: list[str], scale: float | None = None) -> list[dict[str, Any]]:
    """Mesh metrics of mesh files, or of ACRONYM grasp files (their mesh, at their scale)."""
    from ..mesh.metrics import mesh_record
    from ..objects import SELF_DESCRIBING, load_mesh_file


    rows = []
    for p in paths:
        path = Path(p)
        s = scale
        if path.suffix in (".h5", ".hdf5"):
            import h5py

            with h5py.File(path, "r") as f:
                rel = f["object/file"][()]
                rel = rel.decode() if isinstance(rel, bytes) else str(rel)
                s = scale or float(f["object/scale"][()])
            path = path.parent.parent / rel
        elif s is None:
            # edge lengths are compared across datasets in metres: a mesh in millimetres read as
            # metres would put it three decades off, so a mesh that does not declare its unit
            # needs the scale
            if path.suffix.lower() not in SELF_DESCRIBING:
                raise ValueError(f"{path}: give --scale (metres per mesh unit); {path.suffix} files do not "
                                 "declare their unit")
            s = 1.0
        mesh, _ = load_mesh_file(path, s, path.stem)
        r = mesh_record(mesh)
        rows.append({"file": str(p), "triangles": r["faces"], "vertices": r["vertices"],
                     "edge_length_mean": r["edge_length_mean"], "edge_length_std": r["edge_length_std"]})
    return rows
