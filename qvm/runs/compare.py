"""What differs between two runs (``qvm runs compare A B``): keys, files, metrics and ST indices.

Metrics are in SI units as in :mod:`qvm.measures.outputs` (accelerations [m/s^2], forces [N], travel [m],
times [s]); speeds [km/h].
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from qvm.measures.columns import ALL_METRIC_UNITS, HEADLINE_METRICS, format_metric, tire_order, with_unit
from qvm.runs.common import file_sha256, format_table
from qvm.runs.registry import effective_status, resolve_run
from qvm.sensitivity.degenerate import degenerate_metrics
from qvm.vehicle.parameters import PARAMETER_NAMES

__all__ = [
    "flat_differences",
    "Comparison",
    "compare_runs",
    "format_comparison",
    "headline_side_by_side",
    "comparison_figure",
]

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
HEADER_ROWS = 5  # entries per list in the header of the text: the largest changes, first
SOBOL_METRICS = "sobol/metrics.parquet"  # a run's Sobol metrics, in its study folder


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
    degenerate: dict = field(default_factory=dict)
    """Reason by (tire, metric, speed_kmh) of the cases whose metric is degenerate in A or B
    (:func:`qvm.sensitivity.degenerate.degenerate_metrics`), e.g. ``"A: 0 N in 98.8 % of runs"``."""
    missing: list = field(default_factory=list)
    """One line per run that is not a whole result: its status and what it lacks (headline
    metrics, Sobol indices, outputs never written or damaged), e.g. ``"B: failed run ..."``."""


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

    rank = {name: i for i, name in enumerate(["linear", "liftoff", *ALL_METRIC_UNITS, *PARAMETER_NAMES])}
    return lambda column: (
        column if column.name == "speed_kmh" else column.map(lambda v: rank.get(v, len(rank)))
    )


def _metric_table(a: dict, b: dict) -> pd.DataFrame:

    merged = _metric_frame(a).merge(
        _metric_frame(b), on=["speed_kmh", "tire", "metric"], how="outer", suffixes=("_a", "_b"), sort=False
    )
    metrics = merged.rename(columns={"value_a": "A", "value_b": "B"})
    metrics.insert(3, "unit", metrics["metric"].map(lambda k: ALL_METRIC_UNITS.get(k, "")))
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


def _degenerate_cases(m: dict, results_dir) -> dict:
    """Reason by (tire, metric, speed_kmh) of the run's degenerate cases, from its Sobol metrics;
    empty when the file is gone or no longer the one the run wrote (its sha256 differs)."""

    path = Path(results_dir) / str(m.get("study")) / SOBOL_METRICS
    recorded = (m.get("outputs") or {}).get(SOBOL_METRICS, {}).get("sha256")
    if not path.is_file() or recorded != file_sha256(path):
        return {}
    table = degenerate_metrics(pd.read_parquet(path))
    table = table[table["degenerate"]]
    return {(r.tire, r.metric, r.speed_kmh): r.reason for r in table.itertuples()}


def _both_degenerate(a: dict, b: dict) -> dict:
    return {
        key: "; ".join(f"{label}: {cases[key]}" for label, cases in (("A", a), ("B", b)) if key in cases)
        for key in sorted(set(a) | set(b), key=str)
    }


def _what_is_missing(label: str, m: dict, other: dict) -> str | None:
    """What run ``m`` lacks for a comparison (None: it is a whole result)."""
    status = effective_status(m)
    lacks = [
        name
        for key, name in (("headline", "headline metrics"), ("indices", "Sobol indices"))
        if not m.get(key) and other.get(key)
    ]
    not_written = list(m.get("missing_outputs") or [])
    damaged = [d["path"] for d in m.get("damaged_outputs") or []]
    absent = sorted(set(other.get("outputs") or {}) - set(m.get("outputs") or {}))
    if status in ("complete", "partial") and not (lacks or not_written or damaged):
        return None
    parts = [f"{label}: {status} run"]
    if lacks:
        parts.append(f"no {' and no '.join(lacks)}")
    if not_written:
        parts.append(
            f"{len(not_written)} declared outputs never written ({', '.join(not_written[:3])}{', ...' if len(not_written) > 3 else ''})"
        )
    if damaged:
        parts.append(f"{len(damaged)} outputs damaged ({', '.join(damaged[:3])})")
    if absent:
        parts.append(f"{len(absent)} outputs of the other run not recorded here")
    return "; ".join(parts)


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
        confidence half-width in A and B, and B - A. ``degenerate``: the cases whose metric is
        degenerate in either run (read from each run's ``sobol/metrics.parquet`` while it is the
        file the run recorded). ``missing``: what a run that is not a whole result (failed,
        interrupted, incomplete) lacks.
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
        degenerate=_both_degenerate(_degenerate_cases(a, results_dir), _degenerate_cases(b, results_dir)),
        missing=[line for line in (_what_is_missing("A", a, b), _what_is_missing("B", b, a)) if line],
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


def _case_label(tire, metric, speed) -> str:
    return f"{metric}, {tire} tyre, {speed:g} km/h"


def _degenerate_rows(indices: pd.DataFrame, degenerate: dict) -> np.ndarray:
    keys = indices[["tire", "metric", "speed_kmh"]].itertuples(index=False, name=None)
    return np.array([key in degenerate for key in keys], dtype=bool)


def _metric_changes(metrics: pd.DataFrame) -> list[str]:
    """The headline metrics that moved most, by |B - A| / |A|."""
    moved = metrics.rename(columns={"B - A": "change", "(B - A)/|A|": "relative"}).dropna(subset=["relative"])
    moved = moved[moved["change"] != 0]
    moved = moved.reindex(moved["relative"].abs().sort_values(ascending=False, kind="stable").index)
    return [
        f"{_case_label(r.tire, r.metric, r.speed_kmh)}: {r.A:.4g} -> {with_unit(f'{r.B:.4g}', r.unit)} "
        f"({100 * r.relative:+.1f} %)"
        for r in moved.head(HEADER_ROWS).itertuples(index=False)
    ]


def headline_side_by_side(metrics: pd.DataFrame) -> pd.DataFrame:
    """The headline responses of A and B side by side (:data:`qvm.measures.columns.HEADLINE_METRICS`):
    one row per tyre model and speed, a column "<metric> [unit] A" and one "... B" per metric,
    each in the summary's format; empty when neither run has them. peak_dlc is the measure to
    compare vehicles of different mass (peak_tire_force is in newtons)."""
    present = [m for m in HEADLINE_METRICS if m in set(metrics["metric"])]
    rows = {}
    for r in metrics[metrics["metric"].isin(present)].itertuples(index=False):
        row = rows.setdefault((r.tire, r.speed_kmh), {"tire": r.tire, "speed_kmh": f"{r.speed_kmh:g}"})
        for label, value in (("A", r.A), ("B", r.B)):
            row[f"{r.metric} [{r.unit}] {label}"] = (
                format_metric(r.metric, value) if np.isfinite(value) else "-"
            )
    columns = ["tire", "speed_kmh", *(f"{m} [{ALL_METRIC_UNITS[m]}] {x}" for m in present for x in "AB")]
    order = sorted(rows, key=lambda key: (tire_order([k[0] for k in rows]).index(key[0]), key[1]))
    return pd.DataFrame([rows[key] for key in order], columns=columns).fillna("-")


def _index_changes(indices: pd.DataFrame) -> list[str]:
    """The ST indices that moved most, by |B - A|, and whether that is more than their intervals."""
    moved = indices.rename(columns={"B - A": "change"}).dropna(subset=["change"])
    moved = moved[moved["change"] != 0]
    moved = moved.reindex(moved["change"].abs().sort_values(ascending=False, kind="stable").index)
    lines = []
    for r in moved.head(HEADER_ROWS).itertuples(index=False):
        beyond = abs(r.change) > r.ST_conf_A + r.ST_conf_B  # the two intervals do not overlap
        lines.append(
            f"ST of {r.parameter} for {_case_label(r.tire, r.metric, r.speed_kmh)}: {r.ST_A:.3f} -> "
            f"{r.ST_B:.3f} ({r.change:+.3f}, {'beyond' if beyond else 'within'} the intervals "
            f"±{r.ST_conf_A:.3f} / ±{r.ST_conf_B:.3f})"
        )
    return lines


def _ranking_changes(indices: pd.DataFrame) -> tuple[int, int, list[str]]:
    """Cases whose order of parameters by ST differs between A and B: how many of how many, and
    the first few, those whose most influential parameter changes first."""
    changed, total = [], 0
    for (tire, metric, speed), g in indices.groupby(["tire", "metric", "speed_kmh"], sort=False):
        orders = [
            list(g.dropna(subset=[st]).sort_values(st, ascending=False)["parameter"])
            for st in ("ST_A", "ST_B")
        ]
        if not all(orders):
            continue
        total += 1
        if orders[0] != orders[1]:
            text = f"{_case_label(tire, metric, speed)}: {' > '.join(orders[0])} -> {' > '.join(orders[1])}"
            changed.append((orders[0][0] == orders[1][0], text))
    changed.sort(key=lambda item: item[0])  # a new most influential parameter first (stable sort)
    return len(changed), total, [text for _, text in changed[:HEADER_ROWS]]


def _header(comparison: Comparison) -> list[str]:
    """The largest changes and the ranking changes, degenerate cases left out (the text's start)."""
    indices = comparison.indices[~_degenerate_rows(comparison.indices, comparison.degenerate)]
    lines = []
    if comparison.missing:
        lines.append("not a whole result, compared on what it has:")
        lines += [f"  {line}" for line in comparison.missing]
    lines.append("largest changes, B against A")
    changes = _metric_changes(comparison.metrics) + _index_changes(indices)
    lines += [f"  {line}" for line in changes]
    if not changes and comparison.missing:
        lines.append("  none among the headline metrics and ST indices both runs recorded")
    elif not changes:
        lines.append("  none: every headline metric and ST index is the same")
    n_changed, n_cases, examples = _ranking_changes(indices)
    lines.append(f"ranking by ST: differs in {n_changed} of {n_cases} cases (tyre, metric, speed)")
    lines += [f"  {line}" for line in examples]
    if n_changed > len(examples):
        lines.append(f"  ... {n_changed - len(examples)} more in the table below")
    if comparison.degenerate:
        lines.append("left out, the metric is degenerate (its Sobol indices are noise):")
        lines += [f"  {_case_label(*key)}: {reason}" for key, reason in comparison.degenerate.items()]
    return [*lines, ""]


def format_comparison(comparison: Comparison) -> str:
    """The comparison as text (what ``qvm runs compare`` prints): the runs, a header with the
    largest changes and the ranking changes, then every difference in full."""
    lines = []
    for label, m in (("A", comparison.a), ("B", comparison.b)):
        name = ((m.get("vehicle") or {}).get("data") or {}).get("name", "?")
        lines.append(
            f"{label}: {m['run_id']}  study {m.get('study')}  {effective_status(m)}  "
            f"config {m.get('config_sha256', '')[:12]}  vehicle {name}"
        )
    lines.append("")
    headline = headline_side_by_side(comparison.metrics)
    if not headline.empty:
        lines += [
            "headline responses, reference vehicle over the bumps (A, B)",
            _indent(format_table(headline)),
            "",
        ]
    lines += _header(comparison)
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
    indices = comparison.indices
    if comparison.degenerate:
        flagged = _degenerate_rows(indices, comparison.degenerate)
        indices = indices.assign(note=np.where(flagged, "degenerate", ""))
    for title, table in (
        ("headline metrics, reference vehicle over the bumps", comparison.metrics),
        ("total Sobol indices ST (conf: confidence half-width)", indices),
    ):
        if not table.empty:
            lines += [title, _indent(format_table(table)), ""]
    return "\n".join(lines).rstrip() + "\n"


def comparison_figure(comparison: Comparison, path, *, dpi=120) -> Path:
    """The two runs' ST indices per metric and speed, side by side (one PNG)."""
    from qvm.plots import st_comparison_figure  # matplotlib: only when a comparison figure is drawn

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
        degenerate=comparison.degenerate,
    )
