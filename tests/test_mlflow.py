"""Runs logged to MLflow (qvm.runs.mlflow): a real SQLite tracking store, read back with MlflowClient.

End to end: the tiny study (.test/config.yaml) in a temporary git checkout of the project, run
once with ``--config mlflow_tracking_uri=sqlite:///...`` (module-scoped fixture), then a rerun of
its figure jobs only with a tracking URI that cannot be written, then ``qvm runs export-mlflow``.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from qvm import runs
from qvm.cli.main import main
from qvm.study.config import ConfigError, load_config

mlflow = pytest.importorskip(
    "mlflow", reason="mlflow is not installed (the optional extra: pip install -e '.[mlflow]')"
)
from mlflow.tracking import MlflowClient  # noqa: E402
from mlflow.utils.validation import MAX_PARAM_VAL_LENGTH, validate_param_and_metric_name  # noqa: E402

from qvm.runs import mlflow as qvm_mlflow  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TIMEOUT = 600  # [s] per Snakemake call
STUDY = yaml.safe_load((ROOT / ".test" / "config.yaml").read_text())["study"]
GOOD = ["file:///tmp/mlruns", "sqlite:///mlflow.db", "http://localhost:5000", "https://mlflow.example.org"]
GOOD += ["databricks", "databricks://profile", "postgresql://u@h/db", "postgresql+psycopg2://u@h/db"]
GOOD += ["mysql+pymysql://u@h/db", "mssql://u@h/db"]
BAD = ["foo://x", "sqlit:///x.db", "mlruns", "/tmp/mlruns", "s3://bucket/x", "databricks-uc", "uc:x"]


def _snakemake(workdir, *args, env=None):
    return subprocess.run(
        [SNAKEMAKE, "-j2", "--configfile", ".test/config.yaml", *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=env,
    )


def _git(workdir, *args):
    subprocess.run(
        ["git", "-c", "user.name=qvm", "-c", "user.email=qvm@example.org", *args],
        cwd=workdir,
        check=True,
        capture_output=True,
    )


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    """A git checkout of the workflow (so that the run has a commit) and its tracking store."""
    workdir = tmp_path_factory.mktemp("mlflow_project")
    for item in ("Snakefile", "workflow", "config", ".test"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, workdir / item)
    _git(workdir, "init", "-q")
    _git(workdir, "add", ".")
    _git(workdir, "commit", "-q", "-m", "tiny study")
    return workdir


@pytest.fixture(scope="module")
def store(project):
    return f"sqlite:///{project / 'store' / 'mlflow.db'}"


@pytest.fixture(scope="module")
def logged(project, store):
    """The tiny study run once with the tracking URI; (snakemake's stderr, the manifest)."""
    run = _snakemake(project, "--config", f"mlflow_tracking_uri={store}")
    assert run.returncode == 0, run.stderr[-4000:]
    return run.stderr, json.loads((project / "results" / STUDY / "run.json").read_text())


def _mlflow_runs(store):
    client = MlflowClient(tracking_uri=store)
    experiment = client.get_experiment_by_name(STUDY)
    return client, client.search_runs([experiment.experiment_id]) if experiment else []


@pytest.mark.slow
def test_the_tiny_study_logs_one_finished_run_that_mlflow_reads_back(logged, store):
    stderr, manifest = logged
    assert f"qvm: run {manifest['run_id']} logged to MLflow" in stderr
    client, found = _mlflow_runs(store)
    assert len(found) == 1
    run = found[0]
    assert (run.info.status, run.info.run_name) == ("FINISHED", manifest["run_id"])
    vehicle = manifest["vehicle"]["data"]
    assert float(run.data.params["vehicle.k_s"]) == vehicle["parameters"]["k_s"]
    assert [float(run.data.params[f"vehicle.k_s.{end}"]) for end in ("low", "high")] == vehicle["ranges"][
        "k_s"
    ]
    assert json.loads(run.data.params["speeds_kmh"]) == manifest["config"]["speeds_kmh"]
    assert int(run.data.params["sobol.n_base"]) == manifest["config"]["sobol"]["n_base"]
    assert "mlflow_tracking_uri" not in manifest["config"] and "mlflow_tracking_uri" not in run.data.params
    metrics = run.data.metrics
    assert len(metrics) >= 10
    st = next(r for r in manifest["indices"] if r["ST"] is not None)
    name = f"ST.{st['metric']}.v{st['speed_kmh']:g}.{st['tire']}.{st['parameter']}"
    assert metrics[name] == pytest.approx(st["ST"], rel=1e-12)  # a float through SQLite's REAL
    head = manifest["headline"]["reference"][0]
    assert metrics[f"peak_body_acc.v{head['speed_kmh']:g}.{head['tire']}"] == pytest.approx(
        head["peak_body_acc"]
    )
    assert run.data.tags["qvm.git_commit"] == run.data.tags["mlflow.source.git.commit"]
    assert (
        run.data.tags["qvm.git_commit"] == manifest["code"]["git_commit"]
        and len(manifest["code"]["git_commit"]) == 40
    )
    assert run.data.tags["qvm.config_sha256"] == manifest["config_sha256"]
    top = {a.path for a in client.list_artifacts(run.info.run_id)}
    assert {"run.json", "summary.md", "figures", "tables"} <= top
    figures = {Path(a.path).name for a in client.list_artifacts(run.info.run_id, "figures")}
    assert figures == {Path(rel).name for rel in manifest["outputs"] if rel.startswith("figures/")}
    copy = client.download_artifacts(run.info.run_id, "run.json")
    assert json.loads(Path(copy).read_text())["run_id"] == manifest["run_id"]


@pytest.mark.slow
def test_a_complete_study_with_a_tracking_uri_names_export_mlflow(logged, project, store):
    """Nothing to be done: Snakemake calls no handler, and the call says how to log the last run."""
    _, manifest = logged
    run = _snakemake(project, "--config", f"mlflow_tracking_uri={store}")
    assert run.returncode == 0, run.stderr[-4000:]
    assert "Nothing to be done" in run.stderr
    assert (
        f"qvm: MLflow: no job ran, so nothing was logged to {store}; the study's last run, "
        f"{manifest['run_id']} (complete), is logged with: qvm runs export-mlflow {manifest['run_id']} "
        f"--tracking-uri '{store}'"
    ) in run.stderr
    assert len(_mlflow_runs(store)[1]) == 1  # still the one run
    # without a tracking URI, or in a dry run, no word of MLflow
    for args in ([], ["-n", "--config", f"mlflow_tracking_uri={store}"]):
        assert "MLflow" not in _snakemake(project, *args).stderr


def test_the_hint_names_the_last_finished_run_only(tmp_path):
    study = tmp_path / "results" / "tiny"
    assert qvm_mlflow.nothing_ran_hint(study, "sqlite:///x.db") is None  # no run yet
    study.mkdir(parents=True)
    (study / "run.json").write_text("{not json")
    assert qvm_mlflow.nothing_ran_hint(study, "sqlite:///x.db") is None
    (study / "run.json").write_text(json.dumps({"run_id": "20260101T000000Z-abc123", "status": "failed"}))
    hint = qvm_mlflow.nothing_ran_hint(study, "https://u:secret@mlflow.example.org")
    assert "20260101T000000Z-abc123 (failed)" in hint and "secret" not in hint
    assert (
        "qvm runs export-mlflow 20260101T000000Z-abc123 --tracking-uri 'https://u:***@mlflow.example.org'"
        in hint
    )
    host = {"hostname": "another-host", "pid": 1}  # running elsewhere: not finished, nothing to log
    (study / "run.json").write_text(json.dumps({"run_id": "x", "status": "running", "host": host}))
    assert qvm_mlflow.nothing_ran_hint(study, "sqlite:///x.db") is None


@pytest.mark.slow
def test_a_broken_tracking_uri_keeps_the_study_and_export_logs_it_later(logged, project, store, capsys):
    blocker = project / "not_a_folder"
    blocker.write_text("a file where the store's folder would go\n")
    broken = f"sqlite:///{blocker / 'x.db'}"
    # only the figure jobs rerun (figures.dpi is their param): a second, short workflow run
    run = _snakemake(project, "--config", f"mlflow_tracking_uri={broken}", "figures={dpi: 61}")
    assert run.returncode == 0, run.stderr[-4000:]
    manifest = json.loads((project / "results" / STUDY / "run.json").read_text())
    assert manifest["run_id"] != logged[1]["run_id"] and manifest["status"] == "complete"
    assert f"qvm: MLflow error: could not log run {manifest['run_id']} to {broken}" in run.stderr
    assert f"qvm runs export-mlflow {manifest['run_id']} --tracking-uri '{broken}'" in run.stderr
    capsys.readouterr()
    args = [
        "runs",
        "export-mlflow",
        manifest["run_id"],
        "--tracking-uri",
        store,
        "--results",
        str(project / "results"),
    ]
    assert main(args) == 0
    assert f"qvm: run {manifest['run_id']} logged to MLflow" in capsys.readouterr().out
    assert main(args) == 0  # a second export finds the run and logs nothing new
    client, found = _mlflow_runs(store)
    assert sorted(r.info.run_name for r in found) == sorted([logged[1]["run_id"], manifest["run_id"]])
    assert all(r.info.status == "FINISHED" for r in found)
    assert main([*args[:3], "--tracking-uri", broken, "--results", str(project / "results")]) == 2
    assert "FileExistsError" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("how", ["config", "environment"])
def test_an_unknown_scheme_is_refused_before_any_job(project, how):
    env = None
    if how == "config":
        run = _snakemake(project, "--config", "mlflow_tracking_uri=mlfow://localhost:5000", "study=never")
        named = "key 'mlflow_tracking_uri'"
    else:
        env = {**__import__("os").environ, "MLFLOW_TRACKING_URI": "mlfow://localhost:5000"}
        run = _snakemake(project, "--config", "study=never", env=env)
        named = "environment variable MLFLOW_TRACKING_URI"
    assert run.returncode == 2, run.stderr[-3000:]
    assert named in run.stderr and "mlfow://localhost:5000" in run.stderr
    assert "Job stats" not in run.stdout + run.stderr
    assert not (project / "results" / "never").exists()


# --- without a workflow run -------------------------------------------------------------------


@pytest.mark.parametrize("uri", GOOD)
def test_the_schemes_the_schema_allows_are_the_ones_mlflow_registers(uri):
    from mlflow.tracking._tracking_service.utils import _tracking_store_registry
    from mlflow.utils.uri import get_uri_scheme

    assert qvm_mlflow.tracking_uri(uri) == uri
    assert get_uri_scheme(uri) in _tracking_store_registry._registry  # MLflow has a store for it


@pytest.mark.parametrize("uri", BAD)
def test_other_schemes_are_refused_naming_the_key(uri, tmp_path):
    with pytest.raises(runs.RunError, match="not a tracking URI MLflow accepts"):
        qvm_mlflow.tracking_uri(uri, environ={})
    config = tmp_path / "c.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "study": "x",
                "vehicle": str(ROOT / "config/vehicles/lajqi2012.yaml"),
                "mlflow_tracking_uri": uri,
            }
        )
    )
    with pytest.raises(ConfigError, match="key 'mlflow_tracking_uri'"):
        load_config(config)


