"""Derived channels and scalar metrics of a quarter-vehicle run.

Channels (docs/design.md, section 2): accelerations from the equations of motion, the dynamic
tyre force f_tire = k_t (z_r - z_u), the total vertical tyre force of eq. (16) in [1]_
f_z = g (m_s + m_u) + f_tire, and the suspension travel of eq. (17), z_s - z_u.

Metrics, one value a run, always from full-rate states. Stationary measures (S) are taken over
the samples at t >= ``settle`` (:func:`qvm.measures.comfort.settle_start`; default 0, the whole run),
transients (T) over the whole run:

=====================  =========  ==  ==================================================
metric                 unit           definition
=====================  =========  ==  ==================================================
peak_body_acc          m/s^2      T   max |a_s|
rms_body_acc           m/s^2      S   RMS of a_s
peak_tire_force        N          T   max |f_tire|
min_tire_force         N          T   min f_z (below 0 the linear tyre would pull the wheel down)
max_travel             m          T   max |z_s - z_u|
contact_loss_s         s          T   time off the road: contact function F_static + k_t (z_r - z_u)
                                      < 0, taken linear between samples (linear tyre: f_z < 0)
contact_loss_events    1          T   number of times the contact function drops below 0
max_compression        m          T   max (z_u - z_s), 0 if never positive (towards the bump stop)
max_extension          m          T   max (z_s - z_u), 0 if never positive (towards full rebound)
peak_dlc               1          T   peak_tire_force / (g (m_s + m_u)), derived after the loop
=====================  =========  ==  ==================================================

and, with ``comfort`` (the ride metrics, ISO 2631-1 and road holding; a_w is a_s weighted by
Wk from rest, :func:`qvm.measures.comfort.weight_acceleration`):

=====================  =========  ==  ==================================================
rms_weighted_body_acc  m/s^2      S   a_w, the RMS of a_w(t)
vdv                    m/s^1.75   T   (sum a_w^4 dt)^(1/4), a dose over the whole exposure
mtvv                   m/s^2      T   largest RMS of a_w over round(1 s / dt) consecutive samples
crest_factor           1          S   max |a_w| / a_w (NaN when a_w = 0)
rms_tire_force         N          S   RMS of f_tire
dlc                    1          S   rms_tire_force / (g (m_s + m_u))
rms_travel             m          S   RMS of z_s - z_u
=====================  =========  ==  ==================================================

The batched solver computes the same metrics inside its compiled loop with
:func:`metric_update` and :func:`ride_update` (so a metrics-only run never holds a time
series); :func:`metrics` is the array version, used for the reference integrators and to
check the solver. In the loop, Wk runs as the second-order sections of
:func:`qvm.measures.comfort.wk_sos` at the run's step, the recursion of ``scipy.signal.sosfilt``, and
MTVV keeps the last round(1 s / dt) values of a_w^2 of every lane in a ring buffer with their
running sum: 8 round(1 s / dt) bytes a lane (8 kB at dt = 1 ms), whatever the run's length; a
thread holds one block of lanes at a time (256 kB for the exact method's 32). The running sum is updated by adding the new value and subtracting the oldest, so its rounding
error stays below ~eps times the sum of a_w^2 over the run (as for the cumulative sums of
:func:`qvm.measures.comfort.mtvv`).

References
----------
.. [1] Lajqi, S., Gugler, J., Lajqi, N., Shala, A., Likaj, R. (2012). Modeling, simulation and
   sensitive analyzing of the terrain vehicle suspension system.
"""

from __future__ import annotations

import numpy as np

from qvm.kernels.cache import kernel_jit
from qvm.measures.columns import (
    CHANNEL_UNITS,
    DERIVED_METRIC_NAMES,
    METRIC_DESCRIPTIONS,
    METRIC_NAMES,
    METRIC_UNITS,
    RIDE_METRIC_DESCRIPTIONS,
    RIDE_METRIC_NAMES,
    RIDE_METRIC_UNITS,
)
from qvm.measures.comfort import MTVV_WINDOW, comfort_metrics, rms, wk_sos
from qvm.vehicle.forces import contact_force, linear_suspension_force, suspension_force, tire_force
from qvm.vehicle.model import GRAVITY, force_model
from qvm.vehicle.parameters import as_batch

__all__ = [
    "CHANNEL_UNITS",
    "METRIC_NAMES",
    "METRIC_UNITS",
    "METRIC_DESCRIPTIONS",
    "RIDE_METRIC_NAMES",
    "RIDE_METRIC_UNITS",
    "RIDE_METRIC_DESCRIPTIONS",
    "ACCUMULATED_METRIC_NAMES",
    "N_METRICS",
    "derived_metrics",
    "N_RIDE_METRICS",
    "RIDE_SLOTS",
    "channels",
    "metrics",
    "ride_metrics",
    "metric_init",
    "metric_update",
    "metric_finish",
    "ride_accumulator",
    "settled_weight",
    "ride_window",
    "ride_update",
    "ride_finish",
    "negative_fraction",
]

