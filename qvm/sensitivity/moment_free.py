"""Moment-independent sensitivity: Borgonovo's delta and PAWN (SALib) on a given input-output sample.

Both compare whole output distributions (delta the densities, PAWN the cumulative distributions)
rather than variances, so they stay meaningful where a metric is degenerate (one value in most
runs, :func:`qvm.sensitivity.degenerate.degenerate_metrics`) and its variance-based indices are noise. Both need
only a sample of inputs X and outputs Y, so they run on the Sobol design as it is.

SALib's estimators are called as they are (``SALib.analyze.delta.analyze``: the bias-reduced
kernel-density estimator of Plischke et al. 2013, eq. 30, with bootstrap intervals;
``SALib.analyze.pawn.analyze``: Kolmogorov-Smirnov distances over ``slices`` conditioning
intervals, Pianosi and Wagener 2018). Their cost is a kernel density estimate per bin, resample
and parameter (delta): about 24 ms per estimate at 12288 runs with one BLAS thread (several BLAS
threads on a shared two-core machine made it 12 times slower, measured).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

__all__ = ["MOMENT_FREE_UNITS", "moment_free_indices"]

# what each column of moment_free_indices means; every one is dimensionless
MOMENT_FREE_UNITS = {
    "delta": "1",  # SALib's delta_raw: resamples drawn with replacement from all runs
    "delta_conf": "1",
    "delta_balanced": "1",  # SALib's delta_balanced: resamples drawn equally from 10 bins of X_i
    "delta_balanced_conf": "1",
    "S1_delta": "1",  # SALib's S1 from the delta module: first-order index by binning X_i
    "S1_delta_conf": "1",
    "pawn_minimum": "1",  # KS distance between conditional and unconditional CDF, over the slices
    "pawn_mean": "1",
    "pawn_median": "1",  # the value PAWN usually reports
    "pawn_maximum": "1",
    "pawn_cv": "1",
    "pawn_stdev": "1",
}


def moment_free_indices(
    problem, X, Y, *, num_resamples=10, conf_level=0.95, seed=1, slices=10
) -> pd.DataFrame:
    """Borgonovo's delta (with SALib's S1 by binning) and PAWN of one output.

    Parameters
    ----------
    problem : dict
        SALib problem.
    X : ndarray, shape (n_samples, D)
        Inputs of every run (any design whose runs follow the inputs' distribution).
    Y : ndarray, shape (n_samples,)
        Output of every run.
    num_resamples : int
        Bootstrap resamples of delta and its S1.
    conf_level : float
    seed : int
        Seed of SALib's delta (numpy's global generator); PAWN draws nothing.
    slices : int
        PAWN's conditioning intervals S.

    Returns
    -------
    DataFrame
        ``parameter`` and the columns of :data:`MOMENT_FREE_UNITS` [1], one row a parameter;
        NaN for an output that takes one value only (no distribution to compare), and
        ``note``: SALib's notes on the delta estimate (binning, bias), empty if none. A degenerate
        output whose kernel density estimate SALib cannot form (a few distinct values: its
        ``Singular matrix``) gets NaN for delta and its S1, PAWN still, and a note saying so:
        never an exception, as the Sobol stage treats its degenerate metrics.
    """
    from SALib.analyze import delta, pawn  # SALib pulls in scipy.stats: import on use

    X, Y = np.asarray(X, dtype=float), np.asarray(Y, dtype=float)
    names = list(problem["names"])
    if X.shape != (Y.size, len(names)) or Y.ndim != 1:
        raise ValueError(
            f"inputs have shape {X.shape} and outputs {Y.shape}; expected ({Y.size}, {len(names)})"
        )
    frame = pd.DataFrame({"parameter": names, **{key: np.nan for key in MOMENT_FREE_UNITS}, "note": ""})
    if np.ptp(Y) == 0.0:
        frame["note"] = "output constant over the design"
        return frame
    with warnings.catch_warnings():  # SALib warns per bin and resets the warning filters
        warnings.simplefilter("ignore")
        d = _estimate(
            delta.analyze, problem, X, Y, num_resamples=num_resamples, conf_level=conf_level, seed=seed
        )
        p = _estimate(pawn.analyze, problem, X, Y, S=slices, seed=seed)
    notes = []
    if isinstance(d, str):
        notes.append(f"delta not estimated: {d}")
    else:
        for column, key in (("delta", "delta_raw"), ("delta_balanced", "delta_balanced"), ("S1_delta", "S1")):
            frame[column] = d[key]
            frame[f"{column}_conf"] = d[f"{key}_conf"]
    if isinstance(p, str):
        notes.append(f"PAWN not estimated: {p}")
    else:
        for key in ("minimum", "mean", "median", "maximum", "CV", "stdev"):
            frame[f"pawn_{key.lower()}"] = p[key]
    if notes:
        share = np.mean(Y != _mode(Y))
        notes.append(f"a degenerate output: {share:.2%} of the runs differ from its most common value")
        frame["note"] = "; ".join(notes)
    else:
        frame["note"] = list(d.get("notes", [""] * len(names)))
    return frame


def _estimate(analyze, *args, **kwargs):
    """SALib's ``analyze`` result, or why it failed on a degenerate output (its message, one line).

    SALib's delta raises ValueError ("Singular matrix - likely due to degenerate input") when a
    bootstrap resample's kernel density estimate has no spread, and scipy's gaussian_kde a
    LinAlgError; both mean too few distinct values for a density, not a fault of the study.
    """
    try:
        return analyze(*args, **kwargs)
    except (ValueError, np.linalg.LinAlgError) as exc:
        return " ".join(str(exc).split())


def _mode(Y) -> float:
    values, counts = np.unique(Y, return_counts=True)
    return float(values[np.argmax(counts)])
