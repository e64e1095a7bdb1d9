"""Sobol indices of an output sampled on a time grid: per time and aggregated over the window.

Per time t, S1(t) and ST(t) are SALib's estimators (as :func:`qvm.sensitivity.sobol.sobol_indices`:
each time column standardised, Saltelli 2010 for S1, Jansen 1999 for ST) with the one-product
bootstrap of :mod:`qvm.sensitivity.sobol`, the same resample indices for every time. The aggregated
index over the window is Gamboa et al. (2014)'s variance-weighted mean,

    S_agg = sum_t V(t) S(t) / sum_t V(t) = sum_t V_i(t) / sum_t V(t),

the summed partial variances over the summed total variances, V(t) the estimators' denominator
(variance of the A and B outputs) in the output's units. Its bootstrap takes the same ratio of
each resample's summed numerators and variances, so its interval is that of the aggregate, not a
combination of the per-time intervals. Times at which the output is constant over the design
(the vehicle at rest before the first bump) have no index (NaN) and add nothing to the aggregate.

The output is fed a block of time points at a time (:meth:`SeriesIndices.add`), so memory is
bounded by the block, never by the series' length. The bootstrap is that of
:func:`qvm.sensitivity.sobol.sobol_indices`, one matrix product of the draw counts (R x N, drawn once
for every channel and block of a design) with the per-sample terms of a few time points at a time
(N x (2 + 2 D) x points); times at which the output is constant skip it. That product is nearly
all of the arithmetic: 2 R N (2 + 2 D) flops per time point, 12 Mflop at the default study's
N = 1024, 500 resamples and five parameters.

References
----------
.. [1] Gamboa, F., Janon, A., Klein, T., Lagnoux, A. (2014). Sensitivity analysis for
   multidimensional and functional outputs. Electronic Journal of Statistics 8, 575-603.
"""

from __future__ import annotations

from functools import lru_cache
from statistics import NormalDist

import numpy as np
import pandas as pd

from qvm.sensitivity.sobol import (
    _check_analysis,
    _draw_counts,
    _moments,
    _resampled_moments,
    _resampled_ratios,
    _terms,
    _varies,
    factor_names,
)

__all__ = ["SeriesIndices", "series_sobol_indices"]

# Time points per matrix product of the bootstrap: at most _TIME_BLOCK, and at most _TERMS_BYTES of
# per-sample terms (N x (2 + 2 D) x time points, float64). With the paper's five parameters: at
# N = 1024, 128 points (13 MB); at N = 65,536, 10 points (63 MB), where one point a product ran it
# at 11 GFLOP/s and eight at 25 GFLOP/s (one BLAS thread, the shared two-core machine).
_TIME_BLOCK = 128
_TERMS_BYTES = 64e6


@lru_cache(maxsize=1)
def _resamples(N: int, num_resamples: int, seed: int):
    """:func:`qvm.sensitivity.sobol._draw_counts` of SALib's resamples for ``seed``, drawn once for
    every channel, speed and time block of a design (read-only arrays)."""
    counts, drawn = _draw_counts(np.random.default_rng(seed).integers(N, size=(N, num_resamples)))
    counts.flags.writeable = drawn.flags.writeable = False
    return counts, drawn


