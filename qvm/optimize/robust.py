"""Robust design: each candidate judged over manufacturing tolerances around it.

The vehicle file's ``distributions`` are read as tolerances: a parameter x with distribution D
around its reference x_ref scatters as x_ref · (X / x_ref) for X ~ D, and a candidate with design
value x_c as x_c · (X / x_ref). One fixed sample of these relative deviations (a scrambled Sobol'
sample, seeded) is shared by every candidate, so that the optimiser compares designs, not
samples (common random numbers). Parameters without a distribution stay at their value.

Over the sample, a metric y of a candidate has mean m and standard deviation s; the robust
objective is m + k s, and a reliability constraint asks that the share of the sample with
y > limit be at most p.

For the white-road-velocity quarter car the body-acceleration variance is
q (k_t c + k_s^2 M / c) / (2 m_s^2): with fixed masses, linear in k_t c, k_s^2 and 1/c, so its
mean over independent tolerances is q (E[k_t] E[c] + E[k_s^2] M E[1/c]) / (2 m_s^2), a closed
form tests/test_optimize.py checks the sampling against.
"""

from __future__ import annotations

import numpy as np

from qvm.vehicle.parameters import PARAMETER_NAMES, VehicleSpec

__all__ = ["tolerance_sample", "expand", "robust_statistic", "exceedance_probability"]


def tolerance_sample(spec: VehicleSpec, n: int, seed: int) -> np.ndarray:
    """Relative deviations X / x_ref, shape (n, 5), columns ordered as PARAMETER_NAMES.

    Scrambled Sobol' points (scipy.stats.qmc, seeded) through each distribution's inverse CDF;
    a column of ones for a parameter without a distribution. The first ``n`` points of the
    sequence are taken (``n`` need not be a power of two; a power of two balances best).
    """
    from scipy.stats import qmc  # on use: scipy.stats is slow to import

    names = [name for name in PARAMETER_NAMES if name in spec.distributions]
    out = np.ones((n, len(PARAMETER_NAMES)))
    if not names:
        return out
    m = int(np.ceil(np.log2(max(n, 2))))
    u = qmc.Sobol(len(names), scramble=True, seed=seed).random_base2(m)[:n]
    u = np.clip(u, 1e-12, 1 - 1e-12)  # the inverse CDF of a normal is infinite at 0 and 1
    reference = spec.parameters.as_dict()
    for j, name in enumerate(names):
        out[:, PARAMETER_NAMES.index(name)] = spec.distributions[name].ppf(u[:, j]) / reference[name]
    return out


def expand(params: np.ndarray, deviations: np.ndarray) -> np.ndarray:
    """Every candidate at every tolerance point: shape (n_candidates * n_samples, 5), candidate-major."""
    return (params[:, None, :] * deviations[None, :, :]).reshape(-1, params.shape[1])


def robust_statistic(values: np.ndarray, k: float) -> np.ndarray:
    """mean + k std over the last axis (the sample; std with ddof = 0)."""
    return values.mean(axis=-1) + k * values.std(axis=-1)


def exceedance_probability(values: np.ndarray, limit: float) -> np.ndarray:
    """Share of the sample (last axis) with value > limit. [-]"""
    return (values > limit).mean(axis=-1)
