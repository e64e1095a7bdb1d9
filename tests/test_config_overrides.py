"""Settings changed from the command line, the guard of a study's results, and where a bad value came from.

qvm.study.sources resolves the config Snakemake merged from its layers (the Snakefile's
config/config.yaml, each --configfile, the --config overrides): the overrides are typed by the
schema, a vehicle file given as a config is named as such, a run that would replace a study's
results made with another vehicle file is refused, and a refusal names the layer that set the
key. The fast tests feed qvm what Snakemake's own parser makes of a --config argument
(``snakemake.cli.parse_config``); the slow ones run ``snakemake -n`` in a copy of the project.
"""

import inspect
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from snakemake.cli import parse_config
from snakemake.utils import update_config
from workflow_helpers import make_project

import qvm.runs
from qvm import schemas
from qvm.stages.checks import check_baseline, resolve
from qvm.study.config import ConfigError, load_config
from qvm.study.sources import OVERRIDES, ConfigSources

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
DEFAULTS = ROOT / "config" / "config.yaml"
PAPER = "config/vehicles/lajqi2012.yaml"
CAR = "config/vehicles/passenger_car.yaml"


def _sources(tmp_path, *files, config=()):
    """The layers of `snakemake --configfile <files> --config <config>`: config/config.yaml first.

    ``files`` are (name, YAML text) pairs written into tmp_path.
    """
    paths = []
    for name, text in files:
        (tmp_path / name).write_text(text)
        paths.append(tmp_path / name)
    return ConfigSources.read([DEFAULTS, *paths], parse_config(list(config)))


def _resolved(tmp_path, *files, config=(), results=None):
    sources = _sources(tmp_path, *files, config=config)
    return resolve(sources.merged(), sources, results_dir=results or tmp_path / "results")


@pytest.fixture(autouse=True)
def _at_the_project_root(monkeypatch):
    monkeypatch.chdir(ROOT)  # vehicle paths of a config are relative to the working directory


# --- what Snakemake does with --config (pinned: docs/guide/studies.md, "Changing settings", rests on it)


def test_snakemake_passes_config_values_below_the_top_level_as_strings():
    assert parse_config(["speeds_kmh=[20,40]"]) == {"speeds_kmh": ["20", "40"]}
    assert parse_config(["simulation={dt: 0.002}"]) == {"simulation": {"dt": "0.002"}}
    assert parse_config(["sobol={second_order: false}"]) == {"sobol": {"second_order": "false"}}
    # the top level is typed (int, float, True/False), except lower-case booleans
    assert parse_config(["study=x", "replace_results=true"]) == {"study": "x", "replace_results": "true"}


def test_snakemake_refuses_a_dotted_key_before_the_workflow_is_read():
    """`--config sobol.n_base=1024` cannot be made to work from the workflow: cli.parse_config
    refuses the key (regex [a-zA-Z_][\\w-]*\\w$) while parsing the command line."""
    with pytest.raises(ValueError, match="Config entry must start with a valid identifier"):
        parse_config(["sobol.n_base=1024"])


def test_snakemake_merges_a_mapping_key_by_key_and_replaces_a_list():
    config = {"sobol": {"n_base": 1024, "seed": 1}, "speeds_kmh": [10, 20, 40]}
    update_config(config, {"sobol": {"n_base": 64}, "speeds_kmh": [20]})
    assert config == {"sobol": {"n_base": 64, "seed": 1}, "speeds_kmh": [20]}


def test_the_snakemake_internals_of_common_smk_exist():
    """workflow/rules/common.smk reads these to tell the layers apart; its comment says why."""
    import snakemake.api  # noqa: F401  (first: snakemake.workflow and snakemake.dag import each other)
    from snakemake.settings.types import ConfigSettings
    from snakemake.workflow import Workflow

    assert {"config", "configfiles", "replace_workflow_config"} <= set(ConfigSettings.__dataclass_fields__)
    assert "config_settings" in Workflow.__dataclass_fields__
    assert isinstance(inspect.getattr_static(Workflow, "overwrite_configfiles"), property)
    source = inspect.getsource(Workflow)
    assert "self.configfiles = list(self.config_settings.configfiles)" in source  # given ones first
    assert "self.configfiles.append(fp)" in source  # then the Snakefile's


# --- the overrides typed by the schema ------------------------------------------------------------


