"""The bad-input corpus of tests/data/bad: every file is refused with a message that names the
file, the key and what was expected, before anything is written.

Layout: ``config/*.yaml`` study configs, ``vehicle/*.yaml`` vehicle files, ``road/*.csv`` road
profiles, each refused; ``implausible/*.yaml`` vehicle files that load but warn
(PlausibilityWarning) because a magnitude looks like a unit slip. The first line of each file
says what is wrong with it; the tables below say what its message must contain besides its path.
Configs go through :func:`qvm.study.config.load_config` (and a few through Snakemake itself), vehicle
files through :func:`qvm.vehicle.parameters.load_vehicle` and ``qvm simulate --vehicle``, road files
through :meth:`qvm.road.SampledProfile.from_csv` and ``qvm simulate --road``.
"""

import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from qvm.cli.main import main
from qvm.road import RoadError, SampledProfile
from qvm.stages.checks import resolve
from qvm.study.config import ConfigError, load_config
from qvm.study.sources import ConfigSources
from qvm.vehicle.parameters import PlausibilityWarning, VehicleFileError, load_vehicle

ROOT = Path(__file__).resolve().parents[1]
BAD = Path(__file__).resolve().parent / "data" / "bad"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))

# config stem -> parts of the message besides the file path: the key, then what was expected
CONFIG_ERRORS = {
    # wrong types
    "dt_string": ["key 'simulation.dt'", "'1 ms' is not of type 'number'", "[s]"],
    "duration_boolean": ["key 'simulation.duration'", "True is not of type 'number'", "[s]"],
    "speeds_scalar": ["key 'speeds_kmh'", "20 is not of type 'array'", "[km/h]"],
    "n_base_float": ["key 'sobol.n_base' = 64.0", "must be an integer", "e.g. 64"],
    # missing and unknown keys
    "missing_vehicle": ["key '(top level)'", "'vehicle' is a required property"],
    "missing_bump_height": ["key 'road.bumps.0'", "'height' is a required property"],
    "unknown_top_key": ["key '(top level)'", "'speed_kmh' was unexpected"],
    "unknown_sobol_key": ["key 'sobol'", "'nbase' was unexpected"],
    # zero, negative, NaN and infinite values
    "dt_zero": ["key 'simulation.dt'", "less than or equal to the minimum of 0", "[s]"],
    "dt_negative": ["key 'simulation.dt'", "-0.001 is less than or equal to the minimum of 0"],
    "dt_nan": ["key 'simulation.dt' = nan", "must be a finite number"],
    "duration_inf": ["key 'simulation.duration' = inf", "must be a finite number", "[s]"],
    "speed_zero": ["key 'speeds_kmh.0'", "0 is less than or equal to the minimum of 0"],
    "speed_negative": ["key 'oat.speed_kmh'", "-10 is less than or equal to the minimum of 0", "[km/h]"],
    "speed_nan": ["key 'speeds_kmh.1' = nan", "must be a finite number"],
    "chunk_size_zero": ["key 'sobol.chunk_size'", "0 is less than the minimum of 1"],
    "bootstrap_seed_zero": ["key 'sobol.bootstrap_seed'", "0 is less than the minimum of 1", "not 0"],
    "confidence_one": ["key 'sobol.confidence'", "greater than or equal to the maximum of 1"],
    "bump_length_zero": ["key 'road.bumps.0.length'", "less than or equal to the minimum of 0", "[m]"],
    "bump_start_negative": ["key 'road.bumps.0.start'", "-1.0 is less than the minimum of 0"],
    "bump_height_too_large": ["key 'road.bumps.0.height'", "2.0 is greater than the maximum of 1"],
    # empty lists, repeats, unknown choices
    "speeds_empty": ["key 'speeds_kmh'", "[] should be non-empty"],
    "speeds_repeated": ["key 'speeds_kmh'", "has non-unique elements"],
    "bumps_empty": ["key 'road.bumps'", "[] should be non-empty"],
    "tire_model_unknown": ["key 'tire_models.1'", "'soft' is not one of ['linear', 'liftoff']"],
    "metric_unknown": ["key 'sobol.metrics.1'", "'comfort' is not one of", "'peak_body_acc'"],
    "study_name_path": ["key 'study'", "'../elsewhere' does not match"],
    # time step and duration
    "dt_above_maximum": ["key 'simulation.dt'", "0.05 is greater than the maximum of 0.01"],
    "dt_too_coarse_for_bump": [
        "key 'simulation.dt' = 0.01 s is too coarse",
        "road.bumps.0 (1.39 m long) passes in 0.0417 s at 120 km/h",
        "4.17 steps",
        "expected dt <= 0.00417 s",
        "at least 10 steps per bump",
    ],
    "bump_shorter_than_a_step": [
        "key 'simulation.dt' = 0.001 s is too coarse",
        "0.45 steps",
        "expected dt <= 4.5e-05 s",
    ],
    "sine_too_fast": [
        "key 'verification.omega' = 1000 rad/s is too fast for simulation.dt = 0.001 s",
        "6.28 steps",
        "expected omega <= 628.3 rad/s",
    ],
    "duration_shorter_than_road": [
        "key 'simulation.duration' = 5.0 s is shorter than the 10 s",
        "at 10 km/h (speeds_kmh)",
        "expected at least 10 s",
    ],
    "duration_shorter_than_road_oat": [
        "key 'simulation.duration' = 12.0 s",
        "at 5 km/h (oat.speed_kmh)",
        "expected at least 20 s",
    ],
    "duration_off_grid": ["key 'simulation.duration' = 12.0005 s", "whole number of steps of simulation.dt"],
    "verification_duration_off_grid": ["key 'verification.duration' = 20.00025 s", "whole number of steps"],
    # Sobol design and stored series
    "n_base_not_power_of_two": ["key 'sobol.n_base' = 100", "must be a power of two", "e.g. 128"],
    "n_base_one": ["key 'sobol.n_base'", "1 is less than the minimum of 2", "power of two"],
    "timeseries_rate_not_dividing": [
        "key 'sobol.timeseries_rate_hz' = 300 Hz",
        "must divide the sample rate 1/dt = 1000 Hz",
    ],
    # road geometry
    "bumps_overlap": ["key 'road'", "bumps overlap", "11.11 m", "12.0 m"],
    "road_shorter_than_bumps": [
        "key 'road'",
        "road.length = 20.0 m is shorter than the end of the last bump",
    ],
    # road types (qvm.road.road_from_config) and a roads study (qvm.stages.roads)
    "road_type_unknown": ["key 'road.type'", "'gravel' is not one of ['bumps', 'iso8608', 'csv']"],
    "road_seed_on_bumps": ["key 'road'", "type bumps (the default)", "'seed' belongs to type iso8608"],
    "road_iso_no_seed": ["key 'road'", "type iso8608 needs 'seed'", "e.g. {length: 1000, seed: 7}"],
    "road_iso_class_and_gd": ["key 'road'", "exactly one of 'class'", "got ['class', 'gd_n0']"],
    "road_iso_too_short": [
        "key 'road.length' = 100 m is shorter than the run",
        "repeats itself beyond its length",
        "12 s at 40 km/h (speeds_kmh) covers 133.333 m",
        "expected road.length >= 134 m or simulation.duration <= 9 s",
    ],
    "road_iso_dt_coarse": [
        "key 'simulation.dt' = 0.001 s is too coarse for road",
        "shortest wavelength, 1/2.83 m (band), passes in 0.00424 s at 300 km/h",
        "expected dt <= 0.000424 s",
    ],
    "road_iso_morris_too_short": [
        "key 'road.length' = 500 m is shorter than the run",
        "12 s at 160 km/h (screening.morris.speeds_kmh) covers 533.333 m",
        "expected road.length >= 534 m",
    ],
    "road_csv_missing": ["key 'road.path'", "tests/data/no_such_road.csv: road file not found"],
    "road_csv_too_short": [
        "key 'road.path'",
        "tests/data/step_road.csv is 100 m long",
        "covers 133.333 m",
        "expected a longer profile or simulation.duration <= 9 s",
    ],
    "roads_empty": ["key 'roads'", "{} should be non-empty"],
    "roads_bad_name": ["key 'roads'", "'iso c/2' does not match"],
    "roads_with_road": ["key 'road' is set next to 'roads'", "expected one of them"],
    "roads_with_fleet": ["key 'roads'", "several roads or several vehicles, not both"],
    "roads_entry_too_short": [
        "key 'roads.iso_c.length' = 100 m is shorter than the run",
        "expected roads.iso_c.length >= 134 m",
    ],
    "settle_without_ride_metric": ["key 'simulation.settle' = 4.0 s", "sobol.metrics names none"],
    "settle_too_long": ["key 'simulation.settle'", "leaves 0.5 s of the 12.0 s runs", "MTVV window"],
    # the vehicle file it points to
    "vehicle_file_missing": ["key 'vehicle'", "config/vehicles/no_such_vehicle.yaml: vehicle file not found"],
    "vehicle_file_bad": [
        "key 'vehicle'",
        "tests/data/bad/vehicle/negative_mass.yaml",
        "'parameters.m_s'",
        "expected a value > 0 in kg",
    ],
    # not a config at all
    "not_a_mapping": ["expected a mapping of study keys", "got a list"],
    "invalid_yaml": ["not valid YAML", "line 4"],
    "empty": ["expected a mapping of study keys", "got an empty file"],
    "scalar": ["expected a mapping of study keys", "got a str"],
    "binary": ["not a text file", "byte 0x89 at offset 57 is not UTF-8", "expected a config file in YAML"],
    "python_tag": ["not valid YAML", "python/object/apply:os.getcwd", "line 2", "expected plain values"],
    # YAML that expands without bound, or silently drops a value (qvm.schemas.read_yaml)
    "alias_bomb": ["not valid YAML", "an alias (*a0) is not accepted", "line 5"],
    "alias_small": ["an alias (*s) is not accepted", "line 6"],
    "duplicate_key": ["key 'simulation' appears twice", "first on line 4", "(line 6, column 1)"],
    "duplicate_nested_key": ["key 'dt' appears twice", "first on line 5", "(line 7, column 3)"],
    "vehicle_alias_bomb": ["key 'vehicle'", "vehicle/alias_bomb.yaml: not valid YAML", "an alias (*a0)"],
    "vehicle_binary": ["key 'vehicle'", "vehicle/binary.yaml: not a text file", "expected a vehicle file"],
    # values the schema passes that would crash a job
    "speed_labels_collide": ["key 'speeds_kmh'", "12.5000001 km/h is labelled '12.5'", "as is 12.5"],
    "speed_label_exponent": ["key 'speeds_kmh'", "1e-05 km/h is labelled '1e-05'", "plain decimals"],
    "too_many_chunks": [
        "key 'sobol.chunk_size' = 1",
        "into 12288 chunks per speed",
        "expected at most 9999 chunks, sobol.chunk_size >= 2",
    ],
    "ride_too_many_chunks": [
        "key 'ride.sobol_time_domain.chunk_size' = 1",
        "14336 chunks per speed",
        "expected at most 9999 chunks",
    ],
    "vehicle_without_ranges": ["key 'vehicle'", "tests/data/vehicle_no_ranges.yaml has no 'ranges'"],
    "road_heights_huge": [
        "key 'road.path'",
        "huge_height.csv: 'height' of sample 1 is 1e+300 m",
        "expected |height| <= 10000 m",
    ],
    # unit slips: an error in a study unless accept_implausible_units
    "vehicle_in_kN": [
        "key 'vehicle'",
        "'parameters.k_s' = 55.227 N/m",
        "looks like kN/m",
        "a unit slip is an error",
        "accept_implausible_units: true",
    ],
    "road_in_mm": [
        "key 'road.path'",
        "road_in_mm.csv: the profile's roughness",
        "heights in millimetres?",
        "accept_implausible_units: true",
    ],
}

