"""The road options of ``qvm simulate``, ``qvm ride`` and ``qvm iri``.

``--road`` names the road: absent, the paper's bumps; ``iso8608:<class letter | G_d(n0) in
m^3>``, a generated ISO 8608 road (:class:`qvm.road.ISO8608Road`, fixed by ``--road-length`` and
``--seed``, shaped by ``--waviness`` and ``--band``); anything else, a profile CSV
(:meth:`qvm.road.SampledProfile.from_csv`, with ``--allow-offset`` and ``--moving-average``).
A flag that does not fit the road is refused, and so is a run longer than a generated road
(it repeats beyond its length); a run that leaves a measured profile, whose last height is then
held, and a profile whose roughness looks like millimetres are warned about.
"""

from __future__ import annotations

import argparse

import numpy as np

from qvm.cli.common import warn
from qvm.road import (
    ISO8608_BAND,
    ISO8608_WAVINESS,
    KMH,
    LENGTH_RTOL,
    ISO8608Road,
    ISO8608Spectrum,
    RoadError,
    SampledProfile,
    SineInTime,
    driven_past_end,
    paper_road,
    warn_unit_slip,
)

__all__ = [
    "ISO8608_PREFIX",
    "END",
    "integer",
    "duration",
    "add_generated_road_arguments",
    "add_profile_arguments",
    "is_generated",
    "spectrum_from_args",
    "road_from_args",
    "profile_from_args",
    "run_duration",
]

ISO8608_PREFIX = "iso8608:"  # --road iso8608:<class letter or G_d(n0) in m^3>
END = "end"  # --duration end: run to the end of the road
# (argparse dest, flag) of the options that belong to one kind of road
REALISATION_FLAGS = (("road_length", "--road-length"), ("seed", "--seed"))
SPECTRUM_FLAGS = (("waviness", "--waviness"), ("band", "--band"))
PROFILE_FLAGS = (("allow_offset", "--allow-offset"), ("moving_average", "--moving-average"))


def integer(text):
    """argparse type: an integer, refused with the value otherwise."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer; got {text!r}") from None


def duration(text):
    """argparse type of ``--duration``: seconds, or ``end`` (to the road's end)."""
    if text.strip().lower() == END:
        return END
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a time in seconds or '{END}' (run to the end of the road); got {text!r}"
        ) from None


def add_generated_road_arguments(parser, *, realisation=True) -> None:
    """``--waviness`` and ``--band`` (and, with ``realisation``, ``--road-length`` and ``--seed``)."""
    if realisation:
        parser.add_argument(
            "--road-length",
            type=float,
            metavar="L",
            help="length of a generated road [m]; needed with --road iso8608:... (the road repeats "
            "beyond it, so a run must not be longer: at most L / speed)",
        )
        parser.add_argument(
            "--seed",
            type=integer,
            help="seed of a generated road's phases, an integer >= 0; needed with iso8608",
        )
    parser.add_argument(
        "--waviness",
        type=float,
        metavar="W",
        help=f"waviness w of the ISO 8608 spectrum G_d(n0) (n/n0)^-w, in (0, 5] (default {ISO8608_WAVINESS:g})",
    )
    parser.add_argument(
        "--band",
        type=float,
        nargs=2,
        metavar=("LO", "HI"),
        help="spatial band of the ISO 8608 road [cycles/m] (default {:g} {:g})".format(*ISO8608_BAND),
    )


def add_profile_arguments(parser, *, moving_average=True) -> None:
    """``--allow-offset`` (and ``--moving-average``) of a profile CSV."""
    parser.add_argument(
        "--allow-offset",
        action="store_true",
        help="accept a profile CSV that does not start at 0 m: the road starts at its first sample",
    )
    if moving_average:
        parser.add_argument(
            "--moving-average",
            action="store_true",
            help="smooth a profile CSV by the 250 mm moving average of ASTM E1926",
        )


def is_generated(road_text) -> bool:
    """Whether ``--road`` names a generated ISO 8608 road."""
    return road_text is not None and road_text.strip().lower().startswith(ISO8608_PREFIX)


def _where(args) -> str:
    """The generated road's flags as given, to name them in messages."""
    given = [f"--road {args.road}"]
    for name, flag in REALISATION_FLAGS + SPECTRUM_FLAGS:
        value = getattr(args, name, None)
        if value is not None:
            given.append(f"{flag} {' '.join(f'{v:g}' for v in np.atleast_1d(value))}")
    return " ".join(given)


def _level(args) -> str:
    """The class letter or G_d(n0) of ``--road iso8608:...``."""
    return args.road.strip()[len(ISO8608_PREFIX) :]


