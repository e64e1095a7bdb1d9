"""The Sobol stage's analyses beyond scalar Sobol indices, one function each for the workflow.

:func:`analyze_sobol_series`: time-resolved and aggregated Sobol indices of the stored series
(:mod:`qvm.sensitivity.series`), read a block of time points of every channel in one pass, with how
wide their intervals are where the variance is (:data:`CORE_VARIANCE_SHARE`).
:func:`analyze_moment_free`: Borgonovo's delta and PAWN of every metric
(:mod:`qvm.sensitivity.moment_free`) on the Sobol design.
:func:`write_output_distributions`: each metric's distribution over the design's A and B runs
(:func:`qvm.vehicle.distributions.output_distribution`).

The A and B rows of a Saltelli design are 2N draws from the parameters' distribution: SALib's
sampler takes A and B as the first and last D coordinates of N scrambled Sobol' points in 2D
dimensions (``scipy.stats.qmc.Sobol``), whose scrambling ends with a random digital shift
(Matousek 1998), which alone makes each point uniform on the unit cube: its coordinates are
independent uniforms, so each A and each B row is distributed as the inputs, mapped through their
inverse CDFs (:func:`qvm.sensitivity.sobol.sobol_design`). The points are not independent of each
other: they are stratified, which made a probability over them more accurate than over 2N
independent draws in every case checked (``tests/test_distributions.py``: over 40 scramblings the
spread is a fifth of the binomial one), so the binomial intervals are conservative. The AB and BA
rows recombine coordinates of the same points and add no independent information.

References
----------
.. [1] Matousek, J. (1998). On the L2-discrepancy for anchored boxes. Journal of Complexity 14,
   527-556.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as ds

from qvm.measures.columns import ALL_METRIC_UNITS, CHANNEL_UNITS, tire_order
from qvm.sensitivity.moment_free import MOMENT_FREE_UNITS, moment_free_indices
from qvm.sensitivity.series import SeriesIndices
from qvm.sensitivity.sobol import ab_rows, design_runs, factor_names, problem_from_spec, sobol_problem
from qvm.store import read_table, write_table
from qvm.study.layout import speed_label
from qvm.vehicle.distributions import output_distribution, quantile_columns
from qvm.vehicle.parameters import PARAMETER_NAMES, load_vehicle

__all__ = [
    "CORE_VARIANCE_SHARE",
    "SERIES_BLOCK_BYTES",
    "analyze_sobol_series",
    "analyze_moment_free",
    "read_series_block",
    "write_output_distributions",
]

# Memory of the output block the series analysis holds (every channel, runs x time points, in the
# stored float32): 128 MB holds the three channels of the default study's whole 12 s series at
# 50 Hz of its 12288 runs (89 MB), so it reads each case once; at N = 65,536 (786,432 runs) it
# holds 13 time points, a pass over the case's parts each.
SERIES_BLOCK_BYTES = 128e6
# one record batch at a time, without reading a part's columns ahead: on local disk as fast, and
# the scan then holds a tenth of the memory (8 MB instead of 82 MB for a default study's part)
_SCAN = {"batch_readahead": 0, "fragment_scan_options": ds.ParquetFragmentScanOptions(pre_buffer=False)}
INDEX_COLUMNS = ["S1", "S1_conf", "ST", "ST_conf"]
LABEL = {"channel": ""}  # the channel's name: a label, no unit
# The times that carry most of a channel's variance: the fewest whose V(t) sum to this share of
# the summed V(t), largest first. Their ST(t) intervals decide whether N was enough for the time
# indices; times at which the channel barely varies have wide, meaningless intervals (a ratio of
# two small variances) and weigh nothing in the aggregate.
CORE_VARIANCE_SHARE = 0.9
PER_METRIC_UNIT = "unit of metric (schema metadata metric_units)"


def core_times(variance: np.ndarray, share: float = CORE_VARIANCE_SHARE) -> np.ndarray:
    """Mask of the fewest time points whose variances sum to ``share`` of the total, largest first."""
    variance = np.nan_to_num(np.asarray(variance, dtype=float))
    order = np.argsort(variance)[::-1]
    total = variance.sum()
    mask = np.zeros(variance.size, dtype=bool)
    if total <= 0:
        return mask
    cumulative = np.cumsum(variance[order])
    mask[order[: int(np.searchsorted(cumulative, share * total)) + 1]] = True
    return mask


def _time_grid(dataset: ds.Dataset) -> np.ndarray:
    """The stored time grid: the ``t`` of the first run of the first row group. [s]"""
    first = next(dataset.to_batches(columns=["sample", "t"]))
    sample, t = first.column("sample").to_numpy(), first.column("t").to_numpy()
    return t[sample == sample[0]]


def read_series_block(
    dataset: ds.Dataset, channels, n_samples: int, grid: np.ndarray, lo: int, hi: int
) -> dict:
    """The ``channels`` of every run at the time points ``grid[lo:hi]``, runs as rows.

    One pass over the dataset for every channel, a record batch at a time: memory is the block
    plus one batch. The parts hold each run's time points together, in time order, as the Sobol
    chunks write them (:func:`qvm.stages.paper.run_sobol_chunk`), so a batch's whole runs are a reshape
    of its columns; that layout is checked, and that every run is on ``grid`` and each of the
    ``n_samples`` runs is stored once, with an error naming the part otherwise.

    Returns
    -------
    dict of ndarray, shape (n_samples, hi - lo)
        One a channel, in its stored dtype (float32 for the chunks' series). [the channel's unit]
    """
    names = dataset.schema.names
    missing = [c for c in channels if c not in names]
    if missing:
        raise ValueError(f"the stored series have no channel {missing}; they hold {names}")
    size = grid.size
    block = {
        c: np.empty((n_samples, hi - lo), dtype=dataset.schema.field(c).type.to_pandas_dtype())
        for c in channels
    }
    seen = np.zeros(n_samples, dtype=bool)
    runs = 0

    def place(columns: dict, path: str) -> None:
        # the whole runs of ``columns`` (a multiple of the grid's size of rows) into the block
        nonlocal runs
        m = columns["t"].size // size
        if m == 0:
            return
        sample = columns["sample"].reshape(m, size)
        ids = sample[:, 0]
        if not (sample == ids[:, None]).all():
            raise ValueError(
                f"{path}: a run's rows are not stored together; expected each run's {size} time "
                "points one after the other, in time order, as the Sobol chunks write them"
            )
        if not (columns["t"].reshape(m, size) == grid).all():
            raise ValueError(f"{path}: stored times off the grid of the first run ({size} points)")
        if ids.min() < 0 or ids.max() >= n_samples:
            raise ValueError(
                f"{path}: sample ids {ids.min()}..{ids.max()} outside the design's {n_samples} runs"
            )
        seen[ids] = True
        runs += m
        # consecutive runs, as a chunk writes them: a slice, many times faster than a gather
        rows = slice(ids[0], ids[0] + m) if (np.diff(ids) == 1).all() else ids
        for c in channels:
            block[c][rows] = columns[c].reshape(m, size)[:, lo:hi]

    for fragment in dataset.get_fragments():
        rest = None  # the first rows of a run that goes on in the next batch
        for batch in fragment.to_batches(columns=["sample", "t", *channels], **_SCAN):
            columns = {name: batch.column(name).to_numpy() for name in batch.schema.names}
            if rest is not None:
                head = size - rest["t"].size  # the rows that complete the run
                if columns["t"].size < head:
                    rest = {k: np.concatenate([rest[k], v]) for k, v in columns.items()}
                    continue
                place({k: np.concatenate([rest[k], v[:head]]) for k, v in columns.items()}, fragment.path)
                columns, rest = {k: v[head:] for k, v in columns.items()}, None
            whole = columns["t"].size // size * size
            place({k: v[:whole] for k, v in columns.items()}, fragment.path)
            if whole < columns["t"].size:
                rest = {k: v[whole:].copy() for k, v in columns.items()}
        if rest is not None:
            raise ValueError(
                f"{fragment.path}: its last run (sample {rest['sample'][0]}) has {rest['t'].size} "
                f"stored time points; expected {size}, the grid of the first run"
            )
    if runs != n_samples or not seen.all():
        raise ValueError(
            f"{runs} stored runs ({np.count_nonzero(seen)} distinct) on the grid of {size} points; "
            f"expected {n_samples}, each once"
        )
    return block


def _series_case(dataset, channels, problem, sobol, n_samples, ids) -> tuple[list, list, list]:
    """Per-time rows, aggregated rows and variances of one tyre model at one speed."""
    grid = _time_grid(dataset)
    schema = dataset.schema
    row_bytes = sum(schema.field(c).type.byte_width for c in channels if c in schema.names) or 8
    block = max(1, int(SERIES_BLOCK_BYTES // (row_bytes * n_samples)))  # time points per pass
    names = factor_names(problem)  # with groups, the groups
    indices = {channel: SeriesIndices.from_config(problem, n_samples, sobol) for channel in channels}
    parts = {channel: [] for channel in channels}
    for lo in range(0, grid.size, block):
        Y = read_series_block(dataset, channels, n_samples, grid, lo, min(lo + block, grid.size))
        for channel in channels:
            parts[channel].append(indices[channel].add(Y.pop(channel)))
    per_time, aggregated, variance = [], [], {"t": grid}
    for channel in channels:
        out = {key: np.concatenate([p[key] for p in parts[channel]]) for key in parts[channel][0]}
        core = core_times(out["variance"])
        # the core's times vary (V(t) > 0), so their ST(t) intervals are finite; none: a constant channel
        widest = out["ST_conf"][core].max(axis=0) if core.any() else None
        frame = pd.DataFrame(
            {
                "t": np.repeat(grid, len(names)),
                "parameter": np.tile(names, grid.size),
                **{key: out[key].reshape(-1) for key in INDEX_COLUMNS},
            }
        )
        per_time.append(frame.assign(**ids, channel=channel))
        aggregated.append(
            indices[channel]
            .aggregated()
            .assign(
                **ids,
                channel=channel,
                ST_t_conf_max=np.full(len(names), np.nan) if widest is None else widest,
                core_fraction=core.mean(),
            )
        )
        variance[f"{channel}_var"] = out["variance"]
    return per_time, aggregated, [pd.DataFrame(variance).assign(**ids)]


def analyze_sobol_series(
    vehicle_path, series_paths, sobol: dict, speeds_kmh, tires, time_path, aggregated_path, variance_path
):
    """Time-resolved and aggregated S1, ST of ``sobol["time_channels"]`` for each speed and tyre.

    Reads the chunks' parts (``series_paths``, each ``.../speed_kmh=<v>/tire=<model>/part-*.parquet``)
    of each case :data:`SERIES_BLOCK_BYTES` of time points of every channel at a time
    (:func:`read_series_block`; the default study's whole case in one pass). Writes ``time_path`` (``speed_kmh, tire,
    channel, t, parameter, S1, S1_conf, ST, ST_conf``), ``aggregated_path`` (the same without
    ``t``: Gamboa et al. 2014, :mod:`qvm.sensitivity.series`; and ``ST_t_conf_max``, the widest
    ST(t) half-width over the times that carry :data:`CORE_VARIANCE_SHARE` of the variance, and
    ``core_fraction``, the share of the stored times those are) and ``variance_path``
    (``speed_kmh, tire, t`` and ``<channel>_var``, V(t) in the channel's unit squared, the weight
    of the aggregate). With the vehicle file's groups, ``parameter`` is a group.
    """

    problem = sobol_problem(load_vehicle(vehicle_path))
    n_samples = design_runs(problem, sobol["n_base"], sobol["second_order"])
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
        pd.concat(aggregated, ignore_index=True)[
            [*keys, "parameter", *INDEX_COLUMNS, "ST_t_conf_max", "core_fraction"]
        ],
        aggregated_path,
        units={**LABEL, "ST_t_conf_max": "1", "core_fraction": "1"},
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
    :data:`qvm.sensitivity.moment_free.MOMENT_FREE_UNITS` [1] and ``note``.
    """
    spec = load_vehicle(vehicle_path)
    problem = problem_from_spec(spec)  # delta and PAWN are per parameter, groups or not
    samples = read_table(samples_path).sort_values("sample")
    step = design_runs(sobol_problem(spec), 1, sobol["second_order"])  # runs per base sample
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