VEHICLE_ERRORS = {
    "negative_mass": [
        "'parameters.m_s'",
        "must be > 0",
        "expected a value > 0 in kg",
        "-295",
    ],
    "zero_stiffness": ["'parameters.k_t'", "expected a value > 0 in N/m instead of 0"],
    "nan_damping": ["'parameters.c_d'", "must be finite", "N*s/m", "nan"],
    "inf_stiffness": ["'parameters.k_s'", "must be finite", "in N/m", "inf"],
    "string_value": ["'parameters.k_t'", "must be a number", "in N/m", "'stiff'"],
    "unit_in_value": ["'parameters.k_s'", "must be a number", "in N/m", "'55 kN/m'"],
    "boolean_value": ["'parameters.m_u'", "must be a number", "in kg", "True"],
    "missing_parameter": ["'parameters' is missing ['m_u']"],
    "missing_name": ["missing key 'name'", "expected a non-empty string"],
    "unknown_top_key": ["unknown key(s) ['wheelbase']", "valid keys are"],
    "unknown_parameter": ["unknown key(s) ['k_x'] in 'parameters'", "valid keys are ['k_s'"],
    "reversed_range": ["'ranges.c_d'", "must be strictly increasing", "[8000, 1000]"],
    "empty_range": ["'ranges.k_t'", "must be strictly increasing", "[201441, 201441]"],
    "reference_outside_range": [
        "'ranges.k_s' = [60000, 120000]",
        "must contain the reference parameters.k_s",
    ],
    "range_not_a_pair": [
        "'ranges.m_s'",
        "must hold exactly 2 items",
        "pair [lower, upper]",
        "[200, 300, 350]",
    ],
    "negative_range_limit": ["'ranges.m_u[0]'", "expected a value > 0 in kg", "-30"],
    "nan_range_limit": ["'ranges.c_d[1]'", "must be finite", "nan"],
    "mixed_units": ["'ranges.k_s' = [35000, 120000]", "must contain the reference parameters.k_s = 55.227"],
    "damper_wrong_sign": ["'suspension.damper.force[0]'", "a damper only dissipates (F v >= 0)"],
    "stop_negative_gap": ["'suspension.bump_stop.gap'", "must be >= 0", "-0.01"],
    "invalid_yaml": ["not valid YAML", "line 4"],
    "not_a_mapping": ["expected a mapping with keys", "'parameters'"],
    "empty": ["expected a mapping with keys"],
    "a_list": ["the file must be a mapping", "instead of [55227, 5230, 201441, 295, 39]"],
    "binary": ["not a text file", "byte 0x8b at offset 47 is not UTF-8", "expected a vehicle file in YAML"],
    "python_tag": ["not valid YAML", "python/name:os.system", "expected plain values"],
    "alias_bomb": ["not valid YAML", "an alias (*a0) is not accepted", "line 4"],
    "duplicate_key": ["key 'k_s' appears twice", "(line 4, column 69)"],
}
# vehicle stems that warn before they are refused: stem -> parts of the warning
VEHICLE_WARNS_FIRST = {"mixed_units": ["'parameters.k_s' = 55.227 N/m", "looks like kN/m"]}

