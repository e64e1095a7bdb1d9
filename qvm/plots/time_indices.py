"""Time-resolved Sobol indices: the parameters' first-order shares of a channel's variance over
time, stacked, under that variance, with the bumps' passage marked."""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from qvm.plots import layout
from qvm.plots.sobol import factors

__all__ = ["time_indices_figure"]

PANEL = (3.9, 1.45)  # width and height of one index panel [in]
VARIANCE_HEIGHT = 0.6  # height of the variance panel above it [in]
BUMP_FACE = "0.85"  # the bumps' passage: a light grey band


def time_indices_figure(indices_time, variance, bumps, path, *, index="S1", title, dpi=120):
    """Stacked ``index`` (S1 or ST) per parameter over time, one column a speed, one row a channel.

    Parameters
    ----------
    indices_time : DataFrame
        ``sobol/indices_time.parquet`` rows of one tyre model: ``speed_kmh``, ``channel``, ``t``
        [s], ``parameter``, ``S1``, ``ST`` [1].
    variance : DataFrame
        ``sobol/variance_time.parquet`` rows of that tyre model: ``speed_kmh``, ``t`` [s],
        ``<channel>_var`` [the channel's unit squared].
    bumps : list of (float, float)
        Start and end of each bump along the road. [m]
    index : {"S1", "ST"}
        Negative S1 estimates (sampling error) are drawn as 0 in the stack; times at which the
        channel does not vary over the design (NaN) are left blank.
    """
    channels = list(dict.fromkeys(indices_time["channel"]))
    speeds = sorted(indices_time["speed_kmh"].unique())
    names = factors(indices_time["parameter"])  # the parameters, or a grouped design's groups
    colors = dict(zip(names, colormaps["tab10"](np.arange(len(names))), strict=True))
    (width, height), gap_x, gap_y = PANEL, 0.55, 0.5
    left, right, top, bottom = 0.85, 0.15, 0.75, 0.85
    fig_w = left + len(speeds) * width + (len(speeds) - 1) * gap_x + right
    row = VARIANCE_HEIGHT + height + gap_y
    fig_h = top + len(channels) * row - gap_y + bottom
    fig = layout.figure((fig_w, fig_h))
    for i, channel in enumerate(channels):
        for j, speed in enumerate(speeds):
            x0 = (left + j * (width + gap_x)) / fig_w
            y_top = 1 - (top + i * row) / fig_h
            var_ax = fig.add_axes(
                (x0, y_top - VARIANCE_HEIGHT / fig_h, width / fig_w, VARIANCE_HEIGHT / fig_h)
            )
            ax = fig.add_axes(
                (x0, y_top - (VARIANCE_HEIGHT + height) / fig_h, width / fig_w, height / fig_h), sharex=var_ax
            )
            case = indices_time[(indices_time["channel"] == channel) & (indices_time["speed_kmh"] == speed)]
            v = variance[variance["speed_kmh"] == speed]
            _panel(var_ax, ax, case, v, f"{channel}_var", index, colors, bumps, speed)
            # y=1.0: placed by hand, not moved clear of the offset text (which measures every tick
            # label of the axes first); the offset text, at the left end, is clear of it
            var_ax.set_title(f"{layout.LABELS[channel][0]}, {speed:g} km/h", fontsize=8.5, y=1.0)
            if j == 0:
                unit = layout.LABELS[channel][1]
                var_ax.set_ylabel(f"V(t)\n[({unit})²]" if "/" in unit else f"V(t)\n[{unit}²]", fontsize=7.5)
                ax.set_ylabel(f"{index}(t) [1]", fontsize=8)
            if i == len(channels) - 1:
                ax.set_xlabel("time t [s]", fontsize=8)
    handles = [Patch(color=colors[name]) for name in names]
    labels = list(names)
    if index == "S1":
        handles.append(Patch(facecolor="white", edgecolor="0.75", hatch="////"))
        labels.append("1 − ΣS1 (interactions)")
    handles.append(Patch(color=BUMP_FACE))
    labels.append("wheel on a bump")
    layout.bottom_legend(fig, handles, labels, ncol=len(labels), fontsize=8, frameon=False)
    layout.suptitle(fig, title, fontsize=10)
    return layout.save(fig, path, dpi)


def _panel(var_ax, ax, case, v, column, index, colors, bumps, speed):
    """The variance above, the stacked indices below, of one channel at one speed."""
    t = np.sort(case["t"].unique())
    wide = case.pivot(index="t", columns="parameter", values=index).reindex(index=t, columns=list(colors))
    shares = wide.to_numpy()
    if index == "S1":
        shares = np.clip(shares, 0.0, None)
    stacked = np.nancumsum(shares, axis=1)
    blank = np.isnan(wide.to_numpy()).all(axis=1)
    lower = np.zeros(t.size)
    for k, name in enumerate(colors):
        upper = np.where(blank, np.nan, stacked[:, k])
        ax.fill_between(t, lower, upper, color=colors[name], linewidth=0)
        lower = upper
    if index == "S1":
        rest = np.where(blank, np.nan, np.maximum(lower, 1.0))
        ax.fill_between(t, lower, rest, facecolor="white", edgecolor="0.75", hatch="////", linewidth=0)
    var_ax.plot(v["t"], v[column], color="0.2", linewidth=0.9)
    var_ax.set_ylim(bottom=0)
    var_ax.yaxis.set_major_locator(MaxNLocator(3, prune="lower"))  # no 0 label against the 1.0 below
    for a in (var_ax, ax):
        for start, end in bumps:
            a.axvspan(start / (speed / 3.6), end / (speed / 3.6), color=BUMP_FACE, zorder=0, linewidth=0)
        a.tick_params(labelsize=7)
    var_ax.tick_params(labelbottom=False)
    var_ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
    var_ax.yaxis.get_offset_text().set_fontsize(6.5)
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(0, max(1.0, float(np.nanmax(stacked, initial=1.0))) * 1.02)
