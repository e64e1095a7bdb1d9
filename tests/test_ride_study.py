"""The ride stage (qvm.stages.ride, qvm.report.ride): its functions on a tiny ride config, the
spectral Sobol route against SALib's analyze, the lift-off tyre's time-domain Sobol indices
against the spectral ones where no run leaves the road (an independent route), the tables'
columns and units, the refusals of check_ride, and (slow) the stage through Snakemake and the
default study's DAG without it."""

import copy
import re
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from SALib.analyze import sobol as salib_sobol
from workflow_helpers import CONFIG, SNAKEMAKE, TIMEOUT, make_project

from qvm import schemas
from qvm.measures.comfort import comfort_label
from qvm.measures.spectral import STATIONARY_METRICS, stationary_rms
from qvm.report.ride import draw_ride_figures, road_psd, write_ride_summary
from qvm.sensitivity.sobol import problem_from_spec
from qvm.stages.ride import (
    analyze_ride_sobol,
    make_ride_samples,
    run_ride_oat,
    run_ride_reference,
    run_ride_sobol_chunk,
    run_ride_sobol_speed,
    run_time_domain,
)
from qvm.store import read_table, read_units, write_table
from qvm.study.config import ConfigError
from qvm.study.resources import ride_sobol_chunk_resources
from qvm.study.ride import (
    RIDE_UNITS,
    SOBOL_TIME_DOMAIN_EXTRA,
    TIME_DOMAIN_METRICS,
    check_ride,
    ride_road,
    ride_sobol_chunk_count,
    ride_spectrum,
    ride_stored_values,
)
from qvm.vehicle.parameters import PARAMETER_NAMES, load_vehicle

VEHICLE = "config/vehicles/lajqi2012.yaml"
# 30 s runs at 72 km/h need 600 m of road; two classes four classes apart in G_d (x16: RMS x4).
# The time-domain Sobol runs: 112 parameter sets in chunks of 50 (3 jobs per speed, the last short)
TINY_RIDE = {
    "classes": ["A", "C"],
    "speeds_kmh": [20, 72],
    "n_base": 16,
    "time_domain": {"duration": 30.0, "road_length": 650.0, "seed": 3},
    "sobol_time_domain": {"chunk_size": 50},
}
FIGURES = ("road_psd", "transmissibility", "comfort", "sobol")


def _config(ride=None, **top):
    config = {
        "study": "ride_test",
        "vehicle": VEHICLE,
        "ride": copy.deepcopy(TINY_RIDE if ride is None else ride),
    }
    config.update(top)
    errors = schemas.errors(config, "config")
    assert not errors, errors
    return config


@pytest.fixture(scope="module")
def config():
    return _config(sobol={"bootstrap": 50})


@pytest.fixture(scope="module")
def stage(tmp_path_factory, config):
    """Every table of the ride stage, written by its functions as the workflow's jobs call them."""
    out = tmp_path_factory.mktemp("ride")
    ride, sobol = config["ride"], config["sobol"]
    run_ride_reference(VEHICLE, ride, out / "reference.parquet")
    run_ride_oat(VEHICLE, ride, out / "oat.parquet")
    make_ride_samples(VEHICLE, ride, sobol, out / "samples.parquet")
    parts = [out / f"metrics_v{v:g}.parquet" for v in ride["speeds_kmh"]]
    for speed, part in zip(ride["speeds_kmh"], parts, strict=True):
        run_ride_sobol_speed(out / "samples.parquet", ride, speed, part)
    chunks = []
    for speed in ride["speeds_kmh"]:
        for chunk in range(ride_sobol_chunk_count(ride)):
            chunks.append(out / f"time_domain_v{speed:g}_{chunk}.parquet")
            run_ride_sobol_chunk(
                VEHICLE, out / "samples.parquet", ride, config["simulation"], speed, chunk, chunks[-1]
            )
    analyze_ride_sobol(
        VEHICLE,
        parts,
        ride,
        sobol,
        out / "metrics.parquet",
        out / "indices.parquet",
        chunks,
        out / "metrics_time_domain.parquet",
    )
    run_time_domain(VEHICLE, ride, config["simulation"], out / "time_domain.parquet")
    return out


