"""qvm.plots: every figure, on hand-made tables, has its texts inside the figure and clear of each
other and of the other panels.

The figures are laid out with fixed margins (no tight_layout, no bbox_inches="tight"), so nothing
moves a label out of the way at draw time: these tests are what checks the margins.
"""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection, PathCollection, PolyCollection  # noqa: E402
from matplotlib.container import BarContainer, ErrorbarContainer  # noqa: E402
from matplotlib.font_manager import FontProperties  # noqa: E402
from matplotlib.text import Text  # noqa: E402

from qvm import plots  # noqa: E402
from qvm.measures.columns import METRIC_UNITS  # noqa: E402
from qvm.plots import artists, layout  # noqa: E402
from qvm.vehicle.parameters import PARAMETER_NAMES  # noqa: E402

SPEEDS = (10.0, 20.0, 40.0)
METRICS = (
    "peak_body_acc",
    "rms_body_acc",
    "peak_tire_force",
    "min_tire_force",
    "max_travel",
    "contact_loss_s",
)
PNG = b"\x89PNG\r\n\x1a\n"
TOL = 0.5  # [px] boxes that only touch do not overlap
CLEAR = 0.05  # [in] space kept between a label and another axes
# Drawn data against the table: the values are copied into the artists, or offset by one addition
# (v - e, v + e, bar edges): one rounding of numbers of O(1), far below 1e-12 and far below a pixel.
DATA_ATOL = 1e-12


# --- hand-made tables, with wide tick labels (negative, five digits) ---------------------------


def _indices(rng, metrics=METRICS):
    rows = [
        dict(speed_kmh=v, metric=m, parameter=p, S1=s1, S1_conf=0.1 * rng.random(), ST=s1 + 0.05, ST_conf=0.1)
        for v in SPEEDS
        for m in metrics
        for p, s1 in zip(PARAMETER_NAMES, rng.uniform(-0.05, 0.8, len(PARAMETER_NAMES)), strict=True)
    ]
    return pd.DataFrame(rows)


def _indices_s2(rng, metrics=METRICS):
    names = list(PARAMETER_NAMES)
    rows = [
        dict(speed_kmh=v, metric=m, parameter_i=a, parameter_j=b, S2=rng.uniform(-0.3, 0.3), S2_conf=0.05)
        for v in SPEEDS
        for m in metrics
        for i, a in enumerate(names)
        for b in names[i + 1 :]
    ]
    return pd.DataFrame(rows)


def _convergence(rng, metrics=METRICS):
    rows = []
    for v in SPEEDS:
        for m in metrics:
            for n in (128, 256, 512, 1024):
                for p in PARAMETER_NAMES:
                    st = rng.uniform(-0.1, 1.1)
                    rows.append(
                        dict(speed_kmh=v, metric=m, n_base=n, parameter=p, S1=st - 0.1, ST=st, ST_conf=0.2)
                    )
    table = pd.DataFrame(rows)
    # a metric constant over the design at one speed: no index (and y ticks -0.04 ... 0.04)
    undefined = (table["metric"] == metrics[-1]) & (table["speed_kmh"] == SPEEDS[1])
    table.loc[undefined, ["S1", "ST", "ST_conf"]] = np.nan
    table["S1_conf"] = 0.1
    return table


def _channels(rng, t, scale=1.0):
    wave = np.sin(2 * np.pi * t / 3) * scale
    return dict(
        z_r=0.1 * np.clip(wave, 0, None),
        z_u=0.1 * wave,
        z_s=-0.1 * wave,
        v_u=wave,
        v_s=-wave,
        a_s=-40 * wave,
        f_tire=12000 * wave,
        f_z=3300 + 13000 * wave,
        travel=-0.055 * wave,
    )


