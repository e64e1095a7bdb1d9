"""Study configuration: schema validation with defaults, then the checks a schema cannot say.

The schema (``qvm/schemas/config.schema.yaml``, package data read by :mod:`qvm.schemas`) gives
every key its type, unit, bounds and default; its type checker takes a number as finite and an
integer as written without a decimal point. :func:`check_study` adds what a schema cannot say:
N a power of two, the duration a whole number of steps and long enough to cover the road at the
slowest speed, the step fine enough for the shortest bump at the fastest speed, for the
verification sine and for the fastest mode of every parameter set the study runs, the
time-series rate dividing the sample rate, and a valid vehicle file. :func:`check_baseline`
refuses a run that would replace a study's results with those of another vehicle. Every message
names the key and where its value came from: the config file, or for a config that Snakemake
merged from several, the one that set the key (``where`` is then a
:class:`qvm.study.sources.ConfigSources`).
"""

from __future__ import annotations

import contextlib
import itertools
import math
import os
import warnings
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from qvm import schemas
from qvm.measures.columns import RIDE_METRIC_NAMES
from qvm.measures.comfort import MTVV_WINDOW, wk_sos
from qvm.measures.spectral import settling_time
from qvm.road import (
    KMH,
    ROAD_KEYS,
    ISO8608Road,
    RoadError,
    driven_past_end,
    road_config,
    road_from_config,
    road_type,
)
from qvm.road.config import file_sha256 as _file_sha256
from qvm.road.profile import warn_unit_slip
from qvm.schemas import PlausibilityWarning
from qvm.sensitivity.sizes import n_sobol_samples
from qvm.study.errors import ConfigError, _at
from qvm.study.layout import MAX_CHUNKS, oat_speeds, speed_label_problem
from qvm.study.optimize import check_optimize
from qvm.study.ride import check_ride
from qvm.study.sources import ConfigSources, read_config_file
from qvm.vehicle.model import check_time_step
from qvm.vehicle.parameters import VehicleFileError, load_vehicle

__all__ = [
    "ConfigError",
    "MIN_STEPS_PER_FEATURE",
    "load_config",
    "locate_vehicle",
    "find_vehicle",
    "locate_road_files",
    "check_roads_layers",
    "validate_schema",
    "check_not_a_vehicle_file",
    "check_study",
    "decimation",
]

# Fewest steps of dt over which a bump passes (at the fastest speed) or the verification sine
# completes a period. The solver takes the road linear between samples: at 10 steps a
# H/2 (1 - cos) bump keeps its sampled peak within H (1 - cos(pi/10))/2 = 2.4 % of H, while at
# the Nyquist limit of 2 steps its samples can land on the flat road either side and the bump
# is not seen at all. (A bump of 1.39 m at 40 km/h lasts 0.125 s: 125 steps of 1 ms.)
MIN_STEPS_PER_FEATURE = 10


# Keys of a vehicle file (qvm/schemas/vehicle.schema.yaml) that no study config has: a file with
# `parameters` and one of these, and no `study`, was meant as the config's `vehicle`.
VEHICLE_FILE_KEYS = ("name", "ranges")


def validate_schema(config: dict, where="config") -> dict:
    """Validate against the study config schema, filling defaults in place; return the config."""
    errors = schemas.errors(config, "config")
    if errors:
        raise ConfigError(_message(errors[0], where))
    return config


def _culprit(error) -> str:
    """The dotted key an error is about: for an unknown or missing key, that key itself."""
    path = [str(p) for p in error.absolute_path]
    if error.validator == "additionalProperties":
        allowed = error.schema.get("properties", {})
        path.append(next(str(name) for name in error.instance if name not in allowed))
    elif error.validator == "required":
        path.append(next(name for name in error.validator_value if name not in error.instance))
    return ".".join(path)


def _hint(error) -> str:
    """What to write instead, for the slips that a value typed on the command line invites."""
    if error.validator == "type" and error.validator_value == "array" and isinstance(error.instance, str):
        return "; expected a list, e.g. [20, 40] (on the command line: --config 'speeds_kmh=[20, 40]')"
    unknown = _culprit(error).rpartition(".")[2]
    if error.validator == "additionalProperties" and ":" in unknown:
        name, _, value = unknown.partition(":")
        return f"; YAML needs a space after the colon: {{{name}: {value}}}"
    return ""


