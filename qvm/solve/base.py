"""The contract every method of :data:`qvm.solve.METHODS` keeps.

A runner takes one :class:`Problem`, already checked by the front end
(:func:`qvm.solve.simulate`), and returns ``(states, metrics, info)``:

states : ndarray, shape (n_runs, n_out, 4) or None
    (z_u, z_s, v_u, v_s) at every ``decimate``-th sample; None when ``keep_states`` is False.
metrics : dict of str to ndarray, shape (n_runs,)
    The metrics of :mod:`qvm.measures.outputs` from every full-rate sample, in the order of
    ``METRIC_NAMES``, then ``RIDE_METRIC_NAMES`` when ``comfort`` is set.
info : dict
    Solver details for :attr:`qvm.solve.SimulationResult.info` (e.g. ``substeps``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from qvm.measures import outputs
from qvm.road import Road
from qvm.vehicle.model import N_STATES, ForceModel

__all__ = ["Problem", "Allocation", "allocate", "compiled_output"]


class Problem(NamedTuple):
    """One batch on one road, as handed to a runner.

    Attributes
    ----------
    params : ndarray, shape (n_runs, 5)
        Parameter sets, columns ordered as PARAMETER_NAMES.
    forces : ForceModel
        The force laws of suspension and tyre.
    road : Road
    speed_kmh : float or None
        [km/h]
    dt : float
        Step of the full-rate grid. [s]
    timepts : ndarray, shape (n_steps + 1,)
        Full-rate time grid, 0, dt, ..., duration. [s]
    z_r : ndarray, shape (n_steps + 1,)
        Road height at ``timepts``. [m]
    x0 : ndarray, shape (n_runs, 4)
        Initial state (z_u, z_s, v_u, v_s). [m, m, m/s, m/s]
    keep_states : bool
    decimate : int
        Keep every ``decimate``-th sample of the states.
    substeps : int or None
        RK4 steps per dt where RK4 runs; None: from each run's fastest mode.
    road_input : {"continuous", "sampled"}
        The road the solve_ivp methods integrate.
    rtol, atol : float
        Tolerances of the solve_ivp methods.
    settle : float
        Start of the stationary measures. [s]
    settle_start : int
        Index of the first full-rate sample at t >= ``settle``
        (:func:`qvm.measures.comfort.settle_start`).
    comfort : bool
        Also compute the ride metrics (ISO 2631-1 comfort, RMS tyre force, DLC, RMS travel).
    """

    params: np.ndarray
    forces: ForceModel
    road: Road
    speed_kmh: float | None
    dt: float
    timepts: np.ndarray
    z_r: np.ndarray
    x0: np.ndarray
    keep_states: bool
    decimate: int
    substeps: int | None
    road_input: str
    rtol: float
    atol: float
    settle: float
    settle_start: int
    comfort: bool


class Allocation(NamedTuple):
    """The arrays a compiled runner writes, and the ride metrics' filter and window.

    Attributes
    ----------
    states : ndarray, shape (n_runs, n_out, 4), or (n_runs, 0, 4) when no states are kept
    metric_array : ndarray, shape (n_runs, N_METRICS)
    ride_array : ndarray, shape (n_runs, N_RIDE_METRICS), or (n_runs, 0) without ``comfort``
    sos : ndarray, shape (n_sections, 6)
        Wk sections at the run's dt (:func:`qvm.measures.comfort.wk_sos`); no rows without ``comfort``.
    n_window : int
        Samples of the MTVV window; 0 without ``comfort``.
    """

    states: np.ndarray
    metric_array: np.ndarray
    ride_array: np.ndarray
    sos: np.ndarray
    n_window: int


def allocate(problem: Problem) -> Allocation:
    """The arrays a compiled runner writes: states, metrics and ride metrics."""
    n_runs = problem.params.shape[0]
    n_out = (problem.z_r.size - 1) // problem.decimate + 1
    states = np.empty((n_runs, n_out if problem.keep_states else 0, N_STATES))
    sos, n_window, n_ride = outputs.ride_accumulator(problem.comfort, problem.dt)
    return Allocation(
        states, np.empty((n_runs, outputs.N_METRICS)), np.empty((n_runs, n_ride)), sos, n_window
    )


def compiled_output(problem: Problem, arrays: Allocation):
    """(states, metrics) of the runner contract from the arrays of :func:`allocate`."""
    metrics = {name: arrays.metric_array[:, i] for i, name in enumerate(outputs.ACCUMULATED_METRIC_NAMES)}
    metrics |= outputs.derived_metrics(problem.params, metrics)
    if problem.comfort:
        metrics |= {name: arrays.ride_array[:, i] for i, name in enumerate(outputs.RIDE_METRIC_NAMES)}
    return (arrays.states if problem.keep_states else None), metrics
