"""Sensitivity designs and analysis: one-at-a-time (the paper) and global Sobol (SALib).

Sobol: ``SALib.sample.sobol.sample`` (scrambled Sobol' sequence, Saltelli's scheme, N a power
of two) and the estimators of ``SALib.analyze.sobol.analyze`` with bootstrap confidence intervals. Negative
index estimates are sampling error and are reported as computed, with their interval.

Test functions with known indices ship here (:func:`ishigami`, :func:`sobol_g`) so that the
project's own sampling and analysis path can be checked against analytic values.
"""

from __future__ import annotations

import itertools
from statistics import NormalDist

import numpy as np
import pandas as pd

from .parameters import PARAMETER_NAMES, VehicleSpec

__all__ = [
    "LEVELS",
    "oat_design",
    "problem_from_spec",
    "n_sobol_samples",
    "sobol_design",
    "sobol_indices",
    "ishigami",
    "ishigami_indices",
    "sobol_g",
    "sobol_g_indices",
]

LEVELS = ("lower", "reference", "upper")


def oat_design(spec: VehicleSpec) -> pd.DataFrame:
    """One-at-a-time design of Table 3 in [1]_: each parameter at its lower limit, reference
    and upper limit, the others at reference.

    Returns
    -------
    DataFrame, 15 rows: ``parameter``, ``level``, ``value`` and the five parameter columns.
    The reference run appears once per parameter so that each parameter's rows are complete.
    """
    if not spec.ranges:
        raise ValueError(f"vehicle '{spec.name}' has no 'ranges'; a sensitivity study needs them")
    reference = spec.parameters.as_dict()
    rows = []
    for name in PARAMETER_NAMES:
        lower, upper = spec.ranges[name]
        for level, value in zip(LEVELS, (lower, reference[name], upper), strict=True):
            rows.append(
                {"parameter": name, "level": level, "value": float(value), **reference, name: float(value)}
            )
    return pd.DataFrame(rows)


def problem_from_spec(spec: VehicleSpec) -> dict:
    """SALib problem (uniform on each range) for the five parameters."""
    if not spec.ranges:
        raise ValueError(f"vehicle '{spec.name}' has no 'ranges'; a sensitivity study needs them")
    return {
        "num_vars": len(PARAMETER_NAMES),
        "names": list(PARAMETER_NAMES),
        "bounds": [list(spec.ranges[name]) for name in PARAMETER_NAMES],
    }


def n_sobol_samples(n_base: int, num_vars: int, second_order: bool) -> int:
    """Model runs of Saltelli's scheme: N (2D + 2) with second order, N (D + 2) without."""
    return n_base * (2 * num_vars + 2 if second_order else num_vars + 2)


def sobol_design(problem: dict, n_base: int, *, second_order=True, seed=None) -> np.ndarray:
    """Scrambled Sobol' design of Saltelli's scheme.

    Parameters
    ----------
    problem : dict
        SALib problem.
    n_base : int
        Base samples N, a power of two.
    second_order : bool
    seed : int

    Returns
    -------
    ndarray, shape (n_sobol_samples(N, D, second_order), D)
    """
    if n_base < 2 or n_base & (n_base - 1):
        raise ValueError(f"Sobol base samples N must be a power of two >= 2; got {n_base}")
    from SALib.sample import sobol as sobol_sample  # SALib pulls in scipy.stats: import on use

    return sobol_sample.sample(problem, n_base, calc_second_order=second_order, scramble=True, seed=seed)


