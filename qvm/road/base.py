"""The road interface and the roads defined by formulas: the paper's cosine bumps, a sine in time.

A vehicle at constant speed v sees z_r(t) = z(v t). Every profile also reports its
*breakpoints*, the instants where the road or one of its first two derivatives is not
smooth (bump edges, sample points of a measured profile), so that a step-size-controlled
solver can be stopped there instead of stepping over a bump.

The paper's road (Table 2 in [1]_): bumps of 1.39 m starting at 11.11 m and 23.61 m, heights
0.05 m and 0.10 m, road length 27.78 m. Eq. (15) writes each bump in time; written in space
it is the same at every speed.

References
----------
.. [1] Lajqi, S. et al. (2012). Modeling, simulation and sensitive analyzing of the terrain
   vehicle suspension system.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "KMH",
    "PAPER_BUMPS",
    "PAPER_ROAD_LENGTH",
    "Bump",
    "Road",
    "CosineBumps",
    "SineInTime",
    "RoadError",
    "paper_road",
]

KMH = 1 / 3.6  # one km/h in m/s
PAPER_BUMPS = ((11.11, 1.39, 0.05), (23.61, 1.39, 0.10))  # (start [m], length [m], height [m])
PAPER_ROAD_LENGTH = 27.78  # [m]


class RoadError(ValueError):
    """A road definition or road file breaks a rule; the message names what and where."""


def _speed_ms(speed_kmh):
    if speed_kmh is None:
        raise RoadError("a road defined in space needs a speed; got speed_kmh=None")
    speed = float(speed_kmh)
    if not np.isfinite(speed) or speed <= 0:
        raise RoadError(f"speed must be positive and finite; expected speed_kmh > 0 instead of {speed_kmh!r}")
    return speed * KMH


class Road:
    """Base class: a road height that a vehicle samples in time."""

    def elevation(self, timepts, speed_kmh=None):
        """Road height z_r at the given times. [m]

        Parameters
        ----------
        timepts : array_like, shape (n,)
            Time. [s]
        speed_kmh : float
            Vehicle speed. [km/h]
        """
        raise NotImplementedError

    def breakpoints(self, speed_kmh=None, t_end=np.inf):
        """Instants in (0, t_end) where the road is not smooth. [s]"""
        return np.empty(0)

    def traverse_time(self, speed_kmh=None):
        """Time to reach the end of the road's features (0 for a road defined in time). [s]"""
        return 0.0


@dataclass(frozen=True)
class SineInTime(Road):
    """z_r(t) = amplitude sin(omega t), the paper's verification input (0.1 sin 2t).

    Parameters
    ----------
    amplitude : float
        [m]
    omega : float
        Angular frequency. [rad/s]
    """

    amplitude: float = 0.1
    omega: float = 2.0

    def __post_init__(self):
        for key in ("amplitude", "omega"):
            value = getattr(self, key)
            if not np.isfinite(value):
                raise RoadError(f"sine road: '{key}' must be finite; got {value!r}")
        if self.omega <= 0:
            raise RoadError(f"sine road: 'omega' must be positive; got {self.omega!r}")

    def elevation(self, timepts, speed_kmh=None):
        return self.amplitude * np.sin(self.omega * np.asarray(timepts, dtype=float))


@dataclass(frozen=True)
class Bump:
    """A cosine bump: H/2 (1 - cos(2 pi (x - x0)/L)) on [x0, x0 + L].

    Parameters
    ----------
    start : float
        x0, distance from the road's origin. [m]
    length : float
        L. [m]
    height : float
        H; negative for a pothole. [m]
    """

    start: float
    length: float
    height: float


class CosineBumps(Road):
    """Flat road with cosine bumps (eq. (15) in [1]_, written in space).

    Parameters
    ----------
    bumps : sequence of Bump or (start, length, height) or mappings with those keys
        [m]
    length : float, optional
        Road length, for bookkeeping (defaults to the end of the last bump). [m]
    """

    def __init__(self, bumps, length=None):
        parsed = []
        for i, bump in enumerate(bumps):
            if isinstance(bump, dict):
                unknown = set(bump) - {"start", "length", "height"}
                missing = {"start", "length", "height"} - set(bump)
                if unknown or missing:
                    raise RoadError(
                        f"road.bumps[{i}]: expected keys start, length, height; "
                        f"missing {sorted(missing)}, unknown {sorted(unknown)}"
                    )
                bump = Bump(**bump)
            elif not isinstance(bump, Bump):
                bump = Bump(*bump)
            for key in ("start", "length", "height"):
                value = getattr(bump, key)
                if (
                    isinstance(value, bool)
                    or not isinstance(value, (int, float, np.floating))
                    or not np.isfinite(value)
                ):
                    raise RoadError(f"road.bumps[{i}].{key} must be a finite number; got {value!r}")
            if bump.start < 0:
                raise RoadError(f"road.bumps[{i}].start must be >= 0 m; got {bump.start!r}")
            if bump.length <= 0:
                raise RoadError(f"road.bumps[{i}].length must be > 0 m; got {bump.length!r}")
            parsed.append(Bump(float(bump.start), float(bump.length), float(bump.height)))
        parsed.sort(key=lambda b: b.start)
        for a, b in zip(parsed, parsed[1:], strict=False):
            if b.start < a.start + a.length:
                raise RoadError(
                    f"road bumps overlap: one at {a.start} m (length {a.length} m) and one at {b.start} m"
                )
        self.bumps = tuple(parsed)
        end = max((b.start + b.length for b in parsed), default=0.0)
        self.length = float(end if length is None else length)
        if self.length < end:
            raise RoadError(
                f"road.length = {self.length} m is shorter than the end of the last bump at {end} m"
            )

    def __repr__(self):
        return f"CosineBumps(bumps={list(self.bumps)!r}, length={self.length!r})"

    @classmethod
    def from_config(cls, road: dict) -> CosineBumps:
        """The road of a study config's ``road`` key (``bumps`` list and ``length``)."""
        return cls(road["bumps"], length=road.get("length"))

    def height_at(self, distance):
        """Road height over distance. [m]"""
        x = np.asarray(distance, dtype=float)
        z = np.zeros_like(x)
        for b in self.bumps:
            inside = (x >= b.start) & (x <= b.start + b.length)
            z = np.where(inside, 0.5 * b.height * (1 - np.cos(2 * np.pi * (x - b.start) / b.length)), z)
        return z

    def elevation(self, timepts, speed_kmh=None):
        return self.height_at(_speed_ms(speed_kmh) * np.asarray(timepts, dtype=float))

    def breakpoints(self, speed_kmh=None, t_end=np.inf):
        v = _speed_ms(speed_kmh)
        edges = np.array([e for b in self.bumps for e in (b.start, b.start + b.length)]) / v
        return edges[(edges > 0) & (edges < t_end)]

    def traverse_time(self, speed_kmh=None):
        return self.length / _speed_ms(speed_kmh)


def _is_number(text) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def paper_road() -> CosineBumps:
    """The double cosine bump road of Table 2 in [1]_."""
    return CosineBumps(PAPER_BUMPS, length=PAPER_ROAD_LENGTH)
