"""qvm.measures.iri: ASTM E1926 IRI against the Golden Car's analytic response to sine profiles.

The independent truth: on a sine profile z = a sin(2 pi x / lambda) the Golden Car at V settles
into a sine of suspension travel of amplitude a |H(f)|, f = V / lambda, H = (z_s - z_u) / z_r
from the 2x2 solve of the model (conftest ``Truth.transfer``). Its rate over V, rectified and
averaged over whole periods, is (2 / pi) (2 pi / lambda) a |H(f)|, scaled by the gain of the
250 mm moving average on that wavelength. The standard's discrete rules (zero-order hold on
the slope, sample averages) differ from this by O((2 pi dx / lambda)^2 / 12): 0.13 % at
lambda = 0.5 m and dx = 1 cm.
"""

import numpy as np
import pytest
import scipy.signal

from qvm.measures.iri import GOLDEN_CAR, IRI_SPEED_KMH, golden_car_transition, iri
from qvm.road import KMH, RoadError, SampledProfile

DX = 0.01  # [m]
AMPLITUDE = 0.005  # [m]
LENGTH = 1000.0  # [m]
SEGMENT = 100.0  # [m], a whole number of periods of every wavelength below
WAVELENGTHS = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0)  # [m]: wheel hop (~2 m) and body bounce (~15 m) between


def _analytic_iri(truth, wavelength, dx, amplitude=AMPLITUDE):
    omega = 2 * np.pi * IRI_SPEED_KMH * KMH / wavelength
    z_u, z_s = truth.transfer(GOLDEN_CAR, omega)
    theta = 2 * np.pi * dx / wavelength
    k = max(1, int(np.floor(0.25 / dx + 0.5)))
    moving_average = np.sin(k * theta / 2) / (k * np.sin(theta / 2))
    return 1000 * (2 / np.pi) * amplitude * (2 * np.pi / wavelength) * abs(moving_average) * abs(z_s - z_u)


def _sine(wavelength, dx=DX, length=LENGTH, amplitude=AMPLITUDE):
    x = np.arange(int(round(length / dx)) + 1) * dx
    return SampledProfile(x, amplitude * np.sin(2 * np.pi * x / wavelength))


@pytest.mark.parametrize("wavelength", WAVELENGTHS, ids=[f"{w} m" for w in WAVELENGTHS])
def test_iri_of_a_sine_is_the_golden_cars_steady_response(truth, wavelength):
    result = iri(_sine(wavelength), SEGMENT)
    expected = _analytic_iri(truth, wavelength, DX)
    # segments 2..9: the first holds the start-up transient, the last loses the moving
    # average's 24 samples (not whole periods); 0.3 % covers the O(theta^2) of the docstring
    np.testing.assert_allclose(result.iri[1:-1], expected, rtol=3e-3)


def test_a_constant_slope_has_zero_iri():
    """The initial state from the first 11 m is the steady state of a straight ramp."""
    x = np.arange(5001) * 0.05
    result = iri(SampledProfile(x, 0.02 * x - 0.3), 50.0)
    np.testing.assert_allclose(result.iri, 0.0, atol=1e-9)


def test_iri_is_homogeneous_and_ignores_sign():
    base = iri(_sine(2.0, length=200.0), 50.0).iri
    profile = _sine(2.0, length=200.0)
    scaled = iri(SampledProfile(profile.distance, -3 * profile.height), 50.0).iri
    np.testing.assert_allclose(scaled, 3 * base, rtol=1e-12)


def test_segments_partial_last_and_offset():
    x = 250.0 + np.arange(2501) * 0.1  # 250 m to 500 m in the file's coordinates
    profile = SampledProfile(x, 0.002 * np.sin(2 * np.pi * x / 3.0), allow_offset=True)
    result = iri(profile, 100.0)
    np.testing.assert_allclose(result.start, [250.0, 350.0, 450.0])
    np.testing.assert_allclose(result.end, [350.0, 450.0, 500.0])
    whole = iri(profile)
    assert whole.start.tolist() == [250.0] and whole.end.tolist() == [500.0]
    # the whole profile's IRI is the sample-weighted mean of its segments'
    weights = np.array([1000, 1000, 500])
    assert whole.iri[0] == pytest.approx(np.average(result.iri, weights=weights), rel=1e-3)
    assert result.records()[2] == {"start": 450.0, "end": 500.0, "iri": pytest.approx(result.iri[2])}


