"""The ride stage's rules and cost: what the stage's config must satisfy and what its jobs need.

The config checks of the ``ride`` key (:func:`check_ride`, called by
:func:`qvm.study.config.check_study`), the resolved time-domain Sobol settings, the memory and
run time of its jobs and the values its tables store (for :mod:`qvm.study.resources`), and the
roads and settling time the stage runs with. Nothing here simulates: the stage itself is
:mod:`qvm.stages.ride`.
"""

from __future__ import annotations

from qvm.measures.columns import METRIC_UNITS, RIDE_METRIC_NAMES, RIDE_METRIC_UNITS
from qvm.measures.comfort import MTVV_WINDOW, WK_PARAMETERS
from qvm.measures.spectral import STATIONARY_METRICS, settling_time
from qvm.road import ISO8608Road, ISO8608Spectrum, RoadError
from qvm.sensitivity.sizes import n_sobol_samples
from qvm.study.errors import ConfigError
from qvm.study.errors import _at as _source  # the layer a key came from, as check_study names it
from qvm.study.layout import MAX_CHUNKS
from qvm.vehicle.parameters import PARAMETER_NAMES, VehicleFileError, load_vehicle

__all__ = [
    "RIDE_UNITS",
    "TIME_DOMAIN_METRICS",
    "SOBOL_TIME_DOMAIN_EXTRA",
    "RIDE_CHUNK_BASE_MB",
    "RIDE_CHUNK_MB_PER_RUN",
    "check_ride",
    "sobol_time_domain",
    "ride_sobol_chunk_count",
    "ride_sobol_chunk_peak_mb",
    "ride_stored_values",
    "ride_spectrum",
    "ride_road",
    "ride_settle",
]

# Peak memory of a time-domain ride Sobol job (ride_sobol_chunk_peak_mb), calibrated on the
# max_rss of the lajqi2012_ride study's jobs (results/<study>/benchmarks/ride_sobol_chunk_*.tsv):
# 400 MB holding 4096 runs, 436 MB holding 8192 (chunks of 2048 on four classes, 200 s at 1 ms)
RIDE_CHUNK_BASE_MB = 365  # [MB] interpreter, numba kernels, scipy, the generated road and its samples
RIDE_CHUNK_MB_PER_RUN = 0.009  # [MB] per run held: the solver's per-run arrays, the metrics, the table
# metrics of the time-domain Sobol indices besides ride.metrics: the lift-off tyre's time off the
# road, which the linear model has no counterpart of
SOBOL_TIME_DOMAIN_EXTRA = ("contact_loss_s",)