def _message(error, where) -> str:
    """jsonschema's message, or for a number the stricter type checker refused, what it wants."""
    key = ".".join(str(p) for p in error.absolute_path) or "(top level)"
    where = _at(where, _culprit(error))
    value = error.instance
    # the schema's description of the key says what it is and its unit
    about = error.schema.get("description") if isinstance(error.schema, dict) else None
    about = f" ({about})" if about and key != "(top level)" else ""
    if error.validator == "type" and isinstance(value, float) and not math.isfinite(value):
        return f"{where}: key '{key}' = {value} must be a finite number{about}"
    if error.validator == "type" and isinstance(value, float) and error.validator_value == "integer":
        example = int(value) if value.is_integer() else round(value)
        return (
            f"{where}: key '{key}' = {value!r} must be an integer; expected it written without a "
            f"decimal point, e.g. {example}{about}"
        )
    return f"{where}: key '{key}': {error.message}{_hint(error)}{about}"


def check_not_a_vehicle_file(data, where) -> None:
    """Refuse a vehicle file given where a study config belongs (``--configfile``, ``qvm check``)."""
    if not isinstance(data, Mapping) or "study" in data or "parameters" not in data:
        return
    found = [key for key in VEHICLE_FILE_KEYS if key in data]
    if found:
        raise ConfigError(
            f"{where}: this looks like a vehicle file (it has 'parameters' and {found}, no 'study'), "
            f"not a study config; pass it as --config vehicle={where} (with study=<name> for results "
            f"of their own), or set vehicle: {where} in a study file"
        )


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


def _read_config_file(path: Path) -> dict:
    config = read_config_file(path)
    check_not_a_vehicle_file(config, path)
    return config


def load_config(*paths) -> dict:
    """Read, merge, validate (with defaults) and check one or more study config files.

    Several files are layered as Snakemake layers ``config/config.yaml`` and each
    ``--configfile``: in order, each merged key by key into what came before, so
    ``load_config("config/config.yaml", "config/studies/x.yaml")`` is the config study ``x``
    runs with. The vehicle file is found by :func:`find_vehicle`, relative to the last file that
    names it; the returned config keeps ``vehicle`` as that file wrote it.
    """
    if not paths:
        raise ConfigError("no config file given")
    contents = {Path(path): _read_config_file(Path(path)) for path in paths}
    sources = ConfigSources(list(zip(map(str, contents), contents.values(), strict=True)))
    config = sources.merged()
    where = sources if len(paths) > 1 else str(paths[0])  # one file: every value is its or a default
    check_roads_layers(config, sources)
    validate_schema(config, where=where)
    config.pop("replace_results")  # a permission of one workflow run (check_baseline), not a setting
    check_study(
        config,
        where=where,
        vehicle=locate_vehicle(config, *paths),
        road_files=locate_road_files(config, *paths),
        accept_implausible=config.pop("accept_implausible_units"),
    )
    return config


def locate_vehicle(config: dict, *paths) -> Path:
    """The vehicle file of a config read from ``paths``, found relative to the last that names it.

    Raises
    ------
    ConfigError
        If it is not found, naming the file whose ``vehicle`` key points nowhere.
    """
    named_by = next((Path(p) for p in reversed(paths) if "vehicle" in _read_config_file(Path(p))), None)
    vehicle = find_vehicle(config["vehicle"], named_by)
    if not vehicle.is_file():
        folder = Path(os.path.abspath(named_by)).parent if named_by else Path.cwd()
        raise ConfigError(
            f"{named_by or 'config'}: key 'vehicle': {vehicle}: vehicle file not found; looked in the "
            f"working directory {Path.cwd()} and in {folder} and its parents"
        )
    return vehicle


def locate_road_files(config: dict, *paths) -> dict:
    """The profile CSVs of a config's csv roads, found as :func:`locate_vehicle` finds the vehicle.

    Returns
    -------
    dict
        Road key (``road``, ``roads.<name>``) -> the file found (or the path as written, which
        :func:`check_study` then refuses as not found).
    """
    found = {}
    for key, road in _roads_of(config):
        if isinstance(road, Mapping) and road.get("type") == "csv" and isinstance(road.get("path"), str):
            top, _, name = key.partition(".")
            named_by = next(
                (Path(p) for p in reversed(paths) if _names_path(_read_config_file(Path(p)).get(top), name)),
                None,
            )
            found[key] = find_vehicle(road["path"], named_by)
    return found


