"""qvm.measures.spectral: stationary RMS by quadrature against the Lyapunov equation and the time domain."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import qvm
from qvm.measures.comfort import weight_acceleration, wk_zpk
from qvm.measures.spectral import STATIONARY_METRICS, rms_sampling_error, settling_time, stationary_rms
from qvm.road import KMH, ISO8608Road, ISO8608Spectrum
from qvm.vehicle.parameters import LAJQI2012, as_batch

GRAVITY = 9.81  # the paper's g [m/s^2]
N0 = 0.1  # ISO 8608 reference spatial frequency [cycles/m]
GD_C = 256e-6  # class C, G_d(n0) [m^3]
# corners of Table 3 of the paper: the softest, most lightly damped and the stiffest sets
SETS = {
    "reference": (55227.0, 5230.0, 201441.0, 295.0, 39.0),
    "light damping": (120000.0, 1000.0, 320000.0, 200.0, 59.0),
    "soft heavy": (35000.0, 1000.0, 120000.0, 350.0, 30.0),
    "stiff damped": (120000.0, 8000.0, 320000.0, 200.0, 30.0),
}
# a band wide enough to be "unbounded" to 1e-4 at 72 km/h: the tyre force's tail above f_hi,
# k_t^2 G_d(n0) n0^2 V / f_hi, is 2e-5 of its variance at f_hi = V * 1e4 Hz
WIDE_BAND = (1e-6, 1e4)


def _lyapunov_variances(p, speed_kmh, gd_n0):
    """Variances of a_s, a_w, f_tire, travel for white road velocity (w = 2, unbounded band).

    States relative to the road, (z_u - z_r, z_s - z_r, v_u, v_s), driven by w = z_r', whose
    two-sided PSD is 2 pi^2 G_d(n0) n0^2 V; the Wk filter is appended to a_s in series.
    """
    k_s, c_d, k_t, m_s, m_u = p
    A = np.array(
        [
            [0, 0, 1, 0],
            [0, 0, 0, 1],
            [-(k_s + k_t) / m_u, k_s / m_u, -c_d / m_u, c_d / m_u],
            [k_s / m_s, -k_s / m_s, c_d / m_s, -c_d / m_s],
        ]
    )
    B = np.array([-1.0, -1.0, 0.0, 0.0])
    c_acc = A[3]
    Aw, Bw, Cw, Dw = scipy.signal.zpk2ss(*wk_zpk())
    assert np.all(Dw == 0)  # strictly proper: a_w is a state output
    n, m = 4, Aw.shape[0]
    big = np.zeros((n + m, n + m))
    big[:n, :n] = A
    big[n:, :n] = np.outer(Bw[:, 0], c_acc)
    big[n:, n:] = Aw
    b_big = np.concatenate([B, np.zeros(m)])
    intensity = 2 * np.pi**2 * gd_n0 * N0**2 * speed_kmh * KMH
    P = scipy.linalg.solve_continuous_lyapunov(big, -intensity * np.outer(b_big, b_big))
    outputs = {
        "a_s": np.concatenate([c_acc, np.zeros(m)]),
        "a_w": np.concatenate([np.zeros(n), Cw[0]]),
        "f_tire": np.concatenate([[-k_t, 0, 0, 0], np.zeros(m)]),
        "travel": np.concatenate([[-1.0, 1.0, 0, 0], np.zeros(m)]),
    }
    return {name: float(c @ P @ c) for name, c in outputs.items()}


@pytest.mark.parametrize("name", list(SETS), ids=list(SETS))
@pytest.mark.parametrize("speed", [20.0, 72.0], ids=["20 km/h", "72 km/h"])
def test_spectral_rms_is_the_lyapunov_solution_for_white_road_velocity(name, speed):
    road = ISO8608Spectrum(GD_C, 2.0, WIDE_BAND)
    spectral = stationary_rms(SETS[name], road, speed)
    exact = _lyapunov_variances(SETS[name], speed, GD_C)
    pairs = {
        "rms_body_acc": "a_s",
        "rms_weighted_body_acc": "a_w",
        "rms_tire_force": "f_tire",
        "rms_travel": "travel",
    }
    for metric, channel in pairs.items():
        assert spectral[metric][0] == pytest.approx(np.sqrt(exact[channel]), rel=1e-3), metric
    m_s, m_u = SETS[name][3:]
    assert spectral["dlc"][0] == pytest.approx(np.sqrt(exact["f_tire"]) / (GRAVITY * (m_s + m_u)), rel=1e-3)


def test_quadrature_has_converged_at_the_default_density():
    p = np.array(list(SETS.values()))
    road = ISO8608Spectrum.of("C")
    default = stationary_rms(p, road, 72.0)
    fine = stationary_rms(p, road, 72.0, points_per_decade=4000)
    for metric in STATIONARY_METRICS:
        np.testing.assert_allclose(default[metric], fine[metric], rtol=1e-5, err_msg=metric)


def test_a_batch_is_its_runs_one_by_one():
    p = np.array(list(SETS.values()))
    road = ISO8608Spectrum.of("B")
    batch = stationary_rms(p, road, 40.0)
    for i, row in enumerate(p):
        single = stationary_rms(row, road, 40.0)
        for metric in STATIONARY_METRICS:
            assert batch[metric][i] == pytest.approx(single[metric][0], rel=1e-12), metric


def test_rms_scales_with_the_square_root_of_gd_and_speed_for_w2():
    """w = 2: G(f) = G_d(n0) n0^2 V / f^2 on [V n_lo, V n_hi]; wide band: variance ~ G_d V."""
    wide = ISO8608Spectrum(GD_C, 2.0, WIDE_BAND)
    base = stationary_rms(LAJQI2012, wide, 20.0)["rms_body_acc"][0]
    assert stationary_rms(LAJQI2012, ISO8608Spectrum(4 * GD_C, 2.0, WIDE_BAND), 80.0)["rms_body_acc"][
        0
    ] == pytest.approx(4 * base, rel=1e-3)


def test_settling_time_is_set_by_the_slowest_pole():
    t = settling_time(LAJQI2012)
    assert t[0] == pytest.approx(np.log(1e3) / (2 * np.pi * 0.4 / np.sqrt(2)), rel=1e-9)  # Wk's high pass
    assert settling_time(LAJQI2012, weighted=False)[0] < t[0]


@pytest.fixture(scope="module")
def long_run():
    """LAJQI2012 on 4 km of class C at 72 km/h: 200 s at the solver's default 1 ms step."""
    road = ISO8608Road("C", length=4000.0, seed=7)
    speed = 72.0
    duration = road.traverse_time(speed)
    result = qvm.simulate(LAJQI2012, road, speed, duration=duration)
    return road, speed, result


