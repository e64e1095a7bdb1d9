"""``qvm ride``, ``qvm iri`` and the time-domain ride measures of ``qvm simulate``.

``qvm ride``
    The stationary RMS figures of the linear model on an ISO 8608 road by the frequency-domain
    route (:func:`qvm.measures.spectral.stationary_rms`), with the comfort label of ISO 2631-1 Annex C.
``qvm iri``
    The International Roughness Index of a profile CSV per segment (:func:`qvm.measures.iri.iri`).

The time-domain measures of ``qvm simulate`` come from the solver loop
(``qvm.simulate(..., comfort=True, settle=...)``), after a settling time
(:func:`settle_time`: :func:`qvm.measures.spectral.settling_time` unless given): the vehicle and the Wk
filter start from rest, so the start is dropped from the stationary measures (docs/ride.md).
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np

from qvm.cli import roads
from qvm.cli.common import ISSUED, check_speeds, default_speeds, format_table, warn, with_warnings
from qvm.measures import comfort
from qvm.measures.columns import METRIC_UNITS, RIDE_METRIC_UNITS
from qvm.measures.iri import INITIAL_LENGTH, INITIAL_STATES, IRIWarning, iri
from qvm.measures.spectral import STATIONARY_METRICS, settling_time, stationary_rms
from qvm.road import RoadError
from qvm.vehicle.parameters import LAJQI2012, load_vehicle

__all__ = [
    "COMFORT_LABEL",
    "RIDE_TABLE_UNITS",
    "settle_time",
    "add_ride_measure_arguments",
    "add_ride_parser",
    "add_iri_parser",
]

COMFORT_LABEL = "comfort_label"  # key of the ISO 2631-1 Annex C reaction in qvm ride's output
# the columns of qvm ride: the spectral metrics and their units, then the label (no unit)
RIDE_TABLE_UNITS = {
    **{name: {**METRIC_UNITS, **RIDE_METRIC_UNITS}[name] for name in STATIONARY_METRICS},
    COMFORT_LABEL: "",
}
IRI_UNITS = {"end": "m", "iri": "m/km"}  # the columns of qvm iri after its start [m]
# The spectral route is the linear model, whose tyre pulls on the road when the dynamic tyre
# force exceeds the static load. With a Gaussian dynamic tyre force of standard deviation
# DLC x the static load, that happens a share Phi(-1/DLC) of the time; above this share the
# figures describe a tyre glued to the road, not a real one (DLC > 0.43; 1/3, the usual
# road-holding limit, is 0.13 %).
LIFTOFF_WARN_SHARE = 0.01


def settle_time(spec, settle, durations) -> float:
    """The settling time of the ride measures, checked to leave an MTVV window in every run. [s]

    Parameters
    ----------
    spec : VehicleSpec
    settle : float or None
        ``--settle``; None takes :func:`qvm.measures.spectral.settling_time` of the vehicle. [s]
    durations : sequence of float
        Simulated time of each run. [s]
    """
    source = "--settle" if settle is not None else "the settling time (qvm.measures.spectral.settling_time)"
    value = float(settling_time(spec.parameters)[0]) if settle is None else float(settle)
    if not value >= 0:
        raise ValueError(f"--settle must be >= 0 s; got {settle!r}")
    for duration in durations:
        if duration - value < comfort.MTVV_WINDOW:
            raise ValueError(
                f"{source} of {value:.4g} s leaves {duration - value:.4g} s of a {duration:g} s run; the "
                f"ride measures need at least {comfort.MTVV_WINDOW:g} s after it (the MTVV window): "
                "give a longer --duration or a shorter --settle"
            )
    return value


def add_ride_measure_arguments(parser) -> None:
    """``--comfort`` and ``--settle`` of ``qvm simulate``: the ride measures and their settling time."""
    parser.add_argument(
        "--comfort",
        action="store_true",
        help="also compute the ride measures (ISO 2631-1 a_w, VDV, MTVV, crest factor; RMS tyre force, "
        "DLC, RMS travel, after the settling time) on a profile CSV, the paper's bumps or the sine; "
        "always on for an iso8608 road",
    )
    parser.add_argument(
        "--settle",
        type=float,
        metavar="SECONDS",
        help="time dropped at the start of the ride measures [s]; default the vehicle's and Wk's "
        "settling time (qvm.measures.spectral.settling_time: transients decayed to 1e-3)",
    )


# --- qvm ride --------------------------------------------------------------------------------


def _check_linear(spec, tire) -> None:
    if tire != "linear" or not spec.suspension.is_linear:
        what = (
            "the lift-off tyre" if tire != "linear" else f"{spec.path or spec.name}: a nonlinear suspension"
        )
        raise ValueError(
            f"{what}: the spectral route of qvm ride is for the linear model (linear spring, damper "
            "and tyre); use qvm simulate --road iso8608:... --road-length L --seed S for this vehicle"
        )


def _ride_command(args) -> int:
    spec = LAJQI2012 if args.vehicle is None else load_vehicle(args.vehicle)
    _check_linear(spec, args.tire)
    spectrum = roads.spectrum_from_args(args)
    rows = []
    for speed in check_speeds(args.speed or default_speeds()):
        with np.errstate(all="ignore"):  # an overflow ends in a NaN, refused by _check_row naming the run
            values = stationary_rms(spec.parameters, spectrum, speed)
        row = {"speed_kmh": speed, **{name: float(values[name][0]) for name in STATIONARY_METRICS}}
        _check_row(row, spec, args)
        row[COMFORT_LABEL] = comfort.comfort_label(row["rms_weighted_body_acc"])
        rows.append(row)
    if args.json:
        print(json.dumps(with_warnings(rows)))
    else:
        lo, hi = spectrum.band
        print(
            f"{spec.name}; ISO 8608 road G_d(n0) = {spectrum.gd_n0:g} m^3, w = {spectrum.waviness:g}, "
            f"band {lo:g}-{hi:g} cycles/m; stationary, spectral"
        )
        print(format_table(rows, RIDE_TABLE_UNITS))
    return 0


def liftoff_share(dlc: float) -> float:
    """Share of the time a linear tyre pulls on the road, Phi(-1/DLC), for a Gaussian dynamic
    tyre force of standard deviation DLC x the static load. [1]"""
    return 0.5 * math.erfc(1.0 / (dlc * math.sqrt(2.0))) if dlc > 0 else 0.0


def _check_row(row, spec, args) -> None:
    """Refuse a NaN figure; warn where the linear model's tyre is past lift-off (:data:`LIFTOFF_WARN_SHARE`)."""
    bad = [name for name in STATIONARY_METRICS if not math.isfinite(row[name])]
    where = f"{spec.path or spec.name} on --road {args.road} at {row['speed_kmh']:g} km/h"
    if bad:
        raise ValueError(
            f"{where}: the spectral route gives {', '.join(f'{n} = {row[n]}' for n in bad)}; expected finite "
            "figures: the vehicle or the road is outside what the linear model computes (check the units "
            "of the vehicle file and the road)"
        )
    share = liftoff_share(row["dlc"])
    if share > LIFTOFF_WARN_SHARE:
        warn(
            "ride",
            f"{where}: DLC = {row['dlc']:.3g}: the linear model's tyre would pull on the road "
            f"{share:.1%} of the time (Phi(-1/DLC), a Gaussian tyre force), where a real one lifts off; "
            f"past {LIFTOFF_WARN_SHARE:.0%} these figures do not describe the vehicle: use qvm simulate "
            "--tire liftoff --road iso8608:... for it",
            speed=row["speed_kmh"],
        )


