"""The figures of the ride stage: road spectra against the ISO 8608 classes, transmissibility with
the Wk weighting, a_w against speed with the ISO 2631-1 comfort bands, Sobol indices per class
and speed.

Every function takes arrays or tables as the ride stage wrote them (:mod:`qvm.stages.ride`) and
writes one PNG.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

from qvm.measures.comfort import COMFORT_BANDS
from qvm.plots import layout
from qvm.plots.artists import cell_labels
from qvm.road.iso8608 import ISO8608_CLASSES, ISO8608_N0
from qvm.vehicle.parameters import PARAMETER_NAMES

__all__ = ["road_psd_figure", "transmissibility_figure", "comfort_figure", "ride_sobol_figure"]

# the ISO 8608 class limits lie a factor CLASS_HALF_WIDTH either side of the geometric means
CLASS_HALF_WIDTH = 2.0
CLASS_COLOURS = colormaps["viridis"](np.linspace(0, 0.85, len(ISO8608_CLASSES)))
# a comfort band's shade, least to most severe, and how far up the axes the band labels sit
COMFORT_SHADES = colormaps["RdYlGn_r"](np.linspace(0.1, 0.9, len(COMFORT_BANDS)))
# a round tick closer than this (in ln) to a comfort band limit is left out: 0.3 next to 0.315
TICK_CLEARANCE = 0.15
# the ride metrics' axis labels
RIDE_LABELS = {
    "rms_body_acc": "RMS a_s [m/s²]",
    "rms_weighted_body_acc": "a_w [m/s²]",
    "rms_tire_force": "RMS f_tire [N]",
    "dlc": "DLC [-]",
    "rms_travel": "RMS travel [m]",
    "contact_loss_s": "time off the road [s]",
}


def _class_colour(road_class):
    return CLASS_COLOURS[list(ISO8608_CLASSES).index(road_class)]


def road_psd_figure(psds, *, band, waviness, path, title, dpi=120):
    """Welch PSD of generated roads against the ISO 8608 classes, log-log.

    Parameters
    ----------
    psds : dict of str to (ndarray, ndarray)
        Class letter to spatial frequency n [cycles/m] and one-sided PSD G_d [m^3] of its road.
    band : (float, float)
        Spatial band of the roads. [cycles/m]
    waviness : float
        w of the class bands. [-]
    """
    fig, axes = layout.panels(1, 1, panel=(6.4, 4.2), margins=(0.95, 0.55, 0.6, 0.6))
    ax = axes[0, 0]
    n = np.geomspace(band[0], band[1], 200)
    shape = (n / ISO8608_N0) ** -waviness
    highest = max(list(ISO8608_CLASSES).index(c) for c in psds)
    shown = list(ISO8608_CLASSES)[: min(highest + 2, len(ISO8608_CLASSES))]
    for k, letter in enumerate(shown):
        mean = ISO8608_CLASSES[letter]
        ax.fill_between(
            n,
            mean / CLASS_HALF_WIDTH * shape,
            mean * CLASS_HALF_WIDTH * shape,
            color="0.88" if k % 2 else "0.95",
            lw=0,
            zorder=0,
        )
        ax.plot(n, mean * shape, color="0.45", lw=0.8, ls="--", zorder=1)
        ax.text(band[1] * 1.08, mean * shape[-1], letter, va="center", fontsize=9, color="0.3")
    for letter, (freq, psd) in psds.items():
        inside = (freq >= band[0]) & (freq <= band[1])
        ax.plot(freq[inside], psd[inside], color=_class_colour(letter), lw=1.0, label=f"class {letter}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(band[0], band[1])
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("displacement PSD G_d(n) [m³]")
    ax.grid(which="major", alpha=0.3)
    handles = [
        *ax.get_legend_handles_labels()[0],
        Line2D([], [], color="0.45", lw=0.8, ls="--"),
        Rectangle((0, 0), 1, 1, color="0.88"),
    ]
    labels = [*ax.get_legend_handles_labels()[1], "class geometric mean", "class limits (x/÷ 2)"]
    ax.legend(handles, labels, fontsize=8, loc="lower left")
    layout.suptitle(fig, title, fontsize=10)
    return layout.save(fig, path, dpi)


def transmissibility_figure(frequency, gains, wk, mode_hz, *, path, title, dpi=120):
    """|H| of body acceleration (with and without Wk), tyre force and travel per metre of road.

    Parameters
    ----------
    frequency : ndarray, shape (n_f,)
        [Hz]
    gains : dict of str to ndarray, shape (n_f,)
        ``a_s`` [1/s²], ``f_tire`` [N/m], ``travel`` [-]: magnitudes per metre of road height.
    wk : ndarray, shape (n_f,)
        |Wk| of ISO 2631-1. [-]
    mode_hz : (float, float)
        Body and wheel mode natural frequencies. [Hz]
    """
    fig, axes = layout.panels(
        3, 1, panel=(6.4, 2.0), gap=(0, 0.25), margins=(0.95, 0.75, 0.6, 0.6), sharex=True
    )
    a, f, t = axes[:, 0]
    a.loglog(frequency, gains["a_s"], color="tab:blue", label="|a_s / z_r|")
    a.loglog(frequency, gains["a_s"] * wk, color="tab:blue", ls="--", label="|Wk a_s / z_r|")
    a.set_ylabel("a_s per road\nheight [1/s²]")
    twin = a.twinx()
    twin.loglog(frequency, wk, color="tab:orange", lw=1.0, label="|Wk| (right axis)")
    twin.set_ylabel("|Wk| [-]", color="tab:orange")
    twin.tick_params(axis="y", colors="tab:orange")
    lines = [*a.get_legend_handles_labels()[0], *twin.get_legend_handles_labels()[0]]
    a.legend(lines, [line.get_label() for line in lines], fontsize=7.5, loc="lower center", ncols=3)
    f.loglog(frequency, gains["f_tire"], color="tab:red")
    f.set_ylabel("f_tire per road\nheight [N/m]")
    t.loglog(frequency, gains["travel"], color="tab:green")
    t.set_ylabel("travel per road\nheight [-]")
    t.set_xlabel("frequency f [Hz]")
    for ax in axes[:, 0]:
        ax.grid(which="major", alpha=0.3)
        for hz in mode_hz:
            ax.axvline(hz, color="0.4", lw=0.8, ls=":")
    for name, hz in zip(("body mode", "wheel mode"), mode_hz, strict=True):
        a.text(hz, 1.02, f"{name} {hz:.2f} Hz", transform=a.get_xaxis_transform(), ha="center", fontsize=7.5)
    a.set_xlim(frequency[0], frequency[-1])
    layout.suptitle(fig, title, fontsize=10)
    return layout.save(fig, path, dpi)


def comfort_figure(reference, time_domain, *, path, title, dpi=120):
    """a_w against speed per class (spectral, linear model) over the ISO 2631-1 comfort bands,
    with the time-domain values of each tyre model as markers.

    Parameters
    ----------
    reference : DataFrame
        ``road``, ``speed_kmh`` [km/h], ``rms_weighted_body_acc`` [m/s²] (``ride/reference.parquet``).
    time_domain : DataFrame or None
        ``road``, ``speed_kmh``, ``tire``, ``rms_weighted_body_acc`` (``ride/time_domain.parquet``).
    """
    fig, axes = layout.panels(1, 1, panel=(6.0, 4.2), margins=(0.85, 1.85, 0.6, 1.1))
    ax = axes[0, 0]
    values = [reference["rms_weighted_body_acc"].to_numpy()]
    if time_domain is not None:
        values.append(time_domain["rms_weighted_body_acc"].to_numpy())
    low, high = min(v.min() for v in values) / 1.5, max(v.max() for v in values) * 1.5
    limits = [max(limit, low) for limit, _ in COMFORT_BANDS] + [max(high, COMFORT_BANDS[-1][0] * 1.5)]
    for k, (_, label) in enumerate(COMFORT_BANDS):
        lo, hi = limits[k], limits[k + 1]
        if hi <= low or lo >= high:
            continue
        ax.axhspan(lo, hi, color=COMFORT_SHADES[k], alpha=0.22, lw=0, zorder=0)
        middle = np.sqrt(max(lo, low) * min(hi, high))
        ax.text(1.02, middle, label, transform=ax.get_yaxis_transform(), va="center", fontsize=8)
    markers = {"linear": ("o", "full"), "liftoff": ("^", "none")}
    for road_class, rows in reference.groupby("road", sort=False):
        rows = rows.sort_values("speed_kmh")
        colour = _class_colour(road_class)
        ax.plot(
            rows["speed_kmh"],
            rows["rms_weighted_body_acc"],
            color=colour,
            lw=1.4,
            label=f"class {road_class}",
        )
        if time_domain is None:
            continue
        for tire, (marker, fill) in markers.items():
            td = time_domain[(time_domain["road"] == road_class) & (time_domain["tire"] == tire)]
            ax.plot(
                td["speed_kmh"],
                td["rms_weighted_body_acc"],
                ls="none",
                marker=marker,
                fillstyle=fill,
                color=colour,
                ms=5,
            )
    ax.set_yscale("log")
    ax.set_ylim(low, high)
    # ticks at the band limits, and at 1, 3, 5 x 10^k away from them, as plain numbers
    limits_drawn = [limit for limit, _ in COMFORT_BANDS[1:]]
    round_ticks = [f * 10.0**k for k in range(-2, 2) for f in (1, 3, 5)]
    ticks = limits_drawn + [
        t for t in round_ticks if min(abs(np.log(t / b)) for b in limits_drawn) > TICK_CLEARANCE
    ]
    ax.yaxis.set_major_locator(FixedLocator([t for t in sorted(ticks) if low <= t <= high]))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("a_w, ISO 2631-1 Wk-weighted RMS body acceleration [m/s²]", fontsize=8.5)
    ax.grid(which="both", alpha=0.25)
    handles, labels = ax.get_legend_handles_labels()
    handles += [Line2D([], [], color="0.3", lw=1.4)]
    labels += ["spectral, linear model"]
    if time_domain is not None:
        for tire, (marker, fill) in markers.items():
            handles.append(Line2D([], [], ls="none", marker=marker, fillstyle=fill, color="0.3"))
            labels.append(f"time domain, {tire} tyre")
    layout.bottom_legend(fig, handles, labels, fontsize=7.5, ncols=4, frameon=False)
    layout.suptitle(fig, title, fontsize=10)
    return layout.save(fig, path, dpi)


def _index(value) -> str:
    """An index to two decimals, without the sign of a value that rounds to 0."""
    text = f"{value:.2f}"
    return text.lstrip("-") if float(text) == 0 else text


TIRE_LABELS = {"linear": "linear (spectral)", "liftoff": "lift-off (time domain)"}
# the grey of a cell with no index (a metric the tyre model has no value of) or a degenerate case
MISSING_GREY, DEGENERATE_GREY = "0.93", "0.8"


def ride_sobol_figure(indices, *, path, title, degenerate=None, dpi=120):
    """ST of every parameter per class, speed and tyre model as a heat map, one per metric; each
    cell reads "ST (S1)".

    Rows are (class, speed), each with one row per tyre model in the table (the linear tyre by
    the spectral route, the lift-off tyre from the time domain), so the two tyres of a case sit
    next to each other; a thin white line separates the cases. A metric a tyre model has no
    index of (contact_loss_s of the linear tyre) is a light grey "-"; a degenerate case (one
    value in most runs, e.g. never off the road) is grey with its numbers, not coloured by ST.

    Parameters
    ----------
    indices : DataFrame
        ``ride/indices.parquet``: speed_kmh, road, tire, metric, parameter, S1, ST.
    degenerate : dict, optional
        (road, speed_kmh, tire, metric) to the reason the case is degenerate
        (:func:`qvm.report.ride.degenerate_cases`).
    """
    degenerate = degenerate or {}
    metrics = list(dict.fromkeys(indices["metric"]))
    tires = [t for t in TIRE_LABELS if t in set(indices["tire"])]
    cases = indices[["road", "speed_kmh"]].drop_duplicates().sort_values(["road", "speed_kmh"])
    rows = [(r, v, t) for r, v in cases.itertuples(index=False) for t in tires]
    labels = [
        f"{r} {v:g} km/h, {TIRE_LABELS[t]}" if len(tires) > 1 else f"{r} {v:g} km/h" for r, v, t in rows
    ]
    names = list(PARAMETER_NAMES)
    height = 0.22 * len(rows)
    left = 1.05 if len(tires) == 1 else 2.0
    fig, axes = layout.panels(
        1, len(metrics), panel=(3.0, max(height, 1.5)), gap=(0.25, 0), margins=(left, 0.9, 0.75, 0.6)
    )
    image = None
    index = pd.MultiIndex.from_tuples(rows, names=["road", "speed_kmh", "tire"])
    for ax, metric in zip(axes[0], metrics, strict=True):
        table = indices[indices["metric"] == metric]
        st, s1 = (
            table.pivot_table(
                index=["road", "speed_kmh", "tire"], columns="parameter", values=key, dropna=False
            )
            .reindex(index=index, columns=names)
            .to_numpy()
            for key in ("ST", "S1")
        )
        flagged = np.array([(r, v, t, metric) in degenerate for r, v, t in rows])
        shown = np.where(flagged[:, None], np.nan, st)
        image = ax.imshow(shown, cmap="Blues", vmin=0, vmax=1, aspect="auto")
        missing = np.isnan(st).all(axis=1) & ~flagged
        for k in np.flatnonzero(flagged | missing):
            colour = DEGENERATE_GREY if flagged[k] else MISSING_GREY
            ax.axhspan(k - 0.5, k + 0.5, color=colour, lw=0, zorder=0.5)
        empty = np.isnan(st).all(axis=1)
        yy, xx = np.mgrid[: len(rows), : len(names)]
        cells = ~empty[yy.ravel()]
        texts = [
            f"{_index(a)} ({_index(b)})" for a, b in zip(st.ravel()[cells], s1.ravel()[cells], strict=True)
        ]
        colours = ["white" if v > 0.6 else "black" for v in np.nan_to_num(shown).ravel()[cells]]
        cell_labels(ax, xx.ravel()[cells], yy.ravel()[cells], texts, colours, fontsize=5.5)
        for k in np.flatnonzero(empty):
            r, v, t = rows[k]
            text = (
                f"degenerate: {degenerate[r, v, t, metric]}" if flagged[k] else f"no index for the {t} tyre"
            )
            ax.text((len(names) - 1) / 2, k, text, ha="center", va="center", fontsize=6, color="0.3")
        if len(tires) > 1:
            for k in range(len(tires), len(rows), len(tires)):
                ax.axhline(k - 0.5, color="white", lw=2.0)
        ax.set_xticks(range(len(names)), names, fontsize=8)
        ax.set_yticks(range(len(rows)), labels if ax is axes[0, 0] else [], fontsize=7)
        ax.set_title(RIDE_LABELS.get(metric, metric), fontsize=9)
    box = axes[0, -1].get_position()
    bar = fig.add_axes([box.x1 + 0.015, box.y0, 0.012, box.height])
    fig.colorbar(image, cax=bar).set_label("ST [-]", fontsize=8)
    note = "cells: ST (S1)"
    if degenerate:
        note += "; grey rows: degenerate (one value in most runs, e.g. never off the road), not ranked"
    layout.suptitle(fig, f"{title}\n{note}", fontsize=9)
    return layout.save(fig, path, dpi)
