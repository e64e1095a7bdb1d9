"""qvm.vehicle.model against eq. (9)-(14) of the paper, derived again in conftest.Truth."""

import numpy as np
import pytest

from qvm.vehicle.model import (
    STATE_NAMES,
    frequency_response,
    modes,
    state_matrices,
    static_deflection,
    static_tire_load,
)
from qvm.vehicle.parameters import LAJQI2012, PARAMETER_NAMES

REFERENCE = LAJQI2012.parameters
# the reference vehicle and every one-at-a-time level of Table 3 (the paper's OAT study)
OAT_SETS = {"reference": REFERENCE.as_array()}
for _name in PARAMETER_NAMES:
    for _level, _value in zip(("lower", "upper"), LAJQI2012.ranges[_name], strict=True):
        OAT_SETS[f"{_name} {_level}"] = REFERENCE.replace(**{_name: _value}).as_array()

ROOT_RTOL = 1e-9  # np.roots of a quartic whose coefficients span 6 decades


def _match_roots(found, expected, rtol):
    """Pair each expected root with the nearest found one and check them all, one to one."""
    found = list(np.asarray(found, dtype=complex))
    for root in np.asarray(expected, dtype=complex):
        distances = [abs(root - f) for f in found]
        i = int(np.argmin(distances))
        assert distances[i] <= rtol * abs(root), f"root {root} not found in {found}"
        found.pop(i)


def _modes_from_roots(roots):
    """Group four roots into two modes (conjugate pairs; the real roots pair with each other).

    Returns (omega_n [rad/s], zeta) of each mode, ordered by omega_n.
    """
    roots = np.asarray(roots, dtype=complex)
    is_real = np.abs(roots.imag) <= 1e-9 * np.abs(roots)
    complex_upper = roots[~is_real & (roots.imag > 0)]
    reals = np.sort(roots[is_real].real)
    pairs = [(r, np.conj(r)) for r in complex_upper]
    pairs += [(reals[i], reals[i + 1]) for i in range(0, reals.size, 2)]
    assert len(pairs) == 2, roots
    modes_ = []
    for a, b in pairs:
        omega_n = np.sqrt((a * b).real)
        modes_.append((omega_n, -(a + b).real / (2 * omega_n)))
    return sorted(modes_)


@pytest.mark.parametrize("p", list(OAT_SETS.values()), ids=list(OAT_SETS))
def test_state_matrices_are_eq12(p, truth):
    A, B = state_matrices(p)
    A_ref, B_ref = truth.state_space(p)
    assert A.shape == (1, 4, 4) and B.shape == (1, 4)
    np.testing.assert_allclose(A[0], A_ref, rtol=1e-15, atol=0)
    np.testing.assert_allclose(B[0], B_ref, rtol=1e-15, atol=0)


def test_state_matrices_are_the_second_order_form_of_eq10(truth, table1):
    """x' = A x + B z_r must say M z'' = k_t z_r e_1 - C z' - K z."""
    A, B = state_matrices(table1)
    M, C, K = truth.mck(table1)
    rng = np.random.default_rng(10)
    x, z_r = rng.normal(size=4), rng.normal()
    dx = A[0] @ x + B[0] * z_r
    np.testing.assert_allclose(dx[:2], x[2:], rtol=1e-15)
    np.testing.assert_allclose(
        M @ dx[2:], np.array([table1[2] * z_r, 0.0]) - C @ x[2:] - K @ x[:2], rtol=1e-12
    )


def test_state_names():
    assert STATE_NAMES == ("z_u", "z_s", "v_u", "v_s")


@pytest.mark.parametrize("p", list(OAT_SETS.values()), ids=list(OAT_SETS))
def test_eigenvalues_are_roots_of_the_characteristic_polynomial(p, truth):
    roots = np.roots(truth.characteristic_polynomial(p))
    eigenvalues = np.linalg.eigvals(state_matrices(p)[0][0])
    _match_roots(eigenvalues, roots, ROOT_RTOL)
    _match_roots(modes(p).eigenvalues[0], roots, ROOT_RTOL)


def test_reference_vehicle_modes(truth, table1):
    """Body mode 2.28 Hz, zeta 0.468; wheel mode overdamped (two real roots), zeta 1.009."""
    m = modes(table1)
    assert m.eigenvalues.shape == (1, 4)
    assert m.natural_frequency_hz.shape == m.damping_ratio.shape == (1, 2)
    expected = _modes_from_roots(np.roots(truth.characteristic_polynomial(table1)))
    np.testing.assert_allclose(m.natural_frequency_hz[0], [w / (2 * np.pi) for w, _ in expected], rtol=1e-9)
    np.testing.assert_allclose(m.damping_ratio[0], [z for _, z in expected], rtol=1e-9)
    np.testing.assert_allclose(m.natural_frequency_hz[0], [2.2814, 10.918], rtol=1e-4)
    np.testing.assert_allclose(m.damping_ratio[0], [0.46793, 1.00885], rtol=1e-4)


