"""The figures of a study: the paper's Figs 5-14 and the Sobol index charts.

Every function takes tables as read from the results layout and writes one PNG.
"""

from __future__ import annotations

import functools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PathCollection, PolyCollection  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402
from matplotlib.container import ErrorbarContainer  # noqa: E402
from matplotlib.font_manager import FontProperties  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.textpath import TextPath  # noqa: E402
from matplotlib.ticker import FixedLocator, MaxNLocator  # noqa: E402
from matplotlib.transforms import Affine2D  # noqa: E402

from .columns import METRIC_UNITS  # noqa: E402
from .parameters import PARAMETER_DESCRIPTIONS, PARAMETER_NAMES, PARAMETER_UNITS  # noqa: E402
from .store import atomic_path  # noqa: E402

__all__ = [
    "verification_figure",
    "speeds_figure",
    "tire_models_figure",
    "oat_figure",
    "sobol_indices_figure",
    "sobol_s2_figure",
    "sobol_convergence_figure",
    "LABELS",
]

LABELS = {
    "z_r": ("road height z_r", "m"),
    "z_u": ("unsprung mass displacement z_u", "m"),
    "z_s": ("sprung mass displacement z_s", "m"),
    "v_u": ("unsprung mass velocity v_u", "m/s"),
    "v_s": ("sprung mass velocity v_s", "m/s"),
    "a_s": ("body acceleration a_s", "m/s²"),
    "f_tire": ("dynamic tyre force f_tire", "N"),
    "f_z": ("total vertical tyre force f_z (eq. 16)", "N"),
    "travel": ("suspension travel z_s − z_u (eq. 17)", "m"),
}
# Tick steps of matplotlib's default locator, for the MaxNLocators that keep the ticks (each an
# artist, and costly to draw) few.
_STEPS = (1, 2, 2.5, 5, 10)
LEVEL_STYLE = {"lower": ("tab:blue", "--"), "reference": ("black", "-"), "upper": ("tab:red", "-.")}


def _panels(nrows, ncols, *, panel, gap=(0.0, 0.0), margins, **kwargs):
    """A figure of ``nrows`` x ``ncols`` axes with fixed sizes and margins, all in inches.

    The figures keep their layout in inches rather than asking ``tight_layout`` or
    ``bbox_inches="tight"`` for one: those measure every tick label of every axes, which took most of
    the seconds a Sobol figure used to take. The margins are sized for the labels each figure draws;
    ``tests/test_plots.py`` checks that no text overlaps another text or another axes and that none
    leaves the figure.

    Parameters
    ----------
    panel : (float, float)
        Width and height of one axes. [in]
    gap : (float, float)
        Horizontal and vertical space between neighbouring axes. [in]
    margins : (float, float, float, float)
        Left, right, top and bottom space around the grid of axes. [in]
    """
    (width, height), (gap_x, gap_y), (left, right, top, bottom) = panel, gap, margins
    fig_width = left + ncols * width + (ncols - 1) * gap_x + right
    fig_height = bottom + nrows * height + (nrows - 1) * gap_y + top
    gridspec = dict(
        left=left / fig_width,
        right=1 - right / fig_width,
        bottom=bottom / fig_height,
        top=1 - top / fig_height,
        wspace=gap_x / width,
        hspace=gap_y / height,
    )
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(fig_width, fig_height), squeeze=False, gridspec_kw=gridspec, **kwargs
    )
    return fig, axes


def _suptitle(fig, text, **kwargs):
    """The figure title, 0.08 in below the top edge whatever the figure's height."""
    fig.suptitle(text, y=1 - 0.08 / fig.get_figheight(), va="top", **kwargs)


def _bottom_legend(fig, handles, labels, **kwargs):
    """A legend under the axes, 0.06 in above the bottom edge."""
    fig.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.06 / fig.get_figheight()),
        **kwargs,
    )


