"""qvm.measures.outputs: channels of eq. (9), (16), (17) and the metrics, on hand-made data; the ride
metrics of the solver loop against qvm.measures.comfort and numpy on the channels of the same run."""

import numpy as np
import pytest

from qvm.measures import outputs
from qvm.measures.columns import METRIC_DESCRIPTIONS, RIDE_METRIC_DESCRIPTIONS, STATIONARY_METRIC_NAMES
from qvm.measures.comfort import comfort_metrics, wk_magnitude
from qvm.measures.outputs import (
    CHANNEL_UNITS,
    METRIC_NAMES,
    METRIC_UNITS,
    RIDE_METRIC_NAMES,
    RIDE_METRIC_UNITS,
    channels,
    metrics,
)
from qvm.road import ISO8608Road, SineInTime, paper_road
from qvm.solve import simulate
from qvm.vehicle.model import frequency_response
from qvm.vehicle.parameters import LAJQI2012, Damper, Stop, Suspension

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
    assert METRIC_NAMES[len(DESIGN_METRICS) :] == (
        "contact_loss_s", "contact_loss_events", "max_compression", "max_extension", "peak_dlc",
    )  # fmt: skip
    assert METRIC_UNITS == {
        "peak_body_acc": "m/s^2", "rms_body_acc": "m/s^2", "peak_tire_force": "N",
        "min_tire_force": "N", "max_travel": "m", "contact_loss_s": "s", "contact_loss_events": "1",
        "max_compression": "m", "max_extension": "m", "peak_dlc": "1",
    }  # fmt: skip
    # the compiled loop accumulates all but the derived ones, in METRIC_NAMES order
    assert outputs.ACCUMULATED_METRIC_NAMES == METRIC_NAMES[:-1]
    assert outputs.N_METRICS == len(METRIC_NAMES) - 1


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
    # travel z_s - z_u = z_s: most extension 0.02 m, most compression 0.03 m (z_s = -0.03)
    assert m["max_extension"][0] == pytest.approx(0.02, rel=1e-14)
    assert m["max_compression"][0] == pytest.approx(0.03, rel=1e-14)
    assert m["peak_dlc"][0] == pytest.approx(0.002 * k_t / (9.81 * (m_s + m_u)), rel=1e-14)


def test_signed_travel_is_zero_when_one_direction_is_never_reached(table1):
    states = np.zeros((1, 4, 4))
    states[0, :, 1] = [0.0, 0.01, 0.02, 0.005]  # only extension
    m = metrics(table1, np.arange(4) * 0.1, np.zeros(4), states)
    assert m["max_compression"][0] == 0.0
    assert m["max_extension"][0] == pytest.approx(0.02, rel=1e-14)


@pytest.mark.parametrize("tire", ["linear", "liftoff"])
def test_solver_signed_travel_and_peak_dlc_match_the_array_metrics(tire):
    """The compiled loop's max_compression, max_extension and peak_dlc against the array metrics
    of its own full-rate states, for two vehicles of different mass."""
    params = np.array([LAJQI2012.parameters.as_array(), LAJQI2012.parameters.as_array() * [3, 2, 4, 4, 3]])
    result = simulate(params, paper_road(), 40, duration=6.0, tire=tire, keep_states=True)
    from qvm.vehicle.model import force_model  # the lift-off tyre's force laws for the array twin

    laws = None if tire == "linear" else force_model(None, tire)
    ref = metrics(params, result.timepts, result.road, result.states, laws)
    for name in ("max_compression", "max_extension", "peak_dlc", "max_travel"):
        np.testing.assert_allclose(result.metrics[name], ref[name], rtol=1e-12, err_msg=name)
    m = result.metrics
    np.testing.assert_allclose(
        m["max_travel"], np.maximum(m["max_compression"], m["max_extension"]), rtol=1e-15
    )
    np.testing.assert_allclose(
        m["peak_dlc"], m["peak_tire_force"] / (9.81 * (params[:, 3] + params[:, 4])), rtol=1e-15
    )
    assert (m["max_compression"] > 0).all() and (m["max_extension"] > 0).all()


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


# --- ride metrics ------------------------------------------------------------------------------


