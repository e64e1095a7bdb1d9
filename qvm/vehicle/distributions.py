"""Distributions of the parameters (the vehicle file's ``distributions``) and of the outputs.

Inputs. A parameter of a Sobol study is uniform on its range unless the vehicle file gives it a
distribution; the four kinds, their keys in the vehicle file (SI units of the parameter) and
SALib's equivalent (``problem["dists"]`` and that parameter's row of ``problem["bounds"]``,
interpreted by ``SALib.util._nonuniform_scale_samples``):

=========  ====================================  ===================================
dist       keys                                  SALib dist, bounds
=========  ====================================  ===================================
uniform    none (the parameter's range)          ``unif``, [lower, upper]
norm       mean, std                             ``norm``, [mean, std]
truncnorm  mean, std, lower, upper               ``truncnorm``, [lower, upper, mean, std]
lognorm    median, std_ln                        ``lognorm``, [ln(median), std_ln]
=========  ====================================  ===================================

``truncnorm`` is the normal of ``mean`` and ``std`` (of the untruncated normal, as scipy's and
SALib's ``truncnorm``) cut to [lower, upper]; ``lognorm`` is exp(N(mu, std_ln)) with mu =
ln(median): ``std_ln`` is the standard deviation of ln(value) [1], the "log standard deviation"
of reliability engineering, and ``median`` the value in the parameter's unit, so nothing is the
logarithm of a dimensional number in the file. The design maps the unit-hypercube points u of
SALib's Sobol' sampler through each parameter's inverse CDF (:meth:`Distribution.ppf`), as SALib
does with ``dists``.

Outputs. :func:`output_distribution` summarises a metric over the i.i.d.-like part of a Saltelli
design (its A and B rows): mean, standard deviation, quantiles, and the probability of exceeding
thresholds with Wilson's score interval (Wilson 1927; Brown, Cai & DasGupta 2001 recommend it over
the Wald interval for the small and large probabilities a tolerance study produces).

References
----------
.. [1] Wilson, E. B. (1927). Probable inference, the law of succession, and statistical
   inference. Journal of the American Statistical Association 22, 209-212.
.. [2] Brown, L. D., Cai, T. T., DasGupta, A. (2001). Interval estimation for a binomial
   proportion. Statistical Science 16, 101-133.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist

import numpy as np

__all__ = [
    "DISTRIBUTION_KEYS",
    "QUANTILES",
    "Distribution",
    "output_distribution",
    "quantile_columns",
    "wilson_interval",
]

# the keys of each kind in the vehicle file, in SALib's order of that kind's bounds row
DISTRIBUTION_KEYS = {
    "uniform": ("lower", "upper"),  # from the parameter's range, not written in the file
    "norm": ("mean", "std"),
    "truncnorm": ("lower", "upper", "mean", "std"),
    "lognorm": ("median", "std_ln"),
}
SALIB_NAMES = {"uniform": "unif", "norm": "norm", "truncnorm": "truncnorm", "lognorm": "lognorm"}
QUANTILES = (0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99)


@dataclass(frozen=True)
class Distribution:
    """The distribution of one parameter over a Sobol study.

    Attributes
    ----------
    dist : str
        ``uniform``, ``norm``, ``truncnorm`` or ``lognorm``.
    values : dict of str to float
        The keys of :data:`DISTRIBUTION_KEYS` for ``dist`` [the parameter's unit; ``std_ln`` 1].
    """

    dist: str
    values: dict

    def __post_init__(self):
        if self.dist not in DISTRIBUTION_KEYS:
            raise ValueError(f"unknown distribution '{self.dist}'; expected one of {list(DISTRIBUTION_KEYS)}")
        if set(self.values) != set(DISTRIBUTION_KEYS[self.dist]):
            raise ValueError(f"a {self.dist} distribution takes {list(DISTRIBUTION_KEYS[self.dist])}")

    @classmethod
    def uniform(cls, lower: float, upper: float) -> Distribution:
        return cls("uniform", {"lower": float(lower), "upper": float(upper)})

    @classmethod
    def from_salib(cls, dist: str, bounds) -> Distribution:
        """The distribution SALib means by ``dist`` and its ``bounds`` row (:attr:`salib` undone)."""
        kind = {salib: ours for ours, salib in SALIB_NAMES.items()}.get(dist)
        if kind is None:
            raise ValueError(f"SALib distribution '{dist}' is not one of qvm's {list(SALIB_NAMES.values())}")
        values = [float(b) for b in bounds]
        if kind == "lognorm":
            return cls(kind, {"median": math.exp(values[0]), "std_ln": values[1]})
        return cls(kind, dict(zip(DISTRIBUTION_KEYS[kind], values, strict=True)))

    @property
    def salib(self) -> tuple[str, list[float]]:
        """SALib's ``dists`` entry and ``bounds`` row of this distribution."""
        v = self.values
        if self.dist == "lognorm":
            return "lognorm", [math.log(v["median"]), v["std_ln"]]
        return SALIB_NAMES[self.dist], [float(v[key]) for key in DISTRIBUTION_KEYS[self.dist]]

    def frozen(self):
        """The scipy.stats frozen distribution."""
        from scipy import stats  # scipy.stats is slow to import: on use

        v = self.values
        if self.dist == "uniform":
            return stats.uniform(loc=v["lower"], scale=v["upper"] - v["lower"])
        if self.dist == "norm":
            return stats.norm(loc=v["mean"], scale=v["std"])
        if self.dist == "truncnorm":
            a, b = ((v[k] - v["mean"]) / v["std"] for k in ("lower", "upper"))
            return stats.truncnorm(a, b, loc=v["mean"], scale=v["std"])
        return stats.lognorm(s=v["std_ln"], scale=v["median"])

    def ppf(self, u) -> np.ndarray:
        """The inverse CDF at ``u`` in (0, 1): SALib's transform of a design column.

        Uniform as SALib scales it (u (upper - lower) + lower, so an all-uniform design is the
        one SALib returns); the others through scipy.stats as SALib calls it.
        """
        u = np.asarray(u, dtype=float)
        v = self.values
        if self.dist == "uniform":
            return u * (v["upper"] - v["lower"]) + v["lower"]
        if self.dist == "lognorm":
            from scipy import stats  # scipy.stats: 1 s to import, only for these distributions

            return np.exp(stats.norm.ppf(u, loc=math.log(v["median"]), scale=v["std_ln"]))
        return self.frozen().ppf(u)

    def support(self) -> tuple[float, float]:
        """Smallest and largest value the distribution takes [the parameter's unit]."""
        v = self.values
        if self.dist in ("uniform", "truncnorm"):
            return v["lower"], v["upper"]
        return (-math.inf if self.dist == "norm" else 0.0), math.inf

    def describe(self, unit: str) -> str:
        """One line for tables: 'truncnorm(mean 55227, std 920.5, [52466, 57988]) N/m'."""
        v = self.values
        if self.dist == "uniform":
            return f"uniform on [{v['lower']:g}, {v['upper']:g}] {unit}"
        if self.dist == "norm":
            return f"normal, mean {v['mean']:g}, std {v['std']:g} {unit}"
        if self.dist == "truncnorm":
            return (
                f"normal, mean {v['mean']:g}, std {v['std']:g}, truncated to "
                f"[{v['lower']:g}, {v['upper']:g}] {unit}"
            )
        return f"lognormal, median {v['median']:g} {unit}, std of ln {v['std_ln']:g}"


def wilson_interval(successes, n, conf_level=0.95) -> tuple[np.ndarray, np.ndarray]:
    """Wilson's score interval of a binomial proportion (Wilson 1927), vectorised.

    Returns
    -------
    lower, upper : ndarray
        Limits of the two-sided interval at ``conf_level``, within [0, 1].
    """
    k, n = np.asarray(successes, dtype=float), np.asarray(n, dtype=float)
    z = NormalDist().inv_cdf(0.5 + conf_level / 2)
    p = k / n
    centre = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z / (1 + z**2 / n) * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))
    return np.clip(centre - half, 0.0, 1.0), np.clip(centre + half, 0.0, 1.0)


