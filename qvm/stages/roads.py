"""A study over several roads: its roads, checked before any job, and their comparison.

A config with the ``roads`` key (``qvm/schemas/config.schema.yaml``), a mapping of names to
roads as the ``road`` key takes them, runs the study once per road
(``workflow/rules/roads.smk``, one Snakemake module per road, as a fleet runs one per vehicle:
:mod:`qvm.stages.fleet`). Each road's study is named ``<study>_<road name>`` and written to
``results/<that study>/`` exactly as a one-road study, with its own ``run.json``, so ``qvm
runs``, ``compare``, ``verify`` and its summary work on each. The comparison goes to
``results/<study>/roads/``:

- ``indices.parquet``: ``road``, then the columns of each road's ``sobol/indices.parquet``;
- ``metrics.parquet``: ``road``, then the columns of each road's ``metrics.parquet`` (the
  reference vehicle's runs of the speeds and one-at-a-time stages);
- ``figures/st_<tyre>.png``: ST per parameter, one bar per road;
- ``summary.md``: the roads, the reference vehicle's metrics per road, the ST ranking per road
  side by side, and where a parameter's ST changes most from one road to another.
"""

from __future__ import annotations

import copy
import dataclasses
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from qvm import schemas
from qvm.measures.columns import tire_order
from qvm.report.summary import render_template
from qvm.road import road_description
from qvm.sensitivity.degenerate import degenerate_metrics, flagged_cases
from qvm.stages.fleet import headline_tables, largest_changes
from qvm.store import read_table, write_table
from qvm.study.config import ConfigError, check_roads_layers, check_study, validate_schema

__all__ = [
    "ROADS_SUBDIR",
    "TOP_PARAMETERS",
    "RoadMember",
    "road_members",
    "member_config",
    "check_member_config",
    "combine_roads",
    "write_roads_summary",
    "draw_roads_figures",
]

ROADS_SUBDIR = "roads"  # results/<study>/roads/: the comparison of a study's roads
TOP_PARAMETERS = 3  # parameters shown per ranking in the side-by-side table


@dataclasses.dataclass(frozen=True)
class RoadMember:
    """One road of a roads study.

    Attributes
    ----------
    name : str
        Its key in ``roads``: the column value and legend entry.
    road : dict
        The road, reduced to the keys its type reads (:func:`qvm.road.road_config`).
    study : str
        Its study: ``<study>_<name>``; results in ``results/<study>/``.
    prefix : str
        The prefix of its rules, ``<prefix>_<rule>``: the name made an identifier.
    """

    name: str
    road: dict
    study: str
    prefix: str

    @property
    def module(self) -> str:
        """Its Snakemake module's name, also that of its globals in the Snakefile's."""
        return f"road_{self.prefix}"


def road_members(config: Mapping, sources) -> list[RoadMember]:
    """The roads of a config's ``roads``, each checked as its study will be; refused naming the key.

    The whole config is validated and checked (:func:`qvm.study.config.check_study`, each road under
    its key ``roads.<name>``) on a copy, so a bad road, a bad key elsewhere, ``roads`` next to
    ``road`` or ``fleet`` (:func:`qvm.study.config.check_roads_layers`) stop the run before any
    module is read.

    Parameters
    ----------
    config : Mapping
        Snakemake's merged config.
    sources : qvm.study.sources.ConfigSources
        Its layers, to name the one a value came from.
    """

    checked = copy.deepcopy(dict(config))
    check_roads_layers(checked, sources)
    if isinstance(sources.overrides.get("roads"), Mapping):  # --config: typed as a road is
        checked["roads"].update(
            schemas.typed_strings({"roads": sources.overrides["roads"]}, "config")["roads"]
        )
    validate_schema(checked, where=sources)
    checked.pop("replace_results")
    check_study(checked, where=sources, accept_implausible=checked.pop("accept_implausible_units"))
    members, seen = [], {}
    for name, road in checked["roads"].items():
        prefix = re.sub(r"\W", "_", name)
        prefix = f"r{prefix}" if prefix[0].isdigit() else prefix  # a rule name starts with a letter
        if prefix in seen:
            raise ConfigError(
                f"{sources.label(f'roads.{name}')}: key 'roads.{name}': its rules would be named as those of "
                f"road {seen[prefix]!r} ({prefix}_...); expected names that differ in more than - and _"
            )
        seen[prefix] = name
        members.append(RoadMember(name, road, f"{checked['study']}_{name}", prefix))
    return members


def member_config(config: Mapping, member: RoadMember) -> dict:
    """The study config of one road: ``config`` without ``roads``, with its study and road."""
    own = copy.deepcopy({key: value for key, value in config.items() if key != "roads"})
    own.update(study=member.study, road=copy.deepcopy(member.road))
    return own


def check_member_config(member: RoadMember, resolved: Mapping) -> None:
    """Refuse a road's resolved config whose study is not the roads study's for it.

    Each road's study merges the ``--config`` overrides last, so a ``--config study=...`` would
    give every road that one study (and one results folder).
    """
    if resolved["study"] != member.study:
        raise ConfigError(
            f"--config: a roads study names each road's study <study>_<road>; expected study "
            f"{member.study!r} for road {member.name!r}, got {resolved['study']!r}: set study in the study "
            "file, not with --config, for a roads study"
        )


