"""The ``qvm`` command line: ``qvm simulate`` (table and ``--json``), ``qvm check``, and both
from a wheel installed outside the repository."""

import json
import os
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
import yaml
from packaging.requirements import Requirement

from qvm import schemas
from qvm.cli.common import check_speeds
from qvm.cli.main import build_parser, main
from qvm.measures.columns import METRIC_UNITS
from qvm.measures.outputs import METRIC_NAMES
from qvm.road import SineInTime, paper_road
from qvm.solve import simulate
from qvm.store import read_table, read_units
from qvm.vehicle.parameters import LAJQI2012

# docs/design.md, section 2, in order
DESIGN_COLUMNS = ["t", "z_r", "z_u", "z_s", "v_u", "v_s", "a_u", "a_s", "f_tire", "f_z", "travel"]
PRINTED_RTOL = 1e-5  # the table prints 6 significant digits


def _printed_metrics(stdout):
    """{speed label: {metric: value}} from the (first) table that `qvm simulate` prints."""
    lines = stdout.splitlines()
    header = lines.index(next(line for line in lines if line.strip().startswith("speed [km/h]")))
    names = lines[header].split()[2:]
    assert names == list(METRIC_NAMES)
    rows = {}
    for line in lines[header + 2 :]:
        if not line.strip():  # the end of the table
            break
        label, *values = line.split()
        rows[label] = dict(zip(names, map(float, values), strict=True))
    return rows


def _assert_printed(printed, result):
    for name in METRIC_NAMES:
        assert printed[name] == pytest.approx(result.metrics[name][0], rel=PRINTED_RTOL, abs=1e-12), name


