"""Screening by Morris elementary effects (SALib): which parameters matter, for a few hundred runs.

Morris' design (``SALib.sample.morris.sample``) is r trajectories through a grid of p levels in
the unit hypercube of the ranges, each moving one parameter at a time by Delta = p / (2 (p - 1))
of its range: r (D + 1) runs. An elementary effect of parameter i is the output's change over
one such step divided by Delta, so it is in the output's unit, per full range of parameter i.
``SALib.analyze.morris.analyze`` gives, per parameter, the mean effect mu, the mean absolute
effect mu* (Campolongo et al. 2007: the screening measure, blind to effects of opposite signs
cancelling), the standard deviation sigma of the effects (nonlinearity or interactions) and a
bootstrap interval of mu*. Both are SALib's, called as they are; this module adds the checks,
the study stage (:func:`run_morris`) and the rows the summary and the figure read.

For y = sum a_i x_i every effect of x_i is a_i (upper_i - lower_i): mu_i = mu*_i equal that and
sigma_i = 0; ``tests/test_morris.py`` checks this and a term with a known sigma.
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import pandas as pd

from qvm.measures.columns import ALL_METRIC_UNITS, tire_order
from qvm.road import CosineBumps, driven_past_end, road_from_config
from qvm.sensitivity.sobol import problem_from_spec
from qvm.store import write_table
from qvm.vehicle.parameters import PARAMETER_NAMES, load_vehicle

__all__ = [
    "MORRIS_COLUMNS",
    "PER_METRIC_UNIT",
    "n_morris_runs",
    "morris_design",
    "morris_indices",
    "run_morris",
    "morris_rankings",
]

MORRIS_COLUMNS = ["mu", "mu_star", "mu_star_conf", "sigma"]
# the field unit of the Morris columns: each row is in its metric's unit, which the table's schema
# metadata ``metric_units`` (JSON, metric to unit) gives
PER_METRIC_UNIT = "unit of metric (schema metadata metric_units)"
MIN_TRAJECTORIES = 2  # sigma is a sample standard deviation (ddof 1) over the trajectories


def n_morris_runs(trajectories: int, num_vars: int) -> int:
    """Model runs of a Morris design: r (D + 1)."""
    return trajectories * (num_vars + 1)


def morris_design(problem: dict, trajectories: int, *, levels: int = 4, seed=None) -> np.ndarray:
    """Morris' trajectory design (``SALib.sample.morris.sample``, no trajectory optimisation).

    Parameters
    ----------
    problem : dict
        SALib problem (uniform on each range).
    trajectories : int
        r, at least 2.
    levels : int
        Grid levels p, even.
    seed : int, optional

    Returns
    -------
    ndarray, shape (r (D + 1), D)
        In the parameters' units, trajectory after trajectory.
    """
    if int(trajectories) != trajectories or trajectories < MIN_TRAJECTORIES:
        raise ValueError(f"Morris needs at least {MIN_TRAJECTORIES} trajectories; got {trajectories}")
    if int(levels) != levels or levels < 2 or levels % 2:
        raise ValueError(f"Morris grid levels must be an even integer >= 2; got {levels}")
    from SALib.sample import morris  # SALib pulls in scipy.stats: import on use

    return morris.sample(problem, int(trajectories), num_levels=int(levels), seed=seed)


def morris_indices(
    problem: dict, X, Y, *, levels: int = 4, num_resamples: int = 1000, conf_level: float = 0.95, seed=1
) -> pd.DataFrame:
    """mu, mu*, its bootstrap half-width and sigma of one output (``SALib.analyze.morris.analyze``).

    Parameters
    ----------
    problem : dict
    X : ndarray, shape (r (D + 1), D)
        The design of :func:`morris_design`.
    Y : ndarray, shape (r (D + 1),)
        Output of every run. [output unit]
    levels : int
        The design's grid levels p (sets the step Delta the effects are divided by).
    num_resamples, conf_level, seed
        Bootstrap of mu*'s interval.

    Returns
    -------
    DataFrame
        ``parameter``, ``mu``, ``mu_star``, ``mu_star_conf`` (half-width), ``sigma``, one row a
        parameter. [output unit, per full range of the parameter]
    """
    from SALib.analyze import morris  # SALib pulls in scipy.stats: import on use

    X, Y = np.asarray(X, dtype=float), np.asarray(Y, dtype=float)
    names = list(problem["names"])
    step = len(names) + 1
    if Y.ndim != 1 or X.shape != (Y.size, len(names)) or Y.size % step or Y.size < MIN_TRAJECTORIES * step:
        raise ValueError(
            f"inputs have shape {X.shape} and outputs {Y.shape}; a Morris design of {len(names)} "
            f"parameters needs r (D + 1) rows (a multiple of {step}, r >= {MIN_TRAJECTORIES}) in both"
        )
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"model output holds {np.count_nonzero(~np.isfinite(Y))} non-finite values")
    result = morris.analyze(
        problem, X, Y, num_resamples=num_resamples, conf_level=conf_level, num_levels=levels, seed=seed
    )
    return pd.DataFrame(
        {"parameter": names, **{key: np.asarray(result[key], float) for key in MORRIS_COLUMNS}}
    )


def _check_duration(road, speeds_kmh, duration) -> None:
    """A bump road must be crossed at the slowest speed, a generated road or a profile not left
    at the fastest (the study config's checks, qvm.study.config, say the same before any job)."""
    if not isinstance(road, CosineBumps):
        fastest = max(speeds_kmh)
        if driven_past_end(road, fastest, duration):
            raise ValueError(
                f"screening.morris.speeds_kmh: at {fastest:g} km/h simulation.duration = {duration} s drives past "
                f"the road's end ({road.length:g} m); expected a road at least {fastest / 3.6 * duration:.6g} m long"
            )
        return
    slowest = min(speeds_kmh)
    needed = road.traverse_time(slowest)
    if duration < needed:
        raise ValueError(
            f"screening.morris.speeds_kmh: at {slowest:g} km/h the road takes {needed:.3g} s, longer "
            f"than simulation.duration = {duration} s; expected speeds that cross it in time"
        )


def run_morris(vehicle_path, road_config: dict, simulation: dict, morris: dict, speeds_kmh, tires, out_path):
    """The screening stage: Morris' design simulated at each speed with each tyre model, analysed.

    One design (``morris["trajectories"]``, ``levels``, ``seed``) for every case, simulated in
    one batch per speed and tyre model over the study's road. Writes ``speed_kmh, tire, metric,
    parameter, mu, mu_star, mu_star_conf, sigma`` for every metric of ``morris["metrics"]``; the
    Morris columns in each metric's unit (:data:`PER_METRIC_UNIT`).
    """
    from qvm.solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    problem = problem_from_spec(spec)
    road = road_from_config(road_config)
    speeds = np.atleast_1d(speeds_kmh).astype(float)
    _check_duration(road, speeds, simulation["duration"])
    X = morris_design(problem, morris["trajectories"], levels=morris["levels"], seed=morris["seed"])
    frames = []
    for tire, speed in itertools.product(tires, speeds):
        result = simulate(
            X,
            road,
            speed,
            dt=simulation["dt"],
            duration=simulation["duration"],
            keep_states=False,
            tire=tire,
            suspension=spec.suspension,
        )
        for metric in morris["metrics"]:
            frame = morris_indices(
                problem,
                X,
                result.metrics[metric],
                levels=morris["levels"],
                num_resamples=morris["bootstrap"],
                conf_level=morris["confidence"],
                seed=morris["seed"],
            )
            frames.append(frame.assign(speed_kmh=speed, tire=tire, metric=metric))
    columns = ["speed_kmh", "tire", "metric", "parameter", *MORRIS_COLUMNS]
    write_table(
        pd.concat(frames, ignore_index=True)[columns],
        out_path,
        units=dict.fromkeys(MORRIS_COLUMNS, PER_METRIC_UNIT),
        metadata={
            "metric_units": json.dumps({m: ALL_METRIC_UNITS[m] for m in morris["metrics"]}),
            "trajectories": morris["trajectories"],
            "levels": morris["levels"],
            "runs_per_case": n_morris_runs(morris["trajectories"], len(PARAMETER_NAMES)),
        },
    )


def morris_rankings(table: pd.DataFrame) -> list[dict]:
    """The summary's rows: per metric, then tyre model and speed, the parameters by mu* descending.

    Returns
    -------
    list of dict
        ``metric``, ``unit`` and ``cases``: each ``tire``, ``speed_kmh`` and ``order``, a list of
        ``parameter``, ``mu_star``, ``mu_star_conf``, ``sigma`` [the metric's unit]; ``order`` is
        empty when every mu* is 0 (the metric does not change over the design).
    """

    rankings = []
    for metric in dict.fromkeys(table["metric"]):
        cases = []
        rows = table[table["metric"] == metric]
        for tire in tire_order(rows["tire"]):
            for speed, case in rows[rows["tire"] == tire].groupby("speed_kmh"):
                case = case.sort_values("mu_star", ascending=False, kind="stable")
                order = case.to_dict("records") if case["mu_star"].max() > 0 else []
                cases.append({"tire": tire, "speed_kmh": float(speed), "order": order})
        rankings.append({"metric": metric, "unit": ALL_METRIC_UNITS[metric], "cases": cases})
    return rankings