DISTRIBUTION_COLUMNS = ["n", "mean", "std", *quantile_columns()]
EXCEEDANCE_COLUMNS = ["threshold", "P", "P_lower", "P_upper"]


def output_distribution_rows(sobol_metrics: pd.DataFrame, sobol: dict) -> pd.DataFrame:
    """Each metric's distribution over the A and B runs of each speed and tyre model.

    Parameters
    ----------
    sobol_metrics : DataFrame
        ``sobol/metrics.parquet``: ``sample``, ``speed_kmh``, ``tire`` and the metrics.
    sobol : dict
        The study's ``sobol`` key: ``n_base``, ``metrics``, ``confidence`` and ``exceedance``
        (whose thresholds get P(metric > threshold) with Wilson's interval).

    Returns
    -------
    DataFrame
        ``speed_kmh, tire, metric``, :data:`DISTRIBUTION_COLUMNS`, :data:`EXCEEDANCE_COLUMNS`; one
        row per case, metric and threshold (one row with NaN threshold and P for a metric without
        one), linear tyre first, speeds ascending.
    """

    thresholds = {}
    for entry in sobol.get("exceedance") or []:
        thresholds.setdefault(entry["metric"], []).append(float(entry["threshold"]))
    rows = []
    for tire in tire_order(sobol_metrics["tire"]):
        for speed, case in sobol_metrics[sobol_metrics["tire"] == tire].groupby("speed_kmh"):
            case = case.sort_values("sample")
            iid = ab_rows(len(case), sobol["n_base"])
            for metric in sobol["metrics"]:
                out = output_distribution(
                    case[metric].to_numpy()[iid], thresholds.get(metric, []), sobol["confidence"]
                )
                base = {"speed_kmh": float(speed), "tire": tire, "metric": metric}
                base |= {key: out[key] for key in DISTRIBUTION_COLUMNS}
                nan = dict.fromkeys(EXCEEDANCE_COLUMNS, np.nan)
                rows += [base | e for e in out["exceedance"]] or [base | nan]
    return pd.DataFrame(
        rows, columns=["speed_kmh", "tire", "metric", *DISTRIBUTION_COLUMNS, *EXCEEDANCE_COLUMNS]
    )


def write_output_distributions(metrics_path, sobol: dict, out_path):
    """:func:`output_distribution_rows` of ``metrics_path`` written to ``out_path``; the columns
    in each row's metric unit named by the schema metadata ``metric_units``."""
    frame = output_distribution_rows(read_table(metrics_path), sobol)
    per_metric = dict.fromkeys(["mean", "std", *quantile_columns(), "threshold"], PER_METRIC_UNIT)
    units = {"n": "1", "P": "1", "P_lower": "1", "P_upper": "1", **per_metric}
    metadata = {"metric_units": json.dumps({m: ALL_METRIC_UNITS[m] for m in sobol["metrics"]})}
    write_table(frame, out_path, units=units, metadata=metadata)
