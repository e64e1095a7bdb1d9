"""The ``qvm`` command line: ``qvm simulate``."""

import numpy as np
import pytest

from qvm.cli import main
from qvm.outputs import METRIC_NAMES
from qvm.parameters import LAJQI2012
from qvm.road import SineInTime, paper_road
from qvm.solve import simulate
from qvm.store import read_table, read_units

# DESIGN.md section 2, in order
DESIGN_COLUMNS = ["t", "z_r", "z_u", "z_s", "v_u", "v_s", "a_u", "a_s", "f_tire", "f_z", "travel"]
PRINTED_RTOL = 1e-5  # the table prints 6 significant digits


def _printed_metrics(stdout):
    """{speed label: {metric: value}} from the table that `qvm simulate` prints."""
    lines = [line for line in stdout.splitlines() if line.strip()]
    header = lines.index(next(line for line in lines if line.strip().startswith("speed [km/h]")))
    names = lines[header].split()[2:]
    assert names == list(METRIC_NAMES)
    rows = {}
    for line in lines[header + 2 :]:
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
    assert len(frame) == 12001
    distance = frame["t"].to_numpy() * 10 / 3.6
    np.testing.assert_allclose(
        frame["z_r"], np.interp(distance, [0, 1, 1.01, 100], [0, 0, 0.05, 0.05]), rtol=0, atol=1e-15
    )
    assert frame["z_s"].iloc[-1] == pytest.approx(0.05, abs=1e-9)  # settled on the step
    assert "10" in _printed_metrics(capsys.readouterr().out)


BAD_ARGUMENTS = {
    "several speeds, one file": (["--speed", "10", "20", "--out", "x.parquet"], "'{speed}' placeholder"),
    "zero speed": (["--speed", "0"], "--speed must be positive"),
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


def test_road_and_sine_are_exclusive(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate", "--road", "x.csv", "--sine", "0.1", "2"])
    assert exit_info.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_the_workflow_and_table_jobs_import_without_numba():
    # the Snakefile imports these and so do the jobs that only read tables or draw figures;
    # numba and its start-up belong to the jobs that simulate
    import subprocess
    import sys

    code = (
        "import sys, qvm, qvm.config, qvm.study, qvm.store, qvm.tracking, qvm.plots, qvm.sensitivity;"
        "print('numba' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
