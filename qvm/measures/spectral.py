"""The frequency-domain route: stationary RMS responses of the linear model on an ISO 8608 road.

A vehicle at speed V meets the spatial PSD G_d(n) as the temporal one-sided PSD
G(f) = G_d(f / V) / V [m^2/Hz]. For the linear model each channel y has the one-sided PSD
|H_y(f)|^2 G(f) (H from :func:`qvm.vehicle.model.frequency_response`), and its stationary variance is

    sigma_y^2 = int_{V n_lo}^{V n_hi} |H_y(f)|^2 G(f) df,

the weighted body acceleration with |Wk(f)|^2 as an extra factor (:mod:`qvm.measures.comfort`). The
integral is taken by Simpson's rule in ln f over the road's band: exact up to quadrature, no
realisation noise and no start-up transient (the time domain needs a settling time for that).

Cross-check (tests/test_spectral.py): for w = 2 and an unbounded band the road velocity is
white, one-sided PSD 4 pi^2 G_d(n0) n0^2 V (two-sided 2 pi^2 G_d(n0) n0^2 V), and the
variances solve a Lyapunov equation.

References
----------
.. [1] ISO 8608:2016. Mechanical vibration -- Road surface profiles -- Reporting of measured
   data.
.. [2] ISO 2631-1:1997. Mechanical vibration and shock -- Evaluation of human exposure to
   whole-body vibration -- Part 1: General requirements.
.. [3] Newland, D. E. (1993). An introduction to random vibrations, spectral and wavelet
   analysis, 3rd ed. Chapter 7 (response spectra), chapter 5 (variance of an RMS estimate).
"""

from __future__ import annotations

import numpy as np

from qvm.measures.comfort import wk_magnitude, wk_zpk
from qvm.road import KMH, ISO8608Road, ISO8608Spectrum
from qvm.vehicle.model import frequency_response, state_matrices, static_tire_load
from qvm.vehicle.parameters import as_batch

__all__ = [
    "STATIONARY_METRICS",
    "POINTS_PER_DECADE",
    "frequency_grid",
    "response_psd",
    "stationary_rms",
    "rms_sampling_error",
    "settling_time",
]

# metric name -> response channel of qvm.vehicle.model.frequency_response
STATIONARY_METRICS = {
    "rms_body_acc": "a_s",
    "rms_weighted_body_acc": "a_s",
    "rms_tire_force": "f_tire",
    "dlc": "f_tire",
    "rms_travel": "travel",
}
# quadrature points per decade of frequency: a mode of damping ratio zeta has a half-power
# width of ~2 zeta in ln f; 400 per decade puts ~17 points across it at zeta = 0.05, and Simpson
# then agrees with 4000 per decade to < 1e-5 on the Table 3 corners (tests/test_spectral.py)
POINTS_PER_DECADE = 400
# parameter sets evaluated together: bounds the (runs x frequencies) complex arrays to ~20 MB
CHUNK_RUNS = 1024
# settling_time: transients must decay to this fraction of their initial size [-]
SETTLE_TOLERANCE = 1e-3


def _spectrum(road) -> ISO8608Spectrum:
    if isinstance(road, ISO8608Road):
        return road.spectrum
    if isinstance(road, ISO8608Spectrum):
        return road
    raise TypeError(f"expected an ISO8608Spectrum or ISO8608Road; got {type(road).__name__}")


def frequency_grid(road, speed_kmh, points_per_decade=POINTS_PER_DECADE):
    """Geometric frequency grid over the band met at the speed, edges included. [Hz]

    Returns
    -------
    ndarray, shape (n_f,)
    """
    lo, hi = np.array(_spectrum(road).band) * speed_kmh * KMH
    n = max(3, int(np.ceil(np.log10(hi / lo) * points_per_decade)) + 1)
    return np.geomspace(lo, hi, n)


def response_psd(params, road, speed_kmh, frequency):
    """One-sided PSD of every stationary metric's signal on the road.

    Parameters
    ----------
    params : Vehicle or array_like, shape (n_runs, 5)
    road : ISO8608Spectrum or ISO8608Road
    speed_kmh : float
        [km/h]
    frequency : array_like, shape (n_f,)
        [Hz]

    Returns
    -------
    dict of str to ndarray, shape (n_runs, n_f)
        ``a_s`` [(m/s^2)^2/Hz], ``a_w`` (Wk-weighted a_s), ``f_tire`` [N^2/Hz], ``travel`` [m^2/Hz].
    """
    f = np.asarray(frequency, dtype=float)
    road_psd = _spectrum(road).temporal_psd(f, speed_kmh)
    gains = np.abs(frequency_response(params, 2 * np.pi * f, ("a_s", "f_tire", "travel"))) ** 2
    psd = {name: gains[..., i] * road_psd for i, name in enumerate(("a_s", "f_tire", "travel"))}
    psd["a_w"] = psd["a_s"] * wk_magnitude(f) ** 2
    return psd


