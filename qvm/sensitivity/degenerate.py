"""Degenerate metrics: when the variance of a metric over a Sobol design is an artefact.

A metric that takes one value in nearly every run of a case (the lift-off tyre's least tyre force,
0 N whenever the wheel leaves the road) has a variance that rests on a few runs, and so have its
variance-based indices. The rule here flags such a case; the Sobol stage, the report, the figures
and the run comparison all apply the same rule, so it lives below them.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from qvm.measures.columns import ALL_METRIC_UNITS as UNITS
from qvm.measures.columns import format_quantity, tire_order

__all__ = ["DEGENERATE_MODAL_FRACTION", "DEGENERATE_TIE", "degenerate_metrics", "flagged_cases"]

# A metric that takes one value in at least this share of a case's Sobol runs is degenerate: its
# variance rests on the other tenth of the runs or fewer, and so do the variance-based indices
# (sample means of products of output differences), which then scatter far beyond [0, 1]. In the
# default study the lift-off tyre's min_tire_force is 0 N in 98.8 % (10 km/h), 99.7 % (20 km/h) and
# 100 % (40 km/h) of the runs; every other metric's most frequent value holds in at most 1.2 %.
DEGENERATE_MODAL_FRACTION = 0.9
# Values closer to each other than this times the largest |value| of the case count as one value
# (a metric that is constant up to rounding has one value).
DEGENERATE_TIE = 1e-9


def _modal(values: np.ndarray) -> tuple[float, float]:
    """Most frequent value of ``values`` and the share of the values at it (see DEGENERATE_TIE)."""
    scale = np.abs(values).max()
    tie = DEGENERATE_TIE * scale
    if values.max() - values.min() <= tie:
        return float(np.median(values)), 1.0
    bins, counts = np.unique(np.round(values / tie), return_counts=True)
    k = counts.argmax()
    return float(bins[k] * tie), counts[k] / len(values)


def degenerate_metrics(sobol_metrics: pd.DataFrame, metrics=None) -> pd.DataFrame:
    """Which metric of which case (tyre model, speed) is degenerate over the Sobol design.

    A metric is degenerate when one value (values within :data:`DEGENERATE_TIE` times the
    largest |value| taken as equal) holds in at least :data:`DEGENERATE_MODAL_FRACTION` of the
    case's runs. Its variance-based indices are then noise and are not ranked; a
    moment-independent measure (Borgonovo's delta, PAWN) is the tool for such a metric.

    Parameters
    ----------
    sobol_metrics : DataFrame
        The Sobol stage's metrics (``results/<study>/sobol/metrics.parquet``): ``speed_kmh``
        [km/h], ``tire``, and one column per metric (units: :data:`qvm.measures.columns.ALL_METRIC_UNITS`).
    metrics : list of str, optional
        The metric columns to judge (default: every one of ALL_METRIC_UNITS in the table).

    Returns
    -------
    DataFrame
        One row per (tire, speed_kmh, metric), linear tyre first, speeds ascending: ``modal_value``
        [metric's unit], ``modal_fraction`` [-], ``degenerate`` (bool) and ``reason`` (text, empty
        when not degenerate), e.g. "0 N in 98.8 % of runs".
    """
    metrics = [m for m in UNITS if m in sobol_metrics] if metrics is None else list(metrics)
    rows = []
    for tire in tire_order(sobol_metrics["tire"]):
        cases = sobol_metrics[sobol_metrics["tire"] == tire]
        for speed, case in cases.groupby("speed_kmh"):
            for metric in metrics:
                values = case[metric].dropna().to_numpy(float)
                mode, fraction = _modal(values) if len(values) else (math.nan, 1.0)
                degenerate = fraction >= DEGENERATE_MODAL_FRACTION
                # "100.0 %" only when every run is at that value
                share = "every run" if fraction == 1 else f"{min(100 * fraction, 99.9):.1f} % of runs"
                value = format_quantity(metric, mode)
                rows.append(
                    {
                        "tire": tire,
                        "speed_kmh": float(speed),
                        "metric": metric,
                        "modal_value": mode,
                        "modal_fraction": fraction,
                        "degenerate": degenerate,
                        "reason": f"{value} in {share}" if degenerate else "",
                    }
                )
    columns = ["tire", "speed_kmh", "metric", "modal_value", "modal_fraction", "degenerate", "reason"]
    return pd.DataFrame(rows, columns=columns)


def flagged_cases(degenerate: pd.DataFrame | None) -> dict:
    """Reason by (tire, metric, speed_kmh) of the degenerate cases."""
    if degenerate is None:
        return {}
    rows = degenerate[degenerate["degenerate"]]
    return {(r.tire, r.metric, r.speed_kmh): r.reason for r in rows.itertuples()}