@pytest.mark.parametrize(
    "p",
    [pytest.param(p, id=name) for name, p in OAT_SETS.items()],
)
def test_modes_are_consistent_with_the_roots(p, truth):
    """Each mode is a conjugate pair (or two real roots) of det(M s^2 + C s + K)."""
    expected = _modes_from_roots(np.roots(truth.characteristic_polynomial(p)))
    m = modes(p)
    np.testing.assert_allclose(m.natural_frequency_hz[0], [w / (2 * np.pi) for w, _ in expected], rtol=1e-9)
    np.testing.assert_allclose(m.damping_ratio[0], [z for _, z in expected], rtol=1e-9)


def test_modes_of_a_batch_equal_modes_one_by_one():
    batch = np.stack([OAT_SETS["reference"], OAT_SETS["k_s upper"], OAT_SETS["m_u lower"]])
    m = modes(batch)
    for i, p in enumerate(batch):
        one = modes(p)
        np.testing.assert_array_equal(m.natural_frequency_hz[i], one.natural_frequency_hz[0])
        np.testing.assert_array_equal(m.damping_ratio[i], one.damping_ratio[0])


def test_static_deflection_of_the_paper_vehicle():
    spring, tire = static_deflection(REFERENCE)
    np.testing.assert_allclose(spring, [295 * 9.81 / 55227], rtol=1e-15)
    np.testing.assert_allclose(tire, [(295 + 39) * 9.81 / 201441], rtol=1e-15)
    np.testing.assert_allclose([spring[0], tire[0]], [0.052400, 0.016266], rtol=1e-4)


def test_static_tire_load_of_the_paper_vehicle():
    np.testing.assert_allclose(static_tire_load(REFERENCE), [3276.54], rtol=1e-14)


def test_static_loads_of_a_batch():
    batch = np.stack(list(OAT_SETS.values()))
    k_s, _, k_t, m_s, m_u = batch.T
    np.testing.assert_allclose(static_tire_load(batch), 9.81 * (m_s + m_u), rtol=1e-15)
    spring, tire = static_deflection(batch)
    np.testing.assert_allclose(spring, 9.81 * m_s / k_s, rtol=1e-15)
    np.testing.assert_allclose(tire, 9.81 * (m_s + m_u) / k_t, rtol=1e-15)


@pytest.mark.parametrize(
    "p",
    [OAT_SETS[k] for k in ("reference", "c_d lower", "k_t upper")],
    ids=["reference", "c_d lower", "k_t upper"],
)
def test_frequency_response_is_the_2x2_solve_of_eq10(p, truth):
    omega = np.array([0.1, 2.0, 14.3, 60.0, 300.0])
    H = frequency_response(p, omega)
    assert H.shape == (1, omega.size, 2)
    expected = np.array([truth.transfer(p, w) for w in omega])
    np.testing.assert_allclose(H[0], expected, rtol=1e-12, atol=0)


def test_frequency_response_limits(table1):
    """Low frequency: the whole vehicle follows the road (gain 1, no phase); high: isolation."""
    H = frequency_response(table1, [1e-4, 1e4])[0]
    np.testing.assert_allclose(H[0], [1.0, 1.0], atol=1e-6)
    assert np.all(np.abs(H[1]) < 1e-3)


def test_frequency_response_channels(table1):
    """a_s = -omega^2 z_s, f_tire = k_t (z_r - z_u), travel = z_s - z_u; default unchanged."""
    omega = np.array([0.5, 10.0, 70.0])
    both = frequency_response(table1, omega)
    channels = frequency_response(table1, omega, ("a_s", "f_tire", "travel", "z_u", "z_s"))
    z_u, z_s = both[0, :, 0], both[0, :, 1]
    np.testing.assert_allclose(channels[0, :, 0], -(omega**2) * z_s, rtol=1e-13)
    np.testing.assert_allclose(channels[0, :, 1], 201441.0 * (1 - z_u), rtol=1e-13)
    np.testing.assert_allclose(channels[0, :, 2], z_s - z_u, rtol=1e-13)
    np.testing.assert_allclose(channels[0, :, 3:], both[0], rtol=0)
    with pytest.raises(ValueError, match="unknown response channels"):
        frequency_response(table1, omega, ("a_u",))