def test_schema_default_is_no_ride_stage():
    config = {"study": "x", "vehicle": VEHICLE}
    assert not schemas.errors(config, "config")
    assert config["ride"]["classes"] == [] and config["ride"]["time_domain"]["settle"] is None
    # no classes, no ride rule applies: a dt too coarse for Wk and a bad N pass
    check_ride(_config(ride={"classes": [], "n_base": 100}, simulation={"dt": 0.008}))
    with pytest.raises(ConfigError, match="power of two"):
        check_ride(_config(ride={"classes": ["A"], "n_base": 100}))


@pytest.mark.parametrize(
    "ride, top, match",
    [
        ({"n_base": 24}, {}, r"ride.n_base' = 24 must be a power of two"),
        ({"band": [2.0, 1.0]}, {}, r"ride.band'.*edges must increase"),
        ({"time_domain": {"road_length": 100.0}}, {}, r"road_length' = 100.0 m is shorter than the 1800 m"),
        ({"time_domain": {"settle": 99.5}}, {}, r"leaves 0.5 s of the 100.0 s runs"),
        ({"time_domain": {"duration": 100.0005}}, {}, r"whole number of\s+steps"),
        ({}, {"simulation": {"dt": 0.006, "duration": 12.0}}, r"simulation.dt' = 0.006 s is too coarse"),
        (
            {"sobol_time_domain": {"duration": 50.0005}},
            {},
            r"sobol_time_domain.duration' = 50.0005 s must be a whole",
        ),
        (
            {"sobol_time_domain": {"duration": 150.0}},
            {},
            r"road_length' = 2000.0 m is shorter than the 2700 m",
        ),
        (
            {"sobol_time_domain": {"duration": 4.5}},
            {},
            r"sobol_time_domain.duration' = 4.5 s leaves 0.6\d* s",
        ),
    ],
    ids=[
        "n_base",
        "band",
        "road-too-short",
        "settle",
        "duration-grid",
        "dt-wk",
        "td-grid",
        "td-road",
        "td-settle",
    ],
)
def test_check_ride_refuses(ride, top, match):
    base = {
        "classes": ["B"],
        "speeds_kmh": [20, 64.8],
        "time_domain": {"duration": 100.0, "road_length": 2000.0},
    }
    merged = {**base, **ride, "time_domain": {**base["time_domain"], **ride.get("time_domain", {})}}
    if "sobol_time_domain" in ride:
        merged["sobol_time_domain"] = ride["sobol_time_domain"]
    config = _config(ride=merged, **top)
    with pytest.raises(ConfigError, match=match):
        check_ride(config)


def test_check_ride_refuses_a_nonlinear_suspension(tmp_path):
    text = Path(VEHICLE).read_text() + "suspension:\n  damper: {compression: 3000, rebound: 7000}\n"
    (tmp_path / "v.yaml").write_text(text)
    with pytest.raises(ConfigError, match="spectral route is for the linear model"):
        check_ride(_config(vehicle=str(tmp_path / "v.yaml")))