ROAD_ERRORS = {
    "wrong_header": ["row 2: header must be 'distance,height' (metres)", "got 'x,z'"],
    "no_header": ["header must be 'distance,height'", "got '0,0'", "the file has no header line"],
    "semicolon_separated": ["header must be 'distance,height'", "must be separated by commas"],
    "missing_field": ["row 4 has 1 fields", "expected 2 (distance,height)"],
    "extra_field": ["row 4 has 3 fields", "expected 2 (distance,height)", "'1,0.05,0'"],
    "non_numeric": ["row 4 is not numeric", "'height' = 'high' is not a number of metres"],
    "nan_height": ["row 4: 'height' must be finite", "sample 1 is nan"],
    "inf_distance": ["row 4: 'distance' must be finite", "sample 1 is inf"],
    "non_monotonic": [
        "'distance' must be strictly increasing",
        "sample 2 (1.0 m) on row 5 does not exceed sample 1 (2.0 m) on row 4",
    ],
    "repeated_distance": ["'distance' must be strictly increasing", "(1.0 m) on row 5", "(1.0 m) on row 4"],
    "single_sample": ["needs at least 2 samples", "got 1 (row 3)"],
    "header_only": ["no samples below the header on row 2", "expected at least 2 rows"],
    "empty": ["empty road file", "expected a header 'distance,height'"],
    "binary": ["not a text file", "expected CSV with a header 'distance,height'"],
    "huge_height": ["'height' of sample 1 is 1e+300 m", "expected |height| <= 10000 m"],
    "huge_distance": ["'distance' of sample 2 is 1e+300 m", "expected |distance| <= 1e+07 m"],
}

