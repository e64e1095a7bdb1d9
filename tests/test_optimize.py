"""Design optimisation (qvm.optimize, qvm optimize) against the quarter car's exact optima.

The independent truth: for white road velocity (ISO 8608 with w = 2 over a band wide enough that
its edges do not matter) the stationary variances of the linear quarter car have closed forms
(derived in docs/optimisation.md from the Lyapunov equation / the standard rational-spectrum
integral), with M = m_s + m_u and q = 2 pi^2 G_d(n0) n0^2 V the road velocity intensity:

    travel          q M / (2 c)
    body acc.       q (k_t c^2 + k_s^2 M) / (2 c m_s^2)                  least at c = k_s sqrt(M / k_t)
    tyre force      q (M^3 k_s^2 - 2 M m_s m_u k_t k_s + m_s^2 m_u k_t^2 + M^2 k_t c^2) / (2 c m_s^2)
                    least at k_s = k_t m_s m_u / M^2, c = sqrt(k_t m_u) (m_s / M)^1.5
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from qvm.cli.main import main
from qvm.optimize import DesignProblem, OptimizeError, parse_constraint
from qvm.optimize.algorithms import hypervolume, run_optimization
from qvm.optimize.decisions import decide, knee, place_reference
from qvm.optimize.evaluate import Evaluator, metric_values
from qvm.optimize.robust import expand, tolerance_sample
from qvm.road import ISO8608Spectrum
from qvm.vehicle.parameters import LAJQI2012, vehicle_from_mapping

REPO_ROOT = Path(__file__).resolve().parents[1]

KMH = 1 / 3.6
TOLERANCE = REPO_ROOT / "config/vehicles/lajqi2012_tolerance.yaml"
# body acceleration alone: its PSD falls as 1/f^4 above the wheel hop, so 100 cycles/m is wide enough
WHITE_BODY = ISO8608Spectrum.of("C", band=(1e-4, 1e2))
SPEED = 72.0
# wide enough that the edges do not matter: the tyre force's 1/f^2 tail beyond n_hi V is < 2e-5
WHITE = ISO8608Spectrum.of("C", band=(1e-4, 1e4))
K_S, C_D, K_T, M_S, M_U = (55227.0, 5230.0, 201441.0, 295.0, 39.0)
M = M_S + M_U
Q = 2 * np.pi**2 * WHITE.gd_n0 * 0.1**2 * SPEED * KMH  # road velocity intensity [m^2/s]


def travel_var(c, k_s=K_S):
    return Q * M / (2 * c)


def body_var(c, k_s=K_S, k_t=K_T, m_s=M_S):
    return Q * (k_t * c**2 + k_s**2 * M) / (2 * c * m_s**2)


def tire_var(c, k_s=K_S):
    bracket = M**3 * k_s**2 - 2 * M * M_S * M_U * K_T * k_s + M_S**2 * M_U * K_T**2 + M**2 * K_T * c**2
    return Q * bracket / (2 * c * M_S**2)


C_COMFORT = K_S * np.sqrt(M / K_T)
KS_GRIP = K_T * M_S * M_U / M**2
C_GRIP = np.sqrt(K_T * M_U) * (M_S / M) ** 1.5


def problem(vary, objectives, **kw):
    return DesignProblem(LAJQI2012, tuple(vary), tuple(objectives), kw.pop("road", WHITE), (SPEED,), **kw)


# --- the closed forms against the spectral route ---------------------------------------------


@pytest.mark.parametrize("c", [1500.0, C_D, 7500.0])
@pytest.mark.parametrize("k_s", [20000.0, K_S, 110000.0])
def test_closed_forms_match_the_spectral_route(c, k_s):
    p = problem(("k_s", "c_d"), ("rms_body_acc", "rms_travel", "rms_tire_force"), bounds={"k_s": (1e4, 2e5)})
    values = metric_values(p, p.full_params([[k_s, c]]))
    assert values["rms_travel"][0, 0] ** 2 == pytest.approx(travel_var(c, k_s), rel=1e-6)
    assert values["rms_body_acc"][0, 0] ** 2 == pytest.approx(body_var(c, k_s), rel=1e-6)
    assert values["rms_tire_force"][0, 0] ** 2 == pytest.approx(tire_var(c, k_s), rel=5e-5)


def test_closed_form_optima_are_minima_of_the_closed_forms():
    # independent of qvm: the stated optima are the stationary points of the formulas above
    cs = C_COMFORT * np.array([0.99, 1.0, 1.01])
    assert np.argmin(body_var(cs)) == 1
    grid = np.array([[KS_GRIP * a, C_GRIP * b] for a in (0.99, 1, 1.01) for b in (0.99, 1, 1.01)])
    assert np.argmin(tire_var(grid[:, 1], grid[:, 0])) == 4


# --- the optimiser finds them ------------------------------------------------------------------


def test_optimiser_finds_the_comfort_optimal_damping():
    result = run_optimization(problem(["c_d"], ["rms_body_acc"]), population=16, generations=30, seed=5)
    (c,) = result.X[0]
    assert c == pytest.approx(C_COMFORT, rel=0.01)
    assert result.evaluation.metrics["rms_body_acc"][0] ** 2 == pytest.approx(body_var(C_COMFORT), rel=1e-3)
    assert len(result.X) == 1  # one objective: the single best design


def test_optimiser_finds_the_joint_road_holding_optimum():
    p = problem(["k_s", "c_d"], ["rms_tire_force"], bounds={"k_s": (5000.0, 120000.0)})
    result = run_optimization(p, population=20, generations=60, seed=5)
    k_s, c = result.X[0]
    assert k_s == pytest.approx(KS_GRIP, rel=0.01)
    assert c == pytest.approx(C_GRIP, rel=0.01)
    assert result.evaluation.metrics["rms_tire_force"][0] ** 2 == pytest.approx(
        tire_var(C_GRIP, KS_GRIP), rel=1e-3
    )


def test_two_objective_front_has_the_exact_fronts_hypervolume():
    # body acceleration against travel over c_d: the exact front is c in [c_comfort, c_max]
    p = problem(["c_d"], ["rms_body_acc", "rms_travel"], road=WHITE_BODY)
    result = run_optimization(p, population=100, generations=40, seed=2)
    c = np.linspace(C_COMFORT, p.upper[0], 20001)
    exact = np.column_stack([np.sqrt(body_var(c)), np.sqrt(travel_var(c))])
    ideal, nadir = exact.min(axis=0), exact.max(axis=0)
    assert hypervolume(result.F, ideal, nadir) == pytest.approx(hypervolume(exact, ideal, nadir), rel=0.01)
    # every front design is a true optimum: no damping below the comfort optimum
    assert result.X[:, 0].min() >= C_COMFORT * 0.999
    assert list(result.history.columns) == ["generation", "evaluations", "best", "hypervolume"]
    assert result.history["evaluations"].iloc[-1] == 100 * 40


def test_constrained_optimum_sits_on_its_active_constraint():
    # comfort wants c = 2249 N s/m, whose travel is above the limit: the optimum is the least c
    # that meets it, where q M / (2 c) = limit^2
    limit = float(0.9 * np.sqrt(travel_var(C_COMFORT)))
    p = problem(
        ["c_d"], ["rms_body_acc"], road=WHITE_BODY, constraints=(parse_constraint(f"rms_travel<={limit!r}"),)
    )
    result = run_optimization(p, population=16, generations=40, seed=3)
    assert result.X[0, 0] == pytest.approx(Q * M / (2 * limit**2), rel=0.01)
    assert result.evaluation.metrics["rms_travel"][0] == pytest.approx(limit, rel=1e-3)
    assert result.evaluation.metrics["rms_travel"][0] <= limit


def test_fronts_are_reproducible_for_a_seed():
    p = problem(["k_s", "c_d"], ["rms_weighted_body_acc", "dlc"], road=ISO8608Spectrum.of("C"))
    a = run_optimization(p, population=12, generations=6, seed=11)
    b = run_optimization(p, population=12, generations=6, seed=11)
    c = run_optimization(p, population=12, generations=6, seed=12)
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)
    assert a.X.shape != c.X.shape or not np.array_equal(a.X, c.X)


# --- robust mode -------------------------------------------------------------------------------


def _toleranced(**extra):
    """The paper's vehicle with independent tolerances on k_s, c_d and k_t (masses exact)."""
    data = yaml.safe_load(TOLERANCE.read_text())
    for name in ("m_s", "m_u"):
        del data["distributions"][name]
    return vehicle_from_mapping(data | extra, where="toleranced test vehicle")