def test_tables_have_their_columns_and_units(stage):
    metrics = list(STATIONARY_METRICS)
    expected = {
        "reference": ["road", "gd_n0", "speed_kmh", *metrics, "comfort_label"],
        "oat": ["road", "speed_kmh", "parameter", "level", "value", *PARAMETER_NAMES, *metrics],
        "samples": ["sample", *PARAMETER_NAMES],
        "metrics": ["sample", "road", "speed_kmh", "tire", *metrics],
        "metrics_time_domain": ["sample", "road", "speed_kmh", "tire", *TIME_DOMAIN_METRICS],
        "indices": ["speed_kmh", "road", "tire", "metric", "parameter", "S1", "S1_conf", "ST", "ST_conf"],
        "time_domain": [
            "road",
            "speed_kmh",
            "tire",
            "settle",
            "duration",
            *TIME_DOMAIN_METRICS,
            *[f"{m}_spectral" for m in metrics],
            *[f"{m}_sigma" for m in metrics],
        ],
    }
    for name, columns in expected.items():
        units = read_units(stage / f"{name}.parquet")
        assert list(units) == columns, name
    units = {**read_units(stage / "reference.parquet"), **read_units(stage / "time_domain.parquet")}
    assert units["rms_weighted_body_acc"] == "m/s^2" and units["dlc"] == "1" and units["rms_travel"] == "m"
    assert units["gd_n0"] == "m^3" and units["vdv"] == "m/s^1.75" and units["rms_travel_spectral"] == "m"
    assert units["settle"] == "s" and units["rms_travel_sigma"] == "1" and units["road"] == ""
    assert all(unit == RIDE_UNITS.get(key, unit) for key, unit in units.items())


def test_reference_is_the_spectral_route_with_its_comfort_label(stage, config):
    spec = load_vehicle(VEHICLE)
    reference = read_table(stage / "reference.parquet")
    assert list(zip(reference["road"], reference["speed_kmh"], strict=True)) == [
        ("A", 20.0),
        ("A", 72.0),
        ("C", 20.0),
        ("C", 72.0),
    ]
    for row in reference.itertuples():
        values = stationary_rms(spec.parameters, ride_spectrum(config["ride"], row.road), row.speed_kmh)
        for name in STATIONARY_METRICS:
            assert getattr(row, name) == values[name][0]  # the same call: the same number
        assert row.comfort_label == comfort_label(row.rms_weighted_body_acc)
    # docs/ride.md, the paper's vehicle: class C at 72 km/h
    c72 = reference[(reference["road"] == "C") & (reference["speed_kmh"] == 72)].iloc[0]
    assert (round(c72.rms_weighted_body_acc, 3), round(c72.dlc, 3)) == (2.351, 0.278)
    assert c72.comfort_label == "extremely uncomfortable"


def test_a_class_scales_every_rms_and_leaves_the_indices(stage):
    # G_d(C) = 16 G_d(A) at the same waviness and band: every variance x16, every RMS x4, and the
    # standardised Sobol outputs the same. Only the road PSD's factor differs, so the RMS agree to
    # rounding (1e-12) and the indices to the rounding of the standardisation (1e-9).
    reference = read_table(stage / "reference.parquet").set_index(["road", "speed_kmh"])
    for name in STATIONARY_METRICS:
        np.testing.assert_allclose(reference.loc["C", name], 4 * reference.loc["A", name], rtol=1e-12)
    indices = read_table(stage / "indices.parquet")
    indices = indices[indices["tire"] == "linear"]
    by_class = {
        road: g.sort_values(["speed_kmh", "metric", "parameter"]) for road, g in indices.groupby("road")
    }
    for key in ("S1", "ST"):
        np.testing.assert_allclose(by_class["C"][key], by_class["A"][key], rtol=0, atol=1e-9, err_msg=key)


def test_oat_reference_rows_equal_the_reference_table(stage):
    oat = read_table(stage / "oat.parquet")
    reference = read_table(stage / "reference.parquet").set_index(["road", "speed_kmh"])
    at_reference = oat[oat["level"] == "reference"]
    assert len(oat) == 15 * 4 and len(at_reference) == 5 * 4
    for name in STATIONARY_METRICS:
        expected = reference.loc[
            list(zip(at_reference["road"], at_reference["speed_kmh"], strict=True)), name
        ]
        # a batch of 15 parameter sets against one: the same arithmetic per row
        np.testing.assert_allclose(at_reference[name], expected, rtol=1e-12)
    lower = oat[(oat["parameter"] == "c_d") & (oat["level"] == "lower")]
    assert (lower["c_d"] == lower["value"]).all() and (lower["k_s"] == 55227.0).all()


