"""The reference integrators: fixed-step RK4 (the paper's method) and scipy's solve_ivp.

They integrate the continuous road (or, ``road_input="sampled"``, the same piecewise-linear
road as the exact method), hold the full-rate time series and take the metrics from it with
:func:`qvm.measures.outputs.metrics`: slow, independent cross-checks of the exact and events methods.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from qvm.kernels.cache import kernel_jit
from qvm.measures import outputs
from qvm.solve.base import Problem
from qvm.solve.events import accelerations, pack_run_params, rk4_step
from qvm.vehicle.model import N_STATES

__all__ = ["run_rk4", "run_solve_ivp"]


def run_rk4(problem: Problem):
    """Runner of the rk4 method (see :mod:`qvm.solve.base` for the contract)."""
    return _decimated(problem, _simulate_rk4(problem))


def run_solve_ivp(method: str, problem: Problem):
    """Runner of the solve_ivp method ``method`` (see :mod:`qvm.solve.base` for the contract)."""
    return _decimated(problem, _simulate_ivp(problem, method))


def _decimated(problem: Problem, full):
    """(states, metrics, info) from the full-rate states, shape (n_runs, n_steps + 1, 4)."""
    metrics = outputs.metrics(
        problem.params, problem.timepts, problem.z_r, full, problem.forces, problem.settle, problem.comfort
    )
    states = full[:, :: problem.decimate].copy() if problem.keep_states else None
    return states, metrics, {}


def _simulate_rk4(problem: Problem):
    """Fixed-step classical RK4 on the continuous road (road evaluated at t, t + h/2, t + h).

    Returns the full-rate states, shape (n_runs, n_steps + 1, 4).
    """
    p, laws, t = problem.params, problem.forces, problem.timepts
    h = problem.dt
    u_mid = np.ascontiguousarray(problem.road.elevation(t[:-1] + h / 2, problem.speed_kmh), dtype=float)
    out = np.empty((p.shape[0], t.size, N_STATES))
    _rk4_kernel(
        pack_run_params(p),
        laws.damper_velocity,
        laws.damper_shape,
        laws.stops,
        problem.z_r,
        u_mid,
        h,
        problem.x0,
        out,
    )
    return out


@kernel_jit(parallel=True)
def _rk4_kernel(run_params, nodes_v, nodes_phi, stops, u_full, u_mid, h, x0, out):
    """:func:`~qvm.solve.events.rk4_step` over the grid for every run (the linear tyre).

    run_params : (n_runs, N_RUN_PARAMS) of :func:`~qvm.solve.events.pack_run_params`; u_full : (n_steps + 1,)
    and u_mid : (n_steps,) road at the samples and midway; x0 : (n_runs, 4); out : (n_runs,
    n_steps + 1, 4), written.
    """
    n = u_full.shape[0]
    for r in prange(run_params.shape[0]):
        pr = run_params[r]
        z_u, z_s, v_u, v_s = x0[r, 0], x0[r, 1], x0[r, 2], x0[r, 3]
        out[r, 0] = x0[r]
        for k in range(n - 1):
            z_u, z_s, v_u, v_s = rk4_step(
                z_u,
                z_s,
                v_u,
                v_s,
                h,
                u_full[k],
                u_mid[k],
                u_full[k + 1],
                pr,
                nodes_v,
                nodes_phi,
                stops,
                False,
            )
            out[r, k + 1, 0], out[r, k + 1, 1], out[r, k + 1, 2], out[r, k + 1, 3] = z_u, z_s, v_u, v_s


def _simulate_ivp(problem: Problem, method: str):
    """solve_ivp run by run, restarted at each breakpoint, step bounded by dt.

    The right-hand side is the events method's :func:`~qvm.solve.events.accelerations`, so the
    two differ only by their integrators.
    """
    import scipy.integrate  # only the cross-check paths need it; it costs 0.7 s to import

    p, road, speed_kmh = problem.params, problem.road, problem.speed_kmh
    laws = problem.forces
    law_arrays = (laws.damper_velocity, laws.damper_shape, laws.stops, laws.liftoff)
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
            a_u, a_s = accelerations(x[0], x[1], x[2], x[3], z_r(time), pr, *law_arrays)
            return np.array([x[2], x[3], a_u, a_s])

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
