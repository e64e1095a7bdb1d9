"""The ride stage of a study: the vehicle on ISO 8608 random roads (config key ``ride``).

Every function reads its inputs and writes one table of ``results/<study>/ride/`` with
:mod:`qvm.store` (units in the field metadata); the workflow's ``ride_*`` scripts call one each.
The stationary measures of the linear model come from the frequency-domain route
(:func:`qvm.measures.spectral.stationary_rms`, exact up to quadrature, no realisation noise), so the
reference values, the one-at-a-time swings and a whole Sobol design per class and speed cost a
batched quadrature each, not a simulation. The time domain (:func:`run_time_domain`) runs the
reference vehicle on one generated road per class, the same seed for every class: the linear
tyre checks the spectral route within its sampling error, the lift-off tyre shows what the
linear model misjudges on a rough road (docs/ride.md). The lift-off tyre's Sobol indices need
the time domain (:func:`run_ride_sobol_chunk`, key ``ride.sobol_time_domain``): every sample on
the same generated road of its class (common random numbers), metrics only, one job per
(speed, chunk).

Tables (one row per case; ``road`` is the class letter, ``tire`` the tyre model):

- ``reference.parquet``: road, gd_n0, speed_kmh, the five stationary metrics, comfort_label.
- ``oat.parquet``: road, speed_kmh, parameter, level, value, the five parameters, the metrics.
- ``samples.parquet``: the Sobol design, first and total order (N (D + 2) sets).
- ``metrics.parquet``: sample, road, speed_kmh, tire (linear), the five stationary metrics.
- ``metrics_time_domain.parquet``: sample, road, speed_kmh, tire (liftoff), the solver's ride
  metrics of every parameter set of the time-domain Sobol design (:func:`run_ride_sobol_chunk`).
- ``indices.parquet``: speed_kmh, road, tire, metric, parameter, S1, S1_conf, ST, ST_conf; the
  ``linear`` rows by the spectral route, the ``liftoff`` rows from the time domain.
- ``time_domain.parquet``: road, speed_kmh, tire, settle, duration, the ride metrics of the
  solver, contact_loss_s, min_tire_force, and per stationary metric ``<metric>_spectral`` (the
  linear spectral value) and ``<metric>_sigma`` (the relative standard deviation of a linear
  time-domain estimate over the settled record, :func:`qvm.measures.spectral.rms_sampling_error`).
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from qvm.measures.comfort import comfort_label
from qvm.measures.spectral import STATIONARY_METRICS, rms_sampling_error, stationary_rms
from qvm.runs.progress import Progress
from qvm.sensitivity.sobol import n_sobol_samples, oat_design, sobol_design, sobol_indices, sobol_problem
from qvm.store import read_table, write_table
from qvm.study.ride import (
    RIDE_UNITS,
    SOBOL_TIME_DOMAIN_EXTRA,
    TIME_DOMAIN_METRICS,
    ride_road,
    ride_settle,
    ride_spectrum,
    sobol_time_domain,
)
from qvm.vehicle.parameters import PARAMETER_NAMES, load_vehicle

__all__ = [
    "run_ride_reference",
    "run_ride_oat",
    "make_ride_samples",
    "run_ride_sobol_speed",
    "analyze_ride_sobol",
    "run_time_domain",
    "run_ride_sobol_chunk",
]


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
    """The ride stage's Sobol design: ``ride.n_base``, first and total order, seed ``sobol.seed``;
    each parameter drawn from the vehicle file's distribution (uniform on its range by default)."""
    problem = sobol_problem(load_vehicle(vehicle_path))
    X = sobol_design(problem, ride["n_base"], second_order=False, seed=sobol["seed"])
    frame = pd.DataFrame(X, columns=list(PARAMETER_NAMES))
    frame.insert(0, "sample", np.arange(X.shape[0], dtype=np.int64))
    write_table(frame, out_path)


