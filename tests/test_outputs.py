"""qvm.outputs: channels of eq. (9), (16), (17) and the metrics, on hand-made data."""

import numpy as np
import pytest

from qvm import outputs
from qvm.outputs import CHANNEL_UNITS, METRIC_NAMES, METRIC_UNITS, channels, metrics
from qvm.parameters import LAJQI2012
from qvm.road import paper_road
from qvm.solve import simulate

# docs/design.md, section 2, in order
DESIGN_COLUMNS = ("t", "z_r", "z_u", "z_s", "v_u", "v_s", "a_u", "a_s", "f_tire", "f_z", "travel")
DESIGN_METRICS = ("peak_body_acc", "rms_body_acc", "peak_tire_force", "min_tire_force", "max_travel")
F_STATIC = 9.81 * (295 + 39)  # [N]


def test_channel_names_and_units_are_design_section_2():
    assert tuple(CHANNEL_UNITS) == DESIGN_COLUMNS
    assert CHANNEL_UNITS == {
        "t": "s", "z_r": "m", "z_u": "m", "z_s": "m", "v_u": "m/s", "v_s": "m/s",
        "a_u": "m/s^2", "a_s": "m/s^2", "f_tire": "N", "f_z": "N", "travel": "m",
    }  # fmt: skip


def test_metric_names_and_units():
    assert METRIC_NAMES[: len(DESIGN_METRICS)] == DESIGN_METRICS
    assert METRIC_NAMES[len(DESIGN_METRICS) :] == ("contact_loss_s", "contact_loss_events")
    assert METRIC_UNITS == {
        "peak_body_acc": "m/s^2", "rms_body_acc": "m/s^2", "peak_tire_force": "N",
        "min_tire_force": "N", "max_travel": "m", "contact_loss_s": "s", "contact_loss_events": "1",
    }  # fmt: skip


@pytest.fixture
def random_run(table1):
    """Two parameter sets, random states and road (no dynamics needed for the algebra)."""
    rng = np.random.default_rng(16)
    params = np.stack([table1, table1 * [1.5, 0.5, 1.2, 0.8, 1.1]])
    timepts = np.arange(50) * 1e-3
    z_r = rng.normal(scale=0.05, size=50)
    states = rng.normal(scale=[0.05, 0.05, 1.0, 1.0], size=(2, 50, 4))
    return params, timepts, z_r, states


def test_channels_are_eq9_eq16_eq17(random_run):
    params, timepts, z_r, states = random_run
    ch = channels(params, timepts, z_r, states)
    assert [name for name in ch if name in DESIGN_COLUMNS] == list(DESIGN_COLUMNS)
    for r, (k_s, c_d, k_t, m_s, m_u) in enumerate(params):
        z_u, z_s, v_u, v_s = states[r].T
        expected = {
            "t": timepts,
            "z_r": z_r,
            "z_u": z_u,
            "z_s": z_s,
            "v_u": v_u,
            "v_s": v_s,
            # eq. (9)
            "a_u": (k_t * (z_r - z_u) - k_s * (z_u - z_s) - c_d * (v_u - v_s)) / m_u,
            "a_s": (k_s * (z_u - z_s) + c_d * (v_u - v_s)) / m_s,
            "f_tire": k_t * (z_r - z_u),  # eq. (6)
            "f_z": 9.81 * (m_s + m_u) + k_t * (z_r - z_u),  # eq. (16)
            "travel": z_s - z_u,  # eq. (17)
        }
        for name, values in expected.items():
            assert ch[name].shape == (2, 50), name
            np.testing.assert_allclose(ch[name][r], values, rtol=1e-12, atol=1e-12, err_msg=name)


def test_accelerations_are_the_derivatives_of_the_simulated_velocities():
    """Central differences of the simulated v and z against the a and v channels: catches a
    sign or a factor in the channel formulas. Tolerance 0.2 % of the peak (O(dt^2) at 1 ms)."""
    result = simulate(LAJQI2012, paper_road(), 20, dt=1e-3, duration=12.0)
    ch = result.channels()
    for rate, of in (("a_u", "v_u"), ("a_s", "v_s"), ("v_u", "z_u"), ("v_s", "z_s")):
        derivative = (ch[of][0, 2:] - ch[of][0, :-2]) / 2e-3
        peak = np.abs(ch[rate][0]).max()
        np.testing.assert_allclose(ch[rate][0, 1:-1], derivative, rtol=0, atol=2e-3 * peak, err_msg=rate)