def test_indices_equal_salib_analyze_on_the_same_outputs(stage, config):
    # SALib's analyze is the oracle: same estimators, same bootstrap resamples (same seed); the
    # tolerances are those of tests/test_sensitivity.py (sums in another order)
    problem = problem_from_spec(load_vehicle(VEHICLE))
    metrics = read_table(stage / "metrics.parquet")
    indices = read_table(stage / "indices.parquet")
    sobol = config["sobol"]
    assert len(metrics) == 16 * (5 + 2) * 2 * 2  # N (D + 2) samples, two classes, two speeds
    simulated = read_table(stage / "metrics_time_domain.parquet")
    sources = {"linear": metrics, "liftoff": simulated}
    assert len(simulated) == 16 * (5 + 2) * 2 * 2  # every sample of the design, on each class and speed
    for (tire, road, speed, metric), table in indices.groupby(["tire", "road", "speed_kmh", "metric"]):
        frame = sources[tire]
        y = frame[(frame["road"] == road) & (frame["speed_kmh"] == speed)].sort_values("sample")[metric]
        if np.var(y) == 0:  # contact_loss_s on class A: no run leaves the road, nothing to apportion
            assert (tire, metric) == ("liftoff", "contact_loss_s") and table["ST"].isna().all()
            continue
        ref = salib_sobol.analyze(
            problem,
            y.to_numpy(),
            calc_second_order=False,
            num_resamples=sobol["bootstrap"],
            conf_level=sobol["confidence"],
            seed=sobol["bootstrap_seed"],
        )
        for key in ("S1", "ST"):
            np.testing.assert_allclose(table[key], ref[key], rtol=0, atol=2e-13, err_msg=key)
            np.testing.assert_allclose(table[f"{key}_conf"], ref[f"{key}_conf"], rtol=0, atol=6e-13)
    linear, liftoff = (indices[indices["tire"] == t] for t in ("linear", "liftoff"))
    assert set(linear["metric"]) == set(config["ride"]["metrics"])
    assert set(liftoff["metric"]) == {*config["ride"]["metrics"], *SOBOL_TIME_DOMAIN_EXTRA}


def test_time_domain_linear_tyre_agrees_with_the_spectral_route(stage):
    frame = read_table(stage / "time_domain.parquet")
    assert sorted(set(frame["tire"])) == ["liftoff", "linear"] and len(frame) == 2 * 2 * 2
    linear = frame[frame["tire"] == "linear"]
    for name in STATIONARY_METRICS:
        change = linear[name] / linear[f"{name}_spectral"] - 1
        # 4 standard deviations of the estimate (the sigma bounds a random-phase road's scatter)
        assert (np.abs(change) < 4 * linear[f"{name}_sigma"]).all(), (name, change.to_numpy())
    # class A never lifts the wheel: the lift-off tyre is the linear one there (another code path)
    a = frame[frame["road"] == "A"].set_index(["speed_kmh", "tire"])
    assert (a["contact_loss_s"] == 0).all()
    np.testing.assert_allclose(
        a.xs("liftoff", level="tire")[list(TIME_DOMAIN_METRICS)],
        a.xs("linear", level="tire")[list(TIME_DOMAIN_METRICS)],
        rtol=1e-9,
    )


def test_liftoff_indices_agree_with_the_spectral_ones_where_no_run_leaves_the_road(stage):
    # class A at 20 km/h: no parameter set of the design leaves the road, so the lift-off tyre is
    # the linear one and its time-domain indices estimate the spectral ones by an independent
    # route (simulation of 30 s on one generated road against quadrature of the spectrum), on the
    # same parameter sets: they agree within the two bootstrap half-widths combined
    simulated = read_table(stage / "metrics_time_domain.parquet")
    case = simulated[(simulated["road"] == "A") & (simulated["speed_kmh"] == 20)]
    assert len(case) == 16 * 7 and (case["contact_loss_s"] == 0).all()
    indices = read_table(stage / "indices.parquet")
    a20 = indices[(indices["road"] == "A") & (indices["speed_kmh"] == 20)]
    linear, liftoff = (
        a20[a20["tire"] == tire].set_index(["metric", "parameter"]).sort_index()
        for tire in ("linear", "liftoff")
    )
    liftoff = liftoff.loc[linear.index]
    for key in ("S1", "ST"):
        gap = np.abs(liftoff[key] - linear[key])
        half_width = np.hypot(liftoff[f"{key}_conf"], linear[f"{key}_conf"])
        assert (gap <= half_width).all(), (key, (gap / half_width).max())
    # and the index that matters is not a coincidence of wide intervals: c_d explains the travel
    assert liftoff.loc[("rms_travel", "c_d"), "ST"] > 0.5 and linear.loc[("rms_travel", "c_d"), "ST"] > 0.5


