"""The reference integrators: fixed-step RK4 (the paper's method) and scipy's solve_ivp.

They integrate the continuous road (or, ``road_input="sampled"``, the same piecewise-linear
road as the exact method), hold the full-rate time series and take the metrics from it with
:func:`qvm.outputs.metrics`: slow, independent cross-checks of the exact and events methods.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .. import outputs
from ..model import N_STATES, state_matrices
from .base import Problem
from .events import _derivative_nl, pack_run_params

__all__ = ["run_rk4", "run_solve_ivp"]


def run_rk4(problem: Problem):
    """Runner of the rk4 method (see :mod:`qvm.solve.base` for the contract)."""
    return _decimated(problem, _simulate_rk4(problem))


def run_solve_ivp(method: str, problem: Problem):
    """Runner of the solve_ivp method ``method`` (see :mod:`qvm.solve.base` for the contract)."""
    return _decimated(problem, _simulate_ivp(problem, method))


def _decimated(problem: Problem, full):
    """(states, metrics, info) from the full-rate states, shape (n_runs, n_steps + 1, 4)."""
    metrics = outputs.metrics(problem.params, problem.timepts, problem.z_r, full, problem.forces)
    states = full[:, :: problem.decimate].copy() if problem.keep_states else None
    return states, metrics, {}


def _simulate_rk4(problem: Problem):
    """Fixed-step classical RK4 on the continuous road (road evaluated at t, t + h/2, t + h)."""
    p, road, speed_kmh, t, x0 = problem.params, problem.road, problem.speed_kmh, problem.timepts, problem.x0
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


def _simulate_ivp(problem: Problem, method: str):
    """solve_ivp run by run, restarted at each breakpoint, step bounded by dt.

    The right-hand side is the same compiled force law as the events method, so the two
    differ only by their integrators.
    """
    import scipy.integrate  # only the cross-check paths need it; it costs 0.7 s to import

    p, forces, road, speed_kmh = problem.params, problem.forces, problem.road, problem.speed_kmh
    t, u, x0, rtol, atol = problem.timepts, problem.z_r, problem.x0, problem.rtol, problem.atol
    dt = t[1] - t[0]
    if problem.road_input == "sampled":
        stops = t  # the linear-between-samples road has a kink at every sample

        def z_r(time):
            return np.interp(time, t, u)
    else:
        stops = np.unique(np.concatenate([[t[0]], road.breakpoints(speed_kmh, t[-1]), [t[-1]]]))

        def z_r(time):
            return road.elevation(np.atleast_1d(time), speed_kmh)[0]

    out = np.empty((p.shape[0], t.size, N_STATES))
    run_params = pack_run_params(p)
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