def _oat(rng):
    t = np.linspace(0, 12, 400)
    frames = [
        pd.DataFrame(dict(parameter=p, level=level, value=value, speed_kmh=10.0, t=t, **_channels(rng, t, k)))
        for p in PARAMETER_NAMES
        for (level, value, k) in (
            ("lower", 35000.0, 0.8),
            ("reference", 55227.0, 1.0),
            ("upper", 120000.0, 1.2),
        )
    ]
    return pd.concat(frames, ignore_index=True)


def _speeds(rng):
    t = np.linspace(0, 12, 400)
    return {
        v: pd.concat(
            [
                pd.DataFrame(dict(tire=tire, speed_kmh=v, t=t, **_channels(rng, t, k)))
                for tire, k in (("linear", 1.0), ("liftoff", 0.9))
            ],
            ignore_index=True,
        )
        for v in SPEEDS
    }


def _verification(rng):
    t = np.linspace(0, 20, 400)
    return pd.concat(
        [pd.DataFrame(dict(method=m, t=t, **_channels(rng, t))) for m in ("exact", "rk4")], ignore_index=True
    )


# --- what each figure must satisfy -----------------------------------------------------------


def _shown(text):
    return text.get_visible() and text.get_text().strip() != ""


def _axis_texts(axis):
    """Tick labels drawn on the axis (in the view), its label and offset text."""
    locs = axis.get_majorticklocs()
    low, high = sorted(axis.get_view_interval())
    eps = 1e-9 * max(abs(low), abs(high), 1.0)
    texts = []
    for tick, loc in zip(axis.get_major_ticks(len(locs)), locs, strict=True):
        if low - eps <= loc <= high + eps:
            texts += [tick.label1, tick.label2]
    return [t for t in [*texts, axis.label, axis.offsetText] if _shown(t)]


def _overlap(a, b, clear=-TOL):
    """Whether boxes ``a`` and ``b`` come closer than ``clear`` pixels."""
    return a.x0 < b.x1 + clear and b.x0 < a.x1 + clear and a.y0 < b.y1 + clear and b.y0 < a.y1 + clear


