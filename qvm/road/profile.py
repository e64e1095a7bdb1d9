"""Measured road profiles: heights at distances, read from CSV, with the options of ASTM E1926.

References
----------
.. [1] ASTM E1926-08. Standard practice for computing International Roughness Index of roads
   from longitudinal profile measurements. Section 8.2 (250 mm moving average).
"""

from __future__ import annotations

import csv
import warnings
from pathlib import Path

import numpy as np

from qvm.road.base import Road, RoadError, _is_number, _speed_ms
from qvm.schemas import PlausibilityWarning

__all__ = [
    "MOVING_AVERAGE_BASE",
    "MAX_ABS_HEIGHT",
    "MAX_DISTANCE",
    "ROUGHNESS_BASE",
    "PLAUSIBLE_MAX_ROUGHNESS",
    "SampledProfile",
    "warn_unit_slip",
]

# ASTM E1926, 8.2: base length of the moving average applied to a profile before IRI [m]
MOVING_AVERAGE_BASE = 0.25
# sample intervals within this relative slack of their mean count as uniform
UNIFORM_RTOL = 1e-6
# the largest |height| and distance a profile may hold: no road rises or falls 10 km, none is
# 10 000 km long; beyond, a value is a corrupt file (1e300 overflows the solver's states) [m]
MAX_ABS_HEIGHT = 1.0e4
MAX_DISTANCE = 1.0e7
# The unit of a profile is judged from its roughness, not its elevation: a measured profile on a
# grade or a hill rises metres over its length. Roughness: the RMS of the height about its moving
# mean over ROUGHNESS_BASE (wavelengths above it, grades and hills, are left out). An ISO 8608
# road of class H, the roughest, has 0.21 m (class A 1.6 mm, class C 6.4 mm); the same class A
# road written in millimetres, 1.6 "m". Above PLAUSIBLE_MAX_ROUGHNESS a profile is most likely in
# millimetres.
ROUGHNESS_BASE = 10.0  # [m]
PLAUSIBLE_MAX_ROUGHNESS = 0.5  # [m]


