"""The summary and index tables of qvm.report.summary, from small hand-made tables (no simulation).

The end-to-end check of the real study's summary is tests/test_workflow.py; here the templates
are exercised on cases the tiny study does not reach (one tyre model, every interval narrow).
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from workflow_helpers import external_references

from qvm.measures.columns import METRIC_NAMES
from qvm.report import summary as report
from qvm.runs import compare
from qvm.sensitivity import degenerate as degenerate_rule
from qvm.vehicle.parameters import PARAMETER_NAMES

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "config" / "vehicles" / "lajqi2012.yaml"
ST = {"k_s": 0.5, "c_d": 0.3, "k_t": 0.1, "m_s": 0.2, "m_u": 0.01}


@pytest.fixture
def tables(tmp_path):
    metrics = pd.DataFrame(
        [
            {"case": "speeds", "tire": "linear", "speed_kmh": v, **{m: 1.0 * k for m in METRIC_NAMES}}
            for k, v in ((1, 10.0), (2, 20.0))
        ]
    )
    indices = pd.DataFrame(
        [
            {"speed_kmh": v, "tire": "linear", "metric": "peak_body_acc", "parameter": p}
            | {"S1": ST[p], "S1_conf": 0.01, "ST": ST[p], "ST_conf": 0.02}
            for v in (10.0, 20.0)
            for p in PARAMETER_NAMES
        ]
    )
    s2 = pd.DataFrame(
        [{"speed_kmh": 10.0, "tire": "linear", "metric": "peak_body_acc", "parameter_i": "k_s"}]
    ).assign(parameter_j="c_d", S2=0.01, S2_conf=0.005)
    paths = {name: tmp_path / f"{name}.parquet" for name in ("metrics", "indices", "s2")}
    for name, frame in (("metrics", metrics), ("indices", indices), ("s2", s2)):
        frame.to_parquet(paths[name])
    return paths


def test_summary_of_one_tyre_model_with_narrow_intervals(tables, tmp_path):
    out = tmp_path / "summary.md"
    report.write_summary(VEHICLE, tables["metrics"], tables["indices"], out)
    text = out.read_text()
    assert text.startswith("# Study summary: ") and text.endswith(".\n")
    assert "| 20 | 2.000 | 2.00 | 2.000 | 2 | 2.00 | 2 | 2.0000 | 2.00 | 2.000 | 2 |" in text
    assert "| linear | 10 | k_s 0.500 ± 0.020, c_d 0.300 ± 0.020, m_s 0.200 ± 0.020, k_t 0.100" in text
    assert "Every S1 and ST confidence half-width is at most 0.05." in text
    # with one tyre model there is nothing to put side by side, and no Sobol metrics were given
    for absent in ("side by side", "How the ranking changes", "across the Sobol design", "N/2 and N"):
        assert absent not in text


def test_index_tables_are_one_self_contained_page(tables, tmp_path):
    out = tmp_path / "indices.html"
    report.write_index_tables(tables["indices"], tables["s2"], out)
    html = out.read_text()
    assert html.count("<table") == 2 and "<td>0.5000</td>" in html
    assert external_references(html) == []


# --- degenerate metrics, the N estimate, formats ---------------------------------------------


def _sobol_metrics(n=1000):
    """A design of n runs per case: min_tire_force at 0 in 95 % of the lift-off runs (degenerate),
    in 85 % at 10 km/h linear (not: below the 90 % rule), constant up to rounding at 20 km/h linear."""
    rng = np.random.default_rng(1)
    frames = []
    for tire, speed, zero_share in (("liftoff", 10.0, 0.95), ("linear", 10.0, 0.85), ("linear", 20.0, None)):
        force = -rng.uniform(1, 500, n)
        if zero_share is None:
            force = 3277.0 + 1e-12 * rng.standard_normal(n)  # constant but for rounding
        else:
            force[: int(zero_share * n)] = 0.0
        frames.append(
            pd.DataFrame({"sample": np.arange(n), "speed_kmh": speed, "tire": tire}).assign(
                min_tire_force=force, peak_body_acc=rng.uniform(5, 20, n)
            )
        )
    return pd.concat(frames, ignore_index=True)


def test_degenerate_metrics_is_the_modal_share_rule():
    table = degenerate_rule.degenerate_metrics(_sobol_metrics())
    assert list(dict.fromkeys(table["tire"])) == ["linear", "liftoff"]  # the paper's tyre first
    flagged = table[table["degenerate"]].set_index(["tire", "speed_kmh", "metric"])["reason"].to_dict()
    assert flagged == {
        ("linear", 20.0, "min_tire_force"): "3277 N in every run",
        ("liftoff", 10.0, "min_tire_force"): "0 N in 95.0 % of runs",
    }
    share = table.set_index(["tire", "speed_kmh", "metric"])["modal_fraction"]
    assert share[("linear", 10.0, "min_tire_force")] == pytest.approx(0.85)
    assert share[("linear", 10.0, "peak_body_acc")] == pytest.approx(1e-3)  # every value once
    assert degenerate_rule.DEGENERATE_MODAL_FRACTION == 0.9


def _indices_with(half_widths: dict):
    """peak_body_acc and min_tire_force indices with the given widest ST half-width per (tire, metric)."""
    return pd.DataFrame(
        [
            {"speed_kmh": 10.0, "tire": tire, "metric": metric, "parameter": p}
            | {"S1": 0.1, "S1_conf": 0.01, "ST": ST[p], "ST_conf": width if p == "k_s" else 0.01}
            for (tire, metric), width in half_widths.items()
            for p in PARAMETER_NAMES
        ]
    )


def test_decision_grade_n_scales_the_widest_half_width_as_one_over_sqrt_n():
    indices = _indices_with(
        {
            ("linear", "peak_body_acc"): 0.1,
            ("linear", "min_tire_force"): 0.03,
            ("liftoff", "min_tire_force"): 1.3,
        }
    )
    degenerate = degenerate_rule.degenerate_metrics(_sobol_metrics())
    n = report.decision_grade_n(indices, 1024, degenerate).set_index("metric")
    # 1024 (1.35 * 0.1 / 0.05)^2 = 7465 -> 8192; 0.03 is narrow enough at 1024 already
    assert n.loc["peak_body_acc", "n_base"] == 8192 and n.loc["min_tire_force", "n_base"] == 1024
    # the degenerate lift-off case (1.3 wide) is left out, not sized
    assert n.loc["min_tire_force", "tire"] == "linear" and n.loc["min_tire_force", "half_width"] == 0.03


def test_summary_flags_degenerate_metrics_and_sizes_n(tables, tmp_path):
    indices = _indices_with(
        {
            ("liftoff", "peak_body_acc"): 0.09,
            ("liftoff", "min_tire_force"): 0.1,
            ("linear", "peak_body_acc"): 0.1,
            ("linear", "min_tire_force"): 0.1,
        }
    )
    convergence = pd.concat([indices.assign(n_base=n) for n in (512, 1024)], ignore_index=True)
    paths = {name: tmp_path / f"{name}.parquet" for name in ("indices", "sobol", "convergence", "metrics")}
    indices.to_parquet(paths["indices"])
    _sobol_metrics().assign(contact_loss_s=0.1).to_parquet(paths["sobol"])
    convergence.to_parquet(paths["convergence"])
    metrics = pd.read_parquet(tables["metrics"])
    pd.concat([metrics.assign(tire="liftoff"), metrics], ignore_index=True).assign(
        peak_tire_force=13551.2
    ).to_parquet(paths["metrics"])
    out = tmp_path / "summary.md"
    report.write_summary(
        VEHICLE,
        paths["metrics"],
        paths["indices"],
        out,
        sobol_metrics_path=paths["sobol"],
        convergence_path=paths["convergence"],
    )
    text = out.read_text()
    assert "| liftoff | 10 | not ranked, degenerate: 0 N in 95.0 % of runs |" in text
    assert "| liftoff | 10 | min_tire_force | 0 N in 95.0 % of runs |" in text
    assert "moment-independent" in text and "| k_s | 55227 N/m |" in text and "| m_s | 295 kg |" in text
    # one convergence row a metric; the degenerate lift-off case is left out of its counts
    assert "| min_tire_force | 1 of 1 | 0.000 | 0.100 | linear tyre, 10 km/h | 1 of 5 | 8192 |" in text
    assert "| peak_body_acc | 2 of 2 | 0.000 | 0.100 | linear tyre, 10 km/h | 2 of 10 | 8192 |" in text
    # without the Sobol samples the rankings carry no direction, and say nothing of one
    assert "| min_tire_force [N] | k_s 0.50, c_d 0.30, m_s 0.20 |" in text
    assert "At N = 1024, 3 of 3 ranked cases (tyre, metric, speed) are not converged" in text
    assert "`sobol: {n_base: 8192, timeseries_rate_hz: 0}`" in text
    # one format per quantity: the tyre force as a whole number in newton everywhere, no 1.355e+04
    assert "e+0" not in text and "| 13551 | 13551 |" in text
    # the paper's tyre first in every table
    assert text.index("## Reference vehicle over the bumps, linear") < text.index("over the bumps, liftoff")
    assert text.index("| linear | 10 | 100.0 % of 1000 |") < text.index("| liftoff | 10 | 100.0 % of 1000 |")


def test_index_tables_print_speeds_plainly_and_note_degenerate_rows(tables, tmp_path):
    sobol = tmp_path / "sobol.parquet"
    metrics = _sobol_metrics().assign(peak_body_acc=0.0)  # peak_body_acc constant: degenerate
    metrics[metrics["tire"] == "linear"].to_parquet(sobol)
    out = tmp_path / "indices.html"
    report.write_index_tables(tables["indices"], tables["s2"], out, sobol_metrics_path=sobol)
    html = out.read_text()
    assert "<td>10</td>" in html and "10.0000" not in html
    assert (
        html.count("<td>degenerate: 0.000 m/s^2 in every run</td>") == 2 * len(PARAMETER_NAMES) + 1
    )  # two speeds of indices, one S2 row


# --- qvm runs compare: the header of the text --------------------------------------------------


def _comparison():
    """Two runs by hand: one metric moves 50 %, another 1 %; at 40 km/h the first two parameters
    swap places (beyond their intervals); min_tire_force of the lift-off tyre is degenerate in A."""
    metrics = pd.DataFrame(
        [
            (10.0, "linear", "peak_body_acc", "m/s^2", 12.0, 18.0),
            (10.0, "linear", "max_travel", "m", 0.04, 0.0404),
        ],
        columns=["speed_kmh", "tire", "metric", "unit", "A", "B"],
    )
    metrics["B - A"] = metrics["B"] - metrics["A"]
    metrics["(B - A)/|A|"] = metrics["B - A"] / metrics["A"].abs()
    rows = []
    for speed, tire, metric in (
        (10.0, "linear", "peak_body_acc"),
        (40.0, "linear", "peak_body_acc"),
        (10.0, "liftoff", "min_tire_force"),
    ):
        for p in PARAMETER_NAMES:
            st_b = {"k_s": 0.3, "c_d": 0.5}.get(p, ST[p]) if speed == 40.0 else ST[p]
            st_b = 9.0 if metric == "min_tire_force" and p == "k_s" else st_b  # noise: left out
            rows.append((speed, tire, metric, p, ST[p], 0.02, st_b, 0.02))
    indices = pd.DataFrame(
        rows, columns=["speed_kmh", "tire", "metric", "parameter", "ST_A", "ST_conf_A", "ST_B", "ST_conf_B"]
    )
    indices["B - A"] = indices["ST_B"] - indices["ST_A"]
    runs = [{"run_id": f"run-{x}", "study": x, "vehicle": {"data": {"name": x}}} for x in "ab"]
    return compare.Comparison(
        a=runs[0],
        b=runs[1],
        config=[],
        vehicle=[],
        versions=[],
        code=[],
        sampling=[],
        outputs={"same": [], "different": [], "only_a": [], "only_b": []},
        metrics=metrics,
        indices=indices,
        degenerate={("liftoff", "min_tire_force", 10.0): "A: 0 N in 98.8 % of runs"},
    )


def test_compare_text_starts_with_the_largest_changes_and_the_ranking_changes():
    text = compare.format_comparison(_comparison())
    header = text.split("\n\n")[2].splitlines()
    assert header == [
        "largest changes, B against A",
        "  peak_body_acc, linear tyre, 10 km/h: 12 -> 18 m/s^2 (+50.0 %)",
        "  max_travel, linear tyre, 10 km/h: 0.04 -> 0.0404 m (+1.0 %)",
        "  ST of k_s for peak_body_acc, linear tyre, 40 km/h: 0.500 -> 0.300 (-0.200, beyond the intervals ±0.020 / ±0.020)",
        "  ST of c_d for peak_body_acc, linear tyre, 40 km/h: 0.300 -> 0.500 (+0.200, beyond the intervals ±0.020 / ±0.020)",
        "ranking by ST: differs in 1 of 2 cases (tyre, metric, speed)",
        "  peak_body_acc, linear tyre, 40 km/h: k_s > c_d > m_s > k_t > m_u -> c_d > k_s > m_s > k_t > m_u",
        "left out, the metric is degenerate (its Sobol indices are noise):",
        "  min_tire_force, liftoff tyre, 10 km/h: A: 0 N in 98.8 % of runs",
    ]
    # the full table follows, the degenerate rows noted
    assert text.index("total Sobol indices ST") > text.index("left out")
    assert text.count("degenerate\n") == len(PARAMETER_NAMES)


def test_output_distribution_rows_use_the_a_and_b_runs_only():
    # a Saltelli layout of N = 4 base samples, 12 runs each (five parameters, second order): the A
    # (first) and B (last) run of each block hold 1 ... 8, the recombined rows 1000; the table is
    # the distribution of 1 ... 8 alone, and P(metric > 6.5) = 2 / 8 with Wilson's interval
    from scipy import stats

    from qvm.stages.sensitivity import output_distribution_rows

    y = np.full(48, 1000.0)
    y[0::12], y[11::12] = [1, 3, 5, 7], [2, 4, 6, 8]
    frame = pd.DataFrame({"sample": np.arange(48), "speed_kmh": 20.0, "tire": "linear", "max_travel": y})
    sobol = {"n_base": 4, "metrics": ["max_travel"], "confidence": 0.95}
    sobol["exceedance"] = [{"metric": "max_travel", "threshold": 6.5}]
    (row,) = output_distribution_rows(frame, sobol).to_dict("records")
    assert row["n"] == 8 and row["mean"] == 4.5 and row["q50"] == 4.5
    assert row["std"] == pytest.approx(np.std(np.arange(1, 9), ddof=1))
    ci = stats.binomtest(2, 8).proportion_ci(method="wilson")
    assert (
        row["P"] == 0.25
        and row["P_lower"] == pytest.approx(ci.low)
        and row["P_upper"] == pytest.approx(ci.high)
    )
    no_threshold = output_distribution_rows(frame, {**sobol, "exceedance": []})
    assert len(no_threshold) == 1 and np.isnan(no_threshold["P"].iloc[0])


def test_summary_shows_distributions_and_time_index_convergence(tables, tmp_path):
    ROOT_TOL = ROOT / "config" / "vehicles" / "lajqi2012_tolerance.yaml"
    conv = pd.read_parquet(tables["indices"]).assign(n_base=1024)
    dist = pd.DataFrame(
        [
            {"speed_kmh": 10.0, "tire": "linear", "metric": "max_travel", "n": 2048, "mean": 0.0428}
            | {"std": 0.001, "q01": 0.04, "q05": 0.0412, "q25": 0.042, "q50": 0.0428, "q75": 0.0435}
            | {"q95": 0.0444, "q99": 0.045, "threshold": 0.044, "P": 0.07, "P_lower": 0.06, "P_upper": 0.081}
        ]
    )
    agg = pd.DataFrame(
        [
            {"speed_kmh": 10.0, "tire": "linear", "channel": "travel", "parameter": p, "S1": 0.2}
            | {"S1_conf": 0.01, "ST": 0.2, "ST_conf": 0.02, "ST_t_conf_max": 0.08, "core_fraction": 0.09}
            for p in PARAMETER_NAMES
        ]
    )
    paths = {}
    for name, frame in (("conv", conv), ("dist", dist), ("agg", agg)):
        paths[name] = tmp_path / f"{name}.parquet"
        frame.to_parquet(paths[name])
    out = tmp_path / "summary.md"
    report.write_summary(
        ROOT_TOL,
        tables["metrics"],
        tables["indices"],
        out,
        convergence_path=paths["conv"],
        distributions_path=paths["dist"],
        aggregated_path=paths["agg"],
    )
    text = out.read_text()
    assert "| k_s | normal, mean 55227, std 920.45, truncated to [52465.7, 57988.3] N/m |" in text
    assert (
        "| 10 | max_travel [m] | 0.0428 | 0.0010 | 0.0412 | 0.0428 | 0.0444 | > 0.044: 0.070 [0.060, 0.081] |"
        in text
    )
    # 1024 (1.35 x 0.08 / 0.05)^2 = 4777 -> 8192
    assert "| linear | travel | 10 | 0.020 | 0.080 | 9 % | not converged | 8192 |" in text


def test_compare_puts_the_headline_responses_side_by_side_and_units_after_values():
    comparison = _comparison()
    more = pd.DataFrame(
        [(10.0, "linear", "peak_dlc", "1", 2.8, 1.4), (10.0, "linear", "contact_loss_events", "1", 2.0, 3.0)],
        columns=["speed_kmh", "tire", "metric", "unit", "A", "B"],
    )
    more["B - A"] = more["B"] - more["A"]
    more["(B - A)/|A|"] = more["B - A"] / more["A"].abs()
    comparison.metrics = pd.concat([comparison.metrics, more], ignore_index=True)
    side = compare.headline_side_by_side(comparison.metrics)
    assert list(side.columns) == [
        "tire", "speed_kmh", "peak_body_acc [m/s^2] A", "peak_body_acc [m/s^2] B",
        "peak_dlc [1] A", "peak_dlc [1] B", "max_travel [m] A", "max_travel [m] B",
    ]  # fmt: skip
    assert side.iloc[0].tolist() == ["linear", "10", "12.000", "18.000", "2.800", "1.400", "0.0400", "0.0404"]
    text = compare.format_comparison(comparison)
    assert text.split("\n\n")[1].startswith("headline responses, reference vehicle over the bumps (A, B)")
    # a ratio or a count has no unit to print: "2.8 -> 1.4", never "1.4 1"
    assert "peak_dlc, linear tyre, 10 km/h: 2.8 -> 1.4 (-50.0 %)" in text
    assert "contact_loss_events, linear tyre, 10 km/h: 2 -> 3 (+50.0 %)" in text


def test_degenerate_count_reason_has_no_unit_one():
    runs = pd.DataFrame({"sample": np.arange(100), "speed_kmh": 10.0, "tire": "linear"})
    runs["contact_loss_events"] = np.where(np.arange(100) < 95, 2.0, 3.0)
    table = degenerate_rule.degenerate_metrics(runs, ["contact_loss_events"])
    assert table["reason"].tolist() == ["2 in 95.0 % of runs"]


def _factorial_design():
    """2^5 full factorial over the vehicle's ranges: the parameter columns exactly uncorrelated."""
    from qvm.vehicle.parameters import load_vehicle

    spec = load_vehicle(VEHICLE)
    corners = np.array(np.meshgrid(*[[0, 1]] * 5, indexing="ij")).reshape(5, -1).T
    lower, upper = spec.bounds[:, 0], spec.bounds[:, 1]
    x = lower + corners * (upper - lower)
    samples = pd.DataFrame(x, columns=list(PARAMETER_NAMES)).assign(sample=np.arange(len(x)))
    return spec, samples, x


