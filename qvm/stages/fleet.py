"""A study over a fleet of vehicles: its members, checked before any job, and its comparison.

A config with the ``fleet`` key (``qvm/schemas/config.schema.yaml``) runs the study once per
vehicle file (``workflow/rules/fleet.smk``, one Snakemake module per vehicle). Each vehicle's
study is named ``<fleet name>_<file stem>`` and written to ``results/<that study>/`` exactly as a
one-vehicle study, so ``qvm runs``, ``compare``, ``verify`` and its summary work on each. The
comparison (:func:`write_fleet_summary`) goes to ``results/fleets/<fleet name>/``: the headline
metrics and the ST rankings of the vehicles side by side, and the parameters whose total index
ST changes most from one vehicle to another.
"""

from __future__ import annotations

import copy
import dataclasses
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from qvm import schemas
from qvm.measures.columns import ALL_METRIC_UNITS, format_metric, tire_order
from qvm.report.summary import render_template
from qvm.sensitivity.degenerate import degenerate_metrics, flagged_cases
from qvm.store import read_table
from qvm.study.config import ConfigError
from qvm.vehicle.parameters import VehicleFileError, load_vehicle

__all__ = [
    "FLEET_DIR",
    "TOP_PARAMETERS",
    "TOP_CHANGES",
    "FleetMember",
    "fleet_members",
    "member_config",
    "check_member_config",
    "fleet_indices",
    "largest_changes",
    "headline_tables",
    "write_fleet_summary",
    "draw_fleet_figures",
]

FLEET_DIR = "results/fleets"  # results/fleets/<fleet name>/: the comparison of a fleet's vehicles
TOP_PARAMETERS = 3  # parameters shown per ranking in the side-by-side table
TOP_CHANGES = 10  # rows of the table of the largest changes of ST between vehicles
VEHICLE_SUFFIXES = (".yaml", ".yml")  # the files of a folder given as fleet.vehicles


@dataclasses.dataclass(frozen=True)
class FleetMember:
    """One vehicle of a fleet.

    Attributes
    ----------
    vehicle : str
        Path of the vehicle file, as given (or found in the folder given).
    name : str
        The vehicle file's ``name``.
    study : str
        Its study: ``<fleet name>_<file stem>``; results in ``results/<study>/``.
    prefix : str
        The prefix of its rules, ``<prefix>_<rule>``: the file stem made an identifier.
    """

    vehicle: str
    name: str
    study: str
    prefix: str

    @property
    def module(self) -> str:
        """Its Snakemake module's name, also the name of its globals in the Snakefile's: one no
        global of the workflow has (a stem such as ``config`` would shadow the config)."""
        return f"vehicle_{self.prefix}"


def _entries(vehicles) -> list[tuple[str, str]]:
    """(key, path) of each vehicle file: the list as given, or a folder's *.yaml in name order."""
    if isinstance(vehicles, str):
        folder = Path(vehicles)
        if not folder.is_dir():
            raise ConfigError(
                f"fleet.vehicles: expected a list of vehicle files or a folder of them; no folder {vehicles!r}"
            )
        files = sorted(p for p in folder.iterdir() if p.suffix in VEHICLE_SUFFIXES and p.is_file())
        if not files:
            raise ConfigError(
                f"fleet.vehicles: the folder {vehicles!r} holds no vehicle file (*.yaml); the fleet is empty"
            )
        return [(f"fleet.vehicles ({path.name})", path.as_posix()) for path in files]
    return [(f"fleet.vehicles[{k}]", str(path)) for k, path in enumerate(vehicles)]


def _vehicle_name(key: str, path: str) -> str:
    """The vehicle file's name, or the reason it is not a vehicle file."""
    if not Path(path).is_file():
        raise ConfigError(f"{key}: expected a vehicle file; {path!r} does not exist")
    try:
        data = schemas.read_yaml_file(path, "vehicle file")
    except schemas.YamlFileError as exc:
        raise ConfigError(f"{key}: expected a vehicle file; {exc}") from None
    if isinstance(data, Mapping) and "study" in data:
        raise ConfigError(f"{key}: expected a vehicle file; {path!r} is a study config (it has 'study')")
    try:
        return load_vehicle(path).name
    except VehicleFileError as exc:
        raise ConfigError(f"{key}: expected a vehicle file; {exc}") from None


