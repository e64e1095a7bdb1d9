"""The Sobol index figures: S1 and ST bars, S2 heat maps, convergence in N, ST of two runs.

The first three draw their many bars, error bars, grid lines and cell labels with the collections
of :mod:`qvm.plots.artists` rather than one matplotlib artist each.

Every figure takes ``degenerate``: the cases whose metric is degenerate over the design
(:func:`qvm.sensitivity.degenerate.degenerate_metrics`) with the reason, as text. Their indices are noise; they are
not drawn, take no part in any scale, and their panel says "degenerate" and why.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.collections import LineCollection
from matplotlib.container import ErrorbarContainer
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import FixedLocator, MaxNLocator

from qvm.measures.columns import ALL_METRIC_UNITS as METRIC_UNITS  # core and ride metrics
from qvm.plots import layout
from qvm.plots.artists import bars, cell_labels, error_bar_segments, grid_lines
from qvm.vehicle.parameters import PARAMETER_NAMES

__all__ = [
    "sobol_indices_figure",
    "sobol_s2_figure",
    "sobol_convergence_figure",
    "st_comparison_figure",
    "panel_note",
    "degenerate_note",
]

DEGENERATE_FACE = "0.93"  # background of a panel whose metric is degenerate: light grey
NOTE_HEADROOM = 0.3  # share of a bar panel's height kept free above the bars for its note


def factors(*columns) -> list[str]:
    """The factors of index tables' parameter columns: the parameters in their order, or with the
    vehicle file's groups the groups (and ungrouped parameters) in the order of the table."""
    found = list(dict.fromkeys(name for column in columns for name in column))
    if set(found) <= set(PARAMETER_NAMES):
        return [name for name in PARAMETER_NAMES if name in found]
    return found


def panel_note(ax, text, *, y=0.5, va="center"):
    """A note in a panel, in axes coordinates, centred horizontally."""
    ax.text(0.5, y, text, ha="center", va=va, transform=ax.transAxes, fontsize=7.5, color="0.25")


def degenerate_note(reasons: list[str]) -> str:
    return "degenerate, not drawn:\n" + "\n".join(reasons)


