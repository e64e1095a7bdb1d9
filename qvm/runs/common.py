"""What every part of :mod:`qvm.runs` shares: the manifest layout's names, hashing, times, JSON, text tables."""

from __future__ import annotations

import hashlib
import json
import math
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pandas as pd

from qvm.store import atomic_path

__all__ = [
    "MANIFEST_FORMAT",
    "READABLE_FORMATS",
    "MANIFEST_NAME",
    "HISTORY_DIR",
    "REGISTRY_NAME",
    "STATUSES",
    "VOLATILE_KEYS",
    "STAGE_TIMING_KEYS",
    "NOT_OUTPUTS",
    "DAMAGED_DIR",
    "INTERMEDIATE_DIR",
    "RunError",
    "file_sha256",
    "canonical_json",
    "config_sha256",
    "utc_now",
    "iso",
    "parse_iso",
    "finite_or_none",
    "write_json",
    "format_table",
]

# /2: sampling.sampler and sampling.analyzer are records of the qvm functions that ran and the
# SALib functions they call (/1 had one line of text each, and named an analyzer that did not run)
# /3: each file record has written_by (the run that wrote the bytes), mtime_ns and ctime_ns; a run
# records new hashes only for the files it wrote (qvm.runs.integrity); previous_run,
# damaged_outputs; end_recorded/end_error when the end of a run could not be written
MANIFEST_FORMAT = "qvm-run-manifest/3"
READABLE_FORMATS = (
    "qvm-run-manifest/1",
    "qvm-run-manifest/2",
    MANIFEST_FORMAT,
)  # the registry lists older runs too
MANIFEST_NAME = "run.json"
HISTORY_DIR = "runs"  # results/<study>/runs/<run id>.json: every finished manifest
REGISTRY_NAME = "runs.parquet"
STATUSES = ("running", "complete", "partial", "incomplete", "failed", "interrupted")
# top-level manifest keys that differ between two runs of the same config on the same code
VOLATILE_KEYS = ("run_id", "started", "finished", "wall_time_s", "host", "previous_run")
# keys of each stage record that are timings
STAGE_TIMING_KEYS = ("started", "finished", "wall_time_s", "cpu_time_s", "max_rss_mib")
DAMAGED_DIR = (
    "damaged"  # results/<study>/damaged/<time>/<path>: damaged files moved aside (qvm.runs.integrity)
)
# files of a study folder that are not outputs of its jobs
NOT_OUTPUTS = (MANIFEST_NAME, HISTORY_DIR, "benchmarks", "report.html", DAMAGED_DIR)
INTERMEDIATE_DIR = "parts"  # results/<study>/parts/: the chunk files that later jobs gather
_HASH_BLOCK = 1 << 20  # [bytes] read size while hashing


class RunError(ValueError):
    """A run reference or manifest that cannot be used; the message says what was expected."""


def file_sha256(path) -> str:
    """Hex sha256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(_HASH_BLOCK), b""):
            digest.update(block)
    return digest.hexdigest()


def canonical_json(value) -> str:
    """JSON with sorted keys and no whitespace: the form that :func:`config_sha256` hashes."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str)


def config_sha256(config: dict) -> str:
    """Hex sha256 of a config's canonical JSON (key order and YAML layout do not matter)."""
    return hashlib.sha256(canonical_json(config).encode()).hexdigest()


def utc_now() -> datetime:
    """The current time, UTC."""
    return datetime.now(UTC)


def iso(moment: datetime) -> str:
    """ISO 8601 in UTC to the millisecond, ``Z`` for the zone: how manifests write times."""
    return moment.isoformat(timespec="milliseconds").replace("+00:00", "Z")


def parse_iso(text: str) -> datetime:
    """A time written by :func:`iso`."""
    return datetime.fromisoformat(text.replace("Z", "+00:00"))


def finite_or_none(value):
    """JSON has no NaN: undefined numbers (e.g. ST of a metric that never varies) become null."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def write_json(data: dict, path: Path) -> None:
    """Write a manifest atomically (:func:`qvm.store.atomic_path`), refusing NaN."""

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False, default=str) + "\n")


def _cell(value) -> str:
    if value is None or (isinstance(value, (float, np.floating)) and not math.isfinite(value)):
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (float, np.floating)):
        # four significant digits, without an exponent for forces of some kN [N]
        return f"{value:.0f}" if 1e4 <= abs(value) < 1e9 else f"{value:.4g}"
    return str(value)


def format_table(frame: pd.DataFrame) -> str:
    """Plain-text table (tabulate's ``plain``): text left-aligned, numbers right-aligned, NaN and None as '-'."""
    if frame.empty:
        return "(none)"
    align = [
        "right"
        if pd.api.types.is_numeric_dtype(frame[c]) and not pd.api.types.is_bool_dtype(frame[c])
        else "left"
        for c in frame
    ]
    cells = frame.map(_cell).astype(str)
    cells.columns = [str(c) for c in frame.columns]
    return cells.to_markdown(index=False, tablefmt="plain", colalign=align, disable_numparse=True)
