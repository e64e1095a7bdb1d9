"""Run manifests, the registry, run comparison and rerun triggers (qvm.runs).

End to end on a micro study (one speed, N = 16, one Sobol chunk, short runs) through Snakemake
in temporary copies of the project; the runs are shared by module-scoped fixtures.
"""

import hashlib
import importlib
import importlib.metadata
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest
import yaml

from qvm import runs
from qvm.cli.main import main
from qvm.measures.columns import METRIC_NAMES
from qvm.runs import integrity
from qvm.store import read_table, read_units, write_table

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TIMEOUT = 600  # [s] per Snakemake call

MICRO = {
    "study": "micro",
    "vehicle": "config/vehicles/lajqi2012.yaml",
    "speeds_kmh": [40],
    "tire_models": ["linear"],  # one model keeps the study small; both: test_tyre_models_are_kept_apart
    "simulation": {"dt": 0.001, "duration": 3.0},
    "verification": {"amplitude": 0.1, "omega": 2.0, "duration": 1.0},
    "oat": {"speed_kmh": 40},
    "sobol": {"n_base": 16, "seed": 7, "bootstrap": 20, "chunk_size": 100000, "timeseries_rate_hz": 50},
    "figures": {"dpi": 50},
}
CAR = ["study=micro_car", "vehicle=config/vehicles/passenger_car.yaml"]

FIGURE_RULES = {"paper_figures", "sobol_figures"}
SOBOL_STAGE = {
    "sobol_samples",
    "sobol_chunk",
    "sobol_indices",
    "sobol_series_indices",  # the time-resolved indices of the stored series, one job per tyre
    "sobol_figures",
    "sobol_time_figures",
}
# what the reference parameters feed, and what the ranges feed (the Sobol design and the OAT)
# (the paper's stages are one job, reading the whole vehicle file: workflow/rules/paper.smk;
# the distribution figure of sobol_figures marks the reference vehicle's values)
REFERENCE_DEPENDENTS = {"paper", "paper_figures", "summary", "sobol_figures"}
RANGE_DEPENDENTS = {"paper", "paper_figures", "summary", *SOBOL_STAGE}
LAYOUT = [
    "verification/sine.parquet",
    "speeds/v40.parquet",
    "oat/oat.parquet",
    "metrics.parquet",
    "sobol/samples.parquet",
    "sobol/metrics.parquet",
    "sobol/indices.parquet",
    "sobol/indices_s2.parquet",
    "sobol/timeseries/speed_kmh=40/tire=linear/part-0000.parquet",
    "summary.md",
    "tables/indices.html",
    "figures/sobol_indices_linear.png",
    "figures/fig05_displacements.png",
]

pytestmark = pytest.mark.slow