def _states_for_tire_force(f_z, k_t=201441.0):
    """States (1, n, 4) on a flat road (z_r = 0) whose total tyre force is f_z."""
    states = np.zeros((1, len(f_z), 4))
    states[0, :, 0] = (F_STATIC - np.asarray(f_z, dtype=float)) / k_t
    states[0, :, 1] = states[0, :, 0]  # no travel, no suspension force
    return states


CONTACT_CASES = {
    # f_z samples at dt = 1 s, expected time below zero (f_z linear between samples), events
    "never": ([5.0, 1.0, 0.0, 3.0], 0.0, 0),
    "touches zero": ([1.0, 0.0, 1.0], 0.0, 0),
    "one dip": ([1.0, -1.0, 1.0], 1.0, 1),
    "two dips": ([1.0, -1.0, -1.0, 1.0, 1.0, -3.0, 1.0], 0.5 + 1.0 + 0.5 + 0.75 + 0.75, 2),
    "starts negative": ([-1.0, 1.0, 1.0], 0.5, 1),
    "ends negative": ([1.0, 1.0, -1.0], 0.5, 1),
    "all negative": ([-1.0, -2.0, -1.0], 2.0, 1),
    "from zero down": ([0.0, -2.0, 0.0], 2.0, 1),
}


@pytest.mark.parametrize(("f_z", "loss_s", "events"), list(CONTACT_CASES.values()), ids=list(CONTACT_CASES))
def test_contact_loss_on_hand_made_tire_forces(table1, f_z, loss_s, events):
    states = _states_for_tire_force(f_z)
    timepts = np.arange(len(f_z), dtype=float)
    m = metrics(table1, timepts, np.zeros(len(f_z)), states)
    np.testing.assert_allclose(
        channels(table1, timepts, np.zeros(len(f_z)), states)["f_z"][0], f_z, atol=1e-9
    )
    assert m["contact_loss_s"][0] == pytest.approx(loss_s, abs=1e-9)
    assert m["contact_loss_events"][0] == events
    assert m["min_tire_force"][0] == pytest.approx(min(f_z), abs=1e-9)


def test_peak_rms_and_travel_on_hand_made_arrays(table1):
    k_s, c_d, k_t, m_s, m_u = table1
    n = 5
    states = np.zeros((1, n, 4))
    states[0, :, 1] = [0.0, 0.01, -0.03, 0.02, 0.0]  # z_s, wheel fixed, so travel = z_s
    z_r = np.array([0.0, 0.001, 0.0, -0.002, 0.0])
    m = metrics(table1, np.arange(n) * 0.1, z_r, states)
    a_s = -k_s * states[0, :, 1] / m_s
    assert m["peak_body_acc"][0] == pytest.approx(np.abs(a_s).max(), rel=1e-14)
    assert m["rms_body_acc"][0] == pytest.approx(np.sqrt(np.sum(a_s**2) / n), rel=1e-14)
    assert m["peak_tire_force"][0] == pytest.approx(0.002 * k_t, rel=1e-14)
    assert m["min_tire_force"][0] == pytest.approx(9.81 * (m_s + m_u) - 0.002 * k_t, rel=1e-14)
    assert m["max_travel"][0] == pytest.approx(0.03, rel=1e-14)


FRACTION_CASES = {
    "above": (1.0, 2.0, 0.0),
    "below": (-1.0, -2.0, 1.0),
    "down through zero": (1.0, -1.0, 0.5),
    "up through zero": (-1.0, 3.0, 0.25),
    "down to a quarter": (3.0, -1.0, 0.25),
    "zero to zero": (0.0, 0.0, 0.0),
    "zero down": (0.0, -1.0, 1.0),
    "up to zero": (-1.0, 0.0, 1.0),
}


@pytest.mark.parametrize(("a", "b", "fraction"), list(FRACTION_CASES.values()), ids=list(FRACTION_CASES))
def test_negative_fraction_of_a_linear_segment(a, b, fraction):
    assert outputs.negative_fraction(a, b) == pytest.approx(fraction, abs=1e-15)
