"""Derived channels and scalar metrics of a quarter-vehicle run.

Channels (docs/design.md, section 2): accelerations from the equations of motion, the dynamic
tyre force f_tire = k_t (z_r - z_u), the total vertical tyre force of eq. (16) in [1]_
f_z = g (m_s + m_u) + f_tire, and the suspension travel of eq. (17), z_s - z_u.

Metrics, one value a run, always from full-rate states:

=====================  =========  =======================================================
metric                 unit       definition
=====================  =========  =======================================================
peak_body_acc          m/s^2      max |a_s|
rms_body_acc           m/s^2      RMS of a_s over every sample of the simulated window
peak_tire_force        N          max |f_tire|
min_tire_force         N          min f_z (below 0 the linear tyre would pull the wheel down)
max_travel             m          max |z_s - z_u|
contact_loss_s         s          time off the road: contact function F_static + k_t (z_r - z_u)
                                  < 0, taken linear between samples (linear tyre: f_z < 0)
contact_loss_events    1          number of times the contact function drops below 0
=====================  =========  =======================================================

The batched solver computes the same metrics inside its compiled loop with
:func:`metric_update` (so a metrics-only run never holds a time series); :func:`metrics`
is the array version, used for the reference integrators and to check the solver.

References
----------
.. [1] Lajqi, S., Gugler, J., Lajqi, N., Shala, A., Likaj, R. (2012). Modeling, simulation and
   sensitive analyzing of the terrain vehicle suspension system.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .columns import CHANNEL_UNITS, METRIC_DESCRIPTIONS, METRIC_NAMES, METRIC_UNITS
from .forces import contact_force, linear_suspension_force, suspension_force, tire_force
from .model import GRAVITY, force_model
from .parameters import as_batch

__all__ = [
    "CHANNEL_UNITS",
    "METRIC_NAMES",
    "METRIC_UNITS",
    "METRIC_DESCRIPTIONS",
    "channels",
    "metrics",
    "metric_init",
    "metric_update",
    "metric_finish",
    "negative_fraction",
]

N_METRICS = len(METRIC_NAMES)
# slots of the in-loop accumulator; the sum of squares becomes the RMS in metric_finish
_PEAK_ACC, _SUM_SQ_ACC, _PEAK_FTIRE, _MIN_FZ, _MAX_TRAVEL, _LOSS_S, _LOSS_EVENTS = range(N_METRICS)


# rows of the array fill_channels writes, in the order of docs/design.md, section 2; "contact" is dropped before storing
_CHANNEL_ROWS = ("z_r", "z_u", "z_s", "v_u", "v_s", "a_u", "a_s", "f_tire", "f_z", "travel", "contact")


def channels(params, timepts, z_r, states, forces=None, dtype=np.float64):
    """All time-series channels of docs/design.md, section 2.

    Parameters
    ----------
    params : array_like, shape (n_runs, 5)
    timepts : ndarray, shape (n_t,)
        [s]
    z_r : ndarray, shape (n_t,)
        Road height seen by the tyre. [m]
    states : ndarray, shape (n_runs, n_t, 4)
        (z_u, z_s, v_u, v_s). [m, m, m/s, m/s]
    forces : ForceModel, optional
        Nonlinear force laws (:func:`qvm.model.force_model`); default the paper's linear model.
    dtype : numpy dtype, optional
        Of the channels other than ``t``: computed in double precision, stored as ``dtype``
        (float32 for the decimated series of a study).

    Returns
    -------
    dict of str to ndarray, shape (n_runs, n_t), each C-contiguous except ``t`` (broadcast),
    plus the contact function under ``"contact"`` (dropped before storing)
    """
    p = np.ascontiguousarray(as_batch(params))
    states = np.ascontiguousarray(states, dtype=float)
    linear = forces is None or forces.is_linear
    laws = force_model() if forces is None else forces
    out = np.empty((len(_CHANNEL_ROWS), *states.shape[:2]), dtype)
    fill_channels(
        p,
        np.ascontiguousarray(z_r, dtype=float),
        states,
        linear,
        laws.damper_velocity,
        laws.damper_shape,
        laws.stops,
        laws.liftoff,
        out,
    )
    return {"t": np.broadcast_to(timepts, states.shape[:2]), **dict(zip(_CHANNEL_ROWS, out, strict=True))}


@njit(cache=True)
def fill_channels(params, z_r, states, linear, nodes_v, nodes_phi, stops, liftoff, out):
    """The channels of :func:`channels` along stored states, in one pass.

    params : (n_runs, 5); z_r : (n_t,); states : (n_runs, n_t, 4); out : (11, n_runs, n_t) of
    any float type, written in the order of ``_CHANNEL_ROWS``. ``linear``: the paper's spring,
    damper and tyre, in closed form; otherwise the nonlinear force laws of :mod:`qvm.forces`.
    """
    for r in range(states.shape[0]):
        k_s, c_d, k_t, m_s, m_u = params[r, 0], params[r, 1], params[r, 2], params[r, 3], params[r, 4]
        f_static = GRAVITY * (m_s + m_u)
        for k in range(states.shape[1]):
            z_u, z_s, v_u, v_s = states[r, k, 0], states[r, k, 1], states[r, k, 2], states[r, k, 3]
            contact = contact_force(f_static, k_t, z_r[k], z_u)
            if linear:  # spring + damper on the body, and the dynamic tyre force [N]
                suspension = linear_suspension_force(z_u - z_s, v_u - v_s, k_s, c_d)
                f_tire = k_t * (z_r[k] - z_u)
            else:
                suspension = suspension_force(z_u - z_s, v_u - v_s, k_s, c_d, nodes_v, nodes_phi, stops)
                f_tire = tire_force(contact, liftoff) - f_static
            out[0, r, k] = z_r[k]
            out[1, r, k] = z_u
            out[2, r, k] = z_s
            out[3, r, k] = v_u
            out[4, r, k] = v_s
            out[5, r, k] = (f_tire - suspension) / m_u
            out[6, r, k] = suspension / m_s
            out[7, r, k] = f_tire
            out[8, r, k] = f_static + f_tire
            out[9, r, k] = z_s - z_u
            out[10, r, k] = contact


def metrics(params, timepts, z_r, states, forces=None):
    """Metrics of each run from full-rate arrays (the array twin of :func:`metric_update`).

    Returns
    -------
    dict of str to ndarray, shape (n_runs,)
    """
    ch = channels(params, timepts, z_r, states, forces)
    f_z = ch["f_z"]
    dt = np.diff(timepts)[None, :]
    a, b = ch["contact"][:, :-1], ch["contact"][:, 1:]
    return {
        "peak_body_acc": np.abs(ch["a_s"]).max(axis=1),
        "rms_body_acc": np.sqrt(np.mean(ch["a_s"] ** 2, axis=1)),
        "peak_tire_force": np.abs(ch["f_tire"]).max(axis=1),
        "min_tire_force": f_z.min(axis=1),
        "max_travel": np.abs(ch["travel"]).max(axis=1),
        "contact_loss_s": np.sum(dt * _negative_fraction(a, b), axis=1),
        "contact_loss_events": ((a >= 0) & (b < 0)).sum(axis=1) + (ch["contact"][:, 0] < 0),
    }


def _negative_fraction(a, b):
    """Fraction of a step where a linear segment from a to b is below zero."""
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing = np.where(a < 0, a / (a - b), b / (b - a))
    return np.where((a < 0) & (b < 0), 1.0, np.where((a < 0) ^ (b < 0), crossing, 0.0))


@njit(cache=True, inline="always")
def metric_init(acc, j, contact0, f_z0, a_s0, f_tire0, travel0):
    """Start column j of an accumulator, shape (N_METRICS, n_lanes), with a first sample.

    ``contact`` is the contact function F_static + k_t (z_r - z_u): the tyre is off the road
    while it is negative (for the linear tyre it is f_z itself).
    """
    acc[_PEAK_ACC, j] = abs(a_s0)
    acc[_SUM_SQ_ACC, j] = a_s0 * a_s0
    acc[_PEAK_FTIRE, j] = abs(f_tire0)
    acc[_MIN_FZ, j] = f_z0
    acc[_MAX_TRAVEL, j] = abs(travel0)
    acc[_LOSS_S, j] = 0.0
    acc[_LOSS_EVENTS, j] = 1.0 if contact0 < 0.0 else 0.0


@njit(cache=True, inline="always")
def metric_update(acc, j, contact_prev, contact, f_z, a_s, f_tire, travel, dt):
    """Fold one new sample into column j of the accumulator (see :func:`metrics`).

    Written without data-dependent branches so the compiler can vectorise it across lanes.
    """
    acc[_PEAK_ACC, j] = max(acc[_PEAK_ACC, j], abs(a_s))
    acc[_SUM_SQ_ACC, j] += a_s * a_s
    acc[_PEAK_FTIRE, j] = max(acc[_PEAK_FTIRE, j], abs(f_tire))
    acc[_MIN_FZ, j] = min(acc[_MIN_FZ, j], f_z)
    acc[_MAX_TRAVEL, j] = max(acc[_MAX_TRAVEL, j], abs(travel))
    acc[_LOSS_S, j] += dt * negative_fraction(contact_prev, contact)
    acc[_LOSS_EVENTS, j] += 1.0 if (contact_prev >= 0.0 and contact < 0.0) else 0.0


@njit(cache=True, inline="always")
def negative_fraction(a, b):
    """Fraction of a step where the linear segment from a to b is below zero."""
    if a < 0.0 and b < 0.0:
        return 1.0
    if a >= 0.0 and b >= 0.0:
        return 0.0
    return a / (a - b) if a < 0.0 else b / (b - a)


@njit(cache=True, inline="always")
def metric_finish(acc, j, n_samples, out):
    """Write column j of the accumulator as metrics into ``out`` (shape (N_METRICS,))."""
    for i in range(N_METRICS):
        out[i] = acc[i, j]
    out[_SUM_SQ_ACC] = np.sqrt(acc[_SUM_SQ_ACC, j] / n_samples)
