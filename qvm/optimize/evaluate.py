"""The two evaluation routes of a design problem, over a whole population at once.

``spectral``
    :func:`qvm.measures.spectral.stationary_rms` of every candidate at every speed: the linear
    model's stationary RMS responses on the ISO 8608 spectrum, exact up to quadrature, the same
    numbers ``qvm ride`` prints.
``time-domain``
    :func:`qvm.solve.simulate` with the population as one batch per speed (metrics only), on
    the problem's road: the paper's bumps, a profile, or one generated ISO 8608 road shared by
    every candidate and every generation (common random numbers); the in-loop ride metrics
    when a ride metric is asked, after the problem's settling time on a random road.

In robust mode every candidate is expanded over the fixed tolerance sample
(:mod:`qvm.optimize.robust`) and each metric becomes mean + k std over it. The speeds then
combine by the problem's aggregate (worst case: the largest value).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qvm.measures.spectral import stationary_rms
from qvm.optimize import robust as robust_mode
from qvm.optimize.problem import DesignProblem

__all__ = ["Evaluation", "Evaluator", "metric_values"]


def metric_values(problem: DesignProblem, params: np.ndarray, *, road=None, settle=None) -> dict:
    """Every metric of the problem for parameter sets at each speed.

    Parameters
    ----------
    problem : DesignProblem
    params : ndarray, shape (n_runs, 5)
    road, settle : optional
        The time-domain road and settling time, when the caller holds them already.

    Returns
    -------
    dict of str to ndarray, shape (n_speeds, n_runs)
        In the metrics' SI units.
    """
    params = np.atleast_2d(np.asarray(params, dtype=float))
    out = {name: np.empty((len(problem.speeds_kmh), params.shape[0])) for name in problem.metrics}
    if problem.route == "spectral":
        for i, speed in enumerate(problem.speeds_kmh):
            values = stationary_rms(params, problem.spectrum, speed)
            for name in out:
                out[name][i] = values[name]
        return out
    from qvm.solve import simulate  # numba: only for the time-domain route

    road = problem.time_domain_road() if road is None else road
    settle = problem.settle() if settle is None else settle
    for i, speed in enumerate(problem.speeds_kmh):
        result = simulate(
            params,
            road,
            speed,
            dt=problem.dt,
            duration=problem.run_duration(speed),
            tire=problem.tire,
            suspension=problem.spec.suspension,
            keep_states=False,
            comfort=problem.comfort,
            settle=settle,
        )
        for name in out:
            out[name][i] = result.metrics[name]
    return out


@dataclass
class Evaluation:
    """What the optimiser sees of a population.

    Attributes
    ----------
    metrics : dict of str to ndarray, shape (n,)
        Each metric of the problem after the robust statistic and the aggregate over speeds.
    probabilities : dict of str to ndarray, shape (n,)
        P(metric > limit) of each reliability constraint (its text as key), worst over speeds.
    per_speed : dict of str to ndarray, shape (n_speeds, n)
        The metrics before the aggregate over speeds.
    """

    metrics: dict
    probabilities: dict
    per_speed: dict

    def objectives(self, problem: DesignProblem) -> np.ndarray:
        """F, shape (n, n_objectives)."""
        return np.column_stack([self.metrics[m] for m in problem.objectives])

    def constraint_values(self, problem: DesignProblem) -> np.ndarray:
        """G <= 0 when feasible, shape (n, n_constraints): metric / limit - 1, or P - p."""
        columns = [self.metrics[c.metric] / c.limit - 1.0 for c in problem.upper_bounds]
        columns += [self.probabilities[c.text] - c.probability for c in problem.reliability]
        return (
            np.column_stack(columns) if columns else np.zeros((len(self.metrics[problem.objectives[0]]), 0))
        )

    def feasible(self, problem: DesignProblem) -> np.ndarray:
        return np.all(self.constraint_values(problem) <= 0.0, axis=1)


class Evaluator:
    """Evaluates populations of one problem and counts the candidates evaluated.

    Holds what every population shares: the time-domain road and settling time, and in robust
    mode the tolerance sample.
    """

    def __init__(self, problem: DesignProblem):
        self.problem = problem
        self.evaluations = 0
        self.runs = 0  # solver runs or spectral evaluations: candidates x samples x speeds
        time_domain = problem.route == "time-domain"
        self._road = problem.time_domain_road() if time_domain else None
        self._settle = problem.settle() if time_domain else None
        self.deviations = (
            None
            if problem.robust is None
            else robust_mode.tolerance_sample(problem.spec, problem.robust_samples, problem.seed)
        )

    def __call__(self, X) -> Evaluation:
        """Evaluate design points X, shape (n, n_vary) [the variables' SI units]."""
        p = self.problem
        X = np.atleast_2d(np.asarray(X, dtype=float))
        params = p.full_params(X)
        n = params.shape[0]
        probabilities = {}
        if self.deviations is None:
            per_speed = metric_values(p, params, road=self._road, settle=self._settle)
        else:
            n_s = self.deviations.shape[0]
            raw = metric_values(
                p, robust_mode.expand(params, self.deviations), road=self._road, settle=self._settle
            )
            raw = {name: v.reshape(len(p.speeds_kmh), n, n_s) for name, v in raw.items()}
            per_speed = {name: robust_mode.robust_statistic(v, p.robust) for name, v in raw.items()}
            for c in p.reliability:
                prob = robust_mode.exceedance_probability(raw[c.metric], c.limit)
                probabilities[c.text] = prob.max(axis=0)
        combine = np.max if p.aggregate == "worst" else np.mean
        metrics = {name: combine(v, axis=0) for name, v in per_speed.items()}
        self.evaluations += n
        self.runs += n * len(p.speeds_kmh) * (1 if self.deviations is None else self.deviations.shape[0])
        return Evaluation(metrics, probabilities, per_speed)