def output_distribution(y, thresholds=(), conf_level=0.95) -> dict:
    """Mean, standard deviation (ddof 1), :data:`QUANTILES` and exceedance probabilities of ``y``.

    Parameters
    ----------
    y : array_like
        Draws of one output [its unit]; quantiles by numpy's default (linear) rule.
    thresholds : sequence of float
        For each, P(y > threshold) and its Wilson interval at ``conf_level``.

    Returns
    -------
    dict
        ``n``, ``mean``, ``std``, ``q01`` ... ``q99`` and ``exceedance``: a list of
        ``{threshold, P, P_lower, P_upper}``.
    """
    y = np.asarray(y, dtype=float)
    out = {"n": int(y.size), "mean": float(y.mean()), "std": float(y.std(ddof=1))}
    for q, value in zip(QUANTILES, np.quantile(y, QUANTILES), strict=True):
        out[f"q{round(100 * q):02d}"] = float(value)
    exceedance = []
    for threshold in thresholds:
        k = int(np.count_nonzero(y > threshold))
        lower, upper = wilson_interval(k, y.size, conf_level)
        exceedance.append(
            {"threshold": float(threshold), "P": k / y.size, "P_lower": float(lower), "P_upper": float(upper)}
        )
    out["exceedance"] = exceedance
    return out


def quantile_columns() -> list[str]:
    """``q01``, ``q05``, ... of :data:`QUANTILES`."""
    return [f"q{round(100 * q):02d}" for q in QUANTILES]
