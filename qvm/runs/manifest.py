"""The manifest of one run, ``results/<study>/run.json``: written at its start, completed at its end.

The layout is :data:`qvm.runs.MANIFEST_FORMAT`; the Snakefile's ``onstart``, ``onsuccess`` and
``onerror`` handlers (``workflow/rules/tracking.smk``) call :func:`start_run` and
:func:`finish_run`.
"""

from __future__ import annotations

import copy
import json
import os
import secrets
import sys
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pandas as pd

from qvm.measures.columns import ALL_METRIC_UNITS
from qvm.runs import integrity, provenance
from qvm.runs.common import (
    HISTORY_DIR,
    INTERMEDIATE_DIR,
    MANIFEST_FORMAT,
    MANIFEST_NAME,
    READABLE_FORMATS,
    STAGE_TIMING_KEYS,
    VOLATILE_KEYS,
    RunError,
    config_sha256,
    file_sha256,
    finite_or_none,
    iso,
    parse_iso,
    utc_now,
    write_json,
)
from qvm.store import read_table

__all__ = ["new_run_id", "start_run", "finish_run", "stable_view", "read_manifest"]


def new_run_id(moment: datetime | None = None) -> str:
    """A sortable, unique run id: UTC start time and 6 random hex digits, e.g. ``20250101T120000Z-1a2b3c``."""
    moment = moment or utc_now()
    return f"{moment:%Y%m%dT%H%M%SZ}-{secrets.token_hex(3)}"


def _relative(path) -> str:
    """A path relative to the working directory when it is inside it (Snakemake makes some absolute)."""
    path = Path(path)
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(path)


def _write(manifest: dict) -> None:
    """Into ``runs/<run id>.json`` and over ``run.json`` of the study folder."""
    study_dir = Path(manifest["results_dir"])
    write_json(manifest, study_dir / HISTORY_DIR / f"{manifest['run_id']}.json")
    write_json(manifest, study_dir / MANIFEST_NAME)


def _fallbacks(manifest: dict) -> list[tuple[Path, Path]]:
    """(fallback, manifest it replaces): the run's ``failed`` manifests, written at its start.

    When the end of a run cannot be written (a full disk: writing needs new blocks), renaming
    these over the ``running`` manifests still can, so no run stays ``running`` for want of space.
    Hidden names that :func:`qvm.runs.find_manifests` does not read.
    """
    study_dir = Path(manifest["results_dir"])
    run_id = manifest["run_id"]
    return [
        (study_dir / HISTORY_DIR / f".{run_id}.json.failed", study_dir / HISTORY_DIR / f"{run_id}.json"),
        (study_dir / f".{MANIFEST_NAME}.{run_id}.failed", study_dir / MANIFEST_NAME),
    ]


def _write_fallbacks(manifest: dict) -> None:
    failed = {
        **manifest,
        "status": "failed",
        "end_recorded": False,
        "end_error": "the end of this run could not be recorded (writing its manifest failed); "
        "its files were not hashed",
    }
    for fallback, _ in _fallbacks(manifest):
        write_json(failed, fallback)


def _drop_fallbacks(manifest: dict) -> None:
    for fallback, _ in _fallbacks(manifest):
        fallback.unlink(missing_ok=True)


def _record_failure(manifest: dict, exc: BaseException) -> dict:
    """The run as ``failed`` when its end could not be written: a small manifest if that can be
    written, else the fallbacks of :func:`_write_fallbacks` renamed over the ``running`` ones."""
    failed = {
        **manifest,
        "status": "failed",
        "finished": iso(utc_now()),
        "end_recorded": False,
        "end_error": f"the end of this run could not be recorded: {type(exc).__name__}: {exc}",
        **{key: {} for key in ("outputs", "intermediates")},
    }
    try:
        _write(failed)
    except OSError:
        for fallback, target in _fallbacks(manifest):
            try:
                os.replace(fallback, target)  # a rename needs no new data blocks
            except OSError:
                continue
        failed = {**failed, "finished": None}
    else:
        _drop_fallbacks(manifest)
    return failed


def _made_of(config: dict, configfiles, workflow_dir) -> dict:
    """The sections of a manifest that say what the run is made of (:mod:`qvm.runs.provenance`)."""
    return {
        "config": config,
        "config_sha256": config_sha256(config),
        "configfiles": [
            {"path": _relative(p), "sha256": file_sha256(p) if Path(p).is_file() else None}
            for p in configfiles
        ],
        "vehicle": provenance.vehicle(config["vehicle"]),
        "sampling": provenance.sampling(config),
        "code": provenance.code(workflow_dir),
        "versions": provenance.versions(),
        "host": provenance.host(),
    }


