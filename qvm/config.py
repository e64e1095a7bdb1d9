"""Study configuration: schema validation with defaults, then the checks a schema cannot say.

The schema (``qvm/schemas/config.schema.yaml``, package data read by :mod:`qvm.schemas`) gives
every key its type, unit, bounds and default; its type checker takes a number as finite and an
integer as written without a decimal point. :func:`check_study` adds what a schema cannot say:
N a power of two, the duration a whole number of steps and long enough to cover the road at the
slowest speed, the step fine enough for the shortest bump at the fastest speed, for the
verification sine and for the fastest mode of every parameter set the study runs, the
time-series rate dividing the sample rate, and a valid vehicle file. Every message names the
config file and the key.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import yaml

from . import schemas
from .parameters import VehicleFileError, load_vehicle, read_yaml
from .road import KMH, CosineBumps, RoadError

__all__ = [
    "ConfigError",
    "MIN_STEPS_PER_FEATURE",
    "load_config",
    "find_vehicle",
    "validate_schema",
    "check_study",
    "decimation",
]

# Fewest steps of dt over which a bump passes (at the fastest speed) or the verification sine
# completes a period. The solver takes the road linear between samples: at 10 steps a
# H/2 (1 - cos) bump keeps its sampled peak within H (1 - cos(pi/10))/2 = 2.4 % of H, while at
# the Nyquist limit of 2 steps its samples can land on the flat road either side and the bump
# is not seen at all. (A bump of 1.39 m at 40 km/h lasts 0.125 s: 125 steps of 1 ms.)
MIN_STEPS_PER_FEATURE = 10


class ConfigError(ValueError):
    """A study configuration breaks a rule; the message names the file and the key."""


def validate_schema(config: dict, where="config") -> dict:
    """Validate against the study config schema, filling defaults in place; return the config."""
    errors = schemas.errors(config, "config")
    if errors:
        raise ConfigError(_message(errors[0], where))
    return config


def _message(error, where) -> str:
    """jsonschema's message, or for a number the stricter type checker refused, what it wants."""
    key = ".".join(str(p) for p in error.absolute_path) or "(top level)"
    value = error.instance
    # the schema's description of the key says what it is and its unit
    about = error.schema.get("description") if isinstance(error.schema, dict) else None
    about = f" ({about})" if about else ""
    if error.validator == "type" and isinstance(value, float) and not math.isfinite(value):
        return f"{where}: key '{key}' = {value} must be a finite number{about}"
    if error.validator == "type" and isinstance(value, float) and error.validator_value == "integer":
        example = int(value) if value.is_integer() else round(value)
        return (
            f"{where}: key '{key}' = {value!r} must be an integer; expected it written without a "
            f"decimal point, e.g. {example}{about}"
        )
    return f"{where}: key '{key}': {error.message}{about}"


def find_vehicle(vehicle, config_path=None) -> Path:
    """Where the vehicle file named by a config's ``vehicle`` key is.

    An absolute path is taken as it is. A relative one (``config/vehicles/x.yaml``, relative to
    the project root where Snakemake runs) is looked up in the working directory first and, if
    absent there, in the config file's folder and each of its parents, so that
    ``qvm check /path/to/project/config/config.yaml`` finds the project's vehicle from anywhere.

    Returns
    -------
    Path
        The first candidate that exists, else ``vehicle`` itself (which then is not found).
    """
    vehicle = Path(vehicle)
    if vehicle.is_absolute() or vehicle.is_file() or config_path is None:
        return vehicle
    folder = Path(os.path.abspath(config_path)).parent
    for base in [folder, *folder.parents]:
        if (base / vehicle).is_file():
            return base / vehicle
    return vehicle