def _grid_lines(ax, xs=(), ys=(), *, zero_line=False):
    """Grid lines at data positions ``xs`` (vertical) and ``ys`` (horizontal) in the style of
    ``ax.grid(alpha=0.3)``, and with ``zero_line`` what ``ax.axhline(0, color="black", lw=0.5)``
    draws, as two collections.

    ``ax.grid`` draws a grid line with each tick, and ticks are most of what a small panel costs to
    draw: panels inside a grid of panels, whose tick labels are left out anyway, get the grid
    without the ticks.
    """
    grid = to_rgba(plt.rcParams["grid.color"], alpha=0.3)
    style = dict(linestyles=plt.rcParams["grid.linestyle"], zorder=0.5)
    if len(xs):
        vertical = LineCollection(
            [((x, 0), (x, 1)) for x in xs],
            colors=[grid],
            linewidths=plt.rcParams["grid.linewidth"],
            transform=ax.get_xaxis_transform(),
            **style,
        )
        ax.add_collection(vertical, autolim=False)
    segments = [((0, y), (1, y)) for y in ys]
    colors = [grid] * len(ys)
    widths = [plt.rcParams["grid.linewidth"]] * len(ys)
    if zero_line:
        segments.append(((0, 0), (1, 0)))
        colors.append(to_rgba("black"))
        widths.append(0.5)
    if segments:
        horizontal = LineCollection(
            segments, colors=colors, linewidths=widths, transform=ax.get_yaxis_transform(), **style
        )
        ax.add_collection(horizontal, autolim=False)


@functools.lru_cache(maxsize=1024)
def _centred_text_path(text, font):
    """The outline of ``text`` in ``font`` (FontProperties), centred on (0, 0). [pt]"""
    path = TextPath((0, 0), text, prop=font)
    (x0, y0), (x1, y1) = path.vertices.min(axis=0), path.vertices.max(axis=0)
    return path.transformed(Affine2D().translate(-(x0 + x1) / 2, -(y0 + y1) / 2))


def _cell_labels(ax, xs, ys, texts, colors, fontsize):
    """Short texts centred on data points, as one collection of glyph outlines.

    Looks like ``ax.text(x, y, text, ha="center", va="center")`` for each, at a fraction of the cost
    (matplotlib lays out and draws each text on its own, ~1 ms each: a heat map of 180 values spent
    most of its time there).
    """
    font = FontProperties(size=fontsize)
    labels = PathCollection(
        [_centred_text_path(text, font) for text in texts],
        offsets=np.c_[xs, ys],
        offset_transform=ax.transData,
        transform=Affine2D().scale(1 / 72) + ax.get_figure().dpi_scale_trans,  # glyphs in points
        facecolors=colors,
        edgecolors="none",
        zorder=3,
    )
    ax.add_collection(labels, autolim=False)


def _save(fig, path, dpi):
    # zlib level 1 rather than PIL's 6: a tenth of a second less for a large figure, files ~10 %
    # larger.
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", pil_kwargs={"compress_level": 1})
    plt.close(fig)
    return Path(path)


def _label(channel):
    name, unit = LABELS[channel]
    return f"{name} [{unit}]"


