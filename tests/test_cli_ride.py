"""The ride verbs of the command line: ``qvm simulate`` on ISO 8608 roads and profile CSVs (with
the ride measures), ``qvm ride`` (spectral), ``qvm iri``, and what they refuse or warn about."""

import json
import re
import types

import numpy as np
import pytest

import qvm.solve
from qvm.cli.main import main
from qvm.measures.columns import METRIC_UNITS
from qvm.measures.columns import RIDE_METRIC_UNITS as RIDE_UNITS
from qvm.measures.comfort import comfort_label, comfort_metrics, rms
from qvm.measures.iri import iri
from qvm.measures.spectral import STATIONARY_METRICS, rms_sampling_error, settling_time, stationary_rms
from qvm.road import ISO8608Road, ISO8608Spectrum, SampledProfile, paper_road
from qvm.solve import simulate
from qvm.store import read_table
from qvm.vehicle.model import GRAVITY
from qvm.vehicle.parameters import LAJQI2012

ISO_C = ["--road", "iso8608:C", "--road-length", "4000", "--seed", "7"]
PRINTED_RTOL = 1e-5  # tables print 6 significant digits
# a sample RMS lies within 3 standard deviations of its expectation but for 0.3 % of records
SIGMAS = 3.0


def _json(capsys, argv):
    assert main(argv) == 0
    captured = capsys.readouterr()
    return json.loads(captured.out), captured.err


def _iri_json(capsys, argv):
    """``qvm iri --json``'s segments, warnings and stderr."""
    printed, err = _json(capsys, argv)
    assert isinstance(printed, list) and all(
        set(row) == {"start", "end", "iri", "warnings"} for row in printed
    )
    notes = printed[0]["warnings"] if printed else []
    assert all(row["warnings"] == notes for row in printed)  # the profile's warnings, on every segment
    return [{k: row[k] for k in ("start", "end", "iri")} for row in printed], notes, err


