"""Batched simulation of the quarter-vehicle model over one road.

Methods
-------
``exact`` (default)
    The model is linear and time-invariant, so between two road samples it has an exact
    solution once the road is taken linear between samples (first-order hold)::

        x[k+1] = Ad x[k] + G0 z_r[k] + G1 (z_r[k+1] - z_r[k])

    Ad, G0 and G1 come from one matrix exponential of an augmented 6x6 matrix per parameter
    set; the recurrence runs in compiled code, parallel over the batch, and folds the metrics
    in as it goes, so a metrics-only run never holds a time series.
``rk4``
    Classical fixed-step Runge-Kutta on the continuous road, the paper's method.
``RK45``, ``DOP853``, ``Radau``, ... (any :func:`scipy.integrate.solve_ivp` method)
    Adaptive integration, restarted at every road breakpoint and with the step bounded by dt,
    so no bump can be stepped over. With ``road_input="sampled"`` it integrates the same
    piecewise-linear road as the exact method, interval by interval.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from .. import forces, outputs
from ..model import (
    GRAVITY,
    N_STATES,
    SAMPLES_PER_PERIOD,
    ForceModel,
    check_time_step,
    force_model,
    state_matrices,
    static_tire_load,
)
from ..parameters import PARAMETER_NAMES, VehicleSpec, as_batch
from ..road import Road

__all__ = [
    "SimulationResult",
    "check_time_step",
    "SAMPLES_PER_PERIOD",
    "discretize",
    "time_grid",
    "simulate",
    "METHODS",
]

METHODS = ("auto", "exact", "events", "rk4", "RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
IVP_METHODS = METHODS[4:]
# fixed-step RK4 of the events method: substeps are chosen so that omega_max h stays below this
# (omega_max the fastest undamped mode of the batch, stops included); at 0.2 RK4 agrees with
# DOP853 (rtol 1e-10) to ~1e-8 m on the paper's roads, the test bound is 1e-5 m
OMEGA_H_MAX = 0.2
# switching instants are located to this fraction of a step
EVENT_XTOL = 1e-10
EVENT_MAX_ITER = 60
# a duration that is not a whole number of steps within this relative slack is refused
_GRID_RTOL = 1e-9
# Taylor expm: the scaled matrix has 1-norm <= EXPM_THETA; 0.5^19 / 19! ~ 1e-23 remainder
EXPM_THETA = 0.5
EXPM_DEGREE = 18
# runs advanced together by one core; 32 measured fastest on AVX2 (16: +8 %, 64: +15 %)
LANES = 32


@dataclass
class SimulationResult:
    """Result of :func:`simulate` for a batch of parameter sets on one road.

    Attributes
    ----------
    params : ndarray, shape (n_runs, 5)
        Parameter sets, columns ordered as PARAMETER_NAMES.
    timepts : ndarray, shape (n_out,)
        Output times (every ``decimate``-th sample of the full grid). [s]
    road : ndarray, shape (n_out,)
        Road height z_r at the output times. [m]
    states : ndarray, shape (n_runs, n_out, 4) or None
        (z_u, z_s, v_u, v_s) at the output times; None for a metrics-only run.
    metrics : dict of str to ndarray, shape (n_runs,)
        The metrics of :mod:`qvm.outputs`, always from the full-rate solution.
    dt : float
        Step of the full-rate grid. [s]
    speed_kmh : float or None
    method : str
        The method that ran ("exact", "events", "rk4" or a solve_ivp method).
    forces : ForceModel or None
        The force laws (None: the paper's linear model).
    info : dict
        Solver details, e.g. ``substeps`` of the events method.
    """

    params: np.ndarray
    timepts: np.ndarray
    road: np.ndarray
    states: np.ndarray | None
    metrics: dict[str, np.ndarray]
    dt: float
    speed_kmh: float | None
    method: str
    forces: ForceModel | None = None
    info: dict = field(default_factory=dict)

    @property
    def n_runs(self) -> int:
        return self.params.shape[0]

    def channels(self, dtype=np.float64) -> dict[str, np.ndarray]:
        """Every channel of DESIGN.md section 2, arrays of shape (n_runs, n_out).

        ``dtype`` is that of every channel but ``t`` (computed in double precision either way).
        """
        if self.states is None:
            raise ValueError("this run kept no states (keep_states=False); rerun with keep_states=True")
        ch = outputs.channels(self.params, self.timepts, self.road, self.states, self.forces, dtype=dtype)
        del ch["contact"]
        return ch

    def to_frame(self, run: int | None = None):
        """Time series as a long DataFrame (columns of DESIGN.md section 2 plus ``run``)."""
        import pandas as pd

        ch = self.channels()
        runs = range(self.n_runs) if run is None else [run]
        frames = []
        for r in runs:
            frame = pd.DataFrame({name: np.asarray(values[r]) for name, values in ch.items()})
            if run is None:
                frame.insert(0, "run", r)
            frames.append(frame)
        return pd.concat(frames, ignore_index=True)

    def metrics_frame(self):
        """Parameters and metrics, one row a run."""
        import pandas as pd

        frame = pd.DataFrame(self.params, columns=list(PARAMETER_NAMES))
        for name, values in self.metrics.items():
            frame[name] = values
        frame["contact_loss_events"] = frame["contact_loss_events"].astype("int64")
        return frame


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


def _check_finite(metric_array, p, method):
    bad = np.flatnonzero(~np.all(np.isfinite(metric_array), axis=1))
    if bad.size:
        i = int(bad[0])
        names = ", ".join(f"{n}={v:g}" for n, v in zip(PARAMETER_NAMES, p[i], strict=True))
        raise FloatingPointError(
            f"the {method} solution of parameter set {i} ({names}) is not finite; "
            f"{bad.size} of {p.shape[0]} runs diverged"
        )


def discretize(params, dt):
    """Exact first-order-hold discretisation of eq. (14).

    With M = [[A dt, B dt, 0], [0, 0, 1], [0, 0, 0]] (6x6), expm(M) holds Ad in its top-left
    block and G0, G1 in columns 4 and 5.

    Notes
    -----
    M is badly scaled (entries from dt to k_t dt / m_u), so it is first balanced by a diagonal
    similarity D^-1 M D that measures velocities in units of omega = sqrt((k_s + k_t)/m_u);
    its norm is then below 1 and a degree-18 Taylor polynomial with at most a squaring or two
    is exact to rounding (2e-16 relative against 40-digit mpmath, scipy.linalg.expm 5e-16) at
    a twentieth of the cost of scipy's batched expm.

    Returns
    -------
    Ad : ndarray, shape (n_runs, 4, 4)
    G0 : ndarray, shape (n_runs, 4)
    G1 : ndarray, shape (n_runs, 4)
    """
    p = as_batch(params)
    A, B = state_matrices(p)
    k_s, _, k_t, _, m_u = p.T
    return _discretize_matrices(A, B, dt, np.sqrt((k_s + k_t) / m_u))


def _discretize_matrices(A, B, dt, omega):
    """Ad, G0, G1 of x' = A x + B u with u linear over each step; omega balances velocities."""
    n = A.shape[0]
    M = np.zeros((n, 6, 6))
    M[:, :4, :4] = A * dt
    M[:, :4, 4] = B * dt
    M[:, 4, 5] = 1.0
    d = np.ones((n, 6))
    d[:, 2:4] = omega[:, None]
    d[:, 5] = 0.25
    E = np.empty_like(M)
    _expm_taylor(M * d[:, None, :] / d[:, :, None], E)
    E *= d[:, :, None] / d[:, None, :]
    return E[:, :4, :4], E[:, :4, 4], E[:, :4, 5]


@njit(cache=True, inline="always")
def _matmul(a, b, out):
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc


@njit(parallel=True, cache=True)
def _expm_taylor(M, out):
    """expm of every matrix of a stack by scaling and squaring a Taylor polynomial.

    Scaling brings the 1-norm to at most EXPM_THETA, where the degree EXPM_DEGREE remainder
    is below 1e-25.
    """
    n = M.shape[1]
    for r in prange(M.shape[0]):
        X = M[r].copy()
        norm = 0.0
        for j in range(n):
            col = 0.0
            for i in range(n):
                col += abs(X[i, j])
            norm = max(norm, col)
        squarings = 0
        while norm > EXPM_THETA:
            norm *= 0.5
            squarings += 1
        X *= 0.5**squarings
        P = np.eye(n)
        T = np.empty((n, n))
        for k in range(EXPM_DEGREE, 0, -1):  # Horner: P = I + X P / k
            _matmul(X, P, T)
            for i in range(n):
                for j in range(n):
                    P[i, j] = T[i, j] / k + (1.0 if i == j else 0.0)
        for _ in range(squarings):
            _matmul(P, P, T)
            P[:, :] = T
        out[r] = P


def simulate(
    params,
    road: Road,
    speed_kmh=None,
    *,
    dt=1e-3,
    duration=12.0,
    method="auto",
    keep_states=True,
    decimate=1,
    tire="linear",
    suspension=None,
    substeps=None,
    initial_state=None,
    road_input="continuous",
    rtol=1e-10,
    atol=1e-13,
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
        One of :data:`METHODS` (see the module docstring); ``"auto"`` takes ``"exact"`` for
        the linear model and ``"events"`` for a nonlinear one.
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
        from each run's fastest mode (OMEGA_H_MAX).
    initial_state : array_like, shape (4,) or (n_runs, 4), optional
        (z_u, z_s, v_u, v_s) at t = 0; default static equilibrium on the road's first height.
    road_input : {"continuous", "sampled"}
        For the solve_ivp methods: the road function itself, or the piecewise-linear road
        through the samples that the exact method integrates.
    rtol, atol : float
        Tolerances of the solve_ivp methods.

    Returns
    -------
    SimulationResult
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; valid: {list(METHODS)}")
    if suspension is None and isinstance(params, VehicleSpec):
        suspension = params.suspension
    forces = force_model(suspension, tire)
    piecewise_linear = forces.liftoff and force_model(suspension, "linear").is_linear
    if method == "auto":
        method = "exact" if (forces.is_linear or piecewise_linear) else "events"
    if (
        method == "rk4"
        and not forces.is_linear
        or method == "exact"
        and not (forces.is_linear or piecewise_linear)
    ):
        raise ValueError(
            f"method {method!r} integrates the linear model only (exact: also with the lift-off tyre); "
            f"the {tire} tyre with this suspension needs method='events' (or 'auto') or a solve_ivp method"
        )
    if isinstance(decimate, bool) or int(decimate) != decimate or decimate < 1:
        raise ValueError(f"'decimate' must be a whole number >= 1; got {decimate!r}")
    decimate = int(decimate)
    if road_input not in ("continuous", "sampled"):
        raise ValueError(f"'road_input' must be 'continuous' or 'sampled'; got {road_input!r}")
    p = as_batch(params)
    t = time_grid(dt, duration)
    check_time_step(p, dt)
    u = np.ascontiguousarray(road.elevation(t, speed_kmh), dtype=float)
    if initial_state is None:
        x0 = np.zeros((p.shape[0], N_STATES))
        x0[:, :2] = u[0]  # static equilibrium on the road's starting height
    else:
        x0 = np.ascontiguousarray(
            np.broadcast_to(np.asarray(initial_state, dtype=float), (p.shape[0], N_STATES))
        )
        if not np.all(np.isfinite(x0)):
            raise ValueError(f"'initial_state' must be finite; got {initial_state!r}")

    info = {}
    if method in ("exact", "events"):
        sub = _substeps(p, forces, dt, substeps)  # RK4 steps per dt of each run, where RK4 runs
        if method == "events" or forces.liftoff:
            info["substeps"] = int(sub.max())
        simulate_with = _simulate_exact if method == "exact" else _simulate_events
        states, metric_array = simulate_with(p, forces, u, x0, dt, sub, keep_states, decimate)
        _check_finite(metric_array, p, method)
        metric_values = {name: metric_array[:, i] for i, name in enumerate(outputs.METRIC_NAMES)}
    else:
        if method == "rk4":
            full = _simulate_rk4(p, road, speed_kmh, t, x0)
        else:
            full = _simulate_ivp(p, forces, road, speed_kmh, t, u, x0, method, road_input, rtol, atol)
        metric_values = outputs.metrics(p, t, u, full, forces)
        _check_finite(np.column_stack(list(metric_values.values())), p, method)
        states = full[:, ::decimate].copy() if keep_states else None
    return SimulationResult(
        params=p,
        timepts=t[::decimate],
        road=u[::decimate],
        states=states,
        metrics=metric_values,
        dt=float(dt),
        speed_kmh=None if speed_kmh is None else float(speed_kmh),
        method=method,
        forces=None if forces.is_linear else forces,
        info=info,
    )


def _simulate_rk4(p, road, speed_kmh, t, x0):
    """Fixed-step classical RK4 on the continuous road (road evaluated at t, t + h/2, t + h)."""
    A, B = state_matrices(p)
    h = t[1] - t[0]
    u_full = np.ascontiguousarray(road.elevation(t, speed_kmh), dtype=float)
    u_mid = np.ascontiguousarray(road.elevation(t[:-1] + h / 2, speed_kmh), dtype=float)
    out = np.empty((p.shape[0], t.size, N_STATES))
    _rk4_kernel(A, B, u_full, u_mid, float(h), x0, out)
    return out


@njit(cache=True, inline="always")
def _derivative(A, B, x, u, dx):
    for i in range(4):
        dx[i] = A[i, 0] * x[0] + A[i, 1] * x[1] + A[i, 2] * x[2] + A[i, 3] * x[3] + B[i] * u


@njit(parallel=True, cache=True)
def _rk4_kernel(A, B, u_full, u_mid, h, x0, out):
    """RK4 steps of x' = A x + B z_r for every run; out : (n_runs, n_steps + 1, 4), written."""
    n = u_full.shape[0]
    for r in prange(A.shape[0]):
        Ar, Br = A[r], B[r]
        x = x0[r].copy()
        k1, k2, k3, k4, tmp = np.empty(4), np.empty(4), np.empty(4), np.empty(4), np.empty(4)
        out[r, 0] = x
        for k in range(n - 1):
            _derivative(Ar, Br, x, u_full[k], k1)
            tmp[:] = x + 0.5 * h * k1
            _derivative(Ar, Br, tmp, u_mid[k], k2)
            tmp[:] = x + 0.5 * h * k2
            _derivative(Ar, Br, tmp, u_mid[k], k3)
            tmp[:] = x + h * k3
            _derivative(Ar, Br, tmp, u_full[k + 1], k4)
            x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            out[r, k + 1] = x


def _simulate_ivp(p, forces, road, speed_kmh, t, u, x0, method, road_input, rtol, atol):
    """solve_ivp run by run, restarted at each breakpoint, step bounded by dt.

    The right-hand side is the same compiled force law as the events method, so the two
    differ only by their integrators.
    """
    import scipy.integrate  # only the cross-check paths need it; it costs 0.7 s to import

    dt = t[1] - t[0]
    if road_input == "sampled":
        stops = t  # the linear-between-samples road has a kink at every sample

        def z_r(time):
            return np.interp(time, t, u)
    else:
        stops = np.unique(np.concatenate([[t[0]], road.breakpoints(speed_kmh, t[-1]), [t[-1]]]))

        def z_r(time):
            return road.elevation(np.atleast_1d(time), speed_kmh)[0]

    out = np.empty((p.shape[0], t.size, N_STATES))
    run_params = _run_params(p)
    for r in range(p.shape[0]):

        def rhs(time, x, pr=run_params[r]):
            dx = np.empty(4)
            _derivative_nl(
                x,
                z_r(time),
                pr,
                forces.damper_velocity,
                forces.damper_shape,
                forces.stops,
                forces.liftoff,
                dx,
            )
            return dx

        x = x0[r].copy()
        out[r, 0] = x
        for t0, t1 in zip(stops[:-1], stops[1:], strict=True):
            inside = np.flatnonzero((t > t0) & (t <= t1))
            ends_on_grid = inside.size and t[inside[-1]] == t1
            t_eval = t[inside] if ends_on_grid else np.append(t[inside], t1)
            sol = scipy.integrate.solve_ivp(
                rhs, (t0, t1), x, method=method, t_eval=t_eval, rtol=rtol, atol=atol, max_step=dt
            )
            if not sol.success:
                raise RuntimeError(f"solve_ivp ({method}) failed on run {r} in [{t0}, {t1}] s: {sol.message}")
            out[r, inside] = sol.y[:, : inside.size].T
            x = sol.y[:, -1]
    return out


# --- the events method: fixed-step RK4 with located switching instants --------------------


def _run_params(p):
    """k_s, c_d, k_t, m_s, m_u, F_static, 1/m_s, 1/m_u of each run, shape (n_runs, 8)."""
    p = np.atleast_2d(p)
    return np.ascontiguousarray(np.column_stack([p, GRAVITY * (p[:, 3] + p[:, 4]), 1 / p[:, 3], 1 / p[:, 4]]))


def auto_substeps(p, forces: ForceModel, dt) -> np.ndarray:
    """RK4 steps per dt of each run so that omega_max h <= OMEGA_H_MAX.

    Each run gets its own count, so a run's result never depends on the other runs of its
    batch (its Sobol chunk). omega_max bounds the run's fastest undamped mode from above: the
    wheel on its tyre, the spring and the linear part of an engaged stop (a cubic stop
    stiffens further with depth; give ``substeps`` yourself for a very progressive one).

    Returns
    -------
    ndarray of int64, shape (n_runs,)
    """
    k_s, _, k_t, _, m_u = p.T
    stop_k = max(forces.stops[1], forces.stops[4])
    omega_max = np.sqrt((k_s + k_t + stop_k) / m_u)
    return np.maximum(1, np.ceil(omega_max * dt / OMEGA_H_MAX)).astype(np.int64)


def _substeps(p, forces, dt, substeps):
    if substeps is None:
        return auto_substeps(p, forces, dt)
    if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
        raise ValueError(f"'substeps' must be a whole number >= 1; got {substeps!r}")
    return np.full(p.shape[0], int(substeps), dtype=np.int64)


def _simulate_events(p, forces, u, x0, dt, substeps, keep_states, decimate):
    run_params = _run_params(p)
    n_out = (u.size - 1) // decimate + 1
    states = np.empty((p.shape[0], n_out if keep_states else 0, N_STATES))
    metric_array = np.empty((p.shape[0], outputs.N_METRICS))
    _events_kernel(
        run_params,
        forces.damper_velocity,
        forces.damper_shape,
        forces.damper_kinks,
        forces.stops,
        forces.liftoff,
        u,
        x0,
        float(dt),
        substeps,
        decimate,
        states,
        metric_array,
    )
    return (states if keep_states else None), metric_array


@njit(cache=True, inline="always")
def _derivative_nl(x, z_r, pr, nodes_v, nodes_phi, stops, liftoff, dx):
    """x' of the nonlinear model into dx; pr as made by :func:`_run_params`."""
    a_u, a_s = _accelerations(x[0], x[1], x[2], x[3], z_r, pr, nodes_v, nodes_phi, stops, liftoff)
    dx[0] = x[2]
    dx[1] = x[3]
    dx[2] = a_u
    dx[3] = a_s


@njit(cache=True, inline="always")
def _accelerations(z_u, z_s, v_u, v_s, z_r, pr, nodes_v, nodes_phi, stops, liftoff):
    """(a_u, a_s) of the nonlinear model. [m/s^2]"""
    f_susp = forces.suspension_force(z_u - z_s, v_u - v_s, pr[0], pr[1], nodes_v, nodes_phi, stops)
    f_tire = forces.tire_force(pr[5] + pr[2] * (z_r - z_u), liftoff) - pr[5]
    return (f_tire - f_susp) * pr[7], f_susp * pr[6]  # pr[6], pr[7] = 1/m_s, 1/m_u


@njit(cache=True, inline="always")
def _rk4(z_u, z_s, v_u, v_s, s, h, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff):
    """One RK4 step of length h from time s into the road interval (z_r = u0 + slope s)."""
    r0 = u0 + slope * s
    rm = u0 + slope * (s + 0.5 * h)
    r1 = u0 + slope * (s + h)
    a1u, a1s = _accelerations(z_u, z_s, v_u, v_s, r0, pr, nodes_v, nodes_phi, stops, liftoff)
    z2u, z2s, v2u, v2s = z_u + 0.5 * h * v_u, z_s + 0.5 * h * v_s, v_u + 0.5 * h * a1u, v_s + 0.5 * h * a1s
    a2u, a2s = _accelerations(z2u, z2s, v2u, v2s, rm, pr, nodes_v, nodes_phi, stops, liftoff)
    z3u, z3s, v3u, v3s = z_u + 0.5 * h * v2u, z_s + 0.5 * h * v2s, v_u + 0.5 * h * a2u, v_s + 0.5 * h * a2s
    a3u, a3s = _accelerations(z3u, z3s, v3u, v3s, rm, pr, nodes_v, nodes_phi, stops, liftoff)
    z4u, z4s, v4u, v4s = z_u + h * v3u, z_s + h * v3s, v_u + h * a3u, v_s + h * a3s
    a4u, a4s = _accelerations(z4u, z4s, v4u, v4s, r1, pr, nodes_v, nodes_phi, stops, liftoff)
    w = h / 6.0
    return (
        z_u + w * (v_u + 2.0 * v2u + 2.0 * v3u + v4u),
        z_s + w * (v_s + 2.0 * v2s + 2.0 * v3s + v4s),
        v_u + w * (a1u + 2.0 * a2u + 2.0 * a3u + a4u),
        v_s + w * (a1s + 2.0 * a2s + 2.0 * a3s + a4s),
    )


@njit(cache=True, inline="always")
def _switch(i, z_u, z_s, v_u, v_s, z_r, pr, kinks, stops):
    """Switching function i: 0 tyre contact [N], 1 bump stop, 2 rebound stop [m], 3+ damper kinks [m/s]."""
    if i == 0:
        return pr[5] + pr[2] * (z_r - z_u)
    if i == 1:
        return (z_u - z_s) - stops[0]
    if i == 2:
        return (z_s - z_u) - stops[3]
    return (v_u - v_s) - kinks[i - 3]


@njit(cache=True, inline="always")
def _any_switch(active, g, z_u, z_s, v_u, v_s, z_r, pr, kinks, stops):
    """Evaluate the switching functions into g; True if one changed sign since its last value."""
    changed = False
    for i in range(active.shape[0]):
        if active[i]:
            value = _switch(i, z_u, z_s, v_u, v_s, z_r, pr, kinks, stops)
            if (value < 0.0) != (g[i] < 0.0):
                changed = True
            g[i] = value
    return changed


@njit(cache=True)
def _step_with_events(x, s, s_end, u0, slope, pr, nodes_v, nodes_phi, kinks, stops, liftoff, active, g):
    """Integrate x (4,) from s to s_end, cutting the step at every switching instant.

    ``g`` holds the switching functions at s. A sign change over the step is located by the
    Illinois method on the RK4 solution from the step's start; the step is cut just past the
    root, so the new branch of the force law is taken from there on, and resumed.
    """
    while True:
        h = s_end - s
        n0, n1, n2, n3 = _rk4(x[0], x[1], x[2], x[3], s, h, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff)
        first = -1
        first_theta = 2.0
        ga = 0.0
        gb = 0.0
        for i in range(active.shape[0]):
            if not active[i]:
                continue
            g1 = _switch(i, n0, n1, n2, n3, u0 + slope * s_end, pr, kinks, stops)
            if (g[i] < 0.0) != (g1 < 0.0):
                theta = g[i] / (g[i] - g1)
                if theta < first_theta:
                    first, first_theta, ga, gb = i, theta, g[i], g1
        if first < 0:
            x[0], x[1], x[2], x[3] = n0, n1, n2, n3
            _any_switch(active, g, n0, n1, n2, n3, u0 + slope * s_end, pr, kinks, stops)
            return
        # Illinois on tau in (0, h]: a keeps the old sign, b the new one
        a, b = 0.0, h
        side = 0
        for _ in range(EVENT_MAX_ITER):
            if b - a <= EVENT_XTOL * h:
                break
            tau = (a * gb - b * ga) / (gb - ga)
            if not (a < tau < b):
                tau = 0.5 * (a + b)
            t0, t1, t2, t3 = _rk4(
                x[0], x[1], x[2], x[3], s, tau, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff
            )
            gt = _switch(first, t0, t1, t2, t3, u0 + slope * (s + tau), pr, kinks, stops)
            if (gt < 0.0) == (gb < 0.0):
                b, gb = tau, gt
                if side == 1:
                    ga *= 0.5
                side = 1
            else:
                a, ga = tau, gt
                if side == -1:
                    gb *= 0.5
                side = -1
        if b >= h:
            x[0], x[1], x[2], x[3] = n0, n1, n2, n3
            _any_switch(active, g, n0, n1, n2, n3, u0 + slope * s_end, pr, kinks, stops)
            return
        t0, t1, t2, t3 = _rk4(x[0], x[1], x[2], x[3], s, b, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff)
        x[0], x[1], x[2], x[3] = t0, t1, t2, t3
        s = s + b
        _any_switch(active, g, t0, t1, t2, t3, u0 + slope * s, pr, kinks, stops)
        g[first] = gb  # the located side, whatever rounding says at the cut


@njit(parallel=True, cache=True)
def _events_kernel(
    run_params, nodes_v, nodes_phi, kinks, stops, liftoff, u, x0, dt, substeps, decimate, states, metric_array
):
    """RK4 with located switching instants for every run, folding metrics in.

    Every step is first taken plainly; only a step over which a switching function changes
    sign is redone by :func:`_step_with_events`.

    run_params : (n_runs, 8) of :func:`_run_params`; u : (n_steps + 1,) road,
    linear between samples; states : (n_runs, n_out, 4) or (n_runs, 0, 4); metric_array :
    (n_runs, N_METRICS), written.
    """
    n = u.shape[0]
    keep = states.shape[1] > 0
    n_switch = 3 + kinks.shape[0]
    for r in prange(run_params.shape[0]):
        pr = run_params[r]
        n_sub = substeps[r]
        h = dt / n_sub
        active = np.ones(n_switch, dtype=np.bool_)
        active[0] = liftoff
        active[1] = np.isfinite(stops[0])
        active[2] = np.isfinite(stops[3])
        g = np.zeros(n_switch)
        x = x0[r].copy()
        z_u, z_s, v_u, v_s = x[0], x[1], x[2], x[3]
        _any_switch(active, g, z_u, z_s, v_u, v_s, u[0], pr, kinks, stops)
        acc = np.empty((outputs.N_METRICS, 1))
        contact = pr[5] + pr[2] * (u[0] - z_u)
        f_z = forces.tire_force(contact, liftoff)
        f_susp = forces.suspension_force(z_u - z_s, v_u - v_s, pr[0], pr[1], nodes_v, nodes_phi, stops)
        outputs.metric_init(acc, 0, contact, f_z, f_susp * pr[6], f_z - pr[5], z_s - z_u)
        if keep:
            for i in range(4):
                states[r, 0, i] = x[i]
        for k in range(n - 1):
            u0 = u[k]
            slope = (u[k + 1] - u0) / dt
            for sub in range(n_sub):
                s0 = sub * h
                s1 = dt if sub == n_sub - 1 else (sub + 1) * h
                n0, n1, n2, n3 = _rk4(
                    z_u, z_s, v_u, v_s, s0, s1 - s0, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff
                )
                if _any_switch(active, g, n0, n1, n2, n3, u0 + slope * s1, pr, kinks, stops):
                    # restore the switching values at s0 and redo the step with events
                    _any_switch(active, g, z_u, z_s, v_u, v_s, u0 + slope * s0, pr, kinks, stops)
                    x[0], x[1], x[2], x[3] = z_u, z_s, v_u, v_s
                    _step_with_events(
                        x, s0, s1, u0, slope, pr, nodes_v, nodes_phi, kinks, stops, liftoff, active, g
                    )
                    n0, n1, n2, n3 = x[0], x[1], x[2], x[3]
                z_u, z_s, v_u, v_s = n0, n1, n2, n3
            contact_new = pr[5] + pr[2] * (u[k + 1] - z_u)
            f_z = forces.tire_force(contact_new, liftoff)
            f_susp = forces.suspension_force(z_u - z_s, v_u - v_s, pr[0], pr[1], nodes_v, nodes_phi, stops)
            outputs.metric_update(
                acc, 0, contact, contact_new, f_z, f_susp * pr[6], f_z - pr[5], z_s - z_u, dt
            )
            contact = contact_new
            if keep and (k + 1) % decimate == 0:
                m = (k + 1) // decimate
                states[r, m, 0], states[r, m, 1], states[r, m, 2], states[r, m, 3] = z_u, z_s, v_u, v_s
        outputs.metric_finish(acc, 0, n, metric_array[r])


# --- the exact path: linear tyre, or lift-off as two linear modes -------------------------


def _simulate_exact(p, forces, u, x0, dt, substeps, keep_states, decimate):
    """Exact recurrence of the linear model; with the lift-off tyre, one exact recurrence in
    contact and one in flight, the steps over which the tyre lands or lifts redone by the
    events method (RK4 cut at the located switching instant)."""
    A, B = state_matrices(p)
    k_s, _, k_t, _, m_u = p.T
    omega = np.sqrt((k_s + k_t) / m_u)
    Ad, G0, G1 = _discretize_matrices(A, B, dt, omega)
    Ad_f = np.zeros_like(Ad)
    G_f = np.zeros_like(G0)
    if forces.liftoff:
        A_flight = A.copy()
        A_flight[:, 2, 0] += k_t / m_u  # no tyre spring in flight
        b_flight = np.zeros_like(B)
        b_flight[:, 2] = -static_tire_load(p) / m_u  # the static load is no longer carried
        Ad_f, G_f, _ = _discretize_matrices(A_flight, b_flight, dt, omega)
    coef = np.ascontiguousarray(
        np.concatenate([Ad.reshape(-1, 16), G0, G1, Ad_f.reshape(-1, 16), G_f], axis=1)
    )
    n_out = (u.size - 1) // decimate + 1
    states = np.empty((p.shape[0], n_out if keep_states else 0, N_STATES))
    metric_array = np.empty((p.shape[0], outputs.N_METRICS))
    _exact_kernel(
        coef,
        _run_params(p),
        forces.liftoff,
        forces.damper_velocity,
        forces.damper_shape,
        forces.damper_kinks,
        forces.stops,
        u,
        x0,
        float(dt),
        substeps,
        decimate,
        states,
        metric_array,
    )
    return (states if keep_states else None), metric_array


@njit(cache=True, inline="always")
def _contact_step(c, j, z_u, z_s, v_u, v_s, u0, du):
    """Exact step of lane j in contact: Ad x + G0 u0 + G1 du (coef rows 0-23)."""
    return (
        c[0, j] * z_u + c[1, j] * z_s + c[2, j] * v_u + c[3, j] * v_s + c[16, j] * u0 + c[20, j] * du,
        c[4, j] * z_u + c[5, j] * z_s + c[6, j] * v_u + c[7, j] * v_s + c[17, j] * u0 + c[21, j] * du,
        c[8, j] * z_u + c[9, j] * z_s + c[10, j] * v_u + c[11, j] * v_s + c[18, j] * u0 + c[22, j] * du,
        c[12, j] * z_u + c[13, j] * z_s + c[14, j] * v_u + c[15, j] * v_s + c[19, j] * u0 + c[23, j] * du,
    )


@njit(cache=True, inline="always")
def _flight_step(c, j, z_u, z_s, v_u, v_s):
    """Exact step of lane j in flight: Ad_f x + constant (coef rows 24-43)."""
    return (
        c[24, j] * z_u + c[25, j] * z_s + c[26, j] * v_u + c[27, j] * v_s + c[40, j],
        c[28, j] * z_u + c[29, j] * z_s + c[30, j] * v_u + c[31, j] * v_s + c[41, j],
        c[32, j] * z_u + c[33, j] * z_s + c[34, j] * v_u + c[35, j] * v_s + c[42, j],
        c[36, j] * z_u + c[37, j] * z_s + c[38, j] * v_u + c[39, j] * v_s + c[43, j],
    )


@njit(parallel=True, cache=True)
def _exact_kernel(
    coef,
    run_params,
    liftoff,
    nodes_v,
    nodes_phi,
    kinks,
    stops,
    u,
    x0,
    dt,
    substeps,
    decimate,
    states,
    metric_array,
):
    """The exact recurrence for every run, folding metrics in.

    Runs are taken LANES at a time, the step loop outside and the lane loop inside, so the
    lane loop vectorises and the serial dependence of one run's steps is hidden. Pass 1
    advances every lane by its exact step; with ``liftoff`` the lane's mode (contact or
    flight) selects the step, and lanes whose contact function changed sign are flagged and
    redone in pass 2 with located switching instants; pass 3 folds the metrics in.

    coef : (n_runs, 44) contact Ad (16, row-major), G0, G1, then flight Ad (16) and flight
    constant term (4); run_params : (n_runs, 8) of :func:`_run_params`; u : (n_steps + 1,)
    road; x0 : (n_runs, 4); states : (n_runs, n_out, 4) or (n_runs, 0, 4) for metrics only;
    metric_array : (n_runs, N_METRICS), written.
    """
    n_runs = coef.shape[0]
    n = u.shape[0]
    keep = states.shape[1] > 0
    for block in prange((n_runs + LANES - 1) // LANES):
        r0 = block * LANES
        n_lanes = min(LANES, n_runs - r0)
        c = np.empty((44, LANES))
        ph = np.empty((8, LANES))
        x = np.empty((4, LANES))
        xn = np.empty((4, LANES))
        contact = np.empty(LANES)
        contact_new = np.empty(LANES)
        flag = np.zeros(LANES, dtype=np.bool_)
        acc = np.empty((outputs.N_METRICS, LANES))
        active = np.zeros(3 + kinks.shape[0], dtype=np.bool_)
        active[0] = True
        g = np.zeros(active.shape[0])
        xs = np.empty(4)
        for j in range(LANES):
            r = r0 + min(j, n_lanes - 1)  # spare lanes repeat the last run
            for i in range(44):
                c[i, j] = coef[r, i]
            for i in range(8):
                ph[i, j] = run_params[r, i]
            for i in range(4):
                x[i, j] = x0[r, i]
            contact[j] = ph[5, j] + ph[2, j] * (u[0] - x[0, j])
            f_z = max(contact[j], 0.0) if liftoff else contact[j]
            a_s = (ph[0, j] * (x[0, j] - x[1, j]) + ph[1, j] * (x[2, j] - x[3, j])) * ph[6, j]
            outputs.metric_init(acc, j, contact[j], f_z, a_s, f_z - ph[5, j], x[1, j] - x[0, j])
        if keep:
            for j in range(n_lanes):
                for i in range(4):
                    states[r0 + j, 0, i] = x[i, j]
        for k in range(n - 1):
            u0 = u[k]
            u1 = u[k + 1]
            du = u1 - u0
            if liftoff:  # pass 1: each lane's mode selects its exact step
                for j in range(LANES):
                    z_u, z_s, v_u, v_s = x[0, j], x[1, j], x[2, j], x[3, j]
                    n0, n1, n2, n3 = _contact_step(c, j, z_u, z_s, v_u, v_s, u0, du)
                    f0, f1, f2, f3 = _flight_step(c, j, z_u, z_s, v_u, v_s)
                    on = contact[j] >= 0.0  # one select per component: this form vectorises
                    z_u = n0 if on else f0
                    xn[0, j] = z_u
                    xn[1, j] = n1 if on else f1
                    xn[2, j] = n2 if on else f2
                    xn[3, j] = n3 if on else f3
                    contact_new[j] = ph[5, j] + ph[2, j] * (u1 - z_u)
                    flag[j] = (contact_new[j] < 0.0) != (contact[j] < 0.0)
            else:  # the linear tyre: one pass, metrics folded in right away
                for j in range(LANES):
                    n0, n1, n2, n3 = _contact_step(c, j, x[0, j], x[1, j], x[2, j], x[3, j], u0, du)
                    x[0, j], x[1, j], x[2, j], x[3, j] = n0, n1, n2, n3
                    f_z = ph[5, j] + ph[2, j] * (u1 - n0)
                    a_s = (ph[0, j] * (n0 - n1) + ph[1, j] * (n2 - n3)) * ph[6, j]
                    outputs.metric_update(acc, j, contact[j], f_z, f_z, a_s, f_z - ph[5, j], n1 - n0, dt)
                    contact[j] = f_z
            if liftoff:  # pass 2: steps over which the tyre lands or lifts
                for j in range(n_lanes):
                    if flag[j]:
                        pr = run_params[r0 + j]
                        n_sub = substeps[r0 + j]
                        h = dt / n_sub
                        for i in range(4):
                            xs[i] = x[i, j]
                        slope = du / dt
                        for sub in range(n_sub):
                            s0 = sub * h
                            s1 = dt if sub == n_sub - 1 else (sub + 1) * h
                            g[0] = pr[5] + pr[2] * (u0 + slope * s0 - xs[0])
                            _step_with_events(
                                xs, s0, s1, u0, slope, pr, nodes_v, nodes_phi, kinks, stops, True, active, g
                            )
                        for i in range(4):
                            xn[i, j] = xs[i]
                        contact_new[j] = ph[5, j] + ph[2, j] * (u1 - xs[0])
                for j in range(LANES):  # pass 3: metrics
                    n0, n1, n2, n3 = xn[0, j], xn[1, j], xn[2, j], xn[3, j]
                    x[0, j], x[1, j], x[2, j], x[3, j] = n0, n1, n2, n3
                    f_z = max(contact_new[j], 0.0)
                    a_s = (ph[0, j] * (n0 - n1) + ph[1, j] * (n2 - n3)) * ph[6, j]
                    outputs.metric_update(
                        acc, j, contact[j], contact_new[j], f_z, a_s, f_z - ph[5, j], n1 - n0, dt
                    )
                    contact[j] = contact_new[j]
            if keep and (k + 1) % decimate == 0:
                m = (k + 1) // decimate
                for j in range(n_lanes):
                    for i in range(4):
                        states[r0 + j, m, i] = x[i, j]
        for j in range(n_lanes):
            outputs.metric_finish(acc, j, n, metric_array[r0 + j])