def test_robust_mean_of_body_acceleration_variance_matches_its_closed_form():
    spec = _toleranced()
    p = DesignProblem(spec, ("c_d",), ("rms_body_acc",), WHITE_BODY, (SPEED,), bounds={"c_d": (1000, 8000)})
    deviations = tolerance_sample(spec, 1024, seed=3)
    candidate = 2500.0  # away from the reference: the tolerances scale with the candidate
    values = metric_values(p, expand(p.full_params([[candidate]]), deviations))["rms_body_acc"][0]
    moments = {}
    for name in ("k_s", "c_d", "k_t"):
        frozen = spec.distributions[name].frozen()
        scale = (candidate / C_D) if name == "c_d" else 1.0
        moments[name] = (
            frozen.mean() * scale,
            frozen.moment(2) * scale**2,
            frozen.expect(lambda x: 1 / x) / scale,
        )
    expected = (
        Q / (2 * M_S**2) * (moments["k_t"][0] * moments["c_d"][0] + moments["k_s"][1] * M * moments["c_d"][2])
    )
    assert np.mean(values**2) == pytest.approx(expected, rel=2e-4)
    # and the robust objective is mean + k std of the metric over that sample
    robust = p.replace(robust=2.0, robust_samples=1024, seed=3)
    got = Evaluator(robust)([[candidate]]).metrics["rms_body_acc"][0]
    assert got == pytest.approx(values.mean() + 2.0 * values.std(), rel=1e-12)


