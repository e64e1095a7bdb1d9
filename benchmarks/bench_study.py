"""Whole-study benchmarks, run through Snakemake as a user would.

Prints tables, asserts nothing. Each case copies the workflow into a temporary directory, runs
``snakemake -j2`` on the default config with overrides, and reports the wall time, the peak
memory of the largest job, and the time of each stage (from the ``benchmark:`` files).

The default case also prints the study's own arithmetic: the solver calls of the same runs
(verification, speeds, one-at-a-time, every Sobol run with its series as the chunk jobs keep
them), in this one process after a warm-up, on every core and on one; the ratio of the study's
wall time to it; and where each second of the study went: per job its start-up (a fresh
interpreter importing what the job's script imports, and numba loading the cached kernels of a
job that simulates) and the rest, its work; and Snakemake's own share (parsing and the DAG
before the first job, the run-tracking handlers, idle cores between jobs).

    python benchmarks/bench_study.py                      # default study, N = 1024: the breakdown
    python benchmarks/bench_study.py --n 1024 4096 16384 --timeseries off on
    python benchmarks/bench_study.py --scaling            # wall and memory against N and dt, series off and on
    python benchmarks/bench_study.py --tires linear       # only the paper's tyre model
    python benchmarks/bench_study.py --channels all       # store every channel of the Sobol series
    python benchmarks/bench_study.py --disk results/lajqi2012/sobol/timeseries   # bytes per value, per column
"""

from __future__ import annotations

import argparse
import ast
import collections
import copy
import csv
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
# scripts whose jobs simulate: their start-up includes numba loading the cached kernels
SIMULATING = {"paper", "sobol_chunk", "morris_screening"}


def _copy_project(dest: Path):
    for item in ("Snakefile", "workflow", "config", ".test"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item)


def _stage(rule_file: str) -> str:
    name = rule_file.removesuffix(".tsv")
    for prefix in ("sobol_chunk", "sobol_series_indices", "sobol_indices", "speeds", "verification", "oat"):
        if name.startswith(prefix):
            return prefix.rstrip("_v")
    return name


def _timed(args, cwd) -> tuple[subprocess.CompletedProcess, dict]:
    """Run ``args`` under /usr/bin/time: wall, user and system CPU of it and its children, peak RSS."""
    proc = subprocess.run(
        ["/usr/bin/time", "-f", "%e %U %S %M", *args], cwd=cwd, capture_output=True, text=True
    )
    wall, user, system, peak_kb = proc.stderr.strip().splitlines()[-1].split()
    return proc, {"wall": float(wall), "cpu": float(user) + float(system), "peak_mb": int(peak_kb) / 1024}


def _jobs(work: Path, t0: float) -> list[dict]:
    """Every job of the run: rule, start and end [s from the start of snakemake] from .snakemake/metadata."""
    jobs = {}
    for record in (work / ".snakemake" / "metadata").iterdir():
        meta = json.loads(record.read_text())
        if meta.get("starttime") is None or meta.get("endtime") is None:
            continue
        # one record per output file: a job is its rule and its log (one log file per job)
        job = jobs.setdefault(
            (meta["rule"], tuple(meta.get("log") or [record.name])), {"start": [], "end": []}
        )
        job["start"].append(meta["starttime"])
        job["end"].append(meta["endtime"])
    rows = [
        {"rule": rule, "start": min(job["start"]) - t0, "end": max(job["end"]) - t0}
        for (rule, _), job in jobs.items()
    ]
    return sorted(rows, key=lambda row: row["start"])


def _benchmarks(results: Path) -> dict:
    """Per benchmark file (its name without .tsv): wall s, CPU s and max RSS [MB] of the job."""
    out = {}
    for tsv in (results / "benchmarks").glob("*.tsv"):
        with tsv.open() as fh:
            row = next(csv.DictReader(fh, delimiter="\t"))

        def number(key, row=row):
            return float(row[key]) if row.get(key) not in (None, "", "NA", "-") else 0.0

        out[tsv.name.removesuffix(".tsv")] = {
            "s": number("s"),
            "cpu": number("cpu_time"),
            "rss": number("max_rss"),
        }
    return out


