"""The figures of the paper [1]_: exact solution against RK4 (Figs 5 and 6), the reference vehicle
at every speed (Figs 8-11) and with each tyre model, one parameter at a time (Figs 12-14).

References
----------
.. [1] Lajqi, S., Gugler, J., Lajqi, N., Shala, A., Likaj, R. (2012). Modeling, simulation and
   sensitive analyzing of the terrain vehicle suspension system.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.ticker import MaxNLocator

from qvm.plots import layout
from qvm.plots.layout import LABELS
from qvm.vehicle.parameters import PARAMETER_DESCRIPTIONS, PARAMETER_NAMES, PARAMETER_UNITS

__all__ = ["verification_figure", "speeds_figure", "tire_models_figure", "oat_figure"]

LEVEL_STYLE = {"lower": ("tab:blue", "--"), "reference": ("black", "-"), "upper": ("tab:red", "-.")}


# SI prefixes for a small difference's axis, so that it shows plain numbers without an offset text
PREFIXES = ((1e-12, "p"), (1e-9, "n"), (1e-6, "µ"), (1e-3, "m"), (1.0, ""))
# exact - rk4 of the first and second channel (dashed: the two often lie on each other)
DIFFERENCE_STYLES = (dict(color="tab:green", lw=1.4), dict(color="tab:purple", lw=1.0, ls="--"))


def _prefixed(values, unit):
    """Factor and unit that show ``values`` (of ``unit``) as numbers of at least 1, e.g. 3.4e-8 m
    as 34 nm; the base unit when they are all 0 or already of order 1."""
    largest = float(np.nanmax(np.abs(values))) if len(values) else 0.0
    factor, prefix = next(((f, p) for f, p in PREFIXES if largest < 1000 * f), PREFIXES[-1])
    return (1.0, unit) if largest == 0 else (1 / factor, prefix + unit)


def verification_figure(series, channels, path, *, title, dpi=120):
    """Exact solution and RK4 on the sine input (paper Figs 5 and 6): one panel a channel, and a
    smaller panel below with their difference, exact − rk4, of each channel.

    Parameters
    ----------
    series : DataFrame
        ``method`` (exact, rk4), ``t`` [s] and the ``channels`` (units: :data:`LABELS`), both
        methods on the same time steps.
    """
    heights = [2.3] * len(channels) + [1.3]  # [in]
    fig, axes = layout.panels(
        len(heights),
        1,
        panel=(6.9, float(np.mean(heights))),
        gap=(0, 0.25),
        margins=(0.85, 0.2, 0.45, 0.8),
        sharex=True,
        height_ratios=heights,
    )
    axes = axes[:, 0]
    methods = dict(tuple(series.groupby("method", sort=False)))
    exact, rk4 = methods["exact"], methods["rk4"]
    styles = {"exact": dict(color="tab:blue", lw=1.8), "rk4": dict(color="tab:orange", ls="--", lw=1.2)}
    difference = {c: exact[c].to_numpy() - np.interp(exact["t"], rk4["t"], rk4[c]) for c in channels}
    factor, unit = _prefixed(np.concatenate(list(difference.values())), LABELS[channels[0]][1])
    for ax, channel in zip(axes, channels, strict=False):
        for method, g in methods.items():
            ax.plot(g["t"], g[channel], label=f"{method} solution", **styles.get(method, {}))
        ax.set_ylabel(layout.label(channel), fontsize=8)
        ax.grid(alpha=0.3)
    for channel, style in zip(channels, DIFFERENCE_STYLES, strict=False):
        axes[-1].plot(exact["t"], factor * difference[channel], label=f"exact − rk4, {channel}", **style)
    axes[-1].set_ylabel(f"exact − rk4 [{unit}]", fontsize=8)
    axes[-1].grid(alpha=0.3)
    axes[-1].set_xlabel("time t [s]")
    handles, labels = axes[0].get_legend_handles_labels()
    more, more_labels = axes[-1].get_legend_handles_labels()
    layout.bottom_legend(fig, handles + more, labels + more_labels, ncol=4, fontsize=8)
    layout.suptitle(fig, title)
    return layout.save(fig, path, dpi)


def speeds_figure(frames, channel, path, *, title, dpi=120, static_load=None):
    """One channel of the reference vehicle at every speed (paper Figs 8-11).

    Parameters
    ----------
    frames : dict of float to DataFrame
        Time series by speed [km/h].
    static_load : float, optional
        Draws F_static and the zero line on a tyre-force figure. [N]
    """
    fig, axes = layout.panels(1, 1, panel=(7.9, 3.45), margins=(0.95, 0.15, 0.35, 0.5))
    ax = axes[0, 0]
    colors = colormaps["viridis"](np.linspace(0, 0.85, len(frames)))
    for (speed, frame), color in zip(sorted(frames.items()), colors, strict=True):
        ax.plot(frame["t"], frame[channel], color=color, lw=1.3, label=f"{speed:g} km/h")
    if static_load is not None:
        ax.axhline(static_load, color="grey", ls=":", lw=1, label=f"static load {static_load:.0f} N")
        ax.axhline(0.0, color="red", ls="-", lw=0.8, label="f_z = 0: tyre leaves the road below")
        ax.axhspan(ax.get_ylim()[0], 0.0, color="red", alpha=0.07)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(layout.label(channel))
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=9)
    ax.set_title(title, y=1.0)
    return layout.save(fig, path, dpi)


TIRE_STYLE = {"linear": dict(color="tab:blue", lw=1.3), "liftoff": dict(color="tab:red", lw=1.3, ls="--")}


def tire_models_figure(tables, path, *, dpi=120, channels=("a_s", "f_z", "travel")):
    """Reference vehicle with each tyre model overlaid: one column a speed, one row a channel.

    Parameters
    ----------
    tables : dict of float to DataFrame
        Time series by speed [km/h], with a ``tire`` column.
    """
    speeds = sorted(tables)
    fig, axes = layout.panels(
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
                ax.set_ylabel(layout.label(channel), fontsize=8)
            if r == 0:
                ax.set_title(f"{speed:g} km/h", fontsize=10, y=1.0)
            ax.yaxis.set_major_locator(MaxNLocator(5, steps=layout.STEPS))
            ax.grid(alpha=0.3)
        axes[-1, c].set_xlabel("time t [s]")
    axes[0, 0].legend(loc="upper left", fontsize=8)
    layout.suptitle(
        fig,
        "Reference vehicle over the bumps: the paper's linear tyre against a tyre that can leave the road",
    )
    return layout.save(fig, path, dpi)


def oat_figure(series, channel, path, *, title, dpi=120):
    """One channel for each parameter at its lower, reference and upper value (Figs 12-14)."""
    fig, axes = layout.panels(
        # the right margin holds each panel's legend, clear of the curves' peaks
        len(PARAMETER_NAMES),
        1,
        panel=(7.0, 1.75),
        gap=(0, 0.35),
        margins=(1.0, 2.45, 0.9, 0.5),
        sharex=True,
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
        ax.yaxis.set_major_locator(MaxNLocator(5, steps=layout.STEPS))
        # y=1.0: a title placed by hand, not moved clear of the y axis' offset text (which
        # measures all tick labels first); the axes show no offset text.
        ax.set_title(f"varying {PARAMETER_DESCRIPTIONS[name]} {name}", fontsize=10, loc="left", y=1.0)
        ax.yaxis.get_major_formatter().set_useOffset(False)
        ax.grid(alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7.5, frameon=False)
    axes[-1].set_xlabel("time t [s]")
    layout.suptitle(fig, f"{title}\n{layout.label(channel)}")
    return layout.save(fig, path, dpi)
