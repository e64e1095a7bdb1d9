"""What one Sobol chunk job holds and asks for, and what a whole study stores on disk.

One model serves the job and the scheduler. :func:`series_batch_runs` sizes the batch of runs
that a chunk job simulates and writes at once, so that its time series stay within
:data:`SERIES_BATCH_BYTES`; :func:`sobol_chunk_resources` turns the same batch into the
``mem_mb`` and ``runtime`` that ``workflow/rules/common.smk`` requests for the job (docs/guide/scaling.md,
"Resources of each job"). Both count the time series with the one constant
:data:`SERIES_BYTES_PER_POINT`.

:func:`study_bytes` estimates the bytes a study stores from its config alone, so that the
workflow can refuse a study that would not fit before any job runs (``workflow/rules/disk.smk``);
its constants are calibrated on ``du`` of the default study's results. The command line has the
same kind of preflight for memory: :func:`simulate_memory_check` refuses a ``qvm simulate`` run
whose time grid would not fit (``--duration 1e9`` asked for terabytes).

The memory and run time constants are calibrated on the true peak RSS and wall time of real ``sobol_chunk`` jobs
(``benchmarks/slurm/calibrate_chunk_memory.py``; rerun it after changing the solver or the
store). The Snakefile imports this module, so it must not import numba.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path
from typing import NamedTuple

from qvm.kernels.layout import LANES  # the kernel's lane count, without numba
from qvm.measures.columns import CHANNEL_UNITS, METRIC_NAMES
from qvm.sensitivity.sizes import LEVELS, n_sobol_samples
from qvm.study.config import decimation
from qvm.study.layout import oat_speeds
from qvm.study.ride import _chunk_runs, ride_sobol_chunk_peak_mb, ride_stored_values, sobol_time_domain
from qvm.vehicle.parameters import PARAMETER_NAMES, load_vehicle

__all__ = [
    "SERIES_BATCH_BYTES",
    "SERIES_BYTES_PER_POINT",
    "SERIES_CHANNEL_BYTES",
    "SERIES_POINT_BYTES",
    "SERIES_VALUE_BYTES",
    "StudyBytes",
    "chunk_count",
    "design_factors",
    "disk_check",
    "stored_channels",
    "ride_sobol_chunk_resources",
    "stored_points",
    "series_batch_runs",
    "sobol_chunk_peak_mb",
    "sobol_indices_peak_mb",
    "sobol_chunk_resources",
    "job_request",
    "study_bytes",
]

SERIES_BATCH_BYTES = 96e6  # [B] time series held at once by a Sobol chunk job, whatever its size
# [B] per (run, stored time point) at the peak, while a batch's series are converted and written:
# float64 states and channels, float32 copies, Arrow buffers (calibrate_chunk_memory.py)
SERIES_BYTES_PER_POINT = 210
BASE_MB = 270  # [MB] interpreter, numpy/numba/pandas/pyarrow, the samples, the metrics
MB_PER_SAMPLE = 0.001  # [MB] per run of the chunk: the solver's per-run arrays and the metrics
# [s] per run and time step on 2 threads, the slowest integration path (the events method of a
# nonlinear suspension, 145 ns measured) with margin; the linear tyre takes 19 ns, lift-off 51 ns
SECONDS_PER_STEP = 3e-7
# The sobol_indices job holds every run's metrics (gathered, then as the analysis's frames) and,
# during each analysis, the bootstrap's resample indices (N x R int64). Measured max RSS (its
# benchmark file; series off; the paper's 5 parameters, 3 speeds, 2 tyre models, 6 metrics, R =
# 500): 206-213 MB at N = 1024, 274 MB at 4096, 439 MB at 16384, 1620 MB at 65536. Fitted on the
# first, second and last; 16384 is overestimated by 24 % (its ~1 s samples may miss the peak).
ANALYSIS_BASE_MB = 185  # [MB] interpreter, pandas/pyarrow, qvm
ANALYSIS_BYTES_PER_VALUE = 27.6  # [B] per value of the gathered metrics table (~3.5 float64 copies)
MEMORY_MARGIN = 1.5  # requested / calibrated peak memory
MEMORY_STEP_MB = 256  # [MB] requests are whole steps of this
RUNTIME_MARGIN = 10  # requested / estimated kernel time
STARTUP_MIN = 2  # [min] start-up and, on a fresh checkout, the numba JIT compilation (~1 min)
MIN_RUNTIME_MIN = 10  # [min] the least run time requested

# On disk, calibrated on the default study's series with every channel (sobol.timeseries_channels
# all: 44.3e6 stored points, 1051.5 MB): the compressed size of each column over its values, from
# the Parquet footers (benchmarks/bench_study.py --disk prints them). A signal takes 2.78 B per
# value as float32 + LZ4, from 2.0 B at 10 km/h (the vehicle at rest until the first bump, which
# compresses) to 3.25 B at 40 km/h (its densest part, +17 %); the road is mostly flat, f_z is the
# static load plus f_tire in float32 (its low bits are lost); t and sample are dictionaries.
SERIES_POINT_BYTES = 0.21  # [B] per (run, stored point): the columns t and sample
SERIES_VALUE_BYTES = 2.78  # [B] per (run, stored point, channel), a signal's float32 + LZ4
SERIES_CHANNEL_BYTES = {"z_r": 0.04, "f_z": 1.40, "f_tire": 2.57}  # [B] the channels that differ
TABLE_VALUE_BYTES = 4.46  # [B] per float64 value of the other tables (20.2 MB for 4.52e6 values)
FIGURE_BYTES = 231e3  # [B] per PNG figure at FIGURE_DPI (4.16 MB for 18 figures)
FIGURE_DPI = 120  # [dots per inch] of the calibration: a figure's bytes grow as the dpi squared
FIXED_BYTES = 0.3e6  # [B] summary, HTML tables, run records, indices of the metrics
# figures of every study (fig05-fig14, the speeds figure) and per tyre model: indices, S2,
# convergence and output distributions, plus the time-resolved indices when series are stored
# (workflow/rules/report.smk)
FIGURES_PER_STUDY, FIGURES_PER_TIRE = 10, 4
OAT_FIGURES = 3  # Figs 12-14 at each further speed of oat.speed_kmh
RIDE_FIGURES = 4  # figures of the ride stage when ride.classes is set (workflow/rules/ride.smk)
# refuse a study whose estimate times this exceeds the free space: the densest series measured
# (40 km/h) take 15 % more than the calibrated mean
FREE_SPACE_MARGIN = 1.2
# the config keys that set a study's size, named by a refusal
SIZE_KEYS = ("sobol.n_base", "sobol.timeseries_rate_hz", "simulation.duration", "speeds_kmh", "tire_models")
INDEX_COLUMNS = 4  # S1, S1_conf, ST, ST_conf per time, channel and parameter


def design_factors(config: dict) -> int:
    """Factors of a study's Sobol design: the vehicle file's groups, or its five parameters."""

    return load_vehicle(config["vehicle"]).n_factors


def _n_samples(sobol: dict, factors: int = len(PARAMETER_NAMES)) -> int:
    return n_sobol_samples(sobol["n_base"], factors, sobol["second_order"])


def chunk_count(sobol: dict, factors: int = len(PARAMETER_NAMES)) -> int:
    """Number of (speed, chunk) jobs per speed of the Sobol stage (``factors``: of the design,
    :func:`design_factors`)."""
    return -(-_n_samples(sobol, factors) // sobol["chunk_size"])


def _largest_chunk(config: dict) -> int:
    """Runs of the largest chunk: the chunk size, or every sample when there are fewer."""
    sobol = config["sobol"]
    return min(sobol["chunk_size"], _n_samples(sobol, design_factors(config)))


def _steps(simulation: dict) -> int:
    return round(simulation["duration"] / simulation["dt"])


def stored_points(simulation: dict, decimate: int) -> int:
    """Samples of each run's series that a Sobol chunk stores (0 when ``decimate`` is 0)."""
    return _steps(simulation) // decimate + 1 if decimate else 0


