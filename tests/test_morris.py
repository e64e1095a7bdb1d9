"""Morris screening (qvm.sensitivity.morris) and exceedance indices (qvm.sensitivity.exceedance).

Oracles: a linear function (every elementary effect of x_i is a_i (range of x_i), sigma 0), a
quadratic term whose effects follow from the design's own points, the indicator 1[x_1 > 0.5]
(S1_1 = ST_1 = 1, the rest 0), and SALib's analyze on the same sample.
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from SALib.analyze import morris as salib_morris
from SALib.analyze import sobol as salib_sobol
from SALib.test_functions import Ishigami
from workflow_helpers import ROOT, make_project

from qvm.sensitivity.exceedance import (
    analyze_exceedance,
    exceedance_indices,
    exceedance_probability,
    exceedance_rows,
)
from qvm.sensitivity.morris import morris_design, morris_indices, morris_rankings, run_morris
from qvm.sensitivity.sobol import problem_from_spec, sobol_design
from qvm.store import read_table, read_units
from qvm.vehicle.parameters import load_vehicle

PROBLEM = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[0.0, 2.0], [-1.0, 1.0], [10.0, 15.0]]}
UNIT = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[0.0, 1.0]] * 3}
LEVELS = 4
DELTA = LEVELS / (2 * (LEVELS - 1))  # SALib's step in the unit cube


def test_linear_function_has_effects_a_times_range_and_no_spread():
    a = np.array([3.0, -2.0, 0.5])
    X = morris_design(PROBLEM, 30, levels=LEVELS, seed=5)
    assert X.shape == (30 * 4, 3)
    frame = morris_indices(PROBLEM, X, X @ a, levels=LEVELS)
    ranges = np.diff(PROBLEM["bounds"], axis=1)[:, 0]
    # every effect is the same difference quotient: equal up to rounding of X @ a
    np.testing.assert_allclose(frame["mu"], a * ranges, rtol=1e-12)
    np.testing.assert_allclose(frame["mu_star"], np.abs(a) * ranges, rtol=1e-12)
    np.testing.assert_allclose(frame["sigma"], 0.0, atol=1e-12 * np.abs(a * ranges).max())
    np.testing.assert_allclose(frame["mu_star_conf"], 0.0, atol=1e-12 * np.abs(a * ranges).max())


def test_quadratic_term_has_the_spread_of_its_design_points():
    b = 4.0
    X = morris_design(UNIT, 40, levels=LEVELS, seed=11)
    frame = morris_indices(UNIT, X, X[:, 0] + b * X[:, 1] ** 2, levels=LEVELS).set_index("parameter")
    # the effect of x2 on a step from x to x + DELTA is b ((x + DELTA)^2 - x^2) / DELTA = b (2 x + DELTA)
    steps = X.reshape(40, 4, 3)
    moved = np.diff(steps, axis=1)[:, :, 1] != 0
    low = np.minimum(steps[:, :-1, 1], steps[:, 1:, 1])[moved]
    effects = b * (2 * low + DELTA)
    assert effects.size == 40 and effects.std() > 0
    np.testing.assert_allclose(frame.loc["x2", "mu"], effects.mean(), rtol=1e-12)
    np.testing.assert_allclose(frame.loc["x2", "sigma"], effects.std(ddof=1), rtol=1e-10)
    np.testing.assert_allclose(frame.loc["x1", ["mu", "mu_star"]], 1.0, rtol=1e-12)
    np.testing.assert_allclose(frame.loc[["x1", "x3"], "sigma"], 0.0, atol=1e-12)


def test_morris_indices_are_salibs_analyze_on_the_same_sample():
    X = morris_design(UNIT, 25, levels=LEVELS, seed=3)
    Y = Ishigami.evaluate(X * 2 * np.pi - np.pi)
    ours = morris_indices(UNIT, X, Y, levels=LEVELS, num_resamples=200, conf_level=0.9, seed=17)
    theirs = salib_morris.analyze(UNIT, X, Y, num_resamples=200, conf_level=0.9, num_levels=LEVELS, seed=17)
    for key in ("mu", "mu_star", "sigma", "mu_star_conf"):
        np.testing.assert_array_equal(ours[key].to_numpy(), np.asarray(theirs[key], float))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: morris_design(UNIT, 1), "at least 2 trajectories"),
        (lambda: morris_design(UNIT, 4, levels=3), "even integer"),
        (lambda: morris_indices(UNIT, np.zeros((10, 3)), np.zeros(10)), r"multiple of 4"),
        (lambda: morris_indices(UNIT, np.zeros((8, 3)), np.r_[np.zeros(7), np.nan]), "non-finite"),
    ],
    ids=["one-trajectory", "odd-levels", "wrong-rows", "nan-output"],
)
def test_morris_refuses_bad_designs_and_outputs(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_indicator_of_one_parameter_has_all_its_variance():
    X = sobol_design(UNIT, 4096, second_order=True, seed=2)
    frame, note = exceedance_indices(UNIT, X[:, 0], 0.5, second_order=True, num_resamples=100, seed=3)
    frame = frame.set_index("parameter")
    assert note == ""
    # the other parameters never change the indicator: their estimates are exactly 0
    np.testing.assert_array_equal(frame.loc[["x2", "x3"], ["S1", "ST"]].to_numpy(), 0.0)
    # S1_1 and ST_1 estimate 1; at N = 4096 the sampling error is a few 0.01 (their intervals say so)
    np.testing.assert_allclose(frame.loc["x1", ["S1", "ST"]].to_numpy(float), 1.0, atol=0.05)
    assert (frame.loc["x1", ["S1_conf", "ST_conf"]] < 0.05).all()


def test_exceedance_indices_are_salibs_analyze_on_the_indicator():
    X = sobol_design(UNIT, 512, second_order=False, seed=9)
    Y = Ishigami.evaluate(X * 2 * np.pi - np.pi)
    ours, _ = exceedance_indices(UNIT, Y, 5.0, second_order=False, num_resamples=300, conf_level=0.95, seed=8)
    theirs = salib_sobol.analyze(
        UNIT, (Y > 5.0).astype(float), calc_second_order=False, num_resamples=300, conf_level=0.95, seed=8
    )
    # the same estimators on the same numbers; sums in another order: equal to rounding
    for key in ("S1", "ST"):
        np.testing.assert_allclose(ours[key], theirs[key], rtol=1e-10, atol=1e-12)
    # the same resamples (qvm.sensitivity.sobol's one-product bootstrap), summed in another order
    for key in ("S1_conf", "ST_conf"):
        np.testing.assert_allclose(ours[key], theirs[key], rtol=1e-8)


def test_constant_indicator_gives_nan_a_note_and_no_ranking():
    X = sobol_design(UNIT, 64, second_order=False, seed=1)
    frame, note = exceedance_indices(UNIT, X[:, 0], 2.0, second_order=False, num_resamples=20)
    assert frame[["S1", "ST", "S1_conf", "ST_conf"]].isna().all().all()
    assert note.startswith("no run of 320 exceeds")
    ids = {"speed_kmh": 20.0, "tire": "linear", "metric": "contact_loss_s", "threshold": 2.0}
    probability = pd.DataFrame([{**ids, "runs": 128, "P": 0.0, "P_se": 0.0, "note": note}])
    [row] = exceedance_rows(frame.assign(**ids), probability)
    assert row["top"] is None and row["unit"] == "s"


def test_exceedance_probability_and_its_binomial_error():
    y = np.array([0.0, 0.2, 0.05, 0.3, 0.9, 0.0])
    p, se, n = exceedance_probability(y, 0.1, [True, True, True, True, False, False])
    assert (p, n) == (0.5, 4)
    assert se == pytest.approx(np.sqrt(0.25 / 4), rel=1e-15)


SCREENING = "screening: {morris: {trajectories: 3, levels: 4, speeds_kmh: [40]}}\n"
EXCEEDANCE = (
    "sobol: {exceedance: [{metric: contact_loss_s, threshold: 0.05}, {metric: max_travel, threshold: 1.0}]}\n"
)


@pytest.mark.slow
def test_the_stages_on_a_tiny_study(tmp_path):
    """Morris and exceedance rules through Snakemake on the tiny Sobol study (N = 16, 40 km/h)."""
    project = make_project(tmp_path)
    (project / "screening.yaml").write_text(SCREENING + EXCEEDANCE)
    targets = [
        "results/tiny/screening/morris.parquet",
        "results/tiny/figures/morris_linear.png",
        "results/tiny/sobol/indices_exceedance.parquet",
        "results/tiny/sobol/exceedance.parquet",
    ]
    snakemake = str(ROOT / ".venv" / "bin" / "snakemake")
    args = [snakemake, *targets, "-j2", "--configfile", "tiny.yaml", "screening.yaml"]
    run = subprocess.run(args, cwd=project, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-4000:]
    results = project / "results" / "tiny"

    morris = read_table(results / "screening" / "morris.parquet")
    assert len(morris) == 6 * 5 and set(morris["speed_kmh"]) == {40.0}
    assert read_units(results / "screening" / "morris.parquet")["speed_kmh"] == "km/h"
    units = json.loads(pq.read_schema(results / "screening" / "morris.parquet").metadata[b"metric_units"])
    assert units["peak_tire_force"] == "N"
    [ranking] = [r for r in morris_rankings(morris) if r["metric"] == "peak_body_acc"]
    assert [r["mu_star"] for r in ranking["cases"][0]["order"]] == sorted(
        morris.loc[morris["metric"] == "peak_body_acc", "mu_star"], reverse=True
    )

    probability = read_table(results / "sobol" / "exceedance.parquet")
    assert list(probability["metric"]) == ["contact_loss_s", "max_travel"]
    assert (probability["runs"] == 32).all()  # the A and B runs of N = 16
    travel = probability.iloc[1]
    assert travel["P"] == 0.0 and travel["note"].startswith("no run of 192 exceeds")
    sobol = read_table(results / "sobol" / "metrics.parquet").sort_values("sample")
    step = 12  # runs per base sample: 2D + 2
    a_and_b = sobol["sample"].to_numpy() % step
    expected = (sobol["contact_loss_s"].to_numpy()[(a_and_b == 0) | (a_and_b == step - 1)] > 0.05).mean()
    assert probability.iloc[0]["P"] == expected
    indices = read_table(results / "sobol" / "indices_exceedance.parquet")
    assert len(indices) == 2 * 5 and indices.loc[indices["metric"] == "max_travel", "ST"].isna().all()


def test_run_morris_writes_every_case(tmp_path, repo_root):
    spec_path = repo_root / "config" / "vehicles" / "lajqi2012.yaml"
    morris = {
        "trajectories": 2,
        "levels": 4,
        "seed": 1,
        "bootstrap": 20,
        "confidence": 0.9,
        "metrics": ["max_travel"],
    }
    road = {"length": 27.78, "bumps": [{"start": 11.11, "length": 1.39, "height": 0.05}]}
    out = tmp_path / "morris.parquet"
    run_morris(spec_path, road, {"dt": 0.001, "duration": 3.0}, morris, [40], ["linear", "liftoff"], out)
    table = read_table(out)
    assert list(table["tire"].unique()) == ["linear", "liftoff"] and len(table) == 2 * 5
    assert (table["mu_star"] > 0).all()
    problem = problem_from_spec(load_vehicle(spec_path))
    assert list(table["parameter"].unique()) == problem["names"]
    with pytest.raises(ValueError, match="screening.morris.speeds_kmh: at 10 km/h"):
        run_morris(spec_path, road, {"dt": 0.001, "duration": 3.0}, morris, [10], ["linear"], out)


def test_analyze_exceedance_refuses_a_table_without_every_run(tmp_path, repo_root):
    spec_path = repo_root / "config" / "vehicles" / "lajqi2012.yaml"
    sobol = {"n_base": 2, "second_order": False, "bootstrap": 10, "confidence": 0.95, "bootstrap_seed": 1}
    sobol["exceedance"] = [{"metric": "contact_loss_s", "threshold": 0.1}]
    metrics = pd.DataFrame(
        {"sample": np.arange(5), "speed_kmh": 20.0, "tire": "linear", "contact_loss_s": 0.0}
    )
    metrics.to_parquet(tmp_path / "m.parquet")
    with pytest.raises(ValueError, match="expected 0..13"):
        analyze_exceedance(
            spec_path, tmp_path / "m.parquet", sobol, [20], ["linear"], tmp_path / "i", tmp_path / "p"
        )


def test_run_morris_on_a_generated_road(tmp_path, repo_root):
    """The screening runs over the study's road whatever its type: on an ISO 8608 road the
    elementary effects of rms travel follow the damper (the ride study's ST 0.95, docs/ride.md)."""
    spec_path = repo_root / "config" / "vehicles" / "lajqi2012.yaml"
    morris = {
        "trajectories": 6,
        "levels": 4,
        "seed": 1,
        "bootstrap": 20,
        "confidence": 0.9,
        "metrics": ["rms_body_acc", "max_travel"],
    }
    road = {"type": "iso8608", "class": "C", "length": 200.0, "seed": 7}
    out = tmp_path / "morris.parquet"
    simulation = {"dt": 0.001, "duration": 10.0}
    run_morris(spec_path, road, simulation, morris, [72], ["linear"], out)
    table = read_table(out).set_index(["metric", "parameter"])
    assert (table["mu_star"] > 0).all()
    assert table.loc["max_travel", "mu_star"].idxmax() == "c_d"
    with pytest.raises(
        ValueError, match="at 90 km/h simulation.duration = 10.0 s drives past the road's end"
    ):
        run_morris(spec_path, road, simulation, morris, [90], ["linear"], out)