# implausible vehicle stem -> (key warned about, parts of the warning)
IMPLAUSIBLE = {
    "spring_in_kN_per_m": (
        "parameters.k_s",
        ["= 55.227 N/m is below 1000 N/m", "looks like kN/m", "55227 N/m"],
    ),
    "tyre_in_kN_per_m": ("parameters.k_t", ["= 201.441 N/m is below 10000 N/m", "tyre", "looks like kN/m"]),
    "damper_in_kN_s_per_m": ("parameters.c_d", ["= 5.23 N*s/m is below 100 N*s/m", "looks like kN s/m"]),
    "body_in_grams": ("parameters.m_s", ["= 295000 kg is above 10000 kg", "looks like grams", "295 kg"]),
    "wheel_in_grams": ("parameters.m_u", ["= 39000 kg is above 2000 kg", "looks like grams", "39 kg"]),
    "body_in_tonnes": ("parameters.m_s", ["= 0.295 kg is below 10 kg", "looks like tonnes", "295 kg"]),
    "range_limit_in_grams": ("ranges.m_u[1]", ["= 59000 kg is above 2000 kg", "looks like grams"]),
}

# implausible road profile stem -> parts of the warning (judged from the roughness, not the elevation)
IMPLAUSIBLE_ROADS = {"road_in_mm": ["the profile's roughness", "is 3.41 m", "heights in millimetres?"]}