def check_layout(fig):
    """Texts inside the figure, clear of each other; labels and titles clear of other axes."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = []  # (what, where: "outside" its axes, "inside" it or "figure", owner axes, bbox)
    for ax in fig.axes:
        texts = [c for c in ax.get_children() if isinstance(c, Text) and _shown(c)]  # titles, ax.text
        outside = _axis_texts(ax.xaxis) + _axis_texts(ax.yaxis) + [t for t in texts if t not in ax.texts]
        boxes += [(repr(t.get_text()), "outside", ax, t.get_window_extent(renderer)) for t in outside]
        boxes += [
            (repr(t.get_text()), "inside", ax, t.get_window_extent(renderer)) for t in ax.texts if _shown(t)
        ]
        legend = ax.get_legend()
        if legend is not None:
            # a legend sits wholly inside its axes, or wholly beside them (clear of every axes)
            box, frame = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
            inside = frame.x0 - TOL <= box.x0 and box.x1 <= frame.x1 + TOL
            inside &= frame.y0 - TOL <= box.y0 and box.y1 <= frame.y1 + TOL
            assert inside or not _overlap(box, frame), "legend partly over its axes"
            boxes += [
                (
                    f"legend {t.get_text()!r}",
                    "inside" if inside else "outside",
                    ax,
                    t.get_window_extent(renderer),
                )
                for t in legend.get_texts()
            ]
    texts = [c for c in fig.get_children() if isinstance(c, Text) and _shown(c)]  # suptitle
    boxes += [(f"figure text {t.get_text()!r}", "figure", None, t.get_window_extent(renderer)) for t in texts]
    legends = [
        ("figure legend", "figure", None, legend.get_window_extent(renderer)) for legend in fig.legends
    ]

    page = fig.bbox
    for name, _, _, box in boxes + legends:
        assert page.x0 - 1 <= box.x0 and box.x1 <= page.x1 + 1, f"{name} leaves the figure sideways"
        assert page.y0 - 1 <= box.y0 and box.y1 <= page.y1 + 1, f"{name} leaves the figure at top or bottom"
    for i, (name_a, _, _, a) in enumerate(boxes):
        for name_b, _, _, b in boxes[i + 1 :]:
            assert not _overlap(a, b), f"{name_a} overlaps {name_b}"
    for name, where, owner, box in boxes + legends:
        if where == "inside":
            continue
        for ax in fig.axes:
            if ax is not owner and ax.get_visible() and ax.axison:
                frame = ax.get_window_extent(renderer)
                assert not _overlap(box, frame, CLEAR * fig.dpi), f"{name} overlaps (or touches) another axes"


@pytest.fixture
def figures(monkeypatch):
    """The figures the plots functions save, checked before they are written and closed."""
    saved = []
    save = layout.save

    def checked_save(fig, path, dpi):
        fig.set_dpi(dpi)
        check_layout(fig)
        saved.append(fig)
        return save(fig, path, dpi)

    monkeypatch.setattr(layout, "save", checked_save)
    return saved


def _is_png(path):
    return path.read_bytes()[:8] == PNG and path.stat().st_size > 10_000


# --- the figures ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("metrics", "dpi"), [(METRICS, 120), (METRICS[:5], 50)], ids=["six metrics", "five metrics, 50 dpi"]
)
def test_sobol_figures(figures, tmp_path, metrics, dpi):
    rng = np.random.default_rng(3)
    title = "study: Sobol indices, N = 1024, linear tyre"
    plots.sobol_indices_figure(_indices(rng, metrics), tmp_path / "indices.png", title=title, dpi=dpi)
    plots.sobol_s2_figure(_indices_s2(rng, metrics), tmp_path / "s2.png", title=title, dpi=dpi)
    plots.sobol_convergence_figure(
        _convergence(rng, metrics), tmp_path / "convergence.png", title=title, dpi=dpi
    )
    assert all(_is_png(tmp_path / f"{name}.png") for name in ("indices", "s2", "convergence"))
    indices, s2, convergence = figures
    # every panel, titled and labelled
    assert sum(ax.axison for ax in indices.axes) == len(metrics)
    assert [ax.get_title() for ax in indices.axes[: len(metrics)]] == [
        f"{m} [{METRIC_UNITS[m]}]" for m in metrics
    ]
    assert all(ax.get_ylabel() == "Sobol index [-]" for ax in indices.axes[: len(metrics)])
    labels = [t.get_text() for t in indices.legends[0].get_texts()]
    assert labels == [f"{k}, {v:g} km/h" for v in SPEEDS for k in ("S1", "ST")]
    assert len(s2.axes) == len(metrics) * len(SPEEDS) + 1  # and the colour bar
    assert s2.axes[-1].get_ylabel() == "S2 [-]"
    assert len(convergence.axes) == len(metrics) * len(SPEEDS)
    assert [t.get_text() for t in convergence.legends[0].get_texts()] == [f"ST {p}" for p in PARAMETER_NAMES]
    assert [ax.get_xlabel() for ax in convergence.axes[-len(SPEEDS) :]] == ["base samples N [-]"] * 3
    assert [t.get_text() for t in convergence.axes[-1].get_xticklabels()] == ["128", "256", "512", "1024"]
    assert any("undefined" in t.get_text() for ax in convergence.axes for t in ax.texts)


def test_sobol_s2_labels_every_pair(figures, tmp_path):
    table = _indices_s2(np.random.default_rng(4))
    plots.sobol_s2_figure(table, tmp_path / "s2.png", title="t")
    (fig,) = figures
    first = fig.axes[0]  # peak_body_acc at 10 km/h, ten pairs
    (labels,) = [c for c in first.collections if len(c.get_paths()) == 10]
    expected = table[(table["metric"] == METRICS[0]) & (table["speed_kmh"] == SPEEDS[0])]
    names = list(PARAMETER_NAMES)
    cells = {(names.index(r.parameter_j), names.index(r.parameter_i)) for r in expected.itertuples()}
    assert {tuple(xy) for xy in labels.get_offsets().astype(int)} == cells


def test_oat_figures(figures, tmp_path):
    series = _oat(np.random.default_rng(5))
    for channel in ("a_s", "f_z", "travel"):
        plots.oat_figure(
            series, channel, tmp_path / f"{channel}.png", title="Fig. 12 — one parameter at a time, 10 km/h"
        )
        assert _is_png(tmp_path / f"{channel}.png")
    for fig in figures:
        assert len(fig.axes) == len(PARAMETER_NAMES)
        assert all(len(ax.get_legend().get_texts()) == 3 for ax in fig.axes)
        assert fig.axes[-1].get_xlabel() == "time t [s]"


def test_speed_figures(figures, tmp_path):
    tables = _speeds(np.random.default_rng(6))
    plots.tire_models_figure(tables, tmp_path / "tire_models.png")
    frames = {v: t[t["tire"] == "linear"] for v, t in tables.items()}
    for channel in ("z_r", "a_s", "f_z", "travel"):
        kwargs = {"static_load": 3277.0} if channel == "f_z" else {}
        plots.speeds_figure(
            frames,
            channel,
            tmp_path / f"{channel}.png",
            title="Fig. 10 — total vertical tyre force",
            **kwargs,
        )
    assert all(_is_png(p) for p in tmp_path.glob("*.png"))
    tire_models = figures[0]
    assert len(tire_models.axes) == 9
    assert [ax.get_title() for ax in tire_models.axes[:3]] == ["10 km/h", "20 km/h", "40 km/h"]
    assert [ax.get_ylabel() for ax in tire_models.axes[::3]] == [
        layout.label(c) for c in ("a_s", "f_z", "travel")
    ]
    assert (
        len(figures[3].get_axes()[0].get_legend().get_texts()) == len(SPEEDS) + 2
    )  # f_z: static load, f_z = 0


def test_verification_figures(figures, tmp_path):
    series = _verification(np.random.default_rng(7))
    rk4 = series["method"] == "rk4"
    series.loc[rk4, "z_s"] -= 2e-8 * np.sin(series.loc[rk4, "t"])  # exact - rk4 = 20 nm sin(t)
    plots.verification_figure(series, ["z_s", "z_u"], tmp_path / "fig05.png", title="Fig. 5 — exact vs RK4")
    plots.verification_figure(series, ["v_s", "v_u"], tmp_path / "fig06.png", title="Fig. 6 — exact vs RK4")
    assert _is_png(tmp_path / "fig05.png") and _is_png(tmp_path / "fig06.png")
    fig05, fig06 = figures
    assert [ax.get_ylabel() for ax in fig06.axes] == [
        layout.label("v_s"),
        layout.label("v_u"),
        "exact − rk4 [m/s]",
    ]
    # the difference panel of Fig. 5, in nm (no offset text): 20 sin(t) for z_s, 0 for z_u
    difference = fig05.axes[-1]
    assert difference.get_ylabel() == "exact − rk4 [nm]"
    t = series.loc[~rk4, "t"].to_numpy()
    z_s, z_u = (line.get_ydata() for line in difference.get_lines())
    np.testing.assert_allclose(z_s, 20 * np.sin(t), rtol=0, atol=1e-6)  # 1e-6 nm: rounding of 0.1 m
    np.testing.assert_allclose(z_u, 0, rtol=0, atol=1e-6)
    # the legends are under the panels, off every curve
    assert all(ax.get_legend() is None for ax in fig05.axes)
    assert [t.get_text() for t in fig05.legends[0].get_texts()] == [
        "exact solution",
        "rk4 solution",
        "exact − rk4, z_s",
        "exact − rk4, z_u",
    ]


def test_st_comparison_figure(figures, tmp_path):
    rng = np.random.default_rng(8)
    a = pd.concat([_indices(rng).assign(tire=tire) for tire in ("linear", "liftoff")], ignore_index=True)
    b = a.assign(ST=a["ST"] * 0.9)
    plots.st_comparison_figure(
        a, b, tmp_path / "st.png", labels=("run a: car", "run b: car"), title="ST of two runs"
    )
    assert _is_png(tmp_path / "st.png")
    (fig,) = figures
    assert len(fig.axes) == len(METRICS) * 2 * len(SPEEDS)
    assert fig.axes[0].get_title() == "10 km/h, linear tyre"


# --- the data drawn ---------------------------------------------------------------------------
# The Sobol figures draw with collections rather than ax.bar / ax.errorbar (see qvm.plots.artists): these
# tests read the bars, error bars, lines, markers and cells back and compare them with the table.


def _legend(fig):
    """The figure legend's handles by label."""
    legend = fig.legends[0]
    return dict(zip((t.get_text() for t in legend.get_texts()), legend.legend_handles, strict=True))