def _refuse_flags(args, flags, belongs_to) -> None:
    for name, flag in flags:
        if getattr(args, name, None) not in (None, False):
            road = "the paper's bumps" if args.road is None else f"--road {args.road}"
            raise ValueError(f"{flag} applies to {belongs_to} only; got {road}")


def _spectrum_options(args) -> dict:
    return {
        "waviness": ISO8608_WAVINESS if args.waviness is None else args.waviness,
        "band": ISO8608_BAND if args.band is None else tuple(args.band),
        "where": _where(args),
    }


def spectrum_from_args(args) -> ISO8608Spectrum:
    """The ISO 8608 spectrum of ``--road iso8608:...``, ``--waviness`` and ``--band``."""
    if not is_generated(args.road):
        raise ValueError(
            f"--road {args.road}: expected a road spectrum, iso8608:<class letter A-H or G_d(n0) in "
            "m^3>, e.g. --road iso8608:C"
        )
    return ISO8608Spectrum.of(_level(args), **_spectrum_options(args))


def profile_from_args(args, command) -> SampledProfile:
    """The profile CSV of ``--road``, warned about if its roughness says millimetres
    (:func:`qvm.road.warn_unit_slip`)."""
    if is_generated(args.road):
        raise ValueError(f"--road {args.road}: expected a profile CSV with header 'distance,height' [m]")
    profile = SampledProfile.from_csv(
        args.road, allow_offset=args.allow_offset, moving_average=getattr(args, "moving_average", False)
    )
    warn_unit_slip(profile, args.road)
    return profile


def road_from_args(args, command):
    """The road of ``qvm simulate``: paper bumps, sine, profile CSV or generated ISO 8608 road."""
    generated = "a generated road (--road iso8608:...)"
    profile = "a profile CSV (--road PROFILE.csv)"
    if args.sine is not None or args.road is None:
        _refuse_flags(args, REALISATION_FLAGS + SPECTRUM_FLAGS, generated)
        _refuse_flags(args, PROFILE_FLAGS, profile)
        if args.sine is None:
            return paper_road()
        return SineInTime(amplitude=args.sine[0], omega=args.sine[1])
    if not is_generated(args.road):
        _refuse_flags(args, REALISATION_FLAGS + SPECTRUM_FLAGS, generated)
        return profile_from_args(args, command)
    _refuse_flags(args, PROFILE_FLAGS, profile)
    missing = [flag for name, flag in REALISATION_FLAGS if getattr(args, name) is None]
    if missing:
        raise ValueError(
            f"--road {args.road} needs {' and '.join(missing)}: a generated road is fixed by its "
            "length [m] and the seed of its phases, e.g. --road-length 4000 --seed 7"
        )
    return ISO8608Road(_level(args), length=args.road_length, seed=args.seed, **_spectrum_options(args))


def run_duration(road, speed_kmh, duration_s, dt, command) -> float:
    """The simulated time at one speed: ``duration_s``, or the time to the road's end for END. [s]

    Refuses a run longer than a generated road and a run to the end of a road without one;
    warns when a run leaves a measured profile (its last height is held from there).
    """
    if duration_s == END:
        if speed_kmh is None:
            raise ValueError(f"--duration {END}: a sine in time has no end; give the duration in seconds")
        return int(np.floor(road.traverse_time(speed_kmh) / dt * (1 + LENGTH_RTOL))) * dt
    if speed_kmh is None:
        return duration_s
    distance = speed_kmh * KMH * duration_s
    past = driven_past_end(road, speed_kmh, duration_s)  # the rule of a study's road too
    if isinstance(road, ISO8608Road) and past:
        raise RoadError(
            f"--road-length {road.length:g} m is shorter than the run: {duration_s:g} s at {speed_kmh:g} "
            f"km/h cover {distance:.6g} m, and a generated road repeats itself beyond its length; give "
            f"--road-length {np.ceil(distance):.0f} or more, a shorter --duration, or --duration {END}"
        )
    if isinstance(road, SampledProfile) and past:
        warn(
            command,
            f"{road.where}: the run covers {distance:.6g} m ({duration_s:g} s at {speed_kmh:g} km/h) but the "
            f"profile is {road.length:g} m long: the run leaves the road after {road.length:g} m "
            f"(t = {road.traverse_time(speed_kmh):.4g} s) and the last height, {road.height[-1]:g} m, is held "
            f"from there; --duration {END} stops at the road's end",
            speed=speed_kmh,
        )
    return duration_s
