"""Reproducibility: the same config gives the same tables across reruns, -j1/-j2 and chunk sizes.

The Snakemake run (tests/workflow_helpers.py: the Sobol stage of a study with N = 16) compares
every Parquet table, data and units, of a -j1 run in chunks of 80 with an uninterrupted -j2 run
in chunks of 48, each from scratch in its own directory.
The chunk-size test in-process drives the Sobol stage's functions directly with chunks of 13,
48 and all 192 samples, for both tyre models, at no Snakemake cost.
"""

import ast
import importlib
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as ds
import pytest
from workflow_helpers import CHUNK_SIZE, ROOT, differences, leftover_temp_files, study_run

from qvm.sensitivity.sobol import n_sobol_samples
from qvm.stages import paper as study
from qvm.store import read_table

VEHICLE = ROOT / "config" / "vehicles" / "lajqi2012.yaml"
ROAD = {"length": 27.78, "bumps": [{"start": 11.11, "length": 1.39, "height": 0.05}, {"start": 23.61, "length": 1.39, "height": 0.10}]}  # fmt: skip
SIMULATION = {"dt": 0.001, "duration": 3.0}
SOBOL = {
    "n_base": 16,
    "second_order": True,
    "seed": 7,
    "bootstrap": 20,
    "bootstrap_seed": 8608,
    "confidence": 0.95,
    "metrics": ["peak_body_acc", "rms_body_acc", "peak_tire_force", "min_tire_force", "max_travel"],
}
DECIMATE = 20  # 50 Hz at 1 ms


def _sobol_stage(workdir: Path, tire: str, chunk_size: int):
    """Samples, every chunk, gathered metrics and indices at 40 km/h; returns the tables."""
    samples = workdir / "samples.parquet"
    study.make_sobol_samples(VEHICLE, SOBOL, samples)
    n = n_sobol_samples(SOBOL["n_base"], 5, SOBOL["second_order"])
    parts = []
    for chunk in range(-(-n // chunk_size)):
        metrics = workdir / f"metrics-{chunk:04d}.parquet"
        series = workdir / "series" / f"part-{chunk:04d}.parquet"
        study.run_sobol_chunk(
            VEHICLE, samples, ROAD, 40.0, tire, SIMULATION, chunk, chunk_size, DECIMATE, metrics, series
        )
        parts.append(metrics)
    gathered = workdir / "metrics.parquet"
    study.gather_sobol_metrics(parts, gathered)
    indices, s2 = workdir / "indices.parquet", workdir / "s2.parquet"
    study.analyze_sobol(VEHICLE, gathered, SOBOL, 40.0, tire, indices, s2)
    series = ds.dataset(workdir / "series", format="parquet").to_table().to_pandas()
    return {
        "metrics": read_table(gathered),
        "indices": read_table(indices),
        "s2": read_table(s2),
        "series": series.sort_values(["sample", "t"], ignore_index=True),
    }


@pytest.mark.parametrize("tire", ["linear", "liftoff"])
def test_chunk_size_changes_nothing_in_the_sobol_stage(tmp_path, tire):
    results = {}
    for size in (13, 48, 192):  # 13: 15 chunks, the last of 10, none a multiple of LANES
        workdir = tmp_path / f"c{size}"
        workdir.mkdir()
        results[size] = _sobol_stage(workdir, tire, size)
    reference = results[48]
    assert len(reference["metrics"]) == 192 and len(reference["series"]) == 192 * 151
    assert np.isfinite(reference["indices"]["ST"]).any()
    for size, tables in results.items():
        for name, frame in tables.items():
            pd.testing.assert_frame_equal(
                frame, reference[name], check_exact=True, obj=f"{name}, chunks of {size}"
            )


def _resource_model():
    """The chunk memory model and its names: qvm.study.resources, or qvm.stages.paper until that module lands."""
    try:
        model = importlib.import_module("qvm.study.resources")
        return model, model.LANES, model.SERIES_BYTES_PER_POINT
    except ModuleNotFoundError:
        return study, study._LANES, study._SERIES_BYTES_PER_POINT


def test_series_batches_change_nothing_and_bound_the_batch(tmp_path, monkeypatch):
    """A chunk simulated and written a batch at a time equals the chunk in one batch."""
    import pyarrow.parquet as pq

    model, _, bytes_per_point = _resource_model()
    (tmp_path / "whole").mkdir()
    whole = _sobol_stage(tmp_path / "whole", "liftoff", 192)
    runs = 64  # lanes of 32: 192 samples in 3 row groups
    monkeypatch.setattr(model, "SERIES_BATCH_BYTES", runs * 151 * bytes_per_point)
    assert model.series_batch_runs(151) == runs
    (tmp_path / "batched").mkdir()
    batched = _sobol_stage(tmp_path / "batched", "liftoff", 192)
    part = tmp_path / "batched" / "series" / "part-0000.parquet"
    assert pq.ParquetFile(part).metadata.num_row_groups == 192 // runs
    for name, frame in batched.items():
        pd.testing.assert_frame_equal(frame, whole[name], check_exact=True, obj=name)


def test_a_metrics_only_chunk_writes_metrics_and_an_empty_series_part(tmp_path):
    samples = tmp_path / "samples.parquet"
    study.make_sobol_samples(VEHICLE, SOBOL, samples)
    metrics, series = tmp_path / "metrics.parquet", tmp_path / "part-0000.parquet"
    study.run_sobol_chunk(VEHICLE, samples, ROAD, 40.0, "liftoff", SIMULATION, 0, 100, 0, metrics, series)
    assert len(read_table(metrics)) == 100 and read_table(series).empty


def _imports_lanes_from_the_layout(module) -> bool:
    """Whether a module takes LANES from qvm.kernels.layout (an import, not a copy of the number)."""
    tree = ast.parse(Path(module.__file__).read_text())
    return any(
        isinstance(node, ast.ImportFrom)
        and (node.module, node.level) in (("solve.layout", 1), ("qvm.kernels.layout", 0))
        and "LANES" in [alias.name for alias in node.names]
        for node in ast.walk(tree)
    )


def test_series_batch_is_whole_lanes_within_the_budget():
    from qvm.kernels import layout  # the kernel's lane count, importable without numba

    model, lanes, bytes_per_point = _resource_model()
    assert lanes == layout.LANES and _imports_lanes_from_the_layout(model), model.__name__
    for points in (2, 151, 601, 12001, 10**7):
        runs = model.series_batch_runs(points)
        assert runs % lanes == 0 and runs >= lanes
        assert runs == lanes or runs * points * bytes_per_point <= model.SERIES_BATCH_BYTES


# --- through Snakemake ----------------------------------------------------------------------


@pytest.mark.slow
def test_j1_in_other_chunks_gives_the_tables_of_j2(tmp_path_factory):
    """-j1 in chunks of 80 (80 + 80 + 32) against -j2 in chunks of 48, both from scratch.

    One run for three claims (rerun, -j1/-j2, chunk size) keeps the test cheap; the in-process
    test above tells a chunk-size difference apart from a scheduling one.
    """
    reference = study_run(tmp_path_factory)
    other = study_run(tmp_path_factory, chunk_size=80, cores=1)
    assert len(list((other / "sobol" / "timeseries").rglob("part-*.parquet"))) == 3
    assert len(list((reference / "sobol" / "timeseries").rglob("part-*.parquet"))) == 192 // CHUNK_SIZE
    assert differences(reference, other) == []
    assert leftover_temp_files(reference) == [] and leftover_temp_files(other) == []
