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
from matplotlib.text import Text  # noqa: E402

from qvm import plots  # noqa: E402
from qvm.parameters import PARAMETER_NAMES  # noqa: E402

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
            box, frame = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
            assert frame.x0 - TOL <= box.x0 and box.x1 <= frame.x1 + TOL, "legend outside its axes"
            assert frame.y0 - TOL <= box.y0 and box.y1 <= frame.y1 + TOL, "legend outside its axes"
            boxes += [
                (f"legend {t.get_text()!r}", "inside", ax, t.get_window_extent(renderer))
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
    save = plots._save

    def checked_save(fig, path, dpi):
        fig.set_dpi(dpi)
        check_layout(fig)
        saved.append(fig)
        return save(fig, path, dpi)

    monkeypatch.setattr(plots, "_save", checked_save)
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
        f"{m} [{plots.METRIC_UNITS[m]}]" for m in metrics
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
        plots._label(c) for c in ("a_s", "f_z", "travel")
    ]
    assert (
        len(figures[3].get_axes()[0].get_legend().get_texts()) == len(SPEEDS) + 2
    )  # f_z: static load, f_z = 0


def test_verification_figures(figures, tmp_path):
    series = _verification(np.random.default_rng(7))
    plots.verification_figure(series, ["z_s", "z_u"], tmp_path / "fig05.png", title="Fig. 5 — exact vs RK4")
    plots.verification_figure(series, ["v_s", "v_u"], tmp_path / "fig06.png", title="Fig. 6 — exact vs RK4")
    assert _is_png(tmp_path / "fig05.png") and _is_png(tmp_path / "fig06.png")
    assert [ax.get_ylabel() for ax in figures[1].axes] == [plots._label("v_s"), plots._label("v_u")]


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
