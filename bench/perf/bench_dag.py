"""Planning the DAG: how long a dry run (``snakemake -n``) of the workflow takes, and its peak
memory, as the number of objects grows; and the same for a restart that finds half the outputs.

    python bench/perf/bench_dag.py [--objects 500,2000,8000,33710] [--restart 2000] [--budget 900]
                                   [--snakefile Snakefile] [--snakemake-args "--batch report=1/8"]

For each N: a manifest of N copies of the default objects (data/objects/manifest.tsv; ids
``<object>__c<copy>``, each with its original's mesh file, sha256, units, source and license) and
config.yaml (the repository's, through ``_common.repo_config``, with that manifest) in
bench/out/dag/n<N>/ (no results/ there: every job is to run), then the dry run a user types,
``python -m snakemake -s Snakefile -q -n --cores 2`` with ``--snakemake-args`` appended,
in that folder (the workflow's profile, profiles/default, applies as it does to any run), timed
from outside: wall seconds, the process's peak resident memory and its CPU seconds (user + system;
on a shared machine the wall time grows with the other work, the CPU time much less).
The workflow is whatever the Snakefile is on the commit, nothing of it is modelled here.

The restart (``--restart N``, one of the sizes): the same folder made as a run stopped half-way
leaves it. The jobs of the dry run's DAG are listed through Snakemake's API (rule, wildcards,
outputs), and every output of each job whose ``object`` wildcard is one of the first half of the
manifest's objects is created empty (a directory output as a folder holding Snakemake's
``.snakemake_timestamp``), upstream ones older; the manifest older still. No job metadata is
written (a run would leave some: its reading is not measured). Then the same dry run.

Time per object: ``ms_per_object`` is wall / N; ``marginal_ms_per_object`` the wall's growth from
the previous size per added object (start-up and parsing of the rules taken out), likewise the
memory. A size whose projected wall time (from the sizes measured before it) would take the bench
past ``--budget`` seconds, or whose projected peak memory exceeds 80% of the memory available, is
skipped and reported with its projection.

``--smoke``: N = 2 and 4, the restart at 4; under bench/out/smoke/dag/.

JSON (bench/results/dag.json): ``rows`` (per N: objects, wall_s, cpu_s, peak_gb, ms_per_object,
mb_per_object, marginal figures, load; or skipped with the projection), ``restart`` (the same for
the half-present run, with the outputs created), ``snakefile``, ``snakemake_args``, ``cores``.
"""

from __future__ import annotations

import argparse
import csv
import os
import shlex
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _common import OUT, REPO, parse, repo_config, table, write_json  # noqa: E402

DEFAULT_MANIFEST = REPO / "data" / "objects" / "manifest.tsv"
CORES = 2

# The jobs of the workflow's DAG in this folder, through Snakemake's API (as bench_throughput reads
# the rules' threads): one line per job, its rule, wildcards, outputs (with the directory flag) and
# its depth (0: no job upstream of it).
_LIST_JOBS = r"""
import json, sys
from pathlib import Path
from snakemake.api import SnakemakeApi
from snakemake.io import is_flagged
from snakemake.settings.enums import Quietness
from snakemake.settings.types import DAGSettings, OutputSettings, ResourceSettings

with SnakemakeApi(OutputSettings(quiet={Quietness.ALL})) as api:
    wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=Path(sys.argv[1]),
                      workdir=Path(sys.argv[2]))
    wf.dag(DAGSettings())
    w = wf._workflow
    w._prepare_dag(forceall=False, ignore_incomplete=True, lock_warn_only=True)
    w._build_dag()
    dag = w.dag
    depth = {}
    for level, jobs in enumerate(dag.toposorted()):
        for job in jobs:
            depth[job] = level
    with open(sys.argv[3], "w") as out:
        for job in dag.jobs:
            out.write(json.dumps({"rule": job.rule.name, "wildcards": dict(job.wildcards_dict),
                                  "depth": depth.get(job, 0),
                                  "output": [[str(f), bool(is_flagged(f, "directory"))] for f in job.output]}) + "\n")
"""


