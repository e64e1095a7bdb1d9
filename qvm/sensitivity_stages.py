"""The Sobol stage's analyses beyond scalar Sobol indices, one function each for the workflow.

:func:`analyze_sobol_series`: time-resolved and aggregated Sobol indices of the stored series
(:mod:`qvm.sensitivity_time`), read one channel and a block of time points at a time.
:func:`analyze_moment_free`: Borgonovo's delta and PAWN of every metric
(:mod:`qvm.sensitivity_moment`) on the Sobol design.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as ds

from .columns import CHANNEL_UNITS
from .parameters import PARAMETER_NAMES, load_vehicle
from .sensitivity import n_sobol_samples, problem_from_spec
from .sensitivity_moment import MOMENT_FREE_UNITS, moment_free_indices
from .sensitivity_time import SeriesIndices
from .store import read_table, write_table

__all__ = ["SERIES_BLOCK_BYTES", "analyze_sobol_series", "analyze_moment_free", "read_series_block"]

# Memory of the output block the series analysis holds (float64, runs x time points): 64 MB is
# the whole 12 s series at 50 Hz of the default study's 12288 runs, so it reads each channel once.
SERIES_BLOCK_BYTES = 64e6
INDEX_COLUMNS = ["S1", "S1_conf", "ST", "ST_conf"]
LABEL = {"channel": ""}  # the channel's name: a label, no unit


def _time_grid(dataset: ds.Dataset) -> np.ndarray:
    """The stored time grid: the ``t`` of the first run of the first row group. [s]"""
    first = next(dataset.to_batches(columns=["sample", "t"]))
    sample, t = first.column("sample").to_numpy(), first.column("t").to_numpy()
    return t[sample == sample[0]]


def read_series_block(dataset: ds.Dataset, channel: str, n_samples: int, grid: np.ndarray, lo: int, hi: int):
    """One channel of every run at the time points ``grid[lo:hi]``, float64, runs as rows.

    Streams the dataset a record batch at a time: memory is the block plus one batch.

    Returns
    -------
    ndarray, shape (n_samples, hi - lo)
        [the channel's unit]
    """
    Y = np.empty((n_samples, hi - lo))
    filled = 0
    for batch in dataset.to_batches(
        columns=["sample", "t", channel], batch_readahead=0, fragment_readahead=0
    ):
        t = batch.column("t").to_numpy()
        k = np.searchsorted(grid, t)
        if not np.array_equal(grid[np.minimum(k, grid.size - 1)], t):
            raise ValueError(f"{channel}: stored times off the grid of the first run ({grid.size} points)")
        keep = (k >= lo) & (k < hi)
        sample = batch.column("sample").to_numpy()[keep]
        Y[sample, k[keep] - lo] = batch.column(channel).to_numpy()[keep]
        filled += int(keep.sum())
    if filled != Y.size:
        raise ValueError(
            f"{channel}: {filled} stored values at {hi - lo} time points; expected {Y.size} "
            f"({n_samples} runs, each on the grid of {grid.size} points)"
        )
    return Y


def _series_case(dataset, channels, problem, sobol, n_samples, ids) -> tuple[list, list, list]:
    """Per-time rows, aggregated rows and variances of one tyre model at one speed."""
    grid = _time_grid(dataset)
    block = max(1, int(SERIES_BLOCK_BYTES // (8 * n_samples)))
    names = problem["names"]
    per_time, aggregated, variance = [], [], {"t": grid}
    for channel in channels:
        indices = SeriesIndices(
            problem,
            n_samples,
            second_order=sobol["second_order"],
            num_resamples=sobol["bootstrap"],
            conf_level=sobol["confidence"],
            seed=sobol["bootstrap_seed"],
        )
        parts = []
        for lo in range(0, grid.size, block):
            hi = min(lo + block, grid.size)
            parts.append(indices.add(read_series_block(dataset, channel, n_samples, grid, lo, hi)))
        out = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
        frame = pd.DataFrame(
            {
                "t": np.repeat(grid, len(names)),
                "parameter": np.tile(names, grid.size),
                **{key: out[key].reshape(-1) for key in INDEX_COLUMNS},
            }
        )
        per_time.append(frame.assign(**ids, channel=channel))
        aggregated.append(indices.aggregated().assign(**ids, channel=channel))
        variance[f"{channel}_var"] = out["variance"]
    return per_time, aggregated, [pd.DataFrame(variance).assign(**ids)]


def analyze_sobol_series(
    vehicle_path, series_paths, sobol: dict, speeds_kmh, tires, time_path, aggregated_path, variance_path
):
    """Time-resolved and aggregated S1, ST of ``sobol["time_channels"]`` for each speed and tyre.

    Reads the chunks' parts (``series_paths``, each ``.../speed_kmh=<v>/tire=<model>/part-*.parquet``)
    of each case one channel and
    :data:`SERIES_BLOCK_BYTES` of time points at a time. Writes ``time_path`` (``speed_kmh, tire,
    channel, t, parameter, S1, S1_conf, ST, ST_conf``), ``aggregated_path`` (the same without
    ``t``: Gamboa et al. 2014, :mod:`qvm.sensitivity_time`) and ``variance_path`` (``speed_kmh,
    tire, t`` and ``<channel>_var``, V(t) in the channel's unit squared, the weight of the
    aggregate).
    """
    from .study import speed_label

    problem = problem_from_spec(load_vehicle(vehicle_path))
    n_samples = n_sobol_samples(sobol["n_base"], problem["num_vars"], sobol["second_order"])
    channels = sobol["time_channels"]
    per_time, aggregated, variance = [], [], []
    for tire, speed in itertools.product(tires, np.atleast_1d(speeds_kmh).astype(float)):
        case = (f"speed_kmh={speed_label(speed)}", f"tire={tire}")
        parts = sorted(
            str(p) for p in map(Path, series_paths) if (p.parent.parent.name, p.parent.name) == case
        )
        if not parts:
            raise ValueError(
                f"no stored series of the {tire} tyre at {speed:g} km/h among {len(series_paths)} parts"
            )
        dataset = ds.dataset(parts, format="parquet")
        ids = {"speed_kmh": speed, "tire": tire}
        rows = _series_case(dataset, channels, problem, sobol, n_samples, ids)
        for out, part in zip((per_time, aggregated, variance), rows, strict=True):
            out += part
    keys = ["speed_kmh", "tire", "channel"]
    write_table(
        pd.concat(per_time, ignore_index=True)[[*keys, "t", "parameter", *INDEX_COLUMNS]],
        time_path,
        units=LABEL,
    )
    write_table(
        pd.concat(aggregated, ignore_index=True)[[*keys, "parameter", *INDEX_COLUMNS]],
        aggregated_path,
        units=LABEL,
    )
    units = {f"{c}_var": _squared(CHANNEL_UNITS[c]) for c in channels}
    variance = pd.concat(variance, ignore_index=True)
    write_table(variance[["speed_kmh", "tire", "t", *units]], variance_path, units=units)


def _squared(unit: str) -> str:
    """The unit of a variance: 'm/s²' -> '(m/s²)²', 'N' -> 'N²'."""
    return f"{unit}²" if unit.isalpha() else f"({unit})²"


def analyze_moment_free(vehicle_path, samples_path, metrics_path, sobol: dict, speeds_kmh, tires, out_path):
    """Borgonovo's delta and PAWN of every metric of ``sobol["metrics"]``, per speed and tyre model.

    On the runs of the Sobol design's A and B matrices (``samples_path``: its inputs;
    ``metrics_path``: the metrics of every run): 2N independent points of the design, where the
    AB (and BA) rows only recombine their coordinates. All N (2D + 2) runs would cost D + 1 times
    as much (delta's kernel density estimates grow with the runs; 704 s for the default study's
    12288 runs per case, 10 resamples, on the shared two-core machine). Writes ``speed_kmh, tire, metric, parameter`` and the columns of
    :data:`qvm.sensitivity_moment.MOMENT_FREE_UNITS` [1] and ``note``.
    """
    problem = problem_from_spec(load_vehicle(vehicle_path))
    samples = read_table(samples_path).sort_values("sample")
    step = n_sobol_samples(1, problem["num_vars"], sobol["second_order"])  # runs per base sample
    if len(samples) != sobol["n_base"] * step:
        raise ValueError(
            f"{samples_path}: {len(samples)} runs; expected N (2D + 2) or N (D + 2) = {sobol['n_base'] * step}"
        )
    a_and_b = (samples["sample"] % step == 0) | (samples["sample"] % step == step - 1)
    samples = samples[a_and_b]
    X = samples[list(PARAMETER_NAMES)].to_numpy()
    metrics = read_table(metrics_path)
    frames = []
    for tire, speed in itertools.product(tires, np.atleast_1d(speeds_kmh).astype(float)):
        case = metrics[(metrics["tire"] == tire) & (metrics["speed_kmh"] == speed)].sort_values("sample")
        case = case[case["sample"].isin(samples["sample"])]
        if not np.array_equal(case["sample"].to_numpy(), samples["sample"].to_numpy()):
            raise ValueError(f"{metrics_path}: {tire} tyre at {speed:g} km/h lacks runs of {samples_path}")
        for metric in sobol["metrics"]:
            frame = moment_free_indices(
                problem,
                X,
                case[metric].to_numpy(),
                num_resamples=sobol["delta_resamples"],
                conf_level=sobol["confidence"],
                seed=sobol["bootstrap_seed"],
                slices=sobol["pawn_slices"],
            )
            frames.append(frame.assign(speed_kmh=speed, tire=tire, metric=metric))
    columns = ["speed_kmh", "tire", "metric", "parameter", *MOMENT_FREE_UNITS, "note"]
    write_table(
        pd.concat(frames, ignore_index=True)[columns], out_path, units={**MOMENT_FREE_UNITS, "note": ""}
    )