def test_trend_effect_is_the_change_over_the_full_range_of_a_linear_response():
    from qvm.sensitivity.direction import trend_effects

    spec, samples, x = _factorial_design()
    span = spec.bounds[:, 1] - spec.bounds[:, 0]
    a = np.array([2.0, -3.0, 0.5, 0.0, 1.0]) / span  # metric change per unit of each parameter
    runs = pd.DataFrame({"sample": samples["sample"], "speed_kmh": 20.0, "tire": "linear"})
    runs["peak_body_acc"] = (
        7.0 + x @ a + 0.25 * (x[:, 0] - x[:, 0].mean()) * (x[:, 1] - x[:, 1].mean()) * a[0] * a[1]
    )
    effects = trend_effects(runs, samples, spec.ranges, ["peak_body_acc"]).set_index("parameter")["effect"]
    # an interaction of two balanced factors adds no trend: the slopes are a_i exactly
    np.testing.assert_allclose(effects.to_numpy(), [2.0, -3.0, 0.5, 0.0, 1.0], rtol=1e-9, atol=1e-9)


def test_oat_changes_at_each_limit_per_speed():
    from qvm.sensitivity.direction import oat_changes

    rows = []
    for speed, scale in ((10.0, 1.0), (40.0, 2.0)):
        for p in PARAMETER_NAMES:
            for level, value, metric in (("lower", 1.0, 9.0), ("reference", 2.0, 10.0), ("upper", 3.0, 12.5)):
                rows.append(
                    {"case": "oat", "speed_kmh": speed, "parameter": p, "level": level, "value": value}
                    | {"peak_body_acc": scale * metric}
                )
    table = oat_changes(pd.DataFrame(rows), ["peak_body_acc"])
    assert len(table) == 2 * len(PARAMETER_NAMES)
    fast = table[(table["speed_kmh"] == 40.0) & (table["parameter"] == "c_d")].iloc[0]
    assert (fast["reference"], fast["lower"], fast["upper"]) == (20.0, -2.0, 5.0)
    assert (fast["lower_value"], fast["upper_value"]) == (1.0, 3.0)