def run_case(overrides: dict, *, cores=2, keep=False, dry_run=False) -> dict:
    """Run the default study with ``--config`` overrides; return timings, jobs and memory."""
    work = Path(tempfile.mkdtemp(prefix="qvm-bench-"))
    try:
        _copy_project(work)
        (work / "override.yaml").write_text(yaml.safe_dump(overrides))
        args = [SNAKEMAKE, f"-j{cores}", "-q", "--configfile", "config/config.yaml", "override.yaml"]
        dry = _timed([*args, "-n"], work)[1] if dry_run else None  # parse, config, disk check, DAG
        t0 = time.time()
        proc, usage = _timed(args, work)
        if proc.returncode != 0:
            raise RuntimeError(f"snakemake failed for {overrides}:\n{proc.stderr[-3000:]}")
        study = overrides.get("study", "lajqi2012")
        results = work / "results" / study
        bench = _benchmarks(results)
        stages = defaultdict(lambda: [0.0, 0, 0.0, 0.0])  # seconds, jobs, max rss [MB], cpu seconds
        for name, row in bench.items():
            entry = stages[_stage(name)]
            entry[0] += row["s"]
            entry[1] += 1
            entry[2] = max(entry[2], row["rss"])
            entry[3] += row["cpu"]
        size = sum(f.stat().st_size for f in results.rglob("*") if f.is_file())
        series = sum(f.stat().st_size for f in (results / "sobol" / "timeseries").rglob("*") if f.is_file())
        return {
            **usage,
            "dry_run": dry,
            "stages": dict(stages),
            "benchmarks": bench,
            "jobs": _jobs(work, t0),
            "results_mb": size / 1e6,
            "series_mb": series / 1e6,
            "work": work if keep else None,
        }
    finally:
        if not keep:
            shutil.rmtree(work, ignore_errors=True)


def _print_case(label, result):
    print(
        f"\n{label}: wall {result['wall']:.1f} s, CPU {result['cpu']:.1f} s (snakemake and its jobs), "
        f"results {result['results_mb']:.0f} MB ({result['series_mb']:.0f} MB of series), "
        f"largest process {result['peak_mb']:.0f} MB (/usr/bin/time)"
    )
    print(f"  {'stage':<22} {'jobs':>5} {'job-seconds':>12} {'CPU-seconds':>12} {'max RSS [MB]':>13}")
    for stage, (seconds, jobs, rss, cpu) in sorted(result["stages"].items(), key=lambda kv: -kv[1][0]):
        print(f"  {stage:<22} {jobs:>5} {seconds:>12.1f} {cpu:>12.1f} {rss:>13.0f}")
    print("  (the jobs with a benchmark: file; CPU-seconds are the benchmark files' cpu_time, sampled)")


# --- the study's arithmetic ------------------------------------------------------------------