def test_ride_metric_names_units_and_classes():
    assert RIDE_METRIC_UNITS == {
        "rms_weighted_body_acc": "m/s^2", "vdv": "m/s^1.75", "mtvv": "m/s^2", "crest_factor": "1",
        "rms_tire_force": "N", "dlc": "1", "rms_travel": "m",
    }  # fmt: skip
    assert RIDE_METRIC_NAMES == tuple(RIDE_METRIC_UNITS)
    descriptions = {**METRIC_DESCRIPTIONS, **RIDE_METRIC_DESCRIPTIONS}
    assert list(descriptions) == [*METRIC_NAMES, *RIDE_METRIC_NAMES]
    for name, text in descriptions.items():
        kind = "stationary, t >= settle" if name in STATIONARY_METRIC_NAMES else "transient, whole run"
        assert text.endswith(kind), name
    assert set(STATIONARY_METRIC_NAMES) == {
        "rms_body_acc", "rms_weighted_body_acc", "crest_factor", "rms_tire_force", "dlc", "rms_travel",
    }  # fmt: skip


def test_ride_metrics_only_when_asked():
    kwargs = {"duration": 2.0, "keep_states": False}
    assert tuple(simulate(LAJQI2012, paper_road(), 20, **kwargs).metrics) == METRIC_NAMES
    both = simulate(LAJQI2012, paper_road(), 20, comfort=True, **kwargs).metrics
    assert tuple(both) == (*METRIC_NAMES, *RIDE_METRIC_NAMES)


# the suspension of tests/test_nonlinear.py: asymmetric damper, cubic bump stop, rebound stop
NONLINEAR = Suspension(
    damper=Damper.asymmetric(compression=3000.0, rebound=7000.0, reference=LAJQI2012.parameters.c_d),
    bump_stop=Stop(gap=0.03, stiffness=1.0e5, cubic=1.0e7),
    rebound_stop=Stop(gap=0.04, stiffness=1.0e5),
)
IN_LOOP_PATHS = {  # simulate() keywords of each compiled path
    "exact": {},
    "exact, lift-off tyre": {"tire": "liftoff"},
    "events": {"tire": "liftoff", "suspension": NONLINEAR},
}
RIDE_ROADS = {  # road, speed [km/h], settle [s]: the bumps (the tyre lifts off) and a random road
    "bumps 20 km/h": (paper_road(), 20.0, 1.5),
    "ISO C 72 km/h": (ISO8608Road("C", length=1000.0, seed=3), 72.0, 4.0),
}
# In the loop a_s = f_susp * (1/m_s), in the channels f_susp / m_s: one rounding apart. Wk's
# slowest pole lies 2e-3 inside the unit circle at 1 ms, so the recursion can amplify that by
# ~1e3, and the sums over 1e4 samples add ~1e2 roundings: ~1e-11 at worst (measured <= 6e-13)
IN_LOOP_RTOL = 1e-10


@pytest.mark.parametrize("road_key", list(RIDE_ROADS), ids=list(RIDE_ROADS))
@pytest.mark.parametrize("path", list(IN_LOOP_PATHS), ids=list(IN_LOOP_PATHS))
def test_in_loop_ride_metrics_equal_comfort_metrics_on_the_channels(table3, path, road_key):
    """The compiled Wk sections and sums against qvm.measures.comfort and numpy on the full-rate channels
    of the same run, for a batch that fills one lane block and part of the next."""
    bounds = np.array(list(table3.values()))
    params = bounds[:, 0] + np.random.default_rng(12).random((37, 5)) * (bounds[:, 1] - bounds[:, 0])
    road, speed, settle = RIDE_ROADS[road_key]
    result = simulate(params, road, speed, duration=12.0, settle=settle, comfort=True, **IN_LOOP_PATHS[path])
    ch = result.channels()
    expected = comfort_metrics(ch["a_s"], result.dt, settle)
    stationary = result.timepts >= settle
    expected["rms_tire_force"] = np.sqrt(np.mean(ch["f_tire"][:, stationary] ** 2, axis=1))
    expected["dlc"] = expected["rms_tire_force"] / (9.81 * (params[:, 3] + params[:, 4]))
    expected["rms_travel"] = np.sqrt(np.mean(ch["travel"][:, stationary] ** 2, axis=1))
    for name in RIDE_METRIC_NAMES:
        np.testing.assert_allclose(result.metrics[name], expected[name], rtol=IN_LOOP_RTOL, err_msg=name)
    if road_key.startswith("bumps") and "lift-off" in path:
        assert (result.metrics["contact_loss_events"] > 0).sum() >= 10  # the flight steps are covered