def fleet_members(fleet, where="config") -> list[FleetMember]:
    """The vehicles of a config's ``fleet`` value, each checked; refused naming the key.

    Parameters
    ----------
    fleet : object
        The config's ``fleet`` value (a mapping with ``name`` and ``vehicles``, by the schema).
    where : str
        The config's source, for the start of a schema error's message.

    Raises
    ------
    qvm.study.config.ConfigError
        The value breaks the schema; an entry does not exist or is not a vehicle file; the fleet
        is empty; two vehicles have the same ``name``; two entries give the same study name
        (the same file stem) or the same module name.
    """
    problems = schemas.errors(fleet, "config", "properties", "fleet")
    if problems:
        problems[0].path.appendleft("fleet")  # the key as written in the config: fleet.vehicles
        raise ConfigError(schemas.describe(problems[0], where))
    members, seen = [], {}
    for key, path in _entries(fleet["vehicles"]):
        name = _vehicle_name(key, path)
        stem = Path(path).stem
        prefix = re.sub(r"\W", "_", stem)
        prefix = f"v{prefix}" if prefix[0].isdigit() else prefix  # a rule name starts with a letter
        member = FleetMember(path, name, f"{fleet['name']}_{stem}", prefix)
        for what, value in (("name", name), ("study name", member.study), ("module name", member.prefix)):
            if (what, value) in seen:
                raise ConfigError(
                    f"{key}: {path!r} gives the same {what} {value!r} as {seen[what, value]}; "
                    "expected each vehicle once, with a name and file stem of its own"
                )
            seen[what, value] = f"{path!r} ({key})"
        members.append(member)
    return members


def member_config(config: Mapping, member: FleetMember) -> dict:
    """The study config of one member: ``config`` without ``fleet``, with its study and vehicle."""
    own = copy.deepcopy({key: value for key, value in config.items() if key != "fleet"})
    own.update(study=member.study, vehicle=member.vehicle)
    return own


def check_member_config(member: FleetMember, resolved: Mapping) -> None:
    """Refuse a vehicle's resolved config whose study or vehicle is not the fleet's for it.

    Each vehicle's study merges the ``--config`` overrides last, so a ``--config study=...`` or
    ``vehicle=...`` would give every vehicle that one value.
    """
    got = (resolved["study"], resolved["vehicle"])
    if got != (member.study, member.vehicle):
        raise ConfigError(
            f"--config: study and vehicle are set per vehicle in a fleet run; expected study {member.study!r} "
            f"and vehicle {member.vehicle!r}, got {got[0]!r} and {got[1]!r}: leave study and vehicle out of "
            "--config (the fleet's name is fleet.name)"
        )


# --- the comparison -----------------------------------------------------------------------


def fleet_indices(indices: Mapping[str, pd.DataFrame], sobol_metrics: Mapping[str, pd.DataFrame]):
    """Every vehicle's ST in one table, and the reasons of the cases degenerate for some vehicle.

    Parameters
    ----------
    indices : mapping of str to DataFrame
        Vehicle label -> its ``sobol/indices.parquet`` (``speed_kmh``, ``tire``, ``metric``,
        ``parameter``, ``ST``, ``ST_conf``, ...).
    sobol_metrics : mapping of str to DataFrame
        Vehicle label -> its ``sobol/metrics.parquet``.

    Returns
    -------
    (DataFrame, dict)
        The indices with a ``vehicle`` column; reason by (tire, metric, speed_kmh) of each case
        degenerate (:func:`qvm.sensitivity.degenerate.degenerate_metrics`) for at least one vehicle, naming it.
    """
    frames = [frame.assign(vehicle=name) for name, frame in indices.items()]
    flagged: dict = {}
    for name, frame in sobol_metrics.items():
        ranked = list(dict.fromkeys(indices[name]["metric"]))  # the metrics with indices, not every column
        for case, reason in flagged_cases(degenerate_metrics(frame, ranked)).items():
            flagged.setdefault(case, []).append(f"{name}: {reason}")
    return pd.concat(frames, ignore_index=True), {case: "; ".join(r) for case, r in flagged.items()}


def largest_changes(indices: pd.DataFrame, flagged: Mapping, top: int = TOP_CHANGES) -> pd.DataFrame:
    """The (tire, speed, metric, parameter) whose ST differs most between vehicles.

    The spread is the largest minus the smallest ST over the vehicles; ``beyond_ci`` says
    whether the two vehicles at those extremes have disjoint confidence intervals (their ST
    half-widths summed are below the spread). Degenerate cases are left out.

    Returns
    -------
    DataFrame
        ``tire``, ``speed_kmh``, ``metric``, ``parameter``, ``spread``, ``low``, ``high`` (the
        vehicles with the smallest and largest ST), ``beyond_ci`` and one ST column per vehicle;
        the ``top`` largest spreads, largest first.
    """
    keys = ["tire", "speed_kmh", "metric", "parameter"]
    ranked = indices[
        [
            (t, m, s) not in flagged
            for t, m, s in indices[["tire", "metric", "speed_kmh"]].itertuples(index=False)
        ]
    ]
    rows = []
    for key, group in ranked.dropna(subset=["ST"]).groupby(keys, sort=False):
        low, high = group.loc[group["ST"].idxmin()], group.loc[group["ST"].idxmax()]
        spread = high["ST"] - low["ST"]
        rows.append(
            {
                **dict(zip(keys, key, strict=True)),
                "spread": spread,
                "low": low["vehicle"],
                "high": high["vehicle"],
                "beyond_ci": bool(spread > low["ST_conf"] + high["ST_conf"]),
                **dict(zip(group["vehicle"], group["ST"], strict=True)),
            }
        )
    columns = [*keys, "spread", "low", "high", "beyond_ci", *dict.fromkeys(indices["vehicle"])]
    frame = pd.DataFrame(rows, columns=columns)
    return frame.sort_values("spread", ascending=False, kind="stable").head(top).reset_index(drop=True)