def start_run(
    config: dict,
    *,
    configfiles=(),
    argv=None,
    targets=(),
    planned=None,
    workflow_dir=".",
    results_dir="results",
    now: datetime | None = None,
) -> dict:
    """Write the ``running`` manifest of a new run and return it.

    Parameters
    ----------
    config : dict
        The resolved study config (validated, schema defaults filled in).
    configfiles : sequence of path-like
        Config files the run read, in the order Snakemake read them.
    argv : sequence of str, optional
        Command line of the run; default ``sys.argv``.
    targets : sequence of str
        Rules or files asked for (``all`` for the whole study).
    planned : dict of str to int, optional
        Jobs to run, by rule.
    workflow_dir : path-like
        Folder of the Snakefile (for git and the workflow hash).
    results_dir : path-like
        The ``results/`` folder; the manifest goes to ``results/<study>/run.json``.
    now : datetime, optional
        Start time (UTC); default now.

    Returns
    -------
    dict
        The manifest, to be passed to :func:`finish_run`.
    """
    started = now or utc_now()
    config = copy.deepcopy(config)
    manifest = {
        "format": MANIFEST_FORMAT,
        "run_id": new_run_id(started),
        "study": config["study"],
        "status": "running",
        "started": iso(started),
        "finished": None,
        "wall_time_s": None,
        "results_dir": str(Path(results_dir) / config["study"]),
        **_made_of(config, configfiles, workflow_dir),
        "invocation": {
            "argv": list(sys.argv if argv is None else argv),
            "targets": sorted(set(targets)),
            "jobs_planned": dict(sorted((planned or {}).items())),
        },
        **{key: {} for key in ("outputs", "intermediates", "stages")},
        **{key: None for key in ("headline", "indices", "top_indices")},
        # the newest finished run before this one: the records of the files this run does not rewrite
        "previous_run": integrity.latest_records(Path(results_dir) / config["study"])[0],
    }
    _write(manifest)  # the history copy too, so that a run killed before its end stays on record
    _write_fallbacks(manifest)
    return manifest


def _stage(job: dict) -> dict:
    """Timings of one job: from its benchmark table when it has one, else Snakemake's metadata."""
    record = {"rule": job["rule"], "ran_in_this_run": bool(job.get("ran"))}
    start, end = job.get("starttime"), job.get("endtime")
    record["started"] = iso(datetime.fromtimestamp(start, UTC)) if start else None
    record["finished"] = iso(datetime.fromtimestamp(end, UTC)) if end else None
    record["wall_time_s"] = round(end - start, 3) if start and end else None
    record["cpu_time_s"] = None
    record["max_rss_mib"] = None
    record["source"] = "snakemake metadata" if start and end else None
    bench = job.get("benchmark")
    if bench and Path(bench).is_file():
        table = pd.read_csv(bench, sep="\t")
        if len(table):
            row = table.iloc[-1]
            record["wall_time_s"] = finite_or_none(row.get("s"))
            record["cpu_time_s"] = finite_or_none(row.get("cpu_time"))
            record["max_rss_mib"] = finite_or_none(row.get("max_rss"))
            record["source"] = f"benchmark {bench}"
    return record


def _writer_by_time(study_dir: Path, mtime: float) -> str | None:
    """The run of the study that started last before ``mtime`` [s]: who wrote a file no run recorded
    (a run killed before its end wrote it)."""
    history = study_dir / HISTORY_DIR
    best = None
    for path in sorted(history.glob("*.json")) if history.is_dir() else []:
        try:
            m = read_manifest(path)
        except RunError:
            continue
        if parse_iso(m["started"]).timestamp() <= mtime:
            best = m["run_id"]
    return best


class _Records:
    """The record of each file of the run's jobs: new for what this run wrote, carried otherwise."""

    def __init__(self, manifest: dict, study_dir: Path):
        self.run_id = manifest["run_id"]
        self.started_ns = int(parse_iso(manifest["started"]).timestamp() * 1e9)
        self.previous = integrity.latest_records(study_dir)[1]  # this run is not finished: not among them
        self.study_dir = study_dir
        self.interrupted = [
            run
            for run in integrity.interrupted_runs(study_dir, manifest.get("previous_run"))
            if run[0] != self.run_id
        ]
        self.damaged: dict[str, str] = {}

    def record(self, path: Path, rel: str, ran: bool) -> dict | None:
        """The file's record; None (and an entry in ``damaged``) when it no longer matches its record."""
        if ran and path.stat().st_mtime_ns >= self.started_ns:
            return integrity.file_record(path, self.run_id)
        old = self.previous.get(rel)
        if old is not None:
            record, reason = integrity.carried_record(path, old)
            if reason is None:
                return record
            writer = integrity.rewritten_by(path, self.interrupted)
            if writer is None:
                self.damaged[rel] = reason
                return None
            return {**integrity.file_record(path, writer), "hashed_by": self.run_id}
        # no finished run recorded it: written by a run killed before its end
        record = integrity.file_record(path, _writer_by_time(self.study_dir, path.stat().st_mtime))
        return {**record, "hashed_by": self.run_id}


