"""What a person reads of the ride stage: ``ride/summary.md`` and the ride figures.

These functions only read the tables of :mod:`qvm.ride_study` (and, for the comparison with the
bumps, the bump study's ``sobol/indices.parquet``). The summary is the Jinja2 template
``qvm/templates/ride_summary.md.j2`` filled from plain rows computed here; the figures are
drawn by :mod:`qvm.plots.ride`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import scipy.signal

from .columns import METRIC_DESCRIPTIONS, RIDE_METRIC_DESCRIPTIONS, STATIONARY_METRIC_NAMES
from .comfort import wk_magnitude
from .model import frequency_response, modes
from .parameters import load_vehicle
from .report import render_template
from .ride_study import TIME_DOMAIN_METRICS, ride_road
from .spectral import settling_time
from .store import read_table

__all__ = ["BUMP_COUNTERPARTS", "TIE_TOLERANCE", "road_psd", "write_ride_summary", "draw_ride_figures"]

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


def write_ride_summary(
    vehicle_path, reference_path, oat_path, indices_path, time_domain_path, bump_indices_path, ride, out_path
):
    """Write ``ride/summary.md``: the reference vehicle per class and speed with its comfort
    label, the one-at-a-time swings, the time-domain comparison, the ST rankings next to the bump
    study's, and which metrics are stationary."""
    spec = load_vehicle(vehicle_path)
    metrics = list(ride["metrics"])
    indices = read_table(indices_path)
    descriptions = {**METRIC_DESCRIPTIONS, **RIDE_METRIC_DESCRIPTIONS}
    context = dict(
        name=spec.name,
        ride=ride,
        settle=float(settling_time(spec.parameters)[0]),
        reference=read_table(reference_path).to_dict("records"),
        oat=_oat_rows(read_table(oat_path), metrics),
        oat_road=read_table(oat_path)["road"].iloc[0],
        metrics=metrics,
        time_domain=_time_domain_rows(read_table(time_domain_path), metrics),
        rankings=_rankings(indices),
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


def draw_ride_figures(vehicle_path, reference_path, time_domain_path, indices_path, ride, out: dict, dpi=120):
    """The four ride figures; ``out`` maps road_psd, transmissibility, comfort, sobol to paths."""
    from .plots import ride as plots  # matplotlib: imported by the figure job only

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
    plots.ride_sobol_figure(
        read_table(indices_path),
        path=out["sobol"],
        title=f"{spec.name}: Sobol indices of the ride metrics (spectral, N = {ride['n_base']})",
        dpi=dpi,
    )
