"""The resource model of a Sobol chunk job (qvm.study.resources): its batches and its requests."""

import ast
import collections
import copy
import itertools
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from qvm.kernels import layout
from qvm.study import resources
from qvm.study.config import decimation, load_config

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def paper_config():
    return load_config(ROOT / "config" / "config.yaml")


def _with(config, chunk_size=None, rate=None):
    config = copy.deepcopy(config)
    if chunk_size is not None:
        config["sobol"]["chunk_size"] = chunk_size
    if rate is not None:
        config["sobol"]["timeseries_rate_hz"] = rate
    return config


def test_lanes_are_imported_from_the_solver_layout_not_copied():
    tree = ast.parse(Path(resources.__file__).read_text())
    assigned = {
        target.id
        for node in ast.walk(tree)
        if isinstance(node, ast.Assign)
        for target in node.targets
        if isinstance(target, ast.Name)
    }
    imported = {
        (node.module, alias.name)
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom)
        for alias in node.names
    }
    assert "LANES" not in assigned and ("qvm.kernels.layout", "LANES") in imported
    assert resources.LANES == layout.LANES


def test_one_bytes_per_point_constant_serves_the_batch_and_the_request(paper_config, monkeypatch):
    # the workflow rules hold no copy of it ...
    for path in (ROOT / "workflow" / "rules").glob("*.smk"):
        text = path.read_text()
        assert "PER_POINT" not in text and "210e-6" not in text, path
    # ... and doubling it doubles the series term of the request and halves the batch
    small = _with(paper_config, chunk_size=256, rate=50)  # 256 runs x 601 points: one batch
    base = resources.BASE_MB + resources.MB_PER_SAMPLE * 256
    series_mb = resources.sobol_chunk_peak_mb(small) - base
    runs = resources.series_batch_runs(601)
    monkeypatch.setattr(resources, "SERIES_BYTES_PER_POINT", 2 * resources.SERIES_BYTES_PER_POINT)
    assert resources.sobol_chunk_peak_mb(small) - base == pytest.approx(2 * series_mb, rel=1e-12)
    assert abs(resources.series_batch_runs(601) - runs / 2) <= resources.LANES


@pytest.mark.parametrize("points", [2, 151, 601, 12001, 10**7])
def test_series_batch_is_whole_lanes_within_the_budget(points):
    runs = resources.series_batch_runs(points)
    assert runs % resources.LANES == 0 and runs >= resources.LANES
    assert (
        runs == resources.LANES
        or runs * points * resources.SERIES_BYTES_PER_POINT <= resources.SERIES_BATCH_BYTES
    )


def test_memory_grows_with_the_series_rate_and_is_capped_by_the_batch(paper_config):
    # chunks of 4096 runs (whole lanes) of 12 s at 1 ms: the whole chunk is one batch up to 5 Hz
    config = _with(paper_config, chunk_size=4096)
    rates = [0, 1, 2, 5, 10, 25, 50, 100, 200, 500, 1000]  # [Hz], each a whole decimation of 1 kHz
    configs = [_with(config, rate=rate) for rate in rates]
    peaks = [resources.sobol_chunk_peak_mb(c) for c in configs]
    points = [resources.stored_points(c["simulation"], decimation(c)) for c in configs]
    base = resources.BASE_MB + resources.MB_PER_SAMPLE * 4096
    cap = base + resources.SERIES_BATCH_BYTES / 1e6
    one_batch = [
        p for p, n in zip(peaks, points, strict=True) if 4096 * n * resources.SERIES_BYTES_PER_POINT <= 96e6
    ]
    assert peaks[0] == pytest.approx(base) and len(one_batch) == 4
    assert all(a < b for a, b in itertools.pairwise(one_batch))  # grows with the rate ...
    assert all(p <= cap for p in peaks)  # ... up to the batch
    requests = [resources.sobol_chunk_resources(c)["mem_mb"] for c in configs]
    assert requests[0] < max(requests)
    assert max(requests) <= resources.MEMORY_STEP_MB * math.ceil(
        resources.MEMORY_MARGIN * cap / resources.MEMORY_STEP_MB
    )


def test_the_paper_study_asks_what_the_readme_says(paper_config):
    # docs/guide/scaling.md, "Resources of each job": 768 MB and 17 min per chunk, twice that on the retry
    assert resources.sobol_chunk_resources(paper_config) == {"mem_mb": 768, "runtime": 17}
    assert resources.sobol_chunk_resources(paper_config, attempt=2) == {"mem_mb": 1536, "runtime": 34}
    assert resources.chunk_count(paper_config["sobol"]) == 1  # 12288 samples, chunks of 65536
    assert resources.chunk_count({**paper_config["sobol"], "chunk_size": 5000}) == 3