def _table(stdout, first_label):
    """Rows of the first table under the header starting with ``first_label``: lists of cells."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith(first_label))
    header = lines[start].replace(first_label, "").split()
    rows = []
    for line in lines[start + 2 :]:
        if not line.strip():
            break
        rows.append(line.split(maxsplit=len(header)))
    return header, rows


# --- qvm simulate on a generated road ---------------------------------------------------------


def test_simulate_iso8608_prints_every_metric_and_the_ride_measures(capsys):
    rows, _ = _json(capsys, ["simulate", *ISO_C, "--speed", "72", "--duration", "20", "--json"])
    assert len(rows) == 1
    row = rows[0]
    assert list(row) == ["speed_kmh", *METRIC_UNITS, "settling_time", *RIDE_UNITS, "warnings"]
    road = ISO8608Road("C", length=4000.0, seed=7)
    settle = float(settling_time(LAJQI2012.parameters)[0])
    assert row["settling_time"] == settle
    # the same computation as the command's (solver loop, same settle): JSON round-trips a double
    result = simulate(LAJQI2012, road, 72, duration=20.0, comfort=True, settle=settle)
    for name in [*METRIC_UNITS, *RIDE_UNITS]:
        assert row[name] == float(result.metrics[name][0]), name
    # and the post-hoc functions on the full-rate channels of the same run: the loop's a_s differs
    # by a rounding, which the Wk recursion may amplify to ~1e-12 (rtol 1e-10 leaves room)
    channels = simulate(LAJQI2012, road, 72, duration=20.0).channels()
    for name, value in comfort_metrics(channels["a_s"], result.dt, settle).items():
        assert row[name] == pytest.approx(float(value[0]), rel=1e-10), name
    assert row["rms_tire_force"] == pytest.approx(
        float(rms(channels["f_tire"], result.dt, settle)[0]), rel=1e-10
    )
    assert row["rms_travel"] == pytest.approx(float(rms(channels["travel"], result.dt, settle)[0]), rel=1e-10)
    static = GRAVITY * (LAJQI2012.parameters.m_s + LAJQI2012.parameters.m_u)
    assert row["dlc"] == pytest.approx(row["rms_tire_force"] / static, rel=1e-12)  # one division


def test_settle_option_sets_the_dropped_start(capsys):
    rows, _ = _json(
        capsys, ["simulate", *ISO_C, "--speed", "72", "--duration", "20", "--settle", "8", "--json"]
    )
    result = simulate(LAJQI2012, ISO8608Road("C", length=4000.0, seed=7), 72, duration=20.0)
    expected = comfort_metrics(result.channels()["a_s"], result.dt, 8.0)
    default = comfort_metrics(
        result.channels()["a_s"], result.dt, float(settling_time(LAJQI2012.parameters)[0])
    )
    assert rows[0]["settling_time"] == 8.0
    # a_w is a stationary measure: it starts at the settle given (VDV is a dose over the whole run)
    assert rows[0]["rms_weighted_body_acc"] == pytest.approx(
        float(expected["rms_weighted_body_acc"][0]), rel=1e-10
    )
    assert rows[0]["rms_weighted_body_acc"] != pytest.approx(
        float(default["rms_weighted_body_acc"][0]), rel=1e-6
    )


def test_time_domain_agrees_with_the_spectral_route_within_its_sampling_error(capsys):
    """Class C at 72 km/h: 190 s of a 4000 m road against qvm ride, within 3 sigma of a record."""
    duration = 190.0
    (simulated,), _ = _json(
        capsys, ["simulate", *ISO_C, "--speed", "72", "--duration", f"{duration:g}", "--json"]
    )
    (spectral,), _ = _json(capsys, ["ride", "--road", "iso8608:C", "--speed", "72", "--json"])
    record = duration - simulated["settling_time"]
    sigma = rms_sampling_error(LAJQI2012.parameters, ISO8608Spectrum.of("C"), 72, record)
    for name in ("rms_weighted_body_acc", "rms_tire_force", "dlc", "rms_travel"):
        relative = simulated[name] / spectral[name] - 1
        assert abs(relative) < SIGMAS * sigma[name][0], (name, relative, sigma[name][0])


def test_duration_end_runs_to_the_end_of_the_road(capsys):
    rows, err = _json(
        capsys,
        [
            "simulate",
            "--road",
            "iso8608:B",
            "--road-length",
            "500",
            "--seed",
            "3",
            "--speed",
            "72",
            "--duration",
            "end",
            "--json",
        ],
    )
    assert "72 km/h to the road's end: 25 s" in err  # 500 m at 20 m/s
    result = simulate(LAJQI2012, ISO8608Road("B", length=500.0, seed=3), 72, duration=25.0)
    assert rows[0]["peak_body_acc"] == float(result.metrics["peak_body_acc"][0])


def test_duration_end_on_the_paper_road_stops_at_its_last_whole_step(capsys):
    rows, err = _json(capsys, ["simulate", "--speed", "10", "--duration", "end", "--json"])
    assert "10 km/h to the road's end: 10 s" in err  # 27.78 m at 10 km/h: 10.0008 s
    assert "rms_weighted_body_acc" not in rows[0]  # ride measures only with --comfort there
    result = simulate(LAJQI2012, paper_road(), 10, duration=10.0)
    assert rows[0]["max_travel"] == float(result.metrics["max_travel"][0])


def test_comfort_option_adds_the_ride_measures_to_a_table(capsys):
    assert main(["simulate", "--speed", "40", "--duration", "6", "--comfort"]) == 0
    out = capsys.readouterr().out
    assert "ride measures after the first 3.887 s" in out
    header, rows = _table(out.split("ride measures")[1], "speed [km/h]")
    assert header == list(RIDE_UNITS)
    result = simulate(LAJQI2012, paper_road(), 40, duration=6.0)
    settle = float(settling_time(LAJQI2012.parameters)[0])
    a_w = comfort_metrics(result.channels()["a_s"], result.dt, settle)["rms_weighted_body_acc"][0]
    assert float(rows[0][1]) == pytest.approx(a_w, rel=PRINTED_RTOL)


# --- profile CSVs -------------------------------------------------------------------------------


def _profile(tmp_path, distance, height, name="profile.csv"):
    path = tmp_path / name
    rows = "".join(f"{float(x)!r},{float(z)!r}\n" for x, z in zip(distance, height, strict=True))
    path.write_text("distance,height\n" + rows)
    return path


def test_offset_and_moving_average_options_reach_the_profile(tmp_path, capsys):
    x = 5.0 + np.arange(401) * 0.05  # starts at 5 m
    path = _profile(tmp_path, x, 0.01 * np.sin(2 * np.pi * x / 3.0))
    assert main(["simulate", "--road", str(path), "--speed", "20"]) == 2
    assert "must start at 0 m" in capsys.readouterr().err
    out = tmp_path / "x.parquet"
    argv = ["simulate", "--road", str(path), "--speed", "20", "--duration", "3", "--out", str(out)]
    assert main([*argv, "--allow-offset", "--moving-average"]) == 0
    frame = read_table(out)
    expected = SampledProfile.from_csv(path, allow_offset=True, moving_average=True)
    np.testing.assert_allclose(
        frame["z_r"], expected.elevation(frame["t"].to_numpy(), 20), rtol=0, atol=1e-15
    )


def test_a_run_that_leaves_a_measured_road_warns(tmp_path, capsys):
    path = _profile(tmp_path, [0.0, 5.0, 10.0], [0.0, 0.01, 0.02])
    assert main(["simulate", "--road", str(path), "--speed", "30", "--duration", "12", "--json"]) == 0
    err = capsys.readouterr().err
    assert err.startswith(f"qvm simulate: warning: {path}: the run covers 100 m (12 s at 30 km/h)")
    assert "leaves the road after 10 m (t = 1.2 s)" in err and "the last height, 0.02 m, is held" in err
    assert main(["simulate", "--road", str(path), "--speed", "30", "--duration", "end", "--json"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_a_profile_is_simulated_to_its_end_by_default(tmp_path, capsys):
    """A 500 m profile at 30 km/h: 60 s by default, where the study default's 12 s covered 100 m."""
    x = np.arange(0.0, 500.001, 0.5)
    path = _profile(tmp_path, x, 0.005 * np.sin(2 * np.pi * x / 7.0))
    rows, err = _json(capsys, ["simulate", "--road", str(path), "--speed", "30", "--json"])
    assert "qvm simulate: 30 km/h over the whole profile (500 m): 60 s; --duration SECONDS for less" in err
    result = simulate(LAJQI2012, SampledProfile.from_csv(path), 30, duration=60.0)
    assert rows[0]["max_travel"] == float(result.metrics["max_travel"][0])
    # a shorter run, asked for, says how much of the profile it covers
    _, err = _json(capsys, ["simulate", "--road", str(path), "--speed", "30", "--duration", "12", "--json"])
    assert f"qvm simulate: 12 s at 30 km/h cover 100 m of the 500 m profile {path} (20 %)" in err
    assert "--duration end runs to its end" in err and "warning" not in err
    # the paper's bumps keep the study default (12 s): no line about the road's extent
    rows, err = _json(capsys, ["simulate", "--speed", "30", "--json"])
    assert "profile" not in err and "road's end" not in err


