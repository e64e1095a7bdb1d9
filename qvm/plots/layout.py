"""What every figure shares: a grid of panels laid out in inches, titles, legends, axis labels of
the channels, and the atomic PNG write."""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from qvm.store import atomic_path

__all__ = ["LABELS", "STEPS", "figure", "panels", "suptitle", "bottom_legend", "save", "label"]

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
STEPS = (1, 2, 2.5, 5, 10)


def panels(nrows, ncols, *, panel, gap=(0.0, 0.0), margins, **kwargs):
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
    fig = figure((fig_width, fig_height))
    axes = fig.subplots(nrows, ncols, squeeze=False, gridspec_kw=gridspec, **kwargs)
    return fig, axes


def figure(size):
    """An empty figure of ``size`` (width, height) [in], drawn by Agg.

    Without pyplot, whose import costs a figure job a third of a second and whose figure registry
    would keep every figure until closed: this one is freed with its last reference.
    """
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)  # text is measured, and the PNG drawn, by Agg
    return fig


def suptitle(fig, text, **kwargs):
    """The figure title, 0.08 in below the top edge whatever the figure's height."""
    fig.suptitle(text, y=1 - 0.08 / fig.get_figheight(), va="top", **kwargs)


def bottom_legend(fig, handles, labels, **kwargs):
    """A legend under the axes, 0.06 in above the bottom edge."""
    fig.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.06 / fig.get_figheight()),
        **kwargs,
    )


def save(fig, path, dpi):
    # zlib level 1 rather than PIL's 6: a tenth of a second less for a large figure, files ~10 %
    # larger.
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", pil_kwargs={"compress_level": 1})
    return Path(path)


def label(channel):
    name, unit = LABELS[channel]
    return f"{name} [{unit}]"