def _copy_project(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    for item in ("Snakefile", "workflow", "config", ".test"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item)
    (dest / "micro.yaml").write_text(yaml.safe_dump(MICRO))
    return dest


def _snakemake(workdir, *args, configfiles=("micro.yaml",)):
    return subprocess.run(
        [SNAKEMAKE, "--configfile", *configfiles, *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )


def _ok(run):
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-4000:]
    return run


def _planned(workdir, *args, configfiles=("micro.yaml",)) -> dict:
    """Rules a dry run would execute, each with the files its jobs would write."""
    run = _ok(_snakemake(workdir, "-n", *args, configfiles=configfiles))
    text = run.stdout + run.stderr
    if "Job stats:" not in text:
        assert "Nothing to be done" in text, text[-2000:]
        return {}
    planned, rule = {}, None
    for line in text.splitlines():
        if line.startswith(("rule ", "localrule ")):
            rule = line.split()[1].rstrip(":")
            planned.setdefault(rule, [])
        elif rule and line.strip().startswith("output:"):
            planned[rule] += [f.strip() for f in line.split(":", 1)[1].split(",")]
    planned.pop("all", None)
    return planned


def _manifest(path) -> dict:
    return json.loads(Path(path).read_text())


def _sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _start(workdir, *args, configfiles=("micro.yaml",)):
    return subprocess.Popen(
        [SNAKEMAKE, "--configfile", *configfiles, *args],
        cwd=workdir,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _finish(*procs):
    """Wait for every run (so that none is left with open pipes), then check each."""
    outcomes = [(proc, *proc.communicate(timeout=TIMEOUT)) for proc in procs]
    for proc, out, err in outcomes:
        assert proc.returncode == 0, out[-2000:] + err[-4000:]


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    """The micro study run twice from scratch, then the car.

    The two micro runs go side by side in two copies of the project, one job each (two cores),
    with the same command line; the first copy's results are kept in first_micro/, out of the
    registry's sight.
    """
    base = tmp_path_factory.mktemp("tracking")
    workdir, twin = _copy_project(base / "project"), _copy_project(base / "twin")
    _finish(_start(twin, "-j1"), _start(workdir, "-j1"))
    shutil.move(twin / "results" / "micro", workdir / "first_micro")
    _ok(_snakemake(workdir, "-j2", "--config", *CAR))
    return workdir


@pytest.fixture(scope="module")
def first(project):
    return _manifest(project / "first_micro" / "run.json")


@pytest.fixture(scope="module")
def second(project):
    return _manifest(project / "results" / "micro" / "run.json")


# --- unit tests ------------------------------------------------------------------------------


def test_config_hash_ignores_key_order_and_sees_values():
    a = {"study": "x", "sobol": {"seed": 1, "n_base": 16}}
    b = {"sobol": {"n_base": 16, "seed": 1}, "study": "x"}
    assert runs.config_sha256(a) == runs.config_sha256(b)
    assert runs.config_sha256(a) != runs.config_sha256({**a, "sobol": {"seed": 2, "n_base": 16}})


def test_flat_differences_reports_exactly_the_keys_that_differ():
    a = {
        "study": "a",
        "sobol": {"seed": 1, "n_base": 16},
        "speeds_kmh": [10, 20],
        "road": {"bumps": [{"start": 1.0, "height": 0.05}, {"start": 2.0, "height": 0.1}]},
        "only_a": 1,
    }
    b = {
        "study": "a",
        "sobol": {"seed": 1.0, "n_base": 32},
        "speeds_kmh": [10, 40],
        "road": {"bumps": [{"start": 1.0, "height": 0.05}, {"start": 2.0, "height": 0.2}]},
        "only_b": 2,
    }
    diff = runs.flat_differences(a, b)
    assert [key for key, _, _ in diff] == [
        "only_a",
        "only_b",
        "road.bumps[1].height",
        "sobol.n_base",
        "speeds_kmh",
    ]
    assert ("only_a", 1, "(absent)") in diff and ("sobol.n_base", 16, 32) in diff
    assert runs.flat_differences(a, a) == []


def test_the_snakemake_internals_of_tracking_smk_exist():
    """workflow/rules/tracking.smk reads these; its header says why no public interface does.

    An upgrade of Snakemake that drops one fails here by name, before the end-to-end runs
    below would show it as a missing manifest or missing stage timings.
    """
    import inspect

    import snakemake.api  # noqa: F401  (first: snakemake.workflow and snakemake.dag import each other)
    from snakemake.dag import DAG
    from snakemake.jobs import Job
    from snakemake.persistence import MetadataRecord, PersistenceBase
    from snakemake.workflow import Workflow
    from snakemake_interface_executor_plugins.jobs import JobExecutorInterface, SingleJobExecutorInterface
    from snakemake_interface_scheduler_plugins.interfaces.dag import DAGSchedulerInterface

    version = importlib.metadata.version("snakemake")
    # read through public plugin interfaces: DAG.needrun_jobs(), a job's output, benchmark, rule
    assert issubclass(DAG, DAGSchedulerInterface) and "needrun_jobs" in vars(DAGSchedulerInterface)
    assert issubclass(Job, JobExecutorInterface) and issubclass(Job, SingleJobExecutorInterface)
    # internals
    for name in ("dag", "persistence", "touch", "basedir", "dryrun", "is_main_process"):
        assert isinstance(inspect.getattr_static(Workflow, name, None), property), (
            f"snakemake {version}: Workflow.{name}"
        )
    assert "self.configfiles =" in inspect.getsource(Workflow), f"snakemake {version}: workflow.configfiles"
    assert isinstance(inspect.getattr_static(DAG, "jobs", None), property), f"snakemake {version}: DAG.jobs"
    assert "self.targetjobs =" in inspect.getsource(DAG), f"snakemake {version}: DAG.targetjobs"
    assert "wildcards_dict" in Job.__slots__, f"snakemake {version}: Job.wildcards_dict"
    assert callable(PersistenceBase.metadata), f"snakemake {version}: Persistence.metadata"
    assert {"starttime", "endtime"} <= set(MetadataRecord.model_fields), (
        f"snakemake {version}: MetadataRecord"
    )


def test_no_runs_lists_nothing_and_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # a fresh project: no results/ yet
    assert main(["runs"]) == 0
    assert "no runs found" in capsys.readouterr().out and not (tmp_path / "results").exists()
    (tmp_path / "empty").mkdir()
    assert main(["runs", "--results", str(tmp_path / "empty")]) == 0
    assert "no runs found" in capsys.readouterr().out


def test_a_results_folder_that_does_not_exist_is_an_error(tmp_path, capsys):
    # a typo in --results would otherwise say "no runs found" and exit 0
    missing = tmp_path / "no_such_results"
    for argv in (["runs"], ["runs", "verify", "x"], ["runs", "compare", "a", "b"]):
        assert main([*argv[:1], "--results", str(missing), *argv[1:]]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"qvm runs: error: --results {missing}: does not exist"), err
        assert err.count("\n") == 1
    assert not missing.exists()


def _spy_on(module, monkeypatch, called: list) -> None:
    """Wrap every function defined in a module so that the outermost calls land in ``called``."""
    depth = [0]

    def spy(name, function):
        def wrapper(*args, **kwargs):
            if depth[0] == 0:
                called.append(f"{module.__name__}.{name}")
            depth[0] += 1
            try:
                return function(*args, **kwargs)
            finally:
                depth[0] -= 1

        return wrapper

    for name, value in list(vars(module).items()):
        if callable(value) and getattr(value, "__module__", None) == module.__name__:
            monkeypatch.setattr(module, name, spy(name, value))


def _resolve(qualified: str):
    module, _, name = qualified.rpartition(".")
    return getattr(importlib.import_module(module), name)


def test_provenance_names_the_sampler_and_analyzer_that_run(monkeypatch):
    """The manifest names qvm's functions by their objects and the SALib functions they call."""
    from SALib.analyze import sobol as salib_analyze
    from SALib.sample import sobol as salib_sample
    from SALib.test_functions import Ishigami

    from qvm.runs import provenance
    from qvm.sensitivity import sobol as sensitivity

    record = provenance.sampling({"sobol": {"n_base": 16, "second_order": True, "chunk_size": 100}})
    sampler, analyzer = record["sampler"], record["analyzer"]
    assert _resolve(sampler["function"]) is sensitivity.sobol_design
    assert _resolve(analyzer["function"]) is sensitivity.sobol_indices
    assert sampler["SALib"] == analyzer["SALib"] == importlib.metadata.version("SALib")

    problem = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-np.pi, np.pi]] * 3}
    called = []
    for module in (salib_sample, salib_analyze):
        _spy_on(module, monkeypatch, called)
    X = sensitivity.sobol_design(problem, 16, seed=7)
    assert called == sampler["calls"]
    called.clear()
    sensitivity.sobol_indices(problem, Ishigami.evaluate(X), num_resamples=10)
    assert sorted(set(called)) == sorted(analyzer["calls"]) == []  # SALib's analyze among them would fail
    assert all(callable(_resolve(name)) for name in analyzer["estimators"])  # SALib's, written out