# command lines (cli/*.args, {tmp}: a fresh folder) -> exit status, parts of the one line on stderr
CLI_CASES = {
    "simulate_duration_huge": (2, ["--duration 1e+09 s at --dt 0.001 s", "1e+12 steps", "expected at most"]),
    "simulate_dt_tiny": (2, ["--duration 12 s at --dt 1e-09 s", "1.2e+10 steps", "a larger --dt"]),
    "simulate_out_dt_tiny": (2, ["2e+08 steps", "256 B a step with --out", "or no --out"]),
    "runs_compare_dpi_huge": (2, ["argument --dpi", "within 50 to 600", "got 100000"]),
    "runs_results_missing": (2, ["--results /nonexistent/qvm-results: does not exist"]),
    "runs_verify_results_missing": (2, ["--results /nonexistent/qvm-results: does not exist"]),
    "check_override_unknown_key": (2, ["--config: key '(top level)'", "'speed_kmh' was unexpected"]),
    "check_override_bad_value": (
        2,
        ["--config: key 'speeds_kmh.0'", "less than or equal to the minimum of 0"],
    ),
    "check_override_not_key_value": (2, ["--config speeds_kmh", "name=value pairs", "expected KEY=VALUE"]),
    "check_vehicle_in_N_per_mm": (
        2,
        ["--config: key 'vehicle'", "looks like kN/m", "a unit slip is an error"],
    ),
    "ride_nan": (2, ["absurd_vehicle.yaml on --road iso8608:C at 50 km/h", "dlc = nan", "expected finite"]),
    # warned, exit 0: the figures come with what is wrong with them
    "ride_dlc_past_liftoff": (0, ["at 120 km/h: DLC = 11.6", "pull on the road 46.6% of the time"]),
    "ride_vehicle_in_kN": (0, ["'parameters.k_t' = 201.441 N/m", "looks like kN/m"]),
}
MACHINE_MEMORY = 16e9  # [B] available to the memory preflight in these tests, whatever the machine