def test_the_modules_the_snakefile_imports_leave_the_heavy_ones_to_the_jobs():
    # the Snakefile imports these on every workflow start (workflow/rules/*.smk); numba belongs to
    # the jobs that simulate, the FFT to those that build a random road, SALib to those that
    # sample or analyse, the integrators to the spectral ride stage
    modules = "qvm.study.config, qvm.study.sources, qvm.vehicle.parameters, qvm.study.resources, qvm.stages.paper, qvm.stages.ride"
    heavy = ["numba", "scipy.fft", "scipy.integrate", "scipy.stats", "SALib", "matplotlib"]
    code = f"import sys, {modules}; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_largest_job_of_a_large_metrics_only_study_is_the_analysis(paper_config, tmp_path):
    # measured (benchmarks/bench_study.py --n 65536 --timeseries off --no-breakdown): the chunk
    # jobs peak at 339 MB, the analysis job, which holds every run's metrics, at 1.62 GB
    config = copy.deepcopy(paper_config)
    config["sobol"].update(n_base=65536, timeseries_rate_hz=0)
    assert resources.sobol_chunk_peak_mb(config) == pytest.approx(339, rel=0.1)
    assert resources.sobol_indices_peak_mb(config) == pytest.approx(1620, rel=0.1)
    line, _ = resources.disk_check(config, tmp_path / "results" / "lajqi2012")
    assert line.endswith(f"largest job ~{resources.sobol_indices_peak_mb(config):.0f} MB")
    # and the analysis job asks for it with the chunks' margin (workflow/rules/sobol.smk)
    # (2816 since peak_dlc, max_compression and max_extension joined the 7 metrics of that measurement)
    assert resources.job_request(resources.sobol_indices_peak_mb(config), 0)["mem_mb"] == 2816
    assert resources.job_request(resources.sobol_indices_peak_mb(paper_config), 0)["mem_mb"] == 512


def test_a_study_too_large_for_the_free_space_is_refused_naming_its_keys(paper_config, tmp_path, monkeypatch):
    free = resources.study_bytes(paper_config).total  # fits, but not with the margin
    monkeypatch.setattr(resources.shutil, "disk_usage", lambda path: shutil_usage(free))
    line, refusal = resources.disk_check(paper_config, tmp_path / "results" / "lajqi2012")
    # the one-at-a-time stage at the three study speeds (oat.speed_kmh): 401 MB measured by du -sh
    assert line == "study lajqi2012: about 417 MB stored (370 MB of Sobol series), largest job ~375 MB"
    assert refusal is not None
    assert all(key in refusal for key in resources.SIZE_KEYS) and "timeseries_rate_hz: 0" in refusal


def test_the_bytes_already_in_the_results_folder_count_as_written(paper_config, tmp_path, monkeypatch):
    # a rerun of a complete study: its files are there, and the disk is full
    monkeypatch.setattr(resources.shutil, "disk_usage", lambda path: shutil_usage(0))
    folder = tmp_path / "lajqi2012"
    (folder / "sobol").mkdir(parents=True)
    with open(folder / "sobol" / "part.parquet", "wb") as out:
        out.truncate(math.ceil(resources.study_bytes(paper_config).total))  # sparse: no real disk use
    assert resources.disk_check(paper_config, folder)[1] is None


def shutil_usage(free):
    """What shutil.disk_usage returns, for a disk with ``free`` bytes free."""
    return collections.namedtuple("usage", "total used free")(10**15, 10**15 - free, free)


def _all_channels(config):
    config = copy.deepcopy(config)
    config["sobol"]["timeseries_channels"] = "all"
    return config


def test_the_series_dominate_and_scale_with_n_base_and_rate(paper_config):
    every = resources.study_bytes(_all_channels(paper_config))
    assert every.series > 0.95 * every.total  # the issue's ~1 GB default, every channel stored
    assert resources.study_bytes(_with(paper_config, rate=0)).series == 0
    bigger = _all_channels(paper_config)
    bigger["sobol"]["n_base"] = 16384  # 17 GB in the issue
    assert resources.study_bytes(bigger).series == pytest.approx(16 * every.series, rel=1e-12)
    assert 16e9 < resources.study_bytes(bigger).total < 18e9


def test_the_default_stores_the_channels_of_the_time_resolved_indices_only(paper_config):
    assert resources.stored_channels(paper_config["sobol"]) == ["a_s", "f_tire", "travel"]
    every = resources.stored_channels(_all_channels(paper_config)["sobol"])
    assert every == [name for name in resources.CHANNEL_UNITS if name != "t"]
    needed, every = resources.study_bytes(paper_config), resources.study_bytes(_all_channels(paper_config))
    assert needed.tables == every.tables and needed.figures == every.figures
    assert 0.3 * every.series < needed.series < 0.4 * every.series  # 3 of the 10 channels, and t
    assert needed.series > 0.85 * needed.total  # the OAT series at three speeds are most of the rest


