"""The project's own Sobol path (qvm.sensitivity.sobol) on SALib's test functions with analytic indices,
and its bootstrap against SALib's estimators as the oracle."""

import itertools
import warnings

import numpy as np
import pytest
from SALib.analyze import sobol as salib_sobol
from SALib.test_functions import Ishigami, Sobol_G

from qvm.sensitivity.sobol import (
    _bootstrap,
    n_sobol_samples,
    oat_design,
    problem_from_spec,
    sobol_design,
    sobol_indices,
)
from qvm.vehicle.parameters import LAJQI2012, PARAMETER_NAMES

ISHIGAMI = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-np.pi, np.pi]] * 3}
G_A = np.array([0, 1, 4.5, 9, 99.0])  # Sobol' G coefficients: one dominant input, then ever less important
G_PROBLEM = {"num_vars": 5, "names": [f"x{i + 1}" for i in range(5)], "bounds": [[0, 1]] * 5}

# Tolerances where qvm's bootstrap and SALib sum the same terms in a different order (a BLAS
# matrix product against numpy's pairwise mean). The indices are fractions of the variance of a
# standardised output, O(1), each a ratio of means of N terms of O(1); reordering a float64 sum of
# N terms moves it by at most ~N eps = 256 * 2.2e-16 = 6e-14 at the N = 256 used here, and S2
# subtracts two S1 estimates, tripling that: 2e-13 (observed: 2e-15).
INDEX_ATOL = 2e-13
# conf = z std(ddof=1) of R estimates; an error d in each moves the std by at most d sqrt(R / (R - 1))
# <= 1.42 d, times z = 1.96 at 95 %: 1.96 * 1.42 * 2e-13 = 6e-13.
CONF_ATOL = 6e-13