def test_robust_optimum_and_reliability_constraint():
    spec = vehicle_from_mapping(yaml.safe_load(TOLERANCE.read_text()), "tol")
    road = ISO8608Spectrum.of("C")
    nominal = DesignProblem(spec, ("c_d",), ("dlc",), road, (SPEED,), bounds={"c_d": (1000, 8000)})
    limit = 1.02 * float(Evaluator(nominal)([[2500.0]]).metrics["dlc"][0])
    p = nominal.replace(
        robust=1.0, robust_samples=32, constraints=(parse_constraint(f"P(dlc>{limit})<=0.1"),)
    )
    result = run_optimization(p, population=12, generations=15, seed=4)
    assert len(result.X) == 1
    assert result.evaluation.probabilities[p.reliability[0].text][0] <= 0.1


# --- decisions ---------------------------------------------------------------------------------


def test_knee_and_reference_placement():
    c = np.linspace(0, 1, 41)
    F = np.column_stack([c, (1 - c) ** 4])  # a sharp bend near the first objective's optimum
    index, method = knee(F)
    assert method in ("high trade-off", "equal pseudo-weights") and 0 < index < 40
    placement = place_reference(F, [0.6, 0.9], ["a", "b"])
    assert placement.dominated and F[placement.by, 0] <= 0.6 and F[placement.by, 1] <= 0.9
    assert not place_reference(F, [0.0, 0.0], ["a", "b"]).dominated


def test_paper_reference_damping_is_far_above_the_comfort_optimum():
    p = problem(["c_d"], ["rms_weighted_body_acc", "dlc"], road=ISO8608Spectrum.of("C"))
    result = run_optimization(p, population=20, generations=20, seed=1)
    decision = decide(result)
    assert decision.placement.dominated
    assert decision.reference["c_d"] > 3 * result.X[0, 0]
    assert "above the front's range" in decision.verdict and "dominated" in decision.verdict


# --- the command line ------------------------------------------------------------------------

OPT = ["optimize", "--speed", "72", "--population", "12", "--generations", "5"]


def _run(capsys, argv):
    assert main(argv) == 0, capsys.readouterr().err
    out = capsys.readouterr()
    return json.loads(out.out), out.err


