"""The output distributions of a Sobol study: a histogram of each metric at each speed.

The histograms are of the design's A and B runs (2N draws from the parameters' distribution,
:func:`qvm.sensitivity.sobol.ab_rows`), the same runs as ``sobol/distributions.parquet``; the
reference vehicle's value at each speed (the speeds stage) is marked by a dashed line.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from qvm.measures.columns import ALL_METRIC_UNITS as METRIC_UNITS  # core and ride metrics
from qvm.measures.columns import format_metric
from qvm.plots import layout
from qvm.plots.sobol import DEGENERATE_FACE, panel_note
from qvm.sensitivity.degenerate import DEGENERATE_TIE
from qvm.sensitivity.sobol import ab_rows
from qvm.store import read_table

__all__ = ["distributions_figure", "draw_distributions_figure"]

BINS = 40  # histogram bins over the range of all speeds of a metric


def distributions_figure(runs, reference, metrics, path, *, title, dpi=120):
    """Histograms of each metric over the A and B runs, a row per metric and a column per speed.

    Each histogram has its own bins over its own runs: a tolerance study's spread is a few per cent
    of the value while the speeds move it by factors, so on one axis per metric its histograms
    would be single spikes. Dashed: the reference vehicle's value; dotted: the 5 % and 95 %
    quantiles.

    Parameters
    ----------
    runs : DataFrame
        ``speed_kmh`` [km/h] and the metrics of the A and B runs of one tyre model.
    reference : DataFrame
        ``speed_kmh`` and the metrics of the reference vehicle (the speeds stage), same tyre.
    metrics : list of str
    """
    speeds = sorted(runs["speed_kmh"].unique())
    fig, axes = layout.panels(
        len(metrics), len(speeds), panel=(2.7, 1.55), gap=(0.45, 0.72), margins=(0.75, 0.2, 0.95, 0.9)
    )
    colors = colormaps["viridis"](np.linspace(0, 0.85, len(speeds)))
    for r, metric in enumerate(metrics):
        for c, (speed, color) in enumerate(zip(speeds, colors, strict=True)):
            ax = axes[r, c]
            y = runs.loc[runs["speed_kmh"] == speed, metric].to_numpy(float)
            low, high = y.min(), y.max()
            ax.set_xlabel(f"{metric} [{METRIC_UNITS[metric]}]", fontsize=8)
            if c == 0:
                ax.set_ylabel("runs [%]", fontsize=8)
            if r == 0:
                # y=1.0: placed by hand, not moved clear of the y offset text (none here), which
                # would measure every tick label of the axes first
                ax.set_title(f"{speed:g} km/h", fontsize=9, color=color, y=1.0)
            if high - low <= DEGENERATE_TIE * max(abs(low), abs(high)):  # one value: no histogram
                ax.set_facecolor(DEGENERATE_FACE)
                ax.set_xticks([])
                ax.set_yticks([])
                value = f"{format_metric(metric, low)} {METRIC_UNITS[metric]}"
                panel_note(ax, f"one value in every run:\n{value}")
                continue
            share = np.histogram(y, bins=np.linspace(low, high, BINS + 1))[0] / y.size * 100
            edges = np.linspace(low, high, BINS + 1)
            ax.stairs(share, edges, color=color, lw=1.1, fill=False)
            ax.stairs(share, edges, color=color, alpha=0.15, fill=True)
            for q in np.quantile(y, (0.05, 0.95)):
                ax.axvline(q, color="0.35", ls=":", lw=1.0)
            # a metric the reference runs did not compute (or a speed they skipped): no line
            ref = reference.loc[reference["speed_kmh"] == speed, metric] if metric in reference else []
            if len(ref) and np.isfinite(ref.iloc[0]):
                ax.axvline(float(ref.iloc[0]), color="black", ls="--", lw=1.0)
            ax.xaxis.set_major_locator(MaxNLocator(4, steps=layout.STEPS))
            ax.yaxis.set_major_locator(MaxNLocator(4, steps=layout.STEPS))
            ax.tick_params(labelsize=7)
            ax.xaxis.get_offset_text().set_fontsize(7)
            ax.grid(alpha=0.3)
    handles = [
        Line2D([], [], color="black", ls="--", lw=1.0),
        Line2D([], [], color="0.35", ls=":", lw=1.0),
    ]
    layout.bottom_legend(fig, handles, ["reference vehicle", "5 % and 95 % quantiles"], ncol=2, fontsize=8)
    n = int((runs["speed_kmh"] == speeds[0]).sum())
    layout.suptitle(
        fig,
        f"{title}\n{n} runs per speed (the design's A and B rows); share of runs in each of {BINS} bins",
        fontsize=10,
    )
    return layout.save(fig, path, dpi)


def draw_distributions_figure(
    sobol_metrics_path, metrics_path, tire, n_base, metrics, out, dpi=120, title=""
):
    """The figure stage: :func:`distributions_figure` of one tyre model from the study's tables.

    ``sobol_metrics_path``: ``sobol/metrics.parquet``; ``metrics_path``: ``metrics.parquet``
    (the reference vehicle's rows are its ``case == "speeds"``).
    """

    rows = [("tire", "==", tire)]
    frames = []
    for _, case in read_table(sobol_metrics_path, filters=rows).groupby("speed_kmh"):
        case = case.sort_values("sample")
        frames.append(case[ab_rows(len(case), n_base)])
    runs = pd.concat(frames, ignore_index=True)
    reference = read_table(metrics_path)
    reference = reference[(reference["case"] == "speeds") & (reference["tire"] == tire)]
    return distributions_figure(runs, reference, metrics, out, title=f"{title}, {tire} tyre", dpi=dpi)
