"""The registry of runs: every manifest under ``results/`` as one table (``qvm runs``, ``results/runs.parquet``)."""

from __future__ import annotations

import socket
from pathlib import Path

import pandas as pd

from qvm.measures.columns import ALL_METRIC_UNITS
from qvm.runs.common import HISTORY_DIR, MANIFEST_NAME, REGISTRY_NAME, RunError, format_table, parse_iso
from qvm.runs.integrity import pid_alive
from qvm.runs.manifest import read_manifest
from qvm.store import write_table

__all__ = [
    "find_manifests",
    "effective_status",
    "build_registry",
    "write_registry",
    "format_registry",
    "resolve_run",
]

_HEADLINE_COLUMNS = {  # registry column: how the metric is reduced over the speeds
    "peak_body_acc": "max",
    "rms_body_acc": "max",
    "peak_tire_force": "max",
    "min_tire_force": "min",
    "max_travel": "max",
    "contact_loss_s": "max",
}
_TOP_COLUMNS = ("peak_body_acc", "peak_tire_force", "max_travel")
_REGISTRY_TEXT = (
    "run_id study status current started finished vehicle vehicle_name vehicle_path vehicle_sha256 "
    "config_sha256 tire_models seed git_commit git_dirty qvm_version outputs manifest headline_tire"
).split()


def _readable(paths):
    for path in paths:
        try:
            yield read_manifest(path)
        except RunError:
            continue


def find_manifests(results_dir="results") -> list[dict]:
    """Every run under ``results_dir``: the current ``run.json`` of each study and the history.

    A run appears once (by run id); ``_current`` is True for the run whose manifest is the
    study's ``run.json``. Sorted by start time.
    """
    results_dir = Path(results_dir)
    runs: dict[str, dict] = {}
    for m in _readable(sorted(results_dir.glob(f"*/{MANIFEST_NAME}"))):
        runs[m["run_id"]] = {**m, "_current": True}
    for m in _readable(sorted(results_dir.glob(f"*/{HISTORY_DIR}/*.json"))):
        runs.setdefault(m["run_id"], {**m, "_current": False})
    return sorted(runs.values(), key=lambda m: (m["started"], m["run_id"]))


def effective_status(manifest: dict) -> str:
    """The recorded status, except that a ``running`` run whose process is gone is ``interrupted``."""
    status = manifest.get("status", "running")
    host = manifest.get("host") or {}
    if status == "running" and host.get("hostname") == socket.gethostname():
        if not pid_alive(host.get("pid")):
            return "interrupted"
    return status


def _outputs_state(manifest: dict) -> str:
    """Cheap check of a run's files by size and modification time (``verify`` hashes them).

    "ok" only for a run that completed what it was asked (``complete`` or ``partial``) and whose
    recorded files are all there, unchanged; a failed, interrupted or incomplete run says so, with
    the outputs it declared and never wrote (``not written``) and those found damaged.
    """
    if not manifest.get("_current"):
        return "superseded"
    status = effective_status(manifest)
    if status == "interrupted":
        return "interrupted: no files recorded"
    if not manifest.get("finished"):
        return ""
    study_dir = Path(manifest["_path"]).parent
    finished = parse_iso(manifest["finished"]).timestamp()
    changed = missing = 0
    for rel, rec in {**manifest.get("outputs", {}), **manifest.get("intermediates", {})}.items():
        path = study_dir / rel
        if not path.is_file():
            missing += 1
        elif path.stat().st_size != rec["size"] or path.stat().st_mtime > finished:
            changed += 1
    parts = [f"{status} run"] if status not in ("complete", "partial") else []
    if manifest.get("end_recorded") is False:
        parts.append("no files recorded")
    parts += [f"{changed} changed"] if changed else []
    parts += [f"{missing} missing"] if missing else []
    not_written = len(manifest.get("missing_outputs") or [])
    parts += [f"{not_written} not written"] if not_written else []
    damaged = len(manifest.get("damaged_outputs") or [])
    parts += [f"{damaged} damaged"] if damaged else []
    return ", ".join(parts) or "ok"


def _headline_columns(m: dict, tire: str, suffix: str) -> dict:
    worst = (((m.get("headline") or {}).get("worst")) or {}).get(tire) or {}
    row = {f"{metric}{suffix}": worst.get(metric) for metric in _HEADLINE_COLUMNS}
    fastest = {}
    for t in m.get("top_indices") or []:
        if t.get("tire", "linear") != tire:
            continue
        if t["metric"] not in fastest or t["speed_kmh"] > fastest[t["metric"]]["speed_kmh"]:
            fastest[t["metric"]] = t
    for metric in _TOP_COLUMNS:
        row[f"top_st_{metric}{suffix}"] = (fastest.get(metric) or {}).get("parameter")
    return row


