"""The project's own Sobol path (qvm.sensitivity) on test functions with analytic indices."""

import numpy as np
import pytest

from qvm.parameters import LAJQI2012, PARAMETER_NAMES
from qvm.sensitivity import (
    ishigami,
    ishigami_indices,
    n_sobol_samples,
    oat_design,
    problem_from_spec,
    sobol_design,
    sobol_g,
    sobol_g_indices,
    sobol_indices,
)

ISHIGAMI = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-np.pi, np.pi]] * 3}


def test_ishigami_analytic_values():
    # Ishigami & Homma (1990) with a = 7, b = 0.1: the values quoted throughout the literature
    truth = ishigami_indices(a=7.0, b=0.1).set_index("parameter")
    np.testing.assert_allclose(truth["S1"], [0.3139, 0.4424, 0.0], atol=1e-4)
    np.testing.assert_allclose(truth["ST"], [0.5576, 0.4424, 0.2437], atol=1e-4)


def test_ishigami_through_project_sampling_and_analysis():
    X = sobol_design(ISHIGAMI, 2**13, second_order=True, seed=101)
    assert X.shape == (n_sobol_samples(2**13, 3, True), 3)
    first, second = sobol_indices(ISHIGAMI, ishigami(X), second_order=True, num_resamples=200, seed=7)
    truth = ishigami_indices().set_index("parameter")
    got = first.set_index("parameter")
    # SALib's own regression tests use atol 5e-2 on S1/ST at N = 1000-ish; we are tighter at N = 8192
    np.testing.assert_allclose(got["S1"], truth["S1"], atol=3e-2)
    np.testing.assert_allclose(got["ST"], truth["ST"], atol=3e-2)
    # the analytic value lies inside the bootstrap interval widened by the sampling slack
    assert np.all(np.abs(got["ST"] - truth["ST"]) < got["ST_conf"] + 2e-2)
    s2 = second.set_index(["parameter_i", "parameter_j"])["S2"]
    # only x1-x3 interact: V13 / V
    v13 = 0.1**2 * np.pi**8 * (1 / 18 - 1 / 50)
    var = 0.5 * (1 + 0.1 * np.pi**4 / 5) ** 2 + 49 / 8 + v13
    assert s2[("x1", "x3")] == pytest.approx(v13 / var, abs=5e-2)
    assert abs(s2[("x1", "x2")]) < 5e-2 and abs(s2[("x2", "x3")]) < 5e-2


@pytest.mark.parametrize("a", [[0, 1, 4.5, 9, 99], [0, 0, 0, 9, 9]], ids=["g-classic", "g-two-important"])
def test_sobol_g_through_project_path(a):
    a = np.array(a, dtype=float)
    problem = {"num_vars": a.size, "names": [f"x{i + 1}" for i in range(a.size)], "bounds": [[0, 1]] * a.size}
    X = sobol_design(problem, 2**12, second_order=False, seed=11)
    first, second = sobol_indices(problem, sobol_g(X, a), second_order=False, num_resamples=100, seed=3)
    truth = sobol_g_indices(a)
    assert second.empty
    np.testing.assert_allclose(first["S1"], truth["S1"], atol=3e-2)
    np.testing.assert_allclose(first["ST"], truth["ST"], atol=3e-2)


def test_sobol_g_analytic_sums():
    # without interactions (one important input) S1 = ST = 1 for it
    truth = sobol_g_indices([0.0, 1e9, 1e9])
    assert truth["S1"].iloc[0] == pytest.approx(1.0, abs=1e-8)
    assert truth["S1"].sum() <= truth["ST"].sum() + 1e-12


def test_design_is_seeded_and_seed_matters():
    problem = problem_from_spec(LAJQI2012)
    a = sobol_design(problem, 64, seed=5)
    np.testing.assert_array_equal(a, sobol_design(problem, 64, seed=5))
    assert not np.array_equal(a, sobol_design(problem, 64, seed=6))
    lo, hi = np.array(problem["bounds"]).T
    assert np.all((a >= lo) & (a <= hi))


@pytest.mark.parametrize("n", [0, 1, 3, 100, 1000], ids=str)
def test_design_refuses_n_not_power_of_two(n):
    with pytest.raises(ValueError, match="power of two"):
        sobol_design(problem_from_spec(LAJQI2012), n)