def test_the_first_simulation_says_it_compiles(monkeypatch, capsys):
    """A cold numba cache (mocked: no kernel compiles here) is announced once on stderr, naming
    qvm warm-up; a warm one says nothing."""
    import qvm.solve.warm

    calls = []

    def fake_simulate(spec, road, speed, **options):  # the solver itself would compile
        calls.append(speed)
        return types.SimpleNamespace(metrics={name: np.zeros(1) for name in METRIC_UNITS})

    monkeypatch.setattr(qvm.solve, "simulate", fake_simulate)
    monkeypatch.setattr(qvm.solve.warm, "cold_kernels", lambda *args, **kwargs: ["exact_kernel"])
    assert main(["simulate", "--speed", "20", "40", "--duration", "1", "--json"]) == 0
    err = capsys.readouterr().err
    assert err.count("compiling the solver (exact_kernel) with numba, once per installation") == 1
    assert "`qvm warm-up` compiles ahead of time" in err
    monkeypatch.setattr(qvm.solve.warm, "cold_kernels", lambda *args, **kwargs: [])
    assert main(["simulate", "--speed", "20", "--duration", "1", "--json"]) == 0
    assert "compiling" not in capsys.readouterr().err
    assert calls == [20, 40, 20]


def test_the_cache_probe_names_the_kernels_a_run_needs(monkeypatch):
    """cold_kernels asks the cache of the kernels of the resolved method (mocked cache state)."""
    import qvm.solve.warm as warm

    cached = set()
    monkeypatch.setattr(warm, "is_cached", lambda kernel: kernel.__name__ in cached)
    assert warm.cold_kernels(LAJQI2012) == ["exact_kernel"]
    assert warm.cold_kernels(LAJQI2012, "liftoff", keep_states=True) == ["exact_kernel", "fill_channels"]
    assert warm.cold_kernels(LAJQI2012, method="rk4") == ["_rk4_kernel"]
    assert warm.cold_kernels(LAJQI2012, method="DOP853") == []
    cached.update({"exact_kernel", "fill_channels"})
    assert warm.cold_kernels(LAJQI2012, keep_states=True) == []


