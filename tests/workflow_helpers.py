"""Helpers for the tests that run a very small Sobol study through Snakemake.

test_interrupt.py and test_reproducibility.py share one uninterrupted reference run (cached
per test session here) and compare every Parquet table of other runs with it: data, dtypes and
units, not bytes (Parquet files carry the writer's version and timestamps in no column, but
byte equality is not what a user needs).

The study is the Sobol stage only (samples, chunks, gathered metrics, indices): that is where
chunking, parallel jobs and interruptions can change anything. One speed, the linear tyre,
N = 16 (192 runs), 3 s at 1 ms, chunks of 48 samples (4 jobs).
"""

from __future__ import annotations

import base64
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pyarrow.dataset as ds
import pyarrow.parquet as pq

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
STUDY = "tiny"
CHUNK_SIZE = 48  # 192 samples: 4 chunks
TARGETS = [f"results/{STUDY}/sobol/indices.parquet"]
TIMEOUT = 600  # [s] for one snakemake invocation

CONFIG = """\
study: {study}
vehicle: config/vehicles/lajqi2012.yaml
speeds_kmh: [40]
tire_models: [linear]
simulation: {{dt: 0.001, duration: 3.0}}
verification: {{amplitude: 0.1, omega: 2.0, duration: 1.0}}
oat: {{speed_kmh: 40}}
sobol: {{n_base: 16, seed: 7, bootstrap: 20, chunk_size: {chunk_size}, timeseries_rate_hz: 50}}
figures: {{dpi: 50}}
"""

_RUNS: dict[tuple, Path] = {}


def make_project(dest: Path, chunk_size: int = CHUNK_SIZE) -> Path:
    """Copy the workflow into dest and write the tiny config as tiny.yaml."""
    dest.mkdir(parents=True, exist_ok=True)
    for item in ("Snakefile", "workflow", "config"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item)
    (dest / "tiny.yaml").write_text(CONFIG.format(study=STUDY, chunk_size=chunk_size))
    return dest


def command(*args, cores=2) -> list[str]:
    return [SNAKEMAKE, *TARGETS, f"-j{cores}", "--configfile", "tiny.yaml", *args]


def snakemake(workdir: Path, *args, cores=2, env=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        command(*args, cores=cores), cwd=workdir, capture_output=True, text=True, timeout=TIMEOUT, env=env
    )


def study_run(tmp_path_factory, *, chunk_size=CHUNK_SIZE, cores=2) -> Path:
    """An uninterrupted run, once per session for each (chunk_size, cores); its results dir."""
    key = (chunk_size, cores)
    if key not in _RUNS:
        workdir = make_project(tmp_path_factory.mktemp(f"study_c{chunk_size}_j{cores}"), chunk_size)
        run = snakemake(workdir, cores=cores)
        assert run.returncode == 0, run.stderr[-4000:]
        _RUNS[key] = workdir / "results" / STUDY
    return _RUNS[key]


def _sorted(frame: pd.DataFrame, keys) -> pd.DataFrame:
    keys = [k for k in keys if k in frame.columns]
    return frame.sort_values(keys, kind="stable", ignore_index=True) if keys else frame


def tables(results: Path) -> dict[str, tuple[pd.DataFrame, dict]]:
    """Every Parquet table under results/<study>/ as (data, units).

    Chunked families, whose file names depend on the chunk size, are read as one table each:
    the Sobol time series (a hive dataset) and the per-chunk metric parts.
    """
    out = {}
    series = results / "sobol" / "timeseries"
    if series.is_dir():
        table = ds.dataset(series, format="parquet", partitioning="hive").to_table()
        frame = table.to_pandas()
        for column in ("speed_kmh", "tire"):  # partition keys come back as dictionaries
            frame[column] = frame[column].astype(str)
        out["sobol/timeseries/"] = (
            _sorted(frame, ["speed_kmh", "tire", "sample", "t"]),
            _units(table.schema),
        )
    parts = sorted((results / "parts" / "sobol").glob("tire=*/speed_kmh=*/metrics-*.parquet"))
    if parts:
        frame = pd.concat([pq.read_table(p).to_pandas() for p in parts], ignore_index=True)
        out["parts/sobol/metrics-*"] = (
            _sorted(frame, ["tire", "speed_kmh", "sample"]),
            _units(pq.read_schema(parts[0])),
        )
    for path in sorted(results.rglob("*.parquet")):
        rel = path.relative_to(results).as_posix()
        skip = rel.startswith(("sobol/timeseries/", "runs")) or path.name.startswith(".") or path in parts
        if skip:  # chunked families above; hidden temp files; the run registry of qvm.tracking
            continue
        out[rel] = (pq.read_table(path).to_pandas(), _units(pq.read_schema(path)))
    return out


def _units(schema) -> dict:
    return {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in schema}


def differences(expected: Path, actual: Path) -> list[str]:
    """What differs between the tables of two results dirs (empty: identical data and units)."""
    a, b = tables(expected), tables(actual)
    problems = []
    if sorted(a) != sorted(b):
        problems.append(
            f"tables differ: only in expected {sorted(set(a) - set(b))}, only in actual {sorted(set(b) - set(a))}"
        )
    for name in sorted(set(a) & set(b)):
        (frame_a, units_a), (frame_b, units_b) = a[name], b[name]
        if units_a != units_b:
            problems.append(f"{name}: units {units_a} != {units_b}")
        try:
            pd.testing.assert_frame_equal(frame_a, frame_b, check_exact=True)
        except AssertionError as exc:
            problems.append(f"{name}: {str(exc)[:500]}")
    return problems


def leftover_temp_files(results: Path) -> list[Path]:
    """Temporary files of qvm.store.atomic_path that a killed writer left behind."""
    return sorted(p for p in results.rglob(".*.tmp"))


class _References(HTMLParser):
    def __init__(self):
        super().__init__()
        self.found = []

    def handle_starttag(self, tag, attrs):
        self.found += [f"<{tag} {name}={value!r}>" for name, value in attrs if name in ("src", "href")]


# an HTML page embedded in another as a data URI (how snakemake --report carries tables/*.html)
_EMBEDDED_HTML = re.compile(r"data:text/html;[^,\"']*base64,([A-Za-z0-9+/=]+)")


def external_references(html: str) -> list[str]:
    """The ``src=`` and ``href=`` attributes of a page and of the pages embedded in it that point
    to another file or address: anything but a ``data:`` URI or a ``#fragment``."""
    parser = _References()
    parser.feed(html)
    pages = [base64.b64decode(payload).decode() for payload in _EMBEDDED_HTML.findall(html)]
    found = [ref for ref in parser.found if not re.search(r"""=['"](data:|#)""", ref)]
    return found + [ref for page in pages for ref in external_references(page)]
