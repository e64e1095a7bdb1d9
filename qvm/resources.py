"""What one Sobol chunk job holds and asks for: its batches, its memory and its run time.

One model serves the job and the scheduler. :func:`series_batch_runs` sizes the batch of runs
that a chunk job simulates and writes at once, so that its time series stay within
:data:`SERIES_BATCH_BYTES`; :func:`sobol_chunk_resources` turns the same batch into the
``mem_mb`` and ``runtime`` that ``workflow/rules/common.smk`` requests for the job (README,
"Scaling out"). Both count the time series with the one constant
:data:`SERIES_BYTES_PER_POINT`.

The constants are calibrated on the true peak RSS and wall time of real ``sobol_chunk`` jobs
(``benchmarks/slurm/calibrate_chunk_memory.py``; rerun it after changing the solver or the
store). The Snakefile imports this module, so it must not import numba.
"""

from __future__ import annotations

import math

from .config import decimation
from .parameters import PARAMETER_NAMES
from .sensitivity import n_sobol_samples
from .solve.layout import LANES  # the kernel's lane count, without numba

__all__ = [
    "SERIES_BATCH_BYTES",
    "SERIES_BYTES_PER_POINT",
    "chunk_count",
    "stored_points",
    "series_batch_runs",
    "sobol_chunk_peak_mb",
    "sobol_chunk_resources",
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
MEMORY_MARGIN = 1.5  # requested / calibrated peak memory
MEMORY_STEP_MB = 256  # [MB] requests are whole steps of this
RUNTIME_MARGIN = 10  # requested / estimated kernel time
STARTUP_MIN = 2  # [min] start-up and, on a fresh checkout, the numba JIT compilation (~1 min)
MIN_RUNTIME_MIN = 10  # [min] the least run time requested


def _n_samples(sobol: dict) -> int:
    return n_sobol_samples(sobol["n_base"], len(PARAMETER_NAMES), sobol["second_order"])


def chunk_count(sobol: dict) -> int:
    """Number of (speed, chunk) jobs per speed of the Sobol stage."""
    return -(-_n_samples(sobol) // sobol["chunk_size"])


def _largest_chunk(sobol: dict) -> int:
    """Runs of the largest chunk: the chunk size, or every sample when there are fewer."""
    return min(sobol["chunk_size"], _n_samples(sobol))


def _steps(simulation: dict) -> int:
    return round(simulation["duration"] / simulation["dt"])


def stored_points(simulation: dict, decimate: int) -> int:
    """Samples of each run's series that a Sobol chunk stores (0 when ``decimate`` is 0)."""
    return _steps(simulation) // decimate + 1 if decimate else 0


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
    chunk = _largest_chunk(config["sobol"])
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
    chunk = _largest_chunk(config["sobol"])
    seconds = len(config["tire_models"]) * chunk * _steps(config["simulation"]) * SECONDS_PER_STEP
    mem_mb = MEMORY_STEP_MB * math.ceil(MEMORY_MARGIN * sobol_chunk_peak_mb(config) / MEMORY_STEP_MB)
    runtime = max(MIN_RUNTIME_MIN, math.ceil(STARTUP_MIN + RUNTIME_MARGIN * seconds / 60))
    return {"mem_mb": mem_mb * attempt, "runtime": runtime * attempt}