def test_a_vehicle_that_lifts_off_shows_contact_loss(stage, config):
    # Up to its first lift-off the lift-off tyre's run is the linear tyre's run, so a parameter set
    # leaves the road (contact_loss_s > 0) exactly when the linear tyre's total force f_z goes
    # below zero on the same road (min_tire_force < 0): an independent check of the chunk job's
    # lift-off runs against a linear simulation of the same sets. Class C at 72 km/h (DLC 0.28 for
    # the reference vehicle) lifts some of the design off; class A never does.
    from qvm.solve import simulate

    ride = config["ride"]
    simulated = read_table(stage / "metrics_time_domain.parquet").set_index(["road", "speed_kmh"])
    c72 = simulated.loc[("C", 72.0)].sort_values("sample")
    samples = read_table(stage / "samples.parquet")
    linear = simulate(
        samples[list(PARAMETER_NAMES)].to_numpy(),
        ride_road(ride, "C"),
        72,
        dt=config["simulation"]["dt"],
        duration=ride["time_domain"]["duration"],
        keep_states=False,
    ).metrics["min_tire_force"]
    static = 9.81 * (samples["m_s"] + samples["m_u"]).to_numpy()
    clear = np.abs(linear) > 0.01 * static  # a dip below zero between two samples is not resolved
    lifts = c72["contact_loss_s"].to_numpy() > 0
    np.testing.assert_array_equal(lifts[clear], (linear < 0)[clear])
    assert 0 < lifts.sum() < len(lifts)
    assert (c72.loc[lifts, "min_tire_force"] == 0).all()  # a tyre that only pushes: f_z >= 0
    assert (simulated.loc[("A", 20.0), "contact_loss_s"] == 0).all()


def test_chunk_resources_and_stored_values(stage, config):
    ride = config["ride"]
    assert ride_sobol_chunk_count(ride) == 3  # 112 parameter sets in chunks of 50
    assert (
        ride_sobol_chunk_count(
            {**ride, "sobol_time_domain": {**ride["sobol_time_domain"], "tire_models": []}}
        )
        == 0
    )
    request = ride_sobol_chunk_resources(config)
    assert request["mem_mb"] >= 256 and request["runtime"] >= 10
    assert ride_sobol_chunk_resources(config, attempt=2)["mem_mb"] == 2 * request["mem_mb"]
    # the float values the stage's tables hold, counted from the files the functions wrote
    counted = 0
    for path in stage.glob("*.parquet"):
        if path.name in ("reference.parquet", "oat.parquet", "time_domain.parquet"):
            continue  # a few rows per case, not counted by the estimate
        frame = read_table(path)
        counted += frame.select_dtypes("number").drop(columns=["sample", "speed_kmh"], errors="ignore").size
    assert ride_stored_values(config) == pytest.approx(counted, rel=0.02)