def load_config(path) -> dict:
    """Read, validate (with defaults) and check a study config file.

    The vehicle file is found by :func:`find_vehicle`; the returned config keeps ``vehicle``
    as the file wrote it.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: config file not found")
    try:
        config = read_yaml(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(config, dict):
        raise ConfigError(f"{path}: expected a mapping of study keys")
    validate_schema(config, where=str(path))
    vehicle = find_vehicle(config["vehicle"], path)
    if not vehicle.is_file():
        raise ConfigError(
            f"{path}: key 'vehicle': {vehicle}: vehicle file not found; looked in the working directory "
            f"{Path.cwd()} and in {Path(os.path.abspath(path)).parent} and its parents"
        )
    check_study(config, where=str(path), vehicle=vehicle)
    return config


def _whole_steps(value, dt, key, where):
    n = round(value / dt)
    if n < 1 or abs(n * dt - value) > 1e-9 * value:
        raise ConfigError(
            f"{where}: key '{key}' = {value} s must be a whole number of steps of simulation.dt = {dt} s"
        )


def _resolution(config, dt, where):
    """The step must resolve the shortest bump at the fastest speed, and the verification sine."""
    fastest = max(
        [("speeds_kmh", v) for v in config["speeds_kmh"]] + [("oat.speed_kmh", config["oat"]["speed_kmh"])],
        key=lambda item: item[1],
    )
    bumps = config["road"]["bumps"]
    if bumps:
        i = min(range(len(bumps)), key=lambda j: bumps[j]["length"])
        length = bumps[i]["length"]
        passage = length / (fastest[1] * KMH)
        if passage < MIN_STEPS_PER_FEATURE * dt:
            raise ConfigError(
                f"{where}: key 'simulation.dt' = {dt} s is too coarse for the road: bump road.bumps.{i} "
                f"({length} m long) passes in {passage:.3g} s at {fastest[1]:g} km/h ({fastest[0]}), "
                f"only {passage / dt:.3g} steps; expected dt <= {passage / MIN_STEPS_PER_FEATURE:.3g} s, "
                f"at least {MIN_STEPS_PER_FEATURE} steps per bump (fewer lose its peak, under 2 can miss it)"
            )
    omega = config["verification"]["omega"]
    period = 2 * math.pi / omega
    if period < MIN_STEPS_PER_FEATURE * dt:
        raise ConfigError(
            f"{where}: key 'verification.omega' = {omega} rad/s is too fast for simulation.dt = {dt} s: "
            f"one period of the sine is {period:.3g} s, only {period / dt:.3g} steps; expected "
            f"omega <= {2 * math.pi / (MIN_STEPS_PER_FEATURE * dt):.4g} rad/s, at least "
            f"{MIN_STEPS_PER_FEATURE} steps per period"
        )


def check_study(config: dict, where="config", vehicle=None) -> None:
    """Cross-key rules of a schema-validated config (see the module docstring).

    ``vehicle`` is the vehicle file's path if not ``config["vehicle"]`` (relative to the
    working directory, where Snakemake runs).
    """
    dt = config["simulation"]["dt"]
    duration = config["simulation"]["duration"]
    _whole_steps(duration, dt, "simulation.duration", where)
    _whole_steps(config["verification"]["duration"], dt, "verification.duration", where)

    sobol = config["sobol"]
    n_base = sobol["n_base"]
    if n_base & (n_base - 1):
        raise ConfigError(
            f"{where}: key 'sobol.n_base' = {n_base} must be a power of two (e.g. {1 << n_base.bit_length()})"
        )
    rate = sobol["timeseries_rate_hz"]
    if rate > 0:
        every = 1 / (rate * dt)
        if abs(every - round(every)) > 1e-9 * every or round(every) < 1:
            raise ConfigError(
                f"{where}: key 'sobol.timeseries_rate_hz' = {rate} Hz must divide the sample rate 1/dt = {1 / dt:g} Hz"
            )

    try:
        road = CosineBumps.from_config(config["road"])
    except RoadError as exc:
        raise ConfigError(f"{where}: key 'road': {exc}") from None
    for key, speed in [
        ("speeds_kmh", min(config["speeds_kmh"])),
        ("oat.speed_kmh", config["oat"]["speed_kmh"]),
    ]:
        needed = road.traverse_time(speed)
        if duration < needed:
            raise ConfigError(
                f"{where}: key 'simulation.duration' = {duration} s is shorter than the {needed:.3g} s "
                f"the road of {road.length} m takes at {speed:g} km/h ({key}); expected at least {needed:.3g} s"
            )
    _resolution(config, dt, where)

    try:
        spec = load_vehicle(config["vehicle"] if vehicle is None else vehicle)
    except VehicleFileError as exc:
        raise ConfigError(f"{where}: key 'vehicle': {exc}") from None
    _modes_resolved(spec, dt, where)


def _modes_resolved(spec, dt, where):
    """dt must sample the fastest mode of every parameter set the study will run: the
    reference and, for OAT and Sobol, every corner of the ranges (the stiffest is a corner)."""
    import itertools

    import numpy as np

    from .model import check_time_step

    sets = [spec.parameters.as_array()]
    if spec.ranges:
        sets += [np.array(corner) for corner in itertools.product(*spec.bounds)]
    try:
        check_time_step(np.array(sets), dt)
    except ValueError as exc:
        raise ConfigError(f"{where}: key 'simulation.dt': {exc}") from None


def decimation(config: dict) -> int:
    """Keep every n-th full-rate sample for the stored Sobol time series (0: store none)."""
    rate = config["sobol"]["timeseries_rate_hz"]
    return 0 if rate == 0 else int(round(1 / (rate * config["simulation"]["dt"])))