def sobol_indices(
    problem: dict,
    Y,
    *,
    second_order=True,
    num_resamples=1000,
    conf_level=0.95,
    seed=1,
    with_s2=None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """First, total and (optionally) second-order Sobol indices with bootstrap intervals.

    The estimators and the bootstrap are those of ``SALib.analyze.sobol.analyze`` (SALib 1.6):
    output standardised, S1 of Saltelli et al. (2010), ST of Jansen (1999), S2 of Saltelli
    (2002), resamples ``numpy.random.default_rng(seed).integers(N, size=(N, num_resamples))``,
    intervals ``z * std(ddof=1)`` of the resampled estimates. The resampled estimates are
    computed here as one matrix product of the resamples' draw counts with the per-sample terms
    of the estimators (:func:`_bootstrap`) instead of SALib's gathers for every index and pair:
    at N = 1024, five parameters, second order and 500 resamples, 12 ms instead of SALib's
    0.63 s. ``tests/test_sensitivity.py`` checks that the results equal SALib's to rounding.

    Parameters
    ----------
    problem : dict
    Y : array_like, shape (n_samples,)
        Model output in the order of :func:`sobol_design`.
    second_order : bool
        Whether the design holds the second-order (BA) rows.
    seed : int
        Bootstrap seed; must not be 0 (SALib takes 0 as "no seed").
    with_s2 : bool, optional
        Estimate S2 (default: ``second_order``). False skips it on a second-order design,
        e.g. for convergence diagnostics that only look at S1 and ST.

    Returns
    -------
    first_total : DataFrame
        ``parameter``, ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` (conf = half-width).
    second : DataFrame
        ``parameter_i``, ``parameter_j``, ``S2``, ``S2_conf``, one row a pair i < j (empty
        without S2).
    """
    if seed == 0:
        raise ValueError("bootstrap seed 0 means 'unseeded' to SALib; use another seed")
    with_s2 = second_order if with_s2 is None else bool(with_s2)
    if with_s2 and not second_order:
        raise ValueError("S2 needs a second-order design (second_order=True)")
    if int(num_resamples) != num_resamples or num_resamples < 2:
        raise ValueError(f"an interval needs at least 2 bootstrap resamples; got {num_resamples}")
    num_resamples = int(num_resamples)
    if not 0 < conf_level < 1:
        raise ValueError(f"confidence level must be in (0, 1); got {conf_level}")
    Y = np.asarray(Y, dtype=float)
    names = problem["names"]
    D = len(names)
    step = 2 * D + 2 if second_order else D + 2
    if Y.ndim != 1 or Y.size == 0 or Y.size % step:
        raise ValueError(
            f"model output has {Y.size} values; a {'second' if second_order else 'first'}-order "
            f"design of {D} parameters needs a multiple of {step}"
        )
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"model output holds {np.count_nonzero(~np.isfinite(Y))} non-finite values")
    pairs = list(itertools.combinations(range(D), 2)) if with_s2 else []
    pair_columns = {
        "parameter_i": [names[i] for i, _ in pairs],
        "parameter_j": [names[j] for _, j in pairs],
    }
    if np.var(Y) == 0.0:
        # a constant output has no variance to apportion: the indices are undefined
        nan = np.full(D, np.nan)
        first_total = pd.DataFrame({"parameter": names, "S1": nan, "S1_conf": nan, "ST": nan, "ST_conf": nan})
        return first_total, pd.DataFrame({**pair_columns, "S2": np.nan, "S2_conf": np.nan})

    N = Y.size // step
    Y = (Y - Y.mean()) / Y.std()
    A, B = Y[0::step], Y[step - 1 :: step]
    AB = np.stack([Y[j + 1 :: step] for j in range(D)], axis=1)
    BA = np.stack([Y[j + 1 + D :: step] for j in range(D)], axis=1) if second_order else None
    s1, st, s2 = _saltelli(A, B, AB, BA, pairs)

    r = np.random.default_rng(seed).integers(N, size=(N, num_resamples))  # SALib's resamples
    boot_s1, boot_st, boot_s2 = _bootstrap(A, B, AB, BA if with_s2 else None, pairs, r)
    z = NormalDist().inv_cdf(0.5 + conf_level / 2)
    s1_conf = z * boot_s1.std(axis=0, ddof=1)
    st_conf = z * boot_st.std(axis=0, ddof=1)
    s2_conf = z * boot_s2.std(axis=0, ddof=1)

    first_total = pd.DataFrame(
        {"parameter": names, "S1": s1, "S1_conf": s1_conf, "ST": st, "ST_conf": st_conf}
    )
    second = pd.DataFrame({**pair_columns, "S2": s2, "S2_conf": s2_conf})
    return first_total, second


_BOOTSTRAP_BLOCK = 64  # resamples per matrix product of the bootstrap: bounds its memory