def test_no_time_domain_sobol_without_tyre_models(stage, config, tmp_path):
    ride = {**config["ride"], "sobol_time_domain": {**config["ride"]["sobol_time_domain"], "tire_models": []}}
    assert (
        ride_sobol_chunk_count(ride) == 0
        and ride_sobol_chunk_resources({**config, "ride": ride})["mem_mb"] > 0
    )
    parts = sorted(stage.glob("metrics_v*.parquet"))
    out = {name: tmp_path / f"{name}.parquet" for name in ("metrics", "indices", "metrics_time_domain")}
    analyze_ride_sobol(
        VEHICLE, parts, ride, config["sobol"], out["metrics"], out["indices"], [], out["metrics_time_domain"]
    )
    assert read_table(out["metrics_time_domain"]).empty
    assert list(read_units(out["metrics_time_domain"])) == [
        "sample",
        "road",
        "speed_kmh",
        "tire",
        *TIME_DOMAIN_METRICS,
    ]
    assert set(read_table(out["indices"])["tire"]) == {"linear"}


def test_one_road_per_class_same_seed(config):
    # the same phases for every class: class C's road is class A's, 4 times higher
    a, c = ride_road(config["ride"], "A"), ride_road(config["ride"], "C")
    x = np.linspace(0, 600, 1001)
    np.testing.assert_allclose(c.height_at(x), 4 * a.height_at(x), rtol=1e-12, atol=1e-15)
    n, psd = road_psd(a)
    inside = (n > 0.05) & (n < 1)
    # docs/ride.md: the generated road's Welch PSD within 20 % of the target over 0.05-1 cycles/m,
    # here on average over the band (a 650 m road leaves each Welch bin a few cycles)
    ratio = psd[inside] / a.spectrum.psd(n[inside])
    assert abs(np.mean(ratio) - 1) < 0.2


def test_summary_and_figures(stage, config, tmp_path):
    bump = pd.DataFrame(
        [
            {
                "speed_kmh": 10.0,
                "tire": tire,
                "metric": m,
                "parameter": p,
                "S1": s,
                "S1_conf": 0.0,
                "ST": s,
                "ST_conf": 0.0,
            }
            for tire in ("linear", "liftoff")
            for m in ("rms_body_acc", "peak_body_acc", "peak_tire_force", "max_travel")
            for p, s in zip(PARAMETER_NAMES, (0.5, 0.1, 0.3, 0.05, 0.2), strict=True)
        ]
    )
    write_table(bump, tmp_path / "bump.parquet")
    ride = config["ride"]
    write_ride_summary(
        VEHICLE,
        *(stage / f"{n}.parquet" for n in ("reference", "oat", "indices", "time_domain")),
        tmp_path / "bump.parquet",
        ride,
        tmp_path / "summary.md",
        metrics_path=stage / "metrics.parquet",
        time_domain_metrics_path=stage / "metrics_time_domain.parquet",
        dt=0.001,
    )
    text = (tmp_path / "summary.md").read_text()
    reference = read_table(stage / "reference.parquet")
    for row in reference.itertuples():
        assert (
            f"| {row.road} | {row.speed_kmh:g} | {row.rms_weighted_body_acc:.3f} | {row.comfort_label} |"
            in text
        )
    # the classes share a ranking row (indices independent of the class); the bump ranking is there
    assert re.search(r"\| rms_travel \| 72 \| A, C \| c_d ", text)
    assert (
        "| rms_weighted_body_acc | peak_body_acc | 10 | k_s 0.50, k_t 0.30, m_u 0.20, c_d 0.10, m_s 0.05 |"
        in text
    )
    assert "Transients" in text and "`vdv`" in text
    # the lift-off tyre's section: means over the design, the rankings, the time off the road
    assert "## The lift-off tyre in the time domain" in text and "simulated for 30 s at dt = 1 ms" in text
    simulated = read_table(stage / "metrics_time_domain.parquet")
    spectral = read_table(stage / "metrics.parquet")
    c72 = (simulated["road"] == "C") & (simulated["speed_kmh"] == 72)
    mean = simulated.loc[c72, "rms_weighted_body_acc"].mean()
    linear_mean = spectral.loc[
        (spectral["road"] == "C") & (spectral["speed_kmh"] == 72), "rms_weighted_body_acc"
    ].mean()
    assert re.search(
        rf"\| C \| 72 \| {linear_mean:.4g} \| {mean:.4g} \| {100 * (mean / linear_mean - 1):+.1f} \|", text
    )
    assert "| A | 20 | degenerate: 0.000 s in every run |" in text
    assert "### Check: where no run leaves the road" in text and "A 20 km/h" in text
    out = {name: tmp_path / f"ride_{name}.png" for name in FIGURES}
    draw_ride_figures(
        VEHICLE,
        stage / "reference.parquet",
        stage / "time_domain.parquet",
        stage / "indices.parquet",
        ride,
        out,
        dpi=50,
        time_domain_metrics_path=stage / "metrics_time_domain.parquet",
    )
    for path in out.values():
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- through Snakemake ------------------------------------------------------------------------

