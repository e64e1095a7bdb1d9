"""The roads figure: the total Sobol index ST of every parameter, one bar per road."""

from __future__ import annotations

from qvm.plots import layout
from qvm.plots.fleet import _st_bars
from qvm.plots.sobol import DEGENERATE_FACE, degenerate_note, panel_note
from qvm.vehicle.parameters import PARAMETER_NAMES

__all__ = ["roads_st_figure"]

NOTE_HEADROOM = 1.45  # a row with a note gets this times its top, so the note clears the bars


def roads_st_figure(indices, path, *, tire, title, dpi=120, degenerate=None):
    """ST per parameter across the roads of a roads study, one tyre model: a row per metric, a
    column per speed, each row on its own y scale.

    Parameters
    ----------
    indices : DataFrame
        Columns ``road``, ``tire``, ``speed_kmh`` [km/h], ``metric``, ``parameter``, ``ST`` and
        ``ST_conf`` [-] (``results/<study>/roads/indices.parquet``); the rows of ``tire`` are drawn.
    tire : str
        The tyre model drawn.
    degenerate : dict of (str, str, float) to dict of str to str, optional
        By (tire, metric, speed [km/h]), the roads on which that case is degenerate and why:
        their bars are left out and named in the panel (a panel degenerate on every road is
        greyed), the other roads' bars are drawn.
    """
    degenerate = degenerate or {}
    rows = indices[indices["tire"] == tire]
    names = list(dict.fromkeys(rows["road"]))
    metrics = list(dict.fromkeys(rows["metric"]))
    speeds = sorted(rows["speed_kmh"].unique())
    fig, axes = layout.panels(
        len(metrics),
        len(speeds),
        panel=(3.4, 1.7),
        gap=(0.15, 0.35),
        margins=(1.0, 0.15, 0.8, 0.5 + 0.2 * len(names)),  # bottom: the legend, a line per road
        sharey="row",
    )
    for r, metric in enumerate(metrics):
        noted = False
        for c, speed in enumerate(speeds):
            ax = axes[r, c]
            off = degenerate.get((tire, metric, speed), {})
            case = rows[
                (rows["metric"] == metric) & (rows["speed_kmh"] == speed) & ~rows["road"].isin(list(off))
            ]
            _st_bars(ax, case, names, by="road")
            ax.set_xlim(-0.6, len(PARAMETER_NAMES) - 0.4)  # every slot, whichever bars are drawn
            if off:
                note = degenerate_note([f"{road}: {why}" for road, why in off.items()])
                panel_note(ax, note, y=0.97, va="top")
                noted = True
            if len(off) == len(names):
                ax.set_facecolor(DEGENERATE_FACE)
            if r == 0:
                ax.set_title(f"{speed:g} km/h", fontsize=10, y=1.0)
            if c == 0:
                ax.set_ylabel(f"ST {metric}\n[-]", fontsize=8)
        if noted:  # the row shares its y axis
            low, high = axes[r, 0].get_ylim()
            axes[r, 0].set_ylim(low, high * NOTE_HEADROOM)
    handles, labels = next(
        ((h, lab) for h, lab in (ax.get_legend_handles_labels() for ax in axes.flat) if h), ([], [])
    )
    layout.bottom_legend(fig, handles, labels, ncol=1, fontsize=8)
    layout.suptitle(fig, f"{title}: total Sobol index ST by road, {tire} tyre", fontsize=11)
    return layout.save(fig, path, dpi)
