"""Roads as a study dimension (qvm.stages.roads, workflow/rules/roads.smk) and the Sobol stage on
a random road: the roads key's checks, the ride metrics of the Sobol runs against the spectral
route, and a tiny roads study end to end."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pandas as pd
import pytest
from workflow_helpers import ROOT, SNAKEMAKE, TIMEOUT, make_project

from qvm.measures.spectral import rms_sampling_error, stationary_rms
from qvm.road import road_from_config
from qvm.stages.paper import analyze_sobol, make_sobol_samples, run_sobol_chunk
from qvm.stages.roads import check_member_config, member_config, road_members
from qvm.store import read_table
from qvm.study.config import ConfigError, load_config
from qvm.study.sources import ConfigSources
from qvm.vehicle.parameters import PARAMETER_NAMES

PAPER = "config/vehicles/lajqi2012.yaml"
ISO_B = "{type: iso8608, class: B, length: 100, seed: 7}"
ISO_C = "{type: iso8608, class: C, length: 100, seed: 7}"  # the tiny study: 6 s at 40 km/h, 67 m
LONG_C = "{type: iso8608, class: C, length: 200, seed: 7}"  # config/config.yaml: 12 s at 40 km/h, 133 m


@pytest.fixture
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)  # vehicle paths are relative to the project root, as in the workflow


def _sources(tmp_path, text, overrides=None):
    study = tmp_path / "roads.yaml"
    study.write_text(text)
    layers = ConfigSources.read(["config/config.yaml", str(study)], overrides)
    return layers.merged(), layers


def test_each_road_is_a_study_of_its_own(in_root, tmp_path):
    config, sources = _sources(tmp_path, f"study: r\nroads: {{paper: {{}}, iso-c: {LONG_C}}}\n")
    members = road_members(config, sources)
    assert [(m.name, m.study, m.prefix, m.module) for m in members] == [
        ("paper", "r_paper", "paper", "road_paper"),
        ("iso-c", "r_iso-c", "iso_c", "road_iso_c"),
    ]
    assert members[1].road == {"type": "iso8608", "class": "C", "length": 200, "seed": 7}
    assert members[0].road["bumps"][1]["height"] == 0.10  # the schema's default: the paper's bumps
    own = member_config(config, members[1])
    assert "roads" not in own and own["study"] == "r_iso-c" and own["road"] == members[1].road
    assert "roads" in config  # the merged config is left as it was


def test_names_that_give_the_same_rules_are_refused(in_root, tmp_path):
    config, sources = _sources(tmp_path, f"study: r\nroads: {{iso-c: {LONG_C}, iso_c: {LONG_C}}}\n")
    with pytest.raises(
        ConfigError, match=r"key 'roads.iso_c': its rules would be named as those of road 'iso-c'"
    ):
        road_members(config, sources)


def test_a_road_given_on_the_command_line_next_to_roads_is_refused(in_root, tmp_path):
    config, sources = _sources(tmp_path, f"study: r\nroads: {{iso_c: {LONG_C}}}\n", {"road": {"length": 30}})
    with pytest.raises(ConfigError, match=r"^--config: key 'road' is set next to 'roads'"):
        road_members(config, sources)


def test_a_study_override_is_refused_per_road(in_root, tmp_path):
    config, sources = _sources(tmp_path, f"study: r\nroads: {{iso_c: {LONG_C}}}\n")
    member = road_members(config, sources)[0]
    with pytest.raises(ConfigError, match="expected study 'r_iso_c' for road 'iso_c', got 'x'"):
        check_member_config(member, {"study": "x"})


def test_a_profile_is_found_beside_its_config_and_hashed(in_root, tmp_path):
    (tmp_path / "roads").mkdir()
    x = np.arange(0, 200.01, 0.1)
    profile = tmp_path / "roads" / "wave.csv"
    profile.write_text("distance,height\n" + "".join(f"{a:.1f},{0.01 * np.sin(a):.6f}\n" for a in x))
    study = tmp_path / "study.yaml"
    study.write_text(f"study: p\nvehicle: {PAPER}\nroad: {{type: csv, path: roads/wave.csv}}\n")
    config = load_config("config/config.yaml", study)  # from the project root: found beside study.yaml
    import hashlib

    assert config["road"] == {
        "type": "csv",
        "path": "roads/wave.csv",
        "sha256": hashlib.sha256(profile.read_bytes()).hexdigest(),
    }
    profile.write_text(profile.read_text().replace("0.000000", "0.000001", 1))  # the file changes
    assert load_config("config/config.yaml", study)["road"]["sha256"] != config["road"]["sha256"]


# --- the ride metrics of the Sobol stage on a random road -----------------------------------------


def test_sobol_ride_metrics_on_a_long_iso_road_agree_with_the_spectral_route(in_root, tmp_path):
    """The solver's stationary ride metrics of every Sobol run, settled, against the linear
    model's stationary RMS by quadrature (qvm.measures.spectral), within 4 sampling standard deviations."""
    duration, speed = 240.0, 40.0  # 2667 m of a 3000 m road
    study = tmp_path / "study.yaml"
    metrics = ["rms_weighted_body_acc", "rms_tire_force", "dlc", "rms_travel", "rms_body_acc"]
    study.write_text(
        f"study: ride_sobol\nvehicle: {PAPER}\nspeeds_kmh: [{speed:g}]\noat: {{speed_kmh: {speed:g}}}\n"
        f"road: {{type: iso8608, class: C, length: 3000, seed: 11}}\n"
        f"simulation: {{duration: {duration:g}}}\n"
        f"sobol: {{n_base: 2, second_order: false, timeseries_rate_hz: 0, bootstrap: 10, metrics: {metrics}}}\n"
    )
    config = load_config("config/config.yaml", study)
    settle = config["simulation"]["settle"]
    assert settle == pytest.approx(3.887)  # the paper's vehicle: the Wk high pass, 0.4 Hz, decays slowest
    samples, parts = tmp_path / "samples.parquet", tmp_path / "metrics.parquet"
    make_sobol_samples(PAPER, config["sobol"], samples)
    n = len(read_table(samples))
    run_sobol_chunk(PAPER, samples, config["road"], speed, "linear", config["simulation"], 0, n, 0,
                    parts, tmp_path / "series.parquet")  # fmt: skip
    frame = read_table(parts)
    params = read_table(samples)[list(PARAMETER_NAMES)].to_numpy()
    road = road_from_config(config["road"])
    spectral = stationary_rms(params, road, speed)
    sigma = rms_sampling_error(params, road, speed, duration - settle)
    for name in metrics:
        ratio = frame[name].to_numpy() / spectral[name] - 1
        assert np.all(np.abs(ratio) < 4 * sigma[name]), (name, ratio, sigma[name])
    # the core metrics are there as always, and the indices of the ride metrics are computed
    assert {"peak_body_acc", "contact_loss_events", *metrics} <= set(frame.columns)
    indices = tmp_path / "indices.parquet"
    gathered = frame.sort_values("sample")
    gathered.to_parquet(tmp_path / "gathered.parquet")
    analyze_sobol(PAPER, tmp_path / "gathered.parquet", config["sobol"], speed, "linear", indices,
                  tmp_path / "s2.parquet")  # fmt: skip
    assert list(dict.fromkeys(read_table(indices)["metric"])) == metrics