def test_cli_json_front_is_reevaluated_by_qvm_ride(capsys, tmp_path):
    argv = [
        *OPT,
        "--road",
        "iso8608:C",
        "--speed",
        "50",
        "72",
        "--objectives",
        "rms_weighted_body_acc",
        "dlc",
    ]
    argv += [
        "--vary",
        "c_d",
        "k_s",
        "--constraint",
        "rms_travel<=0.02",
        "--json",
        "--out",
        str(tmp_path / "f.parquet"),
    ]
    data, err = _run(capsys, argv)
    assert set(data) >= {"objectives", "vary", "constraints", "route", "evaluations", "pareto"}
    assert data["route"] == "spectral" and data["evaluations"] == 60 and "generation" in err
    first = [row["rms_weighted_body_acc"] for row in data["pareto"]]
    assert first == sorted(first)
    for row in data["pareto"][:: max(1, len(data["pareto"]) // 3)]:
        vehicle = tmp_path / "v.yaml"
        params = LAJQI2012.parameters.as_dict() | {"c_d": row["c_d"], "k_s": row["k_s"]}
        vehicle.write_text(yaml.safe_dump({"name": "front design", "parameters": params}))
        rows, _ = _run(
            capsys,
            ["ride", "--vehicle", str(vehicle), "--road", "iso8608:C", "--speed", "50", "72", "--json"],
        )
        for metric in ("rms_weighted_body_acc", "dlc", "rms_travel"):  # worst case over the speeds
            assert row[metric] == pytest.approx(max(r[metric] for r in rows), rel=1e-12)
    from qvm.store import read_table, read_units

    assert len(read_table(tmp_path / "f.parquet")) == len(data["pareto"])
    assert read_units(tmp_path / "f.parquet")["c_d"] == "N*s/m"


def test_cli_time_domain_front_is_reevaluated_by_qvm_simulate(capsys, tmp_path):
    argv = [*OPT, "--population", "6", "--generations", "2", "--tire", "liftoff"]
    argv += ["--objectives", "rms_weighted_body_acc", "peak_tire_force", "--vary", "c_d", "--json"]
    data, _ = _run(capsys, argv)
    assert data["route"] == "time-domain"
    row = data["pareto"][0]
    vehicle = tmp_path / "v.yaml"
    vehicle.write_text(
        yaml.safe_dump(
            {"name": "front design", "parameters": LAJQI2012.parameters.as_dict() | {"c_d": row["c_d"]}}
        )
    )
    rows, _ = _run(
        capsys,
        [
            "simulate",
            "--vehicle",
            str(vehicle),
            "--speed",
            "72",
            "--tire",
            "liftoff",
            "--comfort",
            "--settle",
            "0",
            "--json",
        ],
    )
    for metric in ("rms_weighted_body_acc", "peak_tire_force"):
        assert row[metric] == pytest.approx(rows[0][metric], rel=1e-12)


BAD = [
    (["--objectives", "comfort", "--vary", "c_d"], "--objectives"),
    (["--objectives", "dlc", "--vary", "c"], "--vary"),
    (["--objectives", "dlc", "--vary", "c_d", "--bounds", "c_d=-5:100"], "--bounds c_d"),
    (["--objectives", "dlc", "--vary", "c_d", "--bounds", "c_d=9:1"], "--bounds c_d"),
    (["--objectives", "dlc", "--vary", "c_d", "--bounds", "c_d=1-9"], "--bounds"),
    (["--objectives", "dlc", "--vary", "c_d", "--bounds", "k_s=1:9"], "--bounds"),
    (["--objectives", "dlc", "--vary", "c_d", "--constraint", "dlc<0.3"], "--constraint"),
    (["--objectives", "dlc", "--vary", "c_d", "--constraint", "grip<=0.3"], "--constraint"),
    (["--objectives", "dlc", "--vary", "c_d", "--constraint", "P(dlc>0.3)<=0.1"], "--constraint"),
    (
        ["--objectives", "peak_body_acc", "--vary", "c_d", "--road", "iso8608:C", "--route", "spectral"],
        "--objectives",
    ),
    (["--objectives", "dlc", "--vary", "c_d", "--route", "spectral"], "--route"),
    (["--objectives", "dlc", "--vary", "c_d", "--robust", "1"], "--robust"),
    (["--objectives", "dlc", "--vary", "c_d", "--population", "2"], "--population"),
    (["--objectives", "dlc", "--vary", "c_d", "--generations", "x"], "--generations"),
    (["--objectives", "dlc", "--vary", "c_d", "--road", "iso8608:Z"], "iso8608:Z"),
    (["--objectives", "a", "b", "c", "d", "--vary", "c_d"], "--objectives"),
    (["--objectives", "dlc", "--vary", "c_d", "--speed", "-3"], "--speed"),
]


@pytest.mark.parametrize("extra, flag", BAD, ids=[" ".join(b[0][-2:]) for b in BAD])
def test_bad_inputs_are_refused_in_one_line(capsys, extra, flag):
    try:
        code = main(["optimize", "--speed", "72", *extra])
    except SystemExit as exc:  # argparse's own refusals (a type), through the one-line error
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("qvm optimize: error:") and flag in err, err


def test_problem_refuses_robust_without_distributions():
    with pytest.raises(OptimizeError, match="distributions"):
        problem(["c_d"], ["dlc"], robust=1.0)
