"""What differs between two runs (``qvm runs compare A B``): keys, files, metrics and ST indices.

Metrics are in SI units as in :mod:`qvm.outputs` (accelerations [m/s^2], forces [N], travel [m],
times [s]); speeds [km/h].
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .common import format_table
from .registry import effective_status, resolve_run

__all__ = ["flat_differences", "Comparison", "compare_runs", "format_comparison", "comparison_figure"]

_MISSING = "(absent)"
_INDEX_COLUMNS = [
    "speed_kmh",
    "tire",
    "metric",
    "parameter",
    "ST_A",
    "ST_conf_A",
    "ST_B",
    "ST_conf_B",
    "B - A",
]


def _flatten(value, prefix="") -> dict:
    """Dotted keys of nested mappings; lists of mappings get ``[i]``, other lists stay whole."""
    if isinstance(value, dict):
        out = {}
        for key, sub in value.items():
            out.update(_flatten(sub, f"{prefix}.{key}" if prefix else str(key)))
        return out
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        out = {}
        for i, sub in enumerate(value):
            out.update(_flatten(sub, f"{prefix}[{i}]"))
        return out
    return {prefix: value}


def flat_differences(a, b) -> list[tuple[str, object, object]]:
    """Keys whose values differ between two nested mappings: ``(key, value in a, value in b)``.

    Keys present on one side only appear with ``"(absent)"`` on the other. Numbers compare by
    value (``1 == 1.0``).
    """
    fa, fb = _flatten(a or {}), _flatten(b or {})
    out = []
    for key in sorted(set(fa) | set(fb)):
        va, vb = fa.get(key, _MISSING), fb.get(key, _MISSING)
        if va != vb:
            out.append((key, va, vb))
    return out


@dataclass
class Comparison:
    """What differs between two runs (see :func:`compare_runs`)."""

    a: dict
    b: dict
    config: list
    vehicle: list
    versions: list
    code: list
    sampling: list
    outputs: dict
    metrics: pd.DataFrame
    indices: pd.DataFrame


def _metric_frame(m: dict) -> pd.DataFrame:
    reference = ((m.get("headline") or {}).get("reference")) or []
    rows = [
        {"speed_kmh": r["speed_kmh"], "tire": r.get("tire", "linear"), "metric": metric, "value": value}
        for r in reference
        for metric, value in r.items()
        if metric not in ("speed_kmh", "tire")
    ]
    return pd.DataFrame(rows, columns=["speed_kmh", "tire", "metric", "value"])


def _index_frame(m: dict) -> pd.DataFrame:
    columns = ["speed_kmh", "tire", "metric", "parameter", "ST", "ST_conf"]
    rows = [
        {c: r.get(c, "linear" if c == "tire" else None) for c in columns} for r in (m.get("indices") or [])
    ]
    return pd.DataFrame(rows, columns=columns)


def _sort_key():
    """Sort key of the tables: tyre models (the paper's linear one first), metrics and parameters in
    their defined order; speeds by value."""
    from ..columns import METRIC_UNITS
    from ..parameters import PARAMETER_NAMES

    rank = {name: i for i, name in enumerate(["linear", "liftoff", *METRIC_UNITS, *PARAMETER_NAMES])}
    return lambda column: (
        column if column.name == "speed_kmh" else column.map(lambda v: rank.get(v, len(rank)))
    )


def _metric_table(a: dict, b: dict) -> pd.DataFrame:
    from ..columns import METRIC_UNITS

    merged = _metric_frame(a).merge(
        _metric_frame(b), on=["speed_kmh", "tire", "metric"], how="outer", suffixes=("_a", "_b"), sort=False
    )
    metrics = merged.rename(columns={"value_a": "A", "value_b": "B"})
    metrics.insert(3, "unit", metrics["metric"].map(lambda k: METRIC_UNITS.get(k, "")))
    metrics[["A", "B"]] = metrics[["A", "B"]].astype(float)
    metrics["B - A"] = metrics["B"] - metrics["A"]
    with np.errstate(divide="ignore", invalid="ignore"):
        metrics["(B - A)/|A|"] = metrics["B - A"] / metrics["A"].abs()
    return metrics.sort_values(["tire", "metric", "speed_kmh"], key=_sort_key(), ignore_index=True)


def _index_table(a: dict, b: dict) -> pd.DataFrame:
    indices = _index_frame(a).merge(
        _index_frame(b),
        on=["speed_kmh", "tire", "metric", "parameter"],
        how="outer",
        suffixes=("_A", "_B"),
        sort=False,
    )
    indices = indices.astype({"ST_A": float, "ST_B": float, "ST_conf_A": float, "ST_conf_B": float})
    indices["B - A"] = indices["ST_B"] - indices["ST_A"]
    return indices[_INDEX_COLUMNS].sort_values(
        ["tire", "metric", "speed_kmh", "parameter"], key=_sort_key(), ignore_index=True
    )


def _output_states(a: dict, b: dict) -> dict:
    outs_a, outs_b = a.get("outputs", {}), b.get("outputs", {})
    common = sorted(set(outs_a) & set(outs_b))
    return {
        "same": [p for p in common if outs_a[p]["sha256"] == outs_b[p]["sha256"]],
        "different": [p for p in common if outs_a[p]["sha256"] != outs_b[p]["sha256"]],
        "only_a": sorted(set(outs_a) - set(outs_b)),
        "only_b": sorted(set(outs_b) - set(outs_a)),
    }


def _vehicle_view(m: dict) -> dict:
    return {"sha256": m["vehicle"].get("sha256"), **(m["vehicle"].get("data") or {})}


def compare_runs(ref_a: str, ref_b: str, results_dir="results") -> Comparison:
    """Compare two runs: config keys, vehicle, versions, code, outputs, metrics, ST indices.

    Parameters
    ----------
    ref_a, ref_b : str
        Run ids, unique prefixes or study names (see :func:`qvm.runs.resolve_run`).

    Returns
    -------
    Comparison
        ``config``, ``vehicle``, ``versions``, ``code``, ``sampling``: lists of
        ``(key, value in A, value in B)`` for the keys that differ. ``outputs``: output files
        (paths in the study folder) that are ``same``, ``different``, ``only_a``, ``only_b``.
        ``metrics``: speed_kmh, tire, metric, unit, A, B, B - A, (B - A)/|A| of the reference
        vehicle over the bumps. ``indices``: speed_kmh, tire, metric, parameter, ST and its
        confidence half-width in A and B, and B - A.
    """
    a, b = resolve_run(ref_a, results_dir), resolve_run(ref_b, results_dir)
    return Comparison(
        a=a,
        b=b,
        config=flat_differences(a.get("config"), b.get("config")),
        vehicle=flat_differences(_vehicle_view(a), _vehicle_view(b)),
        versions=flat_differences(a.get("versions"), b.get("versions")),
        code=flat_differences(a.get("code"), b.get("code")),
        sampling=flat_differences(a.get("sampling"), b.get("sampling")),
        outputs=_output_states(a, b),
        metrics=_metric_table(a, b),
        indices=_index_table(a, b),
    )


def _short(value, width=48) -> str:
    text = json.dumps(value, default=str) if not isinstance(value, str) else value
    return text if len(text) <= width else text[: width - 3] + "..."


def _indent(text: str, by: str = "  ") -> str:
    return "\n".join(by + line for line in text.splitlines())


def _differences_block(title: str, rows: list) -> list[str]:
    if not rows:
        return [f"{title}: identical", ""]
    frame = pd.DataFrame([(k, _short(va), _short(vb)) for k, va, vb in rows], columns=["key", "A", "B"])
    return [f"{title} ({len(rows)} differ)", _indent(format_table(frame)), ""]


def format_comparison(comparison: Comparison) -> str:
    """The comparison as text (what ``qvm runs compare`` prints)."""
    lines = []
    for label, m in (("A", comparison.a), ("B", comparison.b)):
        name = ((m.get("vehicle") or {}).get("data") or {}).get("name", "?")
        lines.append(
            f"{label}: {m['run_id']}  study {m.get('study')}  {effective_status(m)}  "
            f"config {m.get('config_sha256', '')[:12]}  vehicle {name}"
        )
    lines.append("")
    lines += _differences_block("config", comparison.config)
    lines += _differences_block("vehicle", comparison.vehicle)
    lines += _differences_block("package versions", comparison.versions)
    lines += _differences_block("code", comparison.code)
    o = comparison.outputs
    lines += [
        f"outputs: {len(o['same'])} identical, {len(o['different'])} different, "
        f"{len(o['only_a'])} only in A, {len(o['only_b'])} only in B",
        "",
    ]
    for title, table in (
        ("headline metrics, reference vehicle over the bumps", comparison.metrics),
        ("total Sobol indices ST (conf: confidence half-width)", comparison.indices),
    ):
        if not table.empty:
            lines += [title, _indent(format_table(table)), ""]
    return "\n".join(lines).rstrip() + "\n"


def comparison_figure(comparison: Comparison, path, *, dpi=120) -> Path:
    """The two runs' ST indices per metric and speed, side by side (one PNG)."""
    from ..plots import st_comparison_figure

    labels = []
    for m in (comparison.a, comparison.b):
        name = ((m.get("vehicle") or {}).get("data") or {}).get("name", "")
        labels.append(f"{m.get('study')}: {name}" if name else str(m.get("study")))
    return st_comparison_figure(
        _index_frame(comparison.a),
        _index_frame(comparison.b),
        path,
        labels=labels,
        title="Total Sobol indices ST of two runs, with confidence intervals",
        dpi=dpi,
    )
