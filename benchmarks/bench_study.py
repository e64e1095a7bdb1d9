"""Whole-study benchmarks, run through Snakemake as a user would.

Prints tables, asserts nothing. Each case copies the workflow into a temporary directory, runs
``snakemake -j2`` on the default config with overrides, and reports the wall time, the peak
memory of the largest job, and the time of each stage (from the ``benchmark:`` files).

    python benchmarks/bench_study.py                      # default study, N = 1024
    python benchmarks/bench_study.py --n 1024 4096 16384 --timeseries off on
    python benchmarks/bench_study.py --scaling            # wall and memory against N and dt, series off and on
    python benchmarks/bench_study.py --tires linear       # only the paper's tyre model
"""

from __future__ import annotations

import argparse
import csv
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


def _copy_project(dest: Path):
    for item in ("Snakefile", "workflow", "config", ".test"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item)


def _stage(rule_file: str) -> str:
    name = rule_file.removesuffix(".tsv")
    for prefix in ("sobol_chunk", "sobol_indices", "speeds", "verification", "oat"):
        if name.startswith(prefix):
            return prefix.rstrip("_v")
    return name


def run_case(overrides: dict, *, cores=2, keep=False) -> dict:
    """Run the default study with ``--config`` overrides; return timings and memory."""
    work = Path(tempfile.mkdtemp(prefix="qvm-bench-"))
    try:
        _copy_project(work)
        (work / "override.yaml").write_text(yaml.safe_dump(overrides))
        args = [SNAKEMAKE, f"-j{cores}", "-q", "--configfile", "config/config.yaml", "override.yaml"]
        t0 = time.perf_counter()
        proc = subprocess.run(["/usr/bin/time", "-f", "%M", *args], cwd=work, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError(f"snakemake failed for {overrides}:\n{proc.stderr[-3000:]}")
        study = overrides.get("study", "lajqi2012")
        peak_kb = int(proc.stderr.strip().splitlines()[-1])  # /usr/bin/time -f %M: largest process
        stages = defaultdict(lambda: [0.0, 0, 0.0])  # seconds, jobs, max rss [MB]
        for tsv in (work / "results" / study / "benchmarks").glob("*.tsv"):
            with tsv.open() as fh:
                row = next(csv.DictReader(fh, delimiter="\t"))
            entry = stages[_stage(tsv.name)]
            entry[0] += float(row["s"])
            entry[1] += 1
            entry[2] = max(entry[2], float(row["max_rss"]) if row["max_rss"] not in ("", "NA", "-") else 0.0)
        size = sum(f.stat().st_size for f in (work / "results" / study).rglob("*") if f.is_file())
        return {"wall": wall, "stages": dict(stages), "results_mb": size / 1e6, "peak_mb": peak_kb / 1024}
    finally:
        if not keep:
            shutil.rmtree(work, ignore_errors=True)


def _print_case(label, result):
    print(
        f"\n{label}: wall {result['wall']:.1f} s, results {result['results_mb']:.0f} MB, "
        f"largest process {result['peak_mb']:.0f} MB"
    )
    print(f"  {'stage':<16} {'jobs':>5} {'job-seconds':>12} {'max RSS [MB]':>13}")
    for stage, (seconds, jobs, rss) in sorted(result["stages"].items(), key=lambda kv: -kv[1][0]):
        print(f"  {stage:<16} {jobs:>5} {seconds:>12.1f} {rss:>13.0f}")


def header():
    import numba
    import numpy

    print("qvm study benchmark")
    print(f"  command : {' '.join([Path(sys.executable).name, *sys.argv])}")
    print(f"  machine : {platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    print(f"  numpy {numpy.__version__}, numba {numba.__version__}")
    print(f"  load    : {os.getloadavg()[0]:.2f} (1 min, at start; timings are wall clock)")


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--n", type=int, nargs="+", default=[1024], help="Sobol base samples N")
    parser.add_argument("--timeseries", choices=("on", "off"), nargs="+", default=["on"])
    parser.add_argument("--tires", nargs="+", default=None, help="tire_models override, e.g. linear")
    parser.add_argument("--scaling", action="store_true", help="wall/memory against N and against dt")
    args = parser.parse_args(argv)
    header()
    tires = {} if args.tires is None else {"tire_models": list(args.tires)}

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
            ("N+series", n, {"sobol": {"n_base": n, "timeseries_rate_hz": 50}}) for n in (256, 1024, 4096)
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
            chunk = r["stages"].get("sobol_chunk", [0, 0, 0])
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

    for n in args.n:
        for ts in args.timeseries:
            rate = 50 if ts == "on" else 0
            overrides = {"sobol": {"n_base": n, "timeseries_rate_hz": rate}, **tires}
            _print_case(f"N = {n}, time series {ts}, tyres {args.tires or 'default'}", run_case(overrides))


if __name__ == "__main__":
    main()
