"""qvm.measures.comfort: the ISO 2631-1 Wk weighting against its table, and the comfort measures."""

import numpy as np
import pytest

from qvm.measures.comfort import (
    COMFORT_BANDS,
    comfort_label,
    comfort_metrics,
    crest_factor,
    mtvv,
    rms,
    settle_start,
    vdv,
    weight_acceleration,
    wk_magnitude,
    wk_sos,
)

# ISO 2631-1:1997 Table 3, Wk x 1000 at the nominal one-third-octave frequencies [Hz]
WK_TABLE = {
    0.5: 418, 0.63: 459, 0.8: 477, 1: 482, 1.25: 484, 1.6: 494, 2: 531, 2.5: 631, 3.15: 804,
    4: 967, 5: 1039, 6.3: 1054, 8: 1036, 10: 988, 12.5: 902, 16: 768, 20: 636, 25: 513,
    31.5: 405, 40: 314, 50: 246, 63: 186, 80: 132,
}  # fmt: skip
WK_RTOL = 0.01  # the bound; the table rounds to 3 digits (0.1 % to 0.4 %)
DT = 1e-3  # the solver's default step [s]


def test_wk_reproduces_the_standards_table():
    f = np.array(list(WK_TABLE))
    table = np.array(list(WK_TABLE.values())) / 1000
    np.testing.assert_allclose(wk_magnitude(f), table, rtol=WK_RTOL)
    assert np.max(np.abs(wk_magnitude(f) / table - 1)) < 0.003  # measured 0.28 % (80 Hz)


def test_wk_limits():
    """Band limits: |Wk| ~ f^2 well below f1 = 0.4 Hz, ~ f^-3 well above f2 = 100 Hz."""
    low = wk_magnitude([0.01, 0.02])
    assert low[1] / low[0] == pytest.approx(4.0, rel=1e-3)
    high = wk_magnitude([1e4, 2e4])
    assert high[1] / high[0] == pytest.approx(1 / 8, rel=1e-3)