class SampledProfile(Road):
    """A measured or generated profile: heights at distances, linear in between.

    Before the first and after the last sample the road holds the end heights. A profile must
    start at 0 m: one that starts elsewhere is refused unless ``allow_offset`` is given, which
    measures the road's distance from the first sample (``offset`` keeps the original start),
    rather than adding a silent flat lead-in. Irregular spacing is allowed: the road is linear
    between samples either way; :meth:`resampled` puts it on a uniform grid by linear
    interpolation, as :meth:`moving_average` needs (the IRI takes an irregular profile as it is).

    Parameters
    ----------
    distance : array_like, shape (n,)
        Strictly increasing, n >= 2, first sample at 0 unless ``allow_offset``. [m]
    height : array_like, shape (n,)
        [m]
    where : str
        Names the source (file) in messages.
    allow_offset : bool
        Accept a first sample away from 0 m and shift the profile to start there.
    offset : float
        Original coordinate of the road's 0 m, added to ``offset`` found by ``allow_offset``. [m]

    Attributes
    ----------
    distance, height : ndarray, shape (n,)
        [m]
    offset : float
        Coordinate in the source of the road's 0 m. [m]
    """

    def __init__(self, distance, height, *, where="road profile", allow_offset=False, offset=0.0):
        x = np.asarray(distance, dtype=float)
        z = np.asarray(height, dtype=float)
        if x.ndim != 1 or x.shape != z.shape:
            raise RoadError(
                f"{where}: distance and height must be 1-D of one length; got {x.shape} and {z.shape}"
            )
        if x.size < 2:
            raise RoadError(f"{where}: needs at least 2 samples; got {x.size}")
        for name, arr, limit in (("distance", x, MAX_DISTANCE), ("height", z, MAX_ABS_HEIGHT)):
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise RoadError(f"{where}: '{name}' must be finite; sample {bad[0]} is {float(arr[bad[0]])}")
            bad = np.flatnonzero(np.abs(arr) > limit)
            if bad.size:
                raise RoadError(
                    f"{where}: '{name}' of sample {bad[0]} is {float(arr[bad[0]]):g} m; expected |{name}| <= "
                    f"{limit:g} m (a profile in metres)"
                )
        steps = np.flatnonzero(np.diff(x) <= 0)
        if steps.size:
            i = steps[0]
            raise RoadError(
                f"{where}: 'distance' must be strictly increasing; sample {i + 1} ({x[i + 1]} m) "
                f"does not exceed sample {i} ({x[i]} m)"
            )
        if x[0] != 0 and not allow_offset:
            raise RoadError(
                f"{where}: 'distance' must start at 0 m; the first sample is at {x[0]} m "
                "(allow an offset to measure the road from its first sample)"
            )
        self.where = where
        self.offset = float(offset + x[0])
        self.distance = x - x[0]
        self.height = z
        self.length = float(self.distance[-1])

    def __repr__(self):
        return f"SampledProfile(n={self.distance.size}, length={self.length} m, offset={self.offset} m)"

    @classmethod
    def from_csv(cls, path, *, allow_offset=False, moving_average=False):
        """Read a CSV with a header ``distance,height`` (metres, one sample a row).

        Blank lines and lines starting with ``#`` are skipped. Every message names the file,
        the row (its line in the file) and the column.

        Parameters
        ----------
        path : str or Path
        allow_offset : bool
            Accept a profile whose first distance is not 0 m (see the class docstring).
        moving_average : bool
            Smooth by the 250 mm moving average of ASTM E1926 (:meth:`moving_average`).
        """
        distance, height = _read_profile_csv(Path(path))
        profile = cls(distance, height, where=str(path), allow_offset=allow_offset)
        return profile.moving_average() if moving_average else profile

    @property
    def spacing(self) -> float | None:
        """Sample interval if the samples are uniformly spaced (relative slack 1e-6), else None. [m]"""
        steps = np.diff(self.distance)
        mean = self.length / steps.size
        return float(mean) if np.all(np.abs(steps - mean) <= UNIFORM_RTOL * mean) else None

    def resampled(self, spacing=None) -> SampledProfile:
        """The profile on a uniform grid from 0 m, heights by linear interpolation.

        Parameters
        ----------
        spacing : float, optional
            Grid interval (the grid stops at the last whole interval); default the median
            sample interval, adjusted to divide the length. [m]
        """
        if spacing is None:
            spacing = self.length / max(1, round(self.length / np.median(np.diff(self.distance))))
        step = float(spacing)
        if not np.isfinite(step) or step <= 0:
            raise RoadError(f"{self.where}: resampling 'spacing' must be > 0 m; got {spacing!r}")
        n = int(np.floor(self.length / step * (1 + UNIFORM_RTOL))) + 1
        x = np.arange(n) * step
        return SampledProfile(
            x, np.interp(x, self.distance, self.height), where=self.where, offset=self.offset
        )

    def moving_average(self, base_length=MOVING_AVERAGE_BASE) -> SampledProfile:
        """The moving average of ASTM E1926, section 8.2, over ``base_length``.

        k = max(1, nint(base_length / dx)) consecutive samples are averaged (halves up); an irregular
        profile is first resampled at its median interval (:meth:`resampled`). The profile
        loses k - 1 samples; each average is placed at the centre of its window, so ``offset``
        grows by (k - 1) dx / 2 and the road keeps its place in the source's coordinates.

        Parameters
        ----------
        base_length : float
            Length of the averaging window. [m]
        """
        uniform = self if self.spacing is not None else self.resampled()
        dx = uniform.spacing
        k = max(1, int(np.floor(base_length / dx + 0.5)))  # nint of the standard: halves round up
        if uniform.distance.size - k + 1 < 2:
            raise RoadError(
                f"{self.where}: the {base_length} m moving average needs at least {k + 1} samples "
                f"at {dx} m; got {uniform.distance.size}"
            )
        window = np.ones(k) / k
        smooth = np.convolve(uniform.height, window, mode="valid")
        x = uniform.distance[: smooth.size]
        return SampledProfile(x, smooth, where=self.where, offset=uniform.offset + (k - 1) * dx / 2)

    def roughness(self, base_length=ROUGHNESS_BASE) -> float:
        """RMS of the height about its moving mean over ``base_length``: the roughness without
        the grade. [m]

        The mean is taken over whole windows of the profile on a uniform grid (:meth:`resampled`
        at the median interval); a profile shorter than two windows is taken about its
        least-squares line instead.

        Parameters
        ----------
        base_length : float
            Window of the moving mean: longer wavelengths count as grade, not roughness. [m]
        """
        uniform = self if self.spacing is not None else self.resampled()
        x, z = uniform.distance, uniform.height
        k = int(round(base_length / uniform.spacing))
        if k < 2 or 2 * k > z.size:
            residual = z - np.polyval(np.polyfit(x, z, 1), x)
        else:
            mean = np.convolve(z, np.ones(k) / k, mode="valid")
            residual = z[(k - 1) // 2 : (k - 1) // 2 + mean.size] - mean
        return float(np.sqrt(np.mean(residual**2)))

    def height_at(self, distance):
        """Road height over distance. [m]"""
        return np.interp(np.asarray(distance, dtype=float), self.distance, self.height)

    def elevation(self, timepts, speed_kmh=None):
        return self.height_at(_speed_ms(speed_kmh) * np.asarray(timepts, dtype=float))

    def breakpoints(self, speed_kmh=None, t_end=np.inf):
        t = self.distance / _speed_ms(speed_kmh)
        return t[(t > 0) & (t < t_end)]

    def traverse_time(self, speed_kmh=None):
        return self.length / _speed_ms(speed_kmh)


def warn_unit_slip(profile: SampledProfile, where=None) -> bool:
    """Warn (:class:`qvm.schemas.PlausibilityWarning`) if a profile looks written in millimetres.

    Judged from :meth:`SampledProfile.roughness`, not the elevation: a profile whose roughness
    is above :data:`PLAUSIBLE_MAX_ROUGHNESS` (2.4 times that of an ISO 8608 class H road) is far
    rougher than any road. Returns whether it warned.
    """
    rough = profile.roughness()
    if rough <= PLAUSIBLE_MAX_ROUGHNESS:
        return False
    warnings.warn(
        f"{where or profile.where}: the profile's roughness (RMS height about its {ROUGHNESS_BASE:g} m "
        f"moving mean) is {rough:.3g} m, implausible for a road (plausible: up to "
        f"{PLAUSIBLE_MAX_ROUGHNESS:g} m; an ISO 8608 class H road has 0.21 m); qvm expects metres: "
        f"heights in millimetres? ({rough:.3g} mm would be {rough / 1000:.3g} m)",
        PlausibilityWarning,
        stacklevel=2,
    )
    return True


def _read_profile_csv(path):
    """Distances and heights of a profile CSV; refuses what :meth:`SampledProfile.from_csv` says."""
    if not path.is_file():
        raise RoadError(f"{path}: road file not found")
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        raise RoadError(f"{path}: not a text file; expected CSV with a header 'distance,height'") from None
    lines = [
        (lineno, line)
        for lineno, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines:
        raise RoadError(f"{path}: empty road file; expected a header 'distance,height'")
    (header_lineno, header_line), body = lines[0], lines[1:]
    _check_header(path, header_lineno, header_line)
    distance, height, row_of = [], [], []
    for lineno, line in body:
        x, z = _profile_row(path, lineno, line, len(distance))
        if distance and x <= distance[-1]:
            raise RoadError(
                f"{path}: 'distance' must be strictly increasing; sample {len(distance)} ({x} m) "
                f"on row {lineno} does not exceed sample {len(distance) - 1} ({distance[-1]} m) on row {row_of[-1]}"
            )
        distance.append(x)
        height.append(z)
        row_of.append(lineno)
    if not distance:
        raise RoadError(
            f"{path}: no samples below the header on row {header_lineno}; expected at least 2 rows distance,height"
        )
    if len(distance) < 2:
        raise RoadError(f"{path}: needs at least 2 samples; got {len(distance)} (row {row_of[0]})")
    return distance, height


def _check_header(path, lineno, line):
    header = [h.strip() for h in next(csv.reader([line]))]
    if header == ["distance", "height"]:
        return
    if ";" in line or "\t" in line:
        why = "; the fields must be separated by commas"
    elif all(_is_number(h) for h in header):
        why = "; the file has no header line"
    else:
        why = ""
    raise RoadError(
        f"{path}: row {lineno}: header must be 'distance,height' (metres); got {line.strip()!r}{why}"
    )


def _profile_row(path, lineno, line, sample):
    """(distance, height) of one data row, finite numbers, or a message naming file and row."""
    row = next(csv.reader([line]))
    if len(row) != 2:
        raise RoadError(
            f"{path}: row {lineno} has {len(row)} fields; expected 2 (distance,height): {line.strip()!r}"
        )
    values = []
    for column, field_text in zip(("distance", "height"), row, strict=True):
        try:
            value = float(field_text)
        except ValueError:
            raise RoadError(
                f"{path}: row {lineno} is not numeric: {line.strip()!r}; "
                f"'{column}' = {field_text.strip()!r} is not a number of metres"
            ) from None
        if not np.isfinite(value):
            raise RoadError(f"{path}: row {lineno}: '{column}' must be finite; sample {sample} is {value}")
        values.append(value)
    return values[0], values[1]