def _merged(base: dict, overrides: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        out[key] = _merged(out.get(key, {}), value) if isinstance(value, dict) else value
    return out


def arithmetic_seconds(overrides: dict, threads: int) -> dict:
    """Seconds of the solver calls of the study's runs, in this process, after a warm-up.

    The same runs as the workflow (the paper's verification, speeds and one-at-a-time runs, every
    run of the Sobol design at every speed and tyre model) with the same options (the Sobol runs
    keep their states at the stored rate, in the chunk jobs' batches). Nothing is written.
    """
    import numba
    import numpy as np

    from qvm.road import CosineBumps, SineInTime
    from qvm.sensitivity.sobol import oat_design, problem_from_spec, sobol_design
    from qvm.solve import simulate
    from qvm.stages.paper import METRICS_BATCH_RUNS
    from qvm.study.config import decimation, load_config
    from qvm.study.resources import series_batch_runs, stored_points
    from qvm.vehicle.parameters import PARAMETER_NAMES, load_vehicle

    cwd = os.getcwd()
    os.chdir(ROOT)  # the config's vehicle path is relative to the project
    try:
        config = _merged(load_config(ROOT / "config" / "config.yaml"), overrides)
        spec = load_vehicle(config["vehicle"])
    finally:
        os.chdir(cwd)
    numba.set_num_threads(threads)
    sim, sobol, ver = config["simulation"], config["sobol"], config["verification"]
    road, sine = CosineBumps.from_config(config["road"]), SineInTime(ver["amplitude"], ver["omega"])
    decimate = decimation(config)
    X = sobol_design(
        problem_from_spec(spec), sobol["n_base"], second_order=sobol["second_order"], seed=sobol["seed"]
    )
    batch = series_batch_runs(stored_points(sim, decimate)) if decimate else METRICS_BATCH_RUNS
    methods = ("exact", "rk4") if spec.suspension.is_linear else ("events", "DOP853")
    for tire in config["tire_models"]:  # warm-up: numba loads (or compiles) every kernel once
        simulate(
            X[:8],
            road,
            10,
            dt=sim["dt"],
            duration=0.1,
            keep_states=True,
            tire=tire,
            suspension=spec.suspension,
        )
    for method in methods:
        simulate(spec, sine, dt=sim["dt"], duration=0.1, method=method, road_input="sampled")
    out = {}
    t = time.perf_counter()
    for method in methods:
        simulate(spec, sine, dt=sim["dt"], duration=ver["duration"], method=method, road_input="sampled")
    out["verification"] = time.perf_counter() - t
    t = time.perf_counter()
    for speed in config["speeds_kmh"]:
        for tire in config["tire_models"]:
            simulate(spec, road, speed, dt=sim["dt"], duration=sim["duration"], tire=tire)
    design = oat_design(spec)
    oat = config["oat"]["speed_kmh"]
    for speed in oat if isinstance(oat, list) else [oat]:
        simulate(
            design[list(PARAMETER_NAMES)],
            road,
            speed,
            dt=sim["dt"],
            duration=sim["duration"],
            suspension=spec.suspension,
        )
    out["speeds, OAT"] = time.perf_counter() - t
    t = time.perf_counter()
    for speed in config["speeds_kmh"]:
        for tire in config["tire_models"]:
            for lo in range(0, len(X), batch):
                simulate(
                    np.ascontiguousarray(X[lo : lo + batch]),
                    road,
                    speed,
                    dt=sim["dt"],
                    duration=sim["duration"],
                    keep_states=decimate > 0,
                    decimate=max(decimate, 1),
                    tire=tire,
                    suspension=spec.suspension,
                )
    out["Sobol runs"] = time.perf_counter() - t
    out["total"] = sum(out.values())
    out["run-steps"] = (
        len(X) * len(config["speeds_kmh"]) * len(config["tire_models"]) * round(sim["duration"] / sim["dt"])
    )
    return out


def analysis_seconds(overrides: dict) -> dict:
    """One-thread seconds of the study's time-resolved Sobol analysis, in this process.

    The arithmetic of the ``sobol_series_indices`` jobs without their reading: the same
    estimators and bootstrap (:class:`qvm.sensitivity.series.SeriesIndices`, ``sobol.bootstrap``
    resamples) on an output of the stored series' shape (every run of the design at every stored
    time), once, times the number of (channel, speed, tyre model) cases. 0 without series.
    """
    import numpy as np

    from qvm.sensitivity.series import SeriesIndices
    from qvm.sensitivity.sobol import design_runs, sobol_problem
    from qvm.study.config import decimation, load_config
    from qvm.vehicle.parameters import load_vehicle

    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        config = _merged(load_config(ROOT / "config" / "config.yaml"), overrides)
        problem = sobol_problem(load_vehicle(config["vehicle"]))
    finally:
        os.chdir(cwd)
    sobol, sim = config["sobol"], config["simulation"]
    decimate = decimation(config)
    if not decimate:
        return {"case": 0.0, "cases": 0, "total": 0.0}
    n_samples = design_runs(problem, sobol["n_base"], sobol["second_order"])
    n_times = round(sim["duration"] / sim["dt"]) // decimate + 1
    Y = np.random.default_rng(0).standard_normal((n_samples, n_times))
    cases = len(sobol["time_channels"]) * len(config["speeds_kmh"]) * len(config["tire_models"])

    def one_case():
        indices = SeriesIndices.from_config(problem, n_samples, sobol)
        indices.add(Y)
        indices.aggregated()

    one_case()  # warm-up
    t = time.perf_counter()
    one_case()
    case = time.perf_counter() - t
    return {"case": case, "cases": cases, "total": case * cases}


# --- start-up of a job -----------------------------------------------------------------------


def _script_imports(script: Path) -> str:
    """The import statements of a workflow script, as code."""
    tree = ast.parse(script.read_text())
    lines = [ast.unparse(node) for node in tree.body if isinstance(node, ast.Import | ast.ImportFrom)]
    return "\n".join(line for line in lines if line != "import sys")


def startup_seconds(script: str, repeats: int = 3) -> dict:
    """Wall and CPU seconds of a job's start-up: a fresh interpreter importing snakemake's script
    support and what ``workflow/scripts/<script>.py`` imports, plus, for a job that simulates,
    numba loading the cached kernels (a 10-step run per tyre model). The least of ``repeats``."""
    code = "import snakemake.script\n" + _script_imports(ROOT / "workflow" / "scripts" / f"{script}.py")
    if script in SIMULATING:
        code += (
            "\nfrom qvm.solve import simulate\nfrom qvm.road import CosineBumps\nfrom qvm.vehicle.parameters import LAJQI2012"
            "\nfor tire in ('linear', 'liftoff'):"
            "\n    simulate(LAJQI2012, CosineBumps.from_config({'length': 5.0, 'bumps': []}), 10, dt=1e-3,"
            " duration=0.01, tire=tire, decimate=5)"
        )
    best = None
    for _ in range(repeats):
        before = os.times()
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
        wall = time.perf_counter() - t
        after = os.times()
        cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
        if best is None or wall < best["wall"]:
            best = {"wall": wall, "cpu": cpu}
    return best


def _script_of(rule: str) -> str | None:
    """The script a rule runs (from workflow/rules/*.smk), or None."""
    for smk in (ROOT / "workflow" / "rules").glob("*.smk"):
        text = smk.read_text()
        head = f"rule {rule}:"
        if head in text:
            body = text.split(head, 1)[1].split("\nrule ", 1)[0]
            if "SCRIPTS}/" in body:
                return body.split("SCRIPTS}/", 1)[1].split(".py", 1)[0]
    return None


def print_breakdown(result: dict, arithmetic: dict, cores: int):
    """Per rule: jobs, wall, start-up, work; then Snakemake's own share and the ratio."""
    jobs = result["jobs"]
    by_rule = collections.OrderedDict()
    for job in jobs:
        by_rule.setdefault(job["rule"], []).append(job)
    startups = {}
    for rule in by_rule:
        script = _script_of(rule)
        startups[rule] = startup_seconds(script) if script else {"wall": 0.0, "cpu": 0.0}
    print(f"\nwhere the time goes (per rule; start-up measured on its own, {cores} cores):")
    print(
        f"  {'rule':<22} {'jobs':>4} {'job wall [s]':>13} {'start-up [s]':>13} {'work [s]':>9} "
        f"{'start-up CPU/job':>17}"
    )
    total = {"wall": 0.0, "startup": 0.0}
    for rule, items in by_rule.items():
        wall = sum(job["end"] - job["start"] for job in items)
        startup = startups[rule]["wall"] * len(items)
        total["wall"] += wall
        total["startup"] += startup
        print(
            f"  {rule:<22} {len(items):>4} {wall:>13.1f} {startup:>13.1f} {wall - startup:>9.1f} "
            f"{startups[rule]['cpu']:>17.2f}"
        )
    print(
        f"  {'all jobs':<22} {len(jobs):>4} {total['wall']:>13.1f} {total['startup']:>13.1f} "
        f"{total['wall'] - total['startup']:>9.1f}"
    )
    first, last = min(job["start"] for job in jobs), max(job["end"] for job in jobs)
    idle = cores * (last - first) - total["wall"]
    dry = result["dry_run"]
    print("\nSnakemake's own share of the wall time:")
    if dry:
        print(f"  parse, config checks, disk check, DAG (snakemake -n)       {dry['wall']:6.1f} s")
    print(f"  start of snakemake to the first job (the above, onstart)   {first:6.1f} s")
    print(f"  last job to the end of snakemake (onsuccess: manifest)     {result['wall'] - last:6.1f} s")
    print(
        f"  idle core-seconds between the first job and the last       {idle:6.1f} s  ({cores} cores x {last - first:.1f} s - job wall)"
    )
    critical = _critical_path(jobs)
    print("\ncritical path (each job waits for the one before it or for a free core):")
    for job in critical:
        print(f"  {job['rule']:<22} {job['start']:6.1f} -> {job['end']:6.1f} s")
    a = arithmetic
    print(
        f"\narithmetic of the same runs in one process: {a['total']:.2f} s on {a['threads']} threads "
        f"({a['one_thread']:.2f} s on 1); " + ", ".join(f"{k} {v:.2f} s" for k, v in a["parts"].items())
    )
    print(
        f"study wall / arithmetic = {result['wall']:.1f} / {a['total']:.2f} = {result['wall'] / a['total']:.1f}x "
        f"(CPU-seconds / one-thread arithmetic = {result['cpu']:.1f} / {a['one_thread']:.2f} = "
        f"{result['cpu'] / a['one_thread']:.1f}x)"
    )
    an = a.get("analysis")
    if an and an["cases"]:
        floor = a["one_thread"] + an["total"]
        print(
            f"time-resolved Sobol analysis in one process, one thread: {an['total']:.2f} s "
            f"({an['cases']} cases x {an['case']:.2f} s, the bootstrap of sobol_series_indices without reading)"
        )
        print(
            f"study wall / (arithmetic + analysis on {cores} cores) = {result['wall']:.1f} / "
            f"{floor / cores:.2f} = {result['wall'] / (floor / cores):.1f}x; CPU-seconds / (one-thread "
            f"arithmetic + analysis) = {result['cpu']:.1f} / {floor:.2f} = {result['cpu'] / floor:.1f}x"
        )


def _critical_path(jobs: list[dict]) -> list[dict]:
    """The chain of jobs back from the last to end, each the job that ended last before it began."""
    chain = [max(jobs, key=lambda job: job["end"])]
    while True:
        before = [job for job in jobs if job["end"] <= chain[-1]["start"] + 0.05 and job is not chain[-1]]
        if not before:
            return chain[::-1]
        chain.append(max(before, key=lambda job: job["end"]))


def print_disk(folder: Path):
    """Compressed bytes per value of each column of a Sobol series folder (Parquet footers)."""
    import pyarrow.parquet as pq

    sizes, rows, files = collections.Counter(), 0, 0
    for part in sorted(folder.rglob("*.parquet")):
        meta = pq.ParquetFile(part).metadata
        rows += meta.num_rows
        files += 1
        for g in range(meta.num_row_groups):
            group = meta.row_group(g)
            for c in range(group.num_columns):
                column = group.column(c)
                sizes[column.path_in_schema] += column.total_compressed_size
    print(f"\n{folder}: {files} parts, {rows:,} stored points (run x time)")
    print(f"  {'column':<10} {'bytes per value':>16}")
    for name, size in sizes.items():
        print(f"  {name:<10} {size / rows:>16.3f}")
    print(f"  {'all':<10} {sum(sizes.values()) / rows:>16.3f}")


def header():
    import numba
    import numpy

    print("qvm study benchmark")
    print(f"  command : {' '.join([Path(sys.executable).name, *sys.argv])}")
    print(f"  machine : {platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    print(f"  numpy {numpy.__version__}, numba {numba.__version__}")
    load = os.getloadavg()
    print(
        f"  load    : {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (1, 5, 15 min, at start; timings are wall clock)"
    )


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--n", type=int, nargs="+", default=[1024], help="Sobol base samples N")
    parser.add_argument("--timeseries", choices=("on", "off"), nargs="+", default=["on"])
    parser.add_argument("--tires", nargs="+", default=None, help="tire_models override, e.g. linear")
    parser.add_argument(
        "--channels", choices=("needed", "all"), default=None, help="sobol.timeseries_channels"
    )
    parser.add_argument("--scaling", action="store_true", help="wall/memory against N and dt")
    parser.add_argument(
        "--no-breakdown", action="store_true", help="skip the arithmetic and the per-job table"
    )
    parser.add_argument(
        "--disk", type=Path, default=None, help="bytes per value of each column of a series folder"
    )
    args = parser.parse_args(argv)
    # one BLAS thread in this process, as in a one-thread job (Snakemake sets the jobs' own):
    # before numpy is imported, which reads it once
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    header()
    if args.disk:
        print_disk(args.disk)
        return
    tires = {} if args.tires is None else {"tire_models": list(args.tires)}
    channels = {} if args.channels is None else {"timeseries_channels": args.channels}

    if args.scaling:
        # metrics only: the cost of the arithmetic and the jobs around it; then series on, where
        # a chunk job's memory would grow with its samples if it held them all at once
        cases = [
            ("N", n, {"sobol": {"n_base": n, "timeseries_rate_hz": 0}}) for n in (256, 1024, 4096, 16384)
        ]
        cases += [
            (
                "dt",
                dt,
                {
                    "sobol": {"n_base": 1024, "timeseries_rate_hz": 0},
                    "simulation": {"dt": dt, "duration": 12.0},
                },
            )
            for dt in (0.002, 0.001, 0.0005)
        ]
        cases += [
            ("N+series", n, {"sobol": {"n_base": n, "timeseries_rate_hz": 50, **channels}})
            for n in (256, 1024, 4096)
        ]
        print(
            f"\n{'varied':<9} {'value':>8} {'run-steps':>10} {'wall [s]':>9} {'chunk job-s':>12} "
            f"{'ns/run-step':>12} {'largest process [MB]':>21} {'results [MB]':>13}"
        )
        config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
        for kind, value, overrides in cases:
            r = run_case({**overrides, **tires})
            n_base = overrides["sobol"]["n_base"]
            dt = overrides.get("simulation", config["simulation"])["dt"]
            n_tires = len(tires.get("tire_models", config["tire_models"]))
            run_steps = n_base * 12 * len(config["speeds_kmh"]) * n_tires * round(12.0 / dt)
            chunk = r["stages"].get("sobol_chunk", [0, 0, 0, 0])
            print(
                f"{kind:<9} {value:>8g} {run_steps:>10.3g} {r['wall']:>9.1f} {chunk[0]:>12.1f} "
                f"{chunk[0] / run_steps * 1e9:>12.2f} {r['peak_mb']:>21.0f} {r['results_mb']:>13.0f}",
                flush=True,
            )
        print(
            "  run-steps = N (2D + 2) samples x speeds x tyre models x duration / dt; ns/run-step = "
            "chunk job-seconds / run-steps (single-thread jobs, start-up included)"
        )
        return

    breakdown = not args.no_breakdown and len(args.n) == 1 and len(args.timeseries) == 1
    for n in args.n:
        for ts in args.timeseries:
            rate = 50 if ts == "on" else 0
            overrides = {"sobol": {"n_base": n, "timeseries_rate_hz": rate, **channels}, **tires}
            label = f"N = {n}, time series {ts}, channels {args.channels or 'default'}, tyres {args.tires or 'default'}"
            if breakdown:
                cores = os.cpu_count()
                arithmetic = {"parts": arithmetic_seconds(overrides, cores)}
                arithmetic["total"], arithmetic["threads"] = arithmetic["parts"].pop("total"), cores
                arithmetic["parts"].pop("run-steps")
                arithmetic["one_thread"] = arithmetic_seconds(overrides, 1)["total"]
                arithmetic["analysis"] = analysis_seconds(overrides)
                result = run_case(overrides, dry_run=True)
                _print_case(label, result)
                print_breakdown(result, arithmetic, 2)
                print(f"  load at the end: {os.getloadavg()[0]:.2f} (1 min)")
            else:
                _print_case(label, run_case(overrides))


if __name__ == "__main__":
    main()