def _sine_response(frequency, dt=DT, settle=10.0, periods=20):
    """Amplitude ratio of the filtered sine after ``settle`` s, over whole periods."""
    duration = settle + max(periods / frequency, 2.0)
    t = np.arange(int(round(duration / dt)) + 1) * dt
    out = weight_acceleration(np.sin(2 * np.pi * frequency * t), dt)
    keep = t >= settle
    n_period = int(round(1 / (frequency * dt)))
    n = (keep.sum() // n_period) * n_period
    return np.sqrt(2 * np.mean(out[keep][:n] ** 2))


@pytest.mark.parametrize("frequency", [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0, 80.0], ids=lambda f: f"{f} Hz")
def test_time_domain_filter_on_sines_is_the_bilinear_image_of_wk(frequency):
    """Bilinear transform: the digital gain at f is |Wk| at (fs / pi) tan(pi f / fs)."""
    fs = 1 / DT
    warped = fs / np.pi * np.tan(np.pi * frequency / fs)
    # a sine sampled a whole number of times per period; rtol 2e-3 covers that rounding
    # (periods of 1/f s sampled at 1 ms: at 40 Hz 25 samples) and the settled transient
    assert _sine_response(frequency) == pytest.approx(wk_magnitude(warped), rel=2e-3)


@pytest.mark.parametrize("frequency", [0.5, 1.0, 4.0, 8.0, 16.0, 31.5], ids=lambda f: f"{f} Hz")
def test_time_domain_filter_follows_wk_within_half_a_percent_to_31_5_hz(frequency):
    assert _sine_response(frequency) == pytest.approx(wk_magnitude(frequency), rel=5e-3)


def test_weighting_refuses_a_step_that_cannot_hold_the_band():
    with pytest.raises(ValueError, match="below twice the Wk band limit"):
        weight_acceleration(np.zeros(10), 0.01)
    with pytest.raises(ValueError, match="below twice the Wk band limit"):
        wk_sos(0.005)


def test_wk_sections_are_normalised_for_the_compiled_recursion():
    """The solver's loop runs b0 x + ..., - a1 y - a2 y: it needs a0 = 1 in every section."""
    sos = wk_sos(DT)
    assert sos.shape == (4, 6)
    np.testing.assert_array_equal(sos[:, 3], 1.0)
    # from rest, the response to a unit impulse is the product of the sections' responses
    impulse = np.zeros(64)
    impulse[0] = 1.0
    assert weight_acceleration(impulse, DT)[0] == pytest.approx(np.prod(sos[:, 0]), rel=1e-14)


SETTLE_CASES = {
    # settle [s], dt [s], first kept sample
    "zero": (0.0, 1e-3, 0),
    "on the grid": (2.0, 1e-3, 2000),
    "on the grid, rounded below": (0.3, 0.1, 3),  # 0.3 / 0.1 = 2.9999999999999996
    "between samples": (0.0014, 1e-3, 2),  # t = 0.001 < 0.0014 is dropped
    "just past a sample": (0.0020001, 1e-3, 3),
    "the last sample": (9.999, 1e-3, 9999),
}


@pytest.mark.parametrize(("settle", "dt", "start"), list(SETTLE_CASES.values()), ids=list(SETTLE_CASES))
def test_settle_start_is_the_first_sample_at_or_after_settle(settle, dt, start):
    assert settle_start(settle, dt, 10_000) == start


@pytest.mark.parametrize("settle", [-1e-3, float("nan"), float("inf"), 0.0095], ids=str)
def test_settle_start_refuses_a_time_outside_the_record(settle):
    with pytest.raises(ValueError, match=r"must lie in \[0, 0.009\] s"):
        settle_start(settle, 1e-3, 10)


AMPLITUDE = 1.3  # [m/s^2]
SINE_F = 5.0  # [Hz]: whole periods in every 1 s window, its peaks on samples of 1 ms
SINE_T = 10.0  # [s]


@pytest.fixture
def sine():
    t = np.arange(int(SINE_T / DT)) * DT  # 10 s, a whole number of periods
    return AMPLITUDE * np.sin(2 * np.pi * SINE_F * t)


def test_measures_of_a_sine_are_their_closed_forms(sine):
    """a_w = A / sqrt 2, VDV^4 = 3 A^4 T / 8, MTVV = a_w, crest factor sqrt 2 (sampled: exact sums)."""
    # the sums over a whole number of periods of sin^2 and sin^4 are exact: rounding only
    assert rms(sine, DT) == pytest.approx(AMPLITUDE / np.sqrt(2), rel=1e-12)
    assert vdv(sine, DT) == pytest.approx((3 * AMPLITUDE**4 * SINE_T / 8) ** 0.25, rel=1e-12)
    assert mtvv(sine, DT) == pytest.approx(AMPLITUDE / np.sqrt(2), rel=1e-9)
    assert crest_factor(sine, DT) == pytest.approx(np.sqrt(2), rel=1e-12)


def test_settling_time_drops_the_start(sine):
    shocked = sine.copy()
    shocked[:500] = 50.0  # a start-up transient in the first 0.5 s
    assert rms(shocked, DT, settle=0.5) == pytest.approx(AMPLITUDE / np.sqrt(2), rel=1e-12)
    assert vdv(shocked, DT, settle=0.5) == pytest.approx((3 * AMPLITUDE**4 * 9.5 / 8) ** 0.25, rel=1e-12)
    assert rms(shocked, DT) > 10


def test_stationary_measures_settle_and_transients_cover_the_whole_record(sine):
    """a_w and the crest factor drop t < settle; VDV (a dose) and MTVV keep the start-up shock."""
    shocked = sine.copy()
    shocked[:500] = 50.0
    settled = comfort_metrics(shocked, DT, settle=2.0)
    weighted = weight_acceleration(shocked, DT)
    assert settled["rms_weighted_body_acc"] == pytest.approx(rms(weighted[2000:], DT), rel=1e-12)
    assert settled["crest_factor"] == pytest.approx(crest_factor(weighted[2000:], DT), rel=1e-12)
    assert settled["vdv"] == pytest.approx(vdv(weighted, DT), rel=1e-12)
    assert settled["mtvv"] == pytest.approx(mtvv(weighted, DT), rel=1e-12)
    assert settled["mtvv"] > 5 * settled["rms_weighted_body_acc"]  # the shock is in MTVV


def test_mtvv_finds_a_one_second_burst():
    t = np.arange(20000) * DT
    a = 0.1 * np.sin(2 * np.pi * 5 * t)
    a[(t >= 7) & (t < 8)] *= 10  # one second at 1 m/s^2 amplitude
    assert mtvv(a, DT) == pytest.approx(1 / np.sqrt(2), rel=1e-9)
    assert rms(a, DT) < 0.2


def test_measures_are_batched_over_runs(sine):
    batch = np.stack([sine, 2 * sine])
    metrics = comfort_metrics(batch, DT, settle=2.0)
    for name, values in metrics.items():
        assert values.shape == (2,), name
        single = comfort_metrics(sine, DT, settle=2.0)[name]
        assert values[0] == pytest.approx(single, rel=1e-12), name
    assert metrics["rms_weighted_body_acc"][1] == pytest.approx(2 * metrics["rms_weighted_body_acc"][0])
    # a 5 Hz sine, weighted: a_w = |Wk(5 Hz)| A / sqrt 2 (Table 3: 1.039) within the filter's 0.5 %
    assert metrics["rms_weighted_body_acc"][0] == pytest.approx(1.039 * AMPLITUDE / np.sqrt(2), rel=5e-3)


@pytest.mark.parametrize(
    ("a_w", "label"),
    [
        (0.0, "not uncomfortable"),
        (0.3149, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.55, "fairly uncomfortable"),  # in 0.315-0.63 and 0.5-1: the more severe
        (0.9, "uncomfortable"),
        (1.3, "very uncomfortable"),
        (2.2, "extremely uncomfortable"),
        (10.0, "extremely uncomfortable"),
    ],
)
def test_comfort_labels_of_annex_c(a_w, label):
    assert comfort_label(a_w) == label


def test_comfort_labels_of_an_array():
    labels = comfort_label(np.array([[0.1, 0.7], [1.0, 3.0]]))
    assert labels.shape == (2, 2)
    assert labels[1, 0] == "uncomfortable"
    assert len(COMFORT_BANDS) == 6


def test_comfort_label_refuses_a_negative_value():
    with pytest.raises(ValueError, match="a_w must be finite and >= 0"):
        comfort_label(-0.1)