def test_manifests_of_the_previous_format_stay_readable_and_others_are_refused(tmp_path):
    old = {
        "format": "qvm-run-manifest/1",
        "run_id": "20250101T000000Z-abcdef",
        "started": "2025-01-01T00:00:00Z",
    }
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "run.json").write_text(json.dumps(old))
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "run.json").write_text(json.dumps({**old, "format": "qvm-run-manifest/0"}))
    assert [m["run_id"] for m in runs.find_manifests(tmp_path)] == [old["run_id"]]
    with pytest.raises(runs.RunError, match="expected format one of"):
        runs.read_manifest(tmp_path / "other" / "run.json")


def test_seed_changes_the_sobol_design_and_the_same_seed_repeats_it(tmp_path):
    from qvm.stages.paper import make_sobol_samples

    sobol = {"n_base": 16, "second_order": True}
    vehicle = ROOT / "config/vehicles/lajqi2012.yaml"
    for name, seed in (("a", 7), ("b", 7), ("c", 8)):
        make_sobol_samples(vehicle, {**sobol, "seed": seed}, tmp_path / f"{name}.parquet")
    a, b, c = (read_table(tmp_path / f"{n}.parquet") for n in "abc")
    assert a.equals(b)
    assert a.shape == c.shape and not np.allclose(a.to_numpy(), c.to_numpy())


def test_second_vehicle_is_a_valid_passenger_car():
    from qvm import modes
    from qvm.vehicle.parameters import load_vehicle

    spec = load_vehicle(ROOT / "config/vehicles/passenger_car.yaml")
    body, wheel = modes(spec.parameters).natural_frequency_hz[0]
    assert 1.0 < body < 1.5 and 8 < wheel < 14  # passenger-car ride and wheel-hop bands [Hz]
    study = yaml.safe_load((ROOT / "config/studies/passenger_car.yaml").read_text())
    assert study["vehicle"] == "config/vehicles/passenger_car.yaml"


