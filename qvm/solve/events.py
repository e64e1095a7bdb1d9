"""The events method: fixed-step RK4 on the piecewise-linear road, cut at switching instants.

For the nonlinear suspensions (damper curve with kinks, end stops) and the lift-off tyre.
Every RK4 step is first taken plainly; a step over which a switching function (tyre contact,
bump stop, rebound stop, damper kink) changes sign is redone by :func:`step_with_events`,
which locates the instant and cuts the step there, so the new branch of the force law is
taken from that instant on. The exact method uses the same step for the lift-off tyre.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from qvm.kernels.cache import kernel_jit
from qvm.kernels.layout import (
    BUMP_GAP,
    BUMP_STIFFNESS,
    C_D,
    F_STATIC,
    INV_M_S,
    INV_M_U,
    K_S,
    K_T,
    M_S,
    M_U,
    N_RUN_PARAMS,
    REBOUND_GAP,
    REBOUND_STIFFNESS,
    SWITCH_BUMP,
    SWITCH_CONTACT,
    SWITCH_KINKS,
    SWITCH_REBOUND,
)
from qvm.measures import outputs
from qvm.solve.base import Problem, allocate, compiled_output
from qvm.vehicle import forces
from qvm.vehicle.model import GRAVITY, ForceModel

__all__ = [
    "OMEGA_H_MAX",
    "EVENT_XTOL",
    "EVENT_MAX_ITER",
    "auto_substeps",
    "pack_run_params",
    "run",
    "step_with_events",
]

# fixed-step RK4 of the events method: substeps are chosen so that omega_max h stays below this
# (omega_max the fastest undamped mode of the batch, stops included); at 0.2 RK4 agrees with
# DOP853 (rtol 1e-10) to ~1e-8 m on the paper's roads, the test bound is 1e-5 m
OMEGA_H_MAX = 0.2
# switching instants are located to this fraction of a step
EVENT_XTOL = 1e-10
EVENT_MAX_ITER = 60


def run(problem: Problem):
    """Runner of the events method (see :mod:`qvm.solve.base` for the contract)."""
    laws = problem.forces
    substeps = substeps_per_run(problem)
    arrays = allocate(problem)
    _events_kernel(
        pack_run_params(problem.params),
        laws.damper_velocity,
        laws.damper_shape,
        laws.damper_kinks,
        laws.stops,
        laws.liftoff,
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
    return *compiled_output(problem, arrays), {"substeps": int(substeps.max())}


def substeps_per_run(problem: Problem) -> np.ndarray:
    """RK4 steps per dt of each run: ``problem.substeps``, or :func:`auto_substeps` when None."""
    if problem.substeps is None:
        return auto_substeps(problem.params, problem.forces, problem.dt)
    return np.full(problem.params.shape[0], problem.substeps, dtype=np.int64)


def pack_run_params(p):
    """k_s, c_d, k_t, m_s, m_u, F_static, 1/m_s, 1/m_u of each run, as laid out in :mod:`.layout`.

    Parameters
    ----------
    p : ndarray, shape (n_runs, 5)

    Returns
    -------
    ndarray, shape (n_runs, N_RUN_PARAMS)
    """
    p = np.atleast_2d(p)
    packed = np.empty((p.shape[0], N_RUN_PARAMS))
    packed[:, K_S : M_U + 1] = p
    packed[:, F_STATIC] = GRAVITY * (p[:, M_S] + p[:, M_U])
    packed[:, INV_M_S] = 1 / p[:, M_S]
    packed[:, INV_M_U] = 1 / p[:, M_U]
    return packed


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
    stop_k = max(forces.stops[BUMP_STIFFNESS], forces.stops[REBOUND_STIFFNESS])
    omega_max = np.sqrt((k_s + k_t + stop_k) / m_u)
    return np.maximum(1, np.ceil(omega_max * dt / OMEGA_H_MAX)).astype(np.int64)


@kernel_jit(inline="always")
def accelerations(z_u, z_s, v_u, v_s, z_r, pr, nodes_v, nodes_phi, stops, liftoff):
    """(a_u, a_s): the right-hand side of the model for v_u and v_s (z_u' = v_u, z_s' = v_s). [m/s^2]

    The one derivative of the nonlinear model, used by :func:`rk4_step` and by the solve_ivp
    right-hand side; pr as made by :func:`pack_run_params`, z_r the road height [m].
    """
    f_susp = forces.suspension_force(z_u - z_s, v_u - v_s, pr[K_S], pr[C_D], nodes_v, nodes_phi, stops)
    contact = forces.contact_force(pr[F_STATIC], pr[K_T], z_r, z_u)
    f_tire = forces.tire_force(contact, liftoff) - pr[F_STATIC]
    return (f_tire - f_susp) * pr[INV_M_U], f_susp * pr[INV_M_S]


@kernel_jit(inline="always")
def rk4_step(z_u, z_s, v_u, v_s, h, r0, rm, r1, pr, nodes_v, nodes_phi, stops, liftoff):
    """One classical RK4 step of length h [s]; r0, rm, r1: road height at its start, middle, end [m].

    The one RK4 step of the package: the events method, the lift-off steps of the exact method
    and the rk4 reference method all take it. Returns the new (z_u, z_s, v_u, v_s).
    """
    a1u, a1s = accelerations(z_u, z_s, v_u, v_s, r0, pr, nodes_v, nodes_phi, stops, liftoff)
    z2u, z2s, v2u, v2s = z_u + 0.5 * h * v_u, z_s + 0.5 * h * v_s, v_u + 0.5 * h * a1u, v_s + 0.5 * h * a1s
    a2u, a2s = accelerations(z2u, z2s, v2u, v2s, rm, pr, nodes_v, nodes_phi, stops, liftoff)
    z3u, z3s, v3u, v3s = z_u + 0.5 * h * v2u, z_s + 0.5 * h * v2s, v_u + 0.5 * h * a2u, v_s + 0.5 * h * a2s
    a3u, a3s = accelerations(z3u, z3s, v3u, v3s, rm, pr, nodes_v, nodes_phi, stops, liftoff)
    z4u, z4s, v4u, v4s = z_u + h * v3u, z_s + h * v3s, v_u + h * a3u, v_s + h * a3s
    a4u, a4s = accelerations(z4u, z4s, v4u, v4s, r1, pr, nodes_v, nodes_phi, stops, liftoff)
    w = h / 6.0
    return (
        z_u + w * (v_u + 2.0 * v2u + 2.0 * v3u + v4u),
        z_s + w * (v_s + 2.0 * v2s + 2.0 * v3s + v4s),
        v_u + w * (a1u + 2.0 * a2u + 2.0 * a3u + a4u),
        v_s + w * (a1s + 2.0 * a2s + 2.0 * a3s + a4s),
    )


@kernel_jit(inline="always")
def _rk4_on_ramp(z_u, z_s, v_u, v_s, s, h, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff):
    """:func:`rk4_step` from time s into a road interval where z_r = u0 + slope s."""
    r0 = u0 + slope * s
    rm = u0 + slope * (s + 0.5 * h)
    r1 = u0 + slope * (s + h)
    return rk4_step(z_u, z_s, v_u, v_s, h, r0, rm, r1, pr, nodes_v, nodes_phi, stops, liftoff)


@kernel_jit(inline="always")
def _switch(i, z_u, z_s, v_u, v_s, z_r, pr, kinks, stops):
    """Switching function i: 0 tyre contact [N], 1 bump stop, 2 rebound stop [m], 3+ damper kinks [m/s]."""
    if i == SWITCH_CONTACT:
        return forces.contact_force(pr[F_STATIC], pr[K_T], z_r, z_u)
    if i == SWITCH_BUMP:
        return (z_u - z_s) - stops[BUMP_GAP]
    if i == SWITCH_REBOUND:
        return (z_s - z_u) - stops[REBOUND_GAP]
    return (v_u - v_s) - kinks[i - SWITCH_KINKS]


@kernel_jit(inline="always")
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


@kernel_jit()
def find_first_event(active, g, z_u, z_s, v_u, v_s, z_r, pr, kinks, stops):
    """The switching function that changes sign first over a step, by linear interpolation.

    g holds the active switching functions at the step's start, (z_u, z_s, v_u, v_s) and z_r
    are the state and road at its end. Returns (i, g_start, g_end), i = -1 if none changed.
    """
    first = -1
    first_theta = 2.0
    ga = 0.0
    gb = 0.0
    for i in range(active.shape[0]):
        if not active[i]:
            continue
        g1 = _switch(i, z_u, z_s, v_u, v_s, z_r, pr, kinks, stops)
        if (g[i] < 0.0) != (g1 < 0.0):
            theta = g[i] / (g[i] - g1)
            if theta < first_theta:
                first, first_theta, ga, gb = i, theta, g[i], g1
    return first, ga, gb


@kernel_jit()
def locate_event(x, s, h, first, ga, gb, u0, slope, pr, nodes_v, nodes_phi, kinks, stops, liftoff):
    """Instant where switching function ``first`` crosses zero within an RK4 step from s.

    Illinois method on tau in (0, h], each trial the RK4 solution from the step's start x (4,):
    ``a`` keeps the old sign (ga), ``b`` the new one (gb), until b - a <= EVENT_XTOL h or
    EVENT_MAX_ITER trials. Returns (b, g_b): the first tau found past the root and the sign
    carrier there (its value may be halved by the method; only its sign is used).
    """
    a, b = 0.0, h
    side = 0
    for _ in range(EVENT_MAX_ITER):
        if b - a <= EVENT_XTOL * h:
            break
        tau = (a * gb - b * ga) / (gb - ga)
        if not (a < tau < b):
            tau = 0.5 * (a + b)
        t0, t1, t2, t3 = _rk4_on_ramp(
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
    return b, gb


@kernel_jit()
def step_with_events(x, s, s_end, u0, slope, pr, nodes_v, nodes_phi, kinks, stops, liftoff, active, g):
    """Integrate x (4,) from s to s_end, cutting the step at every switching instant.

    ``g`` holds the switching functions at s. The first sign change over the step
    (:func:`find_first_event`) is located by :func:`locate_event`; the step is cut just past
    the root, so the new branch of the force law is taken from there on, and resumed.
    """
    while True:
        h = s_end - s
        n0, n1, n2, n3 = _rk4_on_ramp(
            x[0], x[1], x[2], x[3], s, h, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff
        )
        first, ga, gb = find_first_event(active, g, n0, n1, n2, n3, u0 + slope * s_end, pr, kinks, stops)
        b = h
        if first >= 0:
            b, gb = locate_event(
                x, s, h, first, ga, gb, u0, slope, pr, nodes_v, nodes_phi, kinks, stops, liftoff
            )
        if b >= h:  # no switch, or located at the step's end
            x[0], x[1], x[2], x[3] = n0, n1, n2, n3
            _any_switch(active, g, n0, n1, n2, n3, u0 + slope * s_end, pr, kinks, stops)
            return
        t0, t1, t2, t3 = _rk4_on_ramp(
            x[0], x[1], x[2], x[3], s, b, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff
        )
        x[0], x[1], x[2], x[3] = t0, t1, t2, t3
        s = s + b
        _any_switch(active, g, t0, t1, t2, t3, u0 + slope * s, pr, kinks, stops)
        g[first] = gb  # the located side, whatever rounding says at the cut


@kernel_jit(parallel=True)
def _events_kernel(
    run_params,
    nodes_v,
    nodes_phi,
    kinks,
    stops,
    liftoff,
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
    """RK4 with located switching instants for every run, folding metrics in.

    Every step is first taken plainly; only a step over which a switching function changes
    sign is redone by :func:`step_with_events`.

    run_params : (n_runs, N_RUN_PARAMS) of :func:`pack_run_params`; u : (n_steps + 1,) road,
    linear between samples; states : (n_runs, n_out, 4) or (n_runs, 0, 4); metric_array :
    (n_runs, N_METRICS), written; settle_start, sos, n_window, ride_array : as for
    :func:`~qvm.solve.exact.exact_kernel` (one lane a run here).
    """
    # ~75 lines in one kernel: the run's state lives in scalars across the step, substep and
    # metric updates; split into functions it would travel through arrays in the hot loop.
    n = u.shape[0]
    keep = states.shape[1] > 0
    ride = ride_array.shape[1] > 0
    n_switch = SWITCH_KINKS + kinks.shape[0]
    for r in prange(run_params.shape[0]):
        pr = run_params[r]
        n_sub = substeps[r]
        h = dt / n_sub
        active = np.ones(n_switch, dtype=np.bool_)
        active[SWITCH_CONTACT] = liftoff
        active[SWITCH_BUMP] = np.isfinite(stops[BUMP_GAP])
        active[SWITCH_REBOUND] = np.isfinite(stops[REBOUND_GAP])
        g = np.zeros(n_switch)
        x = x0[r].copy()
        z_u, z_s, v_u, v_s = x[0], x[1], x[2], x[3]
        _any_switch(active, g, z_u, z_s, v_u, v_s, u[0], pr, kinks, stops)
        acc = np.empty((outputs.N_METRICS, 1))
        racc = np.zeros((outputs.RIDE_SLOTS + 2 * sos.shape[0], 1))
        ring = np.zeros((n_window, 1))
        a_in, f_in, t_in = np.empty(1), np.empty(1), np.empty(1)
        weight = outputs.settled_weight(0, settle_start)
        contact = forces.contact_force(pr[F_STATIC], pr[K_T], u[0], z_u)
        f_z = forces.tire_force(contact, liftoff)
        f_susp = forces.suspension_force(z_u - z_s, v_u - v_s, pr[K_S], pr[C_D], nodes_v, nodes_phi, stops)
        outputs.metric_init(acc, 0, contact, f_z, f_susp * pr[INV_M_S], f_z - pr[F_STATIC], z_s - z_u, weight)
        if ride:
            a_in[0], f_in[0], t_in[0] = f_susp * pr[INV_M_S], f_z - pr[F_STATIC], z_s - z_u
            pos, full = outputs.ride_window(0, n_window)
            outputs.ride_update(racc, ring, sos, a_in, f_in, t_in, weight, pos, full)
        if keep:
            for i in range(4):
                states[r, 0, i] = x[i]
        for k in range(n - 1):
            u0 = u[k]
            slope = (u[k + 1] - u0) / dt
            for sub in range(n_sub):
                s0 = sub * h
                s1 = dt if sub == n_sub - 1 else (sub + 1) * h
                n0, n1, n2, n3 = _rk4_on_ramp(
                    z_u, z_s, v_u, v_s, s0, s1 - s0, u0, slope, pr, nodes_v, nodes_phi, stops, liftoff
                )
                if _any_switch(active, g, n0, n1, n2, n3, u0 + slope * s1, pr, kinks, stops):
                    # restore the switching values at s0 and redo the step with events
                    _any_switch(active, g, z_u, z_s, v_u, v_s, u0 + slope * s0, pr, kinks, stops)
                    x[0], x[1], x[2], x[3] = z_u, z_s, v_u, v_s
                    step_with_events(
                        x, s0, s1, u0, slope, pr, nodes_v, nodes_phi, kinks, stops, liftoff, active, g
                    )
                    n0, n1, n2, n3 = x[0], x[1], x[2], x[3]
                z_u, z_s, v_u, v_s = n0, n1, n2, n3
            contact_new = forces.contact_force(pr[F_STATIC], pr[K_T], u[k + 1], z_u)
            f_z = forces.tire_force(contact_new, liftoff)
            f_susp = forces.suspension_force(
                z_u - z_s, v_u - v_s, pr[K_S], pr[C_D], nodes_v, nodes_phi, stops
            )
            weight = outputs.settled_weight(k + 1, settle_start)
            a_s = f_susp * pr[INV_M_S]
            outputs.metric_update(
                acc, 0, contact, contact_new, f_z, a_s, f_z - pr[F_STATIC], z_s - z_u, dt, weight
            )
            if ride:
                a_in[0], f_in[0], t_in[0] = a_s, f_z - pr[F_STATIC], z_s - z_u
                pos, full = outputs.ride_window(k + 1, n_window)
                outputs.ride_update(racc, ring, sos, a_in, f_in, t_in, weight, pos, full)
            contact = contact_new
            if keep and (k + 1) % decimate == 0:
                m = (k + 1) // decimate
                states[r, m, 0], states[r, m, 1], states[r, m, 2], states[r, m, 3] = z_u, z_s, v_u, v_s
        outputs.metric_finish(acc, 0, n - settle_start, metric_array[r])
        if ride:
            outputs.ride_finish(racc, 0, n - settle_start, n_window, dt, pr[F_STATIC], ride_array[r])