# the solver's metrics a time-domain row keeps: the ride metrics, the contact measures and the
# largest compression and extension (the stroke used, when the vehicle file states one)
TIME_DOMAIN_METRICS = (
    *RIDE_METRIC_NAMES,
    "rms_body_acc",
    "contact_loss_s",
    "min_tire_force",
    "max_compression",
    "max_extension",
)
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

    Called by :func:`qvm.study.config.check_study`; ``vehicle`` is the vehicle file's path if not
    ``config["vehicle"]``.

    Raises
    ------
    qvm.study.config.ConfigError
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
    chunks = ride_sobol_chunk_count(ride)
    if chunks > MAX_CHUNKS:  # the part ids of the time-domain Sobol jobs have four digits
        std = sobol_time_domain(ride)
        raise ConfigError(
            f"{_source(where, 'ride.sobol_time_domain.chunk_size', 'ride.n_base')}: key "
            f"'ride.sobol_time_domain.chunk_size' = {std['chunk_size']} splits the {std['n_samples']} runs into "
            f"{chunks} chunks per speed; the chunk ids have four digits: expected at most {MAX_CHUNKS} chunks, "
            f"ride.sobol_time_domain.chunk_size >= {-(-std['n_samples'] // MAX_CHUNKS)}"
        )
    try:
        spec = load_vehicle(config["vehicle"] if vehicle is None else vehicle)
    except VehicleFileError as exc:
        raise ConfigError(f"{_source(where, 'vehicle')}: key 'vehicle': {exc}") from None
    if not spec.suspension.is_linear:
        raise ConfigError(
            f"{_source(where, 'ride.classes', 'vehicle')}: key 'ride.classes': the ride stage's spectral route is for the linear model; "
            f"{config['vehicle']} has a nonlinear suspension (expected ride.classes: [] for it)"
        )
    if spec.groups:
        raise ConfigError(
            f"{_source(where, 'ride.classes', 'vehicle')}: key 'ride.classes': the ride stage's Sobol indices are per "
            f"parameter; {config['vehicle']} groups its parameters (expected a vehicle file without groups, or "
            "ride.classes: [])"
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
    _check_sobol_time_domain(config, where, settle)


def _check_sobol_time_domain(config: dict, where, settle: float) -> None:
    """The rules of ``ride.sobol_time_domain`` (nothing when its tire_models is empty)."""
    ride, dt = config["ride"], config["simulation"]["dt"]
    std = ride["sobol_time_domain"]
    if not std["tire_models"]:
        return
    if std["duration"] is None:
        return  # time_domain.duration, checked above
    duration, key = std["duration"], "ride.sobol_time_domain.duration"
    steps = duration / dt
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise ConfigError(
            f"{_source(where, key, 'simulation.dt')}: key '{key}' = {duration} s must be a whole number of steps of "
            f"simulation.dt = {dt} s"
        )
    fastest = max(ride["speeds_kmh"])
    needed = fastest / 3.6 * duration
    if ride["time_domain"]["road_length"] < needed:
        raise ConfigError(
            f"{_source(where, 'ride.time_domain.road_length', key)}: key 'ride.time_domain.road_length' = "
            f"{ride['time_domain']['road_length']} m is shorter than the {needed:.6g} m driven in {duration} s ({key}) at "
            f"{fastest:g} km/h; expected at least {needed:.6g} m (the road would repeat)"
        )
    if duration - settle < MTVV_WINDOW:
        raise ConfigError(
            f"{_source(where, key, 'ride.time_domain.settle')}: key '{key}' = {duration} s leaves {duration - settle:.4g} s after the "
            f"settling time of {settle:.4g} s; expected at least {MTVV_WINDOW:g} s (the MTVV window)"
        )


def sobol_time_domain(ride: dict) -> dict:
    """``ride.sobol_time_domain`` with its null resolved: tire_models, duration [s], chunk_size,
    and ``n_base`` (ride.n_base) and ``n_samples``, the rows of the ride design (N (D + 2)).

    Every row of the ride design is simulated, so the time-domain and the spectral indices come
    from the same parameter sets and differ by the model alone (and sampling error).
    """
    std = ride["sobol_time_domain"]
    n_base = ride["n_base"]
    duration = ride["time_domain"]["duration"] if std["duration"] is None else std["duration"]
    return {
        "tire_models": list(std["tire_models"]),
        "n_base": int(n_base),
        "duration": float(duration),
        "chunk_size": int(std["chunk_size"]),
        "n_samples": n_sobol_samples(int(n_base), len(PARAMETER_NAMES), False),
    }


def ride_sobol_chunk_count(ride: dict) -> int:
    """Jobs per speed of the time-domain Sobol stage (0 without classes or tyre models)."""
    std = sobol_time_domain(ride)
    if not ride["classes"] or not std["tire_models"]:
        return 0
    return -(-std["n_samples"] // std["chunk_size"])


def _chunk_runs(ride: dict) -> int:
    """Runs of the largest time-domain ride Sobol job: its chunk on every class and tyre model."""
    std = sobol_time_domain(ride)
    return min(std["chunk_size"], std["n_samples"]) * len(ride["classes"]) * len(std["tire_models"])


def ride_sobol_chunk_peak_mb(config: dict) -> float:
    """Peak memory [MB] of one time-domain ride Sobol job, before any margin (0 without one).

    Metrics only: :data:`RIDE_CHUNK_BASE_MB` + :data:`RIDE_CHUNK_MB_PER_RUN` per run the job
    holds (its chunk on every class and tyre model).
    """
    ride = config["ride"]
    if not ride_sobol_chunk_count(ride):
        return 0.0
    return RIDE_CHUNK_BASE_MB + RIDE_CHUNK_MB_PER_RUN * _chunk_runs(ride)


def ride_stored_values(config: dict) -> int:
    """float64 values the ride stage's tables store (0 without classes), for
    :func:`qvm.study.resources.study_bytes`: the spectral metrics (parts and gathered), the design, the
    time-domain Sobol metrics (parts and gathered) and the indices."""
    ride = config["ride"]
    if not ride["classes"]:
        return 0
    d = len(PARAMETER_NAMES)
    cases = len(ride["classes"]) * len(ride["speeds_kmh"])
    n_spectral = n_sobol_samples(ride["n_base"], d, False)
    spectral = 2 * n_spectral * cases * len(STATIONARY_METRICS) + n_spectral * d
    std = sobol_time_domain(ride)
    tires = len(std["tire_models"]) if ride_sobol_chunk_count(ride) else 0
    time_domain = 2 * std["n_samples"] * cases * tires * len(TIME_DOMAIN_METRICS)
    n_metrics = len(ride["metrics"])
    indices = cases * d * 4 * (n_metrics + tires * (n_metrics + len(SOBOL_TIME_DOMAIN_EXTRA)))
    return spectral + time_domain + indices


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