# the metrics the compiled loop accumulates, in the order of its slots; the others are derived
ACCUMULATED_METRIC_NAMES = tuple(name for name in METRIC_NAMES if name not in DERIVED_METRIC_NAMES)
N_METRICS = len(ACCUMULATED_METRIC_NAMES)
N_RIDE_METRICS = len(RIDE_METRIC_NAMES)
# slots of the in-loop accumulator; the sum of squares becomes the RMS in metric_finish
(
    _PEAK_ACC,
    _SUM_SQ_ACC,
    _PEAK_FTIRE,
    _MIN_FZ,
    _MAX_TRAVEL,
    _LOSS_S,
    _LOSS_EVENTS,
    _MAX_COMPRESSION,
    _MAX_EXTENSION,
) = range(N_METRICS)
# slots of the ride accumulator (ride_update), before the Wk filter's state (2 a section):
# sums of a_w^2 (settled), a_w^4 (whole run), f_tire^2 and travel^2 (settled), max |a_w|
# (settled), the running sum of a_w^2 over the MTVV window and its largest full-window value
RIDE_SLOTS = 7
_SUM_SQ_AW, _SUM_4_AW, _SUM_SQ_FTIRE, _SUM_SQ_TRAVEL, _PEAK_AW, _WINDOW, _MAX_WINDOW = range(RIDE_SLOTS)
# positions of the ride metrics in ride_finish's output (the order of RIDE_METRIC_NAMES)
_A_W, _VDV, _MTVV, _CREST, _RMS_FTIRE, _DLC, _RMS_TRAVEL = range(N_RIDE_METRICS)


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
        Nonlinear force laws (:func:`qvm.vehicle.model.force_model`); default the paper's linear model.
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


