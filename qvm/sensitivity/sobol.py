"""Sensitivity designs and analysis: one-at-a-time (the paper) and global Sobol (SALib).

Sobol: ``SALib.sample.sobol.sample`` (scrambled Sobol' sequence, Saltelli's scheme, N a power
of two) mapped through each parameter's inverse CDF (the vehicle file's ``distributions``,
:mod:`qvm.vehicle.distributions`; uniform on the range by default), per parameter or per group of
parameters (the vehicle file's ``groups``, SALib's ``groups``), the point estimates of SALib's estimators (``SALib.analyze.sobol.first_order``,
``total_order``, ``second_order``) and their bootstrap confidence intervals, computed as SALib's
``analyze`` does but in one matrix product (:func:`_bootstrap`). Negative index estimates are
sampling error and are reported as computed, with their interval. Test functions with known
indices are SALib's (``SALib.test_functions.Ishigami``, ``Sobol_G``); ``tests/test_sensitivity.py``
runs them through this module's path.
"""

from __future__ import annotations

import itertools
from statistics import NormalDist

import numpy as np
import pandas as pd

from qvm.sensitivity.sizes import LEVELS, n_sobol_samples
from qvm.vehicle.distributions import Distribution
from qvm.vehicle.parameters import PARAMETER_NAMES, VehicleSpec

__all__ = [
    "LEVELS",
    "ab_rows",
    "design_case",
    "oat_design",
    "problem_from_spec",
    "sobol_problem",
    "factor_names",
    "n_sobol_samples",
    "design_runs",
    "sobol_design",
    "sobol_indices",
]


def oat_design(spec: VehicleSpec) -> pd.DataFrame:
    """One-at-a-time design of Table 3 in [1]_: each parameter at its lower limit, reference
    and upper limit, the others at reference.

    The limits are the vehicle file's ``ranges`` whatever the parameter's distribution over the
    Sobol study: one at a time asks what a limit does, and a normal distribution has none (the
    tolerance vehicle's ranges are its tolerance bands, the support of its truncated normals).

    Returns
    -------
    DataFrame, 15 rows: ``parameter``, ``level``, ``value`` and the five parameter columns.
    The reference run appears once per parameter so that each parameter's rows are complete.

    References
    ----------
    .. [1] Lajqi, S., Gugler, J., Lajqi, N., Shala, A., Likaj, R. (2012). Modeling, simulation
       and sensitive analyzing of the terrain vehicle suspension system.
    """
    _check_ranges(spec)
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
    """SALib problem (uniform on each range) for the five parameters.

    The box of the methods that need bounds (Morris, one at a time); the Sobol stage's problem,
    with the vehicle file's distributions and groups, is :func:`sobol_problem`.
    """
    _check_ranges(spec)
    return {
        "num_vars": len(PARAMETER_NAMES),
        "names": list(PARAMETER_NAMES),
        "bounds": [list(spec.ranges[name]) for name in PARAMETER_NAMES],
    }


def sobol_problem(spec: VehicleSpec) -> dict:
    """SALib problem of the Sobol stage: the vehicle file's distributions and groups.

    Without either, :func:`problem_from_spec` itself (so the design is the one SALib samples
    from the bounds, bit for bit). Otherwise ``dists`` and ``bounds`` in SALib's meaning
    (:attr:`qvm.vehicle.distributions.Distribution.salib`: passed to ``SALib.sample.sobol.sample``
    it gives the same design as :func:`sobol_design`) and ``groups``, each parameter's group.
    """
    problem = problem_from_spec(spec)
    if not spec.is_uniform:
        rows = [spec.distribution(name).salib for name in PARAMETER_NAMES]
        problem["dists"] = [dist for dist, _ in rows]
        problem["bounds"] = [bounds for _, bounds in rows]
    if spec.groups:
        problem["groups"] = spec.group_names()
    return problem


def factor_names(problem: dict) -> list[str]:
    """The factors of a problem's indices: its groups (each once, in order of first appearance,
    as SALib's ``extract_group_names``) or, without groups, its parameters."""
    groups = problem.get("groups")
    if not groups or list(groups) == list(problem["names"]) or len(set(groups)) == 1:
        return list(problem["names"])  # SALib's _check_groups: no groups
    return list(dict.fromkeys(groups))