def test_warm_up_compiles_through_the_warm_module(monkeypatch, capsys):
    import qvm.solve.warm

    monkeypatch.setattr(qvm.solve.warm, "warm", lambda: 12.3)  # the compile itself: make's step
    assert main(["warm-up"]) == 0
    err = capsys.readouterr().err
    assert "qvm warm-up: compiling the solver's kernels with numba" in err
    assert "qvm warm-up: the solver's kernels are ready (12 s)" in err


def test_heights_in_millimetres_warn(tmp_path, capsys):
    path = _profile(tmp_path, np.arange(0.0, 200.0, 0.5), 5.0 * np.sin(np.arange(400) / 7.0))
    for argv in (["simulate", "--speed", "20", "--duration", "5"], ["iri"]):
        assert main([*argv, "--road", str(path), "--json"]) == 0
        err = capsys.readouterr().err
        assert f"qvm {argv[0]}: warning: {path}: the profile's roughness (RMS height about its 10 m" in err
        assert "heights in millimetres?" in err


# --- qvm ride -----------------------------------------------------------------------------------


RIDE_CASES = {
    "class C": (["--road", "iso8608:C"], ISO8608Spectrum.of("C")),
    "G_d and band": (
        ["--road", "iso8608:1e-4", "--band", "0.05", "2", "--waviness", "2.5"],
        ISO8608Spectrum(1e-4, 2.5, (0.05, 2.0)),
    ),
}


@pytest.mark.parametrize(("arguments", "spectrum"), list(RIDE_CASES.values()), ids=list(RIDE_CASES))
def test_ride_json_is_stationary_rms(capsys, arguments, spectrum):
    rows, _ = _json(capsys, ["ride", *arguments, "--speed", "20", "72", "--json"])
    assert [row["speed_kmh"] for row in rows] == [20, 72]
    for row in rows:
        assert list(row) == ["speed_kmh", *STATIONARY_METRICS, "comfort_label", "warnings"]
        expected = stationary_rms(LAJQI2012.parameters, spectrum, row["speed_kmh"])
        for name in STATIONARY_METRICS:
            assert row[name] == float(expected[name][0]), name  # the same quadrature: equal
        assert row["comfort_label"] == comfort_label(row["rms_weighted_body_acc"])


