"""A suspension design problem: design variables, objectives, constraints, operating points.

Design variables are parameter names (:data:`qvm.vehicle.parameters.PARAMETER_NAMES`) over the
vehicle file's ``ranges`` unless bounds are given; the other parameters stay at the vehicle's
reference values. Objectives are metric names, minimised. Constraints are upper bounds on
metrics, ``M<=X`` in the metric's SI unit; in robust mode also reliability constraints
``P(M>X)<=p``. A design is judged at every speed of the problem and the worst case (or the mean)
over the speeds is what the optimiser sees.

The route follows from what is asked (:attr:`DesignProblem.route`): the linear model (linear
suspension and tyre) on an ISO 8608 road with stationary metrics only is exact in the frequency
domain (``spectral``); anything else runs in the ``time-domain``, on a generated road the same for
every candidate when the road is an ISO 8608 class (common random numbers).

Every refusal is an :class:`OptimizeError` (a ValueError) whose message names the flag or config
key (``labels``), what was expected and what came.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field

import numpy as np

from qvm.measures.columns import ALL_METRIC_UNITS, RIDE_METRIC_UNITS
from qvm.measures.spectral import STATIONARY_METRICS, settling_time
from qvm.road import KMH, ISO8608Road, ISO8608Spectrum, Road, SampledProfile
from qvm.vehicle.parameters import PARAMETER_NAMES, PARAMETER_UNITS, VehicleSpec

__all__ = [
    "ROUTES",
    "AGGREGATES",
    "TIRES",
    "CLI_LABELS",
    "MAX_OBJECTIVES",
    "OptimizeError",
    "Constraint",
    "Reliability",
    "parse_constraint",
    "parse_bounds",
    "DesignProblem",
]

ROUTES = ("spectral", "time-domain")
AUTO_ROUTE = "auto"
AGGREGATES = ("worst", "mean")  # over the speeds of a problem
TIRES = ("linear", "liftoff")
MAX_OBJECTIVES = 3  # NSGA-II's reach: a front of two or three objectives
# the names refusals give each input by, on the command line; the stage passes config keys
CLI_LABELS = {
    "vary": "--vary",
    "objectives": "--objectives",
    "bounds": "--bounds",
    "constraints": "--constraint",
    "speeds_kmh": "--speed",
    "tire": "--tire",
    "road": "--road",
    "route": "--route",
    "robust": "--robust",
    "robust_samples": "--robust-samples",
    "aggregate": "--aggregate",
    "duration": "--duration",
    "dt": "--dt",
}
# time-domain runs on a generated ISO 8608 road: the stationary record after the settling time [s]
ISO_RECORD = 60.0
# time-domain runs on the paper's bumps: the paper's window (config simulation.duration) [s]
BUMPS_DURATION = 12.0
DEFAULT_DT = 1e-3  # [s], the study config's simulation.dt
DEFAULT_ROBUST_SAMPLES = 64
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_UPPER = re.compile(rf"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*<=\s*({_NUMBER})\s*$")
_RELIABILITY = re.compile(
    rf"^\s*P\(\s*([A-Za-z_][A-Za-z0-9_]*)\s*>\s*({_NUMBER})\s*\)\s*<=\s*({_NUMBER})\s*$"
)


class OptimizeError(ValueError):
    """A design problem that cannot be posed: the message names the flag or key and the rule."""


@dataclass(frozen=True)
class Constraint:
    """Upper bound on a metric: ``metric <= limit`` [the metric's SI unit]."""

    metric: str
    limit: float

    @property
    def text(self) -> str:
        return f"{self.metric}<={self.limit:g}"


@dataclass(frozen=True)
class Reliability:
    """Reliability constraint over the tolerance sample: P(metric > limit) <= probability."""

    metric: str
    limit: float
    probability: float

    @property
    def text(self) -> str:
        return f"P({self.metric}>{self.limit:g})<={self.probability:g}"


def parse_constraint(text: str, label: str = "--constraint"):
    """A :class:`Constraint` from ``'M<=X'`` or a :class:`Reliability` from ``'P(M>X)<=p'``."""
    if not isinstance(text, str):
        raise OptimizeError(f"{label} {text!r}: expected text 'METRIC<=LIMIT', e.g. 'rms_travel<=0.01'")
    match = _UPPER.match(text)
    if match:
        limit = float(match.group(2))
        if not math.isfinite(limit):
            raise OptimizeError(f"{label} {text!r}: the limit must be finite")
        return Constraint(match.group(1), limit)
    match = _RELIABILITY.match(text)
    if match:
        limit, probability = float(match.group(2)), float(match.group(3))
        if not (math.isfinite(limit) and 0.0 <= probability < 1.0):
            raise OptimizeError(
                f"{label} {text!r}: expected a finite limit and a probability in [0, 1); got "
                f"limit {limit:g}, probability {probability:g}"
            )
        return Reliability(match.group(1), limit, probability)
    raise OptimizeError(
        f"{label} {text!r}: expected 'METRIC<=LIMIT' (e.g. 'rms_travel<=0.01', the limit in the "
        "metric's SI unit) or, with --robust, 'P(METRIC>LIMIT)<=PROBABILITY' (e.g. 'P(dlc>0.3)<=0.05')"
    )


def parse_bounds(text: str, label: str = "--bounds") -> tuple[str, tuple[float, float]]:
    """``'P=LO:HI'`` -> (P, (LO, HI)); the numbers only parsed here, checked by the problem."""
    name, sep, rest = str(text).partition("=")
    lo, sep2, hi = rest.partition(":")
    try:
        if not (sep and sep2):
            raise ValueError
        return name.strip(), (float(lo), float(hi))
    except ValueError:
        raise OptimizeError(
            f"{label} {text!r}: expected PARAMETER=LOWER:UPPER in the parameter's SI unit, e.g. c_d=500:8000"
        ) from None


def _label(labels, key):
    return labels.get(key, key)


def _check_known(label: str, names, known, kind: str) -> None:
    """Each of ``names`` is one of ``known`` and named once; else OptimizeError naming ``label``."""
    for name in names:
        if name not in known:
            raise OptimizeError(f"{label}: '{name}' is not {kind}; expected one of {', '.join(known)}")
    if len(set(names)) != len(names):
        raise OptimizeError(f"{label}: {kind} named twice in {list(names)}")


@dataclass(frozen=True)
class DesignProblem:
    """What to vary, what to minimise, under which constraints and where.

    Parameters
    ----------
    spec : VehicleSpec
        The vehicle: its reference values fix the parameters not varied, its ``ranges`` the
        default bounds, its ``distributions`` the tolerances of robust mode.
    vary : tuple of str
        Design variables, parameter names.
    objectives : tuple of str
        Metric names, minimised (1 to 3).
    road : ISO8608Spectrum, ISO8608Road or Road
        An ISO 8608 spectrum (or a generated road: only its spectrum counts on the spectral
        route, its realisation on the time-domain one), the paper's bumps or a profile.
    speeds_kmh : tuple of float
        Operating speeds. [km/h]
    bounds : dict of str to (float, float)
        Explicit bounds of some design variables [their SI unit]; the others from ``spec.ranges``.
    constraints : tuple of Constraint or Reliability
    tire : {"linear", "liftoff"}
    aggregate : {"worst", "mean"}
        How the speeds combine: the largest value of each metric over the speeds, or the mean.
    route : {"auto", "spectral", "time-domain"}
        ``auto`` takes the spectral route wherever it is exact.
    robust : float or None
        k of the robust objective mean + k std over the tolerance sample; None: nominal design.
    robust_samples : int
        Size of the fixed tolerance sample.
    seed : int
        Seeds the optimiser, the tolerance sample and a generated road's phases.
    dt : float
        Time step of the time-domain route. [s]
    duration : float or None
        Simulated time per run on the time-domain route; None: 12 s on bumps (the paper's
        window), the road's traverse time on a profile, settling time + 60 s on a generated road. [s]
    labels : dict of str to str
        How messages name each input (``CLI_LABELS`` or the config keys of the stage).
    """

    spec: VehicleSpec
    vary: tuple
    objectives: tuple
    road: object
    speeds_kmh: tuple
    bounds: dict = field(default_factory=dict)
    constraints: tuple = ()
    tire: str = "linear"
    aggregate: str = "worst"
    route: str = AUTO_ROUTE
    robust: float | None = None
    robust_samples: int = DEFAULT_ROBUST_SAMPLES
    seed: int = 1
    dt: float = DEFAULT_DT
    duration: float | None = None
    labels: dict = field(default_factory=lambda: dict(CLI_LABELS))

    def __post_init__(self):
        L = self.labels
        vary = tuple(self.vary)
        objectives = tuple(self.objectives)
        speeds = tuple(float(v) for v in np.atleast_1d(np.asarray(self.speeds_kmh, dtype=float)))
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        set_("vary", vary)
        set_("objectives", objectives)
        set_("speeds_kmh", speeds)
        set_("constraints", tuple(self.constraints))
        self._check_names(vary, objectives)
        self._check_choices()
        if not speeds or not all(math.isfinite(v) and 0 < v <= 300 for v in speeds):
            raise OptimizeError(
                f"{_label(L, 'speeds_kmh')}: expected one or more speeds in (0, 300] km/h; got "
                f"{list(self.speeds_kmh)}"
            )
        set_("bounds", self._resolved_bounds())
        route = self._resolve_route()
        set_("route", route)
        available = self.available_metrics(route)
        for metric in self.metrics:
            if metric not in available:
                where = _label(L, "objectives") if metric in objectives else _label(L, "constraints")
                raise OptimizeError(
                    f"{where}: the {route} route cannot give '{metric}'; expected one of "
                    f"{', '.join(available)}"
                    + (
                        " (the spectral route holds the stationary RMS metrics of the linear model)"
                        if route == "spectral"
                        else ""
                    )
                )
        self._check_robust()
        if not (math.isfinite(self.dt) and 0 < self.dt <= 0.01):
            raise OptimizeError(f"{_label(L, 'dt')}: expected a time step in (0, 0.01] s; got {self.dt!r}")
        if self.duration is not None and not (math.isfinite(self.duration) and self.duration > 1.0):
            raise OptimizeError(
                f"{_label(L, 'duration')}: expected a simulated time > 1 s; got {self.duration!r}"
            )

    # --- checks -------------------------------------------------------------------------

    def _check_names(self, vary, objectives):
        L = self.labels
        if not vary:
            raise OptimizeError(f"{_label(L, 'vary')}: expected one or more of {', '.join(PARAMETER_NAMES)}")
        _check_known(_label(L, "vary"), vary, PARAMETER_NAMES, "a parameter")
        if not 1 <= len(objectives) <= MAX_OBJECTIVES:
            raise OptimizeError(
                f"{_label(L, 'objectives')}: expected 1 to {MAX_OBJECTIVES} metrics; got {list(objectives)}"
            )
        _check_known(_label(L, "objectives"), objectives, ALL_METRIC_UNITS, "a metric")
        for c in self.constraints:
            if not isinstance(c, Constraint | Reliability):
                raise OptimizeError(f"{_label(L, 'constraints')}: expected parsed constraints; got {c!r}")
            if c.metric not in ALL_METRIC_UNITS:
                raise OptimizeError(
                    f"{_label(L, 'constraints')} '{c.text}': '{c.metric}' is not a metric; expected "
                    f"one of {', '.join(ALL_METRIC_UNITS)}"
                )

    def _check_choices(self):
        L = self.labels
        for key, choices in (
            ("tire", TIRES),
            ("aggregate", AGGREGATES),
            ("route", (AUTO_ROUTE, *ROUTES)),
        ):
            if getattr(self, key) not in choices:
                raise OptimizeError(
                    f"{_label(L, key)}: expected one of {', '.join(choices)}; got {getattr(self, key)!r}"
                )
        if not isinstance(self.road, ISO8608Spectrum | Road):
            raise OptimizeError(
                f"{_label(L, 'road')}: expected an ISO 8608 road, the paper's bumps or a profile; "
                f"got {type(self.road).__name__}"
            )

    def _resolved_bounds(self) -> dict:
        L = self.labels
        out = {}
        for name in self.bounds:
            if name not in self.vary:
                raise OptimizeError(
                    f"{_label(L, 'bounds')}: '{name}' is not a design variable; expected bounds of "
                    f"{', '.join(self.vary)} (the parameters of {_label(L, 'vary')})"
                )
        for name in self.vary:
            unit = PARAMETER_UNITS[name]
            if name in self.bounds:
                pair = self.bounds[name]
                source = f"{_label(L, 'bounds')} {name}"
            elif name in self.spec.ranges:
                pair = self.spec.ranges[name]
                source = f"the vehicle file's range of {name}"
            else:
                raise OptimizeError(
                    f"{_label(L, 'bounds')}: {name} needs bounds: the vehicle file gives it no range; "
                    f"expected {name}=LOWER:UPPER [{unit}]"
                )
            try:
                lo, hi = (float(v) for v in pair)
            except (TypeError, ValueError):
                raise OptimizeError(f"{source}: expected two numbers [{unit}]; got {pair!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
                raise OptimizeError(
                    f"{source}: expected 0 < lower < upper, finite (a physical {name} is positive) "
                    f"[{unit}]; got {lo:g}:{hi:g}"
                )
            out[name] = (lo, hi)
        return out

    def _resolve_route(self) -> str:
        L = self.labels
        stationary = all(m in STATIONARY_METRICS for m in self.metrics)
        linear = self.tire == "linear" and self.spec.suspension.is_linear
        iso = self.is_iso
        if self.route == "spectral":
            why = (
                None
                if iso and linear
                else (
                    "the road is not an ISO 8608 road"
                    if not iso
                    else "the lift-off tyre is not linear"
                    if self.tire != "linear"
                    else f"{self.spec.path or self.spec.name}: the suspension is nonlinear"
                )
            )
            if why:
                raise OptimizeError(
                    f"{_label(L, 'route')} spectral: {why}; the spectral route is for the linear model on "
                    "an ISO 8608 road (use the time-domain route)"
                )
            return "spectral"
        if self.route == "time-domain":
            return "time-domain"
        return "spectral" if (iso and linear and stationary) else "time-domain"

    def _check_robust(self):
        L = self.labels
        if self.robust is None:
            reliability = [c.text for c in self.constraints if isinstance(c, Reliability)]
            if reliability:
                raise OptimizeError(
                    f"{_label(L, 'constraints')} '{reliability[0]}': a reliability constraint needs robust "
                    f"mode ({_label(L, 'robust')} K): the probability is over the tolerance sample"
                )
            return
        if isinstance(self.robust, bool) or not (math.isfinite(float(self.robust)) and self.robust >= 0):
            raise OptimizeError(f"{_label(L, 'robust')}: expected k >= 0 (mean + k std); got {self.robust!r}")
        if not self.spec.distributions:
            raise OptimizeError(
                f"{_label(L, 'robust')}: {self.spec.path or self.spec.name} has no 'distributions': robust "
                "mode takes them as the tolerances around each candidate (e.g. "
                "config/vehicles/lajqi2012_tolerance.yaml)"
            )
        n = self.robust_samples
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 8 <= n <= 65536:
            raise OptimizeError(
                f"{_label(L, 'robust_samples')}: expected an integer sample size in [8, 65536]; got {n!r}"
            )

    # --- derived ------------------------------------------------------------------------

    @property
    def is_iso(self) -> bool:
        return isinstance(self.road, ISO8608Spectrum | ISO8608Road)

    @property
    def spectrum(self) -> ISO8608Spectrum:
        return self.road.spectrum if isinstance(self.road, ISO8608Road) else self.road

    @property
    def reliability(self) -> tuple:
        return tuple(c for c in self.constraints if isinstance(c, Reliability))

    @property
    def upper_bounds(self) -> tuple:
        return tuple(c for c in self.constraints if isinstance(c, Constraint))

    @property
    def metrics(self) -> tuple:
        """Every metric the problem needs: objectives, then constrained metrics, each once."""
        names = list(self.objectives)
        for c in self.constraints:
            if c.metric not in names:
                names.append(c.metric)
        return tuple(names)

    @staticmethod
    def available_metrics(route) -> tuple:
        return tuple(STATIONARY_METRICS) if route == "spectral" else tuple(ALL_METRIC_UNITS)

    @property
    def comfort(self) -> bool:
        """Whether the time-domain runs need the ride metrics (ISO 2631-1, DLC, RMS travel)."""
        return any(m in RIDE_METRIC_UNITS for m in self.metrics)

    @property
    def lower(self) -> np.ndarray:
        return np.array([self.bounds[n][0] for n in self.vary])

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.bounds[n][1] for n in self.vary])

    @property
    def reference_x(self) -> np.ndarray:
        """The vehicle's reference values of the design variables."""
        ref = self.spec.parameters.as_dict()
        return np.array([ref[n] for n in self.vary])

    def full_params(self, X) -> np.ndarray:
        """Parameter sets (n, 5) of design points X (n, n_vary): the rest at reference values."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        params = np.tile(self.spec.parameters.as_array(), (X.shape[0], 1))
        for j, name in enumerate(self.vary):
            params[:, PARAMETER_NAMES.index(name)] = X[:, j]
        return params

    def corners(self) -> np.ndarray:
        """The design box's corners and the reference, as parameter sets (for bounds of a run)."""
        grids = np.array(np.meshgrid(*[self.bounds[n] for n in self.vary], indexing="ij"))
        X = grids.reshape(len(self.vary), -1).T
        return np.vstack([self.full_params(X), self.spec.parameters.as_array()])

    def settle(self) -> float:
        """Start of the stationary measures on the time-domain route. [s]

        0 on bumps and profiles (the transient is the point), else the slowest settling time
        over the design box's corners (:func:`qvm.measures.spectral.settling_time`), one value
        for every candidate so that all are measured over the same record.
        """
        if not self.is_iso:
            return 0.0
        return float(settling_time(self.corners(), weighted=self.comfort).max())

    def run_duration(self, speed_kmh) -> float:
        """Simulated time of a time-domain run at the speed (a whole number of steps). [s]"""
        if self.duration is not None:
            duration = self.duration
        elif self.is_iso:
            duration = self.settle() + ISO_RECORD
        elif isinstance(self.road, SampledProfile):
            duration = self.road.traverse_time(speed_kmh)
        else:
            duration = BUMPS_DURATION
        return math.floor(duration / self.dt + 1e-9) * self.dt

    def time_domain_road(self) -> Road:
        """The road of the time-domain runs: one generated road for every candidate and speed."""
        if isinstance(self.road, ISO8608Road) or not self.is_iso:
            return self.road
        s = self.spectrum
        longest = max(v * KMH * self.run_duration(v) for v in self.speeds_kmh)
        return ISO8608Road(
            s.gd_n0,
            length=math.ceil(longest) + 1.0,
            seed=int(self.seed),
            waviness=s.waviness,
            band=s.band,
            where=s.where,
        )

    def describe_road(self) -> str:
        if self.is_iso:
            s = self.spectrum
            return f"ISO 8608 G_d(n0) = {s.gd_n0:g} m^3, w = {s.waviness:g}, band {s.band[0]:g}-{s.band[1]:g} cycles/m"
        if isinstance(self.road, SampledProfile):
            return f"profile {self.road.where}"
        return "the paper's bumps" if type(self.road).__name__ == "CosineBumps" else repr(self.road)

    def replace(self, **changes) -> DesignProblem:
        return dataclasses.replace(self, **changes)