def design_runs(problem: dict, n_base: int, second_order: bool) -> int:
    """Model runs of the Saltelli design of ``problem`` (per factor: group or parameter)."""
    return n_sobol_samples(n_base, len(factor_names(problem)), second_order)


def _check_ranges(spec: VehicleSpec) -> None:
    if not spec.ranges:
        raise ValueError(f"vehicle '{spec.name}' has no 'ranges'; a sensitivity study needs them")


def sobol_design(problem: dict, n_base: int, *, second_order=True, seed=None) -> np.ndarray:
    """Scrambled Sobol' design of Saltelli's scheme.

    SALib's Sobol' points on the unit hypercube, each column mapped through its parameter's
    inverse CDF (:meth:`qvm.vehicle.distributions.Distribution.ppf` of ``problem["dists"]`` and
    ``bounds`` read as SALib reads them); a uniform problem is SALib's design from its bounds.
    With ``problem["groups"]`` the design has N (2G + 2) (or N (G + 2)) rows for G groups.

    Parameters
    ----------
    problem : dict
        SALib problem (:func:`sobol_problem`).
    n_base : int
        Base samples N, a power of two.
    second_order : bool
    seed : int

    Returns
    -------
    ndarray, shape (design_runs(problem, N, second_order), D)
    """
    if n_base < 2 or n_base & (n_base - 1):
        raise ValueError(f"Sobol base samples N must be a power of two >= 2; got {n_base}")
    from SALib.sample import sobol as salib_sample  # SALib pulls in scipy.stats: import on use

    dists = problem.get("dists")
    if dists is None or all(dist == "unif" for dist in dists):
        plain = {key: value for key, value in problem.items() if key != "dists"}
        return salib_sample.sample(plain, n_base, calc_second_order=second_order, scramble=True, seed=seed)
    unit = {key: value for key, value in problem.items() if key != "dists"}
    unit["bounds"] = [[0.0, 1.0]] * problem["num_vars"]
    U = salib_sample.sample(unit, n_base, calc_second_order=second_order, scramble=True, seed=seed)
    columns = [
        Distribution.from_salib(dist, bounds).ppf(U[:, j])
        for j, (dist, bounds) in enumerate(zip(dists, problem["bounds"], strict=True))
    ]
    return np.column_stack(columns)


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

    What ``SALib.analyze.sobol.analyze`` (SALib 1.6) computes: output standardised, point
    estimates by SALib's ``first_order`` (Saltelli et al. 2010), ``total_order`` (Jansen 1999)
    and ``second_order`` (Saltelli 2002), resamples
    ``numpy.random.default_rng(seed).integers(N, size=(N, num_resamples))``, intervals
    ``z * std(ddof=1)`` of the resampled estimates. Only the resampled estimates are computed
    here, by :func:`_bootstrap`, instead of by SALib.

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
        ``parameter``, ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` (conf = half-width); with
        ``problem["groups"]`` one row a group, ``parameter`` its name (:func:`factor_names`).
    second : DataFrame
        ``parameter_i``, ``parameter_j``, ``S2``, ``S2_conf``, one row a pair i < j (empty
        without S2); with groups, pairs of groups, as SALib's S2 between groups.
    """
    with_s2 = second_order if with_s2 is None else bool(with_s2)
    num_resamples = _check_analysis(seed, second_order, with_s2, num_resamples, conf_level)
    Y = np.asarray(Y, dtype=float)
    names = factor_names(problem)  # with groups, SALib's indices are per group
    D = len(names)
    N = _check_output(Y, D, second_order)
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

    (s1, st, s2), (A, B, AB, BA) = _point_estimates(Y, D, N, second_order, pairs)
    r = np.random.default_rng(seed).integers(N, size=(N, num_resamples))  # SALib's resamples
    resampled = _bootstrap(A, B, AB, BA if with_s2 else None, pairs, r)
    z = NormalDist().inv_cdf(0.5 + conf_level / 2)  # SALib: scipy.stats.norm.ppf, equal to rounding
    s1_conf, st_conf, s2_conf = (z * estimates.std(axis=0, ddof=1) for estimates in resampled)
    first_total = pd.DataFrame(
        {"parameter": names, "S1": s1, "S1_conf": s1_conf, "ST": st, "ST_conf": st_conf}
    )
    return first_total, pd.DataFrame({**pair_columns, "S2": s2, "S2_conf": s2_conf})


def _point_estimates(Y, D, N, second_order, pairs):
    """S1, ST and S2 by SALib's estimators, as ``SALib.analyze.sobol.analyze`` computes them.

    SALib's ``separate_output_values``, ``first_order``, ``total_order`` and ``second_order``,
    written out: the same expressions on the same arrays, so the same numbers. Importing
    ``SALib.analyze`` brings scipy.stats with it, over a second of start-up for a job that
    needs neither; ``tests/test_sensitivity.py`` compares these estimates with SALib's analyze.

    Returns the estimates (shapes (D,), (D,), (pairs,)) and the standardised output split into
    A, B (N,), AB and BA (N, D; BA None without a second-order design).
    """
    Y = (Y - Y.mean()) / Y.std()  # as SALib's analyze: its estimators expect a standardised output
    Z = Y.reshape(N, 2 * D + 2 if second_order else D + 2)  # one row per base sample: A, AB_j, [BA_j,] B
    A, B = Z[:, 0], Z[:, -1]
    AB = np.ascontiguousarray(Z[:, 1 : D + 1])
    BA = np.ascontiguousarray(Z[:, D + 1 : 2 * D + 1]) if second_order else None
    y_var = np.var(np.concatenate([A, B]))
    ok = y_var > np.finfo(float).eps  # SALib: zero where the variance vanishes

    def ratio(numerator):
        return numerator / y_var if ok else 0.0

    s1 = np.array([ratio(np.mean(B * (AB[:, j] - A))) for j in range(D)])
    st = np.array([ratio(0.5 * np.mean((A - AB[:, j]) ** 2)) for j in range(D)])
    s2 = np.array([ratio(np.mean(BA[:, j] * AB[:, k] - A * B)) - s1[j] - s1[k] for j, k in pairs])
    return (s1, st, s2), (A, B, AB, BA)


def _check_analysis(seed, second_order, with_s2, num_resamples, conf_level) -> int:
    """The analysis settings of :func:`sobol_indices`; returns the resample count as int."""
    if seed == 0:
        raise ValueError("bootstrap seed 0 means 'unseeded' to SALib; use another seed")
    if with_s2 and not second_order:
        raise ValueError("S2 needs a second-order design (second_order=True)")
    if int(num_resamples) != num_resamples or num_resamples < 2:
        raise ValueError(f"an interval needs at least 2 bootstrap resamples; got {num_resamples}")
    if not 0 < conf_level < 1:
        raise ValueError(f"confidence level must be in (0, 1); got {conf_level}")
    return int(num_resamples)


def _check_output(Y: np.ndarray, D: int, second_order: bool) -> int:
    """The model output of a Saltelli design of D parameters; returns the base samples N."""
    step = 2 * D + 2 if second_order else D + 2
    if Y.ndim != 1 or Y.size == 0 or Y.size % step:
        raise ValueError(
            f"model output has {Y.size} values; a {'second' if second_order else 'first'}-order "
            f"design of {D} parameters needs a multiple of {step}"
        )
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"model output holds {np.count_nonzero(~np.isfinite(Y))} non-finite values")
    return Y.size // step


_BOOTSTRAP_BLOCK = 64  # resamples per bincount of the draw counts: bounds its memory


def _bootstrap(A, B, AB, BA, pairs, r):
    """S1, ST and S2 of every resample (column of ``r``), shapes (R, D), (R, D), (R, pairs).

    Replaces the resampling loop of ``SALib.analyze.sobol.analyze``, which calls its
    estimators on gathered arrays ``A[r], AB[r, j], B[r]`` (N x R each) for every index and
    pair. Each of those estimators is a ratio of sample means of per-sample terms, and a
    resample's mean of a term is ``counts @ term / N``, where ``counts[i]`` is how often sample
    i was drawn. So the resamples of all indices are one matrix product of the counts (R x N)
    with the terms (N x K) (:func:`_resampled_moments`, which also takes many outputs at once).
    Measured on the Sobol' G function (N = 1024, five parameters, second
    order, 500 resamples, seed 8608; one BLAS thread, best of 7 and of 3 calls on a shared two-core
    machine): :func:`sobol_indices` 7-8 ms, ``SALib.analyze.sobol.analyze`` 0.44-0.54 s, 64-71
    times faster.
    The Sobol stage calls it once per metric, tyre model and speed, and its convergence
    diagnostics once more per smaller sample size.
    ``tests/test_sensitivity.py`` checks every resampled estimate against SALib's estimators
    on the same resample indices.

    Parameters
    ----------
    A, B : ndarray, shape (N,)
    AB : ndarray, shape (N, D)
    BA : ndarray, shape (N, D), or None without S2
    pairs : list of (j, k)
    r : ndarray of int, shape (N, R)
        Resample indices, one resample a column.
    """
    BA = None if BA is None else BA[:, :, None]
    A, B = A[:, None], B[:, None]
    counts, drawn = _draw_counts(r)
    var, numerators = _resampled_moments(
        _terms(A, B, AB[:, :, None], BA, pairs), counts, _varies(A, B, drawn)
    )
    s1, st, s2 = _resampled_ratios(var, numerators, AB.shape[1], pairs)
    return s1[:, :, 0], st[:, :, 0], s2[:, :, 0]


def _draw_counts(r):
    """How often each sample is drawn in each resample, and whether it is drawn at all.

    Parameters
    ----------
    r : ndarray of int, shape (N, R)
        Resample indices, one resample a column.

    Returns
    -------
    counts : ndarray, shape (R, N)
        float64, the left factor of the bootstrap's matrix product (:func:`_bootstrap`).
    drawn : ndarray of bool, shape (N,)
        Samples drawn by at least one resample.
    """
    N, R = r.shape
    counts = np.empty((R, N))
    for lo in range(0, R, _BOOTSTRAP_BLOCK):
        rb = r[:, lo : lo + _BOOTSTRAP_BLOCK]
        offsets = N * np.arange(rb.shape[1])
        counts[lo : lo + rb.shape[1]] = np.bincount((rb + offsets).ravel(), minlength=rb.size).reshape(-1, N)
    return counts, counts.any(axis=0)


def _terms(A, B, AB, BA, pairs):
    """The per-sample terms whose means make the estimators, for T outputs at once.

    Parameters
    ----------
    A, B : ndarray, shape (N, T)
    AB : ndarray, shape (N, D, T)
    BA : ndarray, shape (N, D, T), or None without S2
    pairs : list of (j, k)

    Returns
    -------
    ndarray, shape (N, 2 + 2 D + len(pairs), T)
        ``A + B`` and ``A^2 + B^2`` (the mean and variance of the A and B values together, the
        estimators' denominator), the S1 numerators ``B (AB_j - A)`` (Saltelli 2010), the ST
        numerators ``(A - AB_j)^2 / 2`` (Jansen 1999), then ``BA_j AB_k - A B`` for each pair
        (S2, Saltelli 2002, before its S1 terms are subtracted).
    """
    N, D, T = AB.shape
    F = np.empty((N, 2 + 2 * D + len(pairs), T))
    np.add(A, B, out=F[:, 0])
    np.add(A * A, B * B, out=F[:, 1])
    s1, st = F[:, 2 : 2 + D], F[:, 2 + D : 2 + 2 * D]
    np.subtract(AB, A[:, None], out=s1)
    s1 *= B[:, None]
    np.subtract(A[:, None], AB, out=st)
    np.square(st, out=st)
    st *= 0.5
    for p, (j, k) in enumerate(pairs):
        np.subtract(BA[:, j] * AB[:, k], A * B, out=F[:, 2 + 2 * D + p])
    return F


def _varies(A, B, drawn):
    """Whether the drawn A and B values of each output differ (spread above eps), shape (T,).

    SALib's estimators give zero for a resample whose A and B values are all equal; the
    spread is that of the samples drawn by any resample, together.
    """
    a, b = (A, B) if drawn.all() else (A[drawn], B[drawn])
    spread = np.maximum(a.max(axis=0), b.max(axis=0)) - np.minimum(a.min(axis=0), b.min(axis=0))
    return spread > np.finfo(float).eps


def _resampled_moments(terms, counts, varies):
    """Variance and index numerators of every resample, for T outputs at once.

    One matrix product of the draw counts with the per-sample terms of all outputs
    (:func:`_bootstrap`); the resamples are the rows of ``counts``, the same for every output.

    Parameters
    ----------
    terms : ndarray, shape (N, K, T)
        :func:`_terms` of the A, B, AB (and BA) values of T outputs.
    counts : ndarray, shape (R, N)
        :func:`_draw_counts` of the resamples.
    varies : ndarray of bool, shape (T,)
        :func:`_varies`: outputs whose drawn A and B values are not all equal.

    Returns
    -------
    var : ndarray, shape (R, T)
        Variance of the resampled A and B values, the estimators' denominator.
    numerators : ndarray, shape (R, K - 2, T)
        Resampled numerators of S1 (Saltelli 2010), ST (Jansen 1999) and S2 before its S1 terms
        are subtracted, for each output; zero for an output whose drawn A and B values are all
        equal (as SALib's estimators give).
    """
    N, K, T = terms.shape
    means = (counts @ terms.reshape(N, K * T)).reshape(-1, K, T)
    means /= N
    var, numerators = _moments(means)
    numerators[:, :, ~varies] = 0.0
    return var, numerators


def _moments(means):
    """The variance of the A and B values and the index numerators from the means of the
    :func:`_terms`, shape (..., K, T): shapes (..., T) and (..., K - 2, T) (a view)."""
    mean_y = 0.5 * means[..., 0, :]
    return 0.5 * means[..., 1, :] - mean_y**2, means[..., 2:, :]


def _resampled_ratios(var, numerators, D, pairs):
    """S1, ST and S2 (R, D, T), (R, D, T), (R, pairs, T) from :func:`_resampled_moments`."""
    ok = var > np.finfo(float).eps  # SALib's estimators: zero where the variance vanishes
    ratio = np.divide(numerators, var[:, None], out=np.zeros_like(numerators), where=ok[:, None])
    s1, st, s2 = ratio[:, :D], ratio[:, D : 2 * D], ratio[:, 2 * D :]
    if pairs:
        s2 = s2 - np.stack([s1[:, j] + s1[:, k] for j, k in pairs], axis=1)
    return s1, st, s2


def ab_rows(n_samples: int, n_base: int) -> np.ndarray:
    """Mask of the A and B rows (first and last of each base sample's block) of a Saltelli design."""
    step, rest = divmod(n_samples, n_base)
    if rest or step < 3:
        raise ValueError(f"{n_samples} runs are not a Saltelli design of N = {n_base} base samples")
    return np.isin(np.arange(n_samples) % step, (0, step - 1))


def design_case(frames: pd.DataFrame, tire: str, speed_kmh: float, n_expected: int, path) -> pd.DataFrame:
    """The metrics of one tyre model at one speed of a gathered Sobol table, checked to hold every sample once.

    ``frames`` has ``tire``, ``speed_kmh`` [km/h] and ``sample``; ``path`` names the table in the message.
    """
    frame = frames[(frames["tire"] == tire) & (frames["speed_kmh"] == speed_kmh)].sort_values("sample")
    if not np.array_equal(frame["sample"].to_numpy(), np.arange(n_expected)):
        raise ValueError(
            f"{path}: {tire} tyre at {speed_kmh:g} km/h has {len(frame)} samples; "
            f"expected 0..{n_expected - 1}"
        )
    return frame