def test_the_default_study_computes_no_ride_metric(in_root, tmp_path):
    config = load_config("config/config.yaml")
    assert config["simulation"]["settle"] is None  # the chunks run comfort=False, settle 0
    samples, parts = tmp_path / "samples.parquet", tmp_path / "metrics.parquet"
    make_sobol_samples(PAPER, {**config["sobol"], "n_base": 2}, samples)
    run_sobol_chunk(PAPER, samples, config["road"], 40, "linear", config["simulation"], 0, 4, 0, parts,
                    tmp_path / "series.parquet")  # fmt: skip
    assert "rms_weighted_body_acc" not in read_table(parts).columns


# --- a tiny roads study end to end -----------------------------------------------------------------


@pytest.fixture(scope="module")
def roads_run(tmp_path_factory):
    workdir = make_project(tmp_path_factory.mktemp("roads"))
    shutil.copytree(ROOT / ".test", workdir / ".test")
    (workdir / "roads.yaml").write_text(
        "study: tiny_roads\n"
        f"roads: {{paper: {{}}, iso_b: {ISO_B}, iso_c: {ISO_C}}}\n"
        "screening: {morris: {trajectories: 0}}\n"
        # two ride metrics: the Sobol runs compute them (settled), the summary and figures show them
        "sobol: {timeseries_rate_hz: 0, moment_free: false, metrics: [peak_body_acc, rms_body_acc, "
        "peak_tire_force, min_tire_force, max_travel, contact_loss_s, rms_weighted_body_acc, dlc]}\n"
    )
    run = subprocess.run(
        [SNAKEMAKE, "-j2", "--configfile", ".test/config.yaml", "roads.yaml"],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=3 * TIMEOUT,
    )
    assert run.returncode == 0, run.stderr[-4000:]
    return workdir


