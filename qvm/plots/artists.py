"""Collections that draw what many of matplotlib's per-item artists would, at a fraction of the cost.

The Sobol figures have up to 18 panels with 180 bars, their error bars, grid lines and cell labels.
Drawn with ``ax.bar(..., yerr=...)``, ``ax.grid``, ``ax.text`` and a tick per grid line, each bar, error
bar, tick and text is an artist of its own, and that per-artist cost was most of the seconds such a
figure took. Each function here draws the same as one collection; ``tests/test_plots.py`` reads the
data back from them and compares it with the tables drawn.
"""

from __future__ import annotations

import functools

import numpy as np
from matplotlib import rcParams
from matplotlib.collections import LineCollection, PathCollection, PolyCollection
from matplotlib.colors import to_rgba
from matplotlib.font_manager import FontProperties
from matplotlib.textpath import TextPath
from matplotlib.transforms import Affine2D

__all__ = ["bars", "error_bar_segments", "grid_lines", "cell_labels", "centred_text_path"]


def bars(ax, left, right, heights, **style):
    """What ``ax.bar`` draws for bars from 0 to ``heights``, as one PolyCollection.

    Bars whose height is not finite are left out. The axes' limits are not changed.

    Parameters
    ----------
    left, right : ndarray, shape (n_bars,)
        Edges of each bar. [x data units]
    heights : ndarray, shape (n_bars,)
        Height of each bar. [y data units]
    **style
        Keyword arguments of :class:`~matplotlib.collections.PolyCollection`.
    """
    shown = np.isfinite(heights)
    outlines = [
        ((a, 0), (a, v), (b, v), (b, 0))
        for a, b, v in zip(left[shown], right[shown], heights[shown], strict=True)
    ]
    return ax.add_collection(PolyCollection(outlines, **style), autolim=False)


def error_bar_segments(x, values, errors, cap):
    """Line segments of vertical error bars ``values -/+ errors`` with caps, as ``ax.errorbar`` draws.

    Points whose value or error is not finite get no bar.

    Parameters
    ----------
    x, values, errors : ndarray, shape (n_points,)
        Position, value and half-width of each bar. [data units]
    cap : float
        Half the width of a cap. [x data units]

    Returns
    -------
    list of ((float, float), (float, float))
        For each bar: the bar, then the lower and the upper cap.
    """
    segments = []
    for xc, v, e in zip(x, values, errors, strict=True):
        if np.isfinite(v) and np.isfinite(e):
            segments += [((xc, v - e), (xc, v + e))]
            segments += [((xc - cap, v - e), (xc + cap, v - e)), ((xc - cap, v + e), (xc + cap, v + e))]
    return segments


def grid_lines(ax, xs=(), ys=(), *, zero_line=False):
    """Grid lines at data positions ``xs`` (vertical) and ``ys`` (horizontal) in the style of
    ``ax.grid(alpha=0.3)``, and with ``zero_line`` what ``ax.axhline(0, color="black", lw=0.5)``
    draws, as two collections.

    ``ax.grid`` draws a grid line with each tick, and ticks are most of what a small panel costs to
    draw: panels inside a grid of panels, whose tick labels are left out anyway, get the grid
    without the ticks.
    """
    grid = to_rgba(rcParams["grid.color"], alpha=0.3)
    style = dict(linestyles=rcParams["grid.linestyle"], zorder=0.5)
    if len(xs):
        vertical = LineCollection(
            [((x, 0), (x, 1)) for x in xs],
            colors=[grid],
            linewidths=rcParams["grid.linewidth"],
            transform=ax.get_xaxis_transform(),
            **style,
        )
        ax.add_collection(vertical, autolim=False)
    segments = [((0, y), (1, y)) for y in ys]
    colors = [grid] * len(ys)
    widths = [rcParams["grid.linewidth"]] * len(ys)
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
def centred_text_path(text, font):
    """The outline of ``text`` in ``font`` (FontProperties), centred on (0, 0). [pt]"""
    path = TextPath((0, 0), text, prop=font)
    (x0, y0), (x1, y1) = path.vertices.min(axis=0), path.vertices.max(axis=0)
    return path.transformed(Affine2D().translate(-(x0 + x1) / 2, -(y0 + y1) / 2))


def cell_labels(ax, xs, ys, texts, colors, fontsize):
    """Short texts centred on data points, as one collection of glyph outlines.

    Looks like ``ax.text(x, y, text, ha="center", va="center")`` for each, at a fraction of the cost
    (matplotlib lays out and draws each text on its own, ~1 ms each: a heat map of 180 values spent
    most of its time there).
    """
    font = FontProperties(size=fontsize)
    labels = PathCollection(
        [centred_text_path(text, font) for text in texts],
        offsets=np.c_[xs, ys],
        offset_transform=ax.transData,
        transform=Affine2D().scale(1 / 72) + ax.get_figure().dpi_scale_trans,  # glyphs in points
        facecolors=colors,
        edgecolors="none",
        zorder=3,
    )
    ax.add_collection(labels, autolim=False)