def run_ride_sobol_speed(samples_path, ride: dict, speed_kmh: float, out_path):
    """The stationary metrics of every Sobol sample on every class at one speed (linear model).

    One batched :func:`qvm.measures.spectral.stationary_rms` call per class.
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


def _gathered(parts, n_expected: int, keys) -> pd.DataFrame:
    """The parts stacked, sorted by ``keys`` and sample, each case checked to hold every sample once."""
    frame = pd.concat([read_table(p) for p in parts], ignore_index=True)
    frame = frame.sort_values([*keys, "sample"], kind="stable", ignore_index=True)
    for case, group in frame.groupby(list(keys), sort=False):
        if not np.array_equal(group["sample"].to_numpy(), np.arange(n_expected)):
            raise ValueError(
                f"ride metrics of {dict(zip(keys, case, strict=True))} hold {len(group)} samples; "
                f"expected 0..{n_expected - 1} once each"
            )
    return frame


def _case_indices(problem, y, sobol: dict, ids: dict) -> pd.DataFrame:
    table, _ = sobol_indices(
        problem,
        y,
        second_order=False,
        num_resamples=sobol["bootstrap"],
        conf_level=sobol["confidence"],
        seed=sobol["bootstrap_seed"],
    )
    for i, (key, value) in enumerate(ids.items()):
        table.insert(i, key, value)
    return table


def analyze_ride_sobol(
    vehicle_path,
    parts,
    ride: dict,
    sobol: dict,
    metrics_path,
    indices_path,
    time_domain_parts=(),
    time_domain_metrics_path=None,
):
    """Gather the speeds' metrics and take S1 and ST of ``ride.metrics`` per class and speed.

    ``parts`` are the spectral metrics (linear model, :func:`run_ride_sobol_speed`);
    ``time_domain_parts`` the time-domain chunks (:func:`run_ride_sobol_chunk`), gathered into
    ``time_domain_metrics_path`` (an empty table when there are none), whose tyre models add
    their indices of ``ride.metrics`` and :data:`SOBOL_TIME_DOMAIN_EXTRA`. Every index uses the
    bootstrap settings (resamples, seed, confidence) of the ``sobol`` key.
    """
    problem = sobol_problem(load_vehicle(vehicle_path))
    n_spectral = n_sobol_samples(ride["n_base"], problem["num_vars"], False)
    frames = _gathered(parts, n_spectral, ("speed_kmh", "road"))
    write_table(frames, metrics_path, units=RIDE_UNITS)
    speeds = sorted(frames["speed_kmh"].unique())
    # per (speed, class): the linear tyre's indices (spectral), then each simulated tyre model's
    tables = {case: [] for case in itertools.product(speeds, ride["classes"])}
    for (speed_kmh, road_class), out in tables.items():
        case = frames[(frames["speed_kmh"] == speed_kmh) & (frames["road"] == road_class)]
        for metric in ride["metrics"]:
            ids = {"speed_kmh": speed_kmh, "road": road_class, "tire": "linear", "metric": metric}
            out.append(_case_indices(problem, case[metric].to_numpy(), sobol, ids))
    if time_domain_metrics_path is not None:
        columns = ["sample", "road", "speed_kmh", "tire", *TIME_DOMAIN_METRICS]
        if time_domain_parts:
            std = sobol_time_domain(ride)
            simulated = _gathered(time_domain_parts, std["n_samples"], ("tire", "speed_kmh", "road"))
        else:
            simulated = pd.DataFrame({name: pd.Series(dtype=float) for name in columns})
            simulated = simulated.astype({"sample": np.int64, "road": "string", "tire": "string"})
        write_table(simulated[columns], time_domain_metrics_path, units=RIDE_UNITS)
        for (tire, speed_kmh, road_class), case in simulated.groupby(
            ["tire", "speed_kmh", "road"], sort=False
        ):
            for metric in (*ride["metrics"], *SOBOL_TIME_DOMAIN_EXTRA):
                ids = {"speed_kmh": speed_kmh, "road": road_class, "tire": tire, "metric": metric}
                tables[speed_kmh, road_class].append(
                    _case_indices(problem, case[metric].to_numpy(), sobol, ids)
                )
    indices = pd.concat([table for out in tables.values() for table in out], ignore_index=True)
    write_table(indices, indices_path, units=RIDE_UNITS)


# runs per solver call of a time-domain ride Sobol job: a progress line between calls
CHUNK_BATCH_RUNS = 1024


def run_ride_sobol_chunk(
    vehicle_path, samples_path, ride: dict, simulation: dict, speed_kmh: float, chunk: int, out_path
):
    """Simulate one chunk of the time-domain Sobol design at one speed on every class and tyre model.

    The chunk is rows ``chunk * chunk_size`` up to the next chunk of the ride design
    (:func:`sobol_time_domain`). Each class's road is its generated road
    of ``ride.time_domain`` (:func:`ride_road`), the same for every sample; each run lasts
    ``duration`` at ``simulation.dt`` with the in-loop ride metrics after the settling time
    (:func:`ride_settle`), metrics only, :data:`CHUNK_BATCH_RUNS` runs per solver call. Writes
    ``sample, road, speed_kmh, tire`` and :data:`TIME_DOMAIN_METRICS`.
    """
    from qvm.solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    std = sobol_time_domain(ride)
    samples = read_table(samples_path)
    if len(samples) != std["n_samples"]:
        raise ValueError(
            f"{samples_path} holds {len(samples)} samples; expected the {std['n_samples']} of ride.n_base"
        )
    lo, hi = chunk * std["chunk_size"], min((chunk + 1) * std["chunk_size"], std["n_samples"])
    if lo >= hi:
        raise ValueError(f"chunk {chunk} of size {std['chunk_size']} is past the {std['n_samples']} samples")
    part = samples.iloc[lo:hi]
    params = part[list(PARAMETER_NAMES)].to_numpy()
    settle = ride_settle(spec, ride)
    label = f"ride sobol chunk {chunk:04d}, {speed_kmh:g} km/h"
    progress = Progress(len(part) * len(ride["classes"]) * len(std["tire_models"]), label)
    frames = []
    for road_class in ride["classes"]:
        road = ride_road(ride, road_class)
        for tire in std["tire_models"]:
            metrics = {name: [] for name in TIME_DOMAIN_METRICS}
            for start in range(0, len(part), CHUNK_BATCH_RUNS):
                result = simulate(
                    params[start : start + CHUNK_BATCH_RUNS],
                    road,
                    float(speed_kmh),
                    dt=simulation["dt"],
                    duration=std["duration"],
                    tire=tire,
                    suspension=spec.suspension,
                    keep_states=False,
                    comfort=True,
                    settle=settle,
                )
                for name in TIME_DOMAIN_METRICS:
                    metrics[name].append(result.metrics[name])
                progress.advance(len(result.metrics[TIME_DOMAIN_METRICS[0]]))
            frame = pd.DataFrame({name: np.concatenate(values) for name, values in metrics.items()})
            frame.insert(0, "tire", tire)
            frame.insert(0, "speed_kmh", float(speed_kmh))
            frame.insert(0, "road", road_class)
            frame.insert(0, "sample", part["sample"].to_numpy())
            frames.append(frame)
    write_table(pd.concat(frames, ignore_index=True), out_path, units=RIDE_UNITS)
    progress.finish()


def run_time_domain(vehicle_path, ride: dict, simulation: dict, out_path):
    """The reference vehicle simulated on each class's generated road at each speed and tyre model.

    In-loop ride metrics (``qvm.simulate(..., comfort=True)``) after the settling time, next to
    the linear spectral value of each stationary metric and the relative standard deviation a
    linear time-domain estimate of it has over the settled record.
    """
    from qvm.solve import simulate  # numba: imported by the jobs that simulate only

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
