"""Parameter distributions of the vehicle file (qvm.vehicle.distributions, qvm.vehicle.parameters) against SALib's
reading of problem["dists"] and scipy.stats, and the output distributions' statistics."""

import copy
from pathlib import Path

import numpy as np
import pytest
from SALib.sample import sobol as salib_sample
from scipy import stats

from qvm.schemas import read_yaml_file
from qvm.sensitivity.sobol import oat_design, problem_from_spec, sobol_design, sobol_problem
from qvm.vehicle.distributions import Distribution, output_distribution, wilson_interval
from qvm.vehicle.parameters import (
    PARAMETER_NAMES,
    VehicleFileError,
    load_vehicle,
    vehicle_from_mapping,
)

ROOT = Path(__file__).resolve().parents[1]
BASE = read_yaml_file(ROOT / "config/vehicles/lajqi2012.yaml")
MIXED = {
    "k_s": {"dist": "truncnorm", "mean": 55227, "std": 920.45, "lower": 52465.65, "upper": 57988.35},
    "c_d": {"dist": "norm", "mean": 5230, "std": 174.33},
    "m_s": {"dist": "lognorm", "median": 295, "std_ln": 0.03},
    "m_u": {"dist": "uniform"},
}  # k_t not named: uniform on its range


def spec_with(**keys):
    return vehicle_from_mapping({**copy.deepcopy(BASE), **keys}, where="v.yaml")


def test_a_file_without_distributions_keeps_the_uniform_design_bit_for_bit():
    spec = spec_with()
    assert spec.is_uniform and sobol_problem(spec) == problem_from_spec(spec)
    ours = sobol_design(sobol_problem(spec), 128, seed=20120901)
    salib = salib_sample.sample(
        problem_from_spec(spec), 128, calc_second_order=True, scramble=True, seed=20120901
    )
    np.testing.assert_array_equal(ours, salib)


def test_salib_problem_means_what_the_vehicle_file_says():
    # SALib's meaning of the bounds rows (SALib.util._nonuniform_scale_samples): truncnorm
    # [lower, upper, mean, std], norm [mean, std], lognorm [ln-space mean, ln-space std], unif [lower, upper]
    problem = sobol_problem(spec_with(distributions=MIXED))
    assert problem["dists"] == ["truncnorm", "norm", "unif", "lognorm", "unif"]
    np.testing.assert_allclose(problem["bounds"][0], [52465.65, 57988.35, 55227, 920.45])
    np.testing.assert_allclose(problem["bounds"][1], [5230, 174.33])
    np.testing.assert_allclose(problem["bounds"][2], BASE["ranges"]["k_t"])
    np.testing.assert_allclose(problem["bounds"][3], [np.log(295), 0.03])
    np.testing.assert_allclose(problem["bounds"][4], BASE["ranges"]["m_u"])


@pytest.mark.parametrize("second_order", [True, False], ids=["second-order", "first-order"])
def test_transformed_design_equals_salibs_own_sample_with_dists(second_order):
    # SALib samples the same Sobol' points and maps them through scipy's inverse CDFs itself: the
    # same functions of the same numbers, except lognorm's ln(exp(mu)) round trip (1 ulp)
    problem = sobol_problem(spec_with(distributions=MIXED))
    ours = sobol_design(problem, 256, second_order=second_order, seed=11)
    salib = salib_sample.sample(copy.deepcopy(problem), 256, calc_second_order=second_order, seed=11)
    np.testing.assert_allclose(ours, salib, rtol=1e-13, atol=0)