def write_copies(folder: Path, n: int, manifest: Path = DEFAULT_MANIFEST) -> Path:
    """``folder``/manifest.tsv: N copies of the manifest's objects, round-robin (copy k of object
    o is ``o__c<k>``), with absolute mesh paths; and ``folder``/config.yaml, the repository's
    config with that manifest. Returns the manifest."""
    import yaml

    with manifest.open(newline="") as f:
        reader = csv.DictReader((ln for ln in f if not ln.startswith("#")), delimiter="\t")
        cols, rows = list(reader.fieldnames or []), list(reader)
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / "manifest.tsv"
    with out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, delimiter="\t", lineterminator="\n")
        w.writeheader()
        for i in range(n):
            r = dict(rows[i % len(rows)])
            r["object_id"] = f"{r['object_id']}__c{i // len(rows):05d}"
            r["path"] = str((manifest.parent / r["path"]).resolve())
            w.writerow(r)
    cfg = repo_config()
    cfg["manifest"] = str(out)
    (folder / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return out


def fresh(folder: Path) -> None:
    """Nothing of a previous run in ``folder``: no results/, no .snakemake/."""
    for d in ("results", ".snakemake"):
        shutil.rmtree(folder / d, ignore_errors=True)


def dry_run(folder: Path, snakefile: Path, extra: list[str], timeout: float | None) -> dict:
    """The dry run in ``folder``: wall seconds, CPU seconds and peak RSS (GB) of its process."""
    shutil.rmtree(folder / ".snakemake", ignore_errors=True)  # no lock, no cached inventory
    # -q: no job listing, so the dry run is the planning (parsing, the DAG, what needs to run);
    # without it (or with --quiet all) the dry-run executor also formats every job, half as long again
    cmd = [sys.executable, "-m", "snakemake", "-s", str(snakefile), "-q", "-n", "--cores", str(CORES), *extra]
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    load = round(os.getloadavg()[0], 2)
    log = (folder / "dry_run.log").open("w")
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=folder, env=env, stdout=log, stderr=subprocess.STDOUT)
    killer = threading.Timer(timeout, p.kill) if timeout else None
    if killer:
        killer.start()
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    p.returncode = os.waitstatus_to_exitcode(status)  # reaped here; keep Popen from waiting again
    if killer:
        killer.cancel()
    log.close()
    row = {"wall_s": wall, "cpu_s": ru.ru_utime + ru.ru_stime, "peak_gb": ru.ru_maxrss / 1024 ** 2,
           "load": load, "command": shlex.join(cmd)}
    if p.returncode != 0:
        if timeout and wall >= timeout:
            return dict(row, timed_out=True)
        tail = (folder / "dry_run.log").read_text()[-3000:]
        raise SystemExit(f"the dry run failed in {folder} (exit {p.returncode}):\n{tail}")
    return row


def half_present(folder: Path, snakefile: Path, wildcard: str = "object") -> dict:
    """Create the outputs of every job of the first half of the manifest's objects (see the
    module's doc). Returns what was created."""
    import json

    with (folder / "manifest.tsv").open(newline="") as f:
        ids = [r["object_id"] for r in csv.DictReader(f, delimiter="\t")]
    half = set(ids[: len(ids) // 2])
    listing = folder / "jobs.jsonl"
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", _LIST_JOBS, str(snakefile), str(folder), str(listing)],
                       cwd=folder, capture_output=True, text=True, check=False)
    if p.returncode != 0:
        raise SystemExit(f"could not list the workflow's jobs in {folder}:\n{p.stderr[-3000:]}")
    list_s = time.perf_counter() - t
    jobs = [json.loads(ln) for ln in listing.read_text().splitlines()]
    chosen = [j for j in jobs if j["wildcards"].get(wildcard) in half]
    if not chosen:
        raise SystemExit(f"no job of the DAG has a {wildcard!r} wildcard: nothing to make present")
    base = time.time() - 3600 - (max(j["depth"] for j in chosen) + 2) * 60
    os.utime(folder / "manifest.tsv", (base, base))  # older than everything made from it
    files = 0
    for j in sorted(chosen, key=lambda j: j["depth"]):
        ts = base + (j["depth"] + 1) * 60  # each level a minute newer than its inputs
        for path, is_dir in j["output"]:
            p = folder / path
            if is_dir:
                p.mkdir(parents=True, exist_ok=True)
                stamp = p / ".snakemake_timestamp"
                stamp.touch()
                os.utime(stamp, (ts, ts))
            else:
                p.parent.mkdir(parents=True, exist_ok=True)
                p.touch()
            os.utime(p, (ts, ts))
            files += 1
    shutil.rmtree(folder / ".snakemake", ignore_errors=True)
    return {"objects_present": len(half), "jobs_in_dag": len(jobs), "jobs_present": len(chosen),
            "outputs_created": files, "listing_s": list_s}


def project(rows: list[dict], n: int, key: str) -> float | None:
    """``key`` at N objects, from the sizes measured: the line through the last two, or through
    the origin with one."""
    done = [r for r in rows if key in r and not r.get("skipped") and not r.get("timed_out")]
    if not done:
        return None
    b = done[-1]
    if len(done) == 1:
        return b[key] * n / b["objects"]
    a = done[-2]
    slope = (b[key] - a[key]) / (b["objects"] - a["objects"])
    return b[key] + slope * (n - b["objects"])


def mem_available_gb() -> float | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) / 1024 ** 2
    except OSError:
        pass
    return None


