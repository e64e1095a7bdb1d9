"""International Roughness Index of a measured profile, ASTM E1926 / World Bank TP-46.

The IRI is the average rectified suspension slope |z_s' - z_u'| / V of the Golden Car, a
quarter car of fixed parameters per unit sprung mass, driven over the profile at 80 km/h
([1]_, [2]_, [3]_), in m/km.

Notes
-----
The rules of ASTM E1926, section 8, as implemented here for a uniformly spaced profile:

1. The profile, of sample interval dx, is smoothed by the 250 mm moving average
   (:meth:`SampledProfile.moving_average`, k = max(1, nint(0.25 / dx)) samples).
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

An irregularly spaced profile is taken for what it is, the piecewise-linear profile y(x)
through its samples, and every rule is applied to it exactly (no resampling onto a grid):

1'. The moving average, applied when the median interval would give k >= 2 by rule 1 (as for
   a uniform profile of that interval), is the continuous one over L = 0.25 m,
   ybar(x) = (1/L) int_{x-L/2}^{x+L/2} y(s) ds, on x in [L/2, length - L/2]. With
   Y(x) = int_0^x y the running integral, exact between samples as a quadratic
   (Y_j + y_j t + (y_{j+1} - y_j) t^2 / (2 dx_j) at t = x - x_j), ybar(x) = (Y(x + L/2) -
   Y(x - L/2)) / L; its slope is ybar'(x) = (y(x + L/2) - y(x - L/2)) / L, piecewise linear
   in x with corners only where x +- L/2 meets a sample. (The heights first lose the straight
   line through the end samples, which the average leaves unchanged, so that Y stays small.)
2'. The grid is the samples, the segment boundaries and, with the average, every x_j +- L/2:
   on each of its intervals the input slope is linear, from u_0 to u_1 (constant, the
   chord slope, without the average).
3'. The exact step over an interval of its own length, dt = dx_i / V, of zdot = A z + B u
   with u linear in time (first-order hold; zero-order hold when u_0 = u_1):
   Z_i = S Z_{i-1} + G0 B u_0 + G1 B (u_1 - u_0) / dt, S = expm(A dt),
   G0 = int_0^dt expm(A s) ds = A^-1 (S - I), G1 = int_0^dt expm(A (dt - s)) s ds
   = A^-1 (G0 - dt I). It is evaluated in the modes of A (distinct eigenvalues l_m: e^(l dt),
   (e^(l dt) - 1) / l, ((e^(l dt) - 1) / l - dt) / l, by series where |l dt| is small),
   vectorised over the intervals.
4'. The initial slope is (ybar(x_0 + a) - ybar(x_0)) / a over a = ``initial_length`` from the
   first grid point x_0, ybar exact there.
5'. Rule 6 with each value weighted by its interval: IRI = 1000 * sum_i |.| dx_i / sum_i dx_i
   over the intervals of a segment, which the inserted boundaries keep whole; on a uniform
   grid it is the sample average of rule 6. Without the average this is the semi-analytical
   solution of Sroubek, Sorel & Zak [4]_ (their method 2 without the box filter, which
   for irregular samples averages the samples within +-0.125 m rather than the profile).

A uniform profile keeps rules 1-6: its IRI is the standard's, to rounding.

The IRI responds to wavelengths from about the Golden Car's wheel hop at 80 km/h
(:data:`WHEEL_HOP_WAVELENGTH`, 2.0 m) to some 30 m: a profile whose samples lie more than a
quarter of the wheel-hop wavelength apart (:data:`MAX_INTERVAL`) cannot show the roughness
it measures, and :func:`iri` warns (:class:`IRIWarning`), as it does for segments that hold
no sample interval (left out of the result).

References
----------
.. [1] ASTM E1926-08. Standard practice for computing International Roughness Index of roads
   from longitudinal profile measurements.
.. [2] Sayers, M. W., Gillespie, T. D., Paterson, W. D. O. (1986). Guidelines for conducting
   and calibrating road roughness measurements. World Bank Technical Paper 46.
.. [3] Sayers, M. W. (1995). On the calculation of International Roughness Index from
   longitudinal road profile. Transportation Research Record 1501, 1-12.
.. [4] Sroubek, F., Sorel, M., Zak, J. (2021). Precise International Roughness Index
   calculation. International Journal of Pavement Research and Technology 15, 1413-1419.
   doi:10.1007/s42947-021-00097-z.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.signal

from qvm.road import KMH, MOVING_AVERAGE_BASE, RoadError, SampledProfile
from qvm.vehicle.model import state_matrices

__all__ = [
    "GOLDEN_CAR",
    "IRI_SPEED_KMH",
    "INITIAL_LENGTH",
    "INITIAL_STATES",
    "WHEEL_HOP_WAVELENGTH",
    "MAX_INTERVAL",
    "IRIResult",
    "IRIWarning",
    "golden_car_transition",
    "golden_car_steps",
    "polyline_average",
    "iri",
]

# the Golden Car of [1]_ per unit sprung mass, ordered as PARAMETER_NAMES (k_s, c_d, k_t, m_s, m_u)
GOLDEN_CAR = (63.3, 6.0, 653.0, 1.0, 0.15)
IRI_SPEED_KMH = 80.0  # simulated speed of the IRI [km/h]
INITIAL_LENGTH = 11.0  # the initial slope is the profile's mean slope over this length [m]
INITIAL_STATES = ("slope", "zero")  # the standard's initial state, and the car at rest
M_PER_KM = 1000.0  # slope [m/m] to IRI [m/km]
# the road wavelength of the Golden Car's wheel hop at 80 km/h, V 2 pi / sqrt((k_t + k_s) / m_u) [m]
WHEEL_HOP_WAVELENGTH = (
    IRI_SPEED_KMH * KMH * 2 * np.pi / np.sqrt((GOLDEN_CAR[2] + GOLDEN_CAR[0]) / GOLDEN_CAR[4])
)
# a sample interval longer than this cannot show the shortest waves the IRI responds to [m]
MAX_INTERVAL = WHEEL_HOP_WAVELENGTH / 4
# grid points of an irregular profile closer than this (relative to its length) are one point
MERGE_RTOL = 1e-12
# |l dt| below which the modal step factors come from their series (module Notes, rule 3')
SERIES_BELOW = 1e-2
# the modal recurrence is summed in chunks over which the fastest mode decays by at most e^-this
CHUNK_EXPONENT = 200.0


class IRIWarning(UserWarning):
    """A profile the IRI cannot be trusted on: samples too far apart, segments without samples."""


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
        """``[{start, end, iri}, ...]``, as ``qvm iri --json`` prints them (its ``segments``)."""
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


def golden_car_steps(dx, u0, u1, z0):
    """The Golden Car's states at the end of each interval, slope input linear over each (rule 3').

    Parameters
    ----------
    dx : ndarray, shape (n,)
        Interval lengths, > 0. [m]
    u0, u1 : ndarray, shape (n,)
        Profile slope at the start and end of each interval, linear in between. [-]
    z0 : array_like, shape (4,)
        State at the start of the first interval (z_u, z_s slopes and their rates). [-, -, 1/s, 1/s]

    Returns
    -------
    ndarray, shape (n, 4)
        The state at the end of each interval.
    """
    A, B = state_matrices(GOLDEN_CAR)
    lam, modes = np.linalg.eig(A[0])
    inverse = np.linalg.inv(modes)
    b = inverse @ B[0]
    dt = np.asarray(dx, dtype=float) / (IRI_SPEED_KMH * KMH)
    z = lam[None, :] * dt[:, None]
    t = dt[:, None]
    # (e^z - 1) / l and ((e^z - 1) / l - dt) / l; below |z| = 0.01 the subtraction would cost
    # up to 1e-14 / |z| of relative precision, so the few such intervals take the series
    g0 = (np.exp(z) - 1) / lam
    g1 = (g0 - t) / lam
    small = np.abs(z) < SERIES_BELOW
    if small.any():
        zs, ts = z[small], np.broadcast_to(t, z.shape)[small]
        g0[small] = ts * (1 + zs * (1 / 2 + zs * (1 / 6 + zs * (1 / 24 + zs / 120))))
        g1[small] = ts**2 * (1 / 2 + zs * (1 / 6 + zs * (1 / 24 + zs * (1 / 120 + zs / 720))))
    slope0, slope1 = np.asarray(u0, dtype=float)[:, None], np.asarray(u1, dtype=float)[:, None]
    forcing = b * (g0 * slope0 + g1 * (slope1 - slope0) / t)
    # w_i = e^(l dt_i) w_{i-1} + f_i, summed in closed form over chunks: with T the time from a
    # chunk's start, w_i = e^(l T_i) (w_start + sum_{k<=i} f_k e^(-l T_k))
    time = np.concatenate([[0.0], np.cumsum(dt)])
    span = CHUNK_EXPONENT / np.max(-lam.real)
    w = inverse @ np.asarray(z0, dtype=float)
    out = np.empty((dt.size, 4), dtype=complex)
    first = 0
    while first < dt.size:
        last = max(first + 1, int(np.searchsorted(time, time[first] + span, side="right")) - 1)
        last = min(last, dt.size)
        decay = np.exp(lam[None, :] * (time[first + 1 : last + 1] - time[first])[:, None])
        out[first:last] = decay * (w + np.cumsum(forcing[first:last] / decay, axis=0))
        w = out[last - 1]
        first = last
    return np.einsum("ij,kj->ik", out, modes).real  # out @ modes.T, faster for 4 columns


def polyline_average(x, y, base_length=MOVING_AVERAGE_BASE):
    """The continuous moving average of the piecewise-linear profile through (x, y) (rule 1').

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Sample distances (strictly increasing) and heights. [m]
    base_length : float
        Length L of the averaging window, centred. [m]

    Returns
    -------
    height, slope : callable
        ``height(t)`` = (1/L) int_{t-L/2}^{t+L/2} y and ``slope(t)`` its derivative, for t in
        [x_0 + L/2, x_n - L/2]. [m], [-]
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    half = base_length / 2
    steps = np.diff(x)
    # the average of a straight line is the line: it is taken out so that Y stays small
    span = x[-1] - x[0]
    line = y[0] + (y[-1] - y[0]) * (x - x[0]) / span
    rest = y - line
    running = np.concatenate([[0.0], np.cumsum(0.5 * (rest[1:] + rest[:-1]) * steps)])

    def integral(t):  # Y(t) = int_{x_0}^t of the piecewise-linear rest, exact (a quadratic per interval)
        j = np.clip(np.searchsorted(x, t, side="right") - 1, 0, x.size - 2)
        u = t - x[j]
        return running[j] + rest[j] * u + (rest[j + 1] - rest[j]) * u**2 / (2 * steps[j])

    def height(t):
        t = np.asarray(t, dtype=float)
        average = (integral(t + half) - integral(t - half)) / base_length
        return average + y[0] + (y[-1] - y[0]) * (t - x[0]) / span

    def slope(t):
        t = np.asarray(t, dtype=float)
        return (np.interp(t + half, x, y) - np.interp(t - half, x, y)) / base_length

    return height, slope


def _uniform(profile, moving_average, initial, initial_length):
    """Interval midpoints [m, from the profile's first sample], |z_s' - z_u'| and weights (rules 1-6)."""
    smooth = profile.moving_average() if moving_average else profile
    dx, y = smooth.spacing, smooth.height
    first = max(1, int(round(initial_length / dx)))
    if initial == "slope" and first >= y.size:
        raise RoadError(
            f"{profile.where}: IRI needs at least {initial_length:g} m of profile for its initial "
            f"state (initial_length); got {smooth.length:g} m after smoothing"
        )
    slope0 = (y[first] - y[0]) / (first * dx) if initial == "slope" else 0.0
    S, P = golden_car_transition(dx)
    relative = np.array([-1.0, 1.0, 0.0, 0.0])  # z_s - z_u
    # dlsim's output y[k] = C x[k] + D u[k]; with C = relative S and D = relative P it is
    # relative Z_{k+1}, the state after the interval's slope u[k] has acted
    system = (S, P[:, None], (relative @ S)[None, :], np.array([[relative @ P]]), dx)
    _, rectified, _ = scipy.signal.dlsim(system, np.diff(y) / dx, x0=np.array([slope0, slope0, 0.0, 0.0]))
    rectified = np.abs(rectified[:, 0])
    # a slope sample counts where the middle of its interval lies
    position = smooth.offset - profile.offset + 0.5 * (smooth.distance[1:] + smooth.distance[:-1])
    return position, rectified, np.ones(rectified.size)


def _irregular(profile, boundaries, moving_average, initial, initial_length):
    """Interval midpoints, |z_s' - z_u'| and interval lengths [m] of an irregular profile (rules 1'-5')."""
    x, y, length = profile.distance, profile.height, profile.length
    steps = np.diff(x)
    k = max(1, int(np.floor(MOVING_AVERAGE_BASE / np.median(steps) + 0.5)))  # rule 1's k at the median
    if moving_average and k >= 2:
        half = MOVING_AVERAGE_BASE / 2
        lo, hi = half, length - half
        if hi <= lo:
            raise RoadError(
                f"{profile.where}: the {MOVING_AVERAGE_BASE} m moving average needs a profile longer "
                f"than {MOVING_AVERAGE_BASE} m; got {length:g} m"
            )
        height, slope = polyline_average(x, y)
        grid = np.concatenate([x, x - half, x + half, boundaries, [lo, hi]])
    else:
        lo, hi = 0.0, length

        def height(t):
            return np.interp(t, x, y)

        slope = None
        grid = np.concatenate([x, boundaries])
    grid = np.unique(grid[(grid >= lo) & (grid <= hi)])
    keep = np.concatenate([[True], np.diff(grid) > MERGE_RTOL * max(1.0, length)])
    grid = grid[keep]
    grid[-1] = hi
    if initial == "slope" and grid[0] + initial_length > grid[-1]:
        raise RoadError(
            f"{profile.where}: IRI needs at least {initial_length:g} m of profile for its initial "
            f"state (initial_length); got {grid[-1] - grid[0]:g} m after smoothing"
        )
    dx = np.diff(grid)
    if slope is None:  # the profile's own chords: the slope is constant over each interval
        u0 = u1 = np.diff(height(grid)) / dx
    else:  # the average's slope, linear between grid points
        at = slope(grid)
        u0, u1 = at[:-1], at[1:]
    slope0 = 0.0
    if initial == "slope":
        slope0 = float((height(grid[0] + initial_length) - height(grid[0])) / initial_length)
    states = golden_car_steps(dx, u0, u1, [slope0, slope0, 0.0, 0.0])
    return 0.5 * (grid[1:] + grid[:-1]), np.abs(states[:, 1] - states[:, 0]), dx


def _warn_if_sparse(profile, n_segments, used):
    steps = np.diff(profile.distance)
    longest = float(steps.max())
    if longest > MAX_INTERVAL:
        n_long = int(np.count_nonzero(steps > MAX_INTERVAL))
        warnings.warn(
            f"{profile.where}: samples up to {longest:.4g} m apart ({n_long} of {steps.size} intervals "
            f"longer than {MAX_INTERVAL:.3g} m, a quarter of the Golden Car's wheel-hop wavelength at "
            f"{IRI_SPEED_KMH:g} km/h, {WHEEL_HOP_WAVELENGTH:.3g} m): the IRI does not see the roughness "
            "between samples; it needs a profile sampled densely, e.g. every 0.25 m",
            IRIWarning,
            stacklevel=3,
        )
    missing = n_segments - used.size
    if missing:
        warnings.warn(
            f"{profile.where}: {missing} of {n_segments} segments hold no sample interval and are left "
            "out of the result; give a longer --segment-length (segment_length) or a denser profile",
            IRIWarning,
            stacklevel=3,
        )


def iri(
    profile: SampledProfile,
    segment_length=None,
    *,
    moving_average=True,
    initial="slope",
    initial_length=INITIAL_LENGTH,
) -> IRIResult:
    """IRI of a profile by the rules of ASTM E1926 (module Notes), per segment.

    A uniformly spaced profile follows the standard's rules 1-6; an irregular one is the
    piecewise-linear profile through its samples, with the exact moving average and the exact
    step over each interval (rules 1'-5'), without resampling.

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

    Warns
    -----
    IRIWarning
        Samples more than :data:`MAX_INTERVAL` apart; segments with no sample interval (left out).
    """
    if initial not in INITIAL_STATES:
        raise RoadError(
            f"{profile.where}: 'initial' must be one of {', '.join(INITIAL_STATES)}; got {initial!r}"
        )
    if not (np.isfinite(initial_length) and initial_length > 0):
        raise RoadError(f"{profile.where}: 'initial_length' must be > 0 m; got {initial_length!r}")
    segment = profile.length if segment_length is None else float(segment_length)
    if not np.isfinite(segment) or segment <= 0:
        raise RoadError(f"{profile.where}: 'segment_length' must be > 0 m; got {segment_length!r}")
    n_segments = max(1, int(np.ceil(profile.length / segment - 1e-9)))
    if profile.spacing is not None:
        position, rectified, weight = _uniform(profile, moving_average, initial, initial_length)
    else:
        boundaries = segment * np.arange(1, n_segments)
        position, rectified, weight = _irregular(profile, boundaries, moving_average, initial, initial_length)
    # segments from the profile's first sample, in its own coordinates
    index = np.clip((position // segment).astype(int), 0, n_segments - 1)
    counts = np.bincount(index, weights=weight, minlength=n_segments)
    used = np.flatnonzero(counts)
    _warn_if_sparse(profile, n_segments, used)
    total = np.bincount(index, weights=rectified * weight, minlength=n_segments)
    start = used * segment
    end = np.minimum(start + segment, profile.length)
    return IRIResult(
        start=start + profile.offset, end=end + profile.offset, iri=M_PER_KM * total[used] / counts[used]
    )