def test_time_domain_rms_on_a_long_road_is_the_spectral_value(long_run):
    """Within 3 standard deviations of the RMS estimate over the settled record (Gaussian bound)."""
    road, speed, result = long_run
    ch = result.channels()
    dt = result.dt
    settle = 10.0  # > settling_time = 3.9 s, and the road's longest wavelength, 91 m, passes in 4.5 s
    keep = result.timepts >= settle
    weighted = weight_acceleration(ch["a_s"], dt)
    static = GRAVITY * (LAJQI2012.parameters.m_s + LAJQI2012.parameters.m_u)
    measured = {
        "rms_body_acc": np.sqrt(np.mean(ch["a_s"][0, keep] ** 2)),
        "rms_weighted_body_acc": np.sqrt(np.mean(weighted[0, keep] ** 2)),
        "rms_tire_force": np.sqrt(np.mean(ch["f_tire"][0, keep] ** 2)),
        "dlc": np.std(ch["f_tire"][0, keep]) / static,
        "rms_travel": np.sqrt(np.mean(ch["travel"][0, keep] ** 2)),
    }
    spectral = stationary_rms(LAJQI2012, road, speed)
    error = rms_sampling_error(LAJQI2012, road, speed, result.timepts[-1] - settle)
    for metric in STATIONARY_METRICS:
        deviation = measured[metric] / spectral[metric][0] - 1
        assert abs(deviation) < 3 * error[metric][0], (metric, deviation, error[metric][0])


def test_spectral_route_takes_a_road_or_its_spectrum():
    road = ISO8608Road("A", length=300.0, seed=1)
    a = stationary_rms(as_batch(LAJQI2012), road, 30.0)
    b = stationary_rms(as_batch(LAJQI2012), road.spectrum, 30.0)
    assert a == b
    with pytest.raises(TypeError, match="expected an ISO8608Spectrum or ISO8608Road"):
        stationary_rms(LAJQI2012, "C", 30.0)