def verification_figure(series, channels, path, *, title, dpi=120):
    """Exact solution and RK4 on the sine input (paper Figs 5 and 6): one panel a channel."""
    fig, axes = _panels(
        len(channels), 1, panel=(6.9, 2.5), gap=(0, 0.25), margins=(0.85, 0.2, 0.45, 0.5), sharex=True
    )
    styles = (dict(color="tab:blue", lw=1.8), dict(color="tab:orange", ls="--", lw=1.2))
    for ax, channel in zip(axes[:, 0], channels, strict=True):
        for (method, g), style in zip(series.groupby("method", sort=False), styles, strict=False):
            ax.plot(g["t"], g[channel], label=f"{method} solution", **style)
        ax.set_ylabel(_label(channel), fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right")
    axes[-1, 0].set_xlabel("time t [s]")
    _suptitle(fig, title)
    return _save(fig, path, dpi)


def speeds_figure(frames, channel, path, *, title, dpi=120, static_load=None):
    """One channel of the reference vehicle at every speed (paper Figs 8-11).

    Parameters
    ----------
    frames : dict of float to DataFrame
        Time series by speed [km/h].
    static_load : float, optional
        Draws F_static and the zero line on a tyre-force figure. [N]
    """
    fig, axes = _panels(1, 1, panel=(7.9, 3.45), margins=(0.95, 0.15, 0.35, 0.5))
    ax = axes[0, 0]
    colors = plt.cm.viridis(np.linspace(0, 0.85, len(frames)))
    for (speed, frame), color in zip(sorted(frames.items()), colors, strict=True):
        ax.plot(frame["t"], frame[channel], color=color, lw=1.3, label=f"{speed:g} km/h")
    if static_load is not None:
        ax.axhline(static_load, color="grey", ls=":", lw=1, label=f"static load {static_load:.0f} N")
        ax.axhline(0.0, color="red", ls="-", lw=0.8, label="f_z = 0: tyre leaves the road below")
        ax.axhspan(ax.get_ylim()[0], 0.0, color="red", alpha=0.07)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(_label(channel))
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=9)
    ax.set_title(title, y=1.0)
    return _save(fig, path, dpi)


TIRE_STYLE = {"linear": dict(color="tab:blue", lw=1.3), "liftoff": dict(color="tab:red", lw=1.3, ls="--")}


def tire_models_figure(tables, path, *, dpi=120, channels=("a_s", "f_z", "travel")):
    """Reference vehicle with each tyre model overlaid: one column a speed, one row a channel.

    Parameters
    ----------
    tables : dict of float to DataFrame
        Time series by speed [km/h], with a ``tire`` column.
    """
    speeds = sorted(tables)
    fig, axes = _panels(
        len(channels),
        len(speeds),
        panel=(3.55, 2.35),
        gap=(0.8, 0.2),
        margins=(0.95, 0.15, 0.65, 0.5),
        sharex="col",
    )
    for c, speed in enumerate(speeds):
        table = tables[speed]
        for r, channel in enumerate(channels):
            ax = axes[r, c]
            for tire, frame in table.groupby("tire", sort=False):
                ax.plot(frame["t"], frame[channel], label=f"{tire} tyre", **TIRE_STYLE.get(tire, {}))
            if channel == "f_z":
                ax.axhline(0.0, color="black", lw=0.6)
            if c == 0:
                ax.set_ylabel(_label(channel), fontsize=8)
            if r == 0:
                ax.set_title(f"{speed:g} km/h", fontsize=10, y=1.0)
            ax.yaxis.set_major_locator(MaxNLocator(5, steps=_STEPS))
            ax.grid(alpha=0.3)
        axes[-1, c].set_xlabel("time t [s]")
    axes[0, 0].legend(loc="upper left", fontsize=8)
    _suptitle(
        fig,
        "Reference vehicle over the bumps: the paper's linear tyre against a tyre that can leave the road",
    )
    return _save(fig, path, dpi)


