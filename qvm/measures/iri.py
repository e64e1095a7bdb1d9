"""International Roughness Index of a measured profile, ASTM E1926 / World Bank TP-46.

The IRI is the average rectified suspension slope |z_s' - z_u'| / V of the Golden Car, a
quarter car of fixed parameters per unit sprung mass, driven over the profile at 80 km/h
([1]_, [2]_, [3]_), in m/km.

Notes
-----
The rules of ASTM E1926, section 8, as implemented here:

1. The profile is put on a uniform grid of interval dx (linear interpolation where the
   spacing is irregular, :meth:`SampledProfile.resampled`) and smoothed by the 250 mm moving
   average (:meth:`SampledProfile.moving_average`, k = max(1, round(0.25 / dx)) samples).
2. The input is the profile slope over each interval, y'_i = (y_i - y_{i-1}) / dx, held
   constant over the interval (equivalently, the height linear between samples).
3. The model is the Golden Car, k_t/m_s = 653, k_s/m_s = 63.3, c/m_s = 6.0, m_u/m_s = 0.15
   (1/s^2, 1/s^2, 1/s, -), i.e. :func:`qvm.vehicle.model.state_matrices` of those numbers with m_s = 1.
   Driven by the slope, its states are the slopes of z_u and z_s and their rates.
4. The exact discrete transition over one interval, dt = dx / V: Z_i = S Z_{i-1} + P y'_i
   with S = expm(A dt) and P = A^-1 (S - I) B (zero-order hold, ``scipy.signal.cont2discrete``).
5. Initial state (``initial="slope"``, the standard's): both slopes equal the profile's mean
   slope over the first 11 m, (y_a - y_0) / 11 m at the sample a at 11 m, both rates zero: the
   Golden Car's steady state on a ramp of that slope, so a profile's overall grade adds no
   roughness (ASTM E1926 section 8.3; [2]_, its program's Z1 = Z3 = (Y(a) - Y(1)) / 11). The
   averaging length is ``initial_length``. ``initial="zero"`` starts the car at rest on a level
   road instead (all four states zero): a grade at the start then enters as a step of slope and
   its transient counts, as it does in implementations that start from rest.
6. The sample-point average of the standard: IRI = 1000 * sum_i |Z_i[z_s] - Z_i[z_u]| / n over
   the n slopes of a segment [m/km] (not the integral of the continuous definition). The
   model runs once over the whole profile; each segment averages its own samples.

References
----------
.. [1] ASTM E1926-08. Standard practice for computing International Roughness Index of roads
   from longitudinal profile measurements.
.. [2] Sayers, M. W., Gillespie, T. D., Paterson, W. D. O. (1986). Guidelines for conducting
   and calibrating road roughness measurements. World Bank Technical Paper 46.
.. [3] Sayers, M. W. (1995). On the calculation of International Roughness Index from
   longitudinal road profile. Transportation Research Record 1501, 1-12.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from qvm.road import KMH, RoadError, SampledProfile
from qvm.vehicle.model import state_matrices

__all__ = [
    "GOLDEN_CAR",
    "IRI_SPEED_KMH",
    "INITIAL_LENGTH",
    "INITIAL_STATES",
    "IRIResult",
    "golden_car_transition",
    "iri",
]

# the Golden Car of [1]_ per unit sprung mass, ordered as PARAMETER_NAMES (k_s, c_d, k_t, m_s, m_u)
GOLDEN_CAR = (63.3, 6.0, 653.0, 1.0, 0.15)
IRI_SPEED_KMH = 80.0  # simulated speed of the IRI [km/h]
INITIAL_LENGTH = 11.0  # the initial slope is the profile's mean slope over this length [m]
INITIAL_STATES = ("slope", "zero")  # the standard's initial state, and the car at rest
M_PER_KM = 1000.0  # slope [m/m] to IRI [m/km]


@dataclass(frozen=True)
class IRIResult:
    """IRI per segment, distances in the profile's own coordinates (its offset added).

    Attributes
    ----------
    start, end : ndarray, shape (n_segments,)
        [m]
    iri : ndarray, shape (n_segments,)
        [m/km]
    """

    start: np.ndarray
    end: np.ndarray
    iri: np.ndarray

    def records(self) -> list[dict]:
        """``[{start, end, iri}, ...]``, as ``qvm iri --json`` prints them."""
        return [
            {"start": float(a), "end": float(b), "iri": float(c)}
            for a, b, c in zip(self.start, self.end, self.iri, strict=True)
        ]


def golden_car_transition(dx):
    """S and P of rule 4 (module Notes) for a sample interval, state (z_u, z_s, v_u, v_s).

    Parameters
    ----------
    dx : float
        [m]

    Returns
    -------
    S : ndarray, shape (4, 4)
    P : ndarray, shape (4,)
    """
    A, B = state_matrices(GOLDEN_CAR)
    dt = dx / (IRI_SPEED_KMH * KMH)
    S, P, *_ = scipy.signal.cont2discrete((A[0], B[0][:, None], np.eye(4), np.zeros((4, 1))), dt, "zoh")
    return S, P[:, 0]


def iri(
    profile: SampledProfile,
    segment_length=None,
    *,
    moving_average=True,
    initial="slope",
    initial_length=INITIAL_LENGTH,
) -> IRIResult:
    """IRI of a profile by the rules of ASTM E1926 (module Notes), per segment.

    Parameters
    ----------
    profile : SampledProfile
        Heights over distance, at least ``initial_length`` long with ``initial="slope"``. [m]
    segment_length : float, optional
        Report the IRI of consecutive segments of this length from the profile's start (the
        last one may be shorter); default one segment, the whole profile. [m]
    moving_average : bool
        Apply the 250 mm moving average (rule 1); False for a profile already smoothed.
    initial : {"slope", "zero"}
        The Golden Car's initial state (rule 5): ``"slope"`` (the standard's) on a ramp of the
        profile's mean slope over the first ``initial_length``; ``"zero"`` at rest, level.
    initial_length : float
        Length over which ``"slope"`` averages the slope; the standard's 11 m by default. [m]

    Returns
    -------
    IRIResult
    """
    if initial not in INITIAL_STATES:
        raise RoadError(
            f"{profile.where}: 'initial' must be one of {', '.join(INITIAL_STATES)}; got {initial!r}"
        )
    if not (np.isfinite(initial_length) and initial_length > 0):
        raise RoadError(f"{profile.where}: 'initial_length' must be > 0 m; got {initial_length!r}")
    uniform = profile if profile.spacing is not None else profile.resampled()
    smooth = uniform.moving_average() if moving_average else uniform
    dx, y = smooth.spacing, smooth.height
    first = max(1, int(round(initial_length / dx)))
    if initial == "slope" and first >= y.size:
        raise RoadError(
            f"{profile.where}: IRI needs at least {initial_length:g} m of profile for its initial "
            f"state (initial_length); got {smooth.length:g} m after smoothing"
        )
    segment = profile.length if segment_length is None else float(segment_length)
    if not np.isfinite(segment) or segment <= 0:
        raise RoadError(f"{profile.where}: 'segment_length' must be > 0 m; got {segment_length!r}")
    slope0 = (y[first] - y[0]) / (first * dx) if initial == "slope" else 0.0
    S, P = golden_car_transition(dx)
    relative = np.array([-1.0, 1.0, 0.0, 0.0])  # z_s - z_u
    # dlsim's output y[k] = C x[k] + D u[k]; with C = relative S and D = relative P it is
    # relative Z_{k+1}, the state after the interval's slope u[k] has acted
    system = (S, P[:, None], (relative @ S)[None, :], np.array([[relative @ P]]), dx)
    _, rectified, _ = scipy.signal.dlsim(system, np.diff(y) / dx, x0=np.array([slope0, slope0, 0.0, 0.0]))
    rectified = np.abs(rectified[:, 0])
    # segments from the profile's first sample, in its own coordinates; a slope sample counts
    # where the middle of its interval lies
    position = smooth.offset - profile.offset + 0.5 * (smooth.distance[1:] + smooth.distance[:-1])
    n_segments = max(1, int(np.ceil(profile.length / segment - 1e-9)))
    index = np.clip((position // segment).astype(int), 0, n_segments - 1)
    counts = np.bincount(index, minlength=n_segments)
    used = np.flatnonzero(counts)
    total = np.bincount(index, weights=rectified, minlength=n_segments)
    start = used * segment
    end = np.minimum(start + segment, profile.length)
    return IRIResult(
        start=start + profile.offset, end=end + profile.offset, iri=M_PER_KM * total[used] / counts[used]
    )
