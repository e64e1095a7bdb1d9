"""A study over a fleet of vehicles (qvm.stages.fleet, workflow/rules/fleet.smk): the fleet key's checks,
the comparison's tables, the single-vehicle DAG left as it was, and a two-vehicle fleet end to end."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import textwrap

import numpy as np
import pandas as pd
import pytest
from workflow_helpers import ROOT, SNAKEMAKE, TIMEOUT, make_project

from qvm.stages.fleet import FleetMember, fleet_members, largest_changes, member_config
from qvm.study.config import ConfigError

PAPER = "config/vehicles/lajqi2012.yaml"
CAR = "config/vehicles/passenger_car.yaml"


@pytest.fixture
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)  # vehicle paths are relative to the project root, as in the workflow


def _vehicle_copy(tmp_path, source, dest, **changes):
    path = tmp_path / dest
    path.parent.mkdir(parents=True, exist_ok=True)
    text = (ROOT / source).read_text()
    for key, value in changes.items():
        text = re.sub(rf"^{key}:.*$", f"{key}: {value}", text, count=1, flags=re.M)
    path.write_text(text)
    return str(path)


def test_members_of_a_list_get_a_study_each(in_root):
    members = fleet_members({"name": "f", "vehicles": [PAPER, CAR]})
    assert [m.study for m in members] == ["f_lajqi2012", "f_passenger_car"]
    assert [m.prefix for m in members] == ["lajqi2012", "passenger_car"]
    assert members[1].name.startswith("Passenger car")


def test_rule_prefixes_are_identifiers_and_module_names_shadow_no_global(in_root, tmp_path):
    files = [_vehicle_copy(tmp_path, PAPER, "2cv.yaml"), _vehicle_copy(tmp_path, CAR, "config.yaml")]
    members = fleet_members({"name": "f", "vehicles": files})
    assert [(m.study, m.prefix, m.module) for m in members] == [
        ("f_2cv", "v2cv", "vehicle_v2cv"),
        ("f_config", "config", "vehicle_config"),  # not "config": the Snakefile's config stays
    ]


def test_a_folder_is_its_vehicle_files_in_name_order(in_root):
    members = fleet_members({"name": "f", "vehicles": "config/vehicles"})
    assert [m.vehicle for m in members] == [PAPER, "config/vehicles/lajqi2012_tolerance.yaml", CAR]


def test_member_config_sets_study_and_vehicle_and_drops_the_fleet():
    config = {
        "fleet": {"name": "f", "vehicles": [PAPER]},
        "study": "x",
        "vehicle": "v",
        "sobol": {"n_base": 64},
    }
    own = member_config(config, FleetMember(CAR, "car", "f_passenger_car", "passenger_car"))
    assert own == {"study": "f_passenger_car", "vehicle": CAR, "sobol": {"n_base": 64}}
    own["sobol"]["n_base"] = 8
    assert config["sobol"]["n_base"] == 64  # a copy: one vehicle's config cannot leak into another's


def _bad_fleets(tmp_path):
    twin = _vehicle_copy(tmp_path, PAPER, "twin.yaml")  # same name as the paper's vehicle
    same_stem = _vehicle_copy(tmp_path, CAR, "other/lajqi2012.yaml", name="Another car")
    not_vehicle = tmp_path / "notes.yaml"
    not_vehicle.write_text("colour: red\n")
    (tmp_path / "empty").mkdir()
    return [
        ({"name": "f", "vehicles": []}, r"'fleet\.vehicles'"),
        (
            {"name": "f", "vehicles": [PAPER, "config/vehicles/no_such.yaml"]},
            r"fleet\.vehicles\[1\].*does not exist",
        ),
        ({"name": "f", "vehicles": ["config/config.yaml"]}, r"fleet\.vehicles\[0\].*study config"),
        ({"name": "f", "vehicles": [str(not_vehicle)]}, r"fleet\.vehicles\[0\]: expected a vehicle file"),
        ({"name": "f", "vehicles": [PAPER, twin]}, r"fleet\.vehicles\[1\].*same name 'Lajqi 2012"),
        (
            {"name": "f", "vehicles": [PAPER, same_stem]},
            r"fleet\.vehicles\[1\].*same study name 'f_lajqi2012'",
        ),
        ({"name": "f", "vehicles": str(tmp_path / "empty")}, r"fleet\.vehicles: .*the fleet is empty"),
        ({"name": "f", "vehicles": "config/nowhere"}, r"fleet\.vehicles: .*no folder"),
        ({"name": "a/b", "vehicles": [PAPER]}, r"'fleet\.name'"),
        ({"vehicles": [PAPER]}, r"'fleet' is missing \['name'\]"),
    ]


BAD_IDS = [
    "empty",
    "missing-file",
    "study-config",
    "not-a-vehicle",
    "same-name",
    "same-stem",
    "empty-folder",
    "no-folder",
    "bad-name",
    "no-name",
]


@pytest.mark.parametrize("case", range(len(BAD_IDS)), ids=BAD_IDS)
def test_a_bad_fleet_is_refused_naming_the_key(in_root, tmp_path, case):
    fleet, message = _bad_fleets(tmp_path)[case]
    with pytest.raises(ConfigError, match=message):
        fleet_members(fleet)


def _indices(st_a, st_b, conf=0.05):
    rows = []
    for vehicle, st in (("a", st_a), ("b", st_b)):
        for parameter, value in zip(("k_s", "c_d"), st, strict=True):
            rows.append(dict(vehicle=vehicle, tire="linear", speed_kmh=20.0, metric="peak_body_acc",
                             parameter=parameter, ST=value, ST_conf=conf))  # fmt: skip
    return pd.DataFrame(rows)


def test_largest_changes_rank_the_spread_and_judge_it_against_the_intervals():
    changes = largest_changes(_indices([0.9, 0.30], [0.1, 0.35]), flagged={})
    assert list(changes["parameter"]) == ["k_s", "c_d"]
    np.testing.assert_allclose(changes["spread"], [0.8, 0.05], atol=1e-12)  # differences of two given values
    assert list(changes["beyond_ci"]) == [True, False]  # 0.05 is within the two half-widths of 0.05
    assert (changes.loc[0, "low"], changes.loc[0, "high"]) == ("b", "a")


def test_largest_changes_leave_degenerate_cases_out():
    flagged = {("linear", "peak_body_acc", 20.0): "a: 0 in every run"}
    assert largest_changes(_indices([0.9, 0.3], [0.1, 0.35]), flagged).empty


def test_the_fleet_figure_draws_each_vehicles_st_and_greys_a_degenerate_panel(tmp_path, monkeypatch):
    from qvm.plots import fleet_st_figure, layout

    three = pd.concat(
        [
            _indices([0.9, 0.3], [0.1, 0.35]),
            _indices([0.5, 0.2], [0.0, 0.0]).query("vehicle == 'a'").assign(vehicle="c"),
        ],
        ignore_index=True,
    )
    three = pd.concat([three, three.assign(metric="max_travel")], ignore_index=True)
    figures = []
    save = layout.save
    # keep the figure to read what was drawn
    monkeypatch.setattr(layout, "save", lambda fig, path, dpi: figures.append(fig) or save(fig, path, dpi))
    flagged = {("linear", "max_travel", 20.0): "b: 0 m in every run"}
    path = fleet_st_figure(three, tmp_path / "st.png", tire="linear", title="t", dpi=40, degenerate=flagged)
    assert path.stat().st_size > 0
    drawn, grey = figures[0].axes[0], figures[0].axes[1]
    heights = [patch.get_height() for patch in drawn.patches]  # vehicle by vehicle, k_s..m_u each
    expected = [
        0.9,
        0.3,
        np.nan,
        np.nan,
        np.nan,
        0.1,
        0.35,
        np.nan,
        np.nan,
        np.nan,
        0.5,
        0.2,
        np.nan,
        np.nan,
        np.nan,
    ]
    np.testing.assert_allclose(heights, expected, atol=1e-12)  # the values given, drawn; no ST: no bar
    assert not grey.patches and "b: 0 m in every run" in grey.texts[0].get_text()


# --- through Snakemake ----------------------------------------------------------------------


def _dry_run(workdir, *args):
    run = subprocess.run(
        [SNAKEMAKE, "-n", "-j1", "--quiet", "rules", *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", run.stdout, flags=re.M))
    return {rule: int(n) for rule, n in counts.items() if rule != "total"}


def _flat_snakefile(text):
    """The Snakefile as it was before fleets: its single-study branch, dedented, at the top level."""
    head, branch = text.split("\nelse:\n", 1)
    return head.split("\nif config.get")[0] + "\n" + textwrap.dedent(branch)


def test_the_single_vehicle_dag_is_unchanged_and_is_a_fleet_members(tmp_path):
    workdir = make_project(tmp_path / "project")
    default = _dry_run(workdir)
    assert default["sobol_chunk"] >= 1 and default["all"] == 1
    flat = tmp_path / "flat"
    shutil.copytree(workdir, flat)
    (flat / "Snakefile").write_text(_flat_snakefile((workdir / "Snakefile").read_text()))
    assert _dry_run(flat) == default
    (workdir / "one.yaml").write_text(f"fleet: {{name: one, vehicles: [{PAPER}]}}\n")
    fleet = _dry_run(workdir, "--configfile", "one.yaml")
    member = {
        rule.removeprefix("lajqi2012_"): n for rule, n in fleet.items() if rule.startswith("lajqi2012_")
    }
    study = {rule: n for rule, n in default.items() if rule != "all"}  # the fleet's all asks for its files
    assert member == study  # the module is the study workflow, rule for rule
    assert set(fleet) - {f"lajqi2012_{rule}" for rule in study} == {"all", "compare_fleet", "draw_fleet"}


def test_a_bad_fleet_stops_snakemake_before_any_job(tmp_path):
    workdir = make_project(tmp_path)
    (workdir / "bad.yaml").write_text(f"fleet: {{name: bad, vehicles: [{PAPER}, {PAPER}]}}\n")
    run = subprocess.run(
        [SNAKEMAKE, "-j1", "--configfile", "bad.yaml"],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert run.returncode == 2
    assert "Config error: fleet.vehicles[1]" in run.stderr and "same name" in run.stderr
    assert not (workdir / "results").exists()


def test_a_study_given_on_the_command_line_is_refused_in_a_fleet(tmp_path):
    workdir = make_project(tmp_path)
    (workdir / "two.yaml").write_text(f"fleet: {{name: two, vehicles: [{PAPER}, {CAR}]}}\n")
    run = subprocess.run(
        [SNAKEMAKE, "-n", "-j1", "--configfile", "two.yaml", "--config", "study=x"],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert run.returncode == 2
    assert "Config error: --config: study and vehicle are set per vehicle" in run.stderr


@pytest.fixture(scope="module")
def fleet_run(tmp_path_factory):
    workdir = make_project(tmp_path_factory.mktemp("fleet"))
    shutil.copytree(ROOT / ".test", workdir / ".test")
    (workdir / "fleet.yaml").write_text(f"fleet: {{name: tiny, vehicles: [{PAPER}, {CAR}]}}\n")
    run = subprocess.run(
        [SNAKEMAKE, "-j2", "--configfile", ".test/config.yaml", "fleet.yaml"],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=2 * TIMEOUT,
    )
    assert run.returncode == 0, run.stderr[-4000:]
    return workdir


@pytest.mark.slow
@pytest.mark.parametrize("study", ["tiny_lajqi2012", "tiny_passenger_car"])
def test_each_vehicle_is_a_whole_study_with_its_manifest(fleet_run, study):
    results = fleet_run / "results" / study
    for path in (
        "summary.md",
        "metrics.parquet",
        "sobol/indices.parquet",
        "figures/sobol_indices_linear.png",
    ):
        assert (results / path).is_file(), path
    manifest = json.loads((results / "run.json").read_text())
    assert (manifest["status"], manifest["config"]["study"]) == ("complete", study)
    assert manifest["config"]["vehicle"] == (PAPER if study.endswith("lajqi2012") else CAR)
    assert "fleet" not in manifest["config"]
    other = "passenger_car" if study.endswith("lajqi2012") else "lajqi2012"
    assert not any(name.startswith(other) for name in manifest["stages"])  # only this vehicle's jobs
    assert manifest["outputs"] and not manifest["missing_outputs"]
    verify = subprocess.run(
        [str(ROOT / ".venv/bin/qvm"), "runs", "verify", study], cwd=fleet_run, capture_output=True, text=True
    )
    assert verify.returncode == 0, verify.stdout + verify.stderr


@pytest.mark.slow
def test_the_fleet_summary_and_figures_compare_the_vehicles(fleet_run):
    fleet = fleet_run / "results" / "fleets" / "tiny"
    summary = (fleet / "summary.md").read_text()
    assert "# Fleet summary: tiny" in summary
    header = "| metric | tyre | speed [km/h] | lajqi2012 | passenger_car |"
    assert header in summary
    rows = [line for line in summary.splitlines() if line.startswith("| peak_body_acc | linear |")]
    assert len(rows) == 2 and all(re.search(r"(k_s|c_d|k_t|m_s|m_u) \d\.\d\d >", row) for row in rows)
    assert "## Where the importance of a parameter changes most between vehicles" in summary
    assert "min_tire_force, liftoff tyre" in summary  # the degenerate case is named, not ranked
    for tire in ("linear", "liftoff"):
        assert (fleet / "figures" / f"st_{tire}.png").stat().st_size > 10_000


@pytest.mark.slow
def test_a_finished_fleet_has_nothing_to_do(fleet_run):
    run = subprocess.run(
        [SNAKEMAKE, "-n", "-j1", "--configfile", ".test/config.yaml", "fleet.yaml"],
        cwd=fleet_run,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert run.returncode == 0 and "Nothing to be done" in run.stdout + run.stderr
