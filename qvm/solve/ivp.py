"""Front end of the solver: :func:`simulate`, the :data:`METHODS` table and the input checks.

Every method is a runner of :data:`METHODS` keeping the contract of :mod:`qvm.solve.base`;
:func:`simulate` checks the inputs once, resolves ``"auto"``, builds the :class:`Problem`
and wraps what the runner returns in a :class:`SimulationResult`.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from qvm.measures.columns import METRIC_NAMES
from qvm.measures.comfort import MTVV_WINDOW, settle_start, wk_sos
from qvm.road import Road
from qvm.solve import events, exact, reference
from qvm.solve.base import Problem
from qvm.solve.result import SimulationResult
from qvm.vehicle.model import N_STATES, check_time_step, force_model
from qvm.vehicle.parameters import PARAMETER_NAMES, VehicleSpec, as_batch

__all__ = ["AUTO", "METHODS", "simulate", "time_grid"]

# the solve_ivp methods offered, each a runner of METHODS
_SOLVE_IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
METHODS = {
    "exact": exact.run,
    "events": events.run,
    "rk4": reference.run_rk4,
    **{name: partial(reference.run_solve_ivp, name) for name in _SOLVE_IVP_METHODS},
}
# not a runner: picks "exact" for the linear model (or the lift-off tyre alone), else "events"
AUTO = "auto"
# a duration that is not a whole number of steps within this relative slack is refused
_GRID_RTOL = 1e-9
_ROAD_INPUTS = ("continuous", "sampled")


def simulate(
    params,
    road: Road,
    speed_kmh=None,
    *,
    dt=1e-3,
    duration=12.0,
    method=AUTO,
    keep_states=True,
    decimate=1,
    tire="linear",
    suspension=None,
    substeps=None,
    initial_state=None,
    road_input="continuous",
    rtol=1e-10,
    atol=1e-13,
    settle=0.0,
    comfort=False,
) -> SimulationResult:
    """Simulate every parameter set of a batch over one road.

    Parameters
    ----------
    params : Vehicle or array_like, shape (n_runs, 5)
    road : Road
    speed_kmh : float, optional
        Vehicle speed; needed for roads defined in space. [km/h]
    dt : float
        Step of the full-rate grid. [s]
    duration : float
        Simulated window, a whole number of steps. [s]
    method : str
        ``"auto"`` or a key of :data:`METHODS` (see :mod:`qvm.solve`); ``"auto"`` takes
        ``"exact"`` for the linear model and ``"events"`` for a nonlinear one.
    keep_states : bool
        False returns metrics only, without holding any time series.
    decimate : int
        Keep every ``decimate``-th sample of the states (metrics still use every sample).
    tire : {"linear", "liftoff"}
        Tyre contact: the paper's linear tyre, or one that only pushes and lets the wheel fly.
    suspension : Suspension, optional
        Nonlinear damper and end stops; default that of ``params`` when it is a VehicleSpec,
        else the paper's linear suspension.
    substeps : int, optional
        RK4 steps per dt of the events method (and of the lift-off switching steps); default
        from each run's fastest mode (:data:`qvm.solve.events.OMEGA_H_MAX`).
    initial_state : array_like, shape (4,) or (n_runs, 4), optional
        (z_u, z_s, v_u, v_s) at t = 0; default static equilibrium on the road's first height.
    road_input : {"continuous", "sampled"}
        For the solve_ivp methods: the road function itself, or the piecewise-linear road
        through the samples that the exact method integrates.
    rtol, atol : float
        Tolerances of the solve_ivp methods.
    settle : float
        Settling time: the stationary measures (the RMS metrics, a_w, crest factor, DLC; see
        :data:`qvm.measures.columns.STATIONARY_METRIC_NAMES`) use the samples at t >= settle, the
        transients (peaks, minimum tyre force, contact loss, VDV, MTVV) the whole run. Default 0:
        every metric over the whole run. On a random road the vehicle starts at rest; see
        :func:`qvm.measures.spectral.settling_time`. [s]
    comfort : bool
        Also compute the ride metrics (:data:`qvm.measures.columns.RIDE_METRIC_UNITS`: ISO 2631-1 a_w,
        VDV, MTVV, crest factor; RMS tyre force, DLC, RMS travel) in the loop, from the
        full-rate states of every method. Opt-in: the Wk filter about doubles the cost per step
        of the linear exact path (x 1.5 with the lift-off tyre; benchmarks/bench_solver.py,
        section 6). Needs dt < 5 ms (the Wk band limit) and a run of at least the 1 s MTVV
        window.

    Returns
    -------
    SimulationResult
    """
    _check_method_name(method)
    if suspension is None and isinstance(params, VehicleSpec):
        suspension = params.suspension
    laws = force_model(suspension, tire)
    method = _resolve_method(method, laws, tire)
    options = dict(keep_states=keep_states, decimate=decimate, substeps=substeps, road_input=road_input)
    problem = _problem(
        params, road, speed_kmh, laws, dt, duration, initial_state, rtol=rtol, atol=atol, **options
    )
    problem = _with_ride_options(problem, settle, comfort)
    states, metric_values, info = METHODS[method](problem)
    # the core metrics show any divergence; a crest factor is NaN on a road without input
    _check_finite(np.column_stack([metric_values[name] for name in METRIC_NAMES]), problem.params, method)
    return SimulationResult(
        params=problem.params,
        timepts=problem.timepts[:: problem.decimate],
        road=problem.z_r[:: problem.decimate],
        states=states,
        metrics=metric_values,
        dt=problem.dt,
        speed_kmh=problem.speed_kmh,
        method=method,
        forces=None if laws.is_linear else laws,
        info=info,
        settle=problem.settle,
    )


def _problem(
    params,
    road,
    speed_kmh,
    laws,
    dt,
    duration,
    initial_state,
    *,
    keep_states,
    decimate,
    substeps,
    road_input,
    rtol,
    atol,
):
    """The checked :class:`Problem`: options, time grid, time step, road samples, x0."""
    decimate = _check_whole("decimate", decimate)
    substeps = None if substeps is None else _check_whole("substeps", substeps)
    if road_input not in _ROAD_INPUTS:
        raise ValueError(f"'road_input' must be 'continuous' or 'sampled'; got {road_input!r}")
    p = as_batch(params)
    t = time_grid(dt, duration)
    check_time_step(p, dt)
    u = np.ascontiguousarray(road.elevation(t, speed_kmh), dtype=float)
    return Problem(
        params=p,
        forces=laws,
        road=road,
        speed_kmh=None if speed_kmh is None else float(speed_kmh),
        dt=float(dt),
        timepts=t,
        z_r=u,
        x0=_initial_state(initial_state, p, u),
        keep_states=bool(keep_states),
        decimate=decimate,
        substeps=substeps,
        road_input=road_input,
        rtol=rtol,
        atol=atol,
        settle=0.0,
        settle_start=0,
        comfort=False,
    )


def _with_ride_options(problem, settle, comfort):
    """The problem with its settling time and ride metrics, checked against its grid."""
    n_samples = problem.timepts.size
    try:
        start = settle_start(settle, problem.dt, n_samples)
    except (TypeError, ValueError):
        raise ValueError(
            f"'settle' must be a time in [0, duration] = [0, {problem.timepts[-1]:g}] s; got {settle!r}"
        ) from None
    if comfort:
        wk_sos(problem.dt)  # refuses a step too coarse for the Wk band limit
        if n_samples < round(MTVV_WINDOW / problem.dt):
            raise ValueError(
                f"comfort=True needs a run of at least the {MTVV_WINDOW:g} s MTVV window; "
                f"got duration = {problem.timepts[-1]:g} s"
            )
    return problem._replace(settle=float(settle), settle_start=start, comfort=bool(comfort))


def time_grid(dt, duration):
    """Full-rate time grid 0, dt, ..., duration.

    Returns
    -------
    ndarray, shape (n_steps + 1,)
    """
    for key, value in (("dt", dt), ("duration", duration)):
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"'{key}' must be positive and finite; got {value!r} s")
    n_steps = int(round(duration / dt))
    if n_steps < 1 or abs(n_steps * dt - duration) > _GRID_RTOL * duration:
        raise ValueError(f"'duration' = {duration} s must be a whole number of steps of dt = {dt} s")
    return np.arange(n_steps + 1) * dt


def _check_method_name(method):
    if method != AUTO and method not in METHODS:
        raise ValueError(f"unknown method {method!r}; valid: {[AUTO, *METHODS]}")


def _resolve_method(method, laws, tire):
    """The method that runs: ``"auto"`` resolved, refused where it cannot integrate the laws."""
    piecewise_linear = laws.liftoff and laws._replace(liftoff=False).is_linear  # linear in contact
    if method == AUTO:
        return "exact" if (laws.is_linear or piecewise_linear) else "events"
    if (
        method == "rk4"
        and not laws.is_linear
        or method == "exact"
        and not (laws.is_linear or piecewise_linear)
    ):
        raise ValueError(
            f"method {method!r} integrates the linear model only (exact: also with the lift-off tyre); "
            f"the {tire} tyre with this suspension needs method='events' (or 'auto') or a solve_ivp method"
        )
    return method


def _check_whole(key, value):
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f"'{key}' must be a whole number >= 1; got {value!r}")
    return int(value)


def _initial_state(initial_state, p, u):
    """x0 of every run, shape (n_runs, 4): static equilibrium on u[0] unless given."""
    if initial_state is None:
        x0 = np.zeros((p.shape[0], N_STATES))
        x0[:, :2] = u[0]  # static equilibrium on the road's starting height
        return x0
    x0 = np.ascontiguousarray(np.broadcast_to(np.asarray(initial_state, dtype=float), (p.shape[0], N_STATES)))
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"'initial_state' must be finite; got {initial_state!r}")
    return x0


def _check_finite(metric_array, p, method):
    bad = np.flatnonzero(~np.all(np.isfinite(metric_array), axis=1))
    if bad.size:
        i = int(bad[0])
        names = ", ".join(f"{n}={v:g}" for n, v in zip(PARAMETER_NAMES, p[i], strict=True))
        raise FloatingPointError(
            f"the {method} solution of parameter set {i} ({names}) is not finite; "
            f"{bad.size} of {p.shape[0]} runs diverged"
        )