def headline_tables(metrics: Mapping[str, pd.DataFrame], names: Sequence[str]) -> list[dict]:
    """Per tyre model, the reference vehicles' headline metrics over the bumps: one row a metric
    at a speed, one column a vehicle."""
    speeds = pd.concat([m[m["case"] == "speeds"].assign(vehicle=name) for name, m in metrics.items()])
    shown = [m for m in ALL_METRIC_UNITS if m in speeds and speeds[m].notna().any()]
    tables = []
    for tire in tire_order(speeds["tire"]):
        rows = speeds[speeds["tire"] == tire]
        pivot = rows.pivot_table(index="speed_kmh", columns="vehicle", values=shown)
        body = [
            (
                f"{metric} [{ALL_METRIC_UNITS[metric]}]",
                speed,
                [format_metric(metric, pivot.loc[speed, (metric, n)]) for n in names],
            )
            for metric in shown
            for speed in pivot.index
        ]
        tables.append({"tire": tire, "rows": body})
    return tables


def _rankings(indices: pd.DataFrame, flagged: Mapping, names: Sequence[str]) -> list[tuple]:
    """(metric, tire, speed, [ranking per vehicle]): the TOP_PARAMETERS parameters by ST."""
    rows = []
    for metric in dict.fromkeys(indices["metric"]):
        for tire in tire_order(indices["tire"]):
            case = indices[(indices["metric"] == metric) & (indices["tire"] == tire)]
            for speed in sorted(case["speed_kmh"].unique()):
                if (tire, metric, speed) in flagged:
                    rows.append((metric, tire, speed, ["degenerate"] * len(names)))
                    continue
                cells = []
                for name in names:
                    ranked = case[(case["speed_kmh"] == speed) & (case["vehicle"] == name)].nlargest(
                        TOP_PARAMETERS, "ST"
                    )
                    cells.append(" > ".join(f"{r.parameter} {r.ST:.2f}" for r in ranked.itertuples()))
                rows.append((metric, tire, speed, cells))
    return rows


def _read_indices(members, indices, sobol_metrics):
    names = [m["label"] for m in members]
    return fleet_indices(
        {name: read_table(path) for name, path in zip(names, indices, strict=True)},
        {name: read_table(path) for name, path in zip(names, sobol_metrics, strict=True)},
    )


def write_fleet_summary(
    fleet: str, members: Sequence[Mapping], out_md, *, metrics, indices, sobol_metrics
) -> Path:
    """Write the fleet's summary.md from each member's results.

    Parameters
    ----------
    fleet : str
        The fleet's name.
    members : sequence of mapping
        Per vehicle: ``label`` (a short name, unique in the fleet: the column and legend entry),
        ``name`` (the vehicle file's), ``study`` and ``vehicle`` (its file).
    out_md : path-like
        The summary to write.
    metrics, indices, sobol_metrics : sequence of path-like
        Per vehicle, in the order of ``members``: its study's ``metrics.parquet``,
        ``sobol/indices.parquet`` and ``sobol/metrics.parquet``.
    """
    names = [m["label"] for m in members]
    table, flagged = _read_indices(members, indices, sobol_metrics)
    render_template(
        "fleet_summary.md.j2",
        out_md,
        fleet=fleet,
        members=members,
        names=names,
        headline=headline_tables({n: read_table(p) for n, p in zip(names, metrics, strict=True)}, names),
        rankings=_rankings(table, flagged, names),
        changes=largest_changes(table, flagged).to_dict("records"),
        flagged=flagged,
        top=TOP_PARAMETERS,
    )
    return Path(out_md)


def draw_fleet_figures(
    fleet: str, members: Sequence[Mapping], figures: Mapping, *, indices, sobol_metrics, dpi=120
):
    """Draw :func:`qvm.plots.fleet_st_figure` for each tyre model.

    Parameters
    ----------
    figures : mapping of str to path-like
        Tyre model -> the PNG to write.
    indices, sobol_metrics : sequence of path-like
        As for :func:`write_fleet_summary`.
    """
    from qvm.plots import fleet_st_figure  # matplotlib only where a figure is drawn

    table, flagged = _read_indices(members, indices, sobol_metrics)
    for tire, path in figures.items():
        fleet_st_figure(table, path, tire=tire, title=f"Fleet {fleet}", dpi=dpi, degenerate=flagged)
