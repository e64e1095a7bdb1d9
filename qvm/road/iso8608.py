"""ISO 8608 random roads: the class spectrum and a reproducible profile generated from it.

References
----------
.. [1] ISO 8608:2016. Mechanical vibration -- Road surface profiles -- Reporting of measured
   data. Clause 6 and Table 1 (road classes), Annex for the generation of profiles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qvm.road.base import Road, RoadError, _is_number, _speed_ms

__all__ = [
    "ISO8608_N0",
    "ISO8608_CLASSES",
    "ISO8608_BAND",
    "ISO8608_WAVINESS",
    "MAX_WAVINESS",
    "ISO8608Spectrum",
    "ISO8608Road",
]
ISO8608_N0 = 0.1  # reference spatial frequency n0 of ISO 8608 [cycles/m]
# class letter -> geometric mean of the class's G_d(n0) [m^3]: A = 16e-6, each class 4x the last
# (Table 1 of [1]_; the class limits, 32e-6, 128e-6, ..., lie halfway on a log scale)
ISO8608_CLASSES = {letter: 16e-6 * 4**i for i, letter in enumerate("ABCDEFGH")}
ISO8608_BAND = (0.011, 2.83)  # default spatial band of the generated road [cycles/m]
ISO8608_WAVINESS = 2.0  # default waviness w [-]
MAX_WAVINESS = 5.0  # waviness must lie in (0, MAX_WAVINESS]
# grid points per shortest wavelength of the band on which a generated road is evaluated;
# linear interpolation in between then errs by at most (pi / 64)^2 / 2 ~ 0.12 % of that harmonic
SAMPLES_PER_WAVELENGTH = 64


def _positive_number(value, key, where):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise RoadError(f"{where}: '{key}' must be a number; got {value!r}")
    if not np.isfinite(value) or value <= 0:
        raise RoadError(f"{where}: '{key}' must be positive and finite; got {value!r}")
    return float(value)


@dataclass(frozen=True)
class ISO8608Spectrum:
    """The one-sided displacement PSD of an ISO 8608 road over a spatial band.

    G_d(n) = G_d(n0) (n / n0)^-w for band[0] <= n <= band[1], 0 outside, n0 = 0.1 cycles/m.
    One-sided: the profile's variance is the integral of G_d over n > 0 (no factor 2 to add).

    Parameters
    ----------
    gd_n0 : float
        G_d(n0), the PSD at n0. [m^3]
    waviness : float
        w, in (0, 5]. [-]
    band : (float, float)
        Spatial band (n_lo, n_hi), increasing. [cycles/m]
    where : str
        Names the source in messages (e.g. the config key of the road).
    """

    gd_n0: float
    waviness: float = ISO8608_WAVINESS
    band: tuple = ISO8608_BAND
    where: str = "iso8608 road"

    def __post_init__(self):
        gd = _positive_number(self.gd_n0, "gd_n0", self.where)
        w = _positive_number(self.waviness, "waviness", self.where)
        if w > MAX_WAVINESS:
            raise RoadError(f"{self.where}: 'waviness' must lie in (0, {MAX_WAVINESS:g}]; got {w!r}")
        try:
            lo, hi = self.band
        except (TypeError, ValueError):
            raise RoadError(
                f"{self.where}: 'band' must be two frequencies [cycles/m]; got {self.band!r}"
            ) from None
        lo = _positive_number(lo, "band", self.where)
        hi = _positive_number(hi, "band", self.where)
        if hi <= lo:
            raise RoadError(f"{self.where}: 'band' edges must increase; got [{lo:g}, {hi:g}] cycles/m")
        object.__setattr__(self, "gd_n0", gd)
        object.__setattr__(self, "waviness", w)
        object.__setattr__(self, "band", (lo, hi))

    @classmethod
    def of(cls, level, *, waviness=ISO8608_WAVINESS, band=ISO8608_BAND, where="iso8608 road"):
        """The spectrum of a class letter (A-H, its geometric mean) or of a G_d(n0) [m^3].

        ``level`` may be a number or text: "C", "c", "2.56e-4".
        """
        if isinstance(level, str):
            text = level.strip()
            if text.upper() in ISO8608_CLASSES:
                return cls(ISO8608_CLASSES[text.upper()], waviness, band, where)
            if not _is_number(text):
                raise RoadError(
                    f"{where}: 'class' must be an ISO 8608 class letter {', '.join(ISO8608_CLASSES)} "
                    f"or a G_d(n0) in m^3; got {level!r}"
                )
            level = float(text)
        return cls(level, waviness, band, where)

    def psd(self, spatial_frequency):
        """G_d(n), zero outside the band. [m^3]

        Parameters
        ----------
        spatial_frequency : array_like
            n. [cycles/m]
        """
        n = np.asarray(spatial_frequency, dtype=float)
        inside = (n >= self.band[0]) & (n <= self.band[1])
        with np.errstate(divide="ignore"):
            return np.where(
                inside, self.gd_n0 * (np.where(inside, n, 1.0) / ISO8608_N0) ** -self.waviness, 0.0
            )

    def band_power(self, lo, hi):
        """Integral of G_d over [lo, hi] within the band, in closed form. [m^2]

        lo, hi : array_like, the same shape. [cycles/m]
        """
        a = np.clip(np.asarray(lo, dtype=float), *self.band)
        b = np.clip(np.asarray(hi, dtype=float), *self.band)
        scale = self.gd_n0 * ISO8608_N0**self.waviness
        if self.waviness == 1.0:
            return scale * np.log(b / a)
        e = 1.0 - self.waviness
        return scale * (b**e - a**e) / e

    def variance(self) -> float:
        """Variance of the profile, the integral of G_d over the band. [m^2]

        For w = 2: G_d(n0) n0^2 (1 / n_lo - 1 / n_hi).
        """
        return float(self.band_power(*self.band))

    def temporal_psd(self, frequency, speed_kmh):
        """One-sided PSD of the road height met at speed V: G(f) = G_d(f / V) / V. [m^2/Hz]

        Parameters
        ----------
        frequency : array_like
            f. [Hz]
        speed_kmh : float
            [km/h]
        """
        v = _speed_ms(speed_kmh)
        return self.psd(np.asarray(frequency, dtype=float) / v) / v


class ISO8608Road(Road):
    """A random road of an ISO 8608 spectrum, a function of distance fixed by an integer seed.

    Harmonic superposition with random phases ([1]_, annex on profile generation)::

        z(x) = sum_k a_k cos(2 pi n_k x + phi_k),   n_k = k / L,   a_k^2 / 2 = int_{bin k} G_d dn

    over the harmonics n_k > 0 inside the band, bin k = [n_k - 1/(2L), n_k + 1/(2L)], the first
    and last bin stretched to the band edges, phases phi_k uniform on [0, 2 pi) from ``numpy.random.default_rng(seed)``. The
    amplitudes are deterministic, so the variance over the whole road is the band integral of
    G_d exactly and its periodogram at every n_k is the target; only the phases are random.
    The sum is periodic in L (the road repeats beyond its length: a run longer than the road is
    for the caller to refuse). It is evaluated once by an inverse real FFT on a grid of
    SAMPLES_PER_WAVELENGTH points per shortest wavelength and linear in between. The road is a
    function of distance: the same seed and length give the same road at every speed; a
    different length gives another road.

    Parameters
    ----------
    level : str or float
        Class letter A-H (the class's geometric-mean G_d(n0)) or G_d(n0). [m^3]
    length : float
        L. [m]
    seed : int
        Non-negative integer.
    waviness : float
        w in (0, 5]. [-]
    band : (float, float)
        Spatial band. [cycles/m]
    where : str
        Names the source in messages.
    """

    def __init__(
        self, level, *, length, seed, waviness=ISO8608_WAVINESS, band=ISO8608_BAND, where="iso8608 road"
    ):
        self.spectrum = ISO8608Spectrum.of(level, waviness=waviness, band=band, where=where)
        self.length = _positive_number(length, "length", where)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise RoadError(f"{where}: 'seed' must be a non-negative integer; got {seed!r}")
        self.seed = int(seed)
        lo, hi = self.spectrum.band
        k = np.arange(int(np.ceil(lo * self.length)), int(np.floor(hi * self.length)) + 1)
        k = k[k > 0]
        if k.size == 0:
            raise RoadError(
                f"{where}: 'length' = {self.length} m holds no harmonic k / L in the band "
                f"[{lo:g}, {hi:g}] cycles/m; expected length >= {1 / (hi - lo):.3g} m"
            )
        self.spatial_frequency = k / self.length
        # bins of width 1/L around each harmonic; the outer ones reach the band edges
        edges = np.concatenate([[lo], (k[1:] - 0.5) / self.length, [hi]])
        self.amplitude = np.sqrt(2 * self.spectrum.band_power(edges[:-1], edges[1:]))
        self.phase = np.random.default_rng(self.seed).uniform(0.0, 2 * np.pi, k.size)
        import scipy.fft  # on use: a job that only reads the config needs no FFT (0.25 s to import)

        n_grid = scipy.fft.next_fast_len(int(np.ceil(SAMPLES_PER_WAVELENGTH * hi * self.length)), real=True)
        spectrum = np.zeros(n_grid // 2 + 1, dtype=complex)
        spectrum[k] = 0.5 * n_grid * self.amplitude * np.exp(1j * self.phase)
        heights = scipy.fft.irfft(spectrum, n_grid)
        self._grid = np.arange(n_grid + 1) * (self.length / n_grid)
        self._heights = np.append(heights, heights[0])  # periodic: z(L) = z(0)

    def __repr__(self):
        s = self.spectrum
        return (
            f"ISO8608Road(gd_n0={s.gd_n0:g} m^3, waviness={s.waviness:g}, band={s.band}, "
            f"length={self.length} m, seed={self.seed})"
        )

    def height_at(self, distance):
        """Road height over distance (periodic in L). [m]"""
        x = np.mod(np.asarray(distance, dtype=float), self.length)
        return np.interp(x, self._grid, self._heights)

    def elevation(self, timepts, speed_kmh=None):
        return self.height_at(_speed_ms(speed_kmh) * np.asarray(timepts, dtype=float))

    def traverse_time(self, speed_kmh=None):
        return self.length / _speed_ms(speed_kmh)
