"""The ride stage of a study: the vehicle on ISO 8608 random roads (config key ``ride``).

Every function reads its inputs and writes one table of ``results/<study>/ride/`` with
:mod:`qvm.store` (units in the field metadata); the workflow's ``ride_*`` scripts call one each.
The stationary measures of the linear model come from the frequency-domain route
(:func:`qvm.spectral.stationary_rms`, exact up to quadrature, no realisation noise), so the
reference values, the one-at-a-time swings and a whole Sobol design per class and speed cost a
batched quadrature each, not a simulation. The time domain (:func:`run_time_domain`) runs the
reference vehicle on one generated road per class, the same seed for every class: the linear
tyre checks the spectral route within its sampling error, the lift-off tyre shows what the
linear model misjudges on a rough road (docs/ride.md).

Tables (one row per case; ``road`` is the class letter, ``tire`` the tyre model):

- ``reference.parquet``: road, gd_n0, speed_kmh, the five stationary metrics, comfort_label.
- ``oat.parquet``: road, speed_kmh, parameter, level, value, the five parameters, the metrics.
- ``samples.parquet``: the Sobol design, first and total order (N (D + 2) sets).
- ``metrics.parquet``: sample, road, speed_kmh, tire (linear), the five stationary metrics.
- ``indices.parquet``: speed_kmh, road, tire, metric, parameter, S1, S1_conf, ST, ST_conf.
- ``time_domain.parquet``: road, speed_kmh, tire, settle, duration, the ride metrics of the
  solver, contact_loss_s, min_tire_force, and per stationary metric ``<metric>_spectral`` (the
  linear spectral value) and ``<metric>_sigma`` (the relative standard deviation of a linear
  time-domain estimate over the settled record, :func:`qvm.spectral.rms_sampling_error`).
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from .columns import METRIC_UNITS, RIDE_METRIC_NAMES, RIDE_METRIC_UNITS
from .comfort import MTVV_WINDOW, WK_PARAMETERS, comfort_label
from .config import ConfigError
from .config import _at as _source  # the layer a key came from, as check_study names it
from .parameters import PARAMETER_NAMES, VehicleFileError, load_vehicle
from .road import ISO8608Road, ISO8608Spectrum, RoadError
from .sensitivity import oat_design, problem_from_spec, sobol_design, sobol_indices
from .spectral import STATIONARY_METRICS, rms_sampling_error, settling_time, stationary_rms
from .store import read_table, write_table

__all__ = [
    "RIDE_UNITS",
    "TIME_DOMAIN_METRICS",
    "check_ride",
    "ride_spectrum",
    "ride_road",
    "ride_settle",
    "run_ride_reference",
    "run_ride_oat",
    "make_ride_samples",
    "run_ride_sobol_speed",
    "analyze_ride_sobol",
    "run_time_domain",
]

# the solver's metrics a time-domain row keeps: the ride metrics and the contact measures
TIME_DOMAIN_METRICS = (*RIDE_METRIC_NAMES, "rms_body_acc", "contact_loss_s", "min_tire_force")
# units of every column the ride tables write that qvm.store.UNITS does not hold
RIDE_UNITS = {
    **METRIC_UNITS,
    **RIDE_METRIC_UNITS,
    "road": "",
    "gd_n0": "m^3",
    "comfort_label": "",
    "settle": "s",
    "duration": "s",
    **{f"{name}_spectral": {**METRIC_UNITS, **RIDE_METRIC_UNITS}[name] for name in STATIONARY_METRICS},
    **{f"{name}_sigma": "1" for name in STATIONARY_METRICS},
}


def check_ride(config: dict, where="config", vehicle=None) -> None:
    """Cross-key rules of the ``ride`` key of a schema-validated config (nothing without classes).

    Called by :func:`qvm.config.check_study`; ``vehicle`` is the vehicle file's path if not
    ``config["vehicle"]``.

    Raises
    ------
    qvm.config.ConfigError
        Naming the key, the rule, what was expected and what came.
    """
    ride = config["ride"]
    if not ride["classes"]:
        return
    n_base = ride["n_base"]
    if n_base & (n_base - 1):
        raise ConfigError(
            f"{_source(where, 'ride.n_base')}: key 'ride.n_base' = {n_base} must be a power of two (e.g. {1 << n_base.bit_length()})"
        )
    try:
        ride_spectrum(ride, ride["classes"][0])
    except RoadError as exc:
        raise ConfigError(f"{_source(where, 'ride.band')}: key 'ride.band': {exc}") from None
    try:
        spec = load_vehicle(config["vehicle"] if vehicle is None else vehicle)
    except VehicleFileError as exc:
        raise ConfigError(f"{_source(where, 'vehicle')}: key 'vehicle': {exc}") from None
    if not spec.suspension.is_linear:
        raise ConfigError(
            f"{_source(where, 'ride.classes', 'vehicle')}: key 'ride.classes': the ride stage's spectral route is for the linear model; "
            f"{config['vehicle']} has a nonlinear suspension (expected ride.classes: [] for it)"
        )
    dt, td = config["simulation"]["dt"], ride["time_domain"]
    if dt >= 0.5 / WK_PARAMETERS["f2"]:
        raise ConfigError(
            f"{_source(where, 'simulation.dt')}: key 'simulation.dt' = {dt} s is too coarse for the Wk weighting of the ride stage; "
            f"expected dt < {0.5 / WK_PARAMETERS['f2']:g} s"
        )
    steps = td["duration"] / dt
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise ConfigError(
            f"{_source(where, 'ride.time_domain.duration', 'simulation.dt')}: key 'ride.time_domain.duration' = {td['duration']} s must be a whole number of "
            f"steps of simulation.dt = {dt} s"
        )
    fastest = max(ride["speeds_kmh"])
    needed = fastest / 3.6 * td["duration"]
    if td["road_length"] < needed:
        raise ConfigError(
            f"{_source(where, 'ride.time_domain.road_length', 'ride.time_domain.duration', 'ride.speeds_kmh')}: key 'ride.time_domain.road_length' = {td['road_length']} m is shorter than the "
            f"{needed:.6g} m driven in {td['duration']} s at {fastest:g} km/h (ride.speeds_kmh); "
            f"expected at least {needed:.6g} m (the road would repeat)"
        )
    settle = ride_settle(spec, ride)
    if td["duration"] - settle < MTVV_WINDOW:
        raise ConfigError(
            f"{_source(where, 'ride.time_domain.settle', 'ride.time_domain.duration')}: key 'ride.time_domain.settle': the settling time of {settle:.4g} s leaves "
            f"{td['duration'] - settle:.4g} s of the {td['duration']} s runs; expected at least "
            f"{MTVV_WINDOW:g} s after it (the MTVV window)"
        )


def ride_spectrum(ride: dict, road_class: str) -> ISO8608Spectrum:
    """The ISO 8608 spectrum of a class with the stage's waviness and band."""
    return ISO8608Spectrum.of(
        road_class, waviness=ride["waviness"], band=tuple(ride["band"]), where=f"ride road {road_class}"
    )


