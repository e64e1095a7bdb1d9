"""The exact method: the first-order-hold recurrence of the linear model, batched.

With the linear tyre, x[k+1] = Ad x[k] + G0 z_r[k] + G1 (z_r[k+1] - z_r[k]) is exact for the
road taken linear between samples (:mod:`qvm.solve.foh`). With the lift-off tyre the model is
linear in each of two modes, contact and flight: one exact recurrence each, and the steps over
which the tyre lands or lifts are redone by the events method's
:func:`~qvm.solve.events.step_with_events` (RK4 cut at the located switching instant).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .. import outputs
from ..model import state_matrices, static_tire_load
from . import foh
from .base import Problem, allocate, compiled_output
from .events import pack_run_params, step_with_events, substeps_per_run
from .layout import LANES

__all__ = ["run", "exact_kernel"]


def run(problem: Problem):
    """Runner of the exact method (see :mod:`qvm.solve.base` for the contract)."""
    p, laws = problem.params, problem.forces
    substeps = substeps_per_run(problem)  # RK4 steps per dt of the lift-off switching steps
    states, metric_array = allocate(problem)
    exact_kernel(
        _coefficients(p, laws.liftoff, problem.dt),
        pack_run_params(p),
        laws.liftoff,
        laws.damper_velocity,
        laws.damper_shape,
        laws.damper_kinks,
        laws.stops,
        problem.z_r,
        problem.x0,
        problem.dt,
        substeps,
        problem.decimate,
        states,
        metric_array,
    )
    info = {"substeps": int(substeps.max())} if laws.liftoff else {}
    return *compiled_output(problem, states, metric_array), info


def _coefficients(p, liftoff, dt):
    """Contact Ad, G0, G1 and flight Ad, constant term of every run, packed: shape (n_runs, 44)."""
    A, B = state_matrices(p)
    k_s, _, k_t, _, m_u = p.T
    omega = np.sqrt((k_s + k_t) / m_u)
    Ad, G0, G1 = foh.discretize_matrices(A, B, dt, omega)  # looked up at call time (benchmark timer)
    Ad_f = np.zeros_like(Ad)
    G_f = np.zeros_like(G0)
    if liftoff:
        A_flight = A.copy()
        A_flight[:, 2, 0] += k_t / m_u  # no tyre spring in flight
        b_flight = np.zeros_like(B)
        b_flight[:, 2] = -static_tire_load(p) / m_u  # the static load is no longer carried
        Ad_f, G_f, _ = foh.discretize_matrices(A_flight, b_flight, dt, omega)
    return np.ascontiguousarray(
        np.concatenate([Ad.reshape(-1, 16), G0, G1, Ad_f.reshape(-1, 16), G_f], axis=1)
    )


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
def exact_kernel(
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
    constant term (4); run_params : (n_runs, 8) of :func:`~qvm.solve.events.pack_run_params`; u : (n_steps + 1,)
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
                            step_with_events(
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
