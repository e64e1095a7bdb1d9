"""End to end: the tiny study (.test/config.yaml) through Snakemake in a temporary directory."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest
from workflow_helpers import external_references

import qvm
from qvm.measures import outputs
from qvm.road import CosineBumps
from qvm.store import read_table, read_units
from qvm.study.config import load_config
from qvm.vehicle.model import force_model
from qvm.vehicle.parameters import PARAMETER_NAMES

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SERIES_COLUMNS = ["t", "z_r", "z_u", "z_s", "v_u", "v_s", "a_u", "a_s", "f_tire", "f_z", "travel"]
METRIC_COLUMNS = list(outputs.METRIC_NAMES)

pytestmark = pytest.mark.slow


def _copy_project(dest: Path):
    for item in ("Snakefile", "workflow", "config", ".test"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item)


def _snakemake(workdir, *args):
    return subprocess.run(
        [SNAKEMAKE, "--configfile", ".test/config.yaml", *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=900,
    )


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("study")
    _copy_project(workdir)
    run = _snakemake(workdir, "-j2")
    assert run.returncode == 0, run.stderr[-4000:]
    return workdir


@pytest.fixture(scope="module")
def config(study):
    import os

    cwd = os.getcwd()
    os.chdir(study)  # the vehicle path in the config is relative to the working directory
    try:
        return load_config(".test/config.yaml")
    finally:
        os.chdir(cwd)


def results(study):
    return study / "results" / "tiny"


def test_every_output_of_the_layout_exists(study, config):
    r = results(study)
    expected = [
        "verification/sine.parquet",
        *[f"speeds/v{v:g}.parquet" for v in config["speeds_kmh"]],
        "oat/oat.parquet",
        "metrics.parquet",
        "sobol/samples.parquet",
        "sobol/metrics.parquet",
        "sobol/indices.parquet",
        "sobol/indices_s2.parquet",
        "sobol/indices_time.parquet",
        "sobol/indices_aggregated.parquet",
        "sobol/variance_time.parquet",
        *[
            f"sobol/timeseries/speed_kmh={v:g}/tire={t}"
            for v in config["speeds_kmh"]
            for t in config["tire_models"]
        ],
        "summary.md",
        *[
            f"figures/{name}.png"
            for name in (
                "fig05_displacements",
                "fig06_velocities",
                "fig08_road",
                "fig09_body_acceleration",
                "fig10_tire_force",
                "fig11_suspension_travel",
                "fig12_oat_body_acceleration",
                "fig13_oat_tire_force",
                "fig14_oat_suspension_travel",
                "speeds_tire_models",
                *[
                    f"sobol_{kind}_{t}"
                    for kind in ("indices", "s2", "convergence")
                    for t in config["tire_models"]
                ],
            )
        ],
    ]
    missing = [p for p in expected if not (r / p).exists()]
    assert not missing
    for png in (r / "figures").glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


@pytest.mark.parametrize(
    "path, id_columns",
    [
        ("verification/sine.parquet", ["method"]),
        ("speeds/v20.parquet", ["tire", "speed_kmh"]),
        ("oat/oat.parquet", ["parameter", "level", "value", "speed_kmh"]),
    ],
    ids=["verification", "speeds", "oat"],
)
def test_time_series_columns_and_units(study, path, id_columns):
    file = results(study) / path
    assert set(pq.read_schema(file).names) == set(id_columns + SERIES_COLUMNS)
    units = read_units(file)
    for column in SERIES_COLUMNS:
        assert units[column] == outputs.CHANNEL_UNITS[column]
    assert units["t"] == "s" and units["a_s"] == "m/s^2" and units["f_z"] == "N" and units["travel"] == "m"


def test_tables_columns(study, config):
    r = results(study)
    assert pq.read_schema(r / "sobol/samples.parquet").names == ["sample", *PARAMETER_NAMES]
    assert pq.read_schema(r / "sobol/metrics.parquet").names == [
        "sample",
        "speed_kmh",
        "tire",
        *METRIC_COLUMNS,
    ]
    assert pq.read_schema(r / "sobol/indices.parquet").names == [
        "speed_kmh", "tire", "metric", "parameter", "S1", "S1_conf", "ST", "ST_conf",
    ]  # fmt: skip
    assert pq.read_schema(r / "sobol/indices_s2.parquet").names == [
        "speed_kmh", "tire", "metric", "parameter_i", "parameter_j", "S2", "S2_conf",
    ]  # fmt: skip
    indices = read_table(r / "sobol/indices.parquet")
    n_cases = len(config["speeds_kmh"]) * len(config["tire_models"]) * len(config["sobol"]["metrics"])
    assert len(indices) == n_cases * 5
    s2 = read_table(r / "sobol/indices_s2.parquet")
    assert len(s2) == n_cases * 10
    # the lift-off tyre never pulls: min f_z is 0 for every sample, so its indices are undefined
    liftoff = indices[(indices["tire"] == "liftoff") & (indices["metric"] == "min_tire_force")]
    assert len(liftoff) == 5 * len(config["speeds_kmh"]) and liftoff["ST"].isna().all()
    units = read_units(r / "sobol/metrics.parquet")
    assert {k: units[k] for k in METRIC_COLUMNS} == outputs.METRIC_UNITS
    metrics = read_table(r / "metrics.parquet")
    # verification (exact + rk4) + speeds x tyre models + 15 OAT rows
    assert len(metrics) == 2 + len(config["speeds_kmh"]) * len(config["tire_models"]) + 15
    assert set(metrics["case"]) == {"verification", "speeds", "oat"}


def test_convergence_table_holds_n_over_8_to_n(study, config):
    conv = read_table(results(study) / "sobol/convergence.parquet")
    assert list(conv.columns) == [
        "speed_kmh", "tire", "metric", "n_base", "parameter", "S1", "S1_conf", "ST", "ST_conf",
    ]  # fmt: skip
    n = config["sobol"]["n_base"]
    assert sorted(conv["n_base"].unique()) == [n // 8, n // 4, n // 2, n]
    # the row at N is the headline index itself
    indices = read_table(results(study) / "sobol/indices.parquet")
    full = conv[conv["n_base"] == n].merge(indices, on=["speed_kmh", "tire", "metric", "parameter"])
    np.testing.assert_array_equal(full["ST_x"], full["ST_y"])
    text = (results(study) / "summary.md").read_text()
    assert "max abs(ST(N) - ST(N/2))" in text


def test_speed_series_agree_with_a_direct_solve(study, config):
    speed = config["speeds_kmh"][-1]
    table = read_table(results(study) / f"speeds/v{speed:g}.parquet")
    assert list(dict.fromkeys(table["tire"])) == config["tire_models"]
    for tire in config["tire_models"]:
        stored = table[table["tire"] == tire]
        direct = qvm.simulate(
            qvm.vehicle.parameters.LAJQI2012,
            CosineBumps.from_config(config["road"]),
            speed,
            tire=tire,
            dt=config["simulation"]["dt"],
            duration=config["simulation"]["duration"],
        )
        frame = direct.to_frame(run=0)
        for column in SERIES_COLUMNS:
            np.testing.assert_array_equal(stored[column].to_numpy(), frame[column].to_numpy(), err_msg=column)


def test_metrics_agree_with_the_series_they_came_from(study, config):
    metrics = read_table(results(study) / "metrics.parquet")
    for speed in config["speeds_kmh"]:
        table = read_table(results(study) / f"speeds/v{speed:g}.parquet")
        for tire in config["tire_models"]:
            series = table[table["tire"] == tire]
            states = series[["z_u", "z_s", "v_u", "v_s"]].to_numpy()[None]
            recomputed = outputs.metrics(
                qvm.vehicle.parameters.LAJQI2012,
                series["t"].to_numpy(),
                series["z_r"].to_numpy(),
                states,
                force_model(None, tire),
            )
            rows = metrics[
                (metrics["case"] == "speeds") & (metrics["speed_kmh"] == speed) & (metrics["tire"] == tire)
            ]
            assert len(rows) == 1
            for name in METRIC_COLUMNS:
                assert rows[name].iloc[0] == pytest.approx(recomputed[name][0], rel=1e-9, abs=1e-12), (
                    tire,
                    name,
                )


def test_sobol_series_and_metrics_agree_with_a_direct_solve(study, config):
    r = results(study)
    speed = config["speeds_kmh"][0]
    samples = read_table(r / "sobol/samples.parquet")
    picks = [0, 5, len(samples) - 1]
    dataset = ds.dataset(r / "sobol/timeseries", format="parquet", partitioning="hive")
    table = dataset.to_table(
        filter=(ds.field("speed_kmh") == int(speed))
        & (ds.field("tire") == "linear")
        & ds.field("sample").isin(picks)
    ).to_pandas()
    every = round(1 / (config["sobol"]["timeseries_rate_hz"] * config["simulation"]["dt"]))
    direct = qvm.simulate(
        samples.loc[picks, list(PARAMETER_NAMES)],
        CosineBumps.from_config(config["road"]),
        speed,
        dt=config["simulation"]["dt"],
        duration=config["simulation"]["duration"],
        decimate=every,
    )
    channels = direct.channels()
    # sobol.timeseries_channels needed (the default): sample, t and the time-resolved indices' channels
    stored = ["t", *[c for c in SERIES_COLUMNS if c in config["sobol"]["time_channels"]]]
    assert config["sobol"]["timeseries_channels"] == "needed" and len(stored) == 4
    assert set(table.columns) == {"sample", *stored, "speed_kmh", "tire"}
    for k, sample in enumerate(picks):
        got = table[table["sample"] == sample].sort_values("t")
        assert len(got) == direct.timepts.size
        for column in stored:
            want = channels[column][k]
            if column != "t":
                want = want.astype(np.float32)  # the Sobol series are stored as float32
            np.testing.assert_array_equal(got[column].to_numpy(), want, err_msg=column)
    sobol_metrics = read_table(r / "sobol/metrics.parquet").set_index(["tire", "speed_kmh", "sample"])
    for k, sample in enumerate(picks):
        for name in METRIC_COLUMNS:
            assert sobol_metrics.loc[("linear", speed, sample), name] == direct.metrics[name][k]
    liftoff = qvm.simulate(
        samples.loc[picks, list(PARAMETER_NAMES)],
        CosineBumps.from_config(config["road"]),
        speed,
        dt=config["simulation"]["dt"],
        duration=config["simulation"]["duration"],
        keep_states=False,
        tire="liftoff",
    )
    for k, sample in enumerate(picks):
        for name in METRIC_COLUMNS:
            assert sobol_metrics.loc[("liftoff", speed, sample), name] == liftoff.metrics[name][k]


def test_summary_reports_peaks_ranking_and_liftoff(study):
    text = (results(study) / "summary.md").read_text()
    for phrase in (
        "Reference vehicle over the bumps, linear tyre",
        "Reference vehicle over the bumps, liftoff tyre",
        "Tyre models side by side",
        "How the ranking changes from the linear to the liftoff tyre",
        "ratio",
        "Parameter ranking by total Sobol index ST",
        "off the road",
        "Convergence",
        "body mode",
    ):
        assert phrase in text


def test_rerun_does_nothing(study):
    run = _snakemake(study, "-n")
    assert run.returncode == 0, run.stderr[-2000:]
    assert "Nothing to be done" in run.stdout + run.stderr


def test_report_is_self_contained_html(study):
    run = _snakemake(study, "--report", "results/tiny/report.html")
    assert run.returncode == 0, run.stderr[-3000:]
    html = (results(study) / "report.html").read_text()
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:500].lower()
    # every figure and table is in the file itself, as a data: URI, and nothing points outside it
    for name in ("fig05_displacements.png", "sobol_indices_liftoff.png", "indices.html", "summary.md"):
        assert f"filename={name};base64," in html, name
    assert external_references(html) == []
    assert external_references((results(study) / "tables/indices.html").read_text()) == []


def test_lint_is_clean():
    run = subprocess.run(
        [SNAKEMAKE, "--lint", "--configfile", ".test/config.yaml"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]


def test_time_resolved_tables_stacked_by_tyre_equal_one_analysis_of_every_tyre(study, config, tmp_path):
    # the workflow analyses each tyre model in a job of its own (sobol_series_indices[tire]) and
    # the summary job stacks them: the same tables as one analysis of all tyre models
    from qvm.stages.sensitivity import analyze_sobol_series

    r = results(study)
    paths = sorted(str(p) for p in (r / "sobol/timeseries").rglob("part-*.parquet"))
    out = {
        name: tmp_path / f"{name}.parquet" for name in ("indices_time", "indices_aggregated", "variance_time")
    }
    analyze_sobol_series(
        study / config["vehicle"],
        paths,
        config["sobol"],
        config["speeds_kmh"],
        config["tire_models"],
        *out.values(),
    )
    for name, path in out.items():
        stacked, one = pq.read_table(r / f"sobol/{name}.parquet"), pq.read_table(path)
        assert stacked.schema.equals(one.schema, check_metadata=True), name  # units and columns
        # the bootstrap's matrix product runs on one BLAS thread in a job and on every core
        # here: the same estimates up to its rounding
        pd.testing.assert_frame_equal(stacked.to_pandas(), one.to_pandas(), check_exact=False, rtol=1e-12)