def _synthetic_study(results, study, scale, workflow_dir):
    """A finished run whose tables (metrics, Sobol indices) have two tyre models and two speeds."""
    from qvm.measures.outputs import METRIC_NAMES
    from qvm.vehicle.parameters import PARAMETER_NAMES

    config = {
        "study": study,
        "vehicle": str(ROOT / "config/vehicles/lajqi2012.yaml"),
        "speeds_kmh": [10, 40],
        "tire_models": ["linear", "liftoff"],
        "sobol": {"n_base": 16, "seed": 7, "second_order": True, "chunk_size": 100},
    }
    manifest = runs.start_run(config, workflow_dir=workflow_dir, results_dir=results)
    cases = [(speed, tire) for tire in ("linear", "liftoff") for speed in (10.0, 40.0)]
    metrics = pd.DataFrame(
        {
            "case": "speeds",
            "speed_kmh": [speed for speed, _ in cases],
            "tire": [tire for _, tire in cases],
            **{m: scale * np.arange(1.0, 5.0) * (i + 1) for i, m in enumerate(METRIC_NAMES)},
        }
    )
    indices = pd.DataFrame(
        [
            {"speed_kmh": speed, "tire": tire, "metric": "peak_body_acc", "parameter": p}
            | {
                "S1": 0.1,
                "S1_conf": 0.01,
                "ST": scale * (j + 1 if tire == "linear" else 5 - j) / 10,
                "ST_conf": 0.02,
            }
            for speed, tire in cases
            for j, p in enumerate(PARAMETER_NAMES)
        ]
    )
    study_dir = results / study
    write_table(metrics, study_dir / "metrics.parquet")
    write_table(indices, study_dir / "sobol" / "indices.parquet")
    outputs = [str(study_dir / "metrics.parquet"), str(study_dir / "sobol" / "indices.parquet")]
    return runs.finish_run(
        manifest,
        succeeded=True,
        whole_study=True,
        jobs=[{"rule": "tables", "name": "tables", "outputs": outputs}],
    )


