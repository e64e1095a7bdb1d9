"""The figure stages of a study: read the tables :mod:`qvm.stages.paper` wrote, draw with :mod:`qvm.plots`.

matplotlib is imported by the jobs that draw only, inside each function.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qvm import plots
from qvm.measures.columns import PAPER_TYRE
from qvm.sensitivity.degenerate import degenerate_metrics, flagged_cases
from qvm.store import read_table
from qvm.vehicle.model import static_tire_load
from qvm.vehicle.parameters import load_vehicle

__all__ = [
    "draw_verification_figures",
    "draw_speed_figures",
    "draw_oat_figures",
    "draw_sobol_figures",
    "draw_time_index_figure",
    "draw_morris_figures",
]


def draw_verification_figures(series_path, fig05, fig06, dpi=120, amplitude=0.1, omega=2.0):
    """Figs 5-6: displacements and velocities of the verification stage, on the sine input
    z_r = ``amplitude`` [m] sin(``omega`` [rad/s] t)."""

    series = read_table(series_path)
    title = (
        f"Verification on z_r = {amplitude:g} sin({omega:g} t): exact solution vs Runge-Kutta {PAPER_TYRE}"
    )
    plots.verification_figure(series, ["z_s", "z_u"], fig05, title=f"Fig. 5 — {title}", dpi=dpi)
    plots.verification_figure(series, ["v_s", "v_u"], fig06, title=f"Fig. 6 — {title}", dpi=dpi)


def draw_speed_figures(vehicle_path, series_paths: dict, out: dict, dpi=120, road=None):
    """Figs 8-11 (linear tyre) and the tyre-model overlay from the speeds stage.

    ``series_paths`` by speed; ``out`` by figure key (fig08 ... fig11, tire_models); ``road`` the
    road in words for Fig. 8's title (:func:`qvm.road.road_label`), None for the paper's bumps.
    """

    spec = load_vehicle(vehicle_path)
    tables = {float(speed): read_table(path) for speed, path in series_paths.items()}
    frames = {speed: table[table["tire"] == "linear"] for speed, table in tables.items()}
    plots.tire_models_figure(tables, out["tire_models"], dpi=dpi)
    tyre = PAPER_TYRE
    plots.speeds_figure(
        frames,
        "z_r",
        out["fig08"],
        title=f"Fig. 8 — {road or 'double cosine road bumps'} seen at each speed",
        dpi=dpi,
    )
    plots.speeds_figure(
        frames, "a_s", out["fig09"], title=f"Fig. 9 — vertical body acceleration {tyre}", dpi=dpi
    )
    plots.speeds_figure(
        frames,
        "f_z",
        out["fig10"],
        title=f"Fig. 10 — total vertical tyre force {tyre}",
        dpi=dpi,
        static_load=float(static_tire_load(spec.parameters)[0]),
    )
    plots.speeds_figure(frames, "travel", out["fig11"], title=f"Fig. 11 — suspension travel {tyre}", dpi=dpi)


def draw_oat_figures(series_path, speeds_kmh, out: dict, dpi=120):
    """Figs 12-14: the one-at-a-time runs of Table 3, at each speed of ``speeds_kmh`` [km/h].

    ``out`` maps "fig12", "fig13", "fig14" to one path each per speed, in the order of
    ``speeds_kmh`` (a single path and a single speed are taken as lists of one).
    """

    series = read_table(series_path)
    speeds = [float(v) for v in np.atleast_1d(speeds_kmh)]
    paths = {key: [value] if isinstance(value, (str, Path)) else list(value) for key, value in out.items()}
    for key, value in paths.items():
        if len(value) != len(speeds):
            raise ValueError(
                f"draw_oat_figures: {len(value)} paths for {key}; expected one per speed, {len(speeds)}"
            )
    for k, speed in enumerate(speeds):
        runs = series[series["speed_kmh"] == speed]
        if runs.empty:
            raise ValueError(
                f"{series_path}: no one-at-a-time runs at {speed:g} km/h; expected oat.speed_kmh's runs"
            )
        suffix = f"one parameter at a time over Table 3, {speed:g} km/h {PAPER_TYRE}"
        for key, channel, what in (
            ("fig12", "a_s", "Fig. 12 — body acceleration"),
            ("fig13", "f_z", "Fig. 13 — total tyre force"),
            ("fig14", "travel", "Fig. 14 — suspension travel"),
        ):
            plots.oat_figure(runs, channel, paths[key][k], title=f"{what}, {suffix}", dpi=dpi)


def draw_sobol_figures(
    indices_path,
    s2_path,
    convergence_path,
    tire,
    out: dict,
    dpi=120,
    title="Sobol indices",
    sobol_metrics_path=None,
):
    """S1/ST bars, S2 heat maps and convergence of one tyre model; with ``sobol_metrics_path``,
    the degenerate cases (:func:`degenerate_metrics`) are left out and marked."""

    def rows(path):
        return read_table(path, filters=[("tire", "==", tire)])

    indices = rows(indices_path)
    degenerate = {}
    if sobol_metrics_path is not None:
        flagged = degenerate_metrics(rows(sobol_metrics_path), list(dict.fromkeys(indices["metric"])))
        degenerate = {(m, v): reason for (_, m, v), reason in flagged_cases(flagged).items()}
    title = f"{title}, {tire} tyre"
    style = dict(title=title, dpi=dpi, degenerate=degenerate)
    plots.sobol_indices_figure(indices, out["indices"], **style)
    plots.sobol_s2_figure(rows(s2_path), out["s2"], **style)
    plots.sobol_convergence_figure(rows(convergence_path), out["convergence"], **style)


def draw_time_index_figure(time_path, variance_path, road: dict, tire, out, dpi=120, title="Sobol indices"):
    """S1(t) stacked under V(t) for every channel and speed of one tyre model, the bumps of the
    study's ``road`` config marked (:func:`qvm.plots.time_indices.time_indices_figure`)."""
    from qvm.plots.time_indices import time_indices_figure  # matplotlib: only the job that draws this figure

    rows = [("tire", "==", tire)]
    bumps = [(b["start"], b["start"] + b["length"]) for b in road.get("bumps", ())]  # none on a random road
    indices, variance = read_table(time_path, filters=rows), read_table(variance_path, filters=rows)
    time_indices_figure(indices, variance, bumps, out, title=f"{title}, {tire} tyre", dpi=dpi)


def draw_morris_figures(morris_path, tire, out_path, *, title="Morris screening", dpi=120):
    """mu* against sigma per metric for one tyre model (:func:`qvm.plots.morris.morris_figure`)."""
    from qvm.plots.morris import morris_figure  # matplotlib: only the job that draws this figure

    table = read_table(morris_path, filters=[("tire", "==", tire)])
    morris_figure(table, out_path, title=f"{title}, {tire} tyre", dpi=dpi)