def _bars(collection):
    """Centre, bottom and top of each bar of a PolyCollection of ``(a, 0) (a, v) (b, v) (b, 0)``."""
    corners = np.array([path.vertices[:4] for path in collection.get_paths()])
    return corners[:, [0, 2], 0].mean(axis=1), corners[:, 0, 1], corners[:, 1, 1]


def _error_bars(collection):
    """Position, low and high end of each vertical segment, after checking the caps on both ends."""
    segments = [np.asarray(s) for s in collection.get_segments() if len(s) == 2]
    bars = [s for s in segments if s[0, 0] == s[1, 0]]
    caps = np.array([(s[:, 0].mean(), s[0, 1]) for s in segments if s[0, 1] == s[1, 1]])
    ends = np.array([(b[0, 0], y) for b in bars for y in b[:, 1]])
    assert len(caps) == len(ends), "a cap on each end of each error bar"
    distance = np.abs(ends[:, None, :] - caps[None, :, :]).max(axis=2).min(axis=1)
    assert np.all(distance <= DATA_ATOL), "each cap centred on an end of an error bar"
    return tuple(np.array([(b[0, 0], b[:, 1].min(), b[:, 1].max()) for b in bars]).T)


def test_sobol_indices_figure_draws_the_table(figures, tmp_path):
    table = _indices(np.random.default_rng(9))
    table.loc[3, "ST_conf"] = np.nan  # an interval not computed: its bar is drawn, its error bar not
    plots.sobol_indices_figure(table, tmp_path / "indices.png", title="t")
    (fig,) = figures
    names = list(PARAMETER_NAMES)
    legend = _legend(fig)
    for ax, metric in zip(fig.axes, METRICS, strict=True):
        # bars grouped by parameter; in each group the speeds left to right
        order = [(speed, name) for speed in SPEEDS for name in names]
        expected = table[table["metric"] == metric].set_index(["speed_kmh", "parameter"]).loc[order]
        group = np.array([names.index(name) for _, name in order])
        bar_collections = [c for c in ax.collections if isinstance(c, PolyCollection)]
        error_collections = [c for c in ax.collections if isinstance(c, LineCollection)]
        for kind, bars, errors in zip(("S1", "ST"), bar_collections, error_collections, strict=True):
            assert bars.get_hatch() == {"S1": None, "ST": "//"}[kind]
            centre, bottom, top = _bars(bars)
            np.testing.assert_allclose(
                top, expected[kind], rtol=0, atol=DATA_ATOL, err_msg=f"{metric} {kind}"
            )
            assert not bottom.any(), "bars start at 0"
            assert np.all(np.abs(centre - group) < 0.4), "each bar inside its parameter's group"
            assert np.all(np.diff(centre.reshape(len(SPEEDS), -1), axis=0) > 0), "speeds left to right"
            # error bars: value -/+ confidence half-width, on their bar; none where conf is NaN
            value, conf = expected[kind].to_numpy(), expected[f"{kind}_conf"].to_numpy()
            has_error = np.isfinite(conf)
            x, low, high = _error_bars(errors)
            np.testing.assert_allclose(x, centre[has_error], rtol=0, atol=DATA_ATOL)
            np.testing.assert_allclose(low, (value - conf)[has_error], rtol=0, atol=DATA_ATOL)
            np.testing.assert_allclose(high, (value + conf)[has_error], rtol=0, atol=DATA_ATOL)
            # a bar has its speed's colour in the legend
            legend_colors = [legend[f"{kind}, {speed:g} km/h"].get_facecolor() for speed in SPEEDS]
            np.testing.assert_allclose(bars.get_facecolor(), np.repeat(legend_colors, len(names), axis=0))
            # everything drawn is in view (the limits are set from the data, not autoscaled)
            y0, y1 = ax.get_ylim()
            assert y0 <= min(low.min(), top.min(), 0.0) and max(high.max(), top.max()) <= y1
    assert len(_error_bars(error_collections[1])[0]) == len(order)  # the NaN was in the first panel only


