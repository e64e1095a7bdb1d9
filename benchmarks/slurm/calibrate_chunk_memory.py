"""Peak memory of one Sobol chunk job, to calibrate the constants of :mod:`qvm.study.resources`.

Runs the real rule ``sobol_chunk`` through Snakemake in a temporary copy of the project for a
grid of (chunk size, time-series rate, duration, tyre model) and prints, per job:

* ``bench``: the ``max_rss`` [MB] of Snakemake's own ``benchmark:`` file. Snakemake samples it
  once a second (every 30 s after the first 30 s), so a peak shorter than that is missed: the
  peak of ``sobol_chunk`` is the few hundred milliseconds in which the time series are converted
  and written, so ``bench`` reads low;
* ``peak``: the true peak, ``ru_maxrss`` of the job's processes (the largest of the Snakemake
  process and the script it runs; RUSAGE_CHILDREN of a wrapper around ``snakemake``);
* ``asked``: what ``sobol_chunk`` requests for that job (``qvm.study.resources.sobol_chunk_resources``,
  called by workflow/rules/common.smk);
* ``s``: wall time of the job from the benchmark file.

Each job is a fresh Python process, so the numbers include the interpreter,
numpy/numba/pandas/pyarrow and the numba JIT cache load.

    .venv/bin/python benchmarks/slurm/calibrate_chunk_memory.py            # the default grid
    .venv/bin/python benchmarks/slurm/calibrate_chunk_memory.py --quick    # three points

Takes a few minutes on two cores; results are not kept.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))

# (chunk_size, timeseries_rate_hz, duration [s], tyre model)
GRID = [
    (512, 50, 12.0, "linear"),
    (4096, 50, 12.0, "linear"),
    (16384, 50, 12.0, "linear"),
    (65536, 50, 12.0, "linear"),
    (16384, 50, 12.0, "liftoff"),
    (65536, 0, 12.0, "linear"),
    (16384, 200, 12.0, "linear"),
    (4096, 50, 48.0, "linear"),
]
QUICK = [GRID[0], GRID[3], GRID[5]]

# runs its arguments and prints the peak RSS [KiB] of the processes it waited for
PEAK_WRAPPER = (
    "import resource, subprocess, sys; "
    "rc = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode; "
    "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss); sys.exit(rc)"
)


def study_config(chunk_size, rate, duration):
    config = yaml.safe_load((ROOT / ".test" / "config.yaml").read_text())
    config["study"] = "calibrate"
    config["speeds_kmh"] = [20]
    config["simulation"] = {"dt": 0.001, "duration": duration}
    # N (2D + 2) = 12 N samples; the smallest power of two that fills one chunk
    n_base = 1
    while 12 * n_base < chunk_size:
        n_base *= 2
    config["sobol"].update(n_base=n_base, chunk_size=chunk_size, timeseries_rate_hz=rate)
    return config


def tire_config(config, tire):
    return {**config, "tire_models": [tire]}  # a chunk job runs every tyre model; here one


def requested_mb(workdir, config, tire):
    """What the workflow asks for this chunk (via a dry run's job list): qvm.study.resources' request."""
    out = subprocess.run(
        [SNAKEMAKE, _target(tire), "-n", "--forceall", "--configfile", "cal.yaml"],
        cwd=workdir,
        capture_output=True,
        text=True,
    )
    for line in out.stdout.splitlines():
        line = line.strip()
        if line.startswith("resources:") and "mem_mb=" in line:
            return int(line.split("mem_mb=")[1].split(",")[0])
    return None


def _target(tire):
    return f"results/calibrate/sobol/timeseries/speed_kmh=20/tire={tire}/part-0000.parquet"


def measure(workdir, point):
    chunk_size, rate, duration, tire = point
    config = tire_config(study_config(chunk_size, rate, duration), tire)
    (workdir / "cal.yaml").write_text(yaml.safe_dump(config))
    shutil.rmtree(workdir / "results", ignore_errors=True)
    # samples first, on their own, so that the peak below is the chunk job's
    for target in ("results/calibrate/sobol/samples.parquet", _target(tire)):
        run = subprocess.run(
            [sys.executable, "-c", PEAK_WRAPPER, SNAKEMAKE, target, "-j2", "--configfile", "cal.yaml"],
            cwd=workdir,
            capture_output=True,
            text=True,
        )
        if run.returncode != 0:
            raise SystemExit(f"snakemake failed for {point}:\n{run.stderr[-3000:]}")
    peak_mb = int(run.stdout.strip().splitlines()[-1]) / 1024  # ru_maxrss is in KiB on Linux
    bench = workdir / "results/calibrate/benchmarks" / "sobol_chunk_v20_0000.tsv"
    with bench.open() as f:
        row = next(csv.DictReader(f, delimiter="\t"))
    return peak_mb, float(row["max_rss"]), float(row["s"]), requested_mb(workdir, config, tire)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="three points instead of the grid")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="qvm-calibrate-") as tmp:
        workdir = Path(tmp)
        for item in ("Snakefile", "workflow", "config", ".test"):
            src = ROOT / item
            (shutil.copytree if src.is_dir() else shutil.copy)(src, workdir / item)
        print(
            f"{'chunk':>6} {'rate':>5} {'dur':>5} {'tyre':>8} {'points':>10} {'peak':>6} {'bench':>6} {'asked':>6} {'s':>6}"
        )
        for point in QUICK if args.quick else GRID:
            chunk_size, rate, duration, tire = point
            points = chunk_size * (int(round(duration * rate)) + 1) if rate else 0
            peak, bench, seconds, asked = measure(workdir, point)
            print(
                f"{chunk_size:>6} {rate:>5g} {duration:>5g} {tire:>8} {points:>10} {peak:>6.0f} {bench:>6.0f} {asked or '-':>6} {seconds:>6.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