@pytest.mark.slow
def test_the_series_estimate_matches_the_stored_series_of_the_tiny_study(tmp_path_factory, monkeypatch):
    from workflow_helpers import STUDY, study_run

    results = study_run(tmp_path_factory)
    stored = sum(f.stat().st_size for f in (results / "sobol" / "timeseries").rglob("*.parquet"))
    monkeypatch.chdir(results.parents[1])  # the vehicle path is relative to the project
    config = load_config(f"{STUDY}.yaml")
    assert config["sobol"]["timeseries_channels"] == "needed"
    estimate = resources.study_bytes(config).series
    # calibrated on the default study, whose parts spread from -28 % (10 km/h) to +17 % (40 km/h)
    assert estimate == pytest.approx(stored, rel=0.25)


@pytest.mark.slow
@pytest.mark.parametrize("channels", ["needed", "all"])
def test_the_series_estimate_matches_a_stored_chunk(tmp_path, channels):
    # one 20 km/h chunk of the default study's design, every 96th sample (128 runs), as a chunk job
    # stores it: the per-channel bytes of the estimate against the bytes on disk
    from qvm.stages import paper as study

    config = load_config(ROOT / "config" / "config.yaml")
    config["sobol"]["timeseries_channels"] = channels
    config["speeds_kmh"], config["tire_models"] = [20], ["linear"]
    samples = tmp_path / "samples.parquet"
    study.make_sobol_samples(config["vehicle"], config["sobol"], samples)
    design = study.read_table(samples)
    study.write_table(design.iloc[::96].reset_index(drop=True), samples)
    series = tmp_path / "part-0000.parquet"
    study.run_sobol_chunk(
        ROOT / config["vehicle"], samples, config["road"], 20.0, "linear", config["simulation"], 0, 128,
        decimation(config), tmp_path / "metrics.parquet", series,
        channels=resources.stored_channels(config["sobol"]),
    )  # fmt: skip
    per_run = resources.study_bytes(config).series / resources._sobol_runs(config)
    assert per_run * 128 == pytest.approx(series.stat().st_size, rel=0.25)


def test_a_grouped_vehicle_sizes_the_chunks_by_its_smaller_design(tmp_path):
    """Three groups of five parameters: N (2G + 2) = 8 N runs, not 12 N; the chunk jobs, the
    manifest's sampling record and the disk estimate count the design that is sampled."""
    from qvm.runs.provenance import sampling
    from qvm.schemas import read_yaml_file
    from qvm.sensitivity.sobol import sobol_design, sobol_problem
    from qvm.vehicle.parameters import load_vehicle

    data = read_yaml_file(ROOT / "config" / "vehicles" / "lajqi2012.yaml")
    data["groups"] = {"stiffness": ["k_s", "k_t"], "masses": ["m_s", "m_u"]}
    vehicle = tmp_path / "grouped.yaml"
    vehicle.write_text(yaml.safe_dump(data))
    config = load_config(ROOT / "config" / "config.yaml")
    config["vehicle"] = str(vehicle)
    config["sobol"].update(n_base=64, chunk_size=100)
    runs = len(sobol_design(sobol_problem(load_vehicle(vehicle)), 64, second_order=True, seed=1))
    assert resources.design_factors(config) == 3 and runs == 64 * 8
    assert resources.chunk_count(config["sobol"], resources.design_factors(config)) == math.ceil(runs / 100)
    assert sampling(config)["samples_per_speed"] == runs
    ungrouped = load_config(ROOT / "config" / "config.yaml")
    ungrouped["sobol"].update(n_base=64, chunk_size=100)
    ratio = resources.study_bytes(config).series / resources.study_bytes(ungrouped).series
    assert ratio == pytest.approx(8 / 12, rel=1e-12)


def test_oat_speeds_take_a_number_or_a_list_and_name_the_figures():
    from qvm.study.layout import oat_figure_name, oat_speeds

    assert oat_speeds({"speed_kmh": 10}) == [10.0]
    assert oat_speeds({"speed_kmh": [10, 20, 40.5]}) == [10.0, 20.0, 40.5]
    speeds = [10.0, 20.0, 40.5]
    names = [oat_figure_name("fig12_oat_body_acceleration", v, speeds) for v in speeds]
    assert names == [
        "fig12_oat_body_acceleration",
        "fig12_oat_body_acceleration_v20",
        "fig12_oat_body_acceleration_v40.5",
    ]
