"""The summary and index tables of qvm.report, from small hand-made tables (no simulation).

The end-to-end check of the real study's summary is tests/test_workflow.py; here the templates
are exercised on cases the tiny study does not reach (one tyre model, every interval narrow).
"""

from pathlib import Path

import pandas as pd
import pytest
from workflow_helpers import external_references

from qvm import report
from qvm.columns import METRIC_NAMES
from qvm.parameters import PARAMETER_NAMES

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "config" / "vehicles" / "lajqi2012.yaml"
ST = {"k_s": 0.5, "c_d": 0.3, "k_t": 0.1, "m_s": 0.2, "m_u": 0.01}


@pytest.fixture
def tables(tmp_path):
    metrics = pd.DataFrame(
        [
            {"case": "speeds", "tire": "linear", "speed_kmh": v, **{m: 1.0 * k for m in METRIC_NAMES}}
            for k, v in ((1, 10.0), (2, 20.0))
        ]
    )
    indices = pd.DataFrame(
        [
            {"speed_kmh": v, "tire": "linear", "metric": "peak_body_acc", "parameter": p}
            | {"S1": ST[p], "S1_conf": 0.01, "ST": ST[p], "ST_conf": 0.02}
            for v in (10.0, 20.0)
            for p in PARAMETER_NAMES
        ]
    )
    s2 = pd.DataFrame(
        [{"speed_kmh": 10.0, "tire": "linear", "metric": "peak_body_acc", "parameter_i": "k_s"}]
    ).assign(parameter_j="c_d", S2=0.01, S2_conf=0.005)
    paths = {name: tmp_path / f"{name}.parquet" for name in ("metrics", "indices", "s2")}
    for name, frame in (("metrics", metrics), ("indices", indices), ("s2", s2)):
        frame.to_parquet(paths[name])
    return paths


def test_summary_of_one_tyre_model_with_narrow_intervals(tables, tmp_path):
    out = tmp_path / "summary.md"
    report.write_summary(VEHICLE, tables["metrics"], tables["indices"], out)
    text = out.read_text()
    assert text.startswith("# Study summary: ") and text.endswith(".\n")
    assert "| 20 | 2.000 | 2.00 | 2.000 | 2 | 2.00 | 2 | 2.0000 | 2.00 | 2.000 | 2 |" in text
    assert "| linear | 10 | k_s 0.500 ± 0.020, c_d 0.300 ± 0.020, m_s 0.200 ± 0.020, k_t 0.100" in text
    assert "Every S1 and ST confidence half-width is at most 0.05." in text
    # with one tyre model there is nothing to put side by side, and no Sobol metrics were given
    for absent in ("side by side", "How the ranking changes", "across the Sobol design", "N/2 and N"):
        assert absent not in text


def test_index_tables_are_one_self_contained_page(tables, tmp_path):
    out = tmp_path / "indices.html"
    report.write_index_tables(tables["indices"], tables["s2"], out)
    html = out.read_text()
    assert html.count("<table") == 2 and "<td>0.5000</td>" in html
    assert external_references(html) == []