def test_tyre_models_are_kept_apart(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # manifests name their folders relative to the working directory
    results = Path("results")
    a = _synthetic_study(results, "a", 1.0, tmp_path)
    _synthetic_study(results, "b", 2.0, tmp_path)
    assert a["status"] == "complete" and set(a["outputs"]) == {"metrics.parquet", "sobol/indices.parquet"}
    assert a["headline"]["worst"]["linear"]["peak_body_acc"] == 2.0
    assert a["headline"]["worst"]["liftoff"]["peak_body_acc"] == 4.0
    assert a["headline"]["worst"]["liftoff"]["min_tire_force"] == 4 * 3.0  # min over speeds
    top = {(t["speed_kmh"], t["tire"]): t["parameter"] for t in a["top_indices"]}
    assert top == {
        (10, "linear"): "m_u",
        (40, "linear"): "m_u",
        (10, "liftoff"): "k_s",
        (40, "liftoff"): "k_s",
    }

    registry = runs.build_registry(results).set_index("study")
    assert registry.loc["a", "headline_tire"] == "linear"
    assert registry.loc["a", "peak_body_acc"] == 2.0 and registry.loc["a", "peak_body_acc_liftoff"] == 4.0
    assert registry.loc["b", "top_st_peak_body_acc_liftoff"] == "k_s"
    runs.write_registry(results)
    assert read_units(results / "runs.parquet")["peak_body_acc_liftoff"] == "m/s^2"

    comparison = runs.compare_runs("a", "b", results)
    assert [key for key, _, _ in comparison.config] == ["study"]
    assert len(comparison.metrics) == 4 * len(METRIC_NAMES) and list(
        dict.fromkeys(comparison.metrics["tire"])
    ) == [
        "linear",
        "liftoff",
    ]
    row = comparison.metrics.set_index(["speed_kmh", "tire", "metric"]).loc[
        (40.0, "liftoff", "peak_body_acc")
    ]
    assert (row["A"], row["B"], row["B - A"]) == (4.0, 8.0, 4.0)
    assert len(comparison.indices) == 4 * 5
    np.testing.assert_allclose(comparison.indices["ST_B"], 2 * comparison.indices["ST_A"])
    figure = runs.comparison_figure(comparison, tmp_path / "st.png", dpi=40)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- manifests -------------------------------------------------------------------------------


def test_manifest_records_the_run(project, second):
    m = second
    assert m["format"] == runs.MANIFEST_FORMAT and m["status"] == "complete" and m["study"] == "micro"
    assert m["started"] < m["finished"] and m["wall_time_s"] > 0
    # the resolved config: the file's keys plus the schema's defaults
    assert m["config"]["sobol"]["seed"] == 7 and m["config"]["sobol"]["bootstrap_seed"] == 8608
    assert m["config"]["road"]["bumps"][1]["height"] == 0.10
    assert m["config_sha256"] == runs.config_sha256(m["config"])
    vehicle = project / MICRO["vehicle"]
    assert m["vehicle"]["sha256"] == _sha256(vehicle)
    assert m["vehicle"]["data"] == yaml.safe_load(vehicle.read_text())
    assert {p["path"] for p in m["configfiles"]} == {"micro.yaml", "config/config.yaml"}
    for name in ("python", "qvm", "numpy", "scipy", "SALib", "pandas", "pyarrow", "snakemake", "numba"):
        assert m["versions"][name], name
    assert {"git_commit", "git_dirty", "qvm_source_sha256", "workflow_sha256"} <= set(m["code"])
    assert m["host"]["hostname"] and m["host"]["pid"] > 0
    assert m["sampling"]["seed"] == 7 and m["sampling"]["samples_per_speed"] == 16 * 12
    from qvm.sensitivity.sobol import sobol_indices

    assert _resolve(m["sampling"]["analyzer"]["function"]) is sobol_indices  # what ran, not SALib's analyze
    assert m["invocation"]["targets"] == ["all"]
    # every stage has a wall time; the benchmarked ones also CPU time and memory
    rules = {stage["rule"] for stage in m["stages"].values()}
    assert REFERENCE_DEPENDENTS | SOBOL_STAGE <= rules
    assert all(stage["wall_time_s"] > 0 and stage["ran_in_this_run"] for stage in m["stages"].values())
    (chunk,) = [stage for stage in m["stages"].values() if stage["rule"] == "sobol_chunk"]
    assert chunk["cpu_time_s"] > 0 and chunk["source"].startswith("benchmark")
    # headline metrics and indices
    (row,) = m["headline"]["reference"]
    assert row["speed_kmh"] == 40 and row["peak_body_acc"] > 0 and row["min_tire_force"] < 0
    assert len(m["indices"]) == 7 * 5 and len(m["top_indices"]) == 7  # 7 Sobol metrics, 5 parameters
    assert all(t["parameter"] == t["ranking"][0] for t in m["top_indices"])


def test_manifest_lists_every_output_with_its_hash_and_size(project, second):
    study_dir = project / "results" / "micro"
    assert set(LAYOUT) <= set(second["outputs"])
    assert second["intermediates"] and all(p.startswith("parts/") for p in second["intermediates"])
    for rel, rec in {**second["outputs"], **second["intermediates"]}.items():
        path = study_dir / rel
        st = path.stat()
        assert rec == {
            "sha256": _sha256(path),
            "size": st.st_size,
            "mtime_ns": st.st_mtime_ns,
            "ctime_ns": st.st_ctime_ns,
            "written_by": second["run_id"],  # every file written by this run, the study's first
        }, rel
    written = {
        p.relative_to(study_dir).as_posix()
        for p in study_dir.rglob("*")
        if p.is_file() and p.relative_to(study_dir).parts[0] not in ("benchmarks", "runs", "run.json")
    }
    assert written == set(second["outputs"]) | set(second["intermediates"])
    history = _manifest(study_dir / "runs" / f"{second['run_id']}.json")
    assert history == second


def test_same_config_twice_gives_the_same_data_and_manifests_differing_only_in_times(project, first, second):
    parquet = [rel for rel in {**second["outputs"], **second["intermediates"]} if rel.endswith(".parquet")]
    assert len(parquet) >= 10
    for rel in parquet:
        a = pq.read_table(project / "first_micro" / rel)
        b = pq.read_table(project / "results" / "micro" / rel)
        assert a.equals(b, check_metadata=True), rel
    assert first["run_id"] != second["run_id"] and first["host"]["workdir"] != second["host"]["workdir"]
    timing = set(runs.STAGE_TIMING_KEYS)
    for key, _, _ in runs.flat_differences(first, second):
        top, last = key.split(".")[0], key.rsplit(".", 1)[-1]
        files = top in ("outputs", "intermediates") and last in integrity.FILE_VOLATILE_KEYS
        assert top in runs.VOLATILE_KEYS or (top == "stages" and last in timing) or files, key
    assert runs.stable_view(first) == runs.stable_view(second)


# --- registry, comparison, verification ------------------------------------------------------


def test_registry_lists_the_two_studies_and_writes_parquet(project, capsys):
    results = project / "results"
    assert main(["runs", "--results", str(results)]) == 0
    out = capsys.readouterr().out
    assert "micro_car" in out and "passenger_car" in out and "lajqi2012" in out
    registry = read_table(results / "runs.parquet")
    assert sorted(registry["study"]) == ["micro", "micro_car"]
    assert set(registry["status"]) == {"complete"} and set(registry["outputs"]) == {"ok"}
    assert registry["config_sha256"].nunique() == 2
    car = registry.set_index("study").loc["micro_car"]
    assert car["vehicle"] == "passenger_car" and car["peak_body_acc"] > 0
    assert read_units(results / "runs.parquet")["peak_body_acc"] == "m/s^2"


def test_compare_reports_exactly_the_keys_that_differ(project, capsys, tmp_path):
    results = project / "results"
    comparison = runs.compare_runs("micro", "micro_car", results)
    assert comparison.config == [
        ("study", "micro", "micro_car"),
        ("vehicle", "config/vehicles/lajqi2012.yaml", "config/vehicles/passenger_car.yaml"),
    ]
    paper, car = (
        yaml.safe_load((project / f"config/vehicles/{v}.yaml").read_text())
        for v in ("lajqi2012", "passenger_car")
    )
    expected = {"sha256"} | {key for key, _, _ in runs.flat_differences(paper, car)}
    assert {key for key, _, _ in comparison.vehicle} == expected
    assert {"parameters.k_s", "ranges.k_s", "name"} <= expected
    assert comparison.versions == [] and comparison.sampling == []
    assert len(comparison.metrics) == len(METRIC_NAMES) and comparison.metrics[["A", "B"]].notna().all().all()
    assert len(comparison.indices) == 7 * 5  # the default config's sobol.metrics x 5 parameters
    assert np.allclose(
        comparison.indices["B - A"], comparison.indices["ST_B"] - comparison.indices["ST_A"], equal_nan=True
    )
    same = runs.compare_runs("micro", "micro", results)
    assert same.config == same.vehicle == same.versions == [] and not same.outputs["different"]

    figure = tmp_path / "compare.png"
    assert (
        main(["runs", "compare", "micro", "micro_car", "--results", str(results), "--figure", str(figure)])
        == 0
    )
    out = capsys.readouterr().out
    assert "config (2 differ)" in out and "parameters.k_s" in out and "total Sobol indices ST" in out
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_verify_detects_a_tampered_output_and_a_stray_file(project, tmp_path, capsys):
    results = tmp_path / "results"
    shutil.copytree(project / "results", results)  # keeps modification times
    assert runs.verify_run("micro", results).ok
    indices_path = results / "micro" / "sobol" / "indices.parquet"
    indices = read_table(indices_path)
    indices.loc[0, "ST"] += 0.01
    write_table(indices, indices_path)
    series = results / "micro" / "sobol" / "timeseries" / "speed_kmh=40" / "tire=linear"
    shutil.copy(series / "part-0000.parquet", series / "part-0009.parquet")  # e.g. an old chunking's
    check = runs.verify_run("micro", results)
    assert check.changed == ["sobol/indices.parquet"] and check.missing == []
    assert check.untracked == ["sobol/timeseries/speed_kmh=40/tire=linear/part-0009.parquet"]
    assert main(["runs", "verify", "micro", "--results", str(results)]) == 1
    assert "changed" in capsys.readouterr().out
    registry = runs.build_registry(results).set_index("study")
    assert registry.loc["micro", "outputs"] == "1 changed" and registry.loc["micro_car", "outputs"] == "ok"
    assert main(["runs", "verify", "micro_car", "--results", str(results)]) == 0


def test_unknown_run_is_refused_with_the_known_ones(project, capsys):
    assert main(["runs", "verify", "nope", "--results", str(project / "results")]) == 2
    err = capsys.readouterr().err
    assert "no run 'nope'" in err and "micro_car" in err


# --- rerun triggers and chunking -------------------------------------------------------------


@pytest.fixture(scope="module")
def scratch(project, tmp_path_factory):
    """A copy of the finished project (results, Snakemake metadata, modification times)."""
    dest = tmp_path_factory.mktemp("scratch") / "project"
    shutil.copytree(project, dest, symlinks=True)
    return dest


def test_figure_option_reruns_only_figures(scratch):
    (scratch / "dpi.yaml").write_text("figures: {dpi: 51}\n")
    planned = _planned(scratch, configfiles=("micro.yaml", "dpi.yaml"))
    assert FIGURE_RULES <= set(planned)
    outputs = [f for files in planned.values() for f in files]
    assert outputs and all(f.startswith("results/micro/figures/") and f.endswith(".png") for f in outputs)


def test_seed_reruns_the_sobol_stage_and_nothing_before_it(scratch):
    (scratch / "seed.yaml").write_text("sobol: {seed: 8}\n")
    planned = set(_planned(scratch, configfiles=("micro.yaml", "seed.yaml")))
    assert SOBOL_STAGE <= planned
    assert not planned & (REFERENCE_DEPENDENTS - {"summary"} - SOBOL_STAGE)  # the paper's stages


VEHICLE_EDITS = {
    "reference k_s": ("k_s: 55227", "k_s: 56000", REFERENCE_DEPENDENTS),
    "range of k_s": ("k_s: [35000, 120000]", "k_s: [34000, 120000]", RANGE_DEPENDENTS),
}


@pytest.fixture(scope="module")
def vehicle_plans(scratch):
    """What a dry run would execute after each edit of the vehicle file (restored after)."""
    path = scratch / MICRO["vehicle"]
    text, stat = path.read_text(), path.stat()
    plans = {}
    for edit, (old, new, _) in VEHICLE_EDITS.items():
        assert old in text
        try:
            path.write_text(text.replace(old, new))
            plans[edit] = _planned(scratch)
        finally:
            path.write_text(text)
            os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    return plans


@pytest.mark.parametrize("edit", list(VEHICLE_EDITS), ids=list(VEHICLE_EDITS))
def test_vehicle_edit_reruns_what_depends_on_it(vehicle_plans, edit):
    assert VEHICLE_EDITS[edit][2] <= set(vehicle_plans[edit])


@pytest.mark.parametrize("edit", list(VEHICLE_EDITS), ids=list(VEHICLE_EDITS))
def test_vehicle_edit_reruns_nothing_else(vehicle_plans, edit):
    assert set(vehicle_plans[edit]) == VEHICLE_EDITS[edit][2]


def _dataset(path):
    table = ds.dataset(path, format="parquet", partitioning="hive").to_table().to_pandas()
    return table.sort_values(["sample", "t"], ignore_index=True)


def test_chunk_size_changes_nothing_in_the_results(project, tmp_path):
    workdir = tmp_path / "chunked"
    shutil.copytree(project, workdir, symlinks=True)  # only the Sobol stage is out of date
    (workdir / "chunk.yaml").write_text("sobol: {chunk_size: 100}\n")  # 192 samples: 100 + 92
    tables = ["results/micro/sobol/indices.parquet", "results/micro/sobol/indices_s2.parquet"]
    _ok(_snakemake(workdir, "-j2", *tables, configfiles=("micro.yaml", "chunk.yaml")))
    m = _manifest(workdir / "results" / "micro" / "run.json")
    assert m["status"] == "partial" and m["sampling"]["chunks_per_speed"] == 2  # tables only, no figures
    planned = set(m["invocation"]["jobs_planned"])
    assert {"sobol_samples", "sobol_chunk", "sobol_indices"} <= planned
    assert not planned & (REFERENCE_DEPENDENTS | FIGURE_RULES)
    base, chunked = project / "results" / "micro", workdir / "results" / "micro"
    for rel in (
        "sobol/samples.parquet",
        "sobol/metrics.parquet",
        "sobol/indices.parquet",
        "sobol/indices_s2.parquet",
    ):
        assert pq.read_table(base / rel).equals(pq.read_table(chunked / rel), check_metadata=True), rel
    assert _dataset(base / "sobol/timeseries").equals(_dataset(chunked / "sobol/timeseries"))
    before = _manifest(project / "results" / "micro" / "run.json")["run_id"]  # in the copy's history
    comparison = runs.compare_runs(before, "micro", workdir / "results")
    assert comparison.config == [("sobol.chunk_size", 100000, 100)]
    assert all(
        p.startswith("sobol/timeseries/")
        for p in comparison.outputs["different"] + comparison.outputs["only_b"]
    )
    assert comparison.outputs["only_b"] == ["sobol/timeseries/speed_kmh=40/tire=linear/part-0001.parquet"]
    assert (comparison.indices["B - A"].fillna(0) == 0).all()
    check = runs.verify_run("micro", workdir / "results")  # a partial run answers for its own files
    assert check.ok and check.checked == len(m["outputs"]) + len(m["intermediates"])


# --- failed and interrupted runs -------------------------------------------------------------


def test_failed_run_is_recorded_as_failed(tmp_path):
    workdir = _copy_project(tmp_path / "failing")
    for script in ("paper", "sobol_samples"):
        (workdir / "workflow" / "scripts" / f"{script}.py").write_text(
            "raise RuntimeError('broken on purpose by test_tracking')\n"
        )
    run = _snakemake(workdir, "-j2", "--config", "study=failing")
    assert run.returncode != 0
    m = _manifest(workdir / "results" / "failing" / "run.json")
    assert m["status"] == "failed" and m["finished"] and m["headline"] is None
    assert _manifest(workdir / "results" / "failing" / "runs" / f"{m['run_id']}.json")["status"] == "failed"
    (row,) = runs.build_registry(workdir / "results").itertuples()
    assert row.status == "failed"


def test_killed_run_stays_running_and_shows_as_interrupted(tmp_path):
    workdir = _copy_project(tmp_path / "killed")
    manifest = workdir / "results" / "killed" / "run.json"
    proc = subprocess.Popen(
        [SNAKEMAKE, "-j1", "--configfile", "micro.yaml", "--config", "study=killed"],
        cwd=workdir,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120
        while not manifest.is_file() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.1)
        assert manifest.is_file(), "the run never wrote its starting manifest"
        assert runs.effective_status(_manifest(manifest)) == "running"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
    m = _manifest(manifest)
    assert m["status"] == "running" and m["finished"] is None and m["outputs"] == {}
    (row,) = runs.build_registry(workdir / "results").itertuples()
    assert row.status == "interrupted"
    with pytest.raises(runs.RunError, match="interrupted"):
        runs.verify_run("killed", workdir / "results")


# --- progress of long batches (qvm.runs.progress), on a fake clock -----------------------------


class _Clock:
    """time.monotonic that moves by ``step`` seconds at every reading."""

    def __init__(self, step):
        self.now, self.step = 0.0, step

    def monotonic(self):
        self.now += self.step
        return self.now - self.step


def test_progress_reports_runs_rate_and_time_left_at_its_interval(monkeypatch, capsys):
    from qvm.runs import progress

    monkeypatch.setattr(progress, "time", _Clock(4.0))  # started at 0 s; advance at 4, 8, 12 and 16 s
    bar = progress.Progress(400, "job", interval=10.0)
    for _ in range(4):
        bar.advance(100)
    bar.finish()  # at 20 s
    assert capsys.readouterr().err.splitlines() == [
        "job: 300/400 runs (75 %), 25 runs/s, 4 s left",  # 12 s: the first reading 10 s after the start
        "job: 400 runs done in 20 s (20 runs/s)",
    ]


def test_progress_prints_nothing_for_a_batch_shorter_than_its_interval(monkeypatch, capsys):
    from qvm.runs import progress

    monkeypatch.setattr(progress, "time", _Clock(1.0))
    bar = progress.Progress(5, "job", interval=10.0)
    for _ in range(5):
        bar.advance(1)
    bar.finish()
    assert capsys.readouterr().err == ""


def test_sobol_chunk_jobs_report_progress_in_their_log(tmp_path, monkeypatch, capsys):
    from qvm.runs import progress
    from qvm.stages import paper as study

    vehicle = ROOT / "config" / "vehicles" / "lajqi2012.yaml"
    study.make_sobol_samples(vehicle, {"n_base": 4, "second_order": False, "seed": 1}, tmp_path / "s.parquet")
    monkeypatch.setattr(study, "METRICS_BATCH_RUNS", 10)  # 28 runs: batches of 10, 10 and 8
    monkeypatch.setattr(progress, "time", _Clock(progress.PROGRESS_INTERVAL_S))  # a batch per interval
    road = {"length": 27.78, "bumps": [{"start": 1.0, "length": 1.39, "height": 0.05}]}
    simulation = {"dt": 0.001, "duration": 0.5}
    args = (vehicle, tmp_path / "s.parquet", road, 40, "linear", simulation, 0, 100, 0)
    study.run_sobol_chunk(*args, tmp_path / "m.parquet", tmp_path / "series.parquet")
    lines = capsys.readouterr().err.splitlines()
    assert [line.split(": ", 1)[1].split(" (")[0] for line in lines] == [
        "10/28 runs",
        "20/28 runs",
        "28/28 runs",
        "28 runs done in 40 s",
    ]
    assert lines[0].startswith("sobol chunk 0000, 40 km/h, linear tyre: ")
    # the batches split the work, not the numbers: the same code per run, in one call or three
    monkeypatch.setattr(study, "METRICS_BATCH_RUNS", 100)
    study.run_sobol_chunk(*args, tmp_path / "whole.parquet", tmp_path / "series2.parquet")
    pd.testing.assert_frame_equal(read_table(tmp_path / "m.parquet"), read_table(tmp_path / "whole.parquet"))
