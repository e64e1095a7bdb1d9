"""qvm.solve against analytic truth, against independent integrators, and against itself.

Truth used here (conftest.Truth): the transfer function of eq. (10) by a 2x2 complex solve,
closed-form responses to the sine and to the continuous cosine bumps, and a solve_ivp
integration of eq. (12) written in this file.
"""

import numpy as np
import pytest
import scipy.integrate

from qvm.measures import outputs
from qvm.measures.columns import STATIONARY_METRIC_NAMES
from qvm.measures.comfort import weight_acceleration
from qvm.road import ISO8608Road, SampledProfile, SineInTime, paper_road
from qvm.solve import LANES, METHODS, discretize, simulate, time_grid
from qvm.vehicle.parameters import LAJQI2012

DT = 1e-3  # the study's step [s]
SPEEDS = (10, 20, 40)  # [km/h]
SPEED_IDS = [f"{s} km/h" for s in SPEEDS]
# end of the first bump plus 0.5 s: windows for the slow reference integrators [s]
FIRST_BUMP_WINDOW = {10: 5.0, 20: 2.75, 40: 1.625}
# error of the exact path against the continuous road at dt = 1 ms: road sampling only [m]
SAMPLING_ERROR_1MS = {10: 1.0e-6, 20: 3.0e-6, 40: 8.0e-6}
REFERENCE = LAJQI2012.parameters


def _fit_sine(timepts, signal, omega):
    """Least-squares a sin(omega t) + b cos(omega t) + c; returns a + i b."""
    basis = np.column_stack([np.sin(omega * timepts), np.cos(omega * timepts), np.ones_like(timepts)])
    (a, b, _), *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return a + 1j * b


def _order(coarse_error, fine_error):
    return np.log2(coarse_error / fine_error)


# ---------------------------------------------------------------------------------------------
# 1. analytic truth


@pytest.fixture(scope="module", params=["exact", "rk4"])
def sine_run(request):
    """The paper's verification input 0.1 sin(2t), 40 s: the transient (body mode decays as
    exp(-6.7 t)) is gone by e^-160 before the fitting window starts."""
    return simulate(REFERENCE, SineInTime(0.1, 2.0), dt=DT, duration=40.0, method=request.param)


@pytest.mark.parametrize(("channel", "index"), [("z_u", 0), ("z_s", 1)], ids=["z_u", "z_s"])
def test_sine_steady_state_is_the_transfer_function(sine_run, truth, table1, channel, index):
    omega, amplitude = 2.0, 0.1
    gain = truth.transfer(table1, omega)[index]  # independent: (-w^2 M + i w C + K) Z = [k_t, 0]
    t = sine_run.timepts
    last = t >= t[-1] - 5 * (2 * np.pi / omega)  # the last five full periods
    fitted = _fit_sine(t[last], sine_run.states[0, last, index], omega) / amplitude
    # FOH sampling of the sine scales its amplitude by 1 - (omega dt)^2 / 12 = 1 - 3e-7
    assert abs(fitted) == pytest.approx(abs(gain), rel=1e-6)
    assert np.angle(fitted) == pytest.approx(np.angle(gain), abs=1e-6)
    assert abs(fitted - gain) <= 1e-6 * abs(gain)


def test_sine_transfer_function_values(truth, table1):
    """Sanity of the independent truth itself: at 2 rad/s, far below the body mode (14 rad/s),
    both masses follow the road almost rigidly, with a small phase lag."""
    gain = truth.transfer(table1, 2.0)
    np.testing.assert_allclose(np.abs(gain), 1.0, atol=0.03)
    assert np.all(np.angle(gain) < 0) and np.all(np.angle(gain) > -0.1)


@pytest.mark.parametrize("method", ["exact", "rk4"])
def test_step_settles_on_the_step_height(method):
    road = SampledProfile(distance=[0, 1, 1.01, 100], height=[0, 0, 0.05, 0.05])
    result = simulate(REFERENCE, road, 10, dt=DT, duration=30.0, method=method)
    final = result.states[0, -1]
    np.testing.assert_allclose(final[:2], [0.05, 0.05], rtol=0, atol=1e-9)
    np.testing.assert_allclose(final[2:], [0.0, 0.0], rtol=0, atol=1e-9)
    # and it really moved: the underdamped body mode (zeta 0.47) overshoots the step
    assert result.states[0, :, 1].max() > 0.05