def test_an_irregular_sine_has_the_golden_cars_steady_response(truth):
    rng = np.random.default_rng(3)
    x = np.sort(np.concatenate([[0.0, 300.0], rng.uniform(0, 300.0, 12000)]))
    irregular = SampledProfile(x, AMPLITUDE * np.sin(2 * np.pi * x / 10.0))
    result = iri(irregular, 100.0)
    # the piecewise-linear profile through the samples (chords of a 10 m wave at < 10 cm spacing
    # err by < 0.05 %), its exact 0.25 m average (k = 10 at the median interval, ~2.5 cm)
    assert result.iri[1] == pytest.approx(_analytic_iri(truth, 10.0, 300.0 / 12001), rel=3e-3)


def test_reference_profile(data_dir):
    """tests/data/iri/sine_5m.csv: its header gives the analytic IRI, 4.66021 m/km."""
    result = iri(SampledProfile.from_csv(data_dir / "iri" / "sine_5m.csv"), 50.0)
    np.testing.assert_allclose(result.iri[1:-1], 4.66021, rtol=1e-3)


def test_transition_is_the_exact_zero_order_hold():
    """Over one interval S = expm(A dt); from rest, a unit slope held for dt gives P."""
    import scipy.integrate
    import scipy.linalg

    dx = 0.25
    S, P = golden_car_transition(dx)
    k_s, c, k_t, m_s, m_u = GOLDEN_CAR
    A = np.array(
        [[0, 0, 1, 0], [0, 0, 0, 1], [-(k_s + k_t) / m_u, k_s / m_u, -c / m_u, c / m_u], [k_s, -k_s, c, -c]]
    )
    dt = dx / (IRI_SPEED_KMH * KMH)
    np.testing.assert_allclose(S, scipy.linalg.expm(A * dt), rtol=1e-12, atol=1e-15)
    b = np.array([0, 0, k_t / m_u, 0])
    held = scipy.integrate.solve_ivp(lambda t, z: A @ z + b, (0, dt), np.zeros(4), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(P, held.y[:, -1], rtol=1e-8, atol=1e-14)


def test_short_profile_and_bad_segment_are_refused():
    with pytest.raises(RoadError, match="at least 11 m of profile"):
        iri(SampledProfile(np.arange(41) * 0.25, np.zeros(41)))
    with pytest.raises(RoadError, match="'segment_length' must be > 0 m"):
        iri(_sine(2.0, length=50.0), 0.0)


# IRI [m/km] of tests/data/iri/sorel_profile_1.csv in 20 m segments from 478 m, by the independent
# implementation of Sroubek, Sorel & Zak (2021) (https://github.com/michalsorel/iri, commit
# dcd1e58, python/iri.py, method 0: Sayers' algorithm of World Bank TP-46; their semi-analytical
# method 2 gives the same values within 2e-9 relative). Run outside this repository:
#   python iri.py profile_1.txt out.txt -segment_length 20 -method 0
# (with numpy >= 2, np.in1d renamed np.isin). It reports whole segments only (27, to 1018 m).
SOREL_IRI_20M = np.array(
    [
        3.6707879469,
        3.9429296356,
        4.3714039399,
        2.6238369246,
        1.8836619516,
        2.1862408386,
        2.7089439150,
        1.9189497191,
        2.3719408303,
        3.0244839098,
        4.6792363418,
        3.0150990297,
        2.1224179884,
        3.2287895081,
        4.7300094207,
        4.0968850662,
        4.2686791975,
        3.2649152485,
        3.2820226170,
        5.5151823534,
        2.9497818021,
        2.3993287493,
        1.7872499984,
        3.7612649557,
        2.6418294774,
        5.2606303350,
        3.6358909084,
    ]
)
# their initial state takes the mean slope over 0.5 s at 80 km/h (11.11 m, interpolated), ours
# over the standard's 11 m: the first segments differ by that start-up transient only
SOREL_TRANSIENT_SEGMENTS = 5


def test_measured_profile_against_an_independent_implementation(data_dir):
    profile = SampledProfile.from_csv(data_dir / "iri" / "sorel_profile_1.csv", allow_offset=True)
    assert profile.spacing == pytest.approx(0.25)  # no moving average: k = nint(0.25 / 0.25) = 1
    result = iri(profile, 20.0)
    n = SOREL_IRI_20M.size
    np.testing.assert_allclose(result.start[:n], 478.0 + 20.0 * np.arange(n))
    k = SOREL_TRANSIENT_SEGMENTS
    np.testing.assert_allclose(result.iri[:k], SOREL_IRI_20M[:k], rtol=1e-4)
    # past the transient the two implementations of the same recurrence agree to rounding
    np.testing.assert_allclose(result.iri[k:n], SOREL_IRI_20M[k:], rtol=1e-8)
    # the last, partial segment (1018-1022 m) is ours alone
    assert result.end[-1] == 1022.0 and result.iri.size == n + 1


def test_initial_state_slope_or_zero():
    """ASTM E1926's initial state is the steady state on the profile's starting grade: a constant
    slope has IRI 0 with it. Started at rest, the car meets that grade as a step of slope, and
    the transient counts (its decay, ~1 s at the body mode, lies in the first 50 m segment)."""
    x = np.arange(5001) * 0.05
    ramp = SampledProfile(x, 0.02 * x - 0.3)
    np.testing.assert_allclose(iri(ramp, 50.0, initial="slope").iri, 0.0, atol=1e-9)
    zero = iri(ramp, 50.0, initial="zero").iri
    assert zero[0] > 1.0  # m/km: a 2 % grade entered at once
    assert zero[-1] < 1e-3 * zero[0]  # decayed by the last segment
    # on a profile that starts level the two initial states are the same
    level = _sine(5.0, length=200.0)
    np.testing.assert_allclose(
        iri(level, 50.0, initial="zero").iri,
        iri(level, 50.0, initial="slope", initial_length=5.0).iri,
        rtol=1e-12,
    )


def test_initial_length_and_bad_initial_are_refused():
    x = np.arange(801) * 0.05  # 40 m
    profile = SampledProfile(x, 0.01 * x)
    # the slope over any length of a straight ramp is its slope: IRI 0 whatever the length
    np.testing.assert_allclose(iri(profile, initial_length=30.0).iri, 0.0, atol=1e-9)
    with pytest.raises(RoadError, match="at least 50 m of profile"):
        iri(profile, initial_length=50.0)
    with pytest.raises(RoadError, match="'initial' must be one of slope, zero"):
        iri(profile, initial="rest")
    with pytest.raises(RoadError, match="'initial_length' must be > 0 m"):
        iri(profile, initial_length=0.0)
    assert iri(SampledProfile(np.arange(41) * 0.25, np.zeros(41)), initial="zero").iri[0] == 0.0


# --- irregularly sampled profiles: the piecewise-linear profile, exactly (module Notes, rules 1'-5')

# IRI [m/km] of tests/data/iri/sorel_profile_2.csv (irregular samples, 0.025-0.49 m apart) in 20 m
# segments from 478 m by the semi-analytical solution of Sroubek, Sorel & Zak (2021), their
# method 2 (the exact response to the piecewise-linear profile), same repository and commit:
#   python iri.py profile_2.txt out.txt -segment_length 20 -method 2 -filter_off
# Without -filter_off their box filter averages the samples within +-0.125 m (not the profile),
# 1.4 % away at most; at a median interval of 0.24 m the standard's k = nint(0.25 / dx) is 1, and
# qvm applies no average either.
SOREL_IRREGULAR_IRI_20M = np.array(
    [
        3.4835686131,
        3.5317094943,
        3.8503434747,
        2.4743305525,
        1.7296759036,
        2.1589678751,
        2.5909412641,
        1.8555496630,
        2.3451504718,
        2.9533935789,
        4.2728915375,
        2.8188089641,
        2.0464058367,
        3.0570437054,
        4.4606231993,
        3.8540757859,
        4.0564246042,
        2.9519648198,
        3.2414722995,
        5.5910243122,
        2.5529877220,
        2.1892044751,
        1.7083624155,
        3.5766153468,
        2.6088885149,
        4.6875821712,
        3.3127131960,
    ]
)


def _rough(x, seed=1):
    """A profile of 40 sines from 0.5 to 30 m, amplitude proportional to the wavelength. [m]"""
    rng = np.random.default_rng(seed)
    wavelengths = np.geomspace(0.5, 30.0, 40)
    phases = rng.uniform(0, 2 * np.pi, wavelengths.size)
    return sum(
        0.003 * (w / 5.0) * np.sin(2 * np.pi * x / w + p) for w, p in zip(wavelengths, phases, strict=True)
    )


def _irregular_x(low, high, length, seed=5):
    rng = np.random.default_rng(seed)
    x = np.concatenate([[0.0], np.cumsum(rng.uniform(low, high, int(2 * length / low)))])
    return x[x <= length]


def test_irregular_profile_against_the_semi_analytical_solution(data_dir):
    profile = SampledProfile.from_csv(data_dir / "iri" / "sorel_profile_2.csv", allow_offset=True)
    assert profile.spacing is None
    result = iri(profile, 20.0)
    n = SOREL_IRREGULAR_IRI_20M.size
    np.testing.assert_allclose(result.start[:n], 478.0 + 20.0 * np.arange(n))
    k = SOREL_TRANSIENT_SEGMENTS  # their initial slope over 11.11 m, ours over 11 m, as above
    np.testing.assert_allclose(result.iri[:k], SOREL_IRREGULAR_IRI_20M[:k], rtol=1e-4)
    # past the start-up transient: the same exact solution, to their output's rounding
    np.testing.assert_allclose(result.iri[k:n], SOREL_IRREGULAR_IRI_20M[k:], rtol=1e-7)


def test_the_irregular_rules_on_a_uniform_grid_are_the_standards(data_dir):
    """Rules 1'-5' on uniform samples whose k is 1 (no average) give rules 1-6's IRI."""
    from qvm.measures.iri import _irregular

    profile = SampledProfile.from_csv(data_dir / "iri" / "sorel_profile_1.csv", allow_offset=True)
    standard = iri(profile, 20.0).iri
    position, rectified, weight = _irregular(profile, 20.0 * np.arange(1, 28), True, "slope", 11.0)
    index = (position // 20.0).astype(int)
    exact = 1000 * np.bincount(index, rectified * weight) / np.bincount(index, weight)
    np.testing.assert_allclose(exact, standard, rtol=1e-11)


def test_the_moving_average_of_a_polyline_is_its_integral():
    import scipy.integrate

    from qvm.measures.iri import polyline_average

    x = 3.0 + _irregular_x(0.01, 0.2, 5.0)
    y = 100.0 + _rough(x) + 0.02 * x  # an elevation of 100 m and a 2 % grade: Y must stay small
    height, slope = polyline_average(x, y)
    t = np.random.default_rng(2).uniform(x[0] + 0.125, x[-1] - 0.125, 40)
    for point, mean, rate in zip(t, height(t), slope(t), strict=True):
        window = (point - 0.125, point + 0.125)
        inside = x[(x > window[0]) & (x < window[1])]
        value, _ = scipy.integrate.quad(
            lambda s: np.interp(s, x, y), *window, points=inside, limit=200, epsabs=1e-13
        )
        assert mean == pytest.approx(value / 0.25, rel=1e-13, abs=1e-12)
        # the slope is the derivative of the average: a central difference of it
        step = 1e-5
        assert rate == pytest.approx((height(point + step) - height(point - step)) / (2 * step), abs=1e-5)


def test_the_exact_step_with_a_linear_slope_is_the_ode():
    """golden_car_steps against solve_ivp of zdot = A z + B u(t), u linear over each interval, over
    intervals from 1e-6 m (the series branch) to 2 m, more than one summation chunk long."""
    import scipy.integrate

    from qvm.measures.iri import golden_car_steps
    from qvm.vehicle.model import state_matrices

    rng = np.random.default_rng(4)
    dx = np.concatenate([[1e-6, 1e-4], rng.uniform(0.01, 2.0, 400)])  # ~400 m, > 1 chunk (~220 m)
    knots = rng.normal(0, 0.01, dx.size + 1)  # slope at each grid point, linear in between
    z0 = np.array([0.003, 0.003, 0.0, 0.0])
    states = golden_car_steps(dx, knots[:-1], knots[1:], z0)
    A, B = (m[0] for m in state_matrices(GOLDEN_CAR))
    time = np.concatenate([[0.0], np.cumsum(dx)]) / (IRI_SPEED_KMH * KMH)
    z = z0
    for i in range(dx.size):  # the ODE interval by interval, the input linear in time over each

        def rhs(t, state, i=i):
            share = (t - time[i]) / (time[i + 1] - time[i])
            return A @ state + B * (knots[i] + share * (knots[i + 1] - knots[i]))

        z = scipy.integrate.solve_ivp(
            rhs, (time[i], time[i + 1]), z, rtol=1e-11, atol=1e-14, method="DOP853"
        ).y[:, -1]
        if i in (0, 1, 50, dx.size - 1):
            np.testing.assert_allclose(states[i], z, rtol=1e-8, atol=1e-12)


def test_irregular_with_the_moving_average_against_a_fine_uniform_reference():
    """The reference: the piecewise-linear profile resampled every 1 mm, the standard's rules on it
    (k = 250 samples, the 0.25 m window), its states read at the irregular profile's own grid
    and averaged there by rule 5'. It converges to rules 1'-4' at second order in the grid (2 mm:
    2.4e-5, 1 mm: 1.3e-5 in the first segment, 4e-7 past it, 0.5 mm: 6e-6 and 1e-7)."""
    from qvm.measures.iri import _irregular

    x = _irregular_x(0.02, 0.15, 200.0)  # median 8.5 cm: k = 3 at the median, the average applies
    profile = SampledProfile(x, _rough(x))
    segment, n = 50.0, 4
    position, rectified, weight = _irregular(profile, segment * np.arange(1, n), True, "slope", 11.0)
    grid = np.concatenate([[position[0] - weight[0] / 2], position + weight / 2])
    index = (position // segment).astype(int)
    exact = iri(profile, segment).iri
    np.testing.assert_allclose(
        exact, 1000 * np.bincount(index, rectified * weight) / np.bincount(index, weight)
    )
    d = 0.001
    fine_x = np.arange(int(np.floor(profile.length / d)) + 1) * d
    fine = SampledProfile(fine_x, np.interp(fine_x, x, profile.height)).moving_average()
    at = fine.distance + fine.offset
    slope0 = (np.interp(grid[0] + 11.0, at, fine.height) - np.interp(grid[0], at, fine.height)) / 11.0
    S, P = golden_car_transition(d)
    relative = np.array([-1.0, 1.0, 0.0, 0.0])
    system = (S, P[:, None], (relative @ S)[None, :], np.array([[relative @ P]]), d)
    start = np.searchsorted(at, grid[0]) - 1
    _, out, _ = scipy.signal.dlsim(
        system, np.diff(fine.height[start:]) / d, x0=np.array([slope0, slope0, 0.0, 0.0])
    )
    reference_rectified = np.abs(np.interp(grid[1:], at[start + 1 :], out[:, 0]))
    reference = 1000 * np.bincount(index, reference_rectified * weight) / np.bincount(index, weight)
    np.testing.assert_allclose(exact[0], reference[0], rtol=5e-5)
    np.testing.assert_allclose(exact[1:], reference[1:], rtol=2e-6)


def test_a_profile_sampled_every_50_to_100_m_is_warned_about():
    from qvm.measures.iri import MAX_INTERVAL, IRIWarning

    x = _irregular_x(50.0, 100.0, 1000.0)
    profile = SampledProfile(x, 0.01 * np.sin(x / 37.0), where="sparse.csv")
    with pytest.warns(
        IRIWarning, match=r"sparse.csv: samples up to .* m apart .* intervals longer than 0.505 m"
    ) as caught:
        result = iri(profile, 100.0)
    assert MAX_INTERVAL == pytest.approx(0.505, abs=1e-3)
    assert len(caught) == 1
    # every segment is reported: the segment boundaries are grid points of the irregular profile
    assert result.iri.size == 10


def test_segments_without_a_sample_interval_are_warned_about():
    from qvm.measures.iri import IRIWarning

    x = np.arange(21) * 50.0  # uniform, 1000 m every 50 m: 20 m segments, most without an interval's middle
    profile = SampledProfile(x, 0.01 * np.sin(x / 37.0), where="coarse.csv")
    with pytest.warns(IRIWarning) as caught:
        result = iri(profile, 20.0)
    messages = [str(w.message) for w in caught]
    assert any("samples up to 50 m apart" in m for m in messages)
    assert any(f"{50 - result.iri.size} of 50 segments hold no sample interval" in m for m in messages)


def test_a_dense_profile_raises_no_warning(data_dir):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        iri(SampledProfile.from_csv(data_dir / "iri" / "sorel_profile_1.csv", allow_offset=True), 20.0)