@pytest.mark.parametrize(
    ("argument", "key", "expected"),
    [
        ("speeds_kmh=[20,40]", ("speeds_kmh",), [20, 40]),
        ("speeds_kmh=[12.5, 40]", ("speeds_kmh",), [12.5, 40]),
        ("simulation={dt: 0.002}", ("simulation",), {"dt": 0.002, "duration": 12.0, "settle": None}),
        ("sobol={n_base: 64, second_order: false}", ("sobol", "n_base"), 64),
        ("sobol={n_base: 64, second_order: false}", ("sobol", "second_order"), False),
        ("sobol={n_base: 64, second_order: False}", ("sobol", "seed"), 20120901),
        (
            "road={bumps: [{start: 5, length: 2, height: -0.05}]}",
            ("road", "bumps"),
            [{"start": 5, "length": 2, "height": -0.05}],
        ),
        ("replace_results=true", ("study",), "lajqi2012"),
        ("road={type: iso8608, class: C, length: 200, seed: 3}", ("road", "seed"), 3),
        ("roads={b: {type: iso8608, class: B, length: 200, seed: 3}}", ("roads", "b", "length"), 200),
    ],
    ids=[
        "list",
        "list-float",
        "mapping-merged",
        "integer",
        "boolean",
        "other-keys-kept",
        "list-of-mappings",
        "top-level-boolean",
        "road-type",
        "roads-entry",
    ],
)
def test_overrides_are_typed_by_the_schema(tmp_path, argument, key, expected):
    config = _resolved(tmp_path, config=[argument])
    value = config
    for part in key:
        value = value[part]
    assert value == expected
    assert type(value) is type(expected)  # 20 stays an int: speed labels (file names) do not change
    assert "replace_results" not in config  # a permission of the run, not part of the study


def test_a_string_key_is_never_typed():
    typed = schemas.typed_strings({"study": "2024", "vehicle": "1", "tire_models": ["linear"]}, "config")
    assert typed == {"study": "2024", "vehicle": "1", "tire_models": ["linear"]}


@pytest.mark.parametrize(
    ("value", "kind", "expected"),
    [("20", "number", 20), ("-0.5", "number", -0.5), ("1e-3", "number", 1e-3), ("64", "integer", 64)]
    + [
        ("64.0", "integer", "64.0"),
        ("fast", "number", "fast"),
        ("TRUE", "boolean", True),
        ("yes", "boolean", "yes"),
    ],
)
def test_a_string_is_typed_as_the_schema_says_or_kept(value, kind, expected):
    key = {"number": "oat", "integer": "sobol", "boolean": "sobol"}[kind]
    inner = {"number": "speed_kmh", "integer": "n_base", "boolean": "second_order"}[kind]
    assert schemas.typed_strings({key: {inner: value}}, "config") == {key: {inner: expected}}


def test_a_string_in_a_config_file_is_not_typed(tmp_path):
    """A file is parsed by a full YAML parser: a quoted number is what its author wrote."""
    with pytest.raises(ConfigError, match=r"study\.yaml: key 'speeds_kmh\.0': '20' is not of type 'number'"):
        _resolved(tmp_path, ("study.yaml", "speeds_kmh: ['20']\n"))


# --- where a bad value came from -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("files", "config", "starts"),
    [
        ((), ["speeds_kmh=[20,fast]"], "--config: key 'speeds_kmh.1': 'fast' is not of type 'number'"),
        ((("study.yaml", "speeds_kmh: [20, fast]\n"),), [], "{tmp}/study.yaml: key 'speeds_kmh.1'"),
        ((("study.yaml", "speeds_kmh: [20, fast]\n"),), ["speeds_kmh=[0]"], "--config: key 'speeds_kmh.0'"),
        ((), ["sobol={n_base: 100}"], "--config: key 'sobol.n_base' = 100 must be a power of two"),
        ((), ["sobol={nbase: 64}"], "--config: key 'sobol': Additional properties"),
        (
            (),
            ["speeds_kmh=20,40"],
            "--config: key 'speeds_kmh': '20,40' is not of type 'array'; expected a list",
        ),
        ((), ["sobol={n_base:64}"], "--config: key 'sobol'"),
    ],
    ids=["override", "file", "override-over-file", "cross-key", "unknown", "not-a-list", "no-space"],
)
def test_a_refusal_names_the_layer_that_set_the_key(tmp_path, files, config, starts):
    with pytest.raises(ConfigError) as refused:
        _resolved(tmp_path, *files, config=config)
    message = str(refused.value)
    assert message.startswith(starts.format(tmp=tmp_path)), message
    assert "config/config.yaml," not in message  # not every file read, when one layer set it