def test_raised_start_is_static_equilibrium():
    road = SampledProfile([0.0, 50.0], [0.03, 0.03])
    result = simulate(REFERENCE, road, 20, dt=DT, duration=2.0, method="exact")
    np.testing.assert_allclose(result.states[0, :, :2], 0.03, rtol=0, atol=1e-15)
    np.testing.assert_allclose(result.states[0, :, 2:], 0.0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(result.metrics["min_tire_force"], 9.81 * (295 + 39), rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# 2. the exact path against integrators of the same piecewise-linear road


def _independent_sampled_reference(p, timepts, z_r, k_start, x_start, truth):
    """solve_ivp (DOP853) on eq. (12) with z_r = np.interp of the samples, one interval at a
    time from sample k_start, so no kink of the piecewise-linear road is stepped over."""
    A, B = truth.state_space(p)
    dt = timepts[1] - timepts[0]

    def rhs(t, x):
        return A @ x + B * np.interp(t, timepts, z_r)

    out = np.empty((timepts.size - k_start, 4))
    out[0] = x = np.asarray(x_start, dtype=float)
    for k in range(k_start, timepts.size - 1):
        sol = scipy.integrate.solve_ivp(
            rhs, (timepts[k], timepts[k + 1]), x, method="DOP853", rtol=1e-10, atol=1e-13, max_step=dt
        )
        assert sol.success, sol.message
        out[k + 1 - k_start] = x = sol.y[:, -1]
    return out


@pytest.mark.parametrize("speed", SPEEDS, ids=SPEED_IDS)
def test_exact_equals_an_independent_solve_ivp_on_the_sampled_road(speed, truth, table1, table2_bumps):
    duration = FIRST_BUMP_WINDOW[speed]
    result = simulate(REFERENCE, paper_road(), speed, dt=DT, duration=duration, method="exact")
    t = np.arange(round(duration / DT) + 1) * DT
    z_r = truth.bump_road(table2_bumps, speed, t)
    np.testing.assert_allclose(result.road, z_r, rtol=1e-13, atol=1e-18)
    # the road is exactly flat up to sample k_start, so the state is exactly zero there
    k_start = np.flatnonzero(z_r)[0] - 1
    np.testing.assert_array_equal(result.states[0, : k_start + 1], 0.0)
    reference = _independent_sampled_reference(table1, t, z_r, k_start, np.zeros(4), truth)
    np.testing.assert_allclose(result.states[0, k_start:, :2], reference[:, :2], rtol=0, atol=1e-8)
    np.testing.assert_allclose(result.states[0, k_start:, 2:], reference[:, 2:], rtol=0, atol=1e-7)


@pytest.mark.slow
@pytest.mark.parametrize("speed", SPEEDS, ids=SPEED_IDS)
def test_exact_equals_dop853_on_the_sampled_road(speed):
    """The in-package reference: DOP853 interval by interval on the same samples."""
    duration = FIRST_BUMP_WINDOW[speed]
    exact = simulate(REFERENCE, paper_road(), speed, dt=DT, duration=duration, method="exact")
    reference = simulate(
        REFERENCE,
        paper_road(),
        speed,
        dt=DT,
        duration=duration,
        method="DOP853",
        road_input="sampled",
        rtol=1e-10,
        atol=1e-13,
    )
    np.testing.assert_allclose(exact.states[0, :, :2], reference.states[0, :, :2], rtol=0, atol=1e-8)
    np.testing.assert_allclose(exact.states[0, :, 2:], reference.states[0, :, 2:], rtol=0, atol=1e-7)
    for name in outputs.METRIC_NAMES:
        np.testing.assert_allclose(exact.metrics[name], reference.metrics[name], rtol=1e-6, err_msg=name)


# ---------------------------------------------------------------------------------------------
# 2b. against the continuous road: the exact path's only error is the road sampling


@pytest.fixture(scope="module")
def continuous_truth(truth, table1, table2_bumps):
    """Closed-form states on the continuous cosine road, t = k * 0.5 ms, 12 s, per speed."""
    return {speed: truth.bump_response(table1, table2_bumps, speed, DT / 2, 24000) for speed in SPEEDS}


@pytest.fixture(scope="module")
def exact_runs():
    """Exact path at dt = 1 ms and 0.5 ms, 12 s, per speed."""
    return {
        (speed, dt): simulate(REFERENCE, paper_road(), speed, dt=dt, duration=12.0, method="exact")
        for speed in SPEEDS
        for dt in (DT, DT / 2)
    }


@pytest.mark.parametrize("speed", SPEEDS, ids=SPEED_IDS)
def test_exact_sampling_error_is_second_order(speed, exact_runs, continuous_truth):
    ref = continuous_truth[speed]
    coarse = np.abs(exact_runs[speed, DT].states[0, :, :2] - ref[::2, :2]).max()
    fine = np.abs(exact_runs[speed, DT / 2].states[0, :, :2] - ref[:, :2]).max()
    assert SAMPLING_ERROR_1MS[speed] / 2 < coarse < 2 * SAMPLING_ERROR_1MS[speed]
    assert 1.8 <= _order(coarse, fine) <= 2.2


@pytest.mark.parametrize("speed", SPEEDS, ids=SPEED_IDS)
@pytest.mark.parametrize(
    "metric", ["peak_body_acc", "rms_body_acc", "peak_tire_force", "min_tire_force", "max_travel"]
)
def test_exact_metrics_match_the_continuous_road(
    speed, metric, exact_runs, continuous_truth, truth, table1, table2_bumps
):
    """Metrics at dt = 1 ms within 0.1 % of the same metric of the closed-form solution on the
    same time grid."""
    states = continuous_truth[speed][::2]
    t = np.arange(states.shape[0]) * DT
    z_r = truth.bump_road(table2_bumps, speed, t)
    a_s = truth.body_acc(table1, states)
    f_z = truth.tire_force(table1, z_r, states)
    expected = {
        "peak_body_acc": np.abs(a_s).max(),
        "rms_body_acc": np.sqrt(np.mean(a_s**2)),
        "peak_tire_force": np.abs(f_z - 9.81 * (295 + 39)).max(),
        "min_tire_force": f_z.min(),
        "max_travel": np.abs(states[:, 1] - states[:, 0]).max(),
    }[metric]
    assert exact_runs[speed, DT].metrics[metric][0] == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("speed", SPEEDS, ids=SPEED_IDS)
def test_rk4_at_quarter_step_matches_the_continuous_road(speed, truth, table1, table2_bumps):
    """RK4 at dt/4 is the paper's method made accurate: within 1e-9 m of the closed form."""
    duration, h = FIRST_BUMP_WINDOW[speed], DT / 4
    n = round(duration / h)
    result = simulate(REFERENCE, paper_road(), speed, dt=h, duration=duration, method="rk4")
    ref = truth.bump_response(table1, table2_bumps, speed, h, n)
    np.testing.assert_allclose(result.states[0, :, :2], ref[:, :2], rtol=0, atol=1e-9)
    # velocities: RK4 drops order at the bump edges, where z_r'' jumps (1.4e-8 m/s at 40 km/h)
    np.testing.assert_allclose(result.states[0, :, 2:], ref[:, 2:], rtol=0, atol=1e-7)


@pytest.mark.slow
def test_dop853_on_the_continuous_road_matches_the_closed_form(truth, table1, table2_bumps):
    """Adaptive integration, restarted at the bump edges, must not step over the bump."""
    speed, duration = 40, FIRST_BUMP_WINDOW[40]
    result = simulate(REFERENCE, paper_road(), speed, dt=DT, duration=duration, method="DOP853")
    ref = truth.bump_response(table1, table2_bumps, speed, DT, round(duration / DT))
    np.testing.assert_allclose(result.states[0, :, :2], ref[:, :2], rtol=0, atol=1e-8)


def test_rk4_converges_at_fourth_order_on_the_sine(truth, table1):
    duration = 4.0
    errors = []
    for dt in (2e-3, 1e-3, 5e-4):
        n = round(duration / dt)
        result = simulate(REFERENCE, SineInTime(0.1, 2.0), dt=dt, duration=duration, method="rk4")
        ref = truth.sine_response(table1, 0.1, 2.0, dt, n)
        errors.append(np.abs(result.states[0, :, :2] - ref[:, :2]).max())
    orders = [_order(a, b) for a, b in zip(errors, errors[1:], strict=False)]
    assert errors[1] < 1e-9
    for order in orders:
        assert 3.7 <= order <= 4.3, (errors, orders)


def test_exact_on_the_sine_converges_at_second_order(truth, table1):
    """The sine is smooth, so the exact path's error is the first-order hold alone: O(dt^2)."""
    duration = 4.0
    errors = []
    for dt in (2e-3, 1e-3):
        result = simulate(REFERENCE, SineInTime(0.1, 2.0), dt=dt, duration=duration, method="exact")
        ref = truth.sine_response(table1, 0.1, 2.0, dt, round(duration / dt))
        errors.append(np.abs(result.states[0, :, :2] - ref[:, :2]).max())
    assert 1.8 <= _order(*errors) <= 2.2


# ---------------------------------------------------------------------------------------------
# 2c. batches, metrics-only runs, decimation, in-loop metrics

N_DRAWS = 70
BATCH_SIZES = (1, 31, 33, N_DRAWS)  # around and across the kernel's blocks of LANES runs


@pytest.fixture(scope="module")
def draws(table3):
    """Parameter sets drawn uniformly inside the ranges of Table 3, seeded."""
    rng = np.random.default_rng(20120915)
    bounds = np.array(list(table3.values()))
    return bounds[:, 0] + rng.random((N_DRAWS, 5)) * (bounds[:, 1] - bounds[:, 0])


@pytest.fixture(scope="module")
def one_by_one(draws):
    return [simulate(p, paper_road(), 40, dt=DT, duration=12.0, method="exact") for p in draws]


@pytest.fixture(scope="module")
def batch_run(draws):
    return simulate(draws, paper_road(), 40, dt=DT, duration=12.0, method="exact")


def test_lanes_are_32():
    assert LANES == 32


@pytest.mark.parametrize("n_runs", BATCH_SIZES, ids=[f"{n} runs" for n in BATCH_SIZES])
def test_batch_is_bit_identical_to_runs_one_by_one(n_runs, draws, one_by_one):
    batch = simulate(draws[:n_runs], paper_road(), 40, dt=DT, duration=12.0, method="exact")
    assert batch.states.shape == (n_runs, 12001, 4)
    for i in range(n_runs):
        np.testing.assert_array_equal(batch.states[i], one_by_one[i].states[0], err_msg=f"run {i}")
        for name in outputs.METRIC_NAMES:
            assert batch.metrics[name][i] == one_by_one[i].metrics[name][0], (i, name)


def test_metrics_only_run_gives_identical_metrics(draws, batch_run):
    lean = simulate(draws, paper_road(), 40, dt=DT, duration=12.0, method="exact", keep_states=False)
    assert lean.states is None
    for name in outputs.METRIC_NAMES:
        np.testing.assert_array_equal(lean.metrics[name], batch_run.metrics[name], err_msg=name)
    with pytest.raises(ValueError, match="keep_states=False"):
        lean.channels()


@pytest.mark.parametrize("decimate", [10, 7], ids=["decimate 10", "decimate 7 (uneven)"])
def test_decimated_states_are_every_nth_full_rate_state(decimate, draws, batch_run):
    thin = simulate(draws, paper_road(), 40, dt=DT, duration=12.0, method="exact", decimate=decimate)
    np.testing.assert_array_equal(thin.states, batch_run.states[:, ::decimate])
    np.testing.assert_array_equal(thin.timepts, batch_run.timepts[::decimate])
    np.testing.assert_array_equal(thin.road, batch_run.road[::decimate])
    for name in outputs.METRIC_NAMES:
        np.testing.assert_array_equal(thin.metrics[name], batch_run.metrics[name], err_msg=name)


@pytest.mark.parametrize("method", ["rk4", "RK45"])
def test_decimate_and_metrics_only_for_the_other_methods(method):
    kwargs = {"dt": 2e-3, "duration": 0.4, "method": method}
    full = simulate(REFERENCE, SineInTime(), **kwargs)
    thin = simulate(REFERENCE, SineInTime(), decimate=10, **kwargs)
    lean = simulate(REFERENCE, SineInTime(), keep_states=False, **kwargs)
    np.testing.assert_array_equal(thin.states, full.states[:, ::10])
    assert lean.states is None
    for name in outputs.METRIC_NAMES:
        np.testing.assert_array_equal(thin.metrics[name], full.metrics[name])
        np.testing.assert_array_equal(lean.metrics[name], full.metrics[name])


@pytest.fixture(scope="module")
def reference_runs():
    """The paper's vehicle on the paper's road, 12 s at 1 ms, per speed."""
    return {
        speed: simulate(REFERENCE, paper_road(), speed, dt=DT, duration=12.0, method="exact")
        for speed in SPEEDS
    }


def _assert_in_loop_metrics_equal_recomputed(result):
    recomputed = outputs.metrics(result.params, result.timepts, result.road, result.states)
    for name in outputs.METRIC_NAMES:
        np.testing.assert_allclose(
            result.metrics[name], recomputed[name], rtol=1e-9, atol=1e-15, err_msg=name
        )
    np.testing.assert_array_equal(result.metrics["contact_loss_events"], recomputed["contact_loss_events"])


def test_in_loop_metrics_equal_recomputed_metrics_for_a_batch(batch_run):
    assert (batch_run.metrics["contact_loss_events"] > 0).sum() >= 10  # the check covers contact loss
    _assert_in_loop_metrics_equal_recomputed(batch_run)


@pytest.mark.parametrize("speed", SPEEDS, ids=SPEED_IDS)
def test_in_loop_metrics_equal_recomputed_metrics_for_the_paper_vehicle(speed, reference_runs):
    _assert_in_loop_metrics_equal_recomputed(reference_runs[speed])


@pytest.mark.parametrize("speed", SPEEDS, ids=SPEED_IDS)
def test_contact_loss_matches_a_fine_grid_count(speed, reference_runs, truth, table1, table2_bumps):
    """Time with f_z < 0 against a count of negative samples of the closed-form f_z at 0.1 ms."""
    h = 1e-4
    states = truth.bump_response(table1, table2_bumps, speed, h, 120000)
    t = np.arange(states.shape[0]) * h
    f_z = truth.tire_force(table1, truth.bump_road(table2_bumps, speed, t), states)
    negative = f_z < 0
    expected_time = negative.sum() * h
    expected_events = int(np.sum(~negative[:-1] & negative[1:]) + negative[0])
    metrics = reference_runs[speed].metrics
    assert expected_time > 0.05  # the paper's vehicle leaves the road at every speed
    assert metrics["contact_loss_s"][0] == pytest.approx(expected_time, abs=2e-3)
    assert metrics["contact_loss_events"][0] == expected_events
    assert metrics["min_tire_force"][0] < 0


def test_metrics_frame_has_parameters_and_integer_events(batch_run):
    frame = batch_run.metrics_frame()
    assert list(frame.columns) == ["k_s", "c_d", "k_t", "m_s", "m_u", *outputs.METRIC_NAMES]
    assert frame["contact_loss_events"].dtype == np.int64
    assert len(frame) == N_DRAWS


# ---------------------------------------------------------------------------------------------
# settling time of the stationary measures

SETTLES = {  # settle [s]: samples of the 12 s run at t >= settle
    "whole run": (0.0, 12001),
    "on the grid": (2.0, 10001),
    "between samples": (2.0004, 10000),  # t = 2.000 is dropped, 2.001 kept
    "the last sample": (12.0, 1),
}
SETTLE_ROAD = ISO8608Road("C", length=500.0, seed=5)


@pytest.fixture(scope="module")
def unsettled(draws):
    return simulate(draws[:5], SETTLE_ROAD, 72, dt=DT, duration=12.0, comfort=True)


@pytest.mark.parametrize(("settle", "n_kept"), list(SETTLES.values()), ids=list(SETTLES))
def test_settle_excludes_exactly_the_samples_before_it(settle, n_kept, draws, unsettled):
    result = simulate(draws[:5], SETTLE_ROAD, 72, dt=DT, duration=12.0, comfort=True, settle=settle)
    assert result.settle == settle
    ch = result.channels()
    kept = result.timepts >= settle
    assert kept.sum() == n_kept
    # numpy on the stored channels; in the loop a_s is one rounding away (x 1/m_s, not / m_s)
    expected = {
        "rms_body_acc": ch["a_s"],
        "rms_weighted_body_acc": weight_acceleration(ch["a_s"], DT),  # weighted from t = 0
        "rms_tire_force": ch["f_tire"],
        "rms_travel": ch["travel"],
    }
    for name, signal in expected.items():
        rms = np.sqrt(np.mean(signal[:, kept] ** 2, axis=1))
        np.testing.assert_allclose(result.metrics[name], rms, rtol=1e-11, err_msg=name)
    # the transients are the same loop's, untouched by the settling time
    for name in result.metrics:
        if name not in STATIONARY_METRIC_NAMES:
            np.testing.assert_array_equal(result.metrics[name], unsettled.metrics[name], err_msg=name)
    if settle > 0:
        assert np.all(result.metrics["rms_body_acc"] != unsettled.metrics["rms_body_acc"])


# ---------------------------------------------------------------------------------------------
# discretisation and the time grid


def test_discretize_is_the_exact_step_response(truth, table1):
    """With a constant road z_r = 1 the exact step from rest is (I - Ad) x_static, x_static =
    (1, 1, 0, 0); with a ramp the state after one step matches the closed-form solution."""
    Ad, G0, G1 = discretize(table1, DT)
    assert Ad.shape == (1, 4, 4) and G0.shape == G1.shape == (1, 4)
    np.testing.assert_allclose(G0[0], (np.eye(4) - Ad[0]) @ [1.0, 1.0, 0.0, 0.0], rtol=1e-12, atol=1e-17)
    A, B = truth.state_space(table1)
    ramp = scipy.integrate.solve_ivp(
        lambda t, x: A @ x + B * t / DT, (0, DT), np.zeros(4), method="DOP853", rtol=1e-13, atol=1e-16
    )
    np.testing.assert_allclose(G1[0], ramp.y[:, -1], rtol=1e-9, atol=1e-16)


def test_time_grid():
    t = time_grid(1e-3, 12.0)
    assert t.size == 12001 and t[0] == 0.0 and t[-1] == pytest.approx(12.0, abs=1e-12)
    np.testing.assert_allclose(np.diff(t), 1e-3, rtol=1e-9)


def test_result_fields(reference_runs):
    result = reference_runs[10]
    assert result.n_runs == 1 and result.dt == DT and result.speed_kmh == 10.0 and result.method == "exact"
    assert result.timepts.shape == result.road.shape == (12001,)
    assert set(result.metrics) == set(outputs.METRIC_NAMES)


# ---------------------------------------------------------------------------------------------
# bad inputs

BAD_CALLS = {
    "zero dt": ({"dt": 0.0}, ValueError, "'dt' must be positive and finite"),
    "negative dt": ({"dt": -1e-3}, ValueError, "'dt' must be positive and finite"),
    "nan dt": ({"dt": float("nan")}, ValueError, "'dt' must be positive and finite"),
    "zero duration": ({"duration": 0.0}, ValueError, "'duration' must be positive and finite"),
    "duration not a multiple of dt": ({"duration": 12.0005}, ValueError, "whole number of steps"),
    "dt longer than duration": ({"dt": 0.5, "duration": 0.2}, ValueError, "whole number of steps"),
    "zero speed": ({"speed_kmh": 0.0}, ValueError, "speed must be positive"),
    "negative speed": ({"speed_kmh": -20.0}, ValueError, "speed must be positive"),
    "no speed for a road in space": ({"speed_kmh": None}, ValueError, "needs a speed"),
    "unknown method": ({"method": "euler"}, ValueError, "unknown method 'euler'"),
    "decimate 0": ({"decimate": 0}, ValueError, "'decimate' must be a whole number >= 1; got 0"),
    "decimate not whole": ({"decimate": 2.5}, ValueError, "'decimate' must be a whole number"),
    "decimate bool": ({"decimate": True}, ValueError, "'decimate' must be a whole number"),
    "unknown road input": ({"road_input": "splined"}, ValueError, "'road_input' must be"),
    "negative parameter": ({"params": [1, 1, 1, -1, 1]}, ValueError, "m_s"),
    "negative settle": ({"settle": -1.0}, ValueError, r"'settle' must be a time in \[0, duration\]"),
    "nan settle": ({"settle": float("nan")}, ValueError, r"'settle' must be a time in \[0, duration\]"),
    "settle past the end": ({"settle": 1.5}, ValueError, r"= \[0, 1\] s; got 1.5"),
    "settle not a number": ({"settle": "4 s"}, ValueError, "'settle' must be a time"),
    "comfort on a run shorter than the MTVV window": (
        {"comfort": True, "duration": 0.5},
        ValueError,
        "comfort=True needs a run of at least the 1 s MTVV window; got duration = 0.5 s",
    ),
}


@pytest.mark.parametrize(("changes", "error", "match"), list(BAD_CALLS.values()), ids=list(BAD_CALLS))
def test_bad_arguments_are_refused(changes, error, match):
    kwargs = {
        "method": "exact",
        "params": REFERENCE,
        "road": paper_road(),
        "speed_kmh": 20.0,
        "dt": DT,
        "duration": 1.0,
        **changes,
    }
    with pytest.raises(error, match=match):
        simulate(**kwargs)


def test_methods_listed():
    assert {"exact", "rk4", "RK45", "DOP853", "Radau"} <= set(METHODS)


def test_discretize_matches_scipy_expm_on_table3_corners():
    import itertools

    import scipy.linalg

    from qvm.solve import discretize
    from qvm.vehicle.parameters import LAJQI2012

    corners = np.array(list(itertools.product(*LAJQI2012.bounds)))  # the 32 corners of Table 3
    from qvm.vehicle.model import state_matrices

    A, B = state_matrices(corners)
    dt = 1e-3
    M = np.zeros((len(corners), 6, 6))
    M[:, :4, :4] = A * dt
    M[:, :4, 4] = B * dt
    M[:, 4, 5] = 1.0
    E = scipy.linalg.expm(M)
    Ad, G0, G1 = discretize(corners, dt)
    np.testing.assert_allclose(Ad, E[:, :4, :4], rtol=0, atol=5e-15 * np.abs(E).max())
    np.testing.assert_allclose(G0, E[:, :4, 4], rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(G1, E[:, :4, 5], rtol=1e-12, atol=1e-18)


# ---------------------------------------------------------------------------------------------
# the package: methods table, packed layouts, first-order hold, matrix exponential


def test_unknown_method_names_every_valid_one():
    with pytest.raises(ValueError, match="unknown method 'euler'") as error:
        simulate(REFERENCE, paper_road(), 20.0, duration=1.0, method="euler")
    for name in ("auto", *METHODS):
        assert repr(name) in str(error.value)


def test_methods_table_maps_every_name_to_a_runner():
    assert "auto" not in METHODS  # "auto" picks a runner, it is none
    assert all(callable(runner) for runner in METHODS.values())
    assert list(METHODS)[:3] == ["exact", "events", "rk4"]


def test_layout_imports_without_numba():
    """The workflow's resource model reads LANES from qvm.kernels.layout without the compiler."""
    import subprocess
    import sys

    code = (
        "import sys, qvm.kernels.layout, qvm.solve; "
        "assert qvm.solve.LANES == qvm.kernels.layout.LANES; "
        "assert 'numba' not in sys.modules, 'numba was imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_layout_matches_the_arrays_it_describes():
    from qvm.kernels import layout
    from qvm.solve.events import pack_run_params
    from qvm.vehicle.model import force_model
    from qvm.vehicle.parameters import PARAMETER_NAMES, Stop, Suspension

    assert [getattr(layout, name.upper()) for name in PARAMETER_NAMES] == list(range(5))
    p = np.atleast_2d(LAJQI2012.parameters.as_array())
    packed = pack_run_params(p)
    assert packed.shape == (1, layout.N_RUN_PARAMS)
    assert packed[0, layout.M_S] == p[0, 3] and packed[0, layout.INV_M_U] == 1 / p[0, 4]
    assert packed[0, layout.F_STATIC] == pytest.approx(9.81 * (p[0, 3] + p[0, 4]), rel=1e-15)
    stops = force_model(Suspension(bump_stop=Stop(0.03, 1e5, 1e7), rebound_stop=Stop(0.04, 2e5))).stops
    assert (stops[layout.BUMP_GAP], stops[layout.BUMP_STIFFNESS], stops[layout.BUMP_CUBIC]) == (
        0.03,
        1e5,
        1e7,
    )
    assert (stops[layout.REBOUND_GAP], stops[layout.REBOUND_STIFFNESS]) == (0.04, 2e5)
    assert layout.N_COEF == layout.FLIGHT_CONST + 4 and layout.FLIGHT_AD == layout.CONTACT_G1 + 4


def test_exact_coefficients_are_packed_as_the_layout_says(table1):
    from qvm.kernels import layout
    from qvm.solve.exact import _coefficients

    Ad, G0, G1 = discretize(table1, DT)
    coef = _coefficients(np.atleast_2d(table1), True, DT)
    assert np.array_equal(coef[:, layout.CONTACT_AD : layout.CONTACT_AD + 16], Ad.reshape(-1, 16))
    assert np.array_equal(coef[:, layout.CONTACT_G0 : layout.CONTACT_G0 + 4], G0)
    assert np.array_equal(coef[:, layout.CONTACT_G1 : layout.CONTACT_G1 + 4], G1)
    # flight: no tyre spring, the static load no longer carried (a constant input);
    # scipy.linalg.expm of the augmented flight matrix is the oracle, exact to rounding
    import scipy.linalg

    from qvm.vehicle.model import state_matrices, static_tire_load

    A, _ = state_matrices(table1)
    p = np.atleast_2d(table1)
    M = np.zeros((5, 5))
    M[:4, :4] = A[0] * DT
    M[2, 0] += p[0, 2] / p[0, 4] * DT
    M[2, 4] = -static_tire_load(table1)[0] / p[0, 4] * DT
    E = scipy.linalg.expm(M)
    flight_ad = coef[0, layout.FLIGHT_AD : layout.FLIGHT_AD + 16].reshape(4, 4)
    np.testing.assert_allclose(flight_ad, E[:4, :4], rtol=0, atol=5e-15 * np.abs(E[:4, :4]).max())
    flight_const = coef[0, layout.FLIGHT_CONST : layout.FLIGHT_CONST + 4]
    np.testing.assert_allclose(flight_const, E[:4, 4], rtol=1e-12, atol=5e-15 * np.abs(E[:4, 4]).max())


def test_discretize_is_the_foh_block_of_cont2discrete(table1):
    """scipy.signal.cont2discrete(method='foh') returns Ad and bd = G0 - G1 + Ad G1 from the same
    augmented exponential; both exponentials are exact to rounding (~5e-16 relative), and bd is a
    difference of terms of size |G0| (~1e-2), so 1e-12 relative leaves room for cancellation."""
    import scipy.signal

    from qvm.vehicle.model import state_matrices

    A, B = state_matrices(table1)
    ad, bd, *_ = scipy.signal.cont2discrete(
        (A[0], B[0][:, None], np.eye(4), np.zeros((4, 1))), DT, method="foh"
    )
    Ad, G0, G1 = discretize(table1, DT)
    np.testing.assert_allclose(Ad[0], ad, rtol=0, atol=5e-15 * np.abs(ad).max())
    np.testing.assert_allclose(
        G0[0] - G1[0] + Ad[0] @ G1[0], bd[:, 0], rtol=1e-12, atol=1e-12 * np.abs(G0).max()
    )


def test_expm_taylor_matches_scipy_expm_on_a_stack():
    """Random 6x6 matrices of 1-norm up to 8 (so up to four squarings), scipy.linalg.expm the
    oracle: both are accurate to a few ulps of the largest entry times the squarings' growth."""
    import scipy.linalg

    from qvm.solve.foh import expm_taylor

    rng = np.random.default_rng(2012)
    M = rng.standard_normal((64, 6, 6))
    M *= rng.uniform(0.01, 8.0, (64, 1, 1)) / np.abs(M).sum(axis=1).max(axis=1)[:, None, None]
    out = np.empty_like(M)
    expm_taylor(M, out)
    expected = scipy.linalg.expm(M)
    scale = np.abs(expected).max(axis=(1, 2), keepdims=True)
    np.testing.assert_allclose(out / scale, expected / scale, rtol=0, atol=1e-13)