class SeriesIndices:
    """Per-time and aggregated S1, ST of one output over a Saltelli design, fed by time blocks.

    Parameters
    ----------
    problem : dict
        SALib problem of the design; with ``groups``, the indices are per group.
    n_samples : int
        Model runs of the design, in the order of :func:`qvm.sensitivity.sobol.sobol_design`.
    second_order : bool
        Whether the design holds the second-order (BA) rows (S2 is not estimated here).
    num_resamples, conf_level, seed
        As :func:`qvm.sensitivity.sobol.sobol_indices`; the resamples are those it draws for the same
        seed, so every time column gets the intervals it would get there.
    """

    def __init__(self, problem, n_samples, *, second_order=True, num_resamples=1000, conf_level=0.95, seed=1):
        num_resamples = _check_analysis(seed, second_order, False, num_resamples, conf_level)
        self.names = factor_names(problem)
        D = len(self.names)
        self.step = 2 * D + 2 if second_order else D + 2
        if n_samples <= 0 or n_samples % self.step:
            raise ValueError(
                f"a design of {D} parameters has a multiple of {self.step} runs; got {n_samples}"
            )
        self.n_samples, self.N, self.D = n_samples, n_samples // self.step, D
        self.counts, self.drawn = _resamples(self.N, num_resamples, seed)
        self.z = NormalDist().inv_cdf(0.5 + conf_level / 2)
        self.block = int(min(_TIME_BLOCK, max(1, _TERMS_BYTES // (8 * self.N * (2 + 2 * D)))))
        # summed over time, in the output's units squared: S1 and ST numerators, then the variance
        self._point = np.zeros(2 * D + 1)
        self._resampled = np.zeros((num_resamples, 2 * D + 1))

    @classmethod
    def from_config(cls, problem, n_samples, sobol: dict) -> SeriesIndices:
        """The analysis a study's ``sobol`` config asks for: its ``second_order`` design,
        ``bootstrap`` resamples, ``confidence`` and ``bootstrap_seed``."""
        return cls(
            problem,
            n_samples,
            second_order=sobol["second_order"],
            num_resamples=sobol["bootstrap"],
            conf_level=sobol["confidence"],
            seed=sobol["bootstrap_seed"],
        )

    def add(self, Y) -> dict:
        """Indices at the time points of one block; accumulates the block into the aggregate.

        Parameters
        ----------
        Y : array_like, shape (n_samples, T)
            The output at T time points, one row a model run; float32 (as the stored series) or
            float64, computed in float64 a few time points at a time.

        Returns
        -------
        dict of ndarray
            ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` of shape (T, D) (NaN where the output is
            constant) and ``variance`` (T,), V(t) in the output's units squared.
        """
        Y = np.asarray(Y)
        if Y.ndim != 2 or Y.shape[0] != self.n_samples:
            raise ValueError(f"output block has shape {Y.shape}; expected ({self.n_samples}, n_times)")
        if not np.all(np.isfinite(Y)):
            raise ValueError(f"output block holds {np.count_nonzero(~np.isfinite(Y))} non-finite values")
        T, D = Y.shape[1], self.D
        out = {key: np.full((T, D), np.nan) for key in ("S1", "S1_conf", "ST", "ST_conf")}
        out["variance"] = np.zeros(T)
        for lo in range(0, T, self.block):
            # a float64 copy of a few time points, which _block centres in place
            Yb = np.array(Y[:, lo : lo + self.block], dtype=float)
            self._block(Yb, {k: v[lo : lo + self.block] for k, v in out.items()})
        return out

    def _block(self, Y, out) -> None:
        """The indices of the time points of Y (float64, overwritten) into the views ``out``."""
        N, D = self.N, self.D
        Y -= Y.mean(axis=0)
        std = np.sqrt(np.einsum("ij,ij->j", Y, Y) / Y.shape[0])  # Y.std(axis=0), one pass fewer
        varying = std != 0.0  # sobol_indices: a constant output has no indices (NaN in out)
        if not varying.any():
            return
        if not varying.all():
            Y, std = Y[:, varying], std[varying]
        Y = Y.reshape(N, self.step, -1)
        # standardised as SALib's analyze; the BA rows are not used
        AB = Y[:, : D + 1] / std
        A, AB, B = AB[:, 0], AB[:, 1:], Y[:, -1] / std
        terms = _terms(A, B, AB, None, [])
        # SALib's first_order and total_order, vectorised over parameters and times
        var, numerators = _moments(terms.mean(axis=0))
        ok = var > np.finfo(float).eps
        point = np.divide(numerators, var, out=np.zeros_like(numerators), where=ok)
        r_var, r_num = _resampled_moments(terms, self.counts, _varies(A, B, self.drawn))
        del terms
        r_s1, r_st, _ = _resampled_ratios(r_var, r_num, D, [])
        weight = std**2  # back to the output's units: V_i(t) = std(t)^2 x standardised numerator
        self._point += np.append(numerators @ weight, var @ weight)
        self._resampled += np.concatenate([r_num @ weight, (r_var @ weight)[:, None]], axis=1)
        out["S1"][varying] = point[:D].T
        out["S1_conf"][varying] = self.z * r_s1.std(axis=0, ddof=1).T
        out["ST"][varying] = point[D:].T
        out["ST_conf"][varying] = self.z * r_st.std(axis=0, ddof=1).T
        out["variance"][varying] = var * weight

    def aggregated(self) -> pd.DataFrame:
        """The variance-weighted indices over every time added so far (Gamboa et al. 2014).

        Returns
        -------
        DataFrame
            ``parameter``, ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` [1]; NaN when the output was
            constant at every time.
        """
        D = self.D
        with np.errstate(invalid="ignore", divide="ignore"):
            point = self._point[: 2 * D] / self._point[-1]
            resampled = self._resampled[:, : 2 * D] / self._resampled[:, -1:]
        conf = self.z * resampled.std(axis=0, ddof=1)
        if self._point[-1] <= 0.0:
            point, conf = np.full(2 * D, np.nan), np.full(2 * D, np.nan)
        return pd.DataFrame(
            {
                "parameter": self.names,
                "S1": point[:D],
                "S1_conf": conf[:D],
                "ST": point[D:],
                "ST_conf": conf[D:],
            }
        )


def series_sobol_indices(problem, Y, *, second_order=True, num_resamples=1000, conf_level=0.95, seed=1):
    """Per-time and aggregated S1, ST of an output held whole in memory (:class:`SeriesIndices`).

    Parameters
    ----------
    Y : array_like, shape (n_samples, T)

    Returns
    -------
    per_time : dict of ndarray
        As :meth:`SeriesIndices.add`.
    aggregated : DataFrame
        As :meth:`SeriesIndices.aggregated`.
    """
    Y = np.asarray(Y, dtype=float)
    indices = SeriesIndices(
        problem,
        Y.shape[0],
        second_order=second_order,
        num_resamples=num_resamples,
        conf_level=conf_level,
        seed=seed,
    )
    return indices.add(Y), indices.aggregated()
