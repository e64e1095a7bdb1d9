"""Quarter-vehicle parameters, their ranges, and vehicle files.

Nomenclature (Table 1 of [1]_):

======  =====================================  ========
symbol  meaning                                unit
======  =====================================  ========
k_s     suspension spring stiffness            [N/m]
c_d     suspension damping coefficient         [N s/m]
k_t     tyre vertical stiffness                [N/m]
m_s     sprung mass (a quarter of the body)    [kg]
m_u     unsprung mass (wheel, hub, brake)      [kg]
======  =====================================  ========

A batch of parameter sets is a float array of shape ``(n_runs, 5)`` whose columns follow
:data:`PARAMETER_NAMES`.

References
----------
.. [1] Lajqi, S., Gugler, J., Lajqi, N., Shala, A., Likaj, R. (2012). Modeling, simulation
   and sensitive analyzing of the terrain vehicle suspension system.
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from statistics import NormalDist

import numpy as np

from qvm import schemas
from qvm.schemas import PlausibilityWarning
from qvm.vehicle.distributions import Distribution

__all__ = [
    "PARAMETER_NAMES",
    "PARAMETER_UNITS",
    "PARAMETER_DESCRIPTIONS",
    "LAJQI2012",
    "Damper",
    "Distribution",
    "Stop",
    "Stroke",
    "Suspension",
    "Vehicle",
    "VehicleSpec",
    "VehicleFileError",
    "PlausibilityWarning",
    "PLAUSIBLE_RANGES",
    "as_batch",
    "load_vehicle",
    "vehicle_from_mapping",
]

PARAMETER_NAMES = ("k_s", "c_d", "k_t", "m_s", "m_u")
PARAMETER_UNITS = {"k_s": "N/m", "c_d": "N*s/m", "k_t": "N/m", "m_s": "kg", "m_u": "kg"}
PARAMETER_DESCRIPTIONS = {
    "k_s": "suspension spring stiffness",
    "c_d": "suspension damping coefficient",
    "k_t": "tyre vertical stiffness",
    "m_s": "sprung mass",
    "m_u": "unsprung mass",
}
# a damper curve's force at zero velocity, relative to its largest force, below which it is 0
# (the curve is interpolated linearly between nodes that users type in decimal)
ZERO_FORCE_RTOL = 1e-9


class VehicleFileError(ValueError):
    """A vehicle file or mapping breaks a rule; the message names file, key and rule."""


# Values outside these bands are accepted with a PlausibilityWarning. Each band spans a quarter
# of anything from a small car to a heavy truck with a margin; the usual slips land outside it:
# a stiffness in kN/m (or N/mm) is 1000 times too small, a mass in grams 1000 times too large,
# a mass in tonnes 1000 times too small. (lower, upper) in SI units.
PLAUSIBLE_RANGES = {
    "k_s": (1.0e3, 5.0e6),  # passenger cars 10-60 kN/m, trucks up to ~1 MN/m
    "c_d": (1.0e2, 1.0e5),  # passenger cars 1-5 kN s/m
    "k_t": (1.0e4, 1.0e7),  # car tyres 150-350 kN/m, truck twin tyres ~2 MN/m
    "m_s": (10.0, 1.0e4),  # a quarter of the body: ~200-500 kg for a car
    "m_u": (1.0, 2.0e3),  # wheel, hub, brake: ~20-60 kg for a car
}
# the unit a value most likely came in when it is below (too small) or above (too large) its band
_UNIT_SLIPS = {
    "N/m": (("kN/m (or N/mm)", 1e3), None),
    "N*s/m": (("kN s/m", 1e3), None),
    "kg": (("tonnes", 1e3), ("grams", 1e-3)),
}


def _plausibility(name, value, where, key):
    """Warn (PlausibilityWarning) if a valid parameter value is outside PLAUSIBLE_RANGES."""
    lower, upper = PLAUSIBLE_RANGES[name]
    if lower <= value <= upper:
        return False
    unit = PARAMETER_UNITS[name]
    too_small = value < lower
    side = f"below {lower:g} {unit}" if too_small else f"above {upper:g} {unit}"
    slip = _UNIT_SLIPS[unit][0 if too_small else 1]
    if slip is None:
        hint = f"check the unit: qvm expects {unit}"
    else:
        slip_unit, factor = slip
        hint = (
            f"it looks like {slip_unit}; qvm expects {unit} "
            f"({value:g} {slip_unit.split(' (')[0]} would be {value * factor:g} {unit})"
        )
    warnings.warn(
        f"{where}: '{key}' = {value:g} {unit} is {side}, implausible for the "
        f"{PARAMETER_DESCRIPTIONS[name]} of a road vehicle (plausible: {lower:g} to {upper:g} {unit}); {hint}",
        PlausibilityWarning,
        stacklevel=3,  # the caller of vehicle_from_mapping
    )
    return True


def _check(instance, where, *at):
    """Raise a VehicleFileError naming the first schema error (see :func:`qvm.schemas.describe`)."""
    found = schemas.errors(instance, "vehicle", *at)
    if found:
        raise VehicleFileError(schemas.describe(found[0], where))


@dataclass(frozen=True)
class Vehicle:
    """One parameter set of the quarter-vehicle model.

    Parameters
    ----------
    k_s : float
        Suspension spring stiffness. [N/m]
    c_d : float
        Suspension damping coefficient. [N s/m]
    k_t : float
        Tyre vertical stiffness. [N/m]
    m_s : float
        Sprung mass, a quarter of the body. [kg]
    m_u : float
        Unsprung mass. [kg]
    """

    k_s: float
    c_d: float
    k_t: float
    m_s: float
    m_u: float

    def __post_init__(self):
        # the vehicle file's rules for its parameters: each a positive, finite number
        _check({name: getattr(self, name) for name in PARAMETER_NAMES}, "Vehicle", "properties", "parameters")

    def as_array(self) -> np.ndarray:
        """Return the parameters as a float array of shape (5,), ordered as PARAMETER_NAMES."""
        return np.array([getattr(self, name) for name in PARAMETER_NAMES], dtype=float)

    def as_dict(self) -> dict[str, float]:
        return {name: float(getattr(self, name)) for name in PARAMETER_NAMES}

    def replace(self, **changes: float) -> Vehicle:
        """Return a copy with some parameters changed (unknown names are refused)."""
        unknown = set(changes) - set(PARAMETER_NAMES)
        if unknown:
            raise KeyError(f"unknown parameter(s) {sorted(unknown)}; valid: {list(PARAMETER_NAMES)}")
        return Vehicle(**{**self.as_dict(), **changes})


@dataclass(frozen=True)
class Damper:
    """Damper force against compression velocity, piecewise linear.

    The force law belongs to the damping coefficient ``reference`` (the vehicle file's c_d);
    a run with another c_d (OAT, Sobol) scales the whole curve by c_d / reference.

    Attributes
    ----------
    velocity : tuple of float
        Compression velocity v_u - v_s at the nodes, strictly increasing, negative in
        rebound. [m/s]
    force : tuple of float
        Damper force at the nodes, pushing the body up in compression; F v >= 0. [N]
        Beyond the end nodes the force continues with the end slopes.
    reference : float
        The c_d this curve belongs to. [N s/m]
    """

    velocity: tuple[float, ...]
    force: tuple[float, ...]
    reference: float

    @classmethod
    def asymmetric(cls, compression: float, rebound: float, reference: float) -> Damper:
        """Separate compression and rebound coefficients. [N s/m]"""
        return cls((-1.0, 0.0, 1.0), (-rebound, 0.0, compression), reference)


@dataclass(frozen=True)
class Stop:
    """An end stop: force k delta + k3 delta^3 once the travel passes the gap by delta.

    Attributes
    ----------
    gap : float
        Travel from static equilibrium before the stop engages. [m]
    stiffness : float
        k. [N/m]
    cubic : float
        k3, the progressive part (0 for a linear stop). [N/m^3]
    """

    gap: float
    stiffness: float
    cubic: float = 0.0


@dataclass(frozen=True)
class Suspension:
    """Suspension elements beyond the paper's linear spring and damper.

    Attributes
    ----------
    damper : Damper or None
        None means the linear damper c_d (v_u - v_s).
    bump_stop : Stop or None
        Engages in compression, z_u - z_s > gap.
    rebound_stop : Stop or None
        Engages in extension, z_s - z_u > gap.
    """

    damper: Damper | None = None
    bump_stop: Stop | None = None
    rebound_stop: Stop | None = None

    @property
    def is_linear(self) -> bool:
        return self.damper is None and self.bump_stop is None and self.rebound_stop is None


@dataclass(frozen=True)
class Stroke:
    """The suspension travel available from static equilibrium, in each direction.

    Attributes
    ----------
    compression : float
        Compression z_u - z_s from static equilibrium to bump-stop contact (the bump-stop gap). [m]
    extension : float
        Extension z_s - z_u from static equilibrium to full rebound. [m]
    """

    compression: float
    extension: float

    @property
    def total(self) -> float:
        """Full stroke, full rebound to bump-stop contact. [m]"""
        return self.compression + self.extension

    def used(self, max_compression, max_extension):
        """Share of the stroke a run uses [1]: the larger of max_compression / compression and
        max_extension / extension (1 or more: the travel reaches a limit). Arrays broadcast."""
        return np.maximum(
            np.asarray(max_compression, dtype=float) / self.compression,
            np.asarray(max_extension, dtype=float) / self.extension,
        )


@dataclass(frozen=True)
class VehicleSpec:
    """A vehicle file: a name, the reference parameters and the range of each parameter.

    Attributes
    ----------
    name : str
    parameters : Vehicle
        Reference parameter set (Table 1 of [1]_ for the paper's vehicle).
    ranges : dict of str to (float, float)
        Lower and upper limit of each parameter (Table 3 of [1]_), same units.
    source : str
        Free text: where the numbers come from.
    path : Path or None
        File the spec was read from.
    suspension : Suspension
        Nonlinear suspension elements (none: the paper's linear suspension).
    distributions : dict of str to Distribution
        The parameters the file gives a distribution over the Sobol study; the others are uniform
        on their range (:meth:`distribution`).
    groups : dict of str to tuple of str
        The file's parameter groups (Sobol indices per group); a parameter in none is a group of
        its own (:meth:`group_names`).
    stroke : Stroke or None
        The suspension travel available (the file's ``stroke`` key), for reporting only.
    """

    name: str
    parameters: Vehicle
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    source: str = ""
    path: Path | None = None
    suspension: Suspension = field(default_factory=Suspension)
    distributions: dict[str, Distribution] = field(default_factory=dict)
    groups: dict[str, tuple[str, ...]] = field(default_factory=dict)
    stroke: Stroke | None = None

    @property
    def bounds(self) -> np.ndarray:
        """Ranges as an array of shape (5, 2), rows ordered as PARAMETER_NAMES."""
        return np.array([self.ranges[name] for name in PARAMETER_NAMES], dtype=float)

    def distribution(self, name: str) -> Distribution:
        """The distribution of parameter ``name`` over the Sobol study (uniform on its range by default)."""
        if name in self.distributions:
            return self.distributions[name]
        return Distribution.uniform(*self.ranges[name])

    @property
    def is_uniform(self) -> bool:
        """Whether every parameter is uniform on its range (the design SALib samples from bounds)."""
        return all(self.distribution(name).dist == "uniform" for name in PARAMETER_NAMES)

    @property
    def n_factors(self) -> int:
        """Factors of the Sobol design: its groups, or the five parameters without groups."""
        return len(set(self.group_names())) if self.groups else len(PARAMETER_NAMES)

    def group_names(self) -> list[str]:
        """The group of each parameter, ordered as PARAMETER_NAMES (SALib's ``problem["groups"]``);
        a parameter in no group is its own, under its name. Empty without groups."""
        if not self.groups:
            return []
        member = {name: group for group, names in self.groups.items() for name in names}
        return [member.get(name, name) for name in PARAMETER_NAMES]


LAJQI2012 = VehicleSpec(
    name="Lajqi 2012 terrain vehicle, quarter model",
    parameters=Vehicle(k_s=55227.0, c_d=5230.0, k_t=201441.0, m_s=295.0, m_u=39.0),  # Table 1
    ranges={  # Table 3
        "k_s": (35000.0, 120000.0),
        "c_d": (1000.0, 8000.0),
        "k_t": (120000.0, 320000.0),
        "m_s": (200.0, 350.0),
        "m_u": (30.0, 59.0),
    },
    source="Lajqi et al. (2012), Table 1 and Table 3",
)
"""The paper's vehicle, the same data as ``config/vehicles/lajqi2012.yaml``."""


def vehicle_from_mapping(data, where="vehicle") -> VehicleSpec:
    """Validate a mapping in the vehicle-file layout and return a :class:`VehicleSpec`.

    The layout, types, units and bounds are those of ``qvm/schemas/vehicle.schema.yaml``
    (``name`` and the five :data:`PARAMETER_NAMES` under ``parameters``, each positive and
    finite, optionally ``source``, ``ranges``, ``distributions``, ``groups``, ``suspension`` and
    ``stroke``).
    Checked here besides, as a schema cannot say it: each range ``[lower, upper]`` strictly
    increasing and containing its reference, the rules of the distributions
    (:func:`_distributions`) and groups (:func:`_groups`), the damper curve's
    (:func:`_damper_curve`), and the stroke's bump-stop gap below its total (:func:`_stroke`).

    A value outside :data:`PLAUSIBLE_RANGES` (a stiffness in kN/m, a mass in grams) is kept
    but warned about with a :class:`PlausibilityWarning` that names the likely unit.

    Parameters
    ----------
    data : mapping
        Not modified: the schema's defaults are filled into a copy.
    where : str
        Names the origin (a file path) in error messages.
    """
    data = copy.deepcopy(data)
    _check(data, where)
    vehicle = Vehicle(**{name: float(data["parameters"][name]) for name in PARAMETER_NAMES})
    # before the range checks: a range that misses a reference given in the wrong unit is
    # easier to read after the warning that says so
    warned = set()  # one warning per parameter: its reference, else the first implausible limit
    for name in PARAMETER_NAMES:
        if _plausibility(name, getattr(vehicle, name), where, f"parameters.{name}"):
            warned.add(name)
    ranges = _ranges(data["ranges"], vehicle, where)
    for name, pair in ranges.items():
        for i, limit in enumerate(pair):
            if name not in warned and _plausibility(name, limit, where, f"ranges.{name}[{i}]"):
                warned.add(name)
    return VehicleSpec(
        name=data["name"],
        parameters=vehicle,
        ranges=ranges,
        source=data["source"],
        suspension=_suspension(data["suspension"], vehicle, where),
        distributions=_distributions(data["distributions"], vehicle, ranges, where),
        groups=_groups(data["groups"], where),
        stroke=_stroke(data["stroke"], data["suspension"], where),
    )


def _stroke(raw, suspension, where) -> Stroke | None:
    """The schema-valid ``stroke`` key: the bump-stop gap below the total stroke."""
    if raw is None:
        return None
    total = float(raw["total"])
    stop = (suspension or {}).get("bump_stop")
    if "bump_stop_gap" in raw:
        gap, key = float(raw["bump_stop_gap"]), "stroke.bump_stop_gap"
    elif stop is not None and stop["gap"] > 0:
        gap, key = float(stop["gap"]), "suspension.bump_stop.gap"
    else:
        return Stroke(total / 2, total / 2)
    if not gap < total:
        raise VehicleFileError(
            f"{where}: '{key}' = {gap:g} m must be less than 'stroke.total' = {total:g} m (the rest is the "
            f"extension to full rebound); expected a gap below {total:g} m"
        )
    return Stroke(gap, total - gap)


# A normal distribution of a positive parameter must keep its draws positive: at 6 standard
# deviations P(x <= 0) = 1e-9, below the smallest point a Sobol' design of 2^20 base samples
# reaches (5.0 std at u = 2^-22); use truncnorm or lognorm for a wider spread.
NORMAL_MIN_SIGMAS = 6.0


def _distributions(raw, vehicle: Vehicle, ranges, where) -> dict[str, Distribution]:
    """The schema-valid ``distributions`` key: each with its rules, the reference in its support."""
    if raw is None:
        return {}
    if not ranges:
        raise VehicleFileError(
            f"{where}: 'distributions' needs 'ranges': the one-at-a-time and Morris stages vary each "
            "parameter over its range; expected a 'ranges' key with [lower, upper] per parameter"
        )
    out = {}
    for name, entry in raw.items():
        key, unit = f"distributions.{name}", PARAMETER_UNITS[name]
        values = {k: float(v) for k, v in entry.items() if k != "dist"}
        kind = entry["dist"]
        if kind == "uniform":
            values = dict(zip(("lower", "upper"), ranges[name], strict=True))
        elif kind == "norm" and values["mean"] < NORMAL_MIN_SIGMAS * values["std"]:
            raise VehicleFileError(
                f"{where}: '{key}' normal with mean {values['mean']:g} and std {values['std']:g} {unit} draws "
                f"values <= 0 (P = {NormalDist().cdf(-values['mean'] / values['std']):.2g}); expected mean >= "
                f"{NORMAL_MIN_SIGMAS:g} std, or a truncnorm or lognorm"
            )
        elif kind == "truncnorm" and not values["lower"] < values["mean"] < values["upper"]:
            raise VehicleFileError(
                f"{where}: '{key}' truncnorm needs lower < mean < upper; expected that instead of "
                f"lower {values['lower']:g}, mean {values['mean']:g}, upper {values['upper']:g} {unit}"
            )
        distribution = Distribution(kind, values)
        lower, upper = distribution.support()
        reference = getattr(vehicle, name)
        if not lower <= reference <= upper:
            raise VehicleFileError(
                f"{where}: '{key}' takes values in [{lower:g}, {upper:g}] {unit}, which must contain the "
                f"reference parameters.{name} = {reference:g}; expected lower <= {reference:g} <= upper"
            )
        out[name] = distribution
    return out


def _groups(raw, where) -> dict[str, tuple[str, ...]]:
    """The schema-valid ``groups`` key: each parameter in one group at most, at least two groups."""
    if not raw:
        return {}
    seen = {}
    for group, names in raw.items():
        if group in PARAMETER_NAMES:
            raise VehicleFileError(
                f"{where}: 'groups.{group}' is named as a parameter (a parameter in no group is a group "
                "of its own under its name); expected another name"
            )
        for name in names:
            if name in seen:
                raise VehicleFileError(
                    f"{where}: 'groups.{group}' and 'groups.{seen[name]}' both hold {name}; expected each "
                    "parameter in one group at most"
                )
            seen[name] = group
    if len(raw) + len(PARAMETER_NAMES) - len(seen) < 2:
        raise VehicleFileError(
            f"{where}: 'groups' puts every parameter in one group, which has no index to apportion; "
            "expected at least two groups"
        )
    return {group: tuple(names) for group, names in raw.items()}


def _ranges(raw, vehicle: Vehicle, where) -> dict[str, tuple[float, float]]:
    """Each schema-valid range strictly increasing and containing its reference."""
    if raw is None:
        return {}
    for name in PARAMETER_NAMES:
        lower, upper = raw[name]
        reference = getattr(vehicle, name)
        if not lower < upper:
            raise VehicleFileError(
                f"{where}: 'ranges.{name}' must be strictly increasing; expected lower < upper "
                f"instead of [{lower}, {upper}]"
            )
        if not lower <= reference <= upper:
            raise VehicleFileError(
                f"{where}: 'ranges.{name}' = [{lower}, {upper}] must contain the reference "
                f"parameters.{name} = {reference:g}; expected lower <= {reference:g} <= upper"
            )
    return {name: (float(raw[name][0]), float(raw[name][1])) for name in PARAMETER_NAMES}


def _suspension(data, vehicle: Vehicle, where) -> Suspension:
    """The schema-valid ``suspension`` key of a vehicle file as a :class:`Suspension`.

    Layout::

        suspension:
          damper: {compression: 3000, rebound: 7000}            # [N s/m], or
          damper: {velocity: [-1, -0.2, 0, 0.2, 1], force: [...]}  # [m/s], [N]
          bump_stop: {gap: 0.06, stiffness: 2.0e5, cubic: 0}    # [m], [N/m], [N/m^3]
          rebound_stop: {gap: 0.08, stiffness: 2.0e5}
    """
    if data is None:
        return Suspension()
    damper = data["damper"]
    if damper is not None and "compression" in damper:
        damper = Damper.asymmetric(
            float(damper["compression"]), float(damper["rebound"]), reference=vehicle.c_d
        )
    elif damper is not None:
        damper = Damper(*_damper_curve(damper["velocity"], damper["force"], where), reference=vehicle.c_d)
    stops = {
        name: None if data[name] is None else Stop(**{key: float(v) for key, v in data[name].items()})
        for name in ("bump_stop", "rebound_stop")
    }
    return Suspension(damper=damper, **stops)


def _damper_curve(velocity, force, where) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The rules of a damper curve that a schema cannot say: one force per velocity, velocities
    strictly increasing from rebound to compression, no force at rest, and F v >= 0."""
    key = "suspension.damper"
    if len(force) != len(velocity):
        raise VehicleFileError(
            f"{where}: '{key}' velocity and force must be lists of one length; expected "
            f"{len(velocity)} forces instead of {len(force)}"
        )
    v, f = tuple(map(float, velocity)), tuple(map(float, force))
    if any(b <= a for a, b in itertools.pairwise(v)):
        raise VehicleFileError(
            f"{where}: '{key}.velocity' must be strictly increasing; expected each node above the one "
            f"before instead of {list(v)}"
        )
    if not v[0] < 0 < v[-1]:
        raise VehicleFileError(
            f"{where}: '{key}.velocity' must span rebound (< 0) and compression (> 0); expected the first "
            f"node < 0 and the last > 0 instead of {list(v)}"
        )
    at_rest = float(np.interp(0.0, v, f))
    if abs(at_rest) > ZERO_FORCE_RTOL * max(map(abs, f)):
        raise VehicleFileError(
            f"{where}: '{key}' force at zero velocity must be 0; expected 0 N instead of {at_rest:g} N"
        )
    bad = [i for i, (a, b) in enumerate(zip(v, f, strict=True)) if a * b < 0]
    if bad:
        i = bad[0]
        raise VehicleFileError(
            f"{where}: '{key}.force[{i}]' = {f[i]:g} N has the sign opposite to its velocity {v[i]:g} m/s; "
            "a damper only dissipates (F v >= 0)"
        )
    return v, f


def load_vehicle(path) -> VehicleSpec:
    """Read and validate a vehicle file (YAML, layout of docs/design.md, section 2).

    Raises
    ------
    VehicleFileError
        If the file is missing, is not text or not YAML, holds an alias or a key twice
        (:func:`qvm.schemas.read_yaml_file`), or breaks a rule of :func:`vehicle_from_mapping`.
    """
    path = Path(path)
    if not path.is_file():
        raise VehicleFileError(f"{path}: vehicle file not found")
    try:
        data = schemas.read_yaml_file(path, "vehicle file")
    except schemas.YamlFileError as exc:
        raise VehicleFileError(str(exc)) from None
    spec = vehicle_from_mapping(data, where=str(path))
    return dataclasses.replace(spec, path=path)


def as_batch(params) -> np.ndarray:
    """Return parameter sets as a float array of shape (n_runs, 5), checked positive and finite.

    Parameters
    ----------
    params : Vehicle, VehicleSpec, sequence of Vehicle, mapping of name to array, DataFrame
        or array_like of shape (5,) or (n_runs, 5) ordered as :data:`PARAMETER_NAMES`.
    """
    if isinstance(params, VehicleSpec):
        params = params.parameters
    if isinstance(params, Vehicle):
        batch = params.as_array()[None, :]
    elif hasattr(params, "columns") or isinstance(params, dict):
        missing = [name for name in PARAMETER_NAMES if name not in params]
        if missing:
            raise KeyError(f"parameter table is missing {missing}; expected {list(PARAMETER_NAMES)}")
        batch = np.column_stack([np.asarray(params[name], dtype=float) for name in PARAMETER_NAMES])
    elif isinstance(params, (list, tuple)) and params and isinstance(params[0], Vehicle):
        batch = np.stack([p.as_array() for p in params])
    else:
        batch = np.atleast_2d(np.asarray(params, dtype=float))
    if batch.ndim != 2 or batch.shape[1] != len(PARAMETER_NAMES):
        raise ValueError(
            f"parameter batch has the wrong shape; expected (n_runs, 5) instead of {batch.shape}"
        )
    bad = ~(np.isfinite(batch) & (batch > 0))
    if bad.any():
        run, col = np.argwhere(bad)[0]
        raise ValueError(
            f"parameter set {run} has {PARAMETER_NAMES[col]} = {float(batch[run, col])}; "
            "expected every parameter positive and finite"
        )
    return np.ascontiguousarray(batch)