@pytest.mark.slow
def test_the_roads_tables_have_the_road_first(roads_run):
    out = roads_run / "results" / "tiny_roads" / "roads"
    indices = read_table(out / "indices.parquet")
    one = read_table(roads_run / "results" / "tiny_roads_iso_c" / "sobol" / "indices.parquet")
    assert list(indices.columns) == ["road", *one.columns]
    assert list(dict.fromkeys(indices["road"])) == ["paper", "iso_b", "iso_c"]
    pd.testing.assert_frame_equal(
        indices[indices["road"] == "iso_c"].drop(columns="road").reset_index(drop=True), one
    )
    metrics = read_table(out / "metrics.parquet")
    assert metrics.columns[0] == "road" and set(metrics["road"]) == {"paper", "iso_b", "iso_c"}
    summary = (out / "summary.md").read_text()
    assert "| metric | tyre | speed [km/h] | paper | iso_b | iso_c |" in summary
    assert "ISO 8608 class C, 100 m, seed 7" in summary
    for tire in ("linear", "liftoff"):
        assert (out / "figures" / f"st_{tire}.png").stat().st_size > 10_000
    assert {"rms_weighted_body_acc", "dlc"} <= set(indices["metric"])
    iso_summary = (roads_run / "results" / "tiny_roads_iso_c" / "summary.md").read_text()
    assert "## Reference vehicle over an ISO 8608 class C road (seed 7), linear tyre" in iso_summary
    assert "rms_weighted_body_acc" in iso_summary and "m/s^2" in iso_summary


@pytest.mark.slow
def test_a_scaled_road_leaves_the_linear_models_indices_unchanged(roads_run):
    """Class C with class B's seed is class B twice as high: every response of the linear model
    (linear tyre) doubles, and Sobol indices do not change when the output is scaled."""
    indices = read_table(roads_run / "results" / "tiny_roads" / "roads" / "indices.parquet")
    scaled = ["peak_body_acc", "rms_body_acc", "peak_tire_force", "max_travel"]
    pick = indices[(indices["tire"] == "linear") & indices["metric"].isin(scaled)]
    b, c = (
        pick[pick["road"] == r].set_index(["speed_kmh", "metric", "parameter"]) for r in ("iso_b", "iso_c")
    )
    np.testing.assert_allclose(c["ST"], b["ST"], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(c["S1"], b["S1"], rtol=1e-8, atol=1e-12)
    # min f_z = g (m_s + m_u) + min f_tire: the static load does not scale with the road, so the
    # minimum tyre force's indices do change between the classes
    low = indices[(indices["tire"] == "linear") & (indices["metric"] == "min_tire_force")]
    assert not np.allclose(low[low["road"] == "iso_b"]["ST"], low[low["road"] == "iso_c"]["ST"], rtol=0.01)


@pytest.mark.slow
def test_each_road_is_a_whole_study_with_its_manifest(roads_run):
    for name in ("paper", "iso_b", "iso_c"):
        results = roads_run / "results" / f"tiny_roads_{name}"
        assert (results / "summary.md").is_file() and (results / "figures/sobol_indices_linear.png").is_file()
        manifest = json.loads((results / "run.json").read_text())
        assert (manifest["status"], manifest["config"]["study"]) == ("complete", f"tiny_roads_{name}")
        assert "roads" not in manifest["config"]
        assert manifest["config"]["road"].get("type", "bumps") == ("bumps" if name == "paper" else "iso8608")


def test_a_study_given_on_the_command_line_is_refused_in_a_roads_study(tmp_path):
    workdir = make_project(tmp_path)
    (workdir / "roads.yaml").write_text(f"study: r\nroads: {{iso_c: {LONG_C}}}\n")
    run = subprocess.run(
        [SNAKEMAKE, "-n", "-j1", "--configfile", "roads.yaml", "--config", "study=x"],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert run.returncode == 2, run.stderr[-2000:]
    assert "Config error: --config: a roads study names each road's study" in run.stderr
    assert not (workdir / "results").exists()