def _registry_row(m: dict) -> dict:
    config = m.get("config", {})
    vehicle = m.get("vehicle") or {}
    code = m.get("code") or {}
    sobol = config.get("sobol", {})
    tires = list(config.get("tire_models") or ["linear"])
    row = {
        "run_id": m["run_id"],
        "study": m.get("study"),
        "status": effective_status(m),
        "current": bool(m.get("_current")),
        "started": m.get("started"),
        "finished": m.get("finished"),
        "wall_time_s": m.get("wall_time_s"),
        "vehicle": Path(vehicle.get("path", "")).stem,
        "vehicle_name": (vehicle.get("data") or {}).get("name"),
        "vehicle_path": vehicle.get("path"),
        "vehicle_sha256": vehicle.get("sha256"),
        "config_sha256": m.get("config_sha256"),
        "speeds_kmh": ",".join(f"{float(v):g}" for v in config.get("speeds_kmh", [])),
        "tire_models": ",".join(tires),
        "n_base": sobol.get("n_base"),
        "seed": sobol.get("seed"),
        "git_commit": code.get("git_commit"),
        "git_dirty": code.get("git_dirty"),
        "qvm_version": (m.get("versions") or {}).get("qvm"),
        "outputs": _outputs_state(m),
        "manifest": m.get("_path"),
        "headline_tire": tires[0],
        **_headline_columns(m, tires[0], ""),
    }
    for tire in tires:
        row.update(_headline_columns(m, tire, f"_{tire}"))
    return row


def build_registry(results_dir="results") -> pd.DataFrame:
    """One row per run found under ``results_dir`` (see :func:`find_manifests`).

    Headline columns are the reference vehicle over the bumps, worst case over the study's
    speeds: the largest ``peak_body_acc`` [m/s^2], ``rms_body_acc`` [m/s^2],
    ``peak_tire_force`` [N], ``max_travel`` [m], ``contact_loss_s`` [s] and the smallest
    ``min_tire_force`` [N]; ``top_st_<metric>`` is the parameter with the largest total Sobol
    index at the fastest speed.
    """
    rows = [_registry_row(m) for m in find_manifests(results_dir)]
    columns = list(_registry_row({"run_id": "", "started": ""}).keys())
    for row in rows:
        columns += [c for c in row if c not in columns]  # per-tyre columns of every model seen
    return pd.DataFrame(rows, columns=columns)


def _registry_units(columns) -> dict:
    """Unit of every registry column: metric columns (and their per-tyre copies) carry the metric's."""

    units = {}
    for column in columns:
        base = next((m for m in ALL_METRIC_UNITS if column == m or column.startswith(f"{m}_")), None)
        if column in _REGISTRY_TEXT or column.startswith("top_st_"):
            units[column] = ""
        elif base is not None:
            units[column] = ALL_METRIC_UNITS[base]
        else:
            units[column] = {"wall_time_s": "s", "speeds_kmh": "km/h", "n_base": "1"}.get(column, "")
    return units


def write_registry(results_dir="results", registry: pd.DataFrame | None = None) -> Path:
    """Write the registry to ``results_dir/runs.parquet`` (units in the field metadata)."""

    registry = build_registry(results_dir) if registry is None else registry
    units = _registry_units(registry.columns)
    floats = [c for c, u in units.items() if u not in ("", "km/h", "1")]
    frame = registry.astype({c: float for c in floats})
    frame = frame.astype({"n_base": "Int64", "seed": "Int64", "git_dirty": "boolean"})
    for column in frame.columns:
        if frame[column].dtype == object:
            frame[column] = frame[column].astype("string")
    return write_table(frame, Path(results_dir) / REGISTRY_NAME, units=units)


def format_registry(registry: pd.DataFrame) -> str:
    """The registry as a text table (what ``qvm runs`` prints)."""

    if registry.empty:
        return "no runs found"
    view = pd.DataFrame(
        {
            "run": registry["run_id"],
            "study": registry["study"],
            "vehicle": registry["vehicle"],
            "started (UTC)": [
                s[:16].replace("T", " ") if isinstance(s, str) else "-" for s in registry["started"]
            ],
            "status": registry["status"],
            "tyre": registry["headline_tire"],
            "config": [c[:12] if isinstance(c, str) else "-" for c in registry["config_sha256"]],
            f"peak a_s [{ALL_METRIC_UNITS['peak_body_acc']}]": registry["peak_body_acc"],
            f"peak f_tire [{ALL_METRIC_UNITS['peak_tire_force']}]": registry["peak_tire_force"],
            f"min f_z [{ALL_METRIC_UNITS['min_tire_force']}]": registry["min_tire_force"],
            f"max travel [{ALL_METRIC_UNITS['max_travel']}]": registry["max_travel"],
            "top ST a_s": registry["top_st_peak_body_acc"],
            "top ST f_tire": registry["top_st_peak_tire_force"],
            "outputs": registry["outputs"],
        }
    )
    return (
        format_table(view)
        + "\n\nheadline: reference vehicle over the bumps with the study's first tyre model "
        + "(column headline_tire of runs.parquet, which also has every model), worst over its speeds; "
        + "top ST: largest total Sobol index at the fastest speed"
    )


def resolve_run(ref: str, results_dir="results") -> dict:
    """A run by id, unique id prefix, or study name (its current run)."""
    runs = find_manifests(results_dir)
    exact = [m for m in runs if m["run_id"] == ref]
    if exact:
        return exact[0]
    current = [m for m in runs if m.get("_current") and m.get("study") == ref]
    if current:
        return current[0]
    prefix = [m for m in runs if m["run_id"].startswith(ref)]
    if len(prefix) == 1:
        return prefix[0]
    if len(prefix) > 1:
        raise RunError(f"run '{ref}' is ambiguous; it matches {[m['run_id'] for m in prefix]}")
    known = sorted({m.get("study") for m in runs}) + [m["run_id"] for m in runs]
    raise RunError(f"no run '{ref}' under {results_dir}/; expected a study or run id among {known}")