# configs that also go through Snakemake: refused at parse time, before any job
SNAKEMAKE_CASES = {
    # caught by qvm.study.config.validate_schema, called by qvm.stages.checks.resolve from
    # workflow/rules/common.smk (the only validation of the config: the schema's type checker
    # refuses NaN)
    "dt_nan": ["'simulation.dt' = nan", "must be a finite number"],
    "speed_zero": ["key 'speeds_kmh.0'", "less than or equal to the minimum of 0"],
    # caught by qvm.study.config.check_study, called next
    "vehicle_file_bad": ["key 'vehicle'", "negative_mass.yaml", "'parameters.m_s'"],
    "road_iso_too_short": ["key 'road.length' = 100 m is shorter than the run", "road.length >= 134 m"],
    # a roads study: caught by qvm.stages.roads.road_members from workflow/rules/roads.smk,
    # before any road's module is read
    "roads_with_road": ["key 'road' is set next to 'roads'"],
    "roads_bad_name": ["key 'roads'", "'iso c/2' does not match"],
    "roads_entry_too_short": ["key 'roads.iso_c.length' = 100 m is shorter than the run"],
    # read by qvm.schemas.read_yaml_file (ConfigSources.read), before the schema could expand it
    "alias_bomb": ["alias_bomb.yaml: not valid YAML: an alias (*a0) is not accepted"],
    # a unit slip is an error in the workflow, not a warning
    "road_in_mm": ["key 'road.path'", "heights in millimetres?", "accept_implausible_units"],
}


def _message(*parts):
    import re

    return "(?s)^" + "".join(f"(?=.*{re.escape(str(part))})" for part in parts)


def _corpus(kind, suffix):
    return sorted(p.stem for p in (BAD / kind).glob(f"*{suffix}"))


def test_the_corpus_and_the_tables_match():
    assert _corpus("config", ".yaml") == sorted(CONFIG_ERRORS)
    assert _corpus("vehicle", ".yaml") == sorted(VEHICLE_ERRORS)
    assert _corpus("road", ".csv") == sorted(ROAD_ERRORS)
    assert _corpus("implausible", ".yaml") == sorted(IMPLAUSIBLE)
    assert _corpus("implausible", ".csv") == sorted(IMPLAUSIBLE_ROADS)
    assert _corpus("cli", ".args") == sorted(CLI_CASES)
    assert sorted(p.name for p in BAD.iterdir()) == ["cli", "config", "implausible", "road", "vehicle"]
    for path in BAD.rglob("*.*"):
        assert path.read_bytes().startswith((b"# Bad ", b"# Implausible ")), (
            f"{path}: first line says what is wrong"
        )
    refused = len(CONFIG_ERRORS) + len(VEHICLE_ERRORS) + len(ROAD_ERRORS)
    assert refused >= 30


@pytest.mark.parametrize("stem", list(CONFIG_ERRORS))
def test_bad_config_is_refused(monkeypatch, stem):
    monkeypatch.chdir(ROOT)  # vehicle paths in a config are relative to the working directory
    path = f"tests/data/bad/config/{stem}.yaml"
    with pytest.raises(ConfigError, match=_message(path, *CONFIG_ERRORS[stem])):
        load_config(path)


