"""The fleet figure: the total Sobol index ST of every parameter, one bar per vehicle."""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps

from qvm.plots import layout
from qvm.plots.sobol import DEGENERATE_FACE, degenerate_note, panel_note
from qvm.vehicle.parameters import PARAMETER_NAMES

__all__ = ["fleet_st_figure"]

GROUP_WIDTH = 0.8  # share of a parameter's slot on the x axis taken by its bars, one per vehicle


def _st_bars(ax, case, names, by="vehicle"):
    """ST with its confidence half-width of each member (column ``by``: vehicle, road), grouped by
    parameter; a member without rows leaves its slot empty."""
    x = np.arange(len(PARAMETER_NAMES))
    width = GROUP_WIDTH / len(names)
    colors = colormaps["tab10"].colors
    for k, name in enumerate(names):
        s = case[case[by] == name].set_index("parameter").reindex(list(PARAMETER_NAMES))
        offset = (k - (len(names) - 1) / 2) * width
        ax.bar(
            x + offset,
            s["ST"],
            width,
            yerr=s["ST_conf"],
            color=colors[k % len(colors)],
            capsize=2,
            label=name,
        )
    ax.set_xticks(x, PARAMETER_NAMES, fontsize=8)
    ax.axhline(0, color="black", lw=0.6)
    ax.grid(axis="y", alpha=0.3)


def fleet_st_figure(indices, path, *, tire, title, dpi=120, degenerate=None):
    """ST per parameter across the vehicles of a fleet, one tyre model: a row per metric, a
    column per speed, each row on its own y scale.

    Parameters
    ----------
    indices : DataFrame
        Columns ``vehicle``, ``tire``, ``speed_kmh`` [km/h], ``metric``, ``parameter``, ``ST`` and
        ``ST_conf`` [-] (:func:`qvm.stages.fleet.fleet_indices`); the rows of ``tire`` are drawn.
    tire : str
        The tyre model drawn.
    degenerate : dict of (str, str, float) to str, optional
        Reason by (tire, metric, speed [km/h]) of the cases degenerate for some vehicle: their
        panels are left empty, with the reason.
    """
    degenerate = degenerate or {}
    rows = indices[indices["tire"] == tire]
    names = list(dict.fromkeys(rows["vehicle"]))
    metrics = list(dict.fromkeys(rows["metric"]))
    speeds = sorted(rows["speed_kmh"].unique())
    fig, axes = layout.panels(
        len(metrics),
        len(speeds),
        panel=(3.4, 1.7),
        gap=(0.15, 0.35),
        margins=(1.0, 0.15, 0.8, 0.5 + 0.2 * len(names)),  # bottom: the legend, a line per vehicle
        sharey="row",
    )
    for r, metric in enumerate(metrics):
        for c, speed in enumerate(speeds):
            ax = axes[r, c]
            reason = degenerate.get((tire, metric, speed))
            if reason:
                ax.set_facecolor(DEGENERATE_FACE)
                panel_note(ax, degenerate_note(reason.split("; ")))
                ax.set_xticks(np.arange(len(PARAMETER_NAMES)), PARAMETER_NAMES, fontsize=8)
                ax.set_xlim(-0.6, len(PARAMETER_NAMES) - 0.4)  # as the bars of the other panels
            else:
                _st_bars(ax, rows[(rows["metric"] == metric) & (rows["speed_kmh"] == speed)], names)
            if r == 0:
                ax.set_title(f"{speed:g} km/h", fontsize=10, y=1.0)
            if c == 0:
                ax.set_ylabel(f"ST {metric}\n[-]", fontsize=8)
    handles, labels = next(
        ((h, lab) for h, lab in (ax.get_legend_handles_labels() for ax in axes.flat) if h), ([], [])
    )
    layout.bottom_legend(fig, handles, labels, ncol=1, fontsize=8)
    layout.suptitle(fig, f"{title}: total Sobol index ST by vehicle, {tire} tyre", fontsize=11)
    return layout.save(fig, path, dpi)
