"""The ``optimize`` key of a study config: its design problems and their cross-key rules.

A problem's ``road`` is ``study`` (the study config's road: the paper's bumps by default),
``iso8608:<class letter | G_d(n0) in m^3>`` or a profile CSV path. :func:`problem_from_config`
builds the :class:`qvm.optimize.DesignProblem` of one problem, every refusal naming the config
key; :func:`check_optimize` (called by :func:`qvm.study.config.check_study`) builds each once,
so that a study that cannot pose a problem fails before any job runs.
"""

from __future__ import annotations

from qvm.optimize.problem import DEFAULT_ROBUST_SAMPLES, DesignProblem, OptimizeError, parse_constraint
from qvm.road import ISO8608Spectrum, RoadError, SampledProfile, road_from_config
from qvm.study.errors import ConfigError, _at
from qvm.vehicle.parameters import VehicleFileError, load_vehicle

__all__ = ["ISO_PREFIX", "STUDY_ROAD", "problem_names", "problem_from_config", "check_optimize"]

STUDY_ROAD = "study"
ISO_PREFIX = "iso8608:"


def problem_names(config: dict) -> list[str]:
    """The names of the study's design problems, in the config's order (none: no stage)."""
    return list((config.get("optimize") or {}).get("problems") or {})


def _labels(name: str) -> dict:
    key = f"optimize.problems.{name}"
    labels = {
        field: f"key '{key}.{field}'"
        for field in ("vary", "objectives", "bounds", "constraints", "speeds_kmh", "tire", "road", "duration")
    }
    labels |= {
        "aggregate": f"key '{key}.aggregate'",
        "robust": f"key '{key}.robust.k'",
        "robust_samples": f"key '{key}.robust.samples'",
        "route": f"key '{key}'",
        "dt": "key 'simulation.dt'",
    }
    return labels


def _road(config: dict, text: str, label: str):
    if text == STUDY_ROAD:
        return road_from_config(config["road"], where="key 'road'")
    if text.lower().startswith(ISO_PREFIX):
        return ISO8608Spectrum.of(text[len(ISO_PREFIX) :], where=label)
    try:
        return SampledProfile.from_csv(text)
    except (OSError, RoadError) as exc:
        raise OptimizeError(
            f"{label}: expected '{STUDY_ROAD}', 'iso8608:<class letter A-H | G_d(n0) in m^3>' or a profile "
            f"CSV; {exc}"
        ) from None


def problem_from_config(config: dict, name: str, vehicle=None) -> DesignProblem:
    """The design problem ``optimize.problems.<name>`` of a schema-validated config.

    ``vehicle`` is the vehicle file's path if not ``config["vehicle"]``. Raises
    :class:`qvm.optimize.OptimizeError` or RoadError naming the key.
    """
    entry = config["optimize"]["problems"][name]
    labels = _labels(name)
    spec = load_vehicle(config["vehicle"] if vehicle is None else vehicle)
    robust = entry.get("robust")
    return DesignProblem(
        spec=spec,
        vary=tuple(entry["vary"]),
        objectives=tuple(entry["objectives"]),
        road=_road(config, entry.get("road", STUDY_ROAD), labels["road"]),
        speeds_kmh=tuple(entry.get("speeds_kmh", [72])),
        bounds={k: tuple(v) for k, v in (entry.get("bounds") or {}).items()},
        constraints=tuple(
            parse_constraint(text, labels["constraints"]) for text in entry.get("constraints", [])
        ),
        tire=entry.get("tire", "linear"),
        aggregate=entry.get("aggregate", "worst"),
        robust=None if robust is None else float(robust.get("k", 2.0)),
        robust_samples=DEFAULT_ROBUST_SAMPLES
        if robust is None
        else int(robust.get("samples", DEFAULT_ROBUST_SAMPLES)),
        seed=int(config["optimize"].get("seed", 1)),
        dt=float(config["simulation"]["dt"]),
        duration=entry.get("duration"),
        labels=labels,
    )


def check_optimize(config: dict, where="config", vehicle=None) -> None:
    """Pose every design problem of the config once; a problem that cannot be posed is refused.

    Raises
    ------
    qvm.study.config.ConfigError
        Naming the key, what was expected and what came.
    """
    for name in problem_names(config):
        try:
            problem_from_config(config, name, vehicle)
        except (OptimizeError, RoadError, VehicleFileError) as exc:
            raise ConfigError(f"{_at(where, f'optimize.problems.{name}')}: {exc}") from None