def per_object(row: dict, prev: dict | None) -> dict:
    n = row["objects"]
    out = {"ms_per_object": 1000 * row["wall_s"] / n, "cpu_ms_per_object": 1000 * row["cpu_s"] / n,
           "mb_per_object": 1024 * row["peak_gb"] / n}
    if prev is not None:
        dn = n - prev["objects"]
        out.update(marginal_ms_per_object=1000 * (row["wall_s"] - prev["wall_s"]) / dn,
                   marginal_cpu_ms_per_object=1000 * (row["cpu_s"] - prev["cpu_s"]) / dn,
                   marginal_mb_per_object=1024 * (row["peak_gb"] - prev["peak_gb"]) / dn)
    return out


def main(argv: list[str] | None = None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--objects", default="500,2000,8000,33710", help="sizes N, comma-separated")
    ap.add_argument("--restart", type=int, default=2000, help="N of the half-present restart (0: none)")
    ap.add_argument("--budget", type=float, default=900.0, help="seconds the bench may take; "
                                                                "sizes projected past it are skipped")
    ap.add_argument("--snakefile", default=str(REPO / "Snakefile"))
    ap.add_argument("--snakemake-args", default="", help="appended to every dry run (e.g. a target, --batch)")
    ap.add_argument("--work", default=None, help="scratch folder (default bench/out/dag/)")
    args = parse(ap, argv, __file__)
    sizes = [2, 4] if args.smoke else sorted({int(x) for x in args.objects.split(",") if x.strip()})
    restart = 4 if args.smoke else args.restart
    if restart and restart not in sizes:
        sizes = sorted(sizes + [restart])
    work = Path(args.work) if args.work else (OUT / "smoke" / "dag" if args.smoke else OUT / "dag")
    snakefile = Path(args.snakefile).resolve()
    extra = shlex.split(args.snakemake_args)

    t0 = time.perf_counter()
    rows, restart_row, prev = [], None, None
    for n in sizes:
        elapsed = time.perf_counter() - t0
        proj_s, proj_gb, avail = project(rows, n, "wall_s"), project(rows, n, "peak_gb"), mem_available_gb()
        if proj_s is not None and elapsed + proj_s > args.budget:
            rows.append({"objects": n, "skipped": f"projected {proj_s:.0f} s, past the budget", "projected_s": proj_s})
            continue
        if proj_gb is not None and avail is not None and proj_gb > 0.8 * avail:
            rows.append({"objects": n, "skipped": f"projected {proj_gb:.1f} GB of {avail:.1f} GB available",
                         "projected_gb": proj_gb})
            continue
        folder = work / f"n{n}"
        write_copies(folder, n)
        fresh(folder)
        print(f"dry run, {n} objects ...", flush=True)
        row = {"objects": n, **dry_run(folder, snakefile, extra, args.budget - elapsed)}
        if row.get("timed_out"):
            rows.append(row)
            continue
        row.update(per_object(row, prev))
        rows.append(row)
        prev = row
        if n == restart:
            elapsed = time.perf_counter() - t0
            if elapsed + 2.5 * row["wall_s"] > args.budget:  # the listing, the files, the dry run
                restart_row = {"objects": n, "skipped": "projected past the budget"}
                continue
            rfolder = work / f"restart{n}"
            write_copies(rfolder, n)
            fresh(rfolder)
            print(f"restart with half the objects' outputs present, {n} objects ...", flush=True)
            made = half_present(rfolder, snakefile)
            restart_row = {"objects": n, **made, **dry_run(rfolder, snakefile, extra, None)}
            restart_row.update(ms_per_object=1000 * restart_row["wall_s"] / n,
                               cpu_ms_per_object=1000 * restart_row["cpu_s"] / n,
                               mb_per_object=1024 * restart_row["peak_gb"] / n)

    cols = ["objects", "wall_s", "cpu_s", "peak_gb", "ms_per_object", "marginal_ms_per_object",
            "marginal_cpu_ms_per_object", "marginal_mb_per_object", "load", "skipped"]
    print(table(rows, cols))
    if restart_row:
        print("restart, half the objects' outputs present:")
        print(table([restart_row], ["objects", "jobs_in_dag", "jobs_present", "wall_s", "cpu_s", "peak_gb",
                                    "ms_per_object", "load", "skipped"]))
    payload = {"rows": rows, "restart": restart_row, "snakefile": str(snakefile.relative_to(REPO)) if snakefile.is_relative_to(REPO) else str(snakefile),
               "snakemake_args": extra, "cores": CORES, "budget_s": args.budget,
               "note": "dry run of the default target from a fresh folder (no results/, no .snakemake/); "
                       "wall and CPU seconds and peak RSS of the snakemake process; restart: the outputs "
                       "of the first half of the objects' jobs present, without job metadata"}
    print("json:", write_json("dag", payload, args))


if __name__ == "__main__":
    main()