def test_ride_table_prints_the_json_values(capsys):
    rows, _ = _json(capsys, ["ride", "--road", "iso8608:C", "--json"])
    assert [row["speed_kmh"] for row in rows] == [10, 20, 40]  # the schema's default speeds
    assert main(["ride", "--road", "iso8608:C"]) == 0
    header, printed = _table(capsys.readouterr().out, "speed [km/h]")
    assert header == [*STATIONARY_METRICS, "comfort_label"]
    for row, cells in zip(rows, printed, strict=True):
        assert float(cells[0]) == row["speed_kmh"]
        for name, cell in zip(STATIONARY_METRICS, cells[1:], strict=False):
            assert float(cell) == pytest.approx(row[name], rel=PRINTED_RTOL), name
        assert cells[-1] == row["comfort_label"]


def test_ride_of_a_vehicle_file(vehicle_file, capsys):
    path = vehicle_file([("m_s: 295", "m_s: 250")])
    (row,), _ = _json(
        capsys, ["ride", "--vehicle", str(path), "--road", "iso8608:B", "--speed", "40", "--json"]
    )
    expected = stationary_rms(LAJQI2012.parameters.replace(m_s=250.0), ISO8608Spectrum.of("B"), 40)
    assert row["dlc"] == float(expected["dlc"][0])


NONLINEAR = "suspension:\n  bump_stop: {gap: 0.06, stiffness: 2.0e+5}\n"


@pytest.mark.parametrize("case", ["nonlinear suspension", "lift-off tyre"])
def test_ride_refuses_what_is_not_the_linear_model(vehicle_file, capsys, case):
    argv = ["ride", "--road", "iso8608:C"]
    if case == "lift-off tyre":
        argv += ["--tire", "liftoff"]
    else:
        argv += ["--vehicle", str(vehicle_file([("source: tests\n", "source: tests\n" + NONLINEAR)]))]
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "the spectral route of qvm ride is for the linear model" in captured.err
    assert "use qvm simulate --road iso8608:" in captured.err


# --- qvm iri ------------------------------------------------------------------------------------


def test_iri_json_and_the_reference_profile(data_dir, capsys):
    path = data_dir / "iri" / "sine_5m.csv"
    known = float(re.search(r"IRI = .* = ([0-9.]+) m/km", path.read_text()).group(1))
    rows, notes, _ = _iri_json(capsys, ["iri", "--road", str(path), "--segment-length", "100", "--json"])
    assert rows == iri(SampledProfile.from_csv(path), 100.0).records() and notes == []
    assert [(row["start"], row["end"]) for row in rows] == [(0, 100), (100, 200)]
    # steady state: the analytic value within 0.1 % (test_iri.py); the first segment holds the
    # start from the 11 m initial slope, a few per mille off
    assert rows[1]["iri"] == pytest.approx(known, rel=1e-3)
    assert rows[0]["iri"] == pytest.approx(known, rel=5e-3)
    assert main(["iri", "--road", str(path), "--segment-length", "100"]) == 0
    header, printed = _table(capsys.readouterr().out, "start [m]")
    assert header == ["end", "iri"]
    assert [float(cell) for cell in printed[1]] == pytest.approx([100, 200, rows[1]["iri"]], rel=PRINTED_RTOL)


def test_iri_of_a_sparse_profile_warns_on_stderr_and_in_the_json(tmp_path, capsys):
    """Issue 23: a profile sampled every 50-100 m reported one or two segments of ten, silently."""
    x = np.concatenate([[0.0], np.cumsum(np.random.default_rng(8).uniform(50.0, 100.0, 30))])
    x = np.append(x[x < 1000.0], 1000.0)
    path = _profile(tmp_path, x, 0.01 * np.sin(x / 37.0))
    rows, notes, err = _iri_json(capsys, ["iri", "--road", str(path), "--segment-length", "100", "--json"])
    assert len(rows) == 10  # every segment: its boundaries are points of the irregular profile
    assert len(notes) == 1 and notes[0].startswith(f"{path}: samples up to ")
    assert "the IRI does not see the roughness between samples" in notes[0]
    assert f"qvm iri: warning: {notes[0]}" in err
    assert main(["iri", "--road", str(path), "--segment-length", "100"]) == 0  # the table warns too
    assert "qvm iri: warning:" in capsys.readouterr().err