def ride_road(ride: dict, road_class: str) -> ISO8608Road:
    """The generated road of a class: ``time_domain.road_length`` and ``seed``, the same for every class."""
    td = ride["time_domain"]
    return ISO8608Road(
        road_class,
        length=td["road_length"],
        seed=td["seed"],
        waviness=ride["waviness"],
        band=tuple(ride["band"]),
        where=f"ride road {road_class}",
    )


def ride_settle(spec, ride: dict) -> float:
    """The settling time of the time-domain runs: ``time_domain.settle`` or the vehicle's. [s]"""
    settle = ride["time_domain"]["settle"]
    return float(settling_time(spec.parameters)[0]) if settle is None else float(settle)


def _cases(ride: dict):
    """(class, speed) pairs of the stage, class first."""
    return itertools.product(ride["classes"], [float(v) for v in ride["speeds_kmh"]])


def _spectral_frame(params, ride: dict, road_class: str, speed_kmh: float) -> pd.DataFrame:
    """The five stationary metrics of every parameter set on a class at a speed."""
    values = stationary_rms(params, ride_spectrum(ride, road_class), speed_kmh)
    frame = pd.DataFrame({name: values[name] for name in STATIONARY_METRICS})
    frame.insert(0, "speed_kmh", speed_kmh)
    frame.insert(0, "road", road_class)
    return frame


def run_ride_reference(vehicle_path, ride: dict, out_path):
    """The reference vehicle's stationary metrics and ISO 2631-1 comfort label per class and speed."""
    spec = load_vehicle(vehicle_path)
    rows = []
    for road_class, speed in _cases(ride):
        frame = _spectral_frame(spec.parameters, ride, road_class, speed)
        frame.insert(1, "gd_n0", ride_spectrum(ride, road_class).gd_n0)
        frame["comfort_label"] = comfort_label(frame["rms_weighted_body_acc"].to_numpy())
        rows.append(frame)
    write_table(pd.concat(rows, ignore_index=True), out_path, units=RIDE_UNITS)