def add_ride_parser(subparsers, tires) -> None:
    """Register ``qvm ride``; ``tires`` are the tyre models of the config schema."""
    ride = subparsers.add_parser(
        "ride",
        help="stationary ride figures of the linear model on an ISO 8608 road (spectral, no simulation)",
        description="The stationary RMS body acceleration, ISO 2631-1 weighted a_w with its Annex C "
        "comfort label, RMS dynamic tyre force, DLC (RMS tyre force over the static load) and RMS "
        "suspension travel of the linear model on an ISO 8608 road, by integrating |H(f)|^2 G(f) "
        "over the road's band (qvm.measures.spectral.stationary_rms): exact up to quadrature, no realisation "
        "noise, no settling. Linear model only: for a nonlinear suspension or the lift-off tyre use "
        "qvm simulate --road iso8608:... .",
    )
    ride.add_argument("--vehicle", help="vehicle file (YAML); default: the paper's Table 1 vehicle")
    ride.add_argument(
        "--road",
        required=True,
        help="iso8608:<class letter A-H (the class's geometric mean G_d(n0))> or iso8608:<G_d(n0) in m^3>",
    )
    ride.add_argument(
        "--speed",
        type=float,
        nargs="+",
        help=f"speed(s) [km/h]; default: {' '.join(f'{v:g}' for v in default_speeds())}",
    )
    roads.add_generated_road_arguments(ride, realisation=False)
    ride.add_argument("--tire", choices=tires, default=tires[0], help="tyre contact: linear only (spectral)")
    ride.add_argument(
        "--json",
        action="store_true",
        help=f"print JSON: a list with one object per speed, keys speed_kmh, {', '.join(RIDE_TABLE_UNITS)}",
    )
    ride.set_defaults(func=_ride_command)