@kernel_jit()
def fill_channels(params, z_r, states, linear, nodes_v, nodes_phi, stops, liftoff, out):
    """The channels of :func:`channels` along stored states, in one pass.

    params : (n_runs, 5); z_r : (n_t,); states : (n_runs, n_t, 4); out : (11, n_runs, n_t) of
    any float type, written in the order of ``_CHANNEL_ROWS``. ``linear``: the paper's spring,
    damper and tyre, in closed form; otherwise the nonlinear force laws of :mod:`qvm.vehicle.forces`.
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


def metrics(params, timepts, z_r, states, forces=None, settle=0.0, comfort=False):
    """Metrics of each run from full-rate arrays (the array twin of the in-loop metrics).

    Parameters
    ----------
    params, timepts, z_r, states, forces
        As :func:`channels`; ``timepts`` uniform, the full-rate grid.
    settle : float
        Start of the stationary measures. [s]
    comfort : bool
        Add the ride metrics (:func:`ride_metrics`).

    Returns
    -------
    dict of str to ndarray, shape (n_runs,)
        METRIC_NAMES, then RIDE_METRIC_NAMES with ``comfort``.
    """
    p = as_batch(params)
    ch = channels(params, timepts, z_r, states, forces)
    f_z = ch["f_z"]
    dt = np.diff(timepts)[None, :]
    a, b = ch["contact"][:, :-1], ch["contact"][:, 1:]
    step = timepts[1] - timepts[0]
    out = {
        "peak_body_acc": np.abs(ch["a_s"]).max(axis=1),
        "rms_body_acc": rms(ch["a_s"], step, settle),
        "peak_tire_force": np.abs(ch["f_tire"]).max(axis=1),
        "min_tire_force": f_z.min(axis=1),
        "max_travel": np.abs(ch["travel"]).max(axis=1),
        "contact_loss_s": np.sum(dt * _negative_fraction(a, b), axis=1),
        "contact_loss_events": ((a >= 0) & (b < 0)).sum(axis=1) + (ch["contact"][:, 0] < 0),
        "max_compression": np.maximum(-ch["travel"].min(axis=1), 0.0),
        "max_extension": np.maximum(ch["travel"].max(axis=1), 0.0),
    }
    out |= derived_metrics(p, out)
    if comfort:
        out |= ride_metrics(params, ch, step, settle)
    return out


def derived_metrics(params, values) -> dict:
    """The metrics of :data:`qvm.measures.columns.DERIVED_METRIC_NAMES` from the accumulated ones.

    ``peak_dlc`` = ``peak_tire_force`` / (g (m_s + m_u)) [1], the peak dynamic tyre force over the
    static load, as DLC is the RMS one over it.

    Parameters
    ----------
    params : array_like, shape (n_runs, 5)
    values : dict of str to ndarray, shape (n_runs,)
        At least ``peak_tire_force`` [N].

    Returns
    -------
    dict of str to ndarray, shape (n_runs,), in the order of DERIVED_METRIC_NAMES
    """
    p = as_batch(params)
    return {"peak_dlc": values["peak_tire_force"] / (GRAVITY * (p[:, 3] + p[:, 4]))}


def ride_metrics(params, ch, dt, settle=0.0):
    """The ride metrics of :mod:`qvm.measures.outputs` from full-rate channels (:func:`channels`).

    ISO 2631-1 measures by :func:`qvm.measures.comfort.comfort_metrics` on ``a_s``; RMS tyre force,
    DLC and RMS travel by :func:`qvm.measures.comfort.rms`, at t >= ``settle``.

    Returns
    -------
    dict of str to ndarray, shape (n_runs,), in the order of RIDE_METRIC_NAMES
    """
    p = as_batch(params)
    out = comfort_metrics(ch["a_s"], dt, settle)
    out["rms_tire_force"] = rms(ch["f_tire"], dt, settle)
    out["dlc"] = out["rms_tire_force"] / (GRAVITY * (p[:, 3] + p[:, 4]))
    out["rms_travel"] = rms(ch["travel"], dt, settle)
    return {name: out[name] for name in RIDE_METRIC_NAMES}


def _negative_fraction(a, b):
    """Fraction of a step where a linear segment from a to b is below zero."""
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing = np.where(a < 0, a / (a - b), b / (b - a))
    return np.where((a < 0) & (b < 0), 1.0, np.where((a < 0) ^ (b < 0), crossing, 0.0))


@kernel_jit(inline="always")
def metric_init(acc, j, contact0, f_z0, a_s0, f_tire0, travel0, weight):
    """Start column j of an accumulator, shape (N_METRICS, n_lanes), with a first sample.

    ``contact`` is the contact function F_static + k_t (z_r - z_u): the tyre is off the road
    while it is negative (for the linear tyre it is f_z itself). ``weight`` is 1.0 for a sample
    of the stationary measures (t >= settle), else 0.0.
    """
    acc[_PEAK_ACC, j] = abs(a_s0)
    acc[_SUM_SQ_ACC, j] = weight * (a_s0 * a_s0)
    acc[_PEAK_FTIRE, j] = abs(f_tire0)
    acc[_MIN_FZ, j] = f_z0
    acc[_MAX_TRAVEL, j] = abs(travel0)
    acc[_LOSS_S, j] = 0.0
    acc[_LOSS_EVENTS, j] = 1.0 if contact0 < 0.0 else 0.0
    acc[_MAX_COMPRESSION, j] = max(-travel0, 0.0)
    acc[_MAX_EXTENSION, j] = max(travel0, 0.0)


@kernel_jit(inline="always")
def metric_update(acc, j, contact_prev, contact, f_z, a_s, f_tire, travel, dt, weight):
    """Fold one new sample into column j of the accumulator (see :func:`metrics`).

    ``weight`` as in :func:`metric_init`. Written without data-dependent branches so the
    compiler can vectorise it across lanes.
    """
    acc[_PEAK_ACC, j] = max(acc[_PEAK_ACC, j], abs(a_s))
    acc[_SUM_SQ_ACC, j] += weight * (a_s * a_s)
    acc[_PEAK_FTIRE, j] = max(acc[_PEAK_FTIRE, j], abs(f_tire))
    acc[_MIN_FZ, j] = min(acc[_MIN_FZ, j], f_z)
    acc[_MAX_TRAVEL, j] = max(acc[_MAX_TRAVEL, j], abs(travel))
    acc[_LOSS_S, j] += dt * negative_fraction(contact_prev, contact)
    acc[_LOSS_EVENTS, j] += 1.0 if (contact_prev >= 0.0 and contact < 0.0) else 0.0
    acc[_MAX_COMPRESSION, j] = max(acc[_MAX_COMPRESSION, j], -travel)
    acc[_MAX_EXTENSION, j] = max(acc[_MAX_EXTENSION, j], travel)


@kernel_jit(inline="always")
def negative_fraction(a, b):
    """Fraction of a step where the linear segment from a to b is below zero."""
    if a < 0.0 and b < 0.0:
        return 1.0
    if a >= 0.0 and b >= 0.0:
        return 0.0
    return a / (a - b) if a < 0.0 else b / (b - a)


@kernel_jit(inline="always")
def metric_finish(acc, j, n_settled, out):
    """Write column j of the accumulator as metrics into ``out`` (shape (N_METRICS,), the order
    of ACCUMULATED_METRIC_NAMES; the derived ones follow after the loop, :func:`derived_metrics`).

    ``n_settled``: samples of the stationary measures (t >= settle).
    """
    for i in range(N_METRICS):
        out[i] = acc[i, j]
    out[_SUM_SQ_ACC] = np.sqrt(acc[_SUM_SQ_ACC, j] / n_settled)


def ride_accumulator(comfort_on, dt):
    """What the kernels need for the in-loop ride metrics: Wk sections, window, metric count.

    Returns
    -------
    sos : ndarray, shape (n_sections, 6)
        :func:`qvm.measures.comfort.wk_sos` at ``dt`` (zero rows without ``comfort_on``).
    n_window : int
        Samples of the MTVV window, round(MTVV_WINDOW / dt); 0 without ``comfort_on``.
    n_ride : int
        Columns of the ride metric array: N_RIDE_METRICS, or 0 (the kernels skip the ride
        metrics when it is 0).
    """
    if not comfort_on:
        return np.zeros((0, 6)), 0, 0
    return wk_sos(dt), int(round(MTVV_WINDOW / dt)), N_RIDE_METRICS


@kernel_jit(inline="always")
def settled_weight(i, settle_start):
    """1.0 for full-rate sample i of the stationary measures (i >= settle_start), else 0.0."""
    return 1.0 if i >= settle_start else 0.0


@kernel_jit(inline="always")
def ride_window(i, n_window):
    """(pos, full) of full-rate sample i for :func:`ride_update`: its ring slot, and 1.0 once
    the MTVV window ending at it holds n_window samples, else 0.0."""
    return i % n_window, (1.0 if i >= n_window - 1 else 0.0)


@kernel_jit(inline="always")
def ride_update(racc, ring, sos, a_s, f_tire, travel, weight, pos, full):
    """Fold one sample of every lane into the ride accumulator (see :func:`metrics`).

    racc : (RIDE_SLOTS + 2 n_sections, n_lanes), zero at the start of a run; ring : (n_window,
    n_lanes), the last a_w^2 of each lane, zero at the start; sos : (n_sections, 6) of
    :func:`qvm.measures.comfort.wk_sos`; a_s, f_tire, travel : (n_lanes,) the new sample [m/s^2, N, m],
    a_s overwritten by a_w; weight : 1.0 at t >= settle, else 0.0; pos : the sample's index
    modulo n_window; full : 1.0 once the window holds n_window samples, else 0.0.

    Wk is the transposed direct form II of ``scipy.signal.sosfilt``, the lane loop inside the
    section loop so that it vectorises across lanes.
    """
    n_lanes = a_s.shape[0]
    for s in range(sos.shape[0]):
        b0, b1, b2, a1, a2 = sos[s, 0], sos[s, 1], sos[s, 2], sos[s, 4], sos[s, 5]
        z0 = RIDE_SLOTS + 2 * s
        for j in range(n_lanes):
            x = a_s[j]
            y = b0 * x + racc[z0, j]
            racc[z0, j] = b1 * x - a1 * y + racc[z0 + 1, j]
            racc[z0 + 1, j] = b2 * x - a2 * y
            a_s[j] = y
    for j in range(n_lanes):
        a_w = a_s[j]
        a_w2 = a_w * a_w
        racc[_SUM_SQ_AW, j] += weight * a_w2
        racc[_SUM_4_AW, j] += a_w2 * a_w2
        racc[_SUM_SQ_FTIRE, j] += weight * (f_tire[j] * f_tire[j])
        racc[_SUM_SQ_TRAVEL, j] += weight * (travel[j] * travel[j])
        racc[_PEAK_AW, j] = max(racc[_PEAK_AW, j], weight * abs(a_w))
        window = racc[_WINDOW, j] + a_w2 - ring[pos, j]
        ring[pos, j] = a_w2
        racc[_WINDOW, j] = window
        racc[_MAX_WINDOW, j] = max(racc[_MAX_WINDOW, j], full * window)


@kernel_jit(inline="always")
def ride_finish(racc, j, n_settled, n_window, dt, f_static, out):
    """Write column j of the ride accumulator as ride metrics into ``out`` (N_RIDE_METRICS,).

    n_settled : samples at t >= settle; n_window : samples of the MTVV window; dt [s];
    f_static : static tyre load g (m_s + m_u) [N].
    """
    a_w = np.sqrt(racc[_SUM_SQ_AW, j] / n_settled)
    out[_A_W] = a_w
    out[_VDV] = (racc[_SUM_4_AW, j] * dt) ** 0.25
    out[_MTVV] = np.sqrt(racc[_MAX_WINDOW, j] / n_window)
    out[_CREST] = racc[_PEAK_AW, j] / a_w if a_w > 0.0 else np.nan
    out[_RMS_FTIRE] = np.sqrt(racc[_SUM_SQ_FTIRE, j] / n_settled)
    out[_DLC] = out[_RMS_FTIRE] / f_static
    out[_RMS_TRAVEL] = np.sqrt(racc[_SUM_SQ_TRAVEL, j] / n_settled)
