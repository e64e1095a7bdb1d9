"""ISO 2631-1 whole-body vibration: the Wk frequency weighting and the comfort measures.

The vertical seat acceleration is weighted by Wk (Annex A of [1]_, the filter form of [2]_)
and judged by its RMS a_w, the vibration dose value VDV, the maximum transient vibration value
MTVV and the crest factor; Annex C of [1]_ names the comfort reaction to a_w.

Notes
-----
Wk is the product of four analog factors, s = 2 pi i f, w_j = 2 pi f_j::

    band limit, high pass   H_h = s^2 / (s^2 + w1 s / Q1 + w1^2)          f1 = 0.4 Hz,  Q1 = 1/sqrt 2
    band limit, low pass    H_l = w2^2 / (s^2 + w2 s / Q2 + w2^2)         f2 = 100 Hz,  Q2 = 1/sqrt 2
    a-v transition          H_t = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)
                                                                          f3 = f4 = 12.5 Hz, Q4 = 0.63
    upward step             H_s = (1 + s / (Q5 w5) + s^2 / w5^2) / (1 + s / (Q6 w6) + s^2 / w6^2)
                                  * (w5 / w6)^2                           f5 = 2.37 Hz, Q5 = 0.91,
                                                                          f6 = 3.35 Hz, Q6 = 0.91

The factor (w5/w6)^2 makes H_s = (s^2 + w5 s/Q5 + w5^2) / (s^2 + w6 s/Q6 + w6^2): gain
(f5/f6)^2 = 0.50 at low frequency, rising to 1 above f6. (Writing it in that monic form and
multiplying by (w6/w5)^2 instead doubles Wk everywhere: at 1 Hz it gives 0.96, not the
table's 0.482.) |Wk| reproduces Table 3 of [1]_ (0.5-80 Hz, nominal one-third-octave
frequencies) within 0.3 % (tests/test_comfort.py).

Time domain: the analog zeros, poles and gain are mapped to a digital filter by the bilinear
transform (``scipy.signal.bilinear_zpk``, no pre-warping) and run as second-order sections
from a zero initial state. The digital response at f is exactly the analog one at
(fs / pi) tan(pi f / fs): at fs = 1 kHz the magnitude errs by < 0.2 % up to 20 Hz, 0.6 % at
40 Hz and 3.4 % at 80 Hz.

Stationary and transient measures: a_w and the crest factor (with a settling time that drops
the start, where the vehicle and the filter start from rest) describe a stationary ride; VDV
(a dose, cumulative over the whole exposure) and MTVV (the worst 1 s) are meant for shocks and
transients (ISO 2631-1, 6.3: use them when the crest factor exceeds 9) and cover the whole
record. The solver computes the same measures in its compiled loop
(``qvm.simulate(..., comfort=True)``, :mod:`qvm.measures.outputs`) with the sections of :func:`wk_sos`
and the first settled sample of :func:`settle_start`.

References
----------
.. [1] ISO 2631-1:1997. Mechanical vibration and shock -- Evaluation of human exposure to
   whole-body vibration -- Part 1: General requirements. Annex A (weighting filters), Table 3
   (Wk), Annex C (comfort), clause 6 (a_w, running RMS, MTVV, VDV).
.. [2] ISO 8041:2005. Human response to vibration -- Measuring instrumentation.
"""

from __future__ import annotations

import numpy as np

# scipy.signal is imported inside the functions of the Wk filter: it takes ~0.6 s to import,
# and the solver imports this module for settle_start and rms on every run

__all__ = [
    "WK_PARAMETERS",
    "COMFORT_BANDS",
    "MTVV_WINDOW",
    "wk_zpk",
    "wk_magnitude",
    "wk_sos",
    "settle_start",
    "weight_acceleration",
    "rms",
    "vdv",
    "mtvv",
    "crest_factor",
    "comfort_metrics",
    "comfort_label",
]