def test_design_marginals_pass_a_ks_test_against_scipy():
    # the A and B rows are 2N points with each coordinate uniform (scrambled Sobol'), mapped through
    # the inverse CDF: each column's empirical distribution against the scipy.stats distribution the
    # file describes. A scrambled Sobol' sample is far closer to its distribution than an i.i.d. one
    # (KS distance ~ log(n)/n against ~ 1/sqrt(n)), so the p-value is near 1 and 0.01 never fails by chance
    spec = spec_with(distributions=MIXED)
    X = sobol_design(sobol_problem(spec), 1024, seed=5)
    step = 2 * 5 + 2
    rows = np.isin(np.arange(len(X)) % step, (0, step - 1))
    truth = {
        "k_s": stats.truncnorm(
            (52465.65 - 55227) / 920.45, (57988.35 - 55227) / 920.45, loc=55227, scale=920.45
        ),
        "c_d": stats.norm(5230, 174.33),
        "k_t": stats.uniform(120000, 200000),
        "m_s": stats.lognorm(0.03, scale=295),
        "m_u": stats.uniform(30, 29),
    }
    for j, name in enumerate(PARAMETER_NAMES):
        result = stats.kstest(X[rows, j], truth[name].cdf)
        assert result.pvalue > 0.01, name
        assert result.statistic < 3e-3, name  # 2048 points: an i.i.d. sample would be at ~ 0.02
    # a wrong reading fails: lognorm's median taken as its mean in ln space
    wrong = stats.kstest(X[rows, 3], stats.lognorm(0.03, scale=np.log(295)).cdf)
    assert wrong.pvalue < 1e-6


def test_truncnorm_draws_stay_inside_the_truncation():
    X = sobol_design(sobol_problem(spec_with(distributions=MIXED)), 512, seed=2)
    assert X[:, 0].min() >= 52465.65 and X[:, 0].max() <= 57988.35


def test_oat_keeps_the_ranges_with_distributions():
    spec = spec_with(distributions=MIXED)
    design = oat_design(spec)
    lower = design[design["level"] == "lower"].set_index("parameter")["value"]
    assert lower.to_dict() == {name: spec.ranges[name][0] for name in PARAMETER_NAMES}


def test_the_tolerance_vehicle_is_the_paper_vehicle_within_its_tolerances():
    spec = load_vehicle(ROOT / "config/vehicles/lajqi2012_tolerance.yaml")
    paper = load_vehicle(ROOT / "config/vehicles/lajqi2012.yaml")
    assert spec.parameters == paper.parameters
    tolerance = {"k_s": 0.05, "k_t": 0.05, "c_d": 0.10, "m_s": 0.03, "m_u": 0.03}
    for name, share in tolerance.items():
        d = spec.distribution(name)
        ref = getattr(paper.parameters, name)
        assert d.dist == "truncnorm"
        assert d.values["mean"] == ref
        np.testing.assert_allclose(
            [d.values["lower"], d.values["upper"]], [ref * (1 - share), ref * (1 + share)]
        )
        np.testing.assert_allclose(d.values["std"], ref * share / 3)
        np.testing.assert_allclose(spec.ranges[name], [ref * (1 - share), ref * (1 + share)])


BAD = [
    ({"k_s": {"dist": "norm", "mean": 55227}}, "'distributions.k_s' is missing ['std']"),
    ({"k_s": {"dist": "norm", "mean": 55227, "std": 0}}, "'distributions.k_s.std' must be > 0"),
    ({"k_s": {"dist": "norm", "mean": 5000, "std": 1000}}, "draws values <= 0"),
    (
        {"k_s": {"dist": "truncnorm", "mean": 55227, "std": 900, "lower": 58000, "upper": 52000}},
        "truncnorm needs lower < mean < upper",
    ),
    (
        {"k_s": {"dist": "truncnorm", "mean": 60000, "std": 900, "lower": 56000, "upper": 65000}},
        "must contain the reference parameters.k_s = 55227",
    ),
    ({"k_s": {"dist": "lognorm", "median": 55227, "std_ln": -0.1}}, "'distributions.k_s.std_ln' must be > 0"),
    ({"k_s": {"dist": "lognorm", "mean": 55227, "std": 1}}, "unknown key(s) ['mean', 'std']"),
    ({"k_s": {"dist": "uniform", "lower": 1}}, "unknown key(s) ['lower'] in 'distributions.k_s'"),
    ({"k_s": {"dist": "gamma"}}, "'distributions.k_s.dist'"),
    ({"c_s": {"dist": "uniform"}}, "unknown key(s) ['c_s'] in 'distributions'"),
]


@pytest.mark.parametrize(("distributions", "message"), BAD, ids=[m for _, m in BAD])
def test_bad_distributions_are_refused_naming_file_key_and_rule(distributions, message):
    with pytest.raises(VehicleFileError, match="^v.yaml: ") as info:
        spec_with(distributions=distributions)
    assert message in str(info.value)