def _job_files(jobs, study_dir: Path, records: _Records) -> tuple[dict, dict, list]:
    """(outputs, intermediates, missing) of the jobs' files inside the study folder."""
    outputs, intermediates, missing = {}, {}, []
    for job in jobs:
        ran = bool(job.get("ran"))
        for out in job.get("outputs", ()):
            path = Path(out)
            try:
                rel = path.relative_to(study_dir).as_posix()
            except ValueError:
                continue  # another study's or a comparison's file
            target = intermediates if rel.split("/", 1)[0] == INTERMEDIATE_DIR else outputs
            if path.is_file():
                files = [(path, rel)]
            elif path.is_dir():  # directory() outputs: every file inside
                files = [
                    (p, p.relative_to(study_dir).as_posix()) for p in sorted(path.rglob("*")) if p.is_file()
                ]
            else:
                missing.append(rel)
                continue
            for file, name in files:
                record = records.record(file, name, ran)
                if record is not None:
                    target[name] = record
    return dict(sorted(outputs.items())), dict(sorted(intermediates.items())), sorted(missing)


def finish_run(
    manifest: dict, *, succeeded: bool, whole_study: bool, jobs=(), now: datetime | None = None
) -> dict:
    """Complete a manifest of :func:`start_run` and write it over ``run.json`` and into ``runs/``.

    Parameters
    ----------
    manifest : dict
        As returned by :func:`start_run`.
    succeeded : bool
        Snakemake finished every job (``onsuccess``); False for ``onerror``.
    whole_study : bool
        The run asked for the whole study (the default target ``all``).
    jobs : sequence of dict
        The jobs of the run's DAG: ``rule``, ``name`` (rule and wildcards), ``outputs`` (paths),
        ``benchmark`` (path or None), ``ran`` (bool), ``starttime``/``endtime`` (epoch [s] or None).
    now : datetime, optional
        End time (UTC); default now.

    Returns
    -------
    dict
        The final manifest. Status: ``failed`` if not ``succeeded``; otherwise ``incomplete`` if a
        declared output is missing or *damaged* (not written by this run and no longer the bytes
        its record says: ``damaged_outputs``, path and reason), ``partial`` if not ``whole_study``,
        else ``complete``. A file gets a new record (``written_by`` this run) only when a job of
        this run wrote it during the run; every other file keeps the record of the run that wrote
        it. Headline metrics and indices are read from recorded files only. When the manifest
        cannot be written (a full disk) or the end fails otherwise, the run is recorded as
        ``failed`` with ``end_error`` saying why, and that manifest is returned.
    """
    try:
        return _finish(manifest, succeeded, whole_study, jobs, now)
    except Exception as exc:  # a full disk, an unreadable file: the run still ends as failed
        return _record_failure(manifest, exc)


def _finish(manifest: dict, succeeded: bool, whole_study: bool, jobs, now) -> dict:
    finished = now or utc_now()
    manifest = copy.deepcopy(manifest)
    study_dir = Path(manifest["results_dir"])
    records = _Records(manifest, study_dir)
    outputs, intermediates, missing = _job_files(jobs, study_dir, records)
    if not succeeded:
        status = "failed"
    elif missing or records.damaged:
        status = "incomplete"
    elif not whole_study:
        status = "partial"
    else:
        status = "complete"
    stages = {job["name"]: _stage(job) for job in jobs if job.get("outputs") or job.get("benchmark")}
    manifest.update(
        status=status,
        finished=iso(finished),
        wall_time_s=round((finished - parse_iso(manifest["started"])).total_seconds(), 3),
        outputs=outputs,
        intermediates=intermediates,
        missing_outputs=missing,
        damaged_outputs=[{"path": p, "reason": r} for p, r in sorted(records.damaged.items())],
        stages=dict(sorted(stages.items())),
    )
    if succeeded:
        manifest["headline"] = _headline(study_dir, outputs)
        manifest["indices"], manifest["top_indices"] = _indices(study_dir, outputs)
    _write(manifest)
    _drop_fallbacks(manifest)
    return manifest


def _tires(frame: pd.DataFrame) -> pd.Series:
    """The tyre model of each row; tables from before the lift-off model have only the linear one."""
    return frame["tire"] if "tire" in frame else pd.Series("linear", index=frame.index)