# Annex A of [1]_, Table A.2, row Wk: corner frequencies [Hz] and quality factors [-]
WK_PARAMETERS = {
    "f1": 0.4,
    "f2": 100.0,
    "q1": 1 / np.sqrt(2),
    "f3": 12.5,
    "f4": 12.5,
    "q4": 0.63,
    "f5": 2.37,
    "q5": 0.91,
    "f6": 3.35,
    "q6": 0.91,
}
# Annex C of [1]_: (lower limit of a_w [m/s^2], reaction). The standard's bands overlap
# (0.315-0.63, 0.5-1, 0.8-1.6, 1.25-2.5, > 2): a value takes the label of the most severe
# band whose lower limit it reaches, e.g. 0.6 m/s^2 is "fairly uncomfortable".
COMFORT_BANDS = (
    (0.0, "not uncomfortable"),
    (0.315, "a little uncomfortable"),
    (0.5, "fairly uncomfortable"),
    (0.8, "uncomfortable"),
    (1.25, "very uncomfortable"),
    (2.0, "extremely uncomfortable"),
)
MTVV_WINDOW = 1.0  # integration time of the running RMS, clause 6.3.1 of [1]_ [s]
# a settling time within this fraction of a step of a sample keeps that sample (rounding of
# settle / dt, e.g. 0.3 / 0.1 = 2.9999999999999996)
_SETTLE_GRID_RTOL = 1e-9


def wk_zpk():
    """Analog zeros, poles and gain of Wk (see Notes of the module), s in rad/s.

    Returns
    -------
    zeros : ndarray, shape (5,), complex
    poles : ndarray, shape (8,), complex
    gain : float
    """
    import scipy.signal  # scipy: not in the Snakefile's parse (the config checks import this module)

    w = {key: 2 * np.pi * value for key, value in WK_PARAMETERS.items() if key.startswith("f")}
    q = WK_PARAMETERS
    numerator = np.polymul(
        [w["f2"] ** 2 * w["f4"] ** 2 / w["f3"], 0.0, 0.0],  # H_h s^2, H_l w2^2, H_t w4^2 / w3
        np.polymul([1.0, w["f3"]], [1.0, w["f5"] / q["q5"], w["f5"] ** 2]),
    )
    denominator = np.polymul(
        np.polymul([1.0, w["f1"] / q["q1"], w["f1"] ** 2], [1.0, w["f2"] / q["q1"], w["f2"] ** 2]),
        np.polymul([1.0, w["f4"] / q["q4"], w["f4"] ** 2], [1.0, w["f6"] / q["q6"], w["f6"] ** 2]),
    )
    zeros, poles, gain = scipy.signal.tf2zpk(numerator, denominator)
    return zeros, poles, float(gain)


def wk_magnitude(frequency):
    """|Wk(f)|, the analog weighting of Annex A of [1]_. [-]

    Parameters
    ----------
    frequency : array_like
        f. [Hz]
    """
    import scipy.signal  # scipy: not in the Snakefile's parse

    f = np.asarray(frequency, dtype=float)
    _, response = scipy.signal.freqs_zpk(*wk_zpk(), worN=2 * np.pi * f.ravel())
    return np.abs(response).reshape(f.shape)


def wk_sos(dt):
    """Wk as digital second-order sections: the bilinear transform at step dt, no pre-warping.

    Parameters
    ----------
    dt : float
        Sample interval, below half the period of the 100 Hz band limit. [s]

    Returns
    -------
    ndarray, shape (4, 6)
        Rows (b0, b1, b2, 1, a1, a2) of ``scipy.signal.sosfilt``, run from a zero state.
    """
    import scipy.signal  # scipy: not in the Snakefile's parse

    dt = float(dt)
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"'dt' must be positive and finite; got {dt!r}")
    if 1 / dt <= 2 * WK_PARAMETERS["f2"]:
        raise ValueError(
            f"dt = {dt:g} s samples at {1 / dt:g} Hz, below twice the Wk band limit "
            f"{WK_PARAMETERS['f2']:g} Hz; expected dt < {0.5 / WK_PARAMETERS['f2']:g} s"
        )
    return scipy.signal.zpk2sos(*scipy.signal.bilinear_zpk(*wk_zpk(), fs=1 / dt))


def weight_acceleration(acceleration, dt, axis=-1):
    """Wk-weighted acceleration: the sections of :func:`wk_sos` from rest. [m/s^2]

    Parameters
    ----------
    acceleration : array_like, shape (..., n_t)
        Sampled vertical acceleration, uniform step. [m/s^2]
    dt : float
        Sample interval. [s]
    axis : int
        Time axis.

    Returns
    -------
    ndarray, the shape of ``acceleration``
    """
    import scipy.signal  # scipy: not in the Snakefile's parse

    return scipy.signal.sosfilt(wk_sos(dt), np.asarray(acceleration, dtype=float), axis=axis)