def run_ride_oat(vehicle_path, ride: dict, out_path):
    """Each parameter at its lower limit, reference and upper limit (the others at reference),
    per class and speed, by the spectral route; long format as the bump study's OAT metrics."""
    spec = load_vehicle(vehicle_path)
    design = oat_design(spec)
    rows = []
    for road_class, speed in _cases(ride):
        frame = _spectral_frame(design[list(PARAMETER_NAMES)].to_numpy(), ride, road_class, speed)
        rows.append(pd.concat([frame.iloc[:, :2], design, frame.iloc[:, 2:]], axis=1))
    write_table(pd.concat(rows, ignore_index=True), out_path, units=RIDE_UNITS)


def make_ride_samples(vehicle_path, ride: dict, sobol: dict, out_path):
    """The ride stage's Sobol design: ``ride.n_base``, first and total order, seed ``sobol.seed``."""
    problem = problem_from_spec(load_vehicle(vehicle_path))
    X = sobol_design(problem, ride["n_base"], second_order=False, seed=sobol["seed"])
    frame = pd.DataFrame(X, columns=list(PARAMETER_NAMES))
    frame.insert(0, "sample", np.arange(X.shape[0], dtype=np.int64))
    write_table(frame, out_path)


def run_ride_sobol_speed(samples_path, ride: dict, speed_kmh: float, out_path):
    """The stationary metrics of every Sobol sample on every class at one speed (linear model).

    One batched :func:`qvm.spectral.stationary_rms` call per class.
    """
    samples = read_table(samples_path)
    params = samples[list(PARAMETER_NAMES)].to_numpy()
    frames = []
    for road_class in ride["classes"]:
        frame = _spectral_frame(params, ride, road_class, float(speed_kmh))
        frame.insert(0, "sample", samples["sample"].to_numpy())
        frame.insert(3, "tire", "linear")
        frames.append(frame)
    write_table(pd.concat(frames, ignore_index=True), out_path, units=RIDE_UNITS)


def analyze_ride_sobol(vehicle_path, parts, ride: dict, sobol: dict, metrics_path, indices_path):
    """Gather the speeds' metrics and take S1 and ST of ``ride.metrics`` per class and speed.

    The bootstrap settings (resamples, seed, confidence) are those of the ``sobol`` key.
    """
    problem = problem_from_spec(load_vehicle(vehicle_path))
    frames = pd.concat([read_table(p) for p in parts], ignore_index=True)
    frames = frames.sort_values(["speed_kmh", "road", "sample"], kind="stable", ignore_index=True)
    write_table(frames, metrics_path, units=RIDE_UNITS)
    tables = []
    for speed_kmh, road_class in itertools.product(sorted(frames["speed_kmh"].unique()), ride["classes"]):
        case = frames[(frames["speed_kmh"] == speed_kmh) & (frames["road"] == road_class)]
        for metric in ride["metrics"]:
            table, _ = sobol_indices(
                problem,
                case[metric].to_numpy(),
                second_order=False,
                num_resamples=sobol["bootstrap"],
                conf_level=sobol["confidence"],
                seed=sobol["bootstrap_seed"],
            )
            for i, (key, value) in enumerate(
                (("speed_kmh", speed_kmh), ("road", road_class), ("tire", "linear"), ("metric", metric))
            ):
                table.insert(i, key, value)
            tables.append(table)
    write_table(pd.concat(tables, ignore_index=True), indices_path, units=RIDE_UNITS)


def run_time_domain(vehicle_path, ride: dict, simulation: dict, out_path):
    """The reference vehicle simulated on each class's generated road at each speed and tyre model.

    In-loop ride metrics (``qvm.simulate(..., comfort=True)``) after the settling time, next to
    the linear spectral value of each stationary metric and the relative standard deviation a
    linear time-domain estimate of it has over the settled record.
    """
    from .solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    td = ride["time_domain"]
    settle = ride_settle(spec, ride)
    rows = []
    for road_class in ride["classes"]:
        road = ride_road(ride, road_class)
        for speed in [float(v) for v in ride["speeds_kmh"]]:
            spectral = stationary_rms(spec.parameters, road, speed)
            sigma = rms_sampling_error(spec.parameters, road, speed, td["duration"] - settle)
            for tire in td["tire_models"]:
                result = simulate(
                    spec,
                    road,
                    speed,
                    dt=simulation["dt"],
                    duration=td["duration"],
                    tire=tire,
                    keep_states=False,
                    comfort=True,
                    settle=settle,
                )
                row = {"road": road_class, "speed_kmh": speed, "tire": tire, "settle": settle}
                row["duration"] = float(td["duration"])
                row.update({name: float(result.metrics[name][0]) for name in TIME_DOMAIN_METRICS})
                row.update({f"{name}_spectral": float(spectral[name][0]) for name in STATIONARY_METRICS})
                row.update({f"{name}_sigma": float(sigma[name][0]) for name in STATIONARY_METRICS})
                rows.append(row)
    write_table(pd.DataFrame(rows), out_path, units=RIDE_UNITS)