RIDE_CONFIG = """
ride:
  classes: [A, D]
  speeds_kmh: [30, 60]
  n_base: 8
  time_domain: {duration: 20.0, road_length: 400.0, seed: 1}
  sobol_time_domain: {chunk_size: 32}
"""
RIDE_OUTPUTS = [
    *[
        f"ride/{name}.parquet"
        for name in (
            "reference",
            "oat",
            "samples",
            "metrics",
            "metrics_time_domain",
            "indices",
            "time_domain",
        )
    ],
    "ride/summary.md",
    *[f"figures/ride_{name}.png" for name in FIGURES],
]


def _job_counts(workdir, configfile):
    run = subprocess.run(
        [SNAKEMAKE, "-n", "-j2", "--configfile", configfile],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert run.returncode == 0, run.stderr[-4000:]
    stats = run.stdout.split("Job stats:")[1]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)$", stats, re.M) if m[1] != "total"}


@pytest.mark.slow
def test_default_dag_has_no_ride_jobs(tmp_path):
    workdir = make_project(tmp_path)
    (workdir / "empty.yaml").write_text(CONFIG.format(study="tiny", chunk_size=48) + "ride: {classes: []}\n")
    (workdir / "ride.yaml").write_text(CONFIG.format(study="tiny", chunk_size=48) + RIDE_CONFIG)
    without = _job_counts(workdir, "tiny.yaml")
    assert _job_counts(workdir, "empty.yaml") == without
    assert not [name for name in without if name.startswith("ride")]
    with_ride = _job_counts(workdir, "ride.yaml")
    ride_jobs = {name: n for name, n in with_ride.items() if name.startswith("ride")}
    assert {name: n for name, n in with_ride.items() if name not in ride_jobs} == without
    assert ride_jobs == {
        "ride_reference": 1,
        "ride_oat": 1,
        "ride_samples": 1,
        "ride_sobol_speed": 2,
        "ride_sobol_chunk": 4,  # 56 parameter sets in chunks of 32, at each of two speeds
        "ride_indices": 1,
        "ride_time_domain": 1,
        "ride_figures": 1,
        "ride_summary": 1,
    }


@pytest.mark.slow
def test_ride_stage_through_snakemake(tmp_path):
    workdir = make_project(tmp_path)
    (workdir / "ride.yaml").write_text(CONFIG.format(study="tiny_ride", chunk_size=48) + RIDE_CONFIG)
    targets = [f"results/tiny_ride/{path}" for path in RIDE_OUTPUTS]
    run = subprocess.run(
        [SNAKEMAKE, *targets, "-j2", "--configfile", "ride.yaml"],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert run.returncode == 0, run.stderr[-4000:]
    results = workdir / "results" / "tiny_ride"
    missing = [path for path in RIDE_OUTPUTS if not (results / path).is_file()]
    assert not missing
    reference = read_table(results / "ride/reference.parquet")
    assert sorted(set(reference["road"])) == ["A", "D"] and sorted(set(reference["speed_kmh"])) == [
        30.0,
        60.0,
    ]
    assert "| D | 60 |" in (results / "ride/summary.md").read_text()
    indices = read_table(results / "ride/indices.parquet")
    assert set(indices["tire"]) == {"linear", "liftoff"}
    assert len(read_table(results / "ride/metrics_time_domain.parquet")) == 8 * 7 * 2 * 2
