"""What a person reads of a study: the summary, the index tables and the figures.

These stages only read the tables that :mod:`qvm.study` wrote. The summary (Markdown) and the
index tables (HTML) are Jinja2 templates under ``qvm/templates/`` (Jinja2 ships with Snakemake)
filled from plain rows computed here, so the layout lives in the template and the numbers in
code; the figures are drawn by :mod:`qvm.plots`.
"""

from __future__ import annotations

import functools

import jinja2
import pandas as pd

from .columns import METRIC_UNITS
from .model import modes
from .parameters import load_vehicle
from .store import atomic_path, read_table

__all__ = [
    "CI_FLAG",
    "write_summary",
    "write_index_tables",
    "draw_verification_figures",
    "draw_speed_figures",
    "draw_oat_figures",
    "draw_sobol_figures",
]

CI_FLAG = 0.05  # an index whose interval half-width exceeds this is flagged as not converged
SIDE_BY_SIDE = ("peak_body_acc", "peak_tire_force", "contact_loss_s")  # metrics per tyre model


@functools.cache
def _templates() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.PackageLoader("qvm", "templates"),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,  # Markdown, and HTML tables that pandas has already escaped
    )


def _render(template: str, out_path, **context):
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
    columns = [(metric, tire) for metric in SIDE_BY_SIDE for tire in tires]
    return {
        "columns": columns,
        "rows": [(speed, pivot.loc[speed, columns].tolist()) for speed in pivot.index],
    }


def _liftoff_rows(sobol_metrics: pd.DataFrame) -> list[dict]:
    """Share of the Sobol runs whose tyre leaves the road, and for how long, per tyre and speed."""
    rows = []
    for (tire, speed), g in sobol_metrics.groupby(["tire", "speed_kmh"]):
        off = g["contact_loss_s"]
        rows.append(
            {
                "tire": tire,
                "speed_kmh": speed,
                "percent": (off > 0).mean() * 100,
                "runs": len(g),
                "mean": off.mean(),
                "max": off.max(),
            }
        )
    return rows


def _rankings(indices: pd.DataFrame) -> list[dict]:
    """Per metric, the parameters of each (tyre, speed) by descending ST (empty: undefined)."""
    out = []
    for metric, group in indices.groupby("metric", sort=False):
        cases = []
        for (tire, speed), g in group.groupby(["tire", "speed_kmh"], sort=False):
            order = [] if g["ST"].isna().all() else g.sort_values("ST", ascending=False).to_dict("records")
            cases.append({"tire": tire, "speed_kmh": speed, "order": order})
        out.append({"name": metric, "unit": METRIC_UNITS[metric], "cases": cases})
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