def _names_path(value, name) -> bool:
    """Whether a config file's road (or its roads entry ``name``) sets ``path``."""
    if name:
        value = value.get(name) if isinstance(value, Mapping) else None
    return isinstance(value, Mapping) and "path" in value


def _roads_of(config: dict):
    """(key, road mapping) of the roads a config runs: each of ``roads``, else ``road``."""
    if config.get("roads"):
        return [(f"roads.{name}", road) for name, road in config["roads"].items()]
    return [("road", config.get("road", {}))]


def _refuse_roads_with_fleet(config: dict, where) -> None:
    if config.get("roads") and "fleet" in config:
        raise ConfigError(
            f"{_at(where, 'roads', 'fleet')}: key 'roads': a study runs several roads or several vehicles, "
            "not both; expected roads or fleet"
        )


def check_roads_layers(config: dict, sources) -> None:
    """Refuse ``roads`` with ``fleet``, or with a ``road`` set in the same or a later layer.

    ``road`` is in every merged config (``config/config.yaml`` sets the paper's bumps), so only a
    ``road`` that a layer at or after the first that sets ``roads`` gives is a conflict: a study
    file that names both, or a ``--config road=...`` on a roads study.

    Parameters
    ----------
    config : dict
        The merged config.
    sources : qvm.study.sources.ConfigSources
        Its layers.
    """
    if "roads" not in config:
        return
    _refuse_roads_with_fleet(config, sources)
    labels = [label for label, _ in sources.layers]
    if not sources.origin("roads"):  # empty: the schema refuses it, naming the key
        return
    first = min(labels.index(label) for label in sources.origin("roads"))
    clash = [label for label in sources.origin("road") if labels.index(label) >= first]
    if clash:
        raise ConfigError(
            f"{', '.join(clash)}: key 'road' is set next to 'roads' ({', '.join(sources.origin('roads'))}): a "
            "roads study takes its roads from roads; expected one of them (a single road: road; several: "
            "roads, one entry each)"
        )


def _whole_steps(value, dt, key, where):
    n = round(value / dt)
    if n < 1 or abs(n * dt - value) > 1e-9 * value:
        raise ConfigError(
            f"{_at(where, key, 'simulation.dt')}: key '{key}' = {value} s must be a whole number of steps "
            f"of simulation.dt = {dt} s"
        )


def _fastest(config):
    """(key, speed) of the fastest speed the study runs over its road. [km/h]"""
    morris = config.get("screening", {}).get("morris", {})
    screening = (
        [("screening.morris.speeds_kmh", v) for v in (morris.get("speeds_kmh") or [])]
        if morris.get("trajectories")
        else []
    )
    return max(
        [("speeds_kmh", v) for v in config["speeds_kmh"]]
        + [("oat.speed_kmh", v) for v in oat_speeds(config["oat"])]
        + screening,
        key=lambda item: item[1],
    )


def _road_resolution(config, dt, where, key, road):
    """The step must resolve the shortest bump (or a generated road's shortest wavelength) at the
    fastest speed."""
    fastest = _fastest(config)
    if isinstance(road, ISO8608Road):
        hi = road.spectrum.band[1]
        passage = 1 / (hi * fastest[1] * KMH)
        if passage < MIN_STEPS_PER_FEATURE * dt:
            raise ConfigError(
                f"{_at(where, 'simulation.dt', fastest[0], key)}: key 'simulation.dt' = {dt} s is too coarse "
                f"for {key}: its shortest wavelength, 1/{hi:g} m (band), passes in {passage:.3g} s at "
                f"{fastest[1]:g} km/h ({fastest[0]}), only {passage / dt:.3g} steps; expected dt <= "
                f"{passage / MIN_STEPS_PER_FEATURE:.3g} s, at least {MIN_STEPS_PER_FEATURE} steps per wavelength"
            )
    bumps = config_road(config, key).get("bumps") if road_type(config_road(config, key)) == "bumps" else None
    if bumps:
        i = min(range(len(bumps)), key=lambda j: bumps[j]["length"])
        length = bumps[i]["length"]
        passage = length / (fastest[1] * KMH)
        if passage < MIN_STEPS_PER_FEATURE * dt:
            raise ConfigError(
                f"{_at(where, 'simulation.dt', fastest[0], f'{key}.bumps')}: key 'simulation.dt' = {dt} s "
                f"is too coarse for the road: bump {key}.bumps.{i} "
                f"({length} m long) passes in {passage:.3g} s at {fastest[1]:g} km/h ({fastest[0]}), "
                f"only {passage / dt:.3g} steps; expected dt <= {passage / MIN_STEPS_PER_FEATURE:.3g} s, "
                f"at least {MIN_STEPS_PER_FEATURE} steps per bump (fewer lose its peak, under 2 can miss it)"
            )