# --- the comparison -----------------------------------------------------------------------


def _with_road(paths: Sequence, names: Sequence[str]) -> pd.DataFrame:
    frames = []
    for name, path in zip(names, paths, strict=True):
        frame = read_table(path)
        frame.insert(0, "road", name)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def combine_roads(names: Sequence[str], *, indices, metrics, indices_out, metrics_out) -> None:
    """Write the roads' Sobol indices and reference metrics, each with ``road`` as the first column.

    Parameters
    ----------
    names : sequence of str
        The roads, in config order.
    indices, metrics : sequence of path-like
        Per road, in the order of ``names``: its study's ``sobol/indices.parquet`` and
        ``metrics.parquet``.
    indices_out, metrics_out : path-like
        ``roads/indices.parquet`` and ``roads/metrics.parquet``.
    """
    units = {"road": ""}  # a name, as the ride stage's road column (qvm.study.ride.RIDE_UNITS)
    write_table(_with_road(indices, names), indices_out, units=units)
    write_table(_with_road(metrics, names), metrics_out, units=units)


def _read_indices(names, indices, sobol_metrics):
    """Every road's indices in one table, and the degenerate cases.

    Returns
    -------
    (DataFrame, dict, dict)
        The indices with a ``vehicle`` column naming the road (as :mod:`qvm.stages.fleet`'s comparison
        helpers read it); the reason by (tire, metric, speed_kmh) of each case degenerate on
        some road, naming it; and by case, the roads on which it is degenerate and why.
    """
    frames, by_road = [], {}
    for name, path, metrics_path in zip(names, indices, sobol_metrics, strict=True):
        table = read_table(path)
        frames.append(table.assign(vehicle=name))
        ranked = list(dict.fromkeys(table["metric"]))  # the metrics with indices, not every column
        for case, reason in flagged_cases(degenerate_metrics(read_table(metrics_path), ranked)).items():
            by_road.setdefault(case, {})[name] = reason
    flagged = {case: "; ".join(f"{n}: {r}" for n, r in roads.items()) for case, roads in by_road.items()}
    return pd.concat(frames, ignore_index=True), flagged, by_road


def _rankings(table: pd.DataFrame, by_road: Mapping, names: Sequence[str]) -> list[tuple]:
    """(metric, tire, speed, [ranking per road]): the TOP_PARAMETERS parameters by ST, or
    "degenerate" on a road where the case is."""
    rows = []
    for metric in dict.fromkeys(table["metric"]):
        for tire in tire_order(table["tire"]):
            case = table[(table["metric"] == metric) & (table["tire"] == tire)]
            for speed in sorted(case["speed_kmh"].unique()):
                off = by_road.get((tire, metric, speed), {})
                cells = []
                for name in names:
                    if name in off:
                        cells.append("degenerate")
                        continue
                    top = case[(case["speed_kmh"] == speed) & (case["vehicle"] == name)].nlargest(
                        TOP_PARAMETERS, "ST"
                    )
                    cells.append(" > ".join(f"{r.parameter} {r.ST:.2f}" for r in top.itertuples()))
                rows.append((metric, tire, speed, cells))
    return rows


def write_roads_summary(
    study: str, members: Sequence[Mapping], out_md, *, metrics, indices, sobol_metrics
) -> Path:
    """Write the roads study's summary.md from each road's results.

    Parameters
    ----------
    study : str
        The roads study's name.
    members : sequence of mapping
        Per road: ``name``, ``study`` and ``road`` (its mapping).
    out_md : path-like
    metrics, indices, sobol_metrics : sequence of path-like
        Per road, in the order of ``members``: its study's ``metrics.parquet``,
        ``sobol/indices.parquet`` and ``sobol/metrics.parquet``.
    """
    names = [m["name"] for m in members]
    table, flagged, by_road = _read_indices(names, indices, sobol_metrics)
    render_template(
        "roads_summary.md.j2",
        out_md,
        study=study,
        members=[{**m, "described": road_description(m["road"])} for m in members],
        names=names,
        headline=headline_tables({n: read_table(p) for n, p in zip(names, metrics, strict=True)}, names),
        rankings=_rankings(table, by_road, names),
        changes=largest_changes(table, flagged).to_dict("records"),
        flagged=flagged,
        top=TOP_PARAMETERS,
    )
    return Path(out_md)


def draw_roads_figures(
    study: str, names: Sequence[str], figures: Mapping, *, indices, sobol_metrics, dpi=120
):
    """Draw :func:`qvm.plots.roads_st_figure` for each tyre model.

    Parameters
    ----------
    figures : mapping of str to path-like
        Tyre model -> the PNG to write.
    indices, sobol_metrics : sequence of path-like
        As for :func:`write_roads_summary`.
    """
    from qvm.plots import roads_st_figure  # matplotlib only where a figure is drawn

    table, _, by_road = _read_indices(names, indices, sobol_metrics)
    table = table.rename(columns={"vehicle": "road"})
    for tire, path in figures.items():
        roads_st_figure(table, path, tire=tire, title=f"Study {study}", dpi=dpi, degenerate=by_road)