def test_the_no_space_slip_says_what_to_write(tmp_path):
    with pytest.raises(ConfigError, match=r"YAML needs a space after the colon: \{n_base: 64\}"):
        _resolved(tmp_path, config=["sobol={n_base:64}"])


def test_a_rule_over_two_layers_names_each(tmp_path):
    with pytest.raises(ConfigError) as refused:
        _resolved(tmp_path, config=["simulation={dt: 0.0007}"])  # 12 s is not a whole number of steps
    assert str(refused.value).startswith(
        "config/config.yaml (simulation.duration); --config (simulation.dt): key 'simulation.duration' = 12.0 s"
    )


def test_origin_follows_the_merge(tmp_path):
    sources = _sources(tmp_path, ("study.yaml", "road: {bumps: [{start: 1, length: 1, height: 0.1}]}\n"))
    study = f"{tmp_path}/study.yaml"
    assert sources.origin("road.bumps.0.length") == [study]  # a list is set whole
    assert sources.origin("road.length") == ["config/config.yaml"]
    assert sources.origin("road") == ["config/config.yaml", study]
    assert sources.origin("replace_results") == []  # no layer: the schema's default
    assert sources.label("replace_results") == f"config/config.yaml, {study}"  # none: every layer
    with_override = _sources(tmp_path, ("study.yaml", "speeds_kmh: [10]\n"), config=["road={length: 40}"])
    assert with_override.origin("road.length") == [OVERRIDES]
    assert with_override.label("simulation.duration", "speeds_kmh", "road.length", "oat.speed_kmh") == (
        f"config/config.yaml (simulation.duration, oat.speed_kmh); {study} (speeds_kmh); --config (road.length)"
    )


# --- a vehicle file where a config belongs -----------------------------------------------------------


def test_a_vehicle_file_given_as_a_config_is_named_as_such(tmp_path):
    sources = ConfigSources.read([DEFAULTS, ROOT / CAR])
    with pytest.raises(ConfigError) as refused:
        resolve(sources.merged(), sources, results_dir=tmp_path)
    message = str(refused.value)
    assert message.startswith(f"{CAR}: this looks like a vehicle file")
    assert f"pass it as --config vehicle={CAR}" in message and "set vehicle:" in message
    assert "Additional properties" not in message


def test_qvm_check_of_a_vehicle_file_says_so_too():
    with pytest.raises(ConfigError, match=r"passenger_car\.yaml: this looks like a vehicle file"):
        load_config(CAR)


def test_a_study_file_with_parameters_is_not_taken_for_a_vehicle_file(tmp_path):
    with pytest.raises(ConfigError, match="Additional properties"):  # a typo'd study file, not a vehicle
        _resolved(tmp_path, ("study.yaml", "study: x\nparameters: {}\nname: y\n"))


# --- the guard of a study's results --------------------------------------------------------------------


@pytest.fixture
def results_of_the_paper(tmp_path):
    """results/lajqi2012/run.json of a run with the paper's vehicle, written by qvm.runs."""
    results = tmp_path / "results"
    qvm.runs.start_run(load_config(DEFAULTS), configfiles=[DEFAULTS], results_dir=results, workflow_dir=ROOT)
    return results


def test_another_vehicle_over_a_studys_results_is_refused_naming_both(tmp_path, results_of_the_paper):
    with pytest.raises(ConfigError) as refused:
        _resolved(tmp_path, config=[f"vehicle={CAR}"], results=results_of_the_paper)
    message = str(refused.value)
    assert message.startswith(f"--config (vehicle); config/config.yaml (study): key 'vehicle' = {CAR}")
    for part in (
        PAPER,
        f"{results_of_the_paper}/lajqi2012/",
        "--config study=passenger_car",
        "replace_results=true",
    ):
        assert part in message


@pytest.mark.parametrize(
    "config",
    [[f"vehicle={CAR}", "study=passenger_car"], [f"vehicle={CAR}", "replace_results=true"], []],
    ids=["own-study", "replace", "same-vehicle"],
)
def test_a_study_name_of_its_own_or_the_flag_or_the_same_vehicle_passes(
    tmp_path, results_of_the_paper, config
):
    resolved = _resolved(tmp_path, config=config, results=results_of_the_paper)
    assert "replace_results" not in resolved