def oat_figure(series, channel, path, *, title, dpi=120):
    """One channel for each parameter at its lower, reference and upper value (Figs 12-14)."""
    fig, axes = _panels(
        len(PARAMETER_NAMES), 1, panel=(7.8, 1.75), gap=(0, 0.35), margins=(1.0, 0.15, 0.9, 0.5), sharex=True
    )
    axes = axes[:, 0]
    for ax, name in zip(axes, PARAMETER_NAMES, strict=True):
        g = series[series["parameter"] == name]
        for level, (color, ls) in LEVEL_STYLE.items():
            run = g[g["level"] == level]
            value = run["value"].iloc[0]
            ax.plot(
                run["t"],
                run[channel],
                color=color,
                ls=ls,
                lw=1.2,
                label=f"{level}: {name} = {value:g} {PARAMETER_UNITS[name]}",
            )
        ax.set_ylabel(f"{LABELS[channel][1]}")
        ax.yaxis.set_major_locator(MaxNLocator(5, steps=_STEPS))
        # y=1.0: a title placed by hand, not moved clear of the y axis' offset text (which
        # measures all tick labels first); the axes show no offset text.
        ax.set_title(f"varying {PARAMETER_DESCRIPTIONS[name]} {name}", fontsize=10, loc="left", y=1.0)
        ax.yaxis.get_major_formatter().set_useOffset(False)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time t [s]")
    _suptitle(fig, f"{title}\n{_label(channel)}")
    return _save(fig, path, dpi)