# --- qvm iri ---------------------------------------------------------------------------------


def _iri_command(args) -> int:

    if not (math.isfinite(args.initial_length) and args.initial_length > 0):
        raise RoadError(
            f"--initial-length {args.initial_length:g}: must be > 0 m (the standard's is {INITIAL_LENGTH:g} m)"
        )
    profile = roads.profile_from_args(args, "iri")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IRIWarning)
        result = iri(profile, args.segment_length, initial=args.initial, initial_length=args.initial_length)
    for found in caught:  # the IRI's own warnings on stderr and in the JSON; any other as usual
        if issubclass(found.category, IRIWarning):
            warn("iri", found.message)
        else:
            warnings.warn_explicit(found.message, found.category, found.filename, found.lineno)
    records = result.records()
    if args.json:  # the fixed list of {start, end, iri}; each segment also carries the warnings
        notes = [message for _, message in ISSUED]  # the profile's (a unit slip) and the IRI's
        print(json.dumps([{**record, "warnings": notes} for record in records]))
    else:
        print(f"{args.road}: IRI (ASTM E1926) per segment")
        print(format_table(records, IRI_UNITS, first="start", first_label="start [m]"))
    return 0


def add_iri_parser(subparsers) -> None:
    """Register ``qvm iri``."""
    parser = subparsers.add_parser(
        "iri",
        help="International Roughness Index of a profile CSV, per segment (ASTM E1926)",
        description="The IRI of a measured profile by ASTM E1926 / World Bank TP-46 (qvm.measures.iri): the "
        "Golden Car at 80 km/h over the profile smoothed by the 250 mm moving average, initial state "
        "from the mean slope of the first 11 m (--initial), the standard's sample average per segment [m/km]. "
        "An irregularly sampled profile is the piecewise-linear profile through its samples, with the "
        "exact 250 mm average and the exact step over each interval (no resampling). "
        "Segments start at the profile's first sample, in the file's distances. Warns when the samples "
        "lie more than 0.5 m apart (a quarter of the Golden Car's wheel-hop wavelength) or a segment "
        "holds no sample.",
    )
    parser.add_argument(
        "--road", required=True, help="profile CSV with header 'distance,height' [m], >= 11 m"
    )
    parser.add_argument(
        "--segment-length",
        type=float,
        metavar="L",
        help="report the IRI of consecutive segments of L [m] (the last may be shorter); default one "
        "segment, the whole profile",
    )
    parser.add_argument(
        "--initial",
        choices=INITIAL_STATES,
        default="slope",
        help="the Golden Car's initial state: 'slope' (ASTM E1926, the default) on a ramp of the "
        "profile's mean slope over the first --initial-length; 'zero' at rest on a level road",
    )
    parser.add_argument(
        "--initial-length",
        type=float,
        default=INITIAL_LENGTH,
        metavar="L",
        help=f"length over which --initial slope averages the slope [m] (default {INITIAL_LENGTH:g}, the standard's)",
    )
    roads.add_profile_arguments(parser, moving_average=False)  # the IRI applies its own average
    parser.add_argument(
        "--json",
        action="store_true",
        help="print JSON: a list of {start, end, iri} [m, m, m/km], each with warnings: the warnings "
        "printed to stderr (samples too far apart, segments without samples), a list of strings",
    )
    parser.set_defaults(func=_iri_command)