def config_road(config: dict, key: str) -> dict:
    """The road mapping at ``key`` (``road`` or ``roads.<name>``)."""
    top, _, name = key.partition(".")
    return config[top][name] if name else config[top]


def _set_road(config: dict, key: str, road: dict) -> None:
    top, _, name = key.partition(".")
    if name:
        config[top][name] = road
    else:
        config[top] = road


def _resolution(config, dt, where):
    """The step must resolve the verification sine."""
    omega = config["verification"]["omega"]
    period = 2 * math.pi / omega
    if period < MIN_STEPS_PER_FEATURE * dt:
        raise ConfigError(
            f"{_at(where, 'verification.omega', 'simulation.dt')}: key 'verification.omega' = {omega} rad/s is too fast for simulation.dt = {dt} s: "
            f"one period of the sine is {period:.3g} s, only {period / dt:.3g} steps; expected "
            f"omega <= {2 * math.pi / (MIN_STEPS_PER_FEATURE * dt):.4g} rad/s, at least "
            f"{MIN_STEPS_PER_FEATURE} steps per period"
        )


@contextlib.contextmanager
def _unit_slips(accept: bool, where, key: str):
    """Within: a :class:`qvm.schemas.PlausibilityWarning` (a magnitude that looks like a unit slip)
    is a ConfigError naming ``key``, unless ``accept`` (``accept_implausible_units``): then it stays
    a warning."""
    if accept:
        yield
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        try:
            yield
        except PlausibilityWarning as slip:
            raise ConfigError(
                f"{_at(where, key)}: key '{key}': {slip}. In a study a unit slip is an error: fix the "
                "unit, or set accept_implausible_units: true if the value is meant"
            ) from None


def check_study(
    config: dict, where="config", vehicle=None, road_files=None, accept_implausible=False
) -> None:
    """Cross-key rules of a schema-validated config (see the module docstring).

    ``vehicle`` is the vehicle file's path if not ``config["vehicle"]`` (relative to the
    working directory, where Snakemake runs); ``road_files`` maps a road key (``road``,
    ``roads.<name>``) to its profile CSV if not at its ``path``. Each road is reduced to the keys
    its type reads (:func:`qvm.road.road_config`), a profile's ``sha256`` filled in, and
    ``simulation.settle`` resolved (a number with a ride metric in ``sobol.metrics``), in place.
    A vehicle parameter or road profile whose magnitude looks like a unit slip (a
    :class:`qvm.schemas.PlausibilityWarning`) is refused unless ``accept_implausible`` (the
    config's ``accept_implausible_units``, taken out of the config by the caller).
    """
    _speed_labels(config, where)
    dt = config["simulation"]["dt"]
    duration = config["simulation"]["duration"]
    _whole_steps(duration, dt, "simulation.duration", where)
    _whole_steps(config["verification"]["duration"], dt, "verification.duration", where)

    sobol = config["sobol"]
    n_base = sobol["n_base"]
    if n_base & (n_base - 1):
        raise ConfigError(
            f"{_at(where, 'sobol.n_base')}: key 'sobol.n_base' = {n_base} must be a power of two (e.g. {1 << n_base.bit_length()})"
        )
    rate = sobol["timeseries_rate_hz"]
    if rate > 0:
        every = 1 / (rate * dt)
        if abs(every - round(every)) > 1e-9 * every or round(every) < 1:
            raise ConfigError(
                f"{_at(where, 'sobol.timeseries_rate_hz', 'simulation.dt')}: key 'sobol.timeseries_rate_hz' "
                f"= {rate} Hz must divide the sample rate 1/dt = {1 / dt:g} Hz"
            )

    _refuse_roads_with_fleet(config, where)
    road_files = road_files or {}
    for key, _ in _roads_of(config):
        with _unit_slips(accept_implausible, where, f"{key}.path"):
            road = _check_road(config, key, where, road_files.get(key))
        _road_resolution(config, dt, where, key, road)
    _resolution(config, dt, where)

    try:
        with _unit_slips(accept_implausible, where, "vehicle"):
            spec = load_vehicle(config["vehicle"] if vehicle is None else vehicle)
    except VehicleFileError as exc:
        raise ConfigError(f"{_at(where, 'vehicle')}: key 'vehicle': {exc}") from None
    if not spec.ranges:
        raise ConfigError(
            f"{_at(where, 'vehicle')}: key 'vehicle': {spec.path or config['vehicle']} has no 'ranges': a study's "
            "one-at-a-time, Sobol and Morris stages vary each parameter over its range; expected a 'ranges' "
            "key with [lower, upper] of each parameter (qvm simulate runs a vehicle file without)"
        )
    _chunks(config, spec, where)
    _modes_resolved(spec, dt, where)
    _ride_metrics(config, spec, where)
    if config["ride"]["classes"]:
        check_ride(config, where, vehicle)
    check_optimize(config, where, vehicle)  # nothing without optimize.problems


