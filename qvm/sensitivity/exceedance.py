"""Sobol indices of an exceedance: which parameters decide whether a metric passes a threshold.

The output is the indicator 1[metric > threshold] of each run of the Sobol design, analysed by
:func:`qvm.sensitivity.sobol.sobol_indices` as any metric: its variance is P (1 - P), with P the
exceedance probability, and S_i the share of it that parameter i explains (for 1[x_1 > c] with
x_1 uniform, S1_1 = ST_1 = 1 and every other index 0; ``tests/test_morris.py`` checks it). An
indicator that no run (or every run) sets has no variance: its indices are NaN, with a note, and
it is not ranked.

P is estimated on the runs of the design's A and B matrices only: those 2N points are drawn from
the parameters' distribution independently of each other (scrambled Sobol' points), while the AB
and BA rows recombine their coordinates. Its standard error is the binomial sqrt(P (1 - P) / 2N)
(of independent draws; the scrambled Sobol' points are usually more accurate than that).
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import pandas as pd

from qvm.measures.columns import ALL_METRIC_UNITS, tire_order
from qvm.sensitivity.sobol import design_case, design_runs, sobol_indices, sobol_problem
from qvm.store import read_table, write_table
from qvm.vehicle.parameters import load_vehicle

__all__ = [
    "PER_METRIC_UNIT",
    "exceedance_indices",
    "exceedance_probability",
    "analyze_exceedance",
    "exceedance_rows",
]

PER_METRIC_UNIT = "unit of metric (schema metadata metric_units)"  # the unit of a threshold row
INDEX_COLUMNS = ["S1", "S1_conf", "ST", "ST_conf"]


def exceedance_indices(problem, Y, threshold, **sobol_options) -> tuple[pd.DataFrame, str]:
    """S1 and ST (with intervals) of 1[Y > threshold] on a Saltelli design.

    Parameters
    ----------
    problem : dict
    Y : ndarray, shape (n_samples,)
        The metric in the order of :func:`qvm.sensitivity.sobol.sobol_design`. [metric unit]
    threshold : float
        [metric unit]
    **sobol_options
        Passed to :func:`qvm.sensitivity.sobol.sobol_indices` (``second_order``, ``num_resamples``,
        ``conf_level``, ``seed``); S2 is not estimated.

    Returns
    -------
    indices : DataFrame
        ``parameter``, ``S1``, ``S1_conf``, ``ST``, ``ST_conf``; NaN when the indicator is constant.
    note : str
        Why the indices are NaN (no run, or every run, exceeds), else empty.
    """
    Y = np.asarray(Y, dtype=float)
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"metric holds {np.count_nonzero(~np.isfinite(Y))} non-finite values")
    indicator = (Y > threshold).astype(float)
    indices, _ = sobol_indices(problem, indicator, with_s2=False, **sobol_options)
    exceed = int(indicator.sum())
    note = ""
    if exceed in (0, indicator.size):
        note = f"{'no' if exceed == 0 else 'every'} run of {indicator.size} exceeds: indicator constant, no index"
    return indices, note


def exceedance_probability(Y, threshold, a_and_b) -> tuple[float, float, int]:
    """P(Y > threshold) over the runs ``a_and_b`` (mask) and its binomial standard error.

    Returns
    -------
    P : float
    standard_error : float
        sqrt(P (1 - P) / n).
    n : int
        Runs the estimate rests on.
    """
    exceed = np.asarray(Y, dtype=float)[np.asarray(a_and_b, dtype=bool)] > threshold
    n = exceed.size
    if n == 0:
        raise ValueError("no runs to estimate an exceedance probability from")
    p = float(exceed.mean())
    return p, float(np.sqrt(p * (1 - p) / n)), n


def analyze_exceedance(
    vehicle_path, metrics_path, sobol: dict, speeds_kmh, tires, indices_path, probability_path
):
    """Exceedance indices and probabilities of each ``sobol["exceedance"]`` entry, per speed and tyre.

    Reads the Sobol stage's ``metrics_path`` (every run, every metric). Writes ``indices_path``
    (``speed_kmh, tire, metric, threshold, parameter, S1, S1_conf, ST, ST_conf``) and
    ``probability_path`` (``speed_kmh, tire, metric, threshold, runs, P, P_se, note``; P [1] from
    the A and B runs, see the module docstring). ``threshold`` is in its metric's unit, which
    the schema metadata ``metric_units`` gives.
    """

    problem = sobol_problem(load_vehicle(vehicle_path))
    n_expected = design_runs(problem, sobol["n_base"], sobol["second_order"])
    step = n_expected // sobol["n_base"]  # runs per base sample: A first, B last
    a_and_b = np.isin(np.arange(n_expected) % step, (0, step - 1))
    frames = read_table(metrics_path)
    options = dict(
        second_order=sobol["second_order"],
        num_resamples=sobol["bootstrap"],
        conf_level=sobol["confidence"],
        seed=sobol["bootstrap_seed"],
    )
    indices, probabilities = [], []
    for tire, speed in itertools.product(tires, np.atleast_1d(speeds_kmh).astype(float)):
        case = design_case(frames, tire, speed, n_expected, metrics_path)
        for entry in sobol["exceedance"]:
            metric, threshold = entry["metric"], float(entry["threshold"])
            y = case[metric].to_numpy()
            ids = {"speed_kmh": speed, "tire": tire, "metric": metric, "threshold": threshold}
            frame, note = exceedance_indices(problem, y, threshold, **options)
            indices.append(frame.assign(**ids))
            p, se, n = exceedance_probability(y, threshold, a_and_b)
            probabilities.append({**ids, "runs": n, "P": p, "P_se": se, "note": note})
    keys = ["speed_kmh", "tire", "metric", "threshold"]
    metadata = {
        "metric_units": json.dumps({e["metric"]: ALL_METRIC_UNITS[e["metric"]] for e in sobol["exceedance"]})
    }
    units = {"threshold": PER_METRIC_UNIT}
    write_table(
        pd.concat(indices, ignore_index=True)[[*keys, "parameter", *INDEX_COLUMNS]],
        indices_path,
        units=units,
        metadata=metadata,
    )
    write_table(
        pd.DataFrame(probabilities)[[*keys, "runs", "P", "P_se", "note"]],
        probability_path,
        units={**units, "runs": "1", "P": "1", "P_se": "1", "note": ""},
        metadata=metadata,
    )


def exceedance_rows(indices: pd.DataFrame, probabilities: pd.DataFrame) -> list[dict]:
    """The summary's lines: per case, P ± its standard error and the top parameter by ST.

    Returns
    -------
    list of dict
        The probability table's rows (linear tyre first) with ``unit`` (the metric's) and
        ``top``: the row of the parameter with the largest ST (``parameter``, ``ST``,
        ``ST_conf``), or None when the indicator is constant (``note`` says why).
    """

    rows = []
    for tire in tire_order(probabilities["tire"]):
        for row in probabilities[probabilities["tire"] == tire].to_dict("records"):
            case = indices[
                (indices["tire"] == tire)
                & (indices["speed_kmh"] == row["speed_kmh"])
                & (indices["metric"] == row["metric"])
                & (indices["threshold"] == row["threshold"])
            ]
            top = None if row["note"] or case["ST"].isna().all() else case.loc[case["ST"].idxmax()].to_dict()
            rows.append({**row, "unit": ALL_METRIC_UNITS[row["metric"]], "top": top})
    return rows