def test_sobol_s2_figure_without_second_order_says_so(figures, tmp_path):
    # sobol.second_order: false leaves indices_s2.parquet empty; the job must still write its figure
    empty = _indices_s2(np.random.default_rng(10)).iloc[:0]
    path = plots.sobol_s2_figure(empty, tmp_path / "s2.png", title="t")
    assert path.stat().st_size > 0
    (fig,) = figures
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert any("sobol.second_order: false" in text for text in texts)
    assert not any(ax.images for ax in fig.axes)


def test_sobol_s2_figure_draws_the_table(figures, tmp_path):
    table = _indices_s2(np.random.default_rng(10))
    plots.sobol_s2_figure(table, tmp_path / "s2.png", title="t")
    (fig,) = figures
    names = list(PARAMETER_NAMES)
    font = FontProperties(size=7)
    panels = iter(fig.axes[:-1])  # the last axes is the colour bar
    for metric in METRICS:
        for speed in SPEEDS:
            ax = next(panels)
            expected = table[(table["metric"] == metric) & (table["speed_kmh"] == speed)]
            rows = expected["parameter_i"].map(names.index).to_numpy()
            cols = expected["parameter_j"].map(names.index).to_numpy()
            grid = np.full((len(names), len(names)), np.nan)
            grid[rows, cols] = expected["S2"]
            (image,) = ax.images
            np.testing.assert_allclose(image.get_array().filled(np.nan), grid, rtol=0, atol=DATA_ATOL)
            # each cell's text is its S2 to two decimals: the outline of that text, at that cell
            (labels,) = [c for c in ax.collections if isinstance(c, PathCollection)]
            cells = dict(zip(map(tuple, labels.get_offsets().astype(int)), labels.get_paths(), strict=True))
            for row, col, value in zip(rows, cols, expected["S2"], strict=True):
                outline = artists.centred_text_path(f"{value:.2f}", font)  # the same cached computation
                np.testing.assert_array_equal(cells[(col, row)].vertices, outline.vertices)
    vmax = max(0.05, np.abs(table["S2"]).max())  # colour scale symmetric about 0
    assert fig.axes[-1].get_ylim() == pytest.approx((-vmax, vmax))