def test_distributions_need_ranges():
    with pytest.raises(VehicleFileError, match="'distributions' needs 'ranges'"):
        spec_with(ranges=None, distributions={"k_s": {"dist": "uniform"}})


BAD_GROUPS = [
    ({"k_s": ["c_d"]}, "'groups.k_s' is named as a parameter"),
    ({"a": ["k_s"], "b": ["k_s", "c_d"]}, "both hold k_s"),
    ({"all": list(PARAMETER_NAMES)}, "at least two groups"),
    ({"a": ["x"]}, "'groups.a[0]'"),
    ({"a": []}, "'groups.a' must hold at least 1 items"),
]


@pytest.mark.parametrize(("groups", "message"), BAD_GROUPS, ids=[m for _, m in BAD_GROUPS])
def test_bad_groups_are_refused(groups, message):
    with pytest.raises(VehicleFileError, match="^v.yaml: ") as info:
        spec_with(groups=groups)
    assert message in str(info.value)


def test_groups_name_every_parameter_salib_style():
    spec = spec_with(groups={"stiffness": ["k_s", "k_t"], "masses": ["m_s", "m_u"]})
    assert spec.group_names() == ["stiffness", "c_d", "stiffness", "masses", "masses"]
    assert sobol_problem(spec)["groups"] == spec.group_names()
    assert spec.n_factors == 3  # stiffness, c_d, masses: the design has N (2 x 3 + 2) runs
    assert spec_with().group_names() == [] and spec_with().n_factors == 5


@pytest.mark.parametrize(("k", "n"), [(0, 50), (1, 50), (17, 100), (980, 1000), (2048, 2048)])
def test_wilson_interval_equals_scipy(k, n):
    lower, upper = wilson_interval(k, n, 0.95)
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert lower == pytest.approx(ci.low, abs=1e-12) and upper == pytest.approx(ci.high, abs=1e-12)


def test_output_distribution_of_a_known_sample():
    y = stats.norm(10, 2).ppf((np.arange(4000) + 0.5) / 4000)  # quantile-spaced: quantiles known
    out = output_distribution(y, thresholds=[12.0])
    assert out["n"] == 4000
    assert out["mean"] == pytest.approx(10, abs=1e-9) and out["std"] == pytest.approx(2, rel=2e-3)
    assert out["q05"] == pytest.approx(10 + 2 * stats.norm.ppf(0.05), abs=5e-3)
    assert out["q99"] == pytest.approx(10 + 2 * stats.norm.ppf(0.99), abs=2e-2)
    (exceed,) = out["exceedance"]
    assert exceed["P"] == pytest.approx(stats.norm.sf(1), abs=1e-3)
    assert exceed["P_lower"] < exceed["P"] < exceed["P_upper"]


def test_distribution_round_trips_through_salibs_format():
    for raw in MIXED.values():
        if raw["dist"] == "uniform":
            continue
        d = Distribution(raw["dist"], {k: float(v) for k, v in raw.items() if k != "dist"})
        back = Distribution.from_salib(*d.salib)
        assert back.dist == d.dist
        for key, value in d.values.items():
            assert back.values[key] == pytest.approx(value, rel=1e-14)


def test_a_and_b_rows_estimate_a_probability_at_least_as_well_as_independent_draws():
    # P(x1 + x2 > 1.2) = 0.8^2 / 2 = 0.32 for x uniform on [0, 1]^2 (closed form). Over 40 scramblings
    # of a Saltelli design, the estimate from its A and B rows is unbiased and scatters no more than
    # over 2N independent draws (the binomial standard deviation): the Wilson interval of
    # sobol/distributions.parquet is then conservative, and covers the truth
    from qvm.sensitivity.sobol import ab_rows

    problem = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[0, 1]] * 3}
    n_base, truth = 256, 0.32
    estimates, covered = [], 0
    for seed in range(1, 41):
        X = sobol_design(problem, n_base, seed=seed)
        rows = ab_rows(len(X), n_base)
        assert rows.sum() == 2 * n_base
        out = output_distribution(X[rows, 0] + X[rows, 1], thresholds=[1.2])
        (e,) = out["exceedance"]
        estimates.append(e["P"])
        covered += e["P_lower"] <= truth <= e["P_upper"]
    binomial_sd = np.sqrt(truth * (1 - truth) / (2 * n_base))
    assert abs(np.mean(estimates) - truth) < 3 * binomial_sd / np.sqrt(40)
    assert np.std(estimates, ddof=1) < binomial_sd
    assert covered >= 38  # 95 % intervals: at least 38 of 40 (measured: 40)


