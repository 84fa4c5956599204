"""The benchmark's tables as markdown, in the shape of the paper's ``tab:sim-results``: one row per
object, the success rate of each generator under each seed ("round"), then the mean over objects;
and a second table of every metric with its interval.

``markdown([a, b])`` puts several benchmarks (the ``benchmark.json`` of each generator, on the same
dataset and seeds) side by side, as the paper compares two trained models::

    from graspfactory.benchmark.table import markdown
    print(markdown([json.load(open("ours/benchmark.json")), json.load(open("prior/benchmark.json"))]))
"""

from __future__ import annotations

from pathlib import Path


def _rate(x) -> str:
    return "–" if x is None else f"{x:.2f}"


def _interval(rate, ci) -> str:
    if rate is None:
        return "–"
    return f"{rate:.2f} [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else f"{rate:.2f}"


def _emd(x) -> str:
    return "–" if x is None else f"{x:.4f}"


def _name(result: dict) -> str:
    g = result["generator"]
    return g["name"] if g["kind"] == "entry_point" else Path(g["name"]).name or g["name"]


def markdown(results: list[dict], names: list[str] | None = None) -> str:
    """The tables of one or more benchmarks' JSON (:func:`~.run.run_benchmark`'s result), each
    named by ``names`` (default: its generator's entry point, or its predictions' folder)."""
    first = results[0]
    names = list(names) if names else [_name(r) for r in results]
    if len(names) != len(results):
        raise ValueError(f"{len(names)} labels for {len(results)} benchmarks")
    several = len(results) > 1
    seeds = [str(s) for s in first["seeds"]]
    objects = list(dict.fromkeys(o for r in results for o in r["objects"]))
    ds = first["dataset"]
    ev = first["settings"]["evaluate"]
    lines = [f"# Benchmark: {', '.join(names)}", "",
             f"Dataset `{ds['path']}` ({first['gripper']['name']}, {first['split']} split), "
             f"{first['grasps']} grasps per object and seed, seeds {', '.join(seeds)}; each grasp simulated with the "
             f"dataset's protocol ({ev['engine']}, {ev['robust']['trials']} trials, success at p >= "
             f"{ev['robust']['threshold']}). Rates are the mean over the objects scored.", "",
             "## Success rate per seed", ""]
    cols = [f"Seed {s}" + (f": {n}" if several else "") for s in seeds for n in names]
    lines += ["| Object | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]

    def seed_rates(oid):
        cells = []
        for s in seeds:
            for r in results:
                o = r["objects"].get(oid)
                cells.append(_rate(o["seeds"][s]["success_rate"]) if o and o["status"] == "ok" else "–")
        return cells

    for oid in objects:
        lines.append(f"| {oid} | " + " | ".join(seed_rates(oid)) + " |")
    mean = [_rate(r["overall"]["success_rate_by_seed"].get(s)) for s in seeds for r in results]
    cov = first["metrics"]["coverage"]
    lines += ["| **Mean** | " + " | ".join(mean) + " |", "", "## Metrics", "",
              "Success: over every seed's grasps, with its 95% Wilson interval (the mean's: of every object's grasps "
              "pooled); Collide: the share of predictions that collide with the part; Coverage: the share of the "
              f"dataset's successful grasps with a successful prediction within {cov['translation_m'] * 100:g} cm "
              f"and {cov['angle_deg']:g}°; EMD: the earth mover's distance between the successful predictions and "
              "the dataset's successful grasps in the clustering metric (m).", ""]
    head = ["Object"] + (["Generator"] if several else []) + ["Success (95% CI)", "Collide", "Coverage", "EMD (m)"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    rows = [(oid, r["objects"].get(oid), n) for oid in objects for r, n in zip(results, names)]
    rows += [("**Mean**", dict(r["overall"], status="ok"), n) for r, n in zip(results, names)]
    for oid, o, n in rows:
        gen = [n] if several else []
        if o is None or o["status"] != "ok":
            cells = ["failed" if o else "–", "–", "–", "–"]
        else:
            cells = [_interval(o["success_rate"], o["wilson95"]), _rate(o["collision_rate"]), _rate(o["coverage"]),
                     _emd(o["emd"])]
        lines.append("| " + " | ".join([oid] + gen + cells) + " |")
    failed = [(n, oid, o["reason"]) for r, n in zip(results, names) for oid, o in r["objects"].items()
              if o["status"] != "ok"]
    if failed:
        lines += ["", "## Not scored", ""]
        lines += [f"- `{oid}`" + (f" ({n})" if several else "") + f": {why}" for n, oid, why in failed]
    notes = [w for r in results for w in r.get("warnings", [])]
    if notes:
        lines += ["", "## Notes", ""] + [f"- {w}" for w in notes]
    return "\n".join(lines) + "\n"