def test_sobol_convergence_figure_draws_the_table(figures, tmp_path):
    table = _convergence(np.random.default_rng(11))
    plots.sobol_convergence_figure(table, tmp_path / "convergence.png", title="t")
    (fig,) = figures
    legend = _legend(fig)
    panels = iter(fig.axes)
    for metric in METRICS:
        for speed in SPEEDS:
            ax = next(panels)
            g = table[(table["metric"] == metric) & (table["speed_kmh"] == speed)]
            markers = [c for c in ax.collections if isinstance(c, PathCollection)]
            if g["ST"].isna().all():  # the undefined panel: nothing to mark
                assert not markers
                continue
            # in data coordinates: the ST lines with their error bars (solid), the S1 lines (dotted);
            # the grid lines are in axes coordinates
            solid, dotted = [c for c in ax.collections if c.get_transform() is ax.transData]
            lines = [(np.asarray(s), color) for s, color in zip(*_segments_and_colors(solid), strict=True)]
            lines = [(s, color) for s, color in lines if len(s) > 2]
            s1_lines = zip(*_segments_and_colors(dotted), strict=True)
            points = []
            for (name, p), (st_line, color), (s1_line, s1_color) in zip(
                g.groupby("parameter", sort=False), lines, s1_lines, strict=True
            ):
                p = p.sort_values("n_base")
                n = np.log2(p["n_base"].to_numpy(float))  # x: log2 N on a linear axis
                np.testing.assert_allclose(st_line, np.c_[n, p["ST"]], rtol=0, atol=DATA_ATOL, err_msg=name)
                np.testing.assert_allclose(s1_line, np.c_[n, p["S1"]], rtol=0, atol=DATA_ATOL, err_msg=name)
                # both lines in the parameter's colour in the legend
                legend_color = np.asarray(legend[f"ST {name}"].get_color())[0]
                np.testing.assert_allclose([color, s1_color], [legend_color] * 2, err_msg=name)
                points += list(zip(n, p["ST"], p["ST_conf"], strict=True))
            n, st, conf = np.array(points).T
            x, low, high = _error_bars(solid)
            np.testing.assert_allclose(x, n, rtol=0, atol=DATA_ATOL)
            np.testing.assert_allclose(low, st - conf, rtol=0, atol=DATA_ATOL)
            np.testing.assert_allclose(high, st + conf, rtol=0, atol=DATA_ATOL)
            np.testing.assert_allclose(markers[0].get_offsets(), np.c_[n, st], rtol=0, atol=DATA_ATOL)
            y0, y1 = ax.get_ylim()
            assert y0 <= low.min() and high.max() <= y1, "everything drawn is in view"