def _headline(study_dir: Path, recorded: dict) -> dict | None:
    """Headline metrics of the reference vehicle per tyre model and speed [km/h], and the worst of each
    (from the files of ``recorded`` only: a file that does not match its record gives none)."""

    metrics_path = study_dir / "metrics.parquet"
    if "metrics.parquet" not in recorded:
        return None
    metrics = read_table(metrics_path)
    speeds = metrics[metrics["case"] == "speeds"].assign(tire=lambda f: _tires(f))
    speeds = speeds.sort_values(["tire", "speed_kmh"], kind="stable")
    names = [m for m in ALL_METRIC_UNITS if m in speeds]
    reference = [
        {
            "speed_kmh": float(row["speed_kmh"]),
            "tire": row["tire"],
            **{m: finite_or_none(row[m]) for m in names},
        }
        for _, row in speeds.iterrows()
    ]
    worst = {
        tire: {m: finite_or_none(g[m].min() if m == "min_tire_force" else g[m].max()) for m in names}
        for tire, g in speeds.groupby("tire", sort=False)
    }
    headline = {"units": {m: ALL_METRIC_UNITS[m] for m in names}, "reference": reference, "worst": worst}
    sobol_metrics = study_dir / "sobol" / "metrics.parquet"
    if "sobol/metrics.parquet" in recorded:
        sm = read_table(sobol_metrics)
        sm = sm.assign(tire=_tires(sm))
        headline["sobol_liftoff_fraction"] = [
            {"speed_kmh": float(speed), "tire": tire, "fraction": float((g["contact_loss_s"] > 0).mean())}
            for (tire, speed), g in sm.groupby(["tire", "speed_kmh"], sort=False)
        ]
    return headline


def _indices(study_dir: Path, recorded: dict) -> tuple[list | None, list | None]:
    """Every S1/ST index of the study, and per speed, tyre model and metric the ranking by ST
    (none unless ``sobol/indices.parquet`` is in ``recorded``)."""

    indices_path = study_dir / "sobol" / "indices.parquet"
    if "sobol/indices.parquet" not in recorded:
        return None, None
    table = read_table(indices_path)
    table = table.assign(tire=_tires(table))
    indices = [
        {
            "speed_kmh": float(r.speed_kmh),
            "tire": r.tire,
            "metric": r.metric,
            "parameter": r.parameter,
            **{c: finite_or_none(getattr(r, c)) for c in ("S1", "S1_conf", "ST", "ST_conf")},
        }
        for r in table.itertuples()
    ]
    top = []
    for (speed, tire, metric), g in table.groupby(["speed_kmh", "tire", "metric"], sort=False):
        g = g.sort_values("ST", ascending=False, na_position="last")
        best = g.iloc[0]
        top.append(
            {
                "speed_kmh": float(speed),
                "tire": tire,
                "metric": metric,
                "parameter": best["parameter"] if np.isfinite(best["ST"]) else None,
                "ST": finite_or_none(best["ST"]),
                "ST_conf": finite_or_none(best["ST_conf"]),
                "ranking": [p for p, v in zip(g["parameter"], g["ST"], strict=True) if np.isfinite(v)],
            }
        )
    return indices, top


def stable_view(manifest: dict) -> dict:
    """The manifest without what legitimately differs between two runs of the same config.

    Drops :data:`~qvm.runs.VOLATILE_KEYS` (run id, times, host and process, the previous run),
    the timings of each stage (:data:`~qvm.runs.STAGE_TIMING_KEYS`) and of each file record the
    times and runs of :data:`qvm.runs.integrity.FILE_VOLATILE_KEYS`; keeps everything else,
    output hashes and sizes included.
    """
    view = {k: copy.deepcopy(v) for k, v in manifest.items() if k not in VOLATILE_KEYS}
    for section in ("outputs", "intermediates"):
        for record in (view.get(section) or {}).values():
            for key in integrity.FILE_VOLATILE_KEYS:
                record.pop(key, None)
    for stage in view.get("stages", {}).values():
        for key in STAGE_TIMING_KEYS:
            stage.pop(key, None)
        stage.pop("source", None)  # names the benchmark file or the metadata, per run the same
    return view


def read_manifest(path) -> dict:
    """Read one manifest, refusing files that are not qvm run manifests."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise RunError(f"{path}: not a readable run manifest ({exc})") from None
    if not isinstance(data, dict) or data.get("format") not in READABLE_FORMATS:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise RunError(f"{path}: not a run manifest; expected format one of {READABLE_FORMATS}, got {got!r}")
    data["_path"] = str(path)
    return data