def stationary_rms(params, road, speed_kmh, *, points_per_decade=POINTS_PER_DECADE):
    """Stationary RMS of the linear model's responses on an ISO 8608 road, by quadrature.

    Parameters
    ----------
    params : Vehicle or array_like, shape (n_runs, 5)
    road : ISO8608Spectrum or ISO8608Road
        Only its spectrum counts (G_d(n0), waviness, band), not the realisation.
    speed_kmh : float
        [km/h]
    points_per_decade : int
        Quadrature density (see POINTS_PER_DECADE).

    Returns
    -------
    dict of str to ndarray, shape (n_runs,)
        ``rms_body_acc`` [m/s^2], ``rms_weighted_body_acc`` a_w [m/s^2], ``rms_tire_force`` [N],
        ``dlc`` RMS(f_tire) / (g (m_s + m_u)) [-], ``rms_travel`` [m].
    """
    from scipy.integrate import simpson  # on use: the Snakefile imports this module (0.3 s)

    p = as_batch(params)
    f = frequency_grid(road, speed_kmh, points_per_decade)
    signals = {
        "rms_body_acc": "a_s",
        "rms_weighted_body_acc": "a_w",
        "rms_tire_force": "f_tire",
        "rms_travel": "travel",
    }
    out = {name: np.empty(p.shape[0]) for name in signals}
    for start in range(0, p.shape[0], CHUNK_RUNS):
        chunk = slice(start, start + CHUNK_RUNS)
        psd = response_psd(p[chunk], road, speed_kmh, f)
        for name, signal in signals.items():
            out[name][chunk] = np.sqrt(simpson(psd[signal] * f, x=np.log(f), axis=-1))
    out["dlc"] = out["rms_tire_force"] / static_tire_load(p)
    return {name: out[name] for name in STATIONARY_METRICS}


def rms_sampling_error(params, road, speed_kmh, duration, *, points_per_decade=POINTS_PER_DECADE):
    """Relative standard deviation of an RMS estimated from one record of ``duration``.

    For a stationary Gaussian signal of one-sided PSD S(f) observed over T, the sample
    variance has relative variance int S^2 df / (T (int S df)^2) = 1 / (B T), B the
    statistical bandwidth (Newland [3]_, ch. 5: 2 B T independent samples); the RMS has half
    its relative standard deviation: 1 / (2 sqrt(B T)). A random-phase road of fixed
    amplitudes scatters less (its variance over the whole road is exact), so this bounds it.

    Returns
    -------
    dict of str to ndarray, shape (n_runs,)
        The relative standard deviation of ``rms_body_acc``, ``rms_weighted_body_acc``,
        ``rms_tire_force`` (also that of ``dlc``) and ``rms_travel``. [-]
    """
    from scipy.integrate import simpson  # scipy: not in the Snakefile's parse

    f = frequency_grid(road, speed_kmh, points_per_decade)
    psd = response_psd(params, road, speed_kmh, f)
    signals = {
        "rms_body_acc": "a_s",
        "rms_weighted_body_acc": "a_w",
        "rms_tire_force": "f_tire",
        "rms_travel": "travel",
    }
    out = {}
    for name, signal in signals.items():
        power = simpson(psd[signal] * f, x=np.log(f), axis=-1)
        square = simpson(psd[signal] ** 2 * f, x=np.log(f), axis=-1)
        out[name] = 0.5 * np.sqrt(square / duration) / power
    out["dlc"] = out["rms_tire_force"]
    return {name: out[name] for name in STATIONARY_METRICS}


def settling_time(params, weighted=True, tolerance=SETTLE_TOLERANCE):
    """Time for the start-up transient to decay to ``tolerance``: ln(1/tol) / slowest decay rate. [s]

    The slowest rate is min -Re(lambda) over the eigenvalues of A and, when ``weighted``, the
    poles of Wk (its 0.4 Hz high pass, 1.78 1/s, is then usually the slowest: 3.9 s at 1e-3).

    Returns
    -------
    ndarray, shape (n_runs,)
    """
    A, _ = state_matrices(params)
    rate = -np.linalg.eigvals(A).real.max(axis=1)
    if weighted:
        rate = np.minimum(rate, -wk_zpk()[1].real.max())
    return np.log(1 / tolerance) / rate
