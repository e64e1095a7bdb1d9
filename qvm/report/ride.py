"""What a person reads of the ride stage: ``ride/summary.md`` and the ride figures.

These functions only read the tables of :mod:`qvm.stages.ride` (and, for the comparison with the
bumps, the bump study's ``sobol/indices.parquet``). The summary is the Jinja2 template
``qvm/report/templates/ride_summary.md.j2`` filled from plain rows computed here; the figures are
drawn by :mod:`qvm.plots.ride`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import scipy.signal

from qvm.measures.columns import METRIC_DESCRIPTIONS, RIDE_METRIC_DESCRIPTIONS, STATIONARY_METRIC_NAMES
from qvm.measures.comfort import wk_magnitude
from qvm.measures.spectral import settling_time
from qvm.report.summary import render_template
from qvm.sensitivity.degenerate import degenerate_metrics
from qvm.store import read_table
from qvm.study.ride import (
    SOBOL_TIME_DOMAIN_EXTRA,
    TIME_DOMAIN_METRICS,
    ride_road,
    ride_settle,
    sobol_time_domain,
)
from qvm.vehicle.model import frequency_response, modes
from qvm.vehicle.parameters import load_vehicle

__all__ = [
    "BUMP_COUNTERPARTS",
    "TIE_TOLERANCE",
    "degenerate_cases",
    "road_psd",
    "write_ride_summary",
    "draw_ride_figures",
]

# the bump study's metrics that ask the same question as a ride metric (comfort, road holding, travel)
BUMP_COUNTERPARTS = {
    "rms_body_acc": ("rms_body_acc", "peak_body_acc"),
    "rms_weighted_body_acc": ("rms_body_acc", "peak_body_acc"),
    "rms_tire_force": ("peak_tire_force",),
    "dlc": ("peak_tire_force",),
    "rms_travel": ("max_travel",),
}
# indices of two classes this close are the same ranking (a class scales every RMS by one factor
# at one waviness, so their indices agree to rounding)
TIE_TOLERANCE = 1e-9
# two rankings by ST "differ" when the parameters with ST >= ST_FLOOR in either come in another
# order: a swap of two parameters that explain almost nothing is not a different ranking
ST_FLOOR = 0.05
# Welch estimate of a generated road: samples per shortest wavelength of the band, and segments
# long enough to hold WELCH_LOWEST_CYCLES periods of the longest wavelength
SAMPLES_PER_WAVELENGTH = 8
WELCH_LOWEST_CYCLES = 4
# frequencies of the transmissibility figure [Hz]
TRANSMISSIBILITY_BAND = (0.1, 60.0)


def _ranking(group: pd.DataFrame) -> str:
    order = group.sort_values("ST", ascending=False)
    return ", ".join(f"{p} {st:.2f}" for p, st in zip(order["parameter"], order["ST"], strict=True))


def _rankings(indices: pd.DataFrame) -> list[dict]:
    """Per metric and speed the ST ranking, the classes that share it listed together."""
    out = []
    for (metric, speed), group in indices.groupby(["metric", "speed_kmh"], sort=False):
        by_class = {road: g.set_index("parameter")["ST"] for road, g in group.groupby("road", sort=False)}
        first = next(iter(by_class.values()))
        same = all(
            np.allclose(st[first.index], first, rtol=0, atol=TIE_TOLERANCE) for st in by_class.values()
        )
        groups = [
            {"classes": list(by_class), "order": _ranking(group[group["road"] == next(iter(by_class))])}
        ]
        if not same:
            groups = [
                {"classes": [road], "order": _ranking(group[group["road"] == road])} for road in by_class
            ]
        out.append({"metric": metric, "speed_kmh": speed, "groups": groups})
    return out


def _bump_rankings(bump_indices: pd.DataFrame, metrics) -> list[dict]:
    """The bump study's ST ranking (linear tyre) of each ride metric's counterparts, per speed."""
    rows = []
    linear = bump_indices[bump_indices["tire"] == "linear"]
    for metric in metrics:
        for counterpart in BUMP_COUNTERPARTS[metric]:
            for speed, group in linear[linear["metric"] == counterpart].groupby("speed_kmh"):
                rows.append(
                    {
                        "metric": metric,
                        "bump_metric": counterpart,
                        "speed_kmh": speed,
                        "order": _ranking(group),
                    }
                )
    return rows


def _time_domain_rows(time_domain: pd.DataFrame, metrics) -> list[dict]:
    rows = []
    for record in time_domain.to_dict("records"):
        cells = []
        for metric in metrics:
            spectral = record[f"{metric}_spectral"]
            cells.append(
                {
                    "time": record[metric],
                    "spectral": spectral,
                    "change": 100 * (record[metric] / spectral - 1),
                    "sigma": 100 * record[f"{metric}_sigma"],
                }
            )
        rows.append({**record, "cells": cells})
    return rows


def _oat_rows(oat: pd.DataFrame, metrics) -> list[dict]:
    """Per class's first road and speed, each parameter's swing at its limits relative to the reference. [%]"""
    first = oat[oat["road"] == oat["road"].iloc[0]]
    rows = []
    for (speed, parameter), g in first.groupby(["speed_kmh", "parameter"], sort=False):
        levels = g.set_index("level")
        swing = [
            tuple(
                100 * (levels.loc[level, m] / levels.loc["reference", m] - 1) for level in ("lower", "upper")
            )
            for m in metrics
        ]
        rows.append({"speed_kmh": speed, "parameter": parameter, "swing": swing})
    return rows


def _stroke_rows(stroke, time_domain: pd.DataFrame, simulated: pd.DataFrame | None) -> list[dict]:
    """Per class, speed and tyre model: the share of the stroke the reference vehicle uses in the
    time domain, 3 RMS travel over the smaller of the two directions' travel (the linear model's
    stationary spectral value: a Gaussian travel passes it 0.27 % of the time), and, with the
    time-domain Sobol runs (``simulated``), the share of those runs that use the whole stroke [%]."""
    if stroke is None:
        return []
    rows = []
    for r in time_domain.to_dict("records"):
        row = {
            "road": r["road"],
            "speed_kmh": r["speed_kmh"],
            "tire": r["tire"],
            "used": 100 * float(stroke.used(r["max_compression"], r["max_extension"])),
            "three_sigma": 100 * 3 * r["rms_travel_spectral"] / min(stroke.compression, stroke.extension)
            if "rms_travel_spectral" in r
            else float("nan"),
            "runs": None,
        }
        if simulated is not None and not simulated.empty and "max_compression" in simulated:
            g = simulated[
                (simulated["road"] == r["road"])
                & (simulated["speed_kmh"] == r["speed_kmh"])
                & (simulated["tire"] == r["tire"])
            ]
            if len(g):
                row["runs"] = 100 * float((stroke.used(g["max_compression"], g["max_extension"]) >= 1).mean())
                row["n"] = len(g)
        rows.append(row)
    return rows


def _order(group: pd.DataFrame, keep) -> list[str]:
    """The parameters of ``keep`` by decreasing ST."""
    order = group.sort_values("ST", ascending=False, kind="stable")["parameter"]
    return [p for p in order if p in keep]


def degenerate_cases(time_domain_metrics: pd.DataFrame) -> dict:
    """Reason by (road, speed_kmh, tire, metric) of the time-domain Sobol cases whose
    :data:`qvm.study.ride.SOBOL_TIME_DOMAIN_EXTRA` metric is degenerate
    (:func:`qvm.sensitivity.degenerate.degenerate_metrics`: one value in most runs, e.g. never off the road)."""
    out = {}
    for road, frame in time_domain_metrics.groupby("road", sort=False):
        table = degenerate_metrics(frame, metrics=list(SOBOL_TIME_DOMAIN_EXTRA))
        for row in table[table["degenerate"]].itertuples():
            out[road, row.speed_kmh, row.tire, row.metric] = row.reason
    return out


def _misjudged(
    spectral: pd.DataFrame, simulated: pd.DataFrame, time_domain: pd.DataFrame, metrics
) -> list[dict]:
    """Per simulated tyre, class and speed: each metric's mean over the design, spectral (linear
    model) against simulated, with the reference vehicle's 1-sigma sampling error; the share of
    runs that leave the road and their mean time off it."""
    sigma = time_domain[time_domain["tire"] == "linear"].set_index(["road", "speed_kmh"])
    rows = []
    for (tire, speed, road), case in simulated.groupby(["tire", "speed_kmh", "road"], sort=False):
        linear = spectral[(spectral["road"] == road) & (spectral["speed_kmh"] == speed)]
        linear = linear[linear["sample"].isin(case["sample"])]
        cells = []
        for metric in metrics:
            a, b = linear[metric].mean(), case[metric].mean()
            key = (road, speed)
            s = sigma.loc[key, f"{metric}_sigma"] if key in sigma.index else float("nan")
            cells.append({"spectral": a, "time": b, "change": 100 * (b / a - 1), "sigma": 100 * s})
        off = case["contact_loss_s"].to_numpy()
        rows.append(
            {
                "tire": tire,
                "road": road,
                "speed_kmh": speed,
                "cells": cells,
                "lifted": 100 * np.mean(off > 0),
                "off_mean": float(off.mean()),
            }
        )
    return rows


def _compared(indices: pd.DataFrame, metrics, degenerate: dict) -> tuple[list[dict], list[dict]]:
    """The simulated tyre's ST ranking against the linear (spectral) one per metric, class and
    speed (the largest ST change and whether it exceeds the two half-widths combined), and the
    rankings of the metrics only the simulation has."""
    rows, extra = [], []
    linear = (
        indices[indices["tire"] == "linear"]
        .set_index(["road", "speed_kmh", "metric", "parameter"])
        .sort_index()
    )
    simulated = indices[indices["tire"] != "linear"]
    for (tire, road, speed, metric), group in simulated.groupby(
        ["tire", "road", "speed_kmh", "metric"], sort=False
    ):
        reason = degenerate.get((road, speed, tire, metric), "")
        if metric not in metrics:
            extra.append(
                {
                    "tire": tire,
                    "road": road,
                    "speed_kmh": speed,
                    "metric": metric,
                    "reason": reason,
                    "order": _ranking(group),
                }
            )
            continue
        base = linear.loc[(road, speed, metric)].reindex(group["parameter"])
        delta = group["ST"].to_numpy() - base["ST"].to_numpy()
        conf = np.hypot(group["ST_conf"].to_numpy(), base["ST_conf"].to_numpy())
        k = int(np.argmax(np.abs(delta)))
        keep = set(
            group["parameter"][(group["ST"].to_numpy() >= ST_FLOOR) | (base["ST"].to_numpy() >= ST_FLOOR)]
        )
        same = _order(group, keep) == _order(base.reset_index(), keep)
        rows.append(
            {
                "tire": tire,
                "road": road,
                "speed_kmh": speed,
                "metric": metric,
                "linear": _ranking(base.reset_index()),
                "simulated": _ranking(group),
                "same": same,
                "parameter": group["parameter"].iloc[k],
                "delta": float(delta[k]),
                "conf": float(conf[k]),
                "beyond": bool(abs(delta[k]) > conf[k]),
            }
        )
    return rows, extra


def _never_off(indices: pd.DataFrame, simulated: pd.DataFrame, metrics) -> dict | None:
    """The check on the (class, speed) cases where no run leaves the road: there the lift-off
    tyre is the linear one, so its time-domain indices and the spectral ones estimate the same
    thing by independent routes: how many S1 and ST differ by more than the two half-widths
    combined, and the largest difference with its combined half-width."""
    off = simulated.groupby(["tire", "road", "speed_kmh"], sort=False)["contact_loss_s"].max()
    cases = [key for key, value in off.items() if value == 0]
    if not cases:
        return None
    linear = (
        indices[indices["tire"] == "linear"]
        .set_index(["road", "speed_kmh", "metric", "parameter"])
        .sort_index()
    )
    worst = {"delta": -1.0}
    beyond = total = 0
    for tire, road, speed in cases:
        for metric in metrics:
            group = indices[
                (indices["tire"] == tire)
                & (indices["road"] == road)
                & (indices["speed_kmh"] == speed)
                & (indices["metric"] == metric)
            ]
            base = linear.loc[(road, speed, metric)].reindex(group["parameter"])
            for key in ("S1", "ST"):
                delta = np.abs(group[key].to_numpy() - base[key].to_numpy())
                conf = np.hypot(group[f"{key}_conf"].to_numpy(), base[f"{key}_conf"].to_numpy())
                beyond += int(np.sum(delta > conf))
                total += delta.size
                k = int(np.argmax(delta))
                if delta[k] > worst["delta"]:
                    worst = {
                        "delta": float(delta[k]),
                        "conf": float(conf[k]),
                        "index": key,
                        "where": f"{metric}, {group['parameter'].iloc[k]}, class {road} at {speed:g} km/h",
                    }
    return {
        "cases": [f"{road} {speed:g} km/h" for _, road, speed in cases],
        "beyond": beyond,
        "total": total,
        "worst": worst,
    }


def _sobol_time_domain_context(spec, ride, indices, spectral, simulated, time_domain) -> dict | None:
    if simulated is None or simulated.empty:
        return None
    metrics = list(ride["metrics"])
    std = sobol_time_domain(ride)
    degenerate = degenerate_cases(simulated)
    rows, extra = _compared(indices, metrics, degenerate)
    return {
        "n_base": std["n_base"],
        "n_samples": std["n_samples"],
        "duration": std["duration"],
        "settle": ride_settle(spec, ride),
        "tires": sorted(set(simulated["tire"])),
        "misjudged": _misjudged(spectral, simulated, time_domain, metrics),
        "rankings": rows,
        "differs": [row for row in rows if not row["same"]],
        "extra": extra,
        "check": _never_off(indices, simulated, metrics),
    }


def write_ride_summary(
    vehicle_path,
    reference_path,
    oat_path,
    indices_path,
    time_domain_path,
    bump_indices_path,
    ride,
    out_path,
    metrics_path=None,
    time_domain_metrics_path=None,
    dt=None,
):
    """Write ``ride/summary.md``: the reference vehicle per class and speed with its comfort
    label, the one-at-a-time swings, the time-domain comparison, the ST rankings next to the bump
    study's, the lift-off tyre's time-domain Sobol indices against the linear ones (with
    ``metrics_path`` and ``time_domain_metrics_path``), and which metrics are stationary."""
    spec = load_vehicle(vehicle_path)
    metrics = list(ride["metrics"])
    indices = read_table(indices_path)
    simulated = read_table(time_domain_metrics_path) if time_domain_metrics_path else None
    sobol_td = _sobol_time_domain_context(
        spec,
        ride,
        indices,
        read_table(metrics_path) if metrics_path else None,
        simulated,
        read_table(time_domain_path),
    )
    descriptions = {**METRIC_DESCRIPTIONS, **RIDE_METRIC_DESCRIPTIONS}
    time_domain = read_table(time_domain_path)
    context = dict(
        stroke=spec.stroke,
        stroke_rows=_stroke_rows(spec.stroke, time_domain, simulated),
        name=spec.name,
        ride=ride,
        settle=float(settling_time(spec.parameters)[0]),
        reference=read_table(reference_path).to_dict("records"),
        oat=_oat_rows(read_table(oat_path), metrics),
        oat_road=read_table(oat_path)["road"].iloc[0],
        metrics=metrics,
        time_domain=_time_domain_rows(time_domain, metrics),
        rankings=_rankings(indices[indices["tire"] == "linear"]),
        st_floor=ST_FLOOR,
        sobol_td=sobol_td,
        dt=dt,
        bump=_bump_rankings(read_table(bump_indices_path), metrics),
        stationary=[(m, descriptions[m]) for m in TIME_DOMAIN_METRICS if m in STATIONARY_METRIC_NAMES],
        transient=[(m, descriptions[m]) for m in TIME_DOMAIN_METRICS if m not in STATIONARY_METRIC_NAMES],
    )
    render_template("ride_summary.md.j2", out_path, **context)


def road_psd(road):
    """Welch estimate of a generated road's one-sided displacement PSD.

    Returns
    -------
    n : ndarray
        Spatial frequency. [cycles/m]
    psd : ndarray
        G_d(n). [m^3]
    """
    lo, hi = road.spectrum.band
    dx = 1 / (SAMPLES_PER_WAVELENGTH * hi)
    x = np.arange(0.0, road.length, dx)
    segment = min(x.size, 1 << int(np.ceil(np.log2(WELCH_LOWEST_CYCLES / (lo * dx)))))
    return scipy.signal.welch(road.height_at(x), fs=1 / dx, nperseg=segment)


def draw_ride_figures(
    vehicle_path,
    reference_path,
    time_domain_path,
    indices_path,
    ride,
    out: dict,
    dpi=120,
    time_domain_metrics_path=None,
):
    """The four ride figures; ``out`` maps road_psd, transmissibility, comfort, sobol to paths.

    With ``time_domain_metrics_path`` (``ride/metrics_time_domain.parquet``) the Sobol figure
    greys the time-domain cases whose metric is degenerate (:func:`degenerate_cases`)."""
    from qvm.plots import ride as plots  # matplotlib: imported by the figure job only

    spec = load_vehicle(vehicle_path)
    td = ride["time_domain"]
    plots.road_psd_figure(
        {road_class: road_psd(ride_road(ride, road_class)) for road_class in ride["classes"]},
        band=ride["band"],
        waviness=ride["waviness"],
        path=out["road_psd"],
        title=f"Generated ISO 8608 roads ({td['road_length']:g} m, seed {td['seed']}): Welch PSD "
        "against the class bands",
        dpi=dpi,
    )
    f = np.geomspace(*TRANSMISSIBILITY_BAND, 800)
    h = np.abs(frequency_response(spec.parameters, 2 * np.pi * f, ("a_s", "f_tire", "travel"))[0])
    plots.transmissibility_figure(
        f,
        {"a_s": h[:, 0], "f_tire": h[:, 1], "travel": h[:, 2]},
        wk_magnitude(f),
        tuple(modes(spec.parameters).natural_frequency_hz[0]),
        path=out["transmissibility"],
        title=f"{spec.name}: transmissibility per metre of road height (linear model)",
        dpi=dpi,
    )
    plots.comfort_figure(
        read_table(reference_path),
        read_table(time_domain_path),
        path=out["comfort"],
        title=f"{spec.name}: ride comfort on ISO 8608 roads (ISO 2631-1 Annex C bands)",
        dpi=dpi,
    )
    indices = read_table(indices_path)
    simulated = read_table(time_domain_metrics_path) if time_domain_metrics_path else None
    title = f"{spec.name}: Sobol indices of the ride metrics; linear tyre: spectral, N = {ride['n_base']}"
    if simulated is not None and not simulated.empty:
        std = sobol_time_domain(ride)
        title += f"; lift-off tyre: time domain, N = {std['n_base']}, {std['duration']:g} s per run"
    plots.ride_sobol_figure(
        indices,
        path=out["sobol"],
        title=title,
        degenerate=degenerate_cases(simulated) if simulated is not None else {},
        dpi=dpi,
    )