def _segments_and_colors(collection):
    segments = collection.get_segments()
    return segments, np.broadcast_to(collection.get_colors(), (len(segments), 4))


def test_st_comparison_figure_draws_the_tables(figures, tmp_path):
    a = _indices(np.random.default_rng(12))
    b = a.assign(ST=a["ST"] * 0.9, ST_conf=a["ST_conf"] * 0.5)
    plots.st_comparison_figure(a, b, tmp_path / "st.png", labels=("a", "b"), title="t")
    (fig,) = figures
    panels = iter(fig.axes)
    for metric in METRICS:
        for speed in SPEEDS:
            ax = next(panels)
            bars = [c for c in ax.containers if isinstance(c, BarContainer)]
            error_bars = [c for c in ax.containers if isinstance(c, ErrorbarContainer)]
            for run, container, errors in zip((a, b), bars, error_bars, strict=True):
                expected = run[(run["metric"] == metric) & (run["speed_kmh"] == speed)]
                expected = expected.set_index("parameter").loc[list(PARAMETER_NAMES)]
                heights = [bar.get_height() for bar in container]
                np.testing.assert_allclose(heights, expected["ST"], rtol=0, atol=DATA_ATOL)
                (vertical,) = errors.lines[2]
                ends = np.array([np.asarray(s)[:, 1] for s in vertical.get_segments()])
                low, high = expected["ST"] - expected["ST_conf"], expected["ST"] + expected["ST_conf"]
                np.testing.assert_allclose(ends.min(axis=1), low, rtol=0, atol=DATA_ATOL)
                np.testing.assert_allclose(ends.max(axis=1), high, rtol=0, atol=DATA_ATOL)


# --- degenerate metrics: not drawn, not in any scale, a note says why ---------------------------

DEGENERATE = {("min_tire_force", 10.0): "0 N in 98.8 % of runs", ("min_tire_force", 20.0): "0 N in every run"}


def _notes(ax):
    return [t.get_text() for t in ax.texts if "degenerate" in t.get_text()]