def settle_start(settle, dt, n_samples) -> int:
    """Index of the first sample at t = k dt >= ``settle``: the start of the stationary measures.

    Parameters
    ----------
    settle : float
        Settling time. [s]
    dt : float
        [s]
    n_samples : int
        Samples of the record, t = 0 included; at least one must lie at or after ``settle``.
    """
    settle = float(settle)
    if np.isfinite(settle) and settle >= 0:
        steps = settle / dt
        nearest = round(steps)
        on_grid = abs(steps - nearest) <= _SETTLE_GRID_RTOL * max(1.0, steps)
        start = nearest if on_grid else int(np.ceil(steps))
        if start < n_samples:
            return start
    raise ValueError(
        f"settling time {settle!r} s must lie in [0, {(n_samples - 1) * dt:g}] s, the record's span"
    )


def _settled(signal, dt, settle):
    """The samples at t >= settle (:func:`settle_start`), time on the last axis."""
    a = np.asarray(signal, dtype=float)
    return a[..., settle_start(settle, dt, a.shape[-1]) :]


def rms(signal, dt, settle=0.0):
    """RMS over the samples at t >= ``settle``: a_w for a weighted acceleration. [unit of signal]

    Parameters
    ----------
    signal : array_like, shape (..., n_t)
    dt : float
        [s]
    settle : float
        Time dropped at the start. [s]
    """
    a = _settled(signal, dt, settle)
    return np.sqrt(np.mean(a**2, axis=-1))


def vdv(signal, dt, settle=0.0):
    """Vibration dose value (sum a^4 dt)^(1/4), rectangle rule. [m/s^1.75]

    Parameters as :func:`rms`.
    """
    a = _settled(signal, dt, settle)
    return (np.sum(a**4, axis=-1) * dt) ** 0.25


def mtvv(signal, dt, settle=0.0, window=MTVV_WINDOW):
    """Maximum transient vibration value: the largest running RMS over ``window``. [m/s^2]

    The running RMS (linear integration, clause 6.3.1 of [1]_) is taken over every full window
    of round(window / dt) consecutive samples after ``settle``.
    """
    a = _settled(signal, dt, settle)
    n = int(round(window / dt))
    if n < 1 or n > a.shape[-1]:
        raise ValueError(f"the MTVV window of {window} s needs {n} samples; the signal has {a.shape[-1]}")
    energy = np.concatenate([np.zeros((*a.shape[:-1], 1)), np.cumsum(a**2, axis=-1)], axis=-1)
    running = (energy[..., n:] - energy[..., :-n]) / n
    return np.sqrt(np.maximum(running.max(axis=-1), 0.0))


def crest_factor(signal, dt, settle=0.0):
    """max |a| / RMS, both over t >= ``settle``. [-]"""
    a = _settled(signal, dt, settle)
    return np.abs(a).max(axis=-1) / np.sqrt(np.mean(a**2, axis=-1))


def comfort_metrics(acceleration, dt, settle=0.0):
    """ISO 2631-1 measures of a sampled vertical acceleration.

    The acceleration is weighted from t = 0 (:func:`weight_acceleration`). The stationary
    measures, a_w and the crest factor, use the samples at t >= ``settle``; the transients,
    VDV (a dose over the whole exposure) and MTVV, the whole record.

    Parameters
    ----------
    acceleration : array_like, shape (..., n_t)
        Unweighted body acceleration. [m/s^2]
    dt : float
        [s]
    settle : float
        Settling time of the stationary measures. [s]

    Returns
    -------
    dict of str to ndarray, shape (...)
        ``rms_weighted_body_acc`` a_w [m/s^2], ``vdv`` [m/s^1.75], ``mtvv`` [m/s^2],
        ``crest_factor`` [-].
    """
    weighted = weight_acceleration(acceleration, dt)
    return {
        "rms_weighted_body_acc": rms(weighted, dt, settle),
        "vdv": vdv(weighted, dt),
        "mtvv": mtvv(weighted, dt),
        "crest_factor": crest_factor(weighted, dt, settle),
    }


def comfort_label(a_w):
    """The comfort reaction of Annex C of [1]_ to a weighted RMS acceleration.

    Parameters
    ----------
    a_w : float or array_like
        [m/s^2]

    Returns
    -------
    str, or ndarray of str of the shape of ``a_w``
        A value in an overlap of two bands takes the more severe label (see COMFORT_BANDS).
    """
    values = np.asarray(a_w, dtype=float)
    if np.any(~np.isfinite(values)) or np.any(values < 0):
        raise ValueError(f"a_w must be finite and >= 0 m/s^2; got {a_w!r}")
    limits = np.array([limit for limit, _ in COMFORT_BANDS])
    labels = np.array([label for _, label in COMFORT_BANDS])
    found = labels[np.searchsorted(limits, values, side="right") - 1]
    return str(found) if found.ndim == 0 else found