@pytest.mark.parametrize("stem", list(CONFIG_ERRORS))
def test_bad_config_through_qvm_check(monkeypatch, capsys, stem):
    monkeypatch.chdir(ROOT)
    path = f"tests/data/bad/config/{stem}.yaml"
    assert main(["check", path]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(f"qvm check: error: {path}")
    for part in CONFIG_ERRORS[stem]:
        assert str(part) in captured.err


@pytest.mark.parametrize("stem", list(VEHICLE_ERRORS))
def test_bad_vehicle_file_is_refused(stem):
    path = BAD / "vehicle" / f"{stem}.yaml"
    with pytest.raises(VehicleFileError, match=_message(path, *VEHICLE_ERRORS[stem])):
        if stem in VEHICLE_WARNS_FIRST:
            with pytest.warns(PlausibilityWarning, match=_message(path, *VEHICLE_WARNS_FIRST[stem])):
                load_vehicle(path)
        else:
            load_vehicle(path)


@pytest.mark.parametrize("stem", list(ROAD_ERRORS))
def test_bad_road_file_is_refused(stem):
    path = BAD / "road" / f"{stem}.csv"
    with pytest.raises(RoadError, match=_message(path, *ROAD_ERRORS[stem])):
        SampledProfile.from_csv(path)


def _cli_refuses(arguments, parts, tmp_path, capsys):
    out = tmp_path / "out.parquet"
    assert main(["simulate", *arguments, "--speed", "20", "--duration", "2", "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith("qvm simulate: error:")
    for part in parts:
        assert str(part) in captured.err
    assert captured.out == ""
    assert list(tmp_path.iterdir()) == []  # nothing written


@pytest.mark.parametrize("stem", list(ROAD_ERRORS))
def test_bad_road_file_through_the_cli(tmp_path, capsys, stem):
    path = BAD / "road" / f"{stem}.csv"
    _cli_refuses(["--road", str(path)], [path, *ROAD_ERRORS[stem]], tmp_path, capsys)


@pytest.mark.parametrize("stem", sorted(set(VEHICLE_ERRORS) - set(VEHICLE_WARNS_FIRST)))
def test_bad_vehicle_file_through_the_cli(tmp_path, capsys, stem):
    path = BAD / "vehicle" / f"{stem}.yaml"
    _cli_refuses(["--vehicle", str(path)], [path, *VEHICLE_ERRORS[stem]], tmp_path, capsys)


@pytest.mark.parametrize("stem", list(IMPLAUSIBLE))
def test_implausible_magnitude_loads_with_a_warning_that_says_why(stem):
    path = BAD / "implausible" / f"{stem}.yaml"
    key, parts = IMPLAUSIBLE[stem]
    with pytest.warns(PlausibilityWarning) as record:
        spec = load_vehicle(path)
    assert len(record) == 1, [str(w.message) for w in record]  # one warning per parameter, not per value
    message = str(record[0].message)
    for part in [str(path), f"'{key}'", "implausible for the", "plausible:", *parts]:
        assert part in message
    assert spec.path == path


def test_implausible_vehicle_is_an_error_in_a_study_unless_accepted(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    config = tmp_path / "study.yaml"
    config.write_text("study: grams\nvehicle: tests/data/bad/implausible/body_in_grams.yaml\n")
    with pytest.raises(ConfigError, match=_message(config, "key 'vehicle'", "looks like grams", "unit slip")):
        load_config(config)
    config.write_text(config.read_text() + "accept_implausible_units: true\n")
    with pytest.warns(PlausibilityWarning, match="looks like grams"):
        resolved = load_config(config)
    assert "accept_implausible_units" not in resolved  # a permission of the run, not a setting


@pytest.mark.parametrize("stem", list(IMPLAUSIBLE_ROADS))
def test_implausible_road_warns_on_the_command_line(tmp_path, capsys, stem):
    path = BAD / "implausible" / f"{stem}.csv"
    argv = ["simulate", "--road", str(path), "--speed", "20", "--duration", "2", "--json"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    warned = [line for line in captured.err.splitlines() if line.startswith("qvm simulate: warning:")]
    assert len(warned) == 1 and str(path) in warned[0]
    for part in IMPLAUSIBLE_ROADS[stem]:
        assert part in warned[0]
    import json

    (row,) = json.loads(captured.out)
    assert row["warnings"] == [warned[0].removeprefix("qvm simulate: warning: ")]  # --json says it too


def test_a_profile_on_a_grade_is_not_taken_for_millimetres(capsys):
    # 544 m whose elevation varies by 1.1 m: metres, judged from the roughness (issue 24)
    path = ROOT / "tests" / "data" / "graded_road.csv"
    profile = SampledProfile.from_csv(path)
    assert np.ptp(profile.height) > 1.0 and profile.roughness() < 0.05
    assert main(["simulate", "--road", str(path), "--speed", "20", "--duration", "2", "--json"]) == 0
    assert "warning" not in capsys.readouterr().err


@pytest.mark.parametrize("stem", list(CLI_CASES))
def test_bad_command_line(tmp_path, monkeypatch, capsys, stem):
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr("qvm.study.resources.available_memory_bytes", lambda: MACHINE_MEMORY)
    lines = (BAD / "cli" / f"{stem}.args").read_text().splitlines()
    argv = (
        " ".join(line for line in lines if not line.startswith("#")).replace("{tmp}", str(tmp_path)).split()
    )
    status, parts = CLI_CASES[stem]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse refuses a flag's value itself, exit 2
        code = exc.code
    assert code == status
    captured = capsys.readouterr()
    kind = "error" if status else "warning"
    said = [line for line in captured.err.splitlines() if f": {kind}: " in line]
    assert len(said) == 1, captured.err
    for part in parts:
        assert part in said[0], said[0]
    assert "Traceback" not in captured.err
    if status:
        assert captured.out == "" and list(tmp_path.iterdir()) == []  # nothing written


def test_shipped_vehicles_and_configs_load_without_a_warning(monkeypatch, tmp_path):
    monkeypatch.chdir(ROOT)
    vehicles = sorted((ROOT / "config" / "vehicles").glob("*.yaml"))
    configs = [ROOT / "config" / "config.yaml", ROOT / ".test" / "config.yaml"]
    # a study file is read over config/config.yaml, as `snakemake --configfile` reads it
    studies = sorted((ROOT / "config" / "studies").glob("*.yaml"))
    assert len(vehicles) >= 2 and studies
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for path in vehicles:
            load_vehicle(path)
        for path in configs:
            load_config(path)
        for path in studies:
            sources = ConfigSources.read([ROOT / "config" / "config.yaml", path])
            resolve(sources.merged(), sources, results_dir=tmp_path)  # no results there: no baseline to guard


# --- through Snakemake ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def refused_by_snakemake(tmp_path_factory):
    """Run each SNAKEMAKE_CASES config through `snakemake -j1` once, in its own project copy."""
    runs = {}

    def run(stem):
        if stem not in runs:
            workdir = tmp_path_factory.mktemp(f"bad_{stem}")
            for item in ("Snakefile", "workflow", "config"):
                src = ROOT / item
                (shutil.copytree if src.is_dir() else shutil.copy)(src, workdir / item)
            shutil.copytree(BAD, workdir / "tests" / "data" / "bad")
            before = set(workdir.iterdir())
            proc = subprocess.run(
                [SNAKEMAKE, "-j1", "--configfile", f"tests/data/bad/config/{stem}.yaml"],
                cwd=workdir,
                capture_output=True,
                text=True,
                timeout=300,
            )
            runs[stem] = (proc, workdir, set(workdir.iterdir()) - before)
        return runs[stem]

    return run


@pytest.mark.slow
@pytest.mark.parametrize("stem", list(SNAKEMAKE_CASES))
def test_snakemake_refuses_a_bad_config_before_any_job(refused_by_snakemake, stem):
    proc, workdir, created = refused_by_snakemake(stem)
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    for part in SNAKEMAKE_CASES[stem]:
        assert part in output, output[-3000:]
    assert "Select jobs to execute" not in output and "localrule" not in output
    assert not (workdir / "results").exists() and not (workdir / "logs").exists()
    assert {p.name for p in created} <= {".snakemake"}


@pytest.mark.slow
@pytest.mark.parametrize("stem", SNAKEMAKE_CASES)
def test_snakemake_message_names_the_config_file(refused_by_snakemake, stem):
    proc, _, _ = refused_by_snakemake(stem)
    assert f"tests/data/bad/config/{stem}.yaml" in proc.stdout + proc.stderr


def test_a_repeated_configfile_flag_is_named_with_what_snakemake_drops():
    # Snakemake's parser keeps the last --configfile (argparse "store"): the workflow says so
    from qvm.study.sources import repeated_flags

    argv = ["snakemake", "-j1", "--configfile", "a.yaml", "--configfile", "b.yaml", "--config", "x=1"]
    (line,) = repeated_flags(argv)
    assert line.startswith(
        "--configfile given 2 times: Snakemake keeps only the last (b.yaml) and drops a.yaml"
    )
    assert line.endswith("expected one --configfile with all of them: --configfile a.yaml b.yaml")
    assert repeated_flags(["snakemake", "--configfile", "a.yaml", "b.yaml", "-C", "x=1"]) == []
    assert repeated_flags(["snakemake", "-C", "x=1", "--config=y=2"])[0].startswith("--config given 2 times")
    common = (ROOT / "workflow" / "rules" / "common.smk").read_text()
    assert "qvm.study.sources.repeated_flags(sys.argv)" in common  # where the workflow warns


def test_snakemake_keeps_only_the_last_configfile():
    # the behaviour repeated_flags warns about, pinned on the installed Snakemake
    from snakemake.cli import get_argument_parser

    args = get_argument_parser().parse_args(["--configfile", "a.yaml", "--configfile", "b.yaml"])
    assert [Path(p).name for p in args.configfile] == ["b.yaml"]
