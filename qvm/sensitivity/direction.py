"""Which way a parameter moves a metric, and by how much, in the metric's unit.

Sobol indices apportion variance and say nothing of sign. Two signed measures complete them:

- :func:`trend_effects`, from the Sobol runs: the least-squares slope of the metric on each
  parameter over every run of the design, times the parameter's full range (upper - lower),
  i.e. the change of the metric from the lower to the upper limit along the best straight line,
  the other parameters averaged over their distributions. Every row of Saltelli's A, B and AB_i
  matrices is a draw from the (independent) parameters' distributions, so all of them are used.
  For y = a_0 + sum a_i x_i it is a_i (upper_i - lower_i) up to sampling error; for an effect
  that is not monotonic it can be near 0 while ST is large (then read :func:`oat_changes`).
- :func:`oat_changes`, from the one-at-a-time runs: the metric's change from the reference
  vehicle to each parameter at its lower and at its upper limit, the others at reference.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from qvm.vehicle.parameters import PARAMETER_NAMES

__all__ = ["trend_effects", "oat_changes"]


def trend_effects(sobol_metrics: pd.DataFrame, samples: pd.DataFrame, ranges: dict, metrics) -> pd.DataFrame:
    """Signed change of each metric over each parameter's full range, per tyre model and speed.

    Parameters
    ----------
    sobol_metrics : DataFrame
        ``sample``, ``speed_kmh`` [km/h], ``tire`` and the ``metrics`` columns
        (``sobol/metrics.parquet``; units: :data:`qvm.measures.columns.ALL_METRIC_UNITS`).
    samples : DataFrame
        ``sample`` and the five parameters (``sobol/samples.parquet``), SI units.
    ranges : dict of str to (float, float)
        Lower and upper limit of each parameter (the vehicle file's ranges).
    metrics : sequence of str

    Returns
    -------
    DataFrame
        ``tire``, ``speed_kmh``, ``metric``, ``parameter`` and ``effect`` [the metric's unit]:
        cov(x, y) / var(x) (upper - lower); NaN for a metric with a NaN in the case.
    """
    design = samples.set_index("sample")[list(PARAMETER_NAMES)]
    span = np.array([ranges[name][1] - ranges[name][0] for name in PARAMETER_NAMES])
    rows = []
    for (tire, speed), case in sobol_metrics.groupby(["tire", "speed_kmh"], sort=False):
        x = design.loc[case["sample"].to_numpy()].to_numpy(float)
        x = x - x.mean(axis=0)
        var = (x * x).mean(axis=0)
        for metric in metrics:
            y = case[metric].to_numpy(float)
            slope = (x * (y - y.mean())[:, None]).mean(axis=0) / var
            for name, effect in zip(PARAMETER_NAMES, slope * span, strict=True):
                rows.append(
                    {
                        "tire": tire,
                        "speed_kmh": float(speed),
                        "metric": metric,
                        "parameter": name,
                        "effect": effect,
                    }
                )
    return pd.DataFrame(rows, columns=["tire", "speed_kmh", "metric", "parameter", "effect"])


def oat_changes(oat_metrics: pd.DataFrame, metrics) -> pd.DataFrame:
    """Change of each metric from the reference vehicle to each parameter at its limits.

    Parameters
    ----------
    oat_metrics : DataFrame
        The one-at-a-time rows of ``metrics.parquet`` (``case`` "oat"): ``speed_kmh`` [km/h],
        ``parameter``, ``level`` (lower, reference, upper), ``value`` and the metrics.
    metrics : sequence of str

    Returns
    -------
    DataFrame
        ``speed_kmh``, ``parameter``, ``metric``, ``reference`` [the metric's unit], ``lower`` and
        ``upper`` (the changes at the lower and upper limit, [the metric's unit]), and
        ``lower_value``, ``upper_value`` (the parameter's limits, its SI unit); speeds ascending,
        parameters in PARAMETER_NAMES order.
    """
    rows = []
    for speed, runs in oat_metrics.groupby("speed_kmh"):
        for name in PARAMETER_NAMES:
            g = runs[runs["parameter"] == name].set_index("level")
            if not {"lower", "reference", "upper"} <= set(g.index):
                continue
            for metric in metrics:
                ref = float(g.loc["reference", metric])
                rows.append(
                    {
                        "speed_kmh": float(speed),
                        "parameter": name,
                        "metric": metric,
                        "reference": ref,
                        "lower": float(g.loc["lower", metric]) - ref,
                        "upper": float(g.loc["upper", metric]) - ref,
                        "lower_value": float(g.loc["lower", "value"]),
                        "upper_value": float(g.loc["upper", "value"]),
                    }
                )
    columns = [
        "speed_kmh",
        "parameter",
        "metric",
        "reference",
        "lower",
        "upper",
        "lower_value",
        "upper_value",
    ]
    return pd.DataFrame(rows, columns=columns)