def test_distributions_figure_labels_units_and_marks_the_reference(tmp_path, monkeypatch):
    import pandas as pd
    from test_plots import check_layout

    from qvm.measures.columns import METRIC_UNITS
    from qvm.plots import distributions as figure
    from qvm.plots import layout

    drawn = []

    def checked_save(fig, path, dpi):
        fig.set_dpi(dpi)
        check_layout(fig)  # no text over another text or axes, nothing outside the figure
        drawn.append(fig)
        return save(fig, path, dpi)

    save = layout.save
    monkeypatch.setattr(figure.layout, "save", checked_save)
    rng = np.random.default_rng(2)
    metrics = ["peak_body_acc", "peak_tire_force", "max_travel"]
    runs = pd.DataFrame({"speed_kmh": np.repeat([10.0, 20.0, 40.0], 200)})
    for m in metrics:
        runs[m] = rng.lognormal(0, 0.1, len(runs)) * runs["speed_kmh"]
    reference = pd.DataFrame({"speed_kmh": [10.0, 20.0, 40.0], **{m: [10.0, 20.0, 40.0] for m in metrics}})
    path = figure.distributions_figure(runs, reference, metrics, tmp_path / "d.png", title="study", dpi=60)
    assert path.read_bytes()[:4] == b"\x89PNG"
    (fig,) = drawn
    axes = np.array(fig.axes).reshape(len(metrics), 3)
    for r, m in enumerate(metrics):
        assert [ax.get_xlabel() for ax in axes[r]] == [f"{m} [{METRIC_UNITS[m]}]"] * 3
    assert [ax.get_title() for ax in axes[0]] == ["10 km/h", "20 km/h", "40 km/h"]
    assert all(ax.get_ylabel() == "runs [%]" for ax in axes[:, 0])
    # each panel: its reference value dashed, its 5 % and 95 % quantiles dotted
    for r, m in enumerate(metrics):
        for c, speed in enumerate((10.0, 20.0, 40.0)):
            lines = axes[r, c].lines
            assert [ln.get_xdata()[0] for ln in lines if ln.get_linestyle() == "--"] == [speed]
            y = runs.loc[runs["speed_kmh"] == speed, m]
            dotted = [ln.get_xdata()[0] for ln in lines if ln.get_linestyle() == ":"]
            np.testing.assert_allclose(dotted, np.quantile(y, [0.05, 0.95]))
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["reference vehicle", "5 % and 95 % quantiles"]


def test_sobol_figures_name_groups(tmp_path, monkeypatch):
    import pandas as pd

    from qvm import plots
    from qvm.plots import layout

    drawn = []
    save = layout.save
    monkeypatch.setattr(layout, "save", lambda fig, path, dpi: drawn.append(fig) or save(fig, path, dpi))
    rows = [
        {"speed_kmh": v, "tire": "linear", "metric": "max_travel", "parameter": g, "S1": 0.3, "S1_conf": 0.02}
        | {"ST": 0.35, "ST_conf": 0.03}
        for v in (10.0, 20.0)
        for g in ("stiffness", "c_d", "masses")
    ]
    plots.sobol_indices_figure(pd.DataFrame(rows), tmp_path / "i.png", title="groups", dpi=50)
    conv = pd.DataFrame([r | {"n_base": n} for r in rows for n in (8, 16)])
    plots.sobol_convergence_figure(conv, tmp_path / "c.png", title="groups", dpi=50)
    indices, convergence = drawn
    assert [t.get_text() for t in indices.axes[0].get_xticklabels()] == ["stiffness", "c_d", "masses"]
    assert [t.get_text() for t in convergence.legends[0].get_texts()] == [
        "ST stiffness",
        "ST c_d",
        "ST masses",
    ]
