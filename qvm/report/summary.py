"""What a person reads of a study: the summary and the index tables (figures: :mod:`qvm.stages.figures`).

These stages only read the tables that :mod:`qvm.stages.paper` wrote. The summary (Markdown) and the
index tables (HTML) are Jinja2 templates under ``qvm/report/templates/`` (Jinja2 ships with Snakemake)
filled from plain rows computed here, so the layout lives in the template and the numbers in
code.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import jinja2
import numpy as np
import pandas as pd

from qvm.measures.columns import ALL_METRIC_UNITS as UNITS
from qvm.measures.columns import HEADLINE_METRICS, format_metric, format_number, tire_order
from qvm.report.optimize import optimize_context
from qvm.sensitivity.degenerate import DEGENERATE_MODAL_FRACTION, degenerate_metrics, flagged_cases
from qvm.sensitivity.direction import oat_changes, trend_effects
from qvm.sensitivity.exceedance import exceedance_rows
from qvm.sensitivity.morris import morris_rankings
from qvm.store import atomic_path, read_table
from qvm.vehicle.model import modes
from qvm.vehicle.parameters import PARAMETER_NAMES, PARAMETER_UNITS, load_vehicle

__all__ = [
    "CI_FLAG",
    "HALF_WIDTH_MARGIN",
    "decision_grade_n",
    "time_convergence",
    "render_template",
    "write_summary",
    "write_index_tables",
]

CI_FLAG = 0.05  # an index whose interval half-width exceeds this is flagged as not converged
SIDE_BY_SIDE = ("peak_body_acc", "peak_tire_force", "contact_loss_s")  # metrics per tyre model
# The half-width a larger N is sized for, relative to 1/sqrt(N) scaling: bootstrap half-widths are
# estimates too. Measured from N = 1024 to 8192 in the default study: the half-widths above 0.03
# shrank to 0.29 ... 0.48 of their value where 1/sqrt(8) = 0.354 predicts; 1.35 covers the worst.
HALF_WIDTH_MARGIN = 1.35


@functools.cache
def _templates() -> jinja2.Environment:
    environment = jinja2.Environment(
        loader=jinja2.PackageLoader("qvm.report", "templates"),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,  # Markdown, and HTML tables that pandas has already escaped
    )
    environment.filters["metric"] = lambda value, metric: format_metric(metric, value)
    # a metric in its format, any other quantity (a parameter) by format_number
    environment.filters["quantity"] = lambda value, name: (
        format_metric(name, value) if name in UNITS else format_number(value)
    )
    # " (+1.23)": a signed effect in the metric's format, or nothing where there is none
    environment.globals["signed"] = _signed
    return environment


def _reasons(frame: pd.DataFrame, flagged: dict) -> np.ndarray:
    """For each row of an index table, the reason its case is degenerate ("" if it is not)."""
    keys = frame[["tire", "metric", "speed_kmh"]].itertuples(index=False, name=None)
    return np.array([flagged.get(key, "") for key in keys], dtype=object)


def decision_grade_n(
    indices: pd.DataFrame, n_base: int, degenerate: pd.DataFrame | None = None, threshold=CI_FLAG
) -> pd.DataFrame:
    """Per metric, the N that brings every S1 and ST half-width to ``threshold`` or below.

    Bootstrap half-widths shrink as 1/sqrt(N), so the widest half-width w at ``n_base`` gives
    N = n_base (m w / threshold)^2 with the margin m = :data:`HALF_WIDTH_MARGIN`, rounded up to a
    power of two (the sampler's N) and never below ``n_base``. Degenerate cases
    (:func:`degenerate_metrics`) are left out: no N makes them meaningful. An estimate from one N,
    not a guarantee.

    Returns
    -------
    DataFrame
        ``metric``, ``tire`` and ``speed_kmh`` [km/h] of its widest half-width, ``parameter``,
        ``index`` (S1 or ST), ``half_width`` [-] and ``n_base`` (the N recommended), in the
        metrics' order of ``indices``.
    """
    long = indices[_reasons(indices, flagged_cases(degenerate)) == ""].melt(
        id_vars=["tire", "speed_kmh", "metric", "parameter"],
        value_vars=["S1_conf", "ST_conf"],
        var_name="index",
    )
    rows = []
    for metric, group in long.dropna(subset=["value"]).groupby("metric", sort=False):
        widest = group.loc[group["value"].idxmax()]
        needed = n_base * (HALF_WIDTH_MARGIN * widest["value"] / threshold) ** 2
        n = max(n_base, 2 ** math.ceil(math.log2(needed)))
        rows.append(
            {
                "metric": metric,
                "tire": widest["tire"],
                "speed_kmh": widest["speed_kmh"],
                "parameter": widest["parameter"],
                "index": widest["index"].removesuffix("_conf"),
                "half_width": widest["value"],
                "n_base": n,
            }
        )
    columns = ["metric", "tire", "speed_kmh", "parameter", "index", "half_width", "n_base"]
    return pd.DataFrame(rows, columns=columns)


def render_template(template: str, out_path, **context):
    """Fill a template of ``qvm/report/templates/`` with ``context`` and write it to ``out_path`` atomically."""
    with atomic_path(out_path) as tmp:
        tmp.write_text(_templates().get_template(template).render(**context))


# --- summary ------------------------------------------------------------------------------


def _speed_tables(speeds_all: pd.DataFrame, tires) -> list[dict]:
    """One table per tyre model: the speeds stage's metrics, slowest speed first."""
    tables = []
    for tire in tires:
        rows = speeds_all[speeds_all["tire"] == tire].sort_values("speed_kmh")
        tables.append({"tire": tire, "base": rows["speed_kmh"].min(), "rows": rows.to_dict("records")})
    return tables


def _side_by_side(speeds_all: pd.DataFrame, tires) -> dict | None:
    """Headline metrics of every tyre model at each speed (None with one tyre model)."""
    if len(tires) < 2:
        return None
    pivot = speeds_all.pivot_table(index="speed_kmh", columns="tire", values=list(SIDE_BY_SIDE))
    columns = [(metric, UNITS[metric], tire) for metric in SIDE_BY_SIDE for tire in tires]
    return {
        "columns": columns,
        "rows": [
            (speed, [format_metric(metric, pivot.loc[speed, (metric, tire)]) for metric, _, tire in columns])
            for speed in pivot.index
        ],
    }


def _liftoff_rows(sobol_metrics: pd.DataFrame, stroke=None) -> list[dict]:
    """Share of the Sobol runs whose tyre leaves the road, and for how long, per tyre and speed;
    with ``stroke`` (:class:`qvm.vehicle.parameters.Stroke`) also the share of the runs that use
    the whole stroke (``stroke_percent``) and the largest share used (``stroke_max``) [1]."""
    rows = []
    for tire in tire_order(sobol_metrics["tire"]):
        for speed, g in sobol_metrics[sobol_metrics["tire"] == tire].groupby("speed_kmh"):
            off = g["contact_loss_s"]
            row = {
                "tire": tire,
                "speed_kmh": speed,
                "percent": (off > 0).mean() * 100,
                "runs": len(g),
                "mean": off.mean(),
                "max": off.max(),
            }
            if stroke is not None:
                used = stroke.used(g["max_compression"], g["max_extension"])
                row |= {"stroke_percent": (used >= 1).mean() * 100, "stroke_max": float(used.max())}
            rows.append(row)
    return rows


HEADLINE = HEADLINE_METRICS  # per tyre model and speed, the summary's first table


def _headline(speeds_all: pd.DataFrame, tires, stroke=None) -> list[dict]:
    """The reference vehicle's headline responses, one row per tyre model and speed, formatted;
    with ``stroke``, the share of it used (``stroke``, e.g. "62 %")."""
    rows = []
    for tire in tires:
        for r in speeds_all[speeds_all["tire"] == tire].sort_values("speed_kmh").to_dict("records"):
            cells = {m: format_metric(m, r[m]) for m in HEADLINE if m in r}
            if stroke is not None:
                used = float(stroke.used(r["max_compression"], r["max_extension"]))
                cells["stroke"] = f"{100 * used:.0f} %" + (" (all of it)" if used >= 1 else "")
            rows.append({"tire": tire, "speed_kmh": r["speed_kmh"], "cells": cells})
    return rows


def _effect_text(effect, metric) -> str:
    """A signed effect over a full range in the metric's format, with its sign: "+1.23", "-0.40"."""
    if not math.isfinite(effect):
        return ""
    text = format_metric(metric, effect)
    return text if text.startswith("-") else f"+{text}"


def _signed(effect, metric) -> str:
    """ " (+1.23)": a signed effect in brackets, or nothing where there is none."""
    text = _effect_text(effect, metric)
    return f" ({text})" if text else ""


TOP_PARAMETERS = 3  # parameters per case in the summary's first ranking


def _top_table(rankings: list[dict]) -> list[dict]:
    """Per tyre model, one row a metric, one cell a speed: its top parameters by ST (or by delta
    for a degenerate case) with their signed effect over the full range."""
    tables = {}
    for metric in rankings:
        for case in metric["cases"]:
            if case["order"]:
                cell = ", ".join(
                    f"{r['parameter']} {r['ST']:.2f}{_signed(r['effect'], metric['name'])}"
                    for r in case["order"][:TOP_PARAMETERS]
                )
            elif case["by_delta"]:
                cell = "by delta: " + ", ".join(
                    f"{r['parameter']} {r['delta']:.2f}{_signed(r['effect'], metric['name'])}"
                    for r in case["by_delta"][:TOP_PARAMETERS]
                )
            elif case["degenerate"]:
                cell = f"not ranked: {case['degenerate']}"
            else:
                cell = "does not vary"
            table = tables.setdefault(case["tire"], {"tire": case["tire"], "speeds": [], "rows": {}})
            if case["speed_kmh"] not in table["speeds"]:
                table["speeds"].append(case["speed_kmh"])
            row = table["rows"].setdefault(
                metric["name"], {"metric": metric["name"], "unit": metric["unit"], "cells": {}}
            )
            row["cells"][case["speed_kmh"]] = cell
    return [
        {"tire": t["tire"], "speeds": sorted(t["speeds"]), "rows": list(t["rows"].values())}
        for t in tables.values()
    ]


OAT_METRICS = HEADLINE_METRICS


def _oat_tables(metrics: pd.DataFrame, stroke=None) -> list[dict]:
    """Per one-at-a-time speed, each parameter's change of the headline metrics at its lower and
    upper limit, formatted signed (:func:`qvm.sensitivity.direction.oat_changes`)."""
    oat = metrics[metrics["case"] == "oat"]
    if oat.empty:
        return []
    names = [m for m in OAT_METRICS if m in oat]
    changes = oat_changes(oat, names)
    tables = []
    for speed, g in changes.groupby("speed_kmh"):
        rows = []
        for name, p in g.groupby("parameter", sort=False):
            p = p.set_index("metric")
            rows.append(
                {
                    "parameter": name,
                    "lower_value": p["lower_value"].iloc[0],
                    "upper_value": p["upper_value"].iloc[0],
                    "unit": PARAMETER_UNITS[name],
                    "cells": [
                        f"{_effect_text(p.loc[m, 'lower'], m)} / {_effect_text(p.loc[m, 'upper'], m)}"
                        for m in names
                    ],
                }
            )
        reference = [format_metric(m, g[g["metric"] == m]["reference"].iloc[0]) for m in names]
        tables.append({"speed_kmh": speed, "rows": rows, "reference": reference})
    return [{"metrics": [(m, UNITS[m]) for m in names], "tables": tables}]


def _rankings(
    indices: pd.DataFrame, flagged: dict, moment_free: pd.DataFrame | None = None, effects: dict | None = None
) -> list[dict]:
    """Per metric, the parameters of each (tyre, speed) by descending ST; a degenerate case gets
    its reason instead and, with ``moment_free`` (``sobol/indices_moment_free.parquet``), its
    parameters by descending delta (``by_delta``); an undefined one (ST all NaN) neither. Each
    parameter's row carries ``effect``, its signed change of the metric over its full range
    (``effects``, by (tire, speed_kmh, metric, parameter): :func:`qvm.sensitivity.direction.trend_effects`;
    NaN where there is none, e.g. for a group)."""
    effects = effects or {}

    def signed(records, tire, speed, metric):
        return [r | {"effect": effects.get((tire, speed, metric, r["parameter"]), math.nan)} for r in records]

    out = []
    for metric, group in indices.groupby("metric", sort=False):
        cases = []
        for tire in tire_order(group["tire"]):
            for speed, g in group[group["tire"] == tire].groupby("speed_kmh", sort=False):
                reason = flagged.get((tire, metric, speed), "")
                ranked = not reason and not g["ST"].isna().all()
                order = g.sort_values("ST", ascending=False).to_dict("records") if ranked else []
                by_delta = []
                if reason and moment_free is not None:
                    d = moment_free[
                        (moment_free["tire"] == tire)
                        & (moment_free["speed_kmh"] == speed)
                        & (moment_free["metric"] == metric)
                    ]
                    by_delta = (
                        d.dropna(subset=["delta"]).sort_values("delta", ascending=False).to_dict("records")
                    )
                cases.append(
                    {
                        "tire": tire,
                        "speed_kmh": speed,
                        "order": signed(order, tire, speed, metric),
                        "degenerate": reason,
                        "by_delta": signed(by_delta, tire, speed, metric),
                    }
                )
        out.append({"name": metric, "unit": UNITS[metric], "cases": cases})
    return out


def _ranking_changes(rankings: list[dict], tires) -> dict | None:
    """The ST order of the first two tyre models side by side (None with one tyre model)."""
    if len(tires) < 2:
        return None
    first, other = tires[:2]
    orders = {
        (metric["name"], case["speed_kmh"], case["tire"]): [r["parameter"] for r in case["order"]]
        for metric in rankings
        for case in metric["cases"]
        if case["order"]
    }
    rows = [
        {"metric": metric, "speed_kmh": speed, "first": order, "other": orders[(metric, speed, other)]}
        for (metric, speed, tire), order in orders.items()
        if tire == first and (metric, speed, other) in orders
    ]
    return {"first": first, "other": other, "rows": rows}


def _convergence(conv: pd.DataFrame, flagged: dict) -> dict:
    """Largest change of ST from N/2 to N and widest ST interval at N, per (tyre, metric, speed);
    degenerate cases are marked as such, not as not converged."""
    n_full = conv["n_base"].max()
    rows = []
    for tire in tire_order(conv["tire"]):
        for (metric, speed), g in conv[conv["tire"] == tire].groupby(["metric", "speed_kmh"], sort=False):
            full = g[g["n_base"] == n_full].set_index("parameter")
            half = g[g["n_base"] == n_full // 2].set_index("parameter")
            if full["ST"].isna().all():
                continue
            change = (full["ST"] - half["ST"]).abs().max() if not half.empty else float("nan")
            width = full["ST_conf"].max()
            reason = flagged.get((tire, metric, speed), "")
            status = f"degenerate: {reason}" if reason else ""
            if not reason and (width > CI_FLAG or change > CI_FLAG):
                status = "not converged"
            rows.append(
                {"tire": tire, "metric": metric, "speed_kmh": speed, "change": change, "width": width}
                | {"status": status}
            )
    return {"n_base": n_full, "rows": rows}


def _convergence_by_metric(
    convergence: dict, decision: list[dict], indices: pd.DataFrame, flagged: dict
) -> list[dict]:
    """One row a metric of :func:`_convergence`'s rows: cases not converged of those ranked, the
    largest ST change from N/2 to N, the widest ST half-width and where, the index rows (S1 or ST)
    whose half-width is above CI_FLAG, and the N of :func:`decision_grade_n`."""
    needed = {r["metric"]: r for r in decision}
    ranked = indices[_reasons(indices, flagged) == ""]
    rows = []
    for metric in dict.fromkeys(r["metric"] for r in convergence["rows"]):
        cases = [
            r
            for r in convergence["rows"]
            if r["metric"] == metric and not r["status"].startswith("degenerate")
        ]
        if not cases:
            continue
        widest = max(cases, key=lambda r: r["width"])
        mine = ranked[ranked["metric"] == metric]
        wide = int(((mine["S1_conf"] > CI_FLAG) | (mine["ST_conf"] > CI_FLAG)).sum())
        rows.append(
            {
                "metric": metric,
                "not_converged": sum(r["status"] == "not converged" for r in cases),
                "cases": len(cases),
                "change": max(r["change"] for r in cases),
                "width": widest["width"],
                "where": f"{widest['tire']} tyre, {widest['speed_kmh']:g} km/h",
                "wide": wide,
                "rows": len(mine),
                "n_base": needed[metric]["n_base"] if metric in needed else None,
            }
        )
    return rows


def time_convergence(aggregated: pd.DataFrame, n_base: int, threshold=CI_FLAG) -> pd.DataFrame:
    """Whether N was enough for the time-resolved indices, per tyre model, channel and speed.

    From ``sobol/indices_aggregated.parquet``: the widest ST half-width of the aggregated indices
    and the widest of ST(t) over the times that carry most of the channel's variance
    (``ST_t_conf_max``, :data:`qvm.stages.sensitivity.CORE_VARIANCE_SHARE`). "not converged" when
    either is above ``threshold``; the N that would bring both to it, sized as
    :func:`decision_grade_n` does (1/sqrt(N), margin :data:`HALF_WIDTH_MARGIN`).

    Returns
    -------
    DataFrame
        ``tire``, ``channel``, ``speed_kmh`` [km/h], ``aggregated_width``, ``time_width`` [-],
        ``core_fraction`` [-], ``status`` ("" or "not converged"; "constant" for a channel
        without variance) and ``n_base`` (the N recommended, never below ``n_base``).
    """
    rows = []
    for tire in tire_order(aggregated["tire"]):
        cases = aggregated[aggregated["tire"] == tire]
        for (channel, speed), g in cases.groupby(["channel", "speed_kmh"], sort=False):
            agg, per_time = g["ST_conf"].max(), g["ST_t_conf_max"].max()
            widest = np.nanmax([agg, per_time]) if np.isfinite([agg, per_time]).any() else math.nan
            if not math.isfinite(widest):
                status, n = "constant", n_base
            else:
                status = "not converged" if widest > threshold else ""
                needed = n_base * (HALF_WIDTH_MARGIN * widest / threshold) ** 2
                n = max(n_base, 2 ** math.ceil(math.log2(needed)))
            rows.append(
                {
                    "tire": tire,
                    "channel": channel,
                    "speed_kmh": float(speed),
                    "aggregated_width": agg,
                    "time_width": per_time,
                    "core_fraction": float(g["core_fraction"].iloc[0]),
                    "status": status,
                    "n_base": n,
                }
            )
    columns = ["tire", "channel", "speed_kmh", "aggregated_width", "time_width", "core_fraction", "status"]
    return pd.DataFrame(rows, columns=[*columns, "n_base"])


def _parameter_distributions(spec) -> dict:
    """The vehicle file's distributions over the Sobol study and its groups, for the summary."""
    rows = (
        [
            {"name": name, "text": spec.distribution(name).describe(PARAMETER_UNITS[name])}
            for name in PARAMETER_NAMES
        ]
        if spec.ranges
        else []
    )
    groups = [{"name": g, "members": list(names)} for g, names in spec.groups.items()]
    return {"distributions": rows, "uniform": spec.is_uniform, "groups": groups}


def _output_distributions(frame: pd.DataFrame) -> list[dict]:
    """One table per tyre model of ``sobol/distributions.parquet``, the numbers formatted per metric."""
    tables = []
    for tire in tire_order(frame["tire"]):
        rows = []
        for (speed, metric), g in frame[frame["tire"] == tire].groupby(["speed_kmh", "metric"], sort=False):
            first = g.iloc[0]
            cells = {key: format_metric(metric, first[key]) for key in ("mean", "std", "q05", "q50", "q95")}
            exceed = [r for r in g.to_dict("records") if np.isfinite(r["threshold"])]
            rows.append(
                {
                    "speed_kmh": speed,
                    "metric": metric,
                    "unit": UNITS[metric],
                    "n": int(first["n"]),
                    **cells,
                    "exceedance": exceed,
                }
            )
        tables.append({"tire": tire, "rows": rows, "thresholds": any(r["exceedance"] for r in rows)})
    return tables


def write_summary(
    vehicle_path,
    metrics_path,
    indices_path,
    out_path,
    sobol_metrics_path=None,
    convergence_path=None,
    distributions_path=None,
    aggregated_path=None,
    moment_free_path=None,
    morris_path=None,
    exceedance_path=None,
    exceedance_indices_path=None,
    road="the bumps",
    samples_path=None,
):
    """A short human-readable summary of the study (Markdown, ``templates/summary.md.j2``).

    The reference vehicle and its modes; the speeds stage per tyre model with ratios to the
    slowest speed; the tyre models side by side; how often the tyre leaves the road across the
    Sobol design; the metrics that are degenerate over it (:func:`degenerate_metrics`, not
    ranked by ST; with ``moment_free_path``, by Borgonovo's delta instead); the parameter ranking
    by ST and how it changes between tyre models; and the
    convergence diagnostics, with the indices whose interval is wider than :data:`CI_FLAG` and the
    N that would narrow them (:func:`decision_grade_n`). With ``morris_path``, the Morris
    screening's ranking by mu* (:func:`qvm.sensitivity.morris.morris_rankings`); with
    ``exceedance_path`` and ``exceedance_indices_path``, each exceedance probability and the
    top parameter of its indicator (:func:`qvm.sensitivity.exceedance.exceedance_rows`). The
    parameters' distributions (the vehicle file's, or uniform over the ranges) and groups; with
    ``distributions_path``, each metric's distribution over the design's A and B runs
    (``sobol/distributions.parquet``); with ``aggregated_path``, whether N was enough for the
    time-resolved indices (:func:`time_convergence`). With ``samples_path``
    (``sobol/samples.parquet``) every ranking gives each parameter's signed change of the metric
    over its full range (:func:`qvm.sensitivity.direction.trend_effects`); the one-at-a-time runs
    of ``metrics_path`` give the changes at each limit, speed by speed. A vehicle file with a
    ``stroke`` adds the share of it used by the reference vehicle and the Sobol runs that use it all.

    The summary leads with what an engineer decides from (headline responses, the ranking with
    directions, lift-off and stroke, the N needed) and follows with the detail.
    """
    spec = load_vehicle(vehicle_path)
    metrics = read_table(metrics_path)
    indices = read_table(indices_path)
    m = modes(spec.parameters)
    speeds_all = metrics[metrics["case"] == "speeds"]
    tires = tire_order(speeds_all["tire"])
    sobol_metrics = read_table(sobol_metrics_path) if sobol_metrics_path is not None else None
    degenerate = None
    if sobol_metrics is not None:
        degenerate = degenerate_metrics(sobol_metrics, list(dict.fromkeys(indices["metric"])))
    flagged = flagged_cases(degenerate)
    moment_free = read_table(moment_free_path) if moment_free_path is not None else None
    effects = {}
    if samples_path is not None and sobol_metrics is not None and spec.ranges:
        names = [m for m in dict.fromkeys(indices["metric"]) if m in sobol_metrics]
        table = trend_effects(sobol_metrics, read_table(samples_path), spec.ranges, names)
        effects = {
            (r.tire, r.speed_kmh, r.metric, r.parameter): r.effect for r in table.itertuples(index=False)
        }
    rankings = _rankings(indices, flagged, moment_free, effects)
    convergence = read_table(convergence_path) if convergence_path is not None else None
    wide = indices[
        (_reasons(indices, flagged) == "") & ((indices["S1_conf"] > CI_FLAG) | (indices["ST_conf"] > CI_FLAG))
    ]
    decision = (
        decision_grade_n(indices, int(convergence["n_base"].max()), degenerate).to_dict("records")
        if convergence is not None
        else []
    )
    converged = _convergence(convergence, flagged) if convergence is not None else None
    render_template(
        "summary.md.j2",
        out_path,
        name=spec.name,
        road=road,
        parameters=[
            {"name": key, "value": value, "unit": PARAMETER_UNITS[key]}
            for key, value in spec.parameters.as_dict().items()
        ],
        modes=[
            {"name": name, "hz": m.natural_frequency_hz[0, k], "zeta": m.damping_ratio[0, k]}
            for k, name in enumerate(("body", "wheel"))
        ],
        speed_tables=_speed_tables(speeds_all, tires),
        side_by_side=_side_by_side(speeds_all, tires),
        liftoff=_liftoff_rows(sobol_metrics, spec.stroke) if sobol_metrics is not None else [],
        stroke=spec.stroke,
        headline=_headline(speeds_all, tires, spec.stroke),
        headline_metrics=[(m, UNITS[m]) for m in HEADLINE if m in speeds_all],
        top=_top_table(rankings),
        directions=bool(effects),
        top_n=TOP_PARAMETERS,
        oat=_oat_tables(metrics),
        degenerate=[] if degenerate is None else degenerate[degenerate["degenerate"]].to_dict("records"),
        modal_fraction=DEGENERATE_MODAL_FRACTION,
        rankings=rankings,
        changes=_ranking_changes(rankings, tire_order(indices["tire"])),
        convergence=converged,
        convergence_by_metric=(
            _convergence_by_metric(converged, decision, indices, flagged) if converged is not None else []
        ),
        decision=decision,
        wide=wide.to_dict("records"),
        inputs=_parameter_distributions(spec),
        outputs=_output_distributions(read_table(distributions_path)) if distributions_path else [],
        time_convergence=(
            time_convergence(read_table(aggregated_path), int(convergence["n_base"].max())).to_dict("records")
            if aggregated_path is not None and convergence is not None
            else []
        ),
        ci_flag=CI_FLAG,
        margin=HALF_WIDTH_MARGIN,
        **_screening(morris_path, exceedance_path, exceedance_indices_path),
        optimize=optimize_context(Path(out_path).parent),  # the optimize stage's section, if it ran
    )


def _screening(morris_path, exceedance_path, exceedance_indices_path) -> dict:
    """The summary's screening section: Morris rankings and exceedance lines (empty when off)."""

    morris = morris_rankings(read_table(morris_path)) if morris_path is not None else []
    exceedance = []
    if exceedance_path is not None:
        exceedance = exceedance_rows(read_table(exceedance_indices_path), read_table(exceedance_path))
    return {"morris": morris, "exceedance": exceedance}


def _html_table(frame: pd.DataFrame, flagged: dict) -> str:
    """One index table as HTML: speeds as plain numbers, indices to four decimals, and a note on
    the rows of degenerate cases."""
    if flagged:
        frame = frame.assign(note=[f"degenerate: {r}" if r else "" for r in _reasons(frame, flagged)])
    return frame.to_html(
        index=False, float_format=lambda v: f"{v:.4f}", formatters={"speed_kmh": lambda v: f"{v:g}"}
    )


def write_index_tables(indices_path, s2_path, out_html, sobol_metrics_path=None):
    """The index tables as one HTML page for the report (``templates/indices.html.j2``).

    With ``sobol_metrics_path``, rows of a degenerate case (:func:`degenerate_metrics`) carry a
    note saying so and why.
    """
    indices, s2 = read_table(indices_path), read_table(s2_path)
    degenerate = None
    if sobol_metrics_path is not None:
        degenerate = degenerate_metrics(
            read_table(sobol_metrics_path), list(dict.fromkeys(indices["metric"]))
        )
    flagged = flagged_cases(degenerate)
    render_template(
        "indices.html.j2",
        out_html,
        first=_html_table(indices, flagged),
        second=_html_table(s2, flagged),
        degenerate=bool(flagged),
        modal_fraction=DEGENERATE_MODAL_FRACTION,
    )