def sobol_indices_figure(indices, path, *, title, dpi=120, degenerate=None):
    """S1 (filled) and ST (hatched) with confidence intervals, per metric, grouped by speed.

    Parameters
    ----------
    degenerate : dict of (str, float) to str, optional
        Reason by (metric, speed [km/h]) of the degenerate cases: their bars are left out.
    """
    degenerate = degenerate or {}
    metrics = list(dict.fromkeys(indices["metric"]))
    speeds = sorted(indices["speed_kmh"].unique())
    ncols = 2
    nrows = -(-len(metrics) // ncols)
    panel_width = 5.2  # [in]
    fig, axes = layout.panels(
        nrows, ncols, panel=(panel_width, 2.55), gap=(0.8, 0.6), margins=(0.8, 0.15, 0.8, 0.75)
    )
    names = factors(indices["parameter"])
    x = np.arange(len(names))
    width = 0.8 / (2 * len(speeds))
    colors = colormaps["viridis"](np.linspace(0, 0.85, len(speeds)))
    # What ax.bar(..., yerr=..., capsize=2) draws, for all bars of a kind in a panel as one
    # collection of bars and one of error bars (qvm.artists), with the limits set from the data:
    # 180 bar patches and their error bars, each an artist of its own, took most of the time.
    left = np.concatenate([x + (2 * i - len(speeds)) * width for i in range(len(speeds))])
    bar_colors = np.repeat(colors, len(names), axis=0)
    span = (left[0], left[-1] + 2 * width)  # the bars of all speeds, S1 and ST
    xlim = (span[0] - 0.05 * (span[1] - span[0]), span[1] + 0.05 * (span[1] - span[0]))
    cap = 2 * (xlim[1] - xlim[0]) / (72 * panel_width)  # half a cap, 2 pt [x units]
    kinds = {
        "S1": dict(shift=0.0, style=dict(facecolors=bar_colors, edgecolors="none")),
        "ST": dict(
            shift=width,
            style=dict(facecolors=bar_colors, edgecolors=bar_colors, alpha=0.45, hatch="//", linewidths=1.0),
        ),
    }
    panels = dict(tuple(indices.groupby("metric")))
    for ax, metric in zip(axes.flat, metrics, strict=False):
        s = (
            panels[metric]
            .set_index(["speed_kmh", "parameter"])
            .reindex([(speed, name) for speed in speeds for name in names])
        )
        flagged = {speed: degenerate[(metric, speed)] for speed in speeds if (metric, speed) in degenerate}
        s.loc[s.index.get_level_values("speed_kmh").isin(list(flagged))] = np.nan  # not drawn, not scaled
        _index_bars(ax, s, kinds, left, width, cap, headroom=NOTE_HEADROOM if flagged else 0.0)
        ax.set_xlim(*xlim)
        ax.set_xticks(x, names)
        ax.yaxis.set_major_locator(MaxNLocator(5, steps=layout.STEPS))
        if flagged:
            _mark_degenerate_speeds(ax, flagged, every=len(flagged) == len(speeds))
        ax.axhline(0, color="black", lw=0.6)
        ax.set_ylabel("Sobol index [-]")
        ax.set_title(f"{metric} [{METRIC_UNITS[metric]}]", fontsize=10, y=1.0)
        ax.grid(axis="y", alpha=0.3)
    for ax in axes.flat[len(metrics) :]:
        ax.axis("off")
    handles, labels = [], []
    for speed, color in zip(speeds, colors, strict=True):
        handles += [
            Patch(facecolor=color, edgecolor="none"),
            Patch(facecolor=color, edgecolor=color, alpha=0.45, hatch="//"),
        ]
        labels += [f"S1, {speed:g} km/h", f"ST, {speed:g} km/h"]
    layout.bottom_legend(fig, handles, labels, ncol=2 * len(speeds), fontsize=8)
    layout.suptitle(fig, f"{title}\nfirst-order S1 (solid) and total ST (hatched), bars: confidence interval")
    return layout.save(fig, path, dpi)


def _mark_degenerate_speeds(ax, flagged: dict, every: bool):
    """The note on an index panel whose bars of some speeds (``flagged``: reason by speed [km/h])
    were left out; with ``every`` speed left out, the panel is greyed and has no y scale."""
    note = degenerate_note([f"{speed:g} km/h: {reason}" for speed, reason in flagged.items()])
    if every:
        ax.set_facecolor(DEGENERATE_FACE)
        ax.set_yticks([])
        panel_note(ax, note)
    else:  # at the top, in the headroom _index_bars kept free
        panel_note(ax, note, y=0.97, va="top")


def _index_bars(ax, s, kinds, left, width, cap, headroom=0.0):
    """One panel's S1 and ST bars with their error bars, and y limits that show them all.

    ``s`` holds ``S1``, ``S1_conf``, ``ST`` and ``ST_conf`` in the order of the bars' ``left`` edges.
    ``headroom``: the share of the panel's height kept free above them (for a note).
    """
    bounds = [0.0]
    for kind, spec in kinds.items():
        value, error = s[kind].to_numpy(float), s[f"{kind}_conf"].to_numpy(float)
        x0, x1 = left + spec["shift"], left + spec["shift"] + width
        bars(ax, x0, x1, value, **spec["style"])
        segments = error_bar_segments((x0 + x1) / 2, value, error, cap)
        ax.add_collection(LineCollection(segments, colors="black", linewidths=1.5, zorder=2), autolim=False)
        shown, has_error = np.isfinite(value), np.isfinite(value) & np.isfinite(error)
        bounds += [*value[shown], *(value - error)[has_error], *(value + error)[has_error]]
    low, high = min(bounds), max(bounds)
    pad = 0.05 * (high - low) if high > low else 0.05
    # like ax.bar's autoscaling: the bars' bottom 0 stays the bottom unless bars go below it
    bottom, top = low - pad if low < 0 else 0.0, high + pad
    ax.set_ylim(bottom, bottom + (top - bottom) / (1 - headroom))


def sobol_convergence_figure(convergence, path, *, title, dpi=120, degenerate=None):
    """ST (and S1, dashed) against the number of base samples N, one panel a metric x speed.

    Parameters
    ----------
    degenerate : dict of (str, float) to str, optional
        Reason by (metric, speed [km/h]) of the degenerate cases: their panels are left empty.
    """
    degenerate = degenerate or {}
    metrics = list(dict.fromkeys(convergence["metric"]))
    speeds = sorted(convergence["speed_kmh"].unique())
    panel_width = 3.5  # [in]
    fig, axes = layout.panels(
        len(metrics),
        len(speeds),
        panel=(panel_width, 1.95),
        gap=(0.7, 0.2),
        margins=(0.95, 0.15, 0.8, 0.85),
    )
    names = factors(convergence["parameter"])
    colors = dict(zip(names, colormaps["tab10"](np.arange(len(names))), strict=True))
    # With 18 panels, autoscaling, ticks and the per-artist cost of matplotlib were most of the
    # time. So the limits are set from the data before anything is drawn; x ticks are on the
    # bottom row only, grid lines in every panel; and a panel draws its five parameters as three
    # collections (ST lines with confidence bars and caps, S1 lines, markers) rather than five
    # errorbar and five plot calls.
    #
    # x: log2 N on a linear axis (what a log axis shows, without transforming every path), the
    # same in every panel, ticks at the sample sizes computed, labelled as plain numbers.
    n_base = sorted(int(n) for n in convergence["n_base"].unique()) or [1, 2]
    xticks = np.log2(n_base)
    xlim = (xticks[0] - 0.3, xticks[-1] + 0.3)
    cap = 2 * (xlim[1] - xlim[0]) / (72 * panel_width)  # half a cap, 2 pt [octaves]
    panels = dict(tuple(convergence.sort_values("n_base", kind="stable").groupby(["metric", "speed_kmh"])))
    for r, metric in enumerate(metrics):
        for c, speed in enumerate(speeds):
            ax = axes[r, c]
            g = panels.get((metric, speed), convergence.iloc[:0])
            reason = degenerate.get((metric, speed))
            if reason:
                g = g.iloc[:0]
                ax.set_facecolor(DEGENERATE_FACE)
                panel_note(ax, degenerate_note([reason]))
            yticks = _convergence_ylim(ax, g)
            if reason:  # no scale to read
                yticks = []
                ax.set_yticks(yticks)
            ax.set_xlim(*xlim)
            if r == len(metrics) - 1:
                ax.set_xticks(xticks, [f"{n:d}" for n in n_base])
            else:
                ax.set_xticks([])
            grid_lines(ax, xticks, yticks, zero_line=not reason)
            if not reason and g["ST"].isna().all():
                panel_note(ax, "undefined: the metric is\nconstant over the design")
            _convergence_lines(ax, g, colors, cap)
            if r == 0:
                ax.set_title(f"{speed:g} km/h", fontsize=10, y=1.0)
            if c == 0:
                ax.set_ylabel(f"{metric}\nindex [-]", fontsize=8)
            if r == len(metrics) - 1:
                ax.set_xlabel("base samples N [-]")
    _convergence_legend(fig, convergence, colors)
    layout.suptitle(
        fig,
        f"{title}\nconvergence: ST with confidence interval (solid), S1 (dotted), from the first N/8 ... N base samples",
    )
    return layout.save(fig, path, dpi)


def _convergence_legend(fig, convergence, colors):
    """The parameters' legend under the panels, entries as ax.errorbar makes them: line with
    marker, bar and caps."""
    names = factors(convergence["parameter"])
    handles = [
        ErrorbarContainer(
            (
                Line2D([], [], color=colors[name], marker="o", ms=3, lw=1.2),
                (Line2D([], [], color=colors[name], ls="none", marker="_", ms=4, mew=1.2),),
                (LineCollection([], colors=[colors[name]], lw=1.2),),
            ),
            has_yerr=True,
        )
        for name in names
    ]
    layout.bottom_legend(fig, handles, [f"ST {name}" for name in names], ncol=len(names), fontsize=8)


def _convergence_ylim(ax, g):
    """Set a convergence panel's y limits and ticks from its data; returns the ticks.

    Each panel has its own (one estimate far off at small N would flatten a shared one), from 0
    or below to the highest confidence bound, as autoscaling would.
    """
    values = np.concatenate([[0.0], g["ST"] - g["ST_conf"], g["ST"] + g["ST_conf"], g["S1"]])
    low, high = np.nanmin(values.astype(float)), np.nanmax(values.astype(float))
    pad = 0.05 * (high - low) if high > low else 0.05
    ax.set_ylim(low - pad, high + pad)
    yticks = MaxNLocator(4, steps=layout.STEPS).tick_values(low - pad, high + pad)
    yticks = yticks[(yticks >= low - pad) & (yticks <= high + pad)]
    ax.yaxis.set_major_locator(FixedLocator(yticks))
    return yticks


def _convergence_lines(ax, g, colors, cap):
    """One convergence panel's ST lines with their confidence bars and caps (solid), S1 lines
    (dotted) and ST markers, one colour a parameter, as three collections."""
    solid, solid_colors, dotted, dotted_colors, points, point_colors = [], [], [], [], [], []
    for name, p in g.groupby("parameter", sort=False):
        n, st, conf, s1 = (p[key].to_numpy(float) for key in ("n_base", "ST", "ST_conf", "S1"))
        n = np.log2(n)
        solid.append(np.c_[n, st])
        dotted.append(np.c_[n, s1])
        solid += error_bar_segments(n, st, conf, cap)
        points += [(x, y) for x, y in zip(n, st, strict=True) if np.isfinite(y)]
        solid_colors += [colors[name]] * (len(solid) - len(solid_colors))
        dotted_colors.append(colors[name])
        point_colors += [colors[name]] * (len(points) - len(point_colors))
    # autolim=False: the limits are set from the data beforehand
    ax.add_collection(LineCollection(solid, colors=solid_colors, lw=1.2), autolim=False)
    ax.add_collection(LineCollection(dotted, colors=dotted_colors, lw=1.0, linestyles=":"), autolim=False)
    if points:
        ax.scatter(*np.transpose(points), s=9, c=point_colors, zorder=2.5)


def _no_s2_figure(path, *, title, dpi):
    """One empty panel saying why there is no heat map: a figure that exists, and says so."""
    fig, axes = layout.panels(1, 1, panel=(5.0, 1.6), margins=(0.3, 0.6, 0.3, 0.3))
    ax = axes[0, 0]
    ax.set_axis_off()
    panel_note(ax, "no second-order indices: the study ran with sobol.second_order: false")
    layout.suptitle(fig, title, fontsize=11)
    return layout.save(fig, path, dpi)


def sobol_s2_figure(indices_s2, path, *, title, dpi=120, degenerate=None):
    """Second-order indices S2 as heat maps: one row a metric, one column a speed.

    The colour scale is symmetric about 0 and reaches the largest |S2| of the cases drawn.

    Parameters
    ----------
    degenerate : dict of (str, float) to str, optional
        Reason by (metric, speed [km/h]) of the degenerate cases: their maps are left empty.
    """
    degenerate = degenerate or {}
    if indices_s2.empty:  # sobol.second_order: false, the design has no second-order terms
        return _no_s2_figure(path, title=title, dpi=dpi)
    metrics = list(dict.fromkeys(indices_s2["metric"]))
    speeds = sorted(indices_s2["speed_kmh"].unique())
    fig, axes = layout.panels(
        len(metrics),
        len(speeds),
        panel=(2.5, 2.5),
        gap=(0.12, 0.12),
        margins=(0.75, 1.25, 0.8, 0.35),
    )
    names = factors(indices_s2["parameter_i"], indices_s2["parameter_j"])
    panels = {key: g for key, g in indices_s2.groupby(["metric", "speed_kmh"]) if key not in degenerate}
    drawn = np.concatenate([np.abs(g["S2"].to_numpy(float)) for g in panels.values()] + [[0.05]])
    vmax = float(np.nanmax(drawn))
    image = None
    for r, metric in enumerate(metrics):
        for c, speed in enumerate(speeds):
            ax = axes[r, c]
            image = _s2_cells(ax, panels.get((metric, speed)), names, vmax)
            if (metric, speed) in degenerate:
                ax.set_facecolor(DEGENERATE_FACE)
                panel_note(ax, degenerate_note([degenerate[(metric, speed)]]))
            if r == 0:
                ax.set_title(f"{speed:g} km/h", fontsize=10, y=1.0)
            if c == 0:
                ax.set_ylabel(metric, fontsize=9)
            # Parameter names along the bottom row and the left column only: every panel has the
            # same cells, and ticks on the inner panels would only cost drawing time.
            if r == len(metrics) - 1:
                ax.set_xticks(range(len(names)), names, fontsize=8)
            else:
                ax.set_xticks([])
            if c == 0:
                ax.set_yticks(range(len(names)), names, fontsize=8)
            else:
                ax.set_yticks([])
    layout.suptitle(fig, f"{title}\nsecond-order Sobol indices S2 of parameter pairs [-]")
    if image is not None:
        top, bottom = axes[0, -1].get_position(), axes[-1, -1].get_position()
        cax = fig.add_axes(
            (
                top.x1 + 0.25 / fig.get_figwidth(),
                bottom.y0 + 0.2 * (top.y1 - bottom.y0),
                0.2 / fig.get_figwidth(),
                0.6 * (top.y1 - bottom.y0),
            )
        )
        fig.colorbar(image, cax=cax, label="S2 [-]")
    return layout.save(fig, path, dpi)


def _s2_cells(ax, g, names, vmax):
    """One S2 heat map: cell (i, j) the pair of parameters i < j, its value written on it.

    ``g`` holds ``parameter_i``, ``parameter_j`` and ``S2`` (or is None: an empty map). Returns
    the image, for the colour bar.
    """
    grid = np.full((len(names), len(names)), np.nan)
    if g is not None:
        position = {name: k for k, name in enumerate(names)}
        rows = g["parameter_i"].map(position).to_numpy()
        cols = g["parameter_j"].map(position).to_numpy()
        grid[rows, cols] = g["S2"].to_numpy(float)
    image = ax.imshow(grid, cmap="RdBu_r", vmin=-vmax, vmax=vmax)
    i, j = np.nonzero(np.isfinite(grid))
    values = grid[i, j]
    if len(values):
        # white on the dark ends of the colour map
        colors = np.where(np.abs(values) > 0.6 * vmax, "white", "black")
        cell_labels(ax, j, i, [f"{value:.2f}" for value in values], colors, fontsize=7)
    return image


def st_comparison_figure(indices_a, indices_b, path, *, labels, title, dpi=120, degenerate=None):
    """Total Sobol indices ST of two runs side by side: one row a metric, one column a speed
    (and tyre model, when the runs have several).

    Each row has its own y axis, scaled to the bars and intervals drawn in it: the metrics' indices
    differ in spread, and one wide interval must not flatten every other metric's bars.

    Parameters
    ----------
    indices_a, indices_b : DataFrame
        Columns ``speed_kmh`` [km/h], ``metric``, ``parameter``, ``ST`` and ``ST_conf`` [-], and
        optionally ``tire`` (tyre model).
    labels : (str, str)
        Legend labels of the two runs.
    degenerate : dict of (str, str, float) to str, optional
        Reason by (tire, metric, speed [km/h]) of the cases degenerate in either run: their
        panels are left empty.
    """
    degenerate = degenerate or {}

    both = pd.concat([indices_a.assign(run=0), indices_b.assign(run=1)], ignore_index=True)
    if "tire" not in both:
        both["tire"] = "linear"
    metrics = list(dict.fromkeys(both["metric"]))
    tires = list(dict.fromkeys(both["tire"]))
    cases = [
        (tire, speed)
        for tire in tires
        for speed in sorted(both.loc[both["tire"] == tire, "speed_kmh"].unique())
    ]
    fig, axes = layout.panels(
        len(metrics),
        len(cases),
        panel=(3.1, 1.7),
        gap=(0.15, 0.35),
        margins=(1.0, 0.15, 0.8, 0.7),  # left: room for tick labels such as 0.005 on a row's own scale
        sharey="row",
    )
    for r, metric in enumerate(metrics):
        for c, (tire, speed) in enumerate(cases):
            ax = axes[r, c]
            case = both[(both["metric"] == metric) & (both["tire"] == tire) & (both["speed_kmh"] == speed)]
            reason = degenerate.get((tire, metric, speed))
            if reason:
                ax.set_facecolor(DEGENERATE_FACE)
                panel_note(ax, degenerate_note([reason]))
                ax.set_xticks(np.arange(len(PARAMETER_NAMES)), PARAMETER_NAMES, fontsize=8)
                ax.set_xlim(-0.6, len(PARAMETER_NAMES) - 0.4)  # as the bars of the other panels
            else:
                _st_pair(ax, case, labels)
            if r == 0:
                ax.set_title(
                    f"{speed:g} km/h" + (f", {tire} tyre" if len(tires) > 1 else ""), fontsize=10, y=1.0
                )
            if c == 0:
                ax.set_ylabel(f"ST {metric}\n[-]", fontsize=8)
    handles, legend_labels = next(
        ((h, lab) for h, lab in (ax.get_legend_handles_labels() for ax in axes.flat) if h), ([], [])
    )
    layout.bottom_legend(fig, handles, legend_labels, ncol=2, fontsize=8)
    layout.suptitle(
        fig, f"{title}\none y scale per metric; grey: degenerate metric, not drawn; empty: ST undefined"
    )
    return layout.save(fig, path, dpi)


def _st_pair(ax, case, labels):
    """ST with confidence of two runs (``run`` 0 and 1 in ``case``) side by side per parameter."""
    x = np.arange(len(PARAMETER_NAMES))
    width = 0.38
    colors = ("tab:blue", "tab:orange")
    for run in (0, 1):
        s = case[case["run"] == run].set_index("parameter").reindex(list(PARAMETER_NAMES))
        ax.bar(
            x + (run - 0.5) * width,
            s["ST"],
            width,
            yerr=s["ST_conf"],
            color=colors[run],
            capsize=2,
            label=labels[run],
        )
    ax.set_xticks(x, PARAMETER_NAMES, fontsize=8)
    ax.axhline(0, color="black", lw=0.6)
    ax.grid(axis="y", alpha=0.3)