def test_summary_leads_with_headline_directions_and_stroke(tables, tmp_path):
    """A vehicle with a stroke, Sobol runs and samples: the headline table with the stroke used,
    the top ranking with signed effects, the Sobol runs that use the whole stroke, the OAT changes."""
    spec, samples, x = _factorial_design()
    vehicle = tmp_path / "vehicle.yaml"
    vehicle.write_text(VEHICLE.read_text() + "stroke: {total: 0.16, bump_stop_gap: 0.06}\n")
    span = spec.bounds[:, 1] - spec.bounds[:, 0]
    runs = pd.DataFrame({"sample": samples["sample"], "speed_kmh": 10.0, "tire": "linear"})
    runs["peak_body_acc"] = 10.0 + x @ (np.array([1.5, -4.0, 0.0, 0.0, 0.0]) / span)
    runs["contact_loss_s"] = 0.0
    runs["max_compression"] = np.where(np.arange(len(runs)) < 8, 0.07, 0.03)  # 8 of 32 pass the 0.06 m gap
    runs["max_extension"] = 0.05
    indices = pd.read_parquet(tables["indices"])
    indices = indices[indices["speed_kmh"] == 10.0]
    metrics = pd.read_parquet(tables["metrics"]).assign(
        max_compression=0.03, max_extension=0.09, peak_dlc=1.25
    )
    oat = [
        {"case": "oat", "tire": "linear", "speed_kmh": v, "parameter": p, "level": level, "value": value}
        | {m: 1.0 for m in METRIC_NAMES}
        | {"peak_body_acc": acc}
        for v in (10.0, 20.0)
        for p in PARAMETER_NAMES
        for level, value, acc in (("lower", 1.0, 9.5), ("reference", 2.0, 10.0), ("upper", 3.0, 10.75))
    ]
    paths = {name: tmp_path / f"{name}_in.parquet" for name in ("runs", "samples", "indices", "metrics")}
    runs.to_parquet(paths["runs"])
    samples.to_parquet(paths["samples"])
    indices.to_parquet(paths["indices"])
    pd.concat([metrics, pd.DataFrame(oat)], ignore_index=True).to_parquet(paths["metrics"])
    out = tmp_path / "summary.md"
    report.write_summary(
        vehicle,
        paths["metrics"],
        paths["indices"],
        out,
        sobol_metrics_path=paths["runs"],
        samples_path=paths["samples"],
    )
    text = out.read_text()
    # what to decide from comes first, the detail after it
    assert (
        text.index("## Headline responses") < text.index("## What moves each metric") < text.index("# Detail")
    )
    assert (
        text.index("# Detail")
        < text.index("## Reference vehicle\n")
        < text.index("## Parameter ranking by total")
    )
    # stroke used: 0.09 m of extension over the 0.10 m to full rebound (0.16 - 0.06)
    assert "| linear | 10 | 1.000 | 1 | 1.250 | 1.0000 | 1.000 | 90 % |" in text
    # the top ranking: k_s 0.5 raises peak_body_acc by 1.5 m/s^2 over its range, c_d lowers it by 4
    assert "| peak_body_acc [m/s^2] | k_s 0.50 (+1.500), c_d 0.30 (-4.000), m_s 0.20 (+0.000) |" in text
    assert "k_s 0.500 ± 0.020 (+1.500), c_d 0.300 ± 0.020 (-4.000)" in text
    # 8 of the 32 runs pass the bump-stop gap: 25 % use the whole stroke, the largest share 0.07/0.06
    assert "| linear | 10 | 0.0 % of 32 | 0.000 | 0.000 | 25.0 % | 117 % |" in text
    # the one-at-a-time changes at each limit, at every OAT speed
    assert "### 10 km/h" in text and "### 20 km/h" in text
    assert "| k_s [N/m] | 1 ... 3 | -0.500 / +0.750 |" in text