def test_bootstrap_seed_zero_refused():
    with pytest.raises(ValueError, match="seed 0"):
        sobol_indices(ISHIGAMI, np.arange(80.0), second_order=False, seed=0)


def test_constant_output_gives_nan_not_garbage():
    X = sobol_design(ISHIGAMI, 64, second_order=True, seed=1)
    first, second = sobol_indices(ISHIGAMI, np.zeros(len(X)), seed=2)
    assert first[["S1", "ST"]].isna().all().all()
    assert len(second) == 3 and second["S2"].isna().all()


def test_negative_estimates_are_not_clipped():
    # x3 has S1 = 0; at N = 32 with this seed its estimate is -0.036: reported, not clipped to 0
    X = sobol_design(ISHIGAMI, 32, second_order=False, seed=4)
    first, _ = sobol_indices(ISHIGAMI, ishigami(X), second_order=False, num_resamples=50, seed=4)
    assert first["S1"].iloc[2] == pytest.approx(-0.0363, abs=1e-3)
    assert first["S1_conf"].iloc[2] > 0


def test_oat_design_matches_table3():
    design = oat_design(LAJQI2012)
    assert len(design) == 15
    ref = LAJQI2012.parameters.as_dict()
    for row in design.itertuples():
        lower, upper = LAJQI2012.ranges[row.parameter]
        expected = {"lower": lower, "reference": ref[row.parameter], "upper": upper}[row.level]
        assert row.value == expected
        for name in PARAMETER_NAMES:
            assert getattr(row, name) == (expected if name == row.parameter else ref[name])


@pytest.mark.parametrize("second_order", [True, False], ids=["second-order", "first-order"])
@pytest.mark.parametrize("n_resamples", [2, 64, 150], ids=lambda r: f"{r}-resamples")
def test_estimates_and_intervals_equal_salib(second_order, n_resamples):
    # qvm computes SALib's estimators in one vectorised pass; SALib itself is the oracle
    from SALib.analyze import sobol as salib_sobol

    a = [0, 1, 4.5, 9, 99]
    problem = {"num_vars": 5, "names": [f"x{i + 1}" for i in range(5)], "bounds": [[0, 1]] * 5}
    Y = 3.0 + 2.0 * sobol_g(sobol_design(problem, 256, second_order=second_order, seed=5), a)
    first, second = sobol_indices(problem, Y, second_order=second_order, num_resamples=n_resamples, seed=8608)
    ref = salib_sobol.analyze(
        problem, Y, calc_second_order=second_order, num_resamples=n_resamples, seed=8608
    )
    for key in ("S1", "S1_conf", "ST", "ST_conf"):
        np.testing.assert_allclose(first[key], ref[key], rtol=1e-12, atol=1e-15, err_msg=key)
    if second_order:
        i, j = np.triu_indices(5, 1)
        np.testing.assert_allclose(second["S2"], ref["S2"][i, j], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(second["S2_conf"], ref["S2_conf"][i, j], rtol=1e-12, atol=1e-15)
    else:
        assert second.empty


def test_s1_st_without_s2_equal_the_full_analysis():
    X = sobol_design(ISHIGAMI, 128, second_order=True, seed=9)
    full, _ = sobol_indices(ISHIGAMI, ishigami(X), num_resamples=40, seed=2)
    fast, second = sobol_indices(ISHIGAMI, ishigami(X), num_resamples=40, seed=2, with_s2=False)
    assert second.empty
    np.testing.assert_array_equal(fast.to_numpy(), full.to_numpy())
    with pytest.raises(ValueError, match="second-order design"):
        sobol_indices(ISHIGAMI, ishigami(X[: 128 * 5]), second_order=False, with_s2=True)
    with pytest.raises(ValueError, match="at least 2 bootstrap resamples"):
        sobol_indices(ISHIGAMI, ishigami(X), num_resamples=1)


@pytest.mark.parametrize("size", [0, 79, 81], ids=str)
def test_output_size_must_fit_the_design(size):
    with pytest.raises(ValueError, match="multiple of 8"):
        sobol_indices(ISHIGAMI, np.arange(float(size)), second_order=True)