def test_iri_of_an_offset_profile_in_the_files_distances(tmp_path, capsys):
    x = 1000.0 + np.arange(801) * 0.05
    path = _profile(tmp_path, x, 0.002 * np.sin(2 * np.pi * x / 4.0))
    rows, _, _ = _iri_json(capsys, ["iri", "--road", str(path), "--allow-offset", "--json"])
    assert rows[0]["start"] == 1000.0
    assert rows[0]["end"] == pytest.approx(1040.0, abs=1e-9)  # 800 steps of 0.05 m, rounded


def test_iri_initial_state(tmp_path, capsys):
    # a straight 2 % ramp: no roughness from the standard's initial state (on the ramp), a start-up
    # transient from rest (--initial zero), below 1 % of it in the second 50 m segment
    x = np.arange(2001) * 0.05
    path = _profile(tmp_path, x, 0.02 * x)
    rows, _, _ = _iri_json(capsys, ["iri", "--road", str(path), "--segment-length", "50", "--json"])
    assert [row["iri"] for row in rows] == pytest.approx([0.0, 0.0], abs=1e-9)
    rows, _, _ = _iri_json(
        capsys, ["iri", "--road", str(path), "--segment-length", "50", "--initial", "zero", "--json"]
    )
    assert rows == iri(SampledProfile.from_csv(path), 50.0, initial="zero").records()
    assert rows[0]["iri"] > 1.0 and rows[1]["iri"] < 0.01 * rows[0]["iri"]
    assert main(["iri", "--road", str(path), "--initial-length", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("qvm iri: error: --initial-length 0: must be > 0 m") and "Traceback" not in err
    with pytest.raises(SystemExit) as exit_info:
        main(["iri", "--road", str(path), "--initial", "rest"])
    assert exit_info.value.code == 2 and "invalid choice: 'rest'" in capsys.readouterr().err


# --- refusals: before any work, naming the flag, the value and the rule --------------------------


REFUSED = {
    "unknown class": (
        ["--road", "iso8608:X", "--road-length", "100", "--seed", "1"],
        ["--road iso8608:X", "'class'", "got 'X'"],
    ),
    "G_d zero": (
        ["--road", "iso8608:0", "--road-length", "100", "--seed", "1"],
        ["iso8608:0", "'gd_n0' must be positive"],
    ),
    "G_d negative": (
        ["--road", "iso8608:-1e-4", "--road-length", "100", "--seed", "1"],
        ["'gd_n0' must be positive", "-0.0001"],
    ),
    "waviness above 5": ([*ISO_C, "--waviness", "6"], ["--waviness 6", "'waviness' must lie in (0, 5]"]),
    "waviness zero": ([*ISO_C, "--waviness", "0"], ["--waviness 0", "'waviness' must be positive"]),
    "band decreasing": ([*ISO_C, "--band", "2", "0.5"], ["--band 2 0.5", "'band' edges must increase"]),
    "band repeated": ([*ISO_C, "--band", "1", "1"], ["--band 1 1", "'band' edges must increase"]),
    "seed negative": (
        ["--road", "iso8608:C", "--road-length", "100", "--seed", "-3"],
        ["--seed -3", "non-negative integer"],
    ),
    "road too short": (
        ["--road", "iso8608:C", "--road-length", "100", "--seed", "1", "--speed", "72"],
        ["--road-length 100 m is shorter than the run", "240 m", "--road-length 240 or more"],
    ),
    "no road length": (["--road", "iso8608:C", "--seed", "1"], ["--road iso8608:C needs --road-length"]),
    "seed on the bumps": (["--seed", "3"], ["--seed applies to a generated road", "the paper's bumps"]),
    "band on a CSV": (
        ["--road", "r.csv", "--band", "0.1", "1"],
        ["--band applies to a generated road", "--road r.csv"],
    ),
    "offset on iso8608": ([*ISO_C, "--allow-offset"], ["--allow-offset applies to a profile CSV"]),
    "end of a sine": (
        ["--sine", "0.1", "2", "--duration", "end"],
        ["--duration end: a sine in time has no end"],
    ),
    "settle too long": (
        [*ISO_C, "--speed", "72", "--duration", "10", "--settle", "9.5"],
        ["--settle of 9.5 s", "1 s after it"],
    ),
    "settle without ride measures": (
        ["--speed", "10", "--settle", "2"],
        ["--settle applies to the ride measures"],
    ),
    "settle negative": ([*ISO_C, "--speed", "72", "--settle", "-1"], ["--settle must be >= 0 s; got -1.0"]),
    "run shorter than settling": (
        [*ISO_C, "--speed", "72", "--duration", "4"],
        ["settling time", "3.887 s", "--settle"],
    ),
}


@pytest.mark.parametrize(("arguments", "parts"), list(REFUSED.values()), ids=list(REFUSED))
def test_simulate_refuses_before_any_work(monkeypatch, capsys, arguments, parts):
    monkeypatch.setattr(qvm.solve, "simulate", lambda *a, **k: pytest.fail("simulated a refused run"))
    assert main(["simulate", *arguments]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("qvm simulate: error: ")
    assert "Traceback" not in captured.err
    for part in parts:
        assert part in captured.err


BAD_PROFILES = {
    "unsorted": ("non_monotonic.csv", "'distance' must be strictly increasing"),
    "repeated distance": ("repeated_distance.csv", "does not exceed sample 1 (1.0 m)"),
    "NaN height": ("nan_height.csv", "'height' must be finite"),
}


@pytest.mark.parametrize(("name", "rule"), list(BAD_PROFILES.values()), ids=list(BAD_PROFILES))
@pytest.mark.parametrize("verb", ["simulate", "iri"])
def test_bad_profiles_are_refused_naming_the_file(data_dir, capsys, verb, name, rule):
    path = data_dir / "bad" / "road" / name
    assert main([verb, "--road", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith(f"qvm {verb}: error: {path}: ")
    assert rule in captured.err and "Traceback" not in captured.err


ARGPARSE_REFUSED = {
    "seed not an integer": (
        ["simulate", *ISO_C[:4], "--seed", "1.5"],
        "argument --seed: must be an integer; got '1.5'",
    ),
    "duration neither seconds nor end": (
        ["simulate", "--duration", "soon"],
        "argument --duration: must be a time",
    ),
    "ride without a road": (["ride"], "the following arguments are required: --road"),
}


@pytest.mark.parametrize(("argv", "message"), list(ARGPARSE_REFUSED.values()), ids=list(ARGPARSE_REFUSED))
def test_malformed_flags_exit_2(capsys, argv, message):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


RIDE_REFUSED = {
    "a CSV road": (["--road", "r.csv"], "--road r.csv: expected a road spectrum, iso8608:"),
    "unknown class": (["--road", "iso8608:Z"], "--road iso8608:Z: 'class' must be an ISO 8608 class letter"),
    "band decreasing": (
        ["--road", "iso8608:C", "--band", "0.1", "0.01"],
        "--band 0.1 0.01: 'band' edges must increase",
    ),
    "speed zero": (["--road", "iso8608:C", "--speed", "0"], "--speed 0 km/h"),
}


@pytest.mark.parametrize(("arguments", "message"), list(RIDE_REFUSED.values()), ids=list(RIDE_REFUSED))
def test_ride_refuses(capsys, arguments, message):
    assert main(["ride", *arguments]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.startswith("qvm ride: error: ")
    assert message in captured.err