def _speed_labels(config, where) -> None:
    """The speeds that name files (speeds_kmh, oat.speed_kmh, ride.speeds_kmh) must give distinct
    plain labels."""
    for key, speeds in (
        ("speeds_kmh", config["speeds_kmh"]),
        ("ride.speeds_kmh", config["ride"]["speeds_kmh"]),
    ):
        problem = speed_label_problem(speeds or [])
        if problem:
            raise ConfigError(
                f"{_at(where, key)}: key '{key}': {problem}; expected speeds of at most 6 significant "
                "digits, written without an exponent, e.g. 12.5 or 0.5"
            )


def _chunks(config, spec, where) -> None:
    """The Sobol design must fit the four-digit chunk ids of its parts (at most MAX_CHUNKS)."""
    sobol = config["sobol"]
    runs = n_sobol_samples(sobol["n_base"], spec.n_factors, sobol["second_order"])
    chunks = -(-runs // sobol["chunk_size"])
    if chunks > MAX_CHUNKS:
        raise ConfigError(
            f"{_at(where, 'sobol.chunk_size', 'sobol.n_base')}: key 'sobol.chunk_size' = {sobol['chunk_size']} "
            f"splits the {runs} runs of sobol.n_base = {sobol['n_base']} into {chunks} chunks per speed; the "
            f"chunk ids have four digits: expected at most {MAX_CHUNKS} chunks, sobol.chunk_size >= "
            f"{-(-runs // MAX_CHUNKS)}"
        )


def _check_road(config, key, where, road_file=None):
    """Build the road at ``key`` by the rules of :func:`qvm.road.road_from_config`, reduce it to
    its type's keys, and check that the runs stay on it; return the road."""
    raw = config_road(config, key)
    at = _at(where, key)
    try:
        own = road_config(raw)
    except RoadError as exc:
        raise ConfigError(f"{at}: key '{key}': {exc}") from None
    kind = road_type(own)
    _inherited_only(raw, own, key, where)
    try:
        road = road_from_config(own, where=f"{at}: key '{key}'", path=road_file)
    except RoadError as exc:
        text = str(exc)
        if kind == "csv" and not text.startswith(at):  # the profile's own message names its file and row
            text = f"{_at(where, f'{key}.path')}: key '{key}.path': {text}"
        raise ConfigError(text) from None
    if kind == "csv":
        warn_unit_slip(road)
    if kind == "csv" and "sha256" not in own:
        own["sha256"] = _file_sha256(own["path"] if road_file is None else road_file)
    _set_road(config, key, own)
    duration = config["simulation"]["duration"]
    if kind == "bumps":
        for speed_key, speed in [
            ("speeds_kmh", min(config["speeds_kmh"])),
            ("oat.speed_kmh", min(oat_speeds(config["oat"]))),
        ]:
            needed = road.traverse_time(speed)
            if duration < needed:
                raise ConfigError(
                    f"{_at(where, 'simulation.duration', speed_key, f'{key}.length')}: key 'simulation.duration' = {duration} s "
                    f"is shorter than the {needed:.3g} s "
                    f"the road of {road.length} m takes at {speed:g} km/h ({speed_key}); expected at least {needed:.3g} s"
                )
        return road
    speed_key, speed = _fastest(config)
    past = driven_past_end(road, speed, duration)
    if past:
        driven = road.length + past
        what = (
            f"key '{key}.length' = {road.length:g} m is shorter than the run, and a generated road repeats itself "
            f"beyond its length"
            if kind == "iso8608"
            else f"key '{key}.path': the profile {own['path']} is {road.length:g} m long, shorter than the run "
            "(past its end the road would be its last height, held)"
        )
        longer = f"{key}.length >= {math.ceil(driven)} m" if kind == "iso8608" else "a longer profile"
        raise ConfigError(
            f"{_at(where, f'{key}.length' if kind == 'iso8608' else f'{key}.path', 'simulation.duration', speed_key)}: "
            f"{what}: simulation.duration = {duration:g} s at {speed:g} km/h ({speed_key}) covers {driven:.6g} m; "
            f"expected {longer} or simulation.duration <= {road.traverse_time(speed):.4g} s"
        )
    return road


def _inherited_only(raw, own, key, where) -> None:
    """Refuse a key of another type that the layer setting ``type`` (or a later one) gave: only
    one inherited from a lower layer (config/config.yaml's bumps and length) is dropped."""
    if not hasattr(where, "origin") or "type" not in raw:
        return
    labels = [label for label, _ in where.layers]
    first = min((labels.index(label) for label in where.origin(f"{key}.type")), default=None)
    for name in sorted(set(raw) - set(own)):
        late = [
            label
            for label in where.origin(f"{key}.{name}")
            if first is not None and labels.index(label) >= first
        ]
        if late:
            raise ConfigError(
                f"{', '.join(late)}: key '{key}.{name}' does not apply to a road of type {raw['type']}, which "
                f"reads {', '.join(ROAD_KEYS[raw['type']][1:])}; expected it left out"
            )


def _ride_metrics(config, spec, where):
    """Resolve ``simulation.settle``: a number when ``sobol.metrics`` names a ride metric, whose
    runs then compute the solver's ride metrics; refused without one."""

    simulation = config["simulation"]
    ride = [m for m in config["sobol"]["metrics"] if m in RIDE_METRIC_NAMES]
    settle = simulation.get("settle")
    if not ride:
        if settle is not None:
            raise ConfigError(
                f"{_at(where, 'simulation.settle', 'sobol.metrics')}: key 'simulation.settle' = {settle} s is the "
                f"settling time of the ride metrics, and sobol.metrics names none; expected a ride metric "
                f"({', '.join(RIDE_METRIC_NAMES)}) in sobol.metrics, or no settle"
            )
        return
    dt, duration = simulation["dt"], simulation["duration"]
    try:
        wk_sos(dt)
    except ValueError as exc:
        raise ConfigError(
            f"{_at(where, 'simulation.dt', 'sobol.metrics')}: key 'simulation.dt' is too coarse for the ride "
            f"metrics {ride} (sobol.metrics): {exc}"
        ) from None
    if settle is None:
        # the reference vehicle's, as the ride stage's (qvm.study.ride.ride_settle); the softest
        # corners of the ranges settle slower (22 s for the paper's Table 3 against 3.9 s)
        settle = float(settling_time(spec.parameters)[0])
        settle = round(round(settle / dt) * dt, 12)  # a whole number of steps
    if duration - settle < MTVV_WINDOW:
        raise ConfigError(
            f"{_at(where, 'simulation.settle', 'simulation.duration')}: key 'simulation.settle': the settling time of "
            f"{settle:.4g} s leaves {duration - settle:.4g} s of the {duration} s runs; expected at least "
            f"{MTVV_WINDOW:g} s after it (the MTVV window)"
        )
    simulation["settle"] = float(settle)


def _modes_resolved(spec, dt, where):
    """dt must sample the fastest mode of every parameter set the study will run: the
    reference and, for OAT and Sobol, every corner of the ranges (the stiffest is a corner)."""

    sets = [spec.parameters.as_array()]
    if spec.ranges:
        sets += [np.array(corner) for corner in itertools.product(*spec.bounds)]
    try:
        check_time_step(np.array(sets), dt)
    except ValueError as exc:
        raise ConfigError(f"{_at(where, 'simulation.dt', 'vehicle')}: key 'simulation.dt': {exc}") from None


def decimation(config: dict) -> int:
    """Keep every n-th full-rate sample for the stored Sobol time series (0: store none)."""
    rate = config["sobol"]["timeseries_rate_hz"]
    return 0 if rate == 0 else int(round(1 / (rate * config["simulation"]["dt"])))