def test_index_bars_leave_out_degenerate_cases(figures, tmp_path):
    table = _indices(np.random.default_rng(13))
    flagged = (table["metric"] == "min_tire_force") & table["speed_kmh"].isin([10.0, 20.0])
    table.loc[flagged, ["ST", "ST_conf"]] = (15.0, 12.0)  # noise that would stretch the scale
    plots.sobol_indices_figure(table, tmp_path / "indices.png", title="t", degenerate=DEGENERATE)
    (fig,) = figures
    ax = fig.axes[METRICS.index("min_tire_force")]
    s1_bars, st_bars = [c for c in ax.collections if isinstance(c, PolyCollection)]
    centre, _, top = _bars(st_bars)
    expected = table[(table["metric"] == "min_tire_force") & (table["speed_kmh"] == 40.0)]
    np.testing.assert_allclose(top, expected["ST"], rtol=0, atol=DATA_ATOL)  # 40 km/h only
    assert ax.get_ylim()[1] < 2, "the degenerate values take no part in the scale"
    assert _notes(ax) == ["degenerate, not drawn:\n10 km/h: 0 N in 98.8 % of runs\n20 km/h: 0 N in every run"]
    assert all(not _notes(other) for other in fig.axes if other is not ax)


def test_s2_and_convergence_leave_out_degenerate_cases(figures, tmp_path):
    rng = np.random.default_rng(14)
    s2 = _indices_s2(rng)
    s2.loc[(s2["metric"] == "min_tire_force") & (s2["speed_kmh"] == 10.0), "S2"] = 1.03
    plots.sobol_s2_figure(s2, tmp_path / "s2.png", title="t", degenerate=DEGENERATE)
    plots.sobol_convergence_figure(_convergence(rng), tmp_path / "c.png", title="t", degenerate=DEGENERATE)
    heat, convergence = figures
    row = METRICS.index("min_tire_force")
    for fig in (heat, convergence):
        for c, speed in enumerate(SPEEDS):
            ax = fig.axes[row * len(SPEEDS) + c]
            reason = DEGENERATE.get(("min_tire_force", speed))
            assert _notes(ax) == ([f"degenerate, not drawn:\n{reason}"] if reason else [])
            if reason:  # nothing of the case is drawn
                assert not any(isinstance(c, PathCollection) for c in ax.collections)
                if fig is heat:
                    assert np.isnan(ax.images[0].get_array().filled(np.nan)).all()
    shown = ~s2["metric"].eq("min_tire_force") | s2["speed_kmh"].eq(40.0)
    vmax = max(0.05, np.abs(s2.loc[shown, "S2"]).max())  # 1.03 stretches nothing
    assert heat.axes[-1].get_ylim() == pytest.approx((-vmax, vmax))


def test_st_comparison_has_one_scale_per_row_and_leaves_out_degenerate_cases(figures, tmp_path):
    a = _indices(np.random.default_rng(15))
    a.loc[a["metric"] == "rms_body_acc", "ST"] *= 0.01  # a metric of small indices keeps its own scale
    b = a.assign(ST=a["ST"] * 0.9)
    degenerate = {("linear", "min_tire_force", 10.0): "A: 0 N in 98.8 % of runs"}
    plots.st_comparison_figure(a, b, tmp_path / "st.png", labels=("a", "b"), title="t", degenerate=degenerate)
    (fig,) = figures
    grid = np.array(fig.axes).reshape(len(METRICS), len(SPEEDS))
    tops = [row[0].get_ylim()[1] for row in grid]
    assert all(ax.get_ylim() == row[0].get_ylim() for row in grid for ax in row)  # shared within a row
    assert tops[METRICS.index("rms_body_acc")] < 0.2 * tops[METRICS.index("peak_body_acc")]
    flagged = grid[METRICS.index("min_tire_force"), 0]
    assert not flagged.containers and _notes(flagged) == ["degenerate, not drawn:\nA: 0 N in 98.8 % of runs"]
