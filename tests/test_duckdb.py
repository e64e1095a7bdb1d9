"""The results read by another tool: DuckDB's SQL straight on the Parquet files (docs/guide/results.md,
"Reading results with other tools").

On the shared Sobol-stage run of tests/workflow_helpers.py: the indices, the hive-partitioned
time series joined with the full-rate metrics, and the registry of runs that ``qvm runs`` writes.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from workflow_helpers import study_run

from qvm.cli.main import main
from qvm.store import read_table

duckdb = pytest.importorskip("duckdb", reason="duckdb is not installed (a test dependency)")

pytestmark = pytest.mark.slow
# the stored series are float32: a value rounds to nearest, within half an ulp, 2**-24 relative
FLOAT32_ROUNDING = float(np.finfo(np.float32).eps) / 2


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    return study_run(tmp_path_factory)


@pytest.fixture()
def sql(results):
    """DuckDB in the results folder: ``sql(query)`` returns a DataFrame."""
    con = duckdb.connect()
    con.execute(f"set file_search_path = '{results}'")
    yield lambda query: con.sql(query).df()
    con.close()


def test_the_indices_are_a_table_for_sql(sql, results):
    top = sql(
        """
        select speed_kmh, tire, metric, arg_max(parameter, ST) as parameter, max(ST) as ST
        from 'sobol/indices.parquet' where ST is not null
        group by all order by all
        """
    )
    indices = read_table(results / "sobol" / "indices.parquet").dropna(subset=["ST"])
    expected = indices.loc[indices.groupby(["speed_kmh", "tire", "metric"])["ST"].idxmax()]
    expected = expected[["speed_kmh", "tire", "metric", "parameter", "ST"]].sort_values(
        ["speed_kmh", "tire", "metric"]
    )
    pd.testing.assert_frame_equal(top, expected.reset_index(drop=True), check_dtype=False)


def test_the_hive_partitioned_series_join_the_metrics_of_the_same_runs(sql, results):
    peaks = sql(
        """
        with series as (
          select speed_kmh, tire, sample, max(abs(a_s)) as stored_peak, count(*) as points
          from read_parquet('sobol/timeseries/*/*/*.parquet', hive_partitioning = true)
          group by all
        )
        select s.*, m.peak_body_acc
        from series s join 'sobol/metrics.parquet' m using (speed_kmh, tire, sample)
        order by speed_kmh, tire, sample
        """
    )
    metrics = read_table(results / "sobol" / "metrics.parquet")
    assert len(peaks) == len(metrics)  # every run's series found its metrics row, once
    manifest = json.loads((results / "run.json").read_text())
    simulation, rate = manifest["config"]["simulation"], manifest["config"]["sobol"]["timeseries_rate_hz"]
    assert (peaks["points"] == round(simulation["duration"] * rate) + 1).all()
    # the stored series are every k-th full-rate point, so their peak cannot exceed the metric's
    assert (peaks["stored_peak"] <= peaks["peak_body_acc"] * (1 + FLOAT32_ROUNDING)).all()


def test_the_registry_of_runs_is_a_table_for_sql(sql, results, capsys):
    assert main(["runs", "--results", str(results.parent)]) == 0
    capsys.readouterr()
    runs = sql("select study, run_id, status, n_base, seed from '../runs.parquet' where current")
    manifest = json.loads((results / "run.json").read_text())
    assert runs.to_dict("records") == [
        {
            "study": manifest["study"],
            "run_id": manifest["run_id"],
            "status": "partial",  # the shared run asks for the Sobol indices only
            "n_base": manifest["config"]["sobol"]["n_base"],
            "seed": manifest["config"]["sobol"]["seed"],
        }
    ]
