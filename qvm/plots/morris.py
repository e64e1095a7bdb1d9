"""Morris screening: mu* against sigma of the elementary effects, one panel a metric.

Far right: a parameter with large effects; high: effects that change over the design
(nonlinearity or interactions). The rays sigma / mu* = 0.1, 0.5 and 1 (Garcia Sanchez et al.
2014) separate almost linear, monotonic and nonlinear or interacting effects.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.lines import Line2D
from matplotlib.ticker import NullFormatter

from qvm.measures.columns import ALL_METRIC_UNITS
from qvm.plots import layout
from qvm.vehicle.parameters import PARAMETER_NAMES

__all__ = ["RAYS", "morris_figure"]

RAYS = (0.1, 0.5, 1.0)  # sigma / mu* of the reference rays
MARKERS = ("o", "s", "^", "D", "v", "P", "X")  # one per speed, in ascending order
LOG_SPAN = 10.0  # log axes when the positive mu* of a panel span more than this factor


def _rays(ax):
    """Dashed rays sigma = ratio mu* across the panel, each labelled inside it, near its upper end."""
    (x0, x1), (_, y1) = ax.get_xlim(), ax.get_ylim()
    log = ax.get_xscale() == "log"
    for ratio in RAYS:
        start = x0 if log else 0.0
        ax.plot([start, x1], [ratio * start, ratio * x1], color="0.6", lw=0.7, ls="--", zorder=1)
        end = min(x1, y1 / ratio)  # where the ray leaves the panel
        x = end / 1.15 if log else 0.97 * end
        ax.text(
            x, ratio * x, f"σ/μ* = {ratio:g}", fontsize=6, color="0.45", ha="right", va="bottom", zorder=1
        )
    ax.set_xlim(x0, x1)
    ax.set_ylim(top=y1)


def _panel(ax, rows, speeds, colors):
    """The points of one metric; returns False when every mu* is 0 (nothing to draw)."""
    if not (rows["mu_star"] > 0).any():
        ax.text(0.5, 0.5, "no effect: the metric does not\nchange over the design", ha="center", va="center",
                transform=ax.transAxes, fontsize=7.5, color="0.25")  # fmt: skip
        ax.set_xticks([])
        ax.set_yticks([])
        return False
    for speed, marker in zip(speeds, MARKERS, strict=False):
        case = rows[rows["speed_kmh"] == speed]
        ax.errorbar(
            case["mu_star"],
            case["sigma"],
            xerr=case["mu_star_conf"],
            fmt="none",
            ecolor=[colors[p] for p in case["parameter"]],
            elinewidth=0.6,
            zorder=2,
        )
        ax.scatter(
            case["mu_star"],
            case["sigma"],
            c=[colors[p] for p in case["parameter"]],
            marker=marker,
            s=22,
            edgecolors="black",
            linewidths=0.4,
            zorder=3,
        )
    fastest = rows[rows["speed_kmh"] == speeds[-1]]
    for row in fastest.itertuples():  # each parameter named once, at its point of the fastest speed
        ax.annotate(row.parameter, (row.mu_star, row.sigma), xytext=(4, 3), textcoords="offset points",
                    fontsize=7, color=colors[row.parameter])  # fmt: skip
    positive = rows.loc[rows["mu_star"] > 0, "mu_star"]
    top = 1.25 * (rows["mu_star"] + rows["mu_star_conf"]).max()
    if positive.max() / positive.min() > LOG_SPAN and (rows.loc[rows["mu_star"] > 0, "sigma"] > 0).all():
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):  # decades labelled, the minor ticks not (their labels collide)
            axis.set_minor_formatter(NullFormatter())
        ax.set_xlim(positive.min() / 2, top)
        ax.set_ylim(rows.loc[rows["sigma"] > 0, "sigma"].min() / 2, 1.25 * max(rows["sigma"].max(), top))
    else:
        ax.set_xlim(0, top)
        ax.set_ylim(0, 1.25 * max(rows["sigma"].max(), RAYS[-1] * top * 0.5))
    _rays(ax)
    ax.grid(alpha=0.3, which="major")
    return True


def morris_figure(table, path, *, title, dpi=120):
    """mu* (with its bootstrap half-width) against sigma per metric, for one tyre model.

    Parameters
    ----------
    table : DataFrame
        ``screening/morris.parquet`` rows of one tyre model: ``speed_kmh`` [km/h], ``metric``,
        ``parameter``, ``mu_star``, ``mu_star_conf``, ``sigma`` [the metric's unit].
    path : path-like
        The PNG written.
    """
    metrics = list(dict.fromkeys(table["metric"]))
    speeds = sorted(table["speed_kmh"].unique())
    if len(speeds) > len(MARKERS):
        raise ValueError(f"the figure has {len(MARKERS)} speed markers; got {len(speeds)} speeds")
    colors = dict(zip(PARAMETER_NAMES, colormaps["tab10"](np.arange(len(PARAMETER_NAMES))), strict=True))
    ncols = min(3, len(metrics))
    nrows = -(-len(metrics) // ncols)
    fig, axes = layout.panels(
        nrows, ncols, panel=(3.3, 2.6), gap=(0.75, 0.8), margins=(0.75, 0.2, 0.65, 0.95)
    )
    for ax, metric in zip(axes.flat, metrics, strict=False):
        _panel(ax, table[table["metric"] == metric], speeds, colors)
        unit = ALL_METRIC_UNITS[metric]
        ax.set_title(metric, fontsize=8.5)
        ax.set_xlabel(f"μ* [{unit}]", fontsize=7.5)
        ax.set_ylabel(f"σ [{unit}]", fontsize=7.5)
        ax.tick_params(labelsize=6.5)
    for ax in axes.flat[len(metrics) :]:
        ax.set_visible(False)
    handles = [Line2D([], [], ls="none", marker="o", color=colors[p], label=p) for p in PARAMETER_NAMES]
    handles += [
        Line2D([], [], ls="none", marker=m, color="0.4", mec="black", mew=0.4, label=f"{s:g} km/h")
        for s, m in zip(speeds, MARKERS, strict=False)
    ]
    layout.bottom_legend(fig, handles, [h.get_label() for h in handles], ncol=len(handles), fontsize=7.5,
                         frameon=False)  # fmt: skip
    layout.suptitle(fig, f"{title}: mean absolute elementary effect μ* against their spread σ", fontsize=9.5)
    return layout.save(fig, path, dpi)