SINE_AMPLITUDE = 0.01  # [m]
SINE_SETTLE = 10.0  # [s]: the slowest transient, Wk's 0.4 Hz high pass, has decayed by e^-17


@pytest.mark.parametrize("frequency", [0.5, 1.0, 2.0, 5.0, 10.0, 20.0], ids=lambda f: f"{f} Hz")
def test_a_w_of_a_sine_is_wk_times_the_body_acceleration_gain(frequency):
    """Steady state on z_r = A sin(2 pi f t): a_w = |Wk| |H_as| A / sqrt 2. Exactly so with the
    digital Wk, |Wk| at the bilinear image (fs / pi) tan(pi f / fs), and the first-order-hold
    road's gain sinc^2(f dt) (rtol 1e-6: measured <= 3e-7, the hold's images and rounding);
    with the analog |Wk(f)| within the filter's 0.5 % (tests/test_comfort.py)."""
    dt = 1e-3
    periods = max(10, int(np.ceil(10 * frequency)))  # >= 10 s of whole periods after settling
    result = simulate(
        LAJQI2012,
        SineInTime(SINE_AMPLITUDE, 2 * np.pi * frequency),
        dt=dt,
        duration=SINE_SETTLE + periods / frequency - dt,  # the samples after settle: whole periods
        settle=SINE_SETTLE,
        comfort=True,
        keep_states=False,
    )
    gain = abs(frequency_response(LAJQI2012, [2 * np.pi * frequency], ["a_s"])[0, 0, 0])  # [1/s^2]
    warped = np.tan(np.pi * frequency * dt) / (np.pi * dt)
    a_w = result.metrics["rms_weighted_body_acc"][0]
    exact = wk_magnitude(warped) * gain * np.sinc(frequency * dt) ** 2 * SINE_AMPLITUDE / np.sqrt(2)
    assert a_w == pytest.approx(exact, rel=1e-6)
    assert a_w == pytest.approx(wk_magnitude(frequency) * gain * SINE_AMPLITUDE / np.sqrt(2), rel=5e-3)
    # a sampled sine peaks within (pi f dt)^2 / 2 of its amplitude
    assert result.metrics["crest_factor"][0] == pytest.approx(np.sqrt(2), rel=(np.pi * frequency * dt) ** 2)


# a road where the paper's vehicle keeps its tyre on the ground (DLC 0.09): every path integrates
# the same linear model
CONTACT_ROAD = ISO8608Road("B", length=1000.0, seed=11)
PATH_RTOL = {
    # the lift-off path in contact runs the same contact recurrence: rounding only
    "exact, lift-off tyre": ({"tire": "liftoff"}, 1e-13),
    # RK4 at omega h <= 0.2 on the same sampled road (qvm.solve.events.OMEGA_H_MAX): measured 7e-8
    "events": ({"method": "events"}, 1e-6),
    # the continuous road, whose kinks the 1 ms samples miss (the generated road is linear on a
    # 5.5 mm grid, 0.5 ms at 40 km/h): up to (omega dt)^2 / 12 = 3e-3 at the band's top, 31 Hz;
    # measured 2e-4, most of the energy lies far below
    "rk4": ({"method": "rk4"}, 2e-3),
}


@pytest.fixture(scope="module")
def contact_exact():
    return simulate(LAJQI2012, CONTACT_ROAD, 40, duration=12.0, settle=4.0, comfort=True, keep_states=False)


@pytest.mark.parametrize("path", list(PATH_RTOL), ids=list(PATH_RTOL))
def test_every_path_gives_the_ride_metrics_of_the_exact_path_where_they_coincide(contact_exact, path):
    changes, rtol = PATH_RTOL[path]
    assert contact_exact.metrics["min_tire_force"][0] > 0  # in contact throughout
    result = simulate(
        LAJQI2012, CONTACT_ROAD, 40, duration=12.0, settle=4.0, comfort=True, keep_states=False, **changes
    )
    for name in RIDE_METRIC_NAMES:
        np.testing.assert_allclose(result.metrics[name], contact_exact.metrics[name], rtol=rtol, err_msg=name)