def sobol_indices_figure(indices, path, *, title, dpi=120):
    """S1 (filled) and ST (hatched) with confidence intervals, per metric, grouped by speed."""
    metrics = list(dict.fromkeys(indices["metric"]))
    speeds = sorted(indices["speed_kmh"].unique())
    ncols = 2
    nrows = -(-len(metrics) // ncols)
    panel_width = 5.2  # [in]
    fig, axes = _panels(
        nrows, ncols, panel=(panel_width, 2.55), gap=(0.8, 0.6), margins=(0.8, 0.15, 0.8, 0.75)
    )
    names = list(PARAMETER_NAMES)
    x = np.arange(len(names))
    width = 0.8 / (2 * len(speeds))
    colors = plt.cm.viridis(np.linspace(0, 0.85, len(speeds)))
    # What ax.bar(..., yerr=..., capsize=2) draws, for all bars of a kind in a panel as one
    # collection of bars and one of error bars, with the limits set from the data: 180 bar patches
    # and their error bars, each an artist of its own, took most of the time.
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
        bounds = [0.0]
        for kind, spec in kinds.items():
            value, error = s[kind].to_numpy(float), s[f"{kind}_conf"].to_numpy(float)
            x0, x1 = left + spec["shift"], left + spec["shift"] + width
            shown = np.isfinite(value)
            bars = [
                ((a, 0), (a, v), (b, v), (b, 0))
                for a, b, v in zip(x0[shown], x1[shown], value[shown], strict=True)
            ]
            ax.add_collection(PolyCollection(bars, **spec["style"]), autolim=False)
            has_error = shown & np.isfinite(error)
            segments = []
            for xc, v, e in zip((x0 + x1)[has_error] / 2, value[has_error], error[has_error], strict=True):
                segments += [((xc, v - e), (xc, v + e))]
                segments += [((xc - cap, v - e), (xc + cap, v - e)), ((xc - cap, v + e), (xc + cap, v + e))]
            ax.add_collection(
                LineCollection(segments, colors="black", linewidths=1.5, zorder=2), autolim=False
            )
            bounds += [*value[shown], *(value - error)[has_error], *(value + error)[has_error]]
        low, high = min(bounds), max(bounds)
        pad = 0.05 * (high - low) if high > low else 0.05
        # like ax.bar's autoscaling: the bars' bottom 0 stays the bottom unless bars go below it
        ax.set_ylim(low - pad if low < 0 else 0.0, high + pad)
        ax.set_xlim(*xlim)
        ax.set_xticks(x, names)
        ax.yaxis.set_major_locator(MaxNLocator(5, steps=_STEPS))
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
    _bottom_legend(fig, handles, labels, ncol=2 * len(speeds), fontsize=8)
    _suptitle(fig, f"{title}\nfirst-order S1 (solid) and total ST (hatched), bars: confidence interval")
    return _save(fig, path, dpi)


def sobol_convergence_figure(convergence, path, *, title, dpi=120):
    """ST (and S1, dashed) against the number of base samples N, one panel a metric x speed."""
    metrics = list(dict.fromkeys(convergence["metric"]))
    speeds = sorted(convergence["speed_kmh"].unique())
    panel_width = 3.5  # [in]
    fig, axes = _panels(
        len(metrics),
        len(speeds),
        panel=(panel_width, 1.95),
        gap=(0.7, 0.2),
        margins=(0.95, 0.15, 0.8, 0.85),
    )
    colors = dict(zip(PARAMETER_NAMES, plt.cm.tab10(np.arange(len(PARAMETER_NAMES))), strict=True))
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
            # y: each panel its own (one estimate far off at small N would flatten a shared one),
            # from 0 or below to the highest confidence bound, as autoscaling would.
            values = np.concatenate([[0.0], g["ST"] - g["ST_conf"], g["ST"] + g["ST_conf"], g["S1"]])
            low, high = np.nanmin(values.astype(float)), np.nanmax(values.astype(float))
            pad = 0.05 * (high - low) if high > low else 0.05
            ax.set_ylim(low - pad, high + pad)
            yticks = MaxNLocator(4, steps=_STEPS).tick_values(low - pad, high + pad)
            yticks = yticks[(yticks >= low - pad) & (yticks <= high + pad)]
            ax.yaxis.set_major_locator(FixedLocator(yticks))
            ax.set_xlim(*xlim)
            if r == len(metrics) - 1:
                ax.set_xticks(xticks, [f"{n:d}" for n in n_base])
            else:
                ax.set_xticks([])
            _grid_lines(ax, xticks, yticks, zero_line=True)
            if g["ST"].isna().all():
                ax.text(
                    0.5,
                    0.5,
                    "undefined: the metric is\nconstant over the design",
                    ha="center",
                    va="center",
                    transform=ax.transAxes,
                    fontsize=8,
                )
            # ST lines with their confidence bars and caps (solid), S1 lines (dotted), markers
            solid, solid_colors, dotted, dotted_colors, points, point_colors = [], [], [], [], [], []
            for name, p in g.groupby("parameter", sort=False):
                n, st, conf, s1 = (p[key].to_numpy(float) for key in ("n_base", "ST", "ST_conf", "S1"))
                n = np.log2(n)
                solid.append(np.c_[n, st])
                dotted.append(np.c_[n, s1])
                for x, y, e in zip(n, st, conf, strict=True):
                    if np.isfinite(y) and np.isfinite(e):
                        solid += [((x, y - e), (x, y + e)), ((x - cap, y - e), (x + cap, y - e))]
                        solid.append(((x - cap, y + e), (x + cap, y + e)))
                    if np.isfinite(y):
                        points.append((x, y))
                solid_colors += [colors[name]] * (len(solid) - len(solid_colors))
                dotted_colors.append(colors[name])
                point_colors += [colors[name]] * (len(points) - len(point_colors))
            # autolim=False: the limits are set above.
            ax.add_collection(LineCollection(solid, colors=solid_colors, lw=1.2), autolim=False)
            ax.add_collection(
                LineCollection(dotted, colors=dotted_colors, lw=1.0, linestyles=":"), autolim=False
            )
            if points:
                ax.scatter(*np.transpose(points), s=9, c=point_colors, zorder=2.5)
            if r == 0:
                ax.set_title(f"{speed:g} km/h", fontsize=10, y=1.0)
            if c == 0:
                ax.set_ylabel(f"{metric}\nindex [-]", fontsize=8)
            if r == len(metrics) - 1:
                ax.set_xlabel("base samples N [-]")
    # Legend entries as ax.errorbar makes them: line with marker, bar and caps.
    names = [name for name in PARAMETER_NAMES if name in set(convergence["parameter"])]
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
    _bottom_legend(fig, handles, [f"ST {name}" for name in names], ncol=len(PARAMETER_NAMES), fontsize=8)
    _suptitle(
        fig,
        f"{title}\nconvergence: ST with confidence interval (solid), S1 (dotted), from the first N/8 ... N base samples",
    )
    return _save(fig, path, dpi)


def sobol_s2_figure(indices_s2, path, *, title, dpi=120):
    """Second-order indices S2 as heat maps: one row a metric, one column a speed."""
    metrics = list(dict.fromkeys(indices_s2["metric"]))
    speeds = sorted(indices_s2["speed_kmh"].unique())
    fig, axes = _panels(
        len(metrics),
        len(speeds),
        panel=(2.5, 2.5),
        gap=(0.12, 0.12),
        margins=(0.75, 1.25, 0.8, 0.35),
    )
    names = list(PARAMETER_NAMES)
    position = {name: k for k, name in enumerate(names)}
    vmax = max(0.05, float(np.nanmax(np.abs(indices_s2["S2"]))) if len(indices_s2) else 0.05)
    panels = dict(tuple(indices_s2.groupby(["metric", "speed_kmh"])))
    image = None
    for r, metric in enumerate(metrics):
        for c, speed in enumerate(speeds):
            ax = axes[r, c]
            grid = np.full((len(names), len(names)), np.nan)
            g = panels.get((metric, speed))
            if g is not None:
                rows = g["parameter_i"].map(position).to_numpy()
                cols = g["parameter_j"].map(position).to_numpy()
                grid[rows, cols] = g["S2"].to_numpy(float)
            image = ax.imshow(grid, cmap="RdBu_r", vmin=-vmax, vmax=vmax)
            i, j = np.nonzero(np.isfinite(grid))
            values = grid[i, j]
            if len(values):
                # white on the dark ends of the colour map
                colors = np.where(np.abs(values) > 0.6 * vmax, "white", "black")
                _cell_labels(ax, j, i, [f"{value:.2f}" for value in values], colors, fontsize=7)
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
    _suptitle(fig, f"{title}\nsecond-order Sobol indices S2 of parameter pairs [-]")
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
    return _save(fig, path, dpi)


def st_comparison_figure(indices_a, indices_b, path, *, labels, title, dpi=120):
    """Total Sobol indices ST of two runs side by side: one row a metric, one column a speed
    (and tyre model, when the runs have several).

    Parameters
    ----------
    indices_a, indices_b : DataFrame
        Columns ``speed_kmh`` [km/h], ``metric``, ``parameter``, ``ST`` and ``ST_conf`` [-], and
        optionally ``tire`` (tyre model).
    labels : (str, str)
        Legend labels of the two runs.
    """
    import pandas as pd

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
    fig, axes = _panels(
        len(metrics),
        len(cases),
        panel=(3.1, 1.7),
        gap=(0.15, 0.35),
        margins=(0.8, 0.15, 0.8, 0.7),
        sharey=True,
    )
    x = np.arange(len(PARAMETER_NAMES))
    width = 0.38
    colors = ("tab:blue", "tab:orange")
    for r, metric in enumerate(metrics):
        for c, (tire, speed) in enumerate(cases):
            ax = axes[r, c]
            for run in (0, 1):
                g = both[
                    (both["run"] == run)
                    & (both["metric"] == metric)
                    & (both["tire"] == tire)
                    & (both["speed_kmh"] == speed)
                ]
                s = g.set_index("parameter").reindex(list(PARAMETER_NAMES))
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
            if r == 0:
                ax.set_title(
                    f"{speed:g} km/h" + (f", {tire} tyre" if len(tires) > 1 else ""), fontsize=10, y=1.0
                )
            if c == 0:
                ax.set_ylabel(f"ST {metric}\n[-]", fontsize=8)
    handles, legend_labels = axes[0, 0].get_legend_handles_labels()
    _bottom_legend(fig, handles, legend_labels, ncol=2, fontsize=8)
    _suptitle(fig, f"{title}\nempty panels: the metric does not vary over the design (ST undefined)")
    return _save(fig, path, dpi)


__all__ += ["st_comparison_figure"]  # appended with the function above
