"""The exact method: the first-order-hold recurrence of the linear model, batched.

With the linear tyre, x[k+1] = Ad x[k] + G0 z_r[k] + G1 (z_r[k+1] - z_r[k]) is exact for the
road taken linear between samples (:mod:`qvm.solve.foh`). With the lift-off tyre the model is
linear in each of two modes, contact and flight: one exact recurrence each, and the steps over
which the tyre lands or lifts are redone by the events method's
:func:`~qvm.solve.events.step_with_events` (RK4 cut at the located switching instant).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from qvm.kernels.cache import kernel_jit
from qvm.kernels.layout import (
    C_D,
    CONTACT_AD,
    CONTACT_G0,
    CONTACT_G1,
    F_STATIC,
    FLIGHT_AD,
    FLIGHT_CONST,
    INV_M_S,
    K_S,
    K_T,
    LANES,
    N_COEF,
    N_RUN_PARAMS,
    SWITCH_CONTACT,
    SWITCH_KINKS,
)
from qvm.measures import outputs
from qvm.solve import foh
from qvm.solve.base import Problem, allocate, compiled_output
from qvm.solve.events import pack_run_params, step_with_events, substeps_per_run
from qvm.vehicle import forces
from qvm.vehicle.model import state_matrices, static_tire_load

__all__ = ["run", "exact_kernel"]


def run(problem: Problem):
    """Runner of the exact method (see :mod:`qvm.solve.base` for the contract)."""
    p, laws = problem.params, problem.forces
    substeps = substeps_per_run(problem)  # RK4 steps per dt of the lift-off switching steps
    arrays = allocate(problem)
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
        arrays.states,
        arrays.metric_array,
        problem.settle_start,
        arrays.sos,
        arrays.n_window,
        arrays.ride_array,
    )
    info = {"substeps": int(substeps.max())} if laws.liftoff else {}
    return *compiled_output(problem, arrays), info


def _coefficients(p, liftoff, dt):
    """Contact Ad, G0, G1 and flight Ad, constant term of every run, packed as in :mod:`.layout`.

    Returns
    -------
    ndarray, shape (n_runs, N_COEF); the flight blocks are zero without ``liftoff``
    """
    A, B = state_matrices(p)
    k_s, _, k_t, _, m_u = p.T
    omega = np.sqrt((k_s + k_t) / m_u)
    coef = np.zeros((p.shape[0], N_COEF))
    Ad, G0, G1 = foh.discretize_matrices(A, B, dt, omega)  # looked up at call time (benchmark timer)
    coef[:, CONTACT_AD : CONTACT_AD + 16] = Ad.reshape(-1, 16)
    coef[:, CONTACT_G0 : CONTACT_G0 + 4] = G0
    coef[:, CONTACT_G1 : CONTACT_G1 + 4] = G1
    if liftoff:
        A_flight = A.copy()
        A_flight[:, 2, 0] += k_t / m_u  # no tyre spring in flight
        b_flight = np.zeros_like(B)
        b_flight[:, 2] = -static_tire_load(p) / m_u  # the static load is no longer carried
        Ad_f, G_f, _ = foh.discretize_matrices(A_flight, b_flight, dt, omega)
        coef[:, FLIGHT_AD : FLIGHT_AD + 16] = Ad_f.reshape(-1, 16)
        coef[:, FLIGHT_CONST : FLIGHT_CONST + 4] = G_f
    return coef


@kernel_jit(inline="always")
def _contact_step(c, j, z_u, z_s, v_u, v_s, u0, du):
    """Exact step of lane j in contact: Ad x + G0 u0 + G1 du, c of shape (N_COEF, LANES)."""
    a, g0, g1 = CONTACT_AD, CONTACT_G0, CONTACT_G1
    return (
        c[a, j] * z_u
        + c[a + 1, j] * z_s
        + c[a + 2, j] * v_u
        + c[a + 3, j] * v_s
        + c[g0, j] * u0
        + c[g1, j] * du,
        c[a + 4, j] * z_u
        + c[a + 5, j] * z_s
        + c[a + 6, j] * v_u
        + c[a + 7, j] * v_s
        + c[g0 + 1, j] * u0
        + c[g1 + 1, j] * du,
        c[a + 8, j] * z_u
        + c[a + 9, j] * z_s
        + c[a + 10, j] * v_u
        + c[a + 11, j] * v_s
        + c[g0 + 2, j] * u0
        + c[g1 + 2, j] * du,
        c[a + 12, j] * z_u
        + c[a + 13, j] * z_s
        + c[a + 14, j] * v_u
        + c[a + 15, j] * v_s
        + c[g0 + 3, j] * u0
        + c[g1 + 3, j] * du,
    )


@kernel_jit(inline="always")
def _flight_step(c, j, z_u, z_s, v_u, v_s):
    """Exact step of lane j in flight: Ad_f x + constant term, c of shape (N_COEF, LANES)."""
    a, f = FLIGHT_AD, FLIGHT_CONST
    return (
        c[a, j] * z_u + c[a + 1, j] * z_s + c[a + 2, j] * v_u + c[a + 3, j] * v_s + c[f, j],
        c[a + 4, j] * z_u + c[a + 5, j] * z_s + c[a + 6, j] * v_u + c[a + 7, j] * v_s + c[f + 1, j],
        c[a + 8, j] * z_u + c[a + 9, j] * z_s + c[a + 10, j] * v_u + c[a + 11, j] * v_s + c[f + 2, j],
        c[a + 12, j] * z_u + c[a + 13, j] * z_s + c[a + 14, j] * v_u + c[a + 15, j] * v_s + c[f + 3, j],
    )


@kernel_jit(inline="always")
def _ride_inputs(x, contact, ph, liftoff, a_s, f_tire, travel):
    """a_s, f_tire and travel of every lane from its state x (4, LANES) and contact function."""
    for j in range(LANES):
        f_susp = forces.linear_suspension_force(x[0, j] - x[1, j], x[2, j] - x[3, j], ph[K_S, j], ph[C_D, j])
        a_s[j] = f_susp * ph[INV_M_S, j]
        f_tire[j] = forces.tire_force(contact[j], liftoff) - ph[F_STATIC, j]
        travel[j] = x[1, j] - x[0, j]


@kernel_jit(parallel=True)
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
    settle_start,
    sos,
    n_window,
    ride_array,
):
    """The exact recurrence for every run, folding metrics in.

    Runs are taken LANES at a time, the step loop outside and the lane loop inside, so the
    lane loop vectorises and the serial dependence of one run's steps is hidden. Pass 1
    advances every lane by its exact step; with ``liftoff`` the lane's mode (contact or
    flight) selects the step, and lanes whose contact function changed sign are flagged and
    redone in pass 2 with located switching instants; pass 3 folds the metrics in. With ride
    metrics, a last pass runs the Wk sections and the ride sums across the lanes.

    coef : (n_runs, N_COEF) of :func:`_coefficients`; run_params : (n_runs, N_RUN_PARAMS) of
    :func:`~qvm.solve.events.pack_run_params`; u : (n_steps + 1,) road; x0 : (n_runs, 4);
    states : (n_runs, n_out, 4) or (n_runs, 0, 4) for metrics only; metric_array : (n_runs,
    N_METRICS), written; settle_start : first sample of the stationary measures; sos, n_window :
    Wk sections and MTVV window of :func:`qvm.measures.outputs.ride_accumulator`; ride_array : (n_runs,
    N_RIDE_METRICS) written, or (n_runs, 0) to skip the ride metrics.
    """
    # One kernel of ~100 lines rather than helpers: the three passes share the lane arrays
    # of a block, and the lane loops of passes 1 and 3 must stay inside one function for
    # the compiler to vectorise them across lanes (the 32-lane layout measured fastest).
    n_runs = coef.shape[0]
    n = u.shape[0]
    keep = states.shape[1] > 0
    ride = ride_array.shape[1] > 0
    for block in prange((n_runs + LANES - 1) // LANES):
        r0 = block * LANES
        n_lanes = min(LANES, n_runs - r0)
        c = np.empty((N_COEF, LANES))
        ph = np.empty((N_RUN_PARAMS, LANES))
        x = np.empty((4, LANES))
        xn = np.empty((4, LANES))
        contact = np.empty(LANES)
        contact_new = np.empty(LANES)
        flag = np.zeros(LANES, dtype=np.bool_)
        acc = np.empty((outputs.N_METRICS, LANES))
        active = np.zeros(SWITCH_KINKS + kinks.shape[0], dtype=np.bool_)
        active[SWITCH_CONTACT] = True  # the only switch of the exact path: its suspension is linear
        g = np.zeros(active.shape[0])
        xs = np.empty(4)
        racc = np.zeros((outputs.RIDE_SLOTS + 2 * sos.shape[0], LANES))
        ring = np.zeros((n_window, LANES))
        a_in = np.empty(LANES)
        f_in = np.empty(LANES)
        t_in = np.empty(LANES)
        weight = outputs.settled_weight(0, settle_start)
        for j in range(LANES):
            r = r0 + min(j, n_lanes - 1)  # spare lanes repeat the last run
            for i in range(N_COEF):
                c[i, j] = coef[r, i]
            for i in range(N_RUN_PARAMS):
                ph[i, j] = run_params[r, i]
            for i in range(4):
                x[i, j] = x0[r, i]
            contact[j] = forces.contact_force(ph[F_STATIC, j], ph[K_T, j], u[0], x[0, j])
            f_z = forces.tire_force(contact[j], liftoff)
            f_susp = forces.linear_suspension_force(
                x[0, j] - x[1, j], x[2, j] - x[3, j], ph[K_S, j], ph[C_D, j]
            )
            a_s = f_susp * ph[INV_M_S, j]
            outputs.metric_init(
                acc, j, contact[j], f_z, a_s, f_z - ph[F_STATIC, j], x[1, j] - x[0, j], weight
            )
        if ride:
            _ride_inputs(x, contact, ph, liftoff, a_in, f_in, t_in)
            pos, full = outputs.ride_window(0, n_window)
            outputs.ride_update(racc, ring, sos, a_in, f_in, t_in, weight, pos, full)
        if keep:
            for j in range(n_lanes):
                for i in range(4):
                    states[r0 + j, 0, i] = x[i, j]
        for k in range(n - 1):
            u0 = u[k]
            u1 = u[k + 1]
            du = u1 - u0
            weight = outputs.settled_weight(k + 1, settle_start)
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
                    contact_new[j] = forces.contact_force(ph[F_STATIC, j], ph[K_T, j], u1, z_u)
                    flag[j] = (contact_new[j] < 0.0) != (contact[j] < 0.0)
            else:  # the linear tyre: one pass, metrics folded in right away
                for j in range(LANES):
                    n0, n1, n2, n3 = _contact_step(c, j, x[0, j], x[1, j], x[2, j], x[3, j], u0, du)
                    x[0, j], x[1, j], x[2, j], x[3, j] = n0, n1, n2, n3
                    contact_j = forces.contact_force(ph[F_STATIC, j], ph[K_T, j], u1, n0)
                    f_z = forces.tire_force(contact_j, False)
                    a_s = (
                        forces.linear_suspension_force(n0 - n1, n2 - n3, ph[K_S, j], ph[C_D, j])
                        * ph[INV_M_S, j]
                    )
                    outputs.metric_update(
                        acc, j, contact[j], contact_j, f_z, a_s, f_z - ph[F_STATIC, j], n1 - n0, dt, weight
                    )
                    contact[j] = contact_j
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
                            g[SWITCH_CONTACT] = forces.contact_force(
                                pr[F_STATIC], pr[K_T], u0 + slope * s0, xs[0]
                            )
                            step_with_events(
                                xs, s0, s1, u0, slope, pr, nodes_v, nodes_phi, kinks, stops, True, active, g
                            )
                        for i in range(4):
                            xn[i, j] = xs[i]
                        contact_new[j] = forces.contact_force(ph[F_STATIC, j], ph[K_T, j], u1, xs[0])
                for j in range(LANES):  # pass 3: metrics
                    n0, n1, n2, n3 = xn[0, j], xn[1, j], xn[2, j], xn[3, j]
                    x[0, j], x[1, j], x[2, j], x[3, j] = n0, n1, n2, n3
                    f_z = forces.tire_force(contact_new[j], True)
                    a_s = (
                        forces.linear_suspension_force(n0 - n1, n2 - n3, ph[K_S, j], ph[C_D, j])
                        * ph[INV_M_S, j]
                    )
                    outputs.metric_update(
                        acc,
                        j,
                        contact[j],
                        contact_new[j],
                        f_z,
                        a_s,
                        f_z - ph[F_STATIC, j],
                        n1 - n0,
                        dt,
                        weight,
                    )
                    contact[j] = contact_new[j]
            if ride:  # last pass: Wk and the ride sums, across the lanes
                _ride_inputs(x, contact, ph, liftoff, a_in, f_in, t_in)
                pos, full = outputs.ride_window(k + 1, n_window)
                outputs.ride_update(racc, ring, sos, a_in, f_in, t_in, weight, pos, full)
            if keep and (k + 1) % decimate == 0:
                m = (k + 1) // decimate
                for j in range(n_lanes):
                    for i in range(4):
                        states[r0 + j, m, i] = x[i, j]
        for j in range(n_lanes):
            outputs.metric_finish(acc, j, n - settle_start, metric_array[r0 + j])
            if ride:
                outputs.ride_finish(
                    racc, j, n - settle_start, n_window, dt, ph[F_STATIC, j], ride_array[r0 + j]
                )