def test_the_environment_variable_is_used_when_the_key_is_empty_and_checked_too():
    assert qvm_mlflow.tracking_uri("", environ={}) == ""
    assert qvm_mlflow.tracking_uri("", environ={"MLFLOW_TRACKING_URI": "sqlite:///a.db"}) == "sqlite:///a.db"
    assert (
        qvm_mlflow.tracking_uri("sqlite:///b.db", environ={"MLFLOW_TRACKING_URI": "sqlite:///a.db"})
        == "sqlite:///b.db"
    )
    with pytest.raises(runs.RunError, match="environment variable MLFLOW_TRACKING_URI = 'x:y'"):
        qvm_mlflow.tracking_uri("", environ={"MLFLOW_TRACKING_URI": "x:y"})


def test_a_password_in_the_uri_is_not_printed():
    assert qvm_mlflow._shown("https://me:secret@host/x") == "https://me:***@host/x"
    assert qvm_mlflow._shown("sqlite:///a.db") == "sqlite:///a.db"


def _manifest(**vehicle_extra):
    return {
        "run_id": "20250101T000000Z-abcdef",
        "study": "s",
        "config": {"study": "s", "vehicle": "v.yaml", "speeds_kmh": [12.5], "sobol": {"seed": 3}},
        "vehicle": {
            "data": {"name": "car", "parameters": {"k_s": 1}, "ranges": {"k_s": [0, 2]}, **vehicle_extra}
        },
        "sampling": {"seed": 3, "samples_per_speed": 12},
        "headline": {
            "reference": [{"speed_kmh": 12.5, "tire": "linear", "peak_body_acc": 1.0, "min_tire_force": None}]
        },
        "indices": [
            {
                "speed_kmh": 12.5,
                "tire": "linear",
                "metric": "max_travel",
                "parameter": "k_s",
                "S1": 0.1,
                "S1_conf": 0.01,
                "ST": 0.2,
                "ST_conf": None,
            }
        ],
        "wall_time_s": 3.0,
    }


def test_params_and_metrics_have_names_mlflow_takes():
    manifest = _manifest(source="x" * (MAX_PARAM_VAL_LENGTH + 10))
    params, metrics = qvm_mlflow.params(manifest), qvm_mlflow.metrics(manifest)
    assert (
        params["vehicle.k_s"] == "1"
        and params["vehicle.k_s.high"] == "2"
        and params["speeds_kmh"] == "[12.5]"
    )
    assert params["sobol.seed"] == "3" and "sampling.seed" not in params  # not twice
    assert metrics == {
        "peak_body_acc.v12.5.linear": 1.0,  # min_tire_force: undefined, left out
        "S1.max_travel.v12.5.linear.k_s": 0.1,
        "S1_conf.max_travel.v12.5.linear.k_s": 0.01,
        "ST.max_travel.v12.5.linear.k_s": 0.2,
        "wall_time_s": 3.0,
    }
    assert all(validate_param_and_metric_name(name) for name in [*params, *metrics])
    limited = qvm_mlflow._limited({"a:b/c d": "y" * 10}, 5, 4)
    assert limited == {"a_b/c": "yyyy"}