def _convergence(conv: pd.DataFrame) -> dict:
    """Largest change of ST from N/2 to N and widest ST interval at N, per (tyre, metric, speed)."""
    n_full = conv["n_base"].max()
    rows = []
    for (tire, metric, speed), g in conv.groupby(["tire", "metric", "speed_kmh"], sort=False):
        full = g[g["n_base"] == n_full].set_index("parameter")
        half = g[g["n_base"] == n_full // 2].set_index("parameter")
        if full["ST"].isna().all():
            continue
        change = (full["ST"] - half["ST"]).abs().max() if not half.empty else float("nan")
        width = full["ST_conf"].max()
        rows.append(
            {
                "tire": tire,
                "metric": metric,
                "speed_kmh": speed,
                "change": change,
                "width": width,
                "flagged": width > CI_FLAG or change > CI_FLAG,
            }
        )
    return {"n_base": n_full, "rows": rows}


def write_summary(
    vehicle_path,
    metrics_path,
    indices_path,
    out_path,
    sobol_metrics_path=None,
    convergence_path=None,
):
    """A short human-readable summary of the study (Markdown, ``templates/summary.md.j2``).

    The reference vehicle and its modes; the speeds stage per tyre model with ratios to the
    slowest speed; the tyre models side by side; how often the tyre leaves the road across the
    Sobol design; the parameter ranking by ST and how it changes between tyre models; and the
    convergence diagnostics, with the indices whose interval is wider than :data:`CI_FLAG`.
    """
    spec = load_vehicle(vehicle_path)
    metrics = read_table(metrics_path)
    indices = read_table(indices_path)
    m = modes(spec.parameters)
    speeds_all = metrics[metrics["case"] == "speeds"]
    tires = list(dict.fromkeys(speeds_all["tire"]))
    rankings = _rankings(indices)
    _render(
        "summary.md.j2",
        out_path,
        name=spec.name,
        parameters=spec.parameters.as_dict(),
        modes=[
            {"name": name, "hz": m.natural_frequency_hz[0, k], "zeta": m.damping_ratio[0, k]}
            for k, name in enumerate(("body", "wheel"))
        ],
        speed_tables=_speed_tables(speeds_all, tires),
        side_by_side=_side_by_side(speeds_all, tires),
        liftoff=_liftoff_rows(read_table(sobol_metrics_path)) if sobol_metrics_path is not None else [],
        rankings=rankings,
        changes=_ranking_changes(rankings, list(dict.fromkeys(indices["tire"]))),
        convergence=_convergence(read_table(convergence_path)) if convergence_path is not None else None,
        wide=indices[(indices["S1_conf"] > CI_FLAG) | (indices["ST_conf"] > CI_FLAG)].to_dict("records"),
        ci_flag=CI_FLAG,
    )


def write_index_tables(indices_path, s2_path, out_html):
    """The index tables as one HTML page for the report (``templates/indices.html.j2``)."""

    def table(path):
        return read_table(path).to_html(index=False, float_format=lambda v: f"{v:.4f}")

    _render("indices.html.j2", out_html, first=table(indices_path), second=table(s2_path))


# --- figures ------------------------------------------------------------------------------
# matplotlib is imported by the jobs that draw only (qvm.plots)


def draw_verification_figures(series_path, fig05, fig06, dpi=120):
    """Figs 5-6: displacements and velocities of the verification stage."""
    from . import plots

    series = read_table(series_path)
    title = "Verification on z_r = 0.1 sin(2t): exact solution vs Runge-Kutta"
    plots.verification_figure(series, ["z_s", "z_u"], fig05, title=f"Fig. 5 — {title}", dpi=dpi)
    plots.verification_figure(series, ["v_s", "v_u"], fig06, title=f"Fig. 6 — {title}", dpi=dpi)


def draw_speed_figures(vehicle_path, series_paths: dict, out: dict, dpi=120):
    """Figs 8-11 (linear tyre) and the tyre-model overlay from the speeds stage.

    ``series_paths`` by speed; ``out`` by figure key (fig08 ... fig11, tire_models).
    """
    from . import plots
    from .model import static_tire_load

    spec = load_vehicle(vehicle_path)
    tables = {float(speed): read_table(path) for speed, path in series_paths.items()}
    frames = {speed: table[table["tire"] == "linear"] for speed, table in tables.items()}
    plots.tire_models_figure(tables, out["tire_models"], dpi=dpi)
    plots.speeds_figure(
        frames, "z_r", out["fig08"], title="Fig. 8 — double cosine road bumps seen at each speed", dpi=dpi
    )
    plots.speeds_figure(frames, "a_s", out["fig09"], title="Fig. 9 — vertical body acceleration", dpi=dpi)
    plots.speeds_figure(
        frames,
        "f_z",
        out["fig10"],
        title="Fig. 10 — total vertical tyre force (linear tyre model)",
        dpi=dpi,
        static_load=float(static_tire_load(spec.parameters)[0]),
    )
    plots.speeds_figure(frames, "travel", out["fig11"], title="Fig. 11 — suspension travel", dpi=dpi)


def draw_oat_figures(series_path, speed_kmh, out: dict, dpi=120):
    """Figs 12-14: the one-at-a-time runs of Table 3."""
    from . import plots

    series = read_table(series_path)
    suffix = f"one parameter at a time over Table 3, {speed_kmh:g} km/h"
    plots.oat_figure(series, "a_s", out["fig12"], title=f"Fig. 12 — body acceleration, {suffix}", dpi=dpi)
    plots.oat_figure(series, "f_z", out["fig13"], title=f"Fig. 13 — total tyre force, {suffix}", dpi=dpi)
    plots.oat_figure(series, "travel", out["fig14"], title=f"Fig. 14 — suspension travel, {suffix}", dpi=dpi)


def draw_sobol_figures(
    indices_path, s2_path, convergence_path, tire, out: dict, dpi=120, title="Sobol indices"
):
    """S1/ST bars, S2 heat maps and convergence of one tyre model."""
    from . import plots

    def rows(path):
        return read_table(path, filters=[("tire", "==", tire)])

    title = f"{title}, {tire} tyre"
    plots.sobol_indices_figure(rows(indices_path), out["indices"], title=title, dpi=dpi)
    plots.sobol_s2_figure(rows(s2_path), out["s2"], title=title, dpi=dpi)
    plots.sobol_convergence_figure(rows(convergence_path), out["convergence"], title=title, dpi=dpi)