def stored_channels(sobol: dict) -> list[str]:
    """The channels a Sobol chunk stores besides ``sample`` and ``t`` (``sobol.timeseries_channels``).

    ``needed`` (the default): the channels an analysis reads, ``sobol.time_channels`` (the
    time-resolved indices); ``all``: every channel of docs/design.md, section 2. In the order of
    :data:`qvm.measures.columns.CHANNEL_UNITS` either way.
    """
    wanted = sobol["time_channels"] if sobol["timeseries_channels"] == "needed" else CHANNEL_UNITS
    return [name for name in CHANNEL_UNITS if name != "t" and name in wanted]


def series_batch_runs(n_points: int) -> int:
    """Runs simulated and written at once by a Sobol chunk job that stores ``n_points``
    samples of each run's series: a whole number of the kernel's :data:`LANES` within
    :data:`SERIES_BATCH_BYTES` (one batch of lanes when a single one exceeds it)."""
    runs = int(SERIES_BATCH_BYTES // (SERIES_BYTES_PER_POINT * n_points))
    return max(LANES, runs - runs % LANES)


def sobol_chunk_peak_mb(config: dict) -> float:
    """Calibrated peak memory [MB] of one ``sobol_chunk`` job of a study, before any margin.

    :data:`BASE_MB` + :data:`MB_PER_SAMPLE` per run of the chunk + :data:`SERIES_BYTES_PER_POINT`
    per stored point of one batch of :func:`series_batch_runs` runs (at most the chunk).
    """
    chunk = _largest_chunk(config)
    per_run = stored_points(config["simulation"], decimation(config))
    batch = min(chunk, series_batch_runs(per_run)) if per_run else 0
    return BASE_MB + MB_PER_SAMPLE * chunk + SERIES_BYTES_PER_POINT * batch * per_run / 1e6


def sobol_chunk_resources(config: dict, attempt: int = 1) -> dict:
    """``mem_mb`` [MB] and ``runtime`` [min] that one ``sobol_chunk`` job of a study asks for.

    Parameters
    ----------
    config : dict
        The validated study config (defaults filled in).
    attempt : int
        Snakemake's attempt number: both requests are multiplied by it, so a retry asks for
        twice as much.

    Returns
    -------
    dict
        ``mem_mb``: :func:`sobol_chunk_peak_mb` times :data:`MEMORY_MARGIN`, rounded up to
        whole :data:`MEMORY_STEP_MB`. ``runtime``: tyre models x chunk size x time steps x
        :data:`SECONDS_PER_STEP`, times :data:`RUNTIME_MARGIN`, plus :data:`STARTUP_MIN`, at
        least :data:`MIN_RUNTIME_MIN`.
    """
    run_steps = len(config["tire_models"]) * _largest_chunk(config) * _steps(config["simulation"])
    return job_request(sobol_chunk_peak_mb(config), run_steps, attempt)


def job_request(peak_mb: float, run_steps: float, attempt: int = 1) -> dict:
    """``mem_mb`` [MB] and ``runtime`` [min] of a simulating job from its calibrated peak memory
    [MB] and its run-steps: the peak times :data:`MEMORY_MARGIN` in whole :data:`MEMORY_STEP_MB`
    (at least one), the run-steps x :data:`SECONDS_PER_STEP` times :data:`RUNTIME_MARGIN` plus
    :data:`STARTUP_MIN`, at least :data:`MIN_RUNTIME_MIN`; both times ``attempt``."""
    mem_mb = max(MEMORY_STEP_MB, MEMORY_STEP_MB * math.ceil(MEMORY_MARGIN * peak_mb / MEMORY_STEP_MB))
    seconds = run_steps * SECONDS_PER_STEP
    runtime = max(MIN_RUNTIME_MIN, math.ceil(STARTUP_MIN + RUNTIME_MARGIN * seconds / 60))
    return {"mem_mb": mem_mb * attempt, "runtime": runtime * attempt}


class StudyBytes(NamedTuple):
    """Estimated bytes a study stores under ``results/<study>/`` [B], by kind."""

    series: float  # the Sobol time series, sobol/timeseries/
    tables: float  # every other Parquet table
    figures: float  # the PNG figures and the fixed small files

    @property
    def total(self) -> float:
        return self.series + self.tables + self.figures


def _sobol_runs(config: dict) -> int:
    return (
        _n_samples(config["sobol"], design_factors(config))
        * len(config["speeds_kmh"])
        * len(config["tire_models"])
    )


def _table_values(config: dict, points: int) -> int:
    """float64 values of the tables other than the Sobol series: full-rate series of the
    verification, speeds and OAT stages; per-run metrics (chunk parts and gathered); samples;
    time-resolved indices; the ride stage's per-evaluation rows."""
    simulation, sobol = config["simulation"], config["sobol"]
    runs = len(config["speeds_kmh"]) * len(config["tire_models"]) + len(LEVELS) * len(PARAMETER_NAMES) * len(
        oat_speeds(config["oat"])
    )
    verification_points = round(config["verification"]["duration"] / simulation["dt"]) + 1
    full_rate = (2 * verification_points + runs * (_steps(simulation) + 1)) * len(CHANNEL_UNITS)
    metrics = 2 * _sobol_runs(config) * len(METRIC_NAMES) + _n_samples(sobol, design_factors(config)) * len(
        PARAMETER_NAMES
    )
    cases = len(config["speeds_kmh"]) * len(config["tire_models"])
    # twice: the per-tyre parts (parts/sobol/series_indices/) and the stacked tables
    in_time = 2 * points * cases * len(sobol["time_channels"]) * len(PARAMETER_NAMES) * INDEX_COLUMNS
    return full_rate + metrics + in_time + _ride_values(config)


def _ride_values(config: dict) -> int:
    """float64 values of the ride stage's tables (:func:`qvm.study.ride.ride_stored_values`)."""
    if not config["ride"].get("classes"):
        return 0

    return ride_stored_values(config)


def sobol_indices_peak_mb(config: dict) -> float:
    """Calibrated peak memory [MB] of the ``sobol_indices`` job, the analysis of every metric.

    :data:`ANALYSIS_BASE_MB` + :data:`ANALYSIS_BYTES_PER_VALUE` per value of the gathered metrics
    (runs x (metrics + the sample, speed and tyre columns)) + the bootstrap's resample indices of
    one analysis (N x ``sobol.bootstrap`` int64).
    """
    sobol = config["sobol"]
    runs = _n_samples(sobol, design_factors(config)) * len(config["speeds_kmh"]) * len(config["tire_models"])
    values = runs * (len(sobol["metrics"]) + 3)
    resamples = 8 * sobol["n_base"] * sobol["bootstrap"]
    return ANALYSIS_BASE_MB + (ANALYSIS_BYTES_PER_VALUE * values + resamples) / 1e6


def _largest_job_mb(config: dict) -> float:
    """Calibrated peak memory of the study's largest job: a Sobol chunk, the Sobol analysis, or a
    ride Sobol chunk. [MB]"""
    peak = max(sobol_chunk_peak_mb(config), sobol_indices_peak_mb(config))
    if config["ride"].get("classes"):
        peak = max(peak, ride_sobol_chunk_peak_mb(config))
    return peak


def study_bytes(config: dict) -> StudyBytes:
    """Bytes a study stores under ``results/<study>/``, estimated from its config [B].

    The Sobol series dominate: runs (samples x speeds x tyre models) x stored points
    (:func:`stored_points`) x (:data:`SERIES_POINT_BYTES` + the bytes of each stored channel,
    :func:`stored_channels`: :data:`SERIES_VALUE_BYTES` or :data:`SERIES_CHANNEL_BYTES`). The other tables count
    their float64 values at :data:`TABLE_VALUE_BYTES`; the figures :data:`FIGURE_BYTES` each,
    scaled by the dpi squared. Calibrated on the default study (see the constants); the tiny
    test study is within 25 % (tests/test_resources.py).

    Parameters
    ----------
    config : dict
        The validated study config (defaults filled in).
    """
    points = stored_points(config["simulation"], decimation(config))
    per_point = SERIES_POINT_BYTES + sum(
        SERIES_CHANNEL_BYTES.get(name, SERIES_VALUE_BYTES) for name in stored_channels(config["sobol"])
    )
    series = _sobol_runs(config) * points * per_point
    n_figures = FIGURES_PER_STUDY + OAT_FIGURES * (len(oat_speeds(config["oat"])) - 1)
    n_figures += (FIGURES_PER_TIRE + (points > 0)) * len(config["tire_models"])
    n_figures += RIDE_FIGURES if config["ride"].get("classes") else 0
    figures = n_figures * FIGURE_BYTES * (config["figures"]["dpi"] / FIGURE_DPI) ** 2 + FIXED_BYTES
    return StudyBytes(series, _table_values(config, points) * TABLE_VALUE_BYTES, figures)


def _bytes_in(folder: Path) -> int:
    """Bytes of the files already under ``folder`` (0 when it does not exist)."""
    return sum(f.stat().st_size for f in folder.rglob("*") if f.is_file()) if folder.is_dir() else 0


def _free_bytes(folder: Path) -> int:
    """Free bytes of the file system that holds ``folder``, or its nearest existing parent."""
    folder = folder.absolute()
    while not folder.exists():
        folder = folder.parent
    return shutil.disk_usage(folder).free


def _gb(size: float) -> str:
    gb = size / 1e9
    return f"{gb:,.1f} GB" if gb >= 1 else f"{size / 1e6:.0f} MB"


def disk_check(config: dict, folder) -> tuple[str, str | None]:
    """The study's estimated size, and a refusal when it would not fit in ``folder``'s disk.

    Parameters
    ----------
    config : dict
        The validated study config (defaults filled in).
    folder : path-like
        The study's results folder, ``results/<study>``: the bytes already in it count as
        written (a rerun of a complete study needs no space).

    Returns
    -------
    line : str
        "study <name>: about X GB stored (Y GB of Sobol series), largest job ~Z MB".
    refusal : str or None
        Why the study does not fit, naming :data:`SIZE_KEYS`; None when
        :data:`FREE_SPACE_MARGIN` times the bytes still to write fit in the free space.
    """
    size = study_bytes(config)
    line = (
        f"study {config['study']}: about {_gb(size.total)} stored "
        f"({_gb(size.series)} of Sobol series), largest job ~{_largest_job_mb(config):.0f} MB"
    )
    folder = Path(folder)
    needed = FREE_SPACE_MARGIN * max(size.total - _bytes_in(folder), 0)
    free = _free_bytes(folder)
    if needed <= free:
        return line, None
    return line, (
        f"results/{config['study']} needs about {_gb(needed)} more (the estimate of "
        f"qvm.study.resources.study_bytes times {FREE_SPACE_MARGIN}) but its disk has {_gb(free)} free. "
        f"The size is set by {', '.join(SIZE_KEYS)}: store the Sobol series at a lower rate or not at "
        "all (--config 'sobol={timeseries_rate_hz: 0}'), or lower sobol.n_base, or free space."
    )


def ride_sobol_chunk_resources(config: dict, attempt: int = 1) -> dict:
    """``mem_mb`` [MB] and ``runtime`` [min] one time-domain ride Sobol job asks for.

    The rules of :func:`job_request`, as for the bump study's chunk jobs.
    """
    ride = config["ride"]
    steps = round(sobol_time_domain(ride)["duration"] / config["simulation"]["dt"])
    return job_request(ride_sobol_chunk_peak_mb(config), _chunk_runs(ride) * steps, attempt)


# --- memory of one qvm simulate run: calibrated on the exact method, 1e5 to 1e7 steps, peak RSS
# of the process (100 s, 1000 s, 10000 s at 1 ms: 0.35, 0.69 GB without --out; 0.56, 2.52 GB with)
SIMULATE_BASE_BYTES = 0.5e9  # [B] interpreter, numba, pandas, pyarrow, the compiled kernels
SIMULATE_BYTES_PER_STEP = 48  # [B] time grid, road samples and their temporaries (38 measured)
SIMULATE_OUT_BYTES_PER_STEP = 256  # [B] with --out: the states, the table and its Parquet (217 measured)
MEMORY_MARGIN_AVAILABLE = 0.8  # share of the available memory a run may take


def available_memory_bytes() -> float:
    """Memory available to a new process (``MemAvailable`` of /proc/meminfo, else free pages). [B]"""
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return math.inf


def simulate_memory_check(n_steps: int, keep_states: bool, flags: str) -> str | None:
    """Why one run of ``n_steps`` would not fit in memory, or None (the command line's preflight).

    Parameters
    ----------
    n_steps : int
        Steps of dt in the run.
    keep_states : bool
        Whether the time series are kept (``--out``).
    flags : str
        The flags that set ``n_steps``, for the message (``--duration 1e9 --dt 0.001``).
    """
    per_step = SIMULATE_OUT_BYTES_PER_STEP if keep_states else SIMULATE_BYTES_PER_STEP
    needed = SIMULATE_BASE_BYTES + n_steps * per_step
    available = MEMORY_MARGIN_AVAILABLE * available_memory_bytes()
    if needed <= available:
        return None
    most = max(int((available - SIMULATE_BASE_BYTES) / per_step), 0)
    out = " with --out" if keep_states else ""
    return (
        f"{flags}: a run of {n_steps:.4g} steps needs about {_gb(needed)} of memory ({per_step} B a step{out}, "
        f"qvm.study.resources), more than the {_gb(available)} this machine has available "
        f"({MEMORY_MARGIN_AVAILABLE:.0%} of its free memory); expected at most {most:.3g} steps: a shorter "
        "--duration or a larger --dt" + ("" if not keep_states else ", or no --out")
    )