def test_the_guard_compares_content_and_path(tmp_path, results_of_the_paper):
    config = load_config(DEFAULTS)
    copy = tmp_path / "same_content.yaml"
    shutil.copy(ROOT / PAPER, copy)
    check_baseline({**config, "vehicle": str(copy)}, results_dir=results_of_the_paper)  # same vehicle
    # the study's own vehicle file edited in place: Snakemake reruns what depends on it
    manifest = results_of_the_paper / "lajqi2012" / "run.json"
    record = json.loads(manifest.read_text())
    record["vehicle"]["sha256"] = "0" * 64
    manifest.write_text(json.dumps(record))
    check_baseline(config, results_dir=results_of_the_paper)
    with pytest.raises(ConfigError, match="were made with another vehicle"):
        check_baseline({**config, "vehicle": CAR}, results_dir=results_of_the_paper)


def test_no_manifest_no_guard(tmp_path):
    config = {**load_config(DEFAULTS), "vehicle": CAR}
    check_baseline(config, results_dir=tmp_path / "results")  # a fresh study
    (tmp_path / "results" / "lajqi2012").mkdir(parents=True)
    (tmp_path / "results" / "lajqi2012" / "run.json").write_text("not a manifest")
    check_baseline(config, results_dir=tmp_path / "results")  # unreadable: nothing recorded to keep


# --- through Snakemake ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    """A copy of the workflow with the suite's tiny config (tiny.yaml, study 'tiny')."""
    return make_project(tmp_path_factory.mktemp("overrides"))


def _dry_run(project, *arguments):
    command = [SNAKEMAKE, "-n", "-j1", "--configfile", "tiny.yaml", *arguments]
    return subprocess.run(command, cwd=project, capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_snakemake_takes_the_common_overrides(project):
    run = _dry_run(
        project, "--config", "speeds_kmh=[40,60]", "simulation={dt: 0.002}", "sobol={second_order: false}"
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "results/tiny/speeds/v40.parquet" in run.stdout and "results/tiny/speeds/v60.parquet" in run.stdout


@pytest.mark.slow
def test_snakemake_prints_a_refusal_alone_naming_its_layer(project):
    run = _dry_run(project, "--config", "speeds_kmh=[20,fast]")
    assert run.returncode == 2
    assert run.stderr.strip() == (
        "Config error: --config: key 'speeds_kmh.1': 'fast' is not of type 'number' (Vehicle speed [km/h])"
    )
    assert "common.smk" not in run.stdout + run.stderr and "Traceback" not in run.stdout + run.stderr
    assert not (project / "results").exists()


@pytest.mark.slow
def test_snakemake_names_a_vehicle_file_given_as_a_configfile(project):
    run = _dry_run(project, CAR)  # --configfile tiny.yaml CAR: one flag, both files read
    assert run.returncode == 2
    assert run.stderr.startswith(f"Config error: {CAR}: this looks like a vehicle file")


@pytest.mark.slow
def test_snakemake_dotted_key_fails_in_snakemake_and_the_mapping_form_works(project):
    dotted = _dry_run(project, "--config", "sobol.n_base=128")
    assert (
        dotted.returncode == 1
        and "Config entry must start with a valid identifier" in dotted.stdout + dotted.stderr
    )
    mapping = _dry_run(project, "--config", "sobol={n_base: 128}")
    assert mapping.returncode == 0 and "sobol_chunk" in mapping.stdout


@pytest.mark.slow
def test_snakemake_guards_the_results_of_a_study(tmp_path):
    project = make_project(tmp_path)
    subprocess.run(  # the manifest of a run of the tiny study with the paper's vehicle
        [
            sys.executable,
            "-c",
            "import qvm.study.config, qvm.runs; qvm.runs.start_run(qvm.study.config.load_config('tiny.yaml'))",
        ],
        cwd=project,
        check=True,
        timeout=120,
    )
    refused = _dry_run(project, "--config", f"vehicle={CAR}")
    assert refused.returncode == 2 and "Job stats" not in refused.stdout
    assert refused.stderr.startswith(
        f"Config error: --config (vehicle); tiny.yaml (study): key 'vehicle' = {CAR}"
    )
    assert PAPER in refused.stderr and "replace_results=true" in refused.stderr
    for way_on in ("study=tiny_car", "replace_results=true"):
        run = _dry_run(project, "--config", f"vehicle={CAR}", way_on)
        assert run.returncode == 0, run.stderr[-2000:]