def _bootstrap(A, B, AB, BA, pairs, r):
    """S1, ST and S2 of every resample (column of ``r``), shapes (R, D), (R, D), (R, pairs).

    Each estimator of :func:`_saltelli` is a ratio of sample means of per-sample terms, and a
    resample's mean of a term is ``counts @ term / N``, where ``counts[i]`` is how often
    sample i was drawn. So the resamples of all indices are one matrix product of the counts
    (R x N) with the terms (N x K), instead of SALib's gathers of an N x R array per index.
    """
    N, D = AB.shape
    terms = [A, B, A * A, B * B]  # moments of the resampled outputs, for their variance
    terms += [B * (AB[:, j] - A) for j in range(D)]  # S1 numerators
    terms += [0.5 * (A - AB[:, j]) ** 2 for j in range(D)]  # ST numerators
    terms += [BA[:, j] * AB[:, k] - A * B for j, k in pairs]  # S2 numerators
    F = np.column_stack(terms)
    R = r.shape[1]
    drawn = np.zeros(N, dtype=bool)
    drawn[r.ravel()] = True
    spread = np.ptp(np.concatenate([A[drawn], B[drawn]]))
    if spread <= np.finfo(float).eps:  # SALib: constant resampled outputs give zeros
        return np.zeros((R, D)), np.zeros((R, D)), np.zeros((R, len(pairs)))
    means = np.empty((R, F.shape[1]))
    for lo in range(0, R, _BOOTSTRAP_BLOCK):
        rb = r[:, lo : lo + _BOOTSTRAP_BLOCK]
        offsets = N * np.arange(rb.shape[1])
        counts = np.bincount((rb + offsets).ravel(), minlength=N * rb.shape[1])
        means[lo : lo + rb.shape[1]] = counts.reshape(rb.shape[1], N) @ F / N
    mean_y = 0.5 * (means[:, 0] + means[:, 1])
    var = 0.5 * (means[:, 2] + means[:, 3]) - mean_y**2
    ok = var > np.finfo(float).eps
    ratio = np.divide(means[:, 4:], var[:, None], out=np.zeros_like(means[:, 4:]), where=ok[:, None])
    s1, st, s2 = ratio[:, :D], ratio[:, D : 2 * D], ratio[:, 2 * D :]
    s2 = s2 - np.array([s1[:, j] + s1[:, k] for j, k in pairs]).reshape(len(pairs), R).T
    return s1, st, s2


def _saltelli(A, B, AB, BA, pairs):
    """S1, ST and S2 as SALib 1.6's ``first_order``, ``total_order`` and ``second_order``
    compute them, for every parameter and pair. A, B: (N,); AB, BA: (N, D)."""
    eps = np.finfo(float).eps
    D = AB.shape[1]
    y = np.concatenate([A, B])
    var = np.var(y)
    if np.ptp(y) <= eps or not var > eps:  # SALib: constant A and B give zero indices
        return np.zeros(D), np.zeros(D), np.zeros(len(pairs))
    s1 = np.array([np.mean(B * (AB[:, j] - A)) / var for j in range(D)])
    st = np.array([0.5 * np.mean((A - AB[:, j]) ** 2) / var for j in range(D)])
    s2 = np.array([np.mean(BA[:, j] * AB[:, k] - A * B) / var - s1[j] - s1[k] for j, k in pairs])
    return s1, st, s2


# --- test functions with known indices ---------------------------------------------------


def ishigami(X, a=7.0, b=0.1):
    """Ishigami function sin x1 + a sin^2 x2 + b x3^4 sin x1, inputs uniform on [-pi, pi]."""
    X = np.asarray(X, dtype=float)
    return np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])


def ishigami_indices(a=7.0, b=0.1) -> pd.DataFrame:
    """Analytic S1 and ST of the Ishigami function (Ishigami & Homma 1990)."""
    pi = np.pi
    v1 = 0.5 * (1 + b * pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * pi**8 * (1 / 18 - 1 / 50)
    var = v1 + v2 + v13
    return pd.DataFrame(
        {
            "parameter": ["x1", "x2", "x3"],
            "S1": [v1 / var, v2 / var, 0.0],
            "ST": [(v1 + v13) / var, v2 / var, v13 / var],
        }
    )


def sobol_g(X, a):
    """Sobol' G function prod (|4 x_i - 2| + a_i) / (1 + a_i), inputs uniform on [0, 1]."""
    X = np.asarray(X, dtype=float)
    a = np.asarray(a, dtype=float)
    return np.prod((np.abs(4 * X - 2) + a) / (1 + a), axis=1)


def sobol_g_indices(a) -> pd.DataFrame:
    """Analytic S1 and ST of the Sobol' G function: V_i = 1 / (3 (1 + a_i)^2)."""
    a = np.asarray(a, dtype=float)
    v = 1 / (3 * (1 + a) ** 2)
    total_var = np.prod(1 + v) - 1
    st = v * np.prod(1 + v) / (1 + v) / total_var
    return pd.DataFrame({"parameter": [f"x{i + 1}" for i in range(a.size)], "S1": v / total_var, "ST": st})