def test_simulate_writes_the_design_columns_and_prints_metrics(tmp_path, capsys):
    out = tmp_path / "x.parquet"
    assert main(["simulate", "--speed", "20", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    frame = read_table(out)
    assert list(frame.columns) == DESIGN_COLUMNS
    assert len(frame) == 12001
    assert set(read_units(out)) == set(DESIGN_COLUMNS)
    expected = simulate(LAJQI2012, paper_road(), 20, dt=1e-3, duration=12.0)
    np.testing.assert_array_equal(frame["z_s"], expected.states[0, :, 1])
    np.testing.assert_array_equal(frame["t"], expected.timepts)
    printed = _printed_metrics(captured.out)
    assert list(printed) == ["20"]
    _assert_printed(printed["20"], expected)
    assert LAJQI2012.name in captured.out
    assert str(out) in captured.err


def test_simulate_without_out_prints_all_three_speeds(capsys):
    assert main(["simulate", "--duration", "6"]) == 0
    printed = _printed_metrics(capsys.readouterr().out)
    assert list(printed) == ["10", "20", "40"]
    for speed in (10, 20, 40):
        _assert_printed(printed[str(speed)], simulate(LAJQI2012, paper_road(), speed, duration=6.0))


def test_speed_placeholder_writes_one_file_per_speed(tmp_path, capsys):
    pattern = str(tmp_path / "v{speed}.parquet")
    assert main(["simulate", "--speed", "10", "40", "--duration", "2", "--out", pattern]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v10.parquet", "v40.parquet"]
    assert len(read_table(tmp_path / "v40.parquet")) == 2001


def test_bad_vehicle_file_exits_2_naming_the_file(vehicle_file, capsys):
    path = vehicle_file([("m_s: 295", "m_s: -295")])
    assert main(["simulate", "--vehicle", str(path), "--speed", "20"]) == 2
    captured = capsys.readouterr()
    assert str(path) in captured.err
    assert "parameters.m_s" in captured.err
    assert captured.out == ""


def test_vehicle_file_is_used(vehicle_file, capsys):
    path = vehicle_file([("m_s: 295", "m_s: 250"), ("name: test vehicle", "name: light body")])
    assert main(["simulate", "--vehicle", str(path), "--speed", "40", "--duration", "3"]) == 0
    out = capsys.readouterr().out
    assert "light body" in out
    expected = simulate(LAJQI2012.parameters.replace(m_s=250.0), paper_road(), 40, duration=3.0)
    _assert_printed(_printed_metrics(out)["40"], expected)


def test_sine_road(tmp_path, capsys):
    out = tmp_path / "sine.parquet"
    assert main(["simulate", "--sine", "0.1", "2", "--out", str(out)]) == 0
    frame = read_table(out)
    assert list(frame.columns) == DESIGN_COLUMNS
    assert len(frame) == 12001
    np.testing.assert_allclose(frame["z_r"], 0.1 * np.sin(2 * frame["t"]), rtol=0, atol=1e-15)
    expected = simulate(LAJQI2012, SineInTime(0.1, 2.0), duration=12.0)
    _assert_printed(_printed_metrics(capsys.readouterr().out)["-"], expected)


def test_road_file(tmp_path, data_dir, capsys):
    out = tmp_path / "step.parquet"
    assert (
        main(["simulate", "--road", str(data_dir / "step_road.csv"), "--speed", "10", "--out", str(out)]) == 0
    )
    frame = read_table(out)
    assert len(frame) == 36001  # a profile CSV runs to its end by default: 100 m at 10 km/h, 36 s
    distance = frame["t"].to_numpy() * 10 / 3.6
    np.testing.assert_allclose(
        frame["z_r"], np.interp(distance, [0, 1, 1.01, 100], [0, 0, 0.05, 0.05]), rtol=0, atol=1e-15
    )
    assert frame["z_s"].iloc[-1] == pytest.approx(0.05, abs=1e-9)  # settled on the step
    assert "10" in _printed_metrics(capsys.readouterr().out)


BAD_ARGUMENTS = {
    "several speeds, one file": (["--speed", "10", "20", "--out", "x.parquet"], "'{speed}' placeholder"),
    "zero speed": (["--speed", "0"], "--speed 0 km/h: 0.0 is less than or equal to the minimum of 0"),
    "speed above the workflow's limit": (["--speed", "500"], "--speed 500 km/h: 500.0 is greater than"),
    "speed not a number": (["--speed", "nan"], "--speed nan km/h: must be finite"),
    "negative dt": (["--speed", "20", "--dt", "-0.001"], "'dt' must be positive"),
    "duration off the grid": (["--speed", "20", "--duration", "1.0005"], "whole number of steps"),
    "unknown method": (["--speed", "20", "--method", "euler"], "unknown method 'euler'"),
    "missing road file": (["--speed", "20", "--road", "nowhere.csv"], "nowhere.csv: road file not found"),
}


@pytest.mark.parametrize(("arguments", "message"), list(BAD_ARGUMENTS.values()), ids=list(BAD_ARGUMENTS))
def test_bad_arguments_exit_2_with_the_reason(tmp_path, monkeypatch, capsys, arguments, message):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", *arguments]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith("qvm simulate: error:")
    assert message in captured.err
    assert list(tmp_path.iterdir()) == []


def test_speed_limits_are_the_config_schemas(capsys):
    """One set of limits: the bounds of a study's speeds_kmh bound --speed of every verb."""
    bounds = schemas.load("config")["properties"]["speeds_kmh"]["items"]
    assert check_speeds([bounds["maximum"]]) == [bounds["maximum"]]  # the limit itself is allowed
    above = bounds["maximum"] * 1.01
    for verb in (["simulate", "--duration", "1"], ["ride", "--road", "iso8608:C"]):
        assert main([*verb, "--speed", "20", f"{above:g}"]) == 2
        err = capsys.readouterr().err
        assert f"--speed {above:g} km/h" in err
        assert f"<= {bounds['maximum']:g} km/h" in err and "speeds_kmh" in err


def test_implausible_vehicle_warns_in_one_line(data_dir, capsys):
    path = data_dir / "bad" / "implausible" / "wheel_in_grams.yaml"
    assert main(["simulate", "--vehicle", str(path), "--speed", "20", "--duration", "1", "--json"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1
    assert err[0].startswith(f"qvm simulate: warning: {path}: 'parameters.m_u'")
    assert "grams" in err[0]


def test_road_and_sine_are_exclusive(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate", "--road", "x.csv", "--sine", "0.1", "2"])
    assert exit_info.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_the_workflow_and_table_jobs_import_without_numba():
    # the Snakefile imports these and so do the jobs that only read tables or draw figures, and
    # qvm check and qvm runs; numba and its start-up belong to the jobs that simulate
    code = (
        "import sys, qvm, qvm.study.config, qvm.stages.paper, qvm.store, qvm.runs, qvm.plots, qvm.sensitivity.sobol, qvm.cli.main;"
        "print('numba' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_json_prints_one_object_per_speed_with_every_metric(capsys):
    assert main(["simulate", "--speed", "10", "40", "--duration", "6", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert [row["speed_kmh"] for row in printed] == [10, 40]
    for row in printed:
        assert list(row) == ["speed_kmh", *METRIC_UNITS, "warnings"]
        assert row["warnings"] == []  # none on the paper's vehicle and road
        expected = simulate(LAJQI2012, paper_road(), row["speed_kmh"], dt=1e-3, duration=6.0)
        for name in METRIC_UNITS:
            # the same computation, and JSON writes a float's shortest repr, which reads back to
            # the same double: equal, not close
            assert row[name] == float(expected.metrics[name][0]), name


def test_simulate_defaults_are_the_schemas():
    args = build_parser().parse_args(["simulate"])
    assert args.dt == schemas.default("config", "simulation", "dt")
    assert args.duration is None  # the schema's duration, or to the end of a profile CSV:
    # test_a_profile_is_simulated_to_its_end_by_default (tests/test_cli_ride.py)
    assert args.tire == "linear"  # the paper's tyre
    assert (
        args.speed is None
    )  # then the schema's speeds_kmh: test_simulate_without_out_prints_all_three_speeds


# --- qvm check ------------------------------------------------------------------------------


def test_check_prints_the_config_with_the_schemas_defaults(repo_root, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # an empty folder: the vehicle is found from the config's folder up
    config = repo_root / ".test" / "config.yaml"
    assert main(["check", str(config)]) == 0
    captured = capsys.readouterr()
    resolved = yaml.safe_load(captured.out)
    written = yaml.safe_load(config.read_text())
    assert "tire_models" not in written and "bootstrap_seed" not in written["sobol"]
    assert resolved["tire_models"] == schemas.default("config", "tire_models")
    assert resolved["sobol"]["bootstrap_seed"] == 8608
    assert resolved["sobol"]["n_base"] == written["sobol"]["n_base"]
    assert resolved["vehicle"] == written["vehicle"]  # as the file wrote it
    assert str(repo_root / written["vehicle"]) in captured.out.splitlines()[0]
    assert captured.err == ""
    assert list(tmp_path.iterdir()) == []


def test_check_finds_the_vehicle_in_the_working_directory_first(repo_root, tmp_path, monkeypatch, capsys):
    local = tmp_path / "config" / "vehicles" / "lajqi2012.yaml"
    local.parent.mkdir(parents=True)
    local.write_text((repo_root / "config" / "vehicles" / "passenger_car.yaml").read_text())
    monkeypatch.chdir(tmp_path)
    assert main(["check", str(repo_root / "config" / "config.yaml")]) == 0
    assert "vehicle file config/vehicles/lajqi2012.yaml" in capsys.readouterr().out


def test_check_layers_several_files_as_snakemake_does(repo_root, tmp_path, monkeypatch, capsys):
    # a study file that only works on top of config/config.yaml (no vehicle of its own)
    study = tmp_path / "study.yaml"
    study.write_text("study: layered\nsobol: {n_base: 256}\n")
    monkeypatch.chdir(tmp_path)
    assert main(["check", str(study)]) == 2
    assert "'vehicle' is a required property" in capsys.readouterr().err
    assert main(["check", str(repo_root / "config" / "config.yaml"), str(study)]) == 0
    resolved = yaml.safe_load(capsys.readouterr().out)
    assert resolved["study"] == "layered"
    assert resolved["sobol"]["n_base"] == 256  # the later file wins, key by key
    assert resolved["sobol"]["seed"] == 20120901  # a key the later file does not name stays
    assert resolved["vehicle"] == "config/vehicles/lajqi2012.yaml"


CHECK_REFUSES = {
    "bad study name": ("study: ../x\nvehicle: {vehicle}\n", ["key 'study'", "'../x' does not match"]),
    "bad vehicle": (
        "study: x\nvehicle: {bad}\n",
        ["key 'vehicle'", "negative_mass.yaml", "'parameters.m_s' must be > 0", "in kg", "-295"],
    ),
    "vehicle not found": (
        "study: x\nvehicle: config/vehicles/none.yaml\n",
        ["key 'vehicle'", "config/vehicles/none.yaml: vehicle file not found", "its parents"],
    ),
    "bad dt": ("study: x\nvehicle: {vehicle}\nsimulation: {{dt: .nan}}\n", ["'simulation.dt' = nan"]),
}


@pytest.mark.parametrize(("text", "parts"), list(CHECK_REFUSES.values()), ids=list(CHECK_REFUSES))
def test_check_refuses_naming_the_file_and_key(
    repo_root, data_dir, tmp_path, monkeypatch, capsys, text, parts
):
    monkeypatch.chdir(tmp_path)
    config = tmp_path / "study.yaml"
    vehicle = repo_root / "config" / "vehicles" / "lajqi2012.yaml"
    config.write_text(text.format(vehicle=vehicle, bad=data_dir / "bad" / "vehicle" / "negative_mass.yaml"))
    assert main(["check", str(config)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(f"qvm check: error: {config}: ")
    assert "Traceback" not in captured.err
    for part in parts:
        assert part in captured.err


# --- from a wheel, outside the repository ---------------------------------------------------


def _build_wheel(repo_root, out):
    """Build the wheel offline with the installed setuptools if it meets pyproject's build
    requirement, else in pip's isolated build environment (which downloads setuptools)."""
    requires = tomllib.loads((repo_root / "pyproject.toml").read_text())["build-system"]["requires"]
    offline = all(Requirement(r).specifier.contains(metadata.version(Requirement(r).name)) for r in requires)
    isolation = ["--no-build-isolation"] if offline else []
    command = [
        sys.executable,
        "-m",
        "pip",
        "wheel",
        "-q",
        "--no-deps",
        *isolation,
        "-w",
        str(out),
        str(repo_root),
    ]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=600)
    unreachable = ("Could not find a version", "No matching distribution", "NewConnectionError")
    if proc.returncode != 0 and not offline and any(text in proc.stderr for text in unreachable):
        pytest.skip(f"{requires} is needed to build the wheel and could not be fetched: {proc.stderr[-500:]}")
    assert proc.returncode == 0, proc.stderr
    return next(out.glob("qvm-*.whl"))


@pytest.mark.slow
def test_check_and_json_from_an_installed_wheel(repo_root, tmp_path):
    wheel = _build_wheel(repo_root, tmp_path / "dist")
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
        check=True,
        timeout=600,
    )
    empty = tmp_path / "empty"
    empty.mkdir()
    env = {**os.environ, "PYTHONPATH": str(target)}

    def run(*argv):
        code = f"import sys, qvm; from qvm.cli.main import main; print(qvm.__file__, file=sys.stderr); sys.exit(main({list(argv)!r}))"
        return subprocess.run(
            [sys.executable, "-c", code], cwd=empty, env=env, capture_output=True, text=True
        )

    check = run("check", str(repo_root / "config" / "config.yaml"))
    assert check.returncode == 0, check.stderr
    assert Path(check.stderr.splitlines()[0]).is_relative_to(target)  # not the checkout's qvm
    assert (target / "qvm" / "schemas" / "config.schema.yaml").is_file()
    assert (target / "qvm" / "schemas" / "vehicle.schema.yaml").is_file()
    assert yaml.safe_load(check.stdout)["study"] == "lajqi2012"
    vehicle = repo_root / "config" / "vehicles" / "lajqi2012.yaml"
    (empty / "bad.yaml").write_text(f"study: ../x\nvehicle: {vehicle}\n")
    bad = run("check", "bad.yaml")
    assert bad.returncode == 2 and "key 'study'" in bad.stderr and "Traceback" not in bad.stderr
    simulated = run("simulate", "--speed", "10", "--json")
    assert simulated.returncode == 0, simulated.stderr
    assert list(json.loads(simulated.stdout)[0]) == ["speed_kmh", *METRIC_UNITS, "warnings"]
    assert list(empty.iterdir()) == [empty / "bad.yaml"]


def test_simulate_reports_progress_over_many_speeds(monkeypatch, capsys):
    # a fake clock that moves 11 s on every reading: each speed is a progress line's worth of time
    clock = iter(range(0, 10_000, 11))
    monkeypatch.setattr("qvm.runs.progress.time.monotonic", lambda: float(next(clock)))
    assert main(["simulate", "--speed", "10", "20", "--json"]) == 0
    captured = capsys.readouterr()
    assert len(json.loads(captured.out)) == 2  # stdout stays the JSON alone
    lines = [line for line in captured.err.splitlines() if line.startswith("qvm simulate: ")]
    assert lines[0].startswith("qvm simulate: 1/2 runs (50 %)")
    assert lines[-1].startswith("qvm simulate: 2 runs done in ")


def test_simulate_prints_no_progress_for_a_short_batch(capsys):
    assert main(["simulate", "--speed", "10", "20", "--json"]) == 0
    assert "runs (" not in capsys.readouterr().err


def test_check_applies_the_ride_stage_rules(repo_root, tmp_path, monkeypatch, capsys):
    # the cross-key rules of the ride key run in qvm check as in the workflow (qvm.study.config.check_study)
    study = tmp_path / "ride.yaml"
    study.write_text("study: ride\nride: {classes: [C], n_base: 100}\n")
    monkeypatch.chdir(tmp_path)
    assert main(["check", str(repo_root / "config" / "config.yaml"), str(study)]) == 2
    assert "key 'ride.n_base' = 100 must be a power of two" in capsys.readouterr().err


def test_a_reader_that_leaves_early_is_not_an_error(repo_root):
    # `qvm check ... | head -1`: the reader has gone when qvm writes; a pipe whose read end is
    # already closed makes that certain. No "Broken pipe" error, no traceback, exit 0.
    script = f"import sys; from qvm.cli.main import main; sys.exit(main(['check', {str(repo_root / 'config' / 'config.yaml')!r}]))"
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        done = subprocess.run(
            [sys.executable, "-c", script], stdout=write_end, stderr=subprocess.PIPE, text=True, timeout=60
        )
    finally:
        os.close(write_end)
    assert done.stderr == ""
    assert done.returncode == 0


def test_json_lists_the_warnings_of_each_run(repo_root, capsys):
    # a unit slip applies to every run; leaving a measured road, to the run that does
    vehicle = repo_root / "tests" / "data" / "bad" / "implausible" / "spring_in_kN_per_m.yaml"
    road = repo_root / "tests" / "data" / "step_road.csv"  # 100 m
    argv = ["simulate", "--vehicle", str(vehicle), "--road", str(road), "--speed", "20", "40"]
    assert main([*argv, "--duration", "12", "--json"]) == 0
    captured = capsys.readouterr()
    slow, fast = json.loads(captured.out)
    assert len(slow["warnings"]) == 1 and "looks like kN/m" in slow["warnings"][0]
    assert fast["warnings"][0] == slow["warnings"][0]
    assert len(fast["warnings"]) == 2 and "the run leaves the road after 100 m" in fast["warnings"][1]
    assert captured.err.count("qvm simulate: warning:") == 2  # and on stderr, as before


def test_check_layers_config_overrides_as_snakemake_does(repo_root, monkeypatch, capsys):
    monkeypatch.chdir(repo_root)
    files = ["config/config.yaml", "config/studies/passenger_car.yaml"]
    argv = ["check", *files, "--config", "study=x", "speeds_kmh=[20,40]", "simulation={dt: 0.0005}"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    resolved = yaml.safe_load(captured.out)
    assert captured.out.startswith(f"# {', '.join(files)}, --config: valid")
    assert resolved["study"] == "x" and resolved["speeds_kmh"] == [20, 40]  # typed as the workflow types them
    assert resolved["simulation"]["dt"] == 0.0005
    assert resolved["simulation"]["duration"] == 12.0  # a mapping override merges key by key
    assert resolved["vehicle"] == "config/vehicles/passenger_car.yaml"
    # a bad override is named as --config, as the workflow names it
    assert main(["check", "config/config.yaml", "--config", "simulation={dt: nan}"]) == 2
    assert capsys.readouterr().err.startswith("qvm check: error: --config: key 'simulation.dt' = nan")


def test_check_warns_that_a_second_config_flag_replaces_the_first(repo_root, monkeypatch, capsys):
    monkeypatch.chdir(repo_root)
    assert main(["check", "config/config.yaml", "--config", "study=a", "--config", "study=b"]) == 0
    captured = capsys.readouterr()
    assert (
        "qvm check: warning: --config given 2 times: Snakemake keeps only the last (study=b)" in captured.err
    )
    assert yaml.safe_load(captured.out)["study"] == "b"


def test_check_refuses_what_the_workflow_refuses_about_earlier_results(
    repo_root, tmp_path, monkeypatch, capsys
):
    # the baseline guard of qvm.stages.checks.resolve runs in qvm check too
    monkeypatch.chdir(repo_root)
    results = tmp_path / "results"
    (results / "lajqi2012").mkdir(parents=True)
    other = repo_root / "config" / "vehicles" / "passenger_car.yaml"
    from qvm.runs.manifest import READABLE_FORMATS

    manifest = {"format": READABLE_FORMATS[-1], "vehicle": {"path": str(other), "sha256": "0" * 64}}
    (results / "lajqi2012" / "run.json").write_text(json.dumps(manifest))
    assert main(["check", "config/config.yaml", "--results", str(results)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(
        "qvm check: error: config/config.yaml: key 'vehicle' = config/vehicles/lajqi2012.yaml"
    )
    assert "were made with another vehicle" in err and "replace_results=true" in err
    assert (
        main(["check", "config/config.yaml", "--results", str(results), "--config", "replace_results=true"])
        == 0
    )