def ishigami_truth(a=7.0, b=0.1):
    """Analytic S1, ST and S13 of the Ishigami function (Ishigami & Homma 1990; SALib ships none).

    With x_i uniform on [-pi, pi], f = sin x1 (1 + b x3^4) + a sin^2 x2 splits into
    f1 = sin x1 (1 + b E[x3^4]), f2 = a (sin^2 x2 - 1/2) and f13 = b sin x1 (x3^4 - E[x3^4]),
    with E[sin^2] = 1/2, E[x3^4] = pi^4 / 5, E[x3^8] = pi^8 / 9, Var[sin^2 x2] = 1/8. So
    V1 = (1 + b pi^4 / 5)^2 / 2, V2 = a^2 / 8, V13 = (b^2 / 2) (pi^8 / 9 - pi^8 / 25), V3 = 0.
    """
    v1 = 0.5 * (1 + b * np.pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * np.pi**8 * (1 / 18 - 1 / 50)
    var = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / var, np.array([v1 + v13, v2, v13]) / var, v13 / var


def test_ishigami_analytic_values():
    # a = 7, b = 0.1: the values quoted throughout the literature (and in SALib's Ishigami docstring)
    s1, st, _ = ishigami_truth(a=7.0, b=0.1)
    np.testing.assert_allclose(s1, [0.3139, 0.4424, 0.0], atol=1e-4)
    np.testing.assert_allclose(st, [0.5576, 0.4424, 0.2437], atol=1e-4)


def test_ishigami_through_project_sampling_and_analysis():
    X = sobol_design(ISHIGAMI, 2**13, second_order=True, seed=101)
    assert X.shape == (n_sobol_samples(2**13, 3, True), 3)
    first, second = sobol_indices(
        ISHIGAMI, Ishigami.evaluate(X), second_order=True, num_resamples=200, seed=7
    )
    s1, st, s13 = ishigami_truth()
    # SALib's own regression tests use atol 5e-2 on S1/ST at N = 1000-ish; we are tighter at N = 8192
    np.testing.assert_allclose(first["S1"], s1, atol=3e-2)
    np.testing.assert_allclose(first["ST"], st, atol=3e-2)
    # the analytic value lies inside the bootstrap interval widened by the sampling slack
    assert np.all(np.abs(first["ST"] - st) < first["ST_conf"] + 2e-2)
    s2 = second.set_index(["parameter_i", "parameter_j"])["S2"]
    assert s2[("x1", "x3")] == pytest.approx(s13, abs=5e-2)  # only x1 and x3 interact
    assert abs(s2[("x1", "x2")]) < 5e-2 and abs(s2[("x2", "x3")]) < 5e-2


@pytest.mark.parametrize("a", [G_A.tolist(), [0, 0, 0, 9, 9]], ids=["g-classic", "g-two-important"])
def test_sobol_g_through_project_path(a):
    a = np.array(a, dtype=float)
    problem = {"num_vars": a.size, "names": [f"x{i + 1}" for i in range(a.size)], "bounds": [[0, 1]] * a.size}
    X = sobol_design(problem, 2**12, second_order=False, seed=11)
    first, second = sobol_indices(
        problem, Sobol_G.evaluate(X, a), second_order=False, num_resamples=100, seed=3
    )
    assert second.empty
    np.testing.assert_allclose(first["S1"], Sobol_G.sensitivity_index(a), atol=3e-2)
    np.testing.assert_allclose(first["ST"], Sobol_G.total_sensitivity_index(a), atol=3e-2)


def test_design_is_seeded_and_seed_matters():
    problem = problem_from_spec(LAJQI2012)
    a = sobol_design(problem, 64, seed=5)
    np.testing.assert_array_equal(a, sobol_design(problem, 64, seed=5))  # same call, same machine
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
    first, _ = sobol_indices(ISHIGAMI, Ishigami.evaluate(X), second_order=False, num_resamples=50, seed=4)
    assert first["S1"].iloc[2] == pytest.approx(-0.0363, abs=1e-3)
    assert first["S1_conf"].iloc[2] > 0


def test_oat_design_matches_table3():
    design = oat_design(LAJQI2012)
    assert len(design) == 15
    ref = LAJQI2012.parameters.as_dict()
    for row in design.itertuples():
        lower, upper = LAJQI2012.ranges[row.parameter]
        expected = {"lower": lower, "reference": ref[row.parameter], "upper": upper}[row.level]
        assert row.value == expected  # copied, not computed
        for name in PARAMETER_NAMES:
            assert getattr(row, name) == (expected if name == row.parameter else ref[name])


def _g_output(second_order):
    # shifted and scaled so that the standardisation inside the analysis matters
    return 3.0 + 2.0 * Sobol_G.evaluate(sobol_design(G_PROBLEM, 256, second_order=second_order, seed=5), G_A)


@pytest.mark.parametrize("second_order", [True, False], ids=["second-order", "first-order"])
@pytest.mark.parametrize("n_resamples", [2, 64, 150], ids=lambda r: f"{r}-resamples")
def test_estimates_and_intervals_equal_salib(second_order, n_resamples):
    # SALib's analyze is the oracle: same estimators, same resample indices (same seed)
    Y = _g_output(second_order)
    first, second = sobol_indices(
        G_PROBLEM, Y, second_order=second_order, num_resamples=n_resamples, seed=8608
    )
    ref = salib_sobol.analyze(
        G_PROBLEM, Y, calc_second_order=second_order, num_resamples=n_resamples, seed=8608
    )
    for key in ("S1", "ST"):
        np.testing.assert_allclose(first[key], ref[key], rtol=0, atol=INDEX_ATOL, err_msg=key)
        np.testing.assert_allclose(
            first[f"{key}_conf"], ref[f"{key}_conf"], rtol=0, atol=CONF_ATOL, err_msg=key
        )
    if second_order:
        i, j = np.triu_indices(5, 1)
        np.testing.assert_allclose(second["S2"], ref["S2"][i, j], rtol=0, atol=INDEX_ATOL)
        np.testing.assert_allclose(second["S2_conf"], ref["S2_conf"][i, j], rtol=0, atol=CONF_ATOL)
    else:
        assert second.empty


@pytest.mark.parametrize("n_resamples", [2, 64, 150], ids=lambda r: f"{r}-resamples")
def test_every_resample_equals_salib_estimators(n_resamples):
    # stronger than the intervals: each resampled S1, ST and S2 of the one-product bootstrap equals
    # SALib's estimator called on the gathered arrays A[r], AB[r, j], B[r] of the same indices r
    Y = _g_output(True)
    Y = (Y - Y.mean()) / Y.std()
    N, D = 256, 5
    A, B, AB, BA = salib_sobol.separate_output_values(Y, D, N, True)
    pairs = list(itertools.combinations(range(D), 2))
    r = np.random.default_rng(8608).integers(N, size=(N, n_resamples))
    s1, st, s2 = _bootstrap(A, B, AB, BA, pairs, r)
    assert s1.shape == st.shape == (n_resamples, D) and s2.shape == (n_resamples, len(pairs))
    for j in range(D):
        np.testing.assert_allclose(
            s1[:, j], salib_sobol.first_order(A[r], AB[r, j], B[r]), rtol=0, atol=INDEX_ATOL
        )
        np.testing.assert_allclose(
            st[:, j], salib_sobol.total_order(A[r], AB[r, j], B[r]), rtol=0, atol=INDEX_ATOL
        )
    for p, (j, k) in enumerate(pairs):
        oracle = salib_sobol.second_order(A[r], AB[r, j], AB[r, k], BA[r, j], B[r])
        np.testing.assert_allclose(s2[:, p], oracle, rtol=0, atol=INDEX_ATOL)


def test_bootstrap_of_constant_resamples_is_zero():
    # SALib's analyze gives a zero interval when every drawn A and B value is the same
    N, D = 8, 3
    A, B = np.ones(N), np.ones(N)
    AB = np.random.default_rng(1).normal(size=(N, D))
    r = np.zeros((N, 4), dtype=int)
    s1, st, s2 = _bootstrap(A, B, AB, None, [], r)
    assert not s1.any() and not st.any() and s2.shape == (4, 0)


def test_s1_st_without_s2_equal_the_full_analysis():
    X = sobol_design(ISHIGAMI, 128, second_order=True, seed=9)
    full, _ = sobol_indices(ISHIGAMI, Ishigami.evaluate(X), num_resamples=40, seed=2)
    fast, second = sobol_indices(ISHIGAMI, Ishigami.evaluate(X), num_resamples=40, seed=2, with_s2=False)
    assert second.empty
    # the point estimates are the same expressions on the same inputs: identical
    np.testing.assert_array_equal(fast[["S1", "ST"]].to_numpy(), full[["S1", "ST"]].to_numpy())
    # the intervals come from matrix products of different widths (without and with the S2 terms),
    # which a BLAS may block and sum differently: equal to the rounding of those sums
    for key in ("S1_conf", "ST_conf"):
        np.testing.assert_allclose(fast[key], full[key], rtol=0, atol=CONF_ATOL, err_msg=key)
    with pytest.raises(ValueError, match="second-order design"):
        sobol_indices(ISHIGAMI, Ishigami.evaluate(X[: 128 * 5]), second_order=False, with_s2=True)
    with pytest.raises(ValueError, match="at least 2 bootstrap resamples"):
        sobol_indices(ISHIGAMI, Ishigami.evaluate(X), num_resamples=1)


def test_the_analysis_needs_neither_salib_nor_scipy_stats():
    # the analysis jobs would pay over a second of start-up to import them; the estimates equal
    # SALib's (test_estimates_and_intervals_equal_salib)
    import subprocess
    import sys

    code = (
        "import sys, numpy as np; from qvm.sensitivity.sobol import sobol_indices; "
        f"p = {G_PROBLEM!r}; y = np.random.default_rng(1).random(16 * 12); "
        "sobol_indices(p, y, num_resamples=10); "
        "print([m for m in ('SALib', 'scipy.stats') if m in sys.modules])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("size", [0, 79, 81], ids=str)
def test_output_size_must_fit_the_design(size):
    with pytest.raises(ValueError, match="multiple of 8"):
        sobol_indices(ISHIGAMI, np.arange(float(size)), second_order=True)


# --- moment-independent indices (qvm.sensitivity.moment_free) -------------------------------------


def test_delta_and_pawn_equal_salib_on_the_same_inputs():
    from SALib.analyze import delta, pawn
    from SALib.sample import latin

    from qvm.sensitivity.moment_free import moment_free_indices

    X = latin.sample(ISHIGAMI, 600, seed=2)
    Y = Ishigami.evaluate(X)
    ours = moment_free_indices(ISHIGAMI, X, Y, num_resamples=4, seed=11, slices=8)
    with warnings.catch_warnings():  # SALib's notes on its binning, as moment_free_indices does
        warnings.simplefilter("ignore")
        d = delta.analyze(ISHIGAMI, X, Y, num_resamples=4, seed=11)
    p = pawn.analyze(ISHIGAMI, X, Y, S=8)
    # the same calls on the same inputs and seed: the same numbers
    np.testing.assert_array_equal(ours["delta"], d["delta_raw"])
    np.testing.assert_array_equal(ours["delta_conf"], d["delta_raw_conf"])
    np.testing.assert_array_equal(ours["delta_balanced"], d["delta_balanced"])
    np.testing.assert_array_equal(ours["S1_delta"], d["S1"])
    np.testing.assert_array_equal(ours["pawn_median"], p["median"])
    np.testing.assert_array_equal(ours["pawn_cv"], p["CV"])


def test_delta_of_ishigami_equals_the_published_values():
    # SALib's regression test (tests/test_regression.py: test_regression_delta): Latin hypercube,
    # N = 10000, a = 7, b = 0.1: delta = 0.210, 0.358, 0.155 (atol 0.05, rtol 0.1 there, kept here)
    from SALib.sample import latin

    from qvm.sensitivity.moment_free import moment_free_indices

    X = latin.sample(ISHIGAMI, 10000, seed=1)
    frame = moment_free_indices(ISHIGAMI, X, Ishigami.evaluate(X), num_resamples=4, seed=4)
    np.testing.assert_allclose(frame["delta"], [0.210, 0.358, 0.155], atol=5e-2, rtol=1e-1)


def test_pawn_of_ishigami_equals_the_published_values():
    # Pianosi and Wagener (2018), Ishigami with A = 2, B = 1, N = 500, S = 10: median KS 0.5, 0.16,
    # 0.29 (SALib's tests/test_pawn.py). KS distances of 50-point slices scatter by about 0.03
    # between Latin hypercubes (five seeds: 0.476-0.492, 0.112-0.154, 0.267-0.294); 0.06 covers it
    from SALib.sample import latin

    from qvm.sensitivity.moment_free import moment_free_indices

    X = latin.sample(ISHIGAMI, 500, seed=1)
    frame = moment_free_indices(ISHIGAMI, X, Ishigami.evaluate(X, A=2.0, B=1.0), num_resamples=2, slices=10)
    np.testing.assert_allclose(frame["pawn_median"], [0.5, 0.16, 0.29], atol=0.06)


def test_delta_of_a_nearly_constant_output_is_finite_and_bounded():
    # a metric as the lift-off tyre's min_tire_force: 0 in 98.8 % of the runs, the rest set by
    # x1 alone. Delta stays a distance between densities, in [0, 1] within its interval, and
    # ranks x1 first; an output constant everywhere has no delta (NaN), not an error
    from qvm.sensitivity.moment_free import moment_free_indices

    X = sobol_design(ISHIGAMI, 512, second_order=False, seed=5)
    rng = np.random.default_rng(3)
    Y = np.where(rng.random(X.shape[0]) < 0.988, 0.0, 1.0 + X[:, 0] ** 2)
    frame = moment_free_indices(ISHIGAMI, X, Y, num_resamples=4, seed=2)
    assert np.isfinite(frame["delta"]).all()
    assert (frame["delta"] - frame["delta_conf"] <= 1).all() and (
        frame["delta"] + frame["delta_conf"] >= 0
    ).all()
    assert frame["pawn_median"].between(0, 1).all()
    constant = moment_free_indices(ISHIGAMI, X, np.zeros(X.shape[0]), num_resamples=4, seed=2)
    assert constant["delta"].isna().all() and (constant["note"] != "").all()


def test_delta_of_a_degenerate_output_is_nan_with_a_note_not_an_error():
    # three runs of 512 away from 0 (a tiny study's contact_loss_s): SALib's delta raises
    # "Singular matrix" on a bootstrap resample without spread; the study gets NaN and a note
    from SALib.analyze import delta

    from qvm.sensitivity.moment_free import moment_free_indices

    X = sobol_design(ISHIGAMI, 128, second_order=False, seed=5)[:512]
    Y = np.zeros(X.shape[0])
    Y[:3] = [0.2, 0.5, 0.9]
    with pytest.raises(ValueError, match="Singular matrix"):  # SALib itself, called as the stage did
        delta.analyze(ISHIGAMI, X, Y, num_resamples=10, seed=1)
    frame = moment_free_indices(ISHIGAMI, X, Y, num_resamples=10, seed=1)
    for column in ("delta", "delta_conf", "delta_balanced", "S1_delta", "S1_delta_conf"):
        assert frame[column].isna().all(), column
    assert frame["pawn_median"].between(0, 1).all()  # PAWN compares CDFs: still defined
    note = frame["note"][0]
    assert note.startswith("delta not estimated: ") and "Singular matrix" in note
    assert "0.59% of the runs differ from its most common value" in note


# --- parameter groups (the vehicle file's groups: SALib's problem["groups"]) -------------------


def _sobol_g_group_truth(a, groups):
    """Closed-form S1 and ST of groups of the Sobol' G function (a product of independent factors).

    With V_i = 1 / (3 (1 + a_i)^2), the partial variance of a set u of inputs (all its subsets) is
    prod_{i in u} (1 + V_i) - 1 and V = prod_i (1 + V_i) - 1 (Saltelli et al. 2010, eq. 29), so
    S_u = (prod_u (1 + V_i) - 1) / V and ST_u = 1 - (prod_{not u} (1 + V_i) - 1) / V.
    """
    v = 1.0 / (3.0 * (1.0 + a) ** 2)
    total = np.prod(1 + v) - 1
    names = list(dict.fromkeys(groups))
    member = np.array(groups)
    s1 = [(np.prod(1 + v[member == g]) - 1) / total for g in names]
    st = [1 - (np.prod(1 + v[member != g]) - 1) / total for g in names]
    return np.array(s1), np.array(st)


G_GROUPS = ["ab", "ab", "c", "de", "de"]


def test_grouped_design_has_n_2g_plus_2_rows_named_by_group():
    from qvm.sensitivity.sobol import design_runs, factor_names

    problem = {**G_PROBLEM, "groups": G_GROUPS}
    assert factor_names(problem) == ["ab", "c", "de"]
    X = sobol_design(problem, 64, second_order=True, seed=3)
    assert X.shape == (64 * (2 * 3 + 2), 5) == (design_runs(problem, 64, True), 5)
    assert sobol_design(problem, 64, second_order=False, seed=3).shape == (64 * 5, 5)
    # a block [A, AB_ab, AB_c, AB_de, BA_ab, BA_c, BA_de, B]: AB_ab takes x1 and x2 from B
    block = X[:8]
    A, B = block[0], block[-1]
    np.testing.assert_array_equal(block[1], np.r_[B[:2], A[2:]])
    np.testing.assert_array_equal(block[3], np.r_[A[:3], B[3:]])


def test_grouped_indices_of_sobol_g_equal_the_closed_form():
    problem = {**G_PROBLEM, "groups": G_GROUPS}
    X = sobol_design(problem, 2**13, second_order=True, seed=21)
    first, second = sobol_indices(problem, Sobol_G.evaluate(X, G_A), num_resamples=100, seed=5)
    s1, st = _sobol_g_group_truth(G_A, G_GROUPS)
    assert list(first["parameter"]) == ["ab", "c", "de"]
    np.testing.assert_allclose(first["S1"], s1, atol=2e-2)
    np.testing.assert_allclose(first["ST"], st, atol=2e-2)
    assert list(zip(second["parameter_i"], second["parameter_j"], strict=True)) == [
        ("ab", "c"),
        ("ab", "de"),
        ("c", "de"),
    ]


def test_grouped_ishigami_x1_x3_equals_the_closed_form():
    # {x1, x3} together carry every variance term but V2: S = ST = 1 - V2 / V; x2 alone S = ST = V2 / V;
    # no interaction between the two groups, so their S2 is 0
    problem = {**ISHIGAMI, "groups": ["x13", "x2", "x13"]}
    X = sobol_design(problem, 2**13, second_order=True, seed=31)
    first, second = sobol_indices(problem, Ishigami.evaluate(X), num_resamples=100, seed=3)
    s1, _, _ = ishigami_truth()
    truth = np.array([1 - s1[1], s1[1]])
    np.testing.assert_allclose(first["S1"], truth, atol=3e-2)
    np.testing.assert_allclose(first["ST"], truth, atol=3e-2)
    assert abs(second["S2"].iloc[0]) < 5e-2


@pytest.mark.parametrize("second_order", [True, False], ids=["second-order", "first-order"])
def test_grouped_estimates_and_intervals_equal_salib(second_order):
    # SALib's analyze with groups is the oracle: the same estimators on the groups' AB columns and the
    # same resample indices; the tolerances are those of the ungrouped comparison (sums reordered)
    problem = {**G_PROBLEM, "groups": G_GROUPS}
    Y = 3.0 + 2.0 * Sobol_G.evaluate(sobol_design(problem, 256, second_order=second_order, seed=5), G_A)
    first, second = sobol_indices(problem, Y, second_order=second_order, num_resamples=80, seed=8608)
    ref = salib_sobol.analyze(problem, Y, calc_second_order=second_order, num_resamples=80, seed=8608)
    for key in ("S1", "ST"):
        np.testing.assert_allclose(first[key], ref[key], rtol=0, atol=INDEX_ATOL, err_msg=key)
        np.testing.assert_allclose(first[f"{key}_conf"], ref[f"{key}_conf"], rtol=0, atol=CONF_ATOL)
    if second_order:
        i, j = np.triu_indices(3, 1)
        np.testing.assert_allclose(second["S2"], ref["S2"][i, j], rtol=0, atol=INDEX_ATOL)
        np.testing.assert_allclose(second["S2_conf"], ref["S2_conf"][i, j], rtol=0, atol=CONF_ATOL)
