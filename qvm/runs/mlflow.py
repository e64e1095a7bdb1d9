"""A finished run's manifest as an MLflow run, for MLflow's UI, search and comparison views.

When the study config's ``mlflow_tracking_uri`` (or the environment variable
``MLFLOW_TRACKING_URI``) is set, ``workflow/rules/tracking.smk`` hands every finished manifest
to :func:`log_run_or_report`; ``qvm runs export-mlflow RUN`` calls :func:`log_run` for one
logged later. The MLflow run goes into the experiment named after the study and holds:

- params: the study config flattened (``road.bumps``, ``speeds_kmh``, ``tire_models``,
  ``sobol.n_base``, ``sobol.seed``, ...; lists and numbers as JSON), the vehicle's reference
  values and ranges (``vehicle.k_s``, ``vehicle.k_s.low``, ``vehicle.k_s.high``) and the other
  keys of its file, the Sobol design's size (``sampling.samples_per_speed``);
- metrics: the headline metrics of the reference vehicle per speed and tyre model
  (``peak_body_acc.v20.linear``), the share of Sobol runs that leave the road
  (``sobol_liftoff_fraction.v20.liftoff``), every Sobol index and its confidence half-width
  (``ST.peak_body_acc.v20.linear.k_s``, ``S1_conf....``) and the run's wall time [s]; units as
  in the manifest (SI);
- tags: ``qvm.run_id``, ``qvm.status``, ``qvm.git_commit``, ``qvm.git_dirty``,
  ``qvm.config_sha256``, ``qvm.vehicle_sha256``, ``qvm.version`` and MLflow's own
  ``mlflow.source.git.commit``; the run's name is the qvm run id;
- artifacts: ``run.json``, ``summary.md``, the small result tables, ``tables/``, ``figures/``
  and ``report.html`` once ``snakemake --report`` has written it for the study's current run;
  only files whose sha256 is still the one the manifest records.

Its status mirrors the manifest's (:data:`MLFLOW_STATUS`), its start and end times are the
run's. A run is logged once: logging it again finds it by its ``qvm.run_id`` tag (and adds
``report.html`` if that came since). mlflow is an optional dependency (the ``mlflow`` extra),
imported only when a URI is set.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import sys
import tempfile
import urllib.parse
from pathlib import Path

from qvm import schemas
from qvm.runs.common import HISTORY_DIR, MANIFEST_NAME, RunError, file_sha256, parse_iso
from qvm.runs.registry import effective_status, resolve_run
from qvm.study.layout import speed_label

__all__ = [
    "CONFIG_KEY",
    "ENV_VAR",
    "MLFLOW_STATUS",
    "tracking_uri",
    "log_run",
    "log_run_or_report",
    "export_run",
    "nothing_ran_hint",
]

CONFIG_KEY = "mlflow_tracking_uri"
ENV_VAR = "MLFLOW_TRACKING_URI"
# manifest status (qvm.runs.effective_status) -> MLflow run status; a live run is not logged
MLFLOW_STATUS = {
    "complete": "FINISHED",
    "partial": "FINISHED",  # every job asked for ran; only some targets were asked for
    "incomplete": "FAILED",  # a declared output is missing
    "failed": "FAILED",
    "interrupted": "KILLED",
}
# outputs logged as artifacts: these files, and every file in these folders of the study
ARTIFACT_FILES = (
    "summary.md",
    "metrics.parquet",
    "sobol/indices.parquet",
    "sobol/indices_s2.parquet",
    "sobol/convergence.parquet",
)
ARTIFACT_FOLDERS = ("figures", "tables")
REPORT_NAME = "report.html"  # written by snakemake --report after the run, so not an output
LOGGED_TAG = "qvm.logged"  # set last: a run without it is an attempt that broke off
_INDEX_COLUMNS = ("S1", "S1_conf", "ST", "ST_conf")
# MLflow 3 allows letters, digits, _ - . / space and, except on Windows, : in param and metric
# names (mlflow.utils.validation.validate_param_and_metric_name); the Windows set is used
_REFUSED_IN_NAMES = re.compile(r"[^\w./ -]")


def _mlflow_client(uri: str):
    from mlflow.tracking import MlflowClient  # mlflow: an optional extra, imported only when tracking

    return MlflowClient(tracking_uri=uri)


def tracking_uri(uri: str = "", *, source: str = f"config key '{CONFIG_KEY}'", environ=None) -> str:
    """The tracking URI runs are logged to: ``uri``, else ``$MLFLOW_TRACKING_URI``, else '' (off).

    Parameters
    ----------
    uri : str
        The configured URI; empty for none.
    source : str
        Where ``uri`` came from, for the message.
    environ : mapping, optional
        The environment; default ``os.environ``.

    Raises
    ------
    RunError
        The URI's scheme is not one the config schema's ``mlflow_tracking_uri`` allows, or a
        URI is set but mlflow is not installed; the message names the key or variable.
    """
    if not uri:
        uri, source = (
            (os.environ if environ is None else environ).get(ENV_VAR, ""),
            f"environment variable {ENV_VAR}",
        )
    if not uri:
        return ""
    rule = schemas.load("config")["properties"][CONFIG_KEY]
    if schemas.errors(uri, "config", "properties", CONFIG_KEY):
        raise RunError(
            f"{source} = {_shown(uri)!r}: not a tracking URI MLflow accepts (unknown scheme); "
            f"expected what the config schema's '{CONFIG_KEY}' describes: {rule['description']}"
        )
    if importlib.util.find_spec("mlflow") is None:
        raise RunError(
            f"{source} = {_shown(uri)!r} asks for MLflow, which is not installed; install the "
            "extra (pip install -e '.[mlflow]') or leave the key empty"
        )
    return uri


def _shown(uri: str) -> str:
    """The URI with its password, if any, replaced by ***: it goes into logs."""
    parts = urllib.parse.urlsplit(uri)
    if not parts.password:
        return uri
    netloc = parts.netloc.replace(f":{parts.password}@", ":***@", 1)
    return urllib.parse.urlunsplit(parts._replace(netloc=netloc))


def _flat(value, prefix: str) -> dict[str, str]:
    """Nested mappings as dotted keys; every other value as JSON text (a string as it is)."""
    if isinstance(value, dict) and value:
        out = {}
        for key, item in value.items():
            out |= _flat(item, f"{prefix}.{key}" if prefix else str(key))
        return out
    return {prefix: value if isinstance(value, str) else json.dumps(value)}


def params(manifest: dict) -> dict[str, str]:
    """The run's params: study config, vehicle file and Sobol design size, flattened."""
    config = dict(manifest["config"])
    out = _flat({k: v for k, v in config.items() if k != "vehicle"}, "")
    out["vehicle.file"] = config["vehicle"]
    vehicle = dict((manifest.get("vehicle") or {}).get("data") or {})
    for name, value in vehicle.pop("parameters", {}).items():
        out[f"vehicle.{name}"] = json.dumps(value)
    for name, (low, high) in vehicle.pop("ranges", {}).items():
        out |= {f"vehicle.{name}.low": json.dumps(low), f"vehicle.{name}.high": json.dumps(high)}
    out |= _flat(vehicle, "vehicle")
    sampling = manifest.get("sampling") or {}
    out |= _flat({k: v for k, v in sampling.items() if k not in config.get("sobol", {})}, "sampling")
    return out


def metrics(manifest: dict) -> dict[str, float]:
    """The run's metrics: headline metrics per speed and tyre model, every Sobol index, wall time."""

    def case(row):
        return f"v{speed_label(row['speed_kmh'])}.{row['tire']}"

    headline = manifest.get("headline") or {}
    out = {}
    for row in headline.get("reference", ()):
        out |= {f"{k}.{case(row)}": v for k, v in row.items() if k not in ("speed_kmh", "tire")}
    for row in headline.get("sobol_liftoff_fraction", ()):
        out[f"sobol_liftoff_fraction.{case(row)}"] = row["fraction"]
    for row in manifest.get("indices") or ():
        out |= {f"{i}.{row['metric']}.{case(row)}.{row['parameter']}": row[i] for i in _INDEX_COLUMNS}
    out["wall_time_s"] = manifest.get("wall_time_s")
    return {k: float(v) for k, v in out.items() if v is not None}  # None: undefined (NaN) in the manifest


def tags(manifest: dict) -> dict[str, str]:
    """The run's tags: ids, status, code and hashes."""
    code = manifest.get("code") or {}
    values = {
        "qvm.run_id": manifest["run_id"],
        "qvm.stages.paper": manifest["study"],
        "qvm.status": effective_status(manifest),
        "qvm.git_commit": code.get("git_commit"),
        "qvm.git_dirty": code.get("git_dirty"),
        "qvm.config_sha256": manifest.get("config_sha256"),
        "qvm.vehicle_sha256": (manifest.get("vehicle") or {}).get("sha256"),
        "qvm.version": (manifest.get("versions") or {}).get("qvm"),
    }
    if code.get("git_commit"):
        values["mlflow.source.git.commit"] = code["git_commit"]
    return {k: v if isinstance(v, str) else json.dumps(v) for k, v in values.items()}


def _study_dir(manifest: dict) -> Path:
    """The run's study folder: where its manifest was read from, or where the run wrote it."""
    if manifest.get("_path"):
        path = Path(manifest["_path"]).parent
        return path.parent if path.name == HISTORY_DIR else path
    return Path(manifest["results_dir"])


def _report(manifest: dict, study_dir: Path) -> Path | None:
    """report.html, if it was written after the run and the run is still the study's current one."""
    report, current = study_dir / REPORT_NAME, study_dir / MANIFEST_NAME
    if not (report.is_file() and current.is_file() and manifest.get("finished")):
        return None
    if json.loads(current.read_text()).get("run_id") != manifest["run_id"]:
        return None
    return report if report.stat().st_mtime >= parse_iso(manifest["finished"]).timestamp() else None


def artifacts(manifest: dict, study_dir: Path) -> tuple[list[tuple[Path, str | None]], list[str]]:
    """(path, artifact folder) of each file to log, and the outputs left out because they changed."""
    chosen, changed = [], []
    for rel, record in (manifest.get("outputs") or {}).items():
        folder = rel.rpartition("/")[0]
        if rel not in ARTIFACT_FILES and folder not in ARTIFACT_FOLDERS:
            continue
        path = study_dir / rel
        if path.is_file() and file_sha256(path) == record["sha256"]:
            chosen.append((path, folder or None))
        else:
            changed.append(rel)
    report = _report(manifest, study_dir)
    return chosen + ([(report, None)] if report else []), changed


def _limited(items: dict, key_limit: int, value_limit: int) -> dict:
    """Keys and values cut to MLflow's limits; characters MLflow refuses in keys become '_'."""
    return {
        _REFUSED_IN_NAMES.sub("_", key)[:key_limit]: value[:value_limit] if isinstance(value, str) else value
        for key, value in items.items()
    }


def _experiment_id(client, study: str, uri: str) -> str:
    """The study's experiment, created if needed; next to a SQLite file, its artifacts go beside it."""
    found = client.get_experiment_by_name(study)
    if found is not None:
        return found.experiment_id
    location = None
    if uri.startswith("sqlite:///"):  # MLflow's default would be ./mlruns in the working directory
        location = (Path(uri[len("sqlite:///") :]).resolve().parent / "mlartifacts" / study).as_uri()
    return client.create_experiment(study, artifact_location=location)


def _logged(client, experiment_id: str, run_id: str):
    """The MLflow run already logged for a qvm run; earlier attempts that broke off are deleted."""
    found = client.search_runs([experiment_id], filter_string=f"tags.`qvm.run_id` = '{run_id}'")
    done = [run for run in found if run.data.tags.get(LOGGED_TAG) == "complete"]
    for run in found:
        if run.data.tags.get(LOGGED_TAG) != "complete":
            client.delete_run(run.info.run_id)
    return done[0] if done else None


def _log_artifacts(client, mlflow_run_id: str, manifest: dict, study_dir: Path, files) -> None:
    """The run's files, and its manifest as run.json (from runs/, which a later run does not replace)."""
    history = study_dir / HISTORY_DIR / f"{manifest['run_id']}.json"
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / MANIFEST_NAME
        shutil.copyfile(history if history.is_file() else manifest["_path"], copy)
        for path, folder in [(copy, None), *files]:
            client.log_artifact(mlflow_run_id, str(path), artifact_path=folder)


def _epoch_ms(text: str | None) -> int | None:
    return int(parse_iso(text).timestamp() * 1000) if text else None


def log_run(manifest: dict, uri: str) -> tuple[str, list[str]]:
    """Log one finished run to MLflow; return the MLflow run id and the outputs left out as changed.

    Parameters
    ----------
    manifest : dict
        A finished manifest (:func:`qvm.runs.finish_run`, or read by :func:`qvm.runs.resolve_run`).
    uri : str
        The tracking URI (:func:`tracking_uri`).

    Raises
    ------
    RunError
        The run is still running.
    Exception
        Whatever MLflow raises for a store it cannot reach or write.
    """
    from mlflow.entities import (  # mlflow: an optional extra, imported only when tracking
        Metric,
        Param,
        RunTag,
    )
    from mlflow.utils import validation as limits  # mlflow: an optional extra, imported only when tracking

    status = MLFLOW_STATUS.get(effective_status(manifest))
    if status is None:
        raise RunError(f"run {manifest['run_id']} is still running; log it once it has finished")
    study_dir = _study_dir(manifest)
    files, changed = artifacts(manifest, study_dir)
    client = _mlflow_client(uri)
    experiment = _experiment_id(client, manifest["study"], uri)
    done = _logged(client, experiment, manifest["run_id"])
    if done is not None:  # logged before; only report.html can have come since
        present = {info.path for info in client.list_artifacts(done.info.run_id)}
        for path, _ in files:
            if path.name == REPORT_NAME and REPORT_NAME not in present:
                client.log_artifact(done.info.run_id, str(path))
        return done.info.run_id, changed
    key, param_value, tag_value = (
        limits.MAX_ENTITY_KEY_LENGTH,
        limits.MAX_PARAM_VAL_LENGTH,
        limits.MAX_TAG_VAL_LENGTH,
    )
    run = client.create_run(
        experiment,
        start_time=_epoch_ms(manifest["started"]),
        tags=_limited(tags(manifest), key, tag_value),
        run_name=manifest["run_id"],
    )
    run_id, moment = run.info.run_id, _epoch_ms(manifest.get("finished")) or _epoch_ms(manifest["started"])
    entries = [Param(k, v) for k, v in _limited(params(manifest), key, param_value).items()]
    for lo in range(0, len(entries), limits.MAX_PARAMS_TAGS_PER_BATCH):
        client.log_batch(run_id, params=entries[lo : lo + limits.MAX_PARAMS_TAGS_PER_BATCH])
    entries = [Metric(k, v, moment, 0) for k, v in _limited(metrics(manifest), key, param_value).items()]
    for lo in range(0, len(entries), limits.MAX_METRICS_PER_BATCH):
        client.log_batch(run_id, metrics=entries[lo : lo + limits.MAX_METRICS_PER_BATCH])
    _log_artifacts(client, run_id, manifest, study_dir, files)
    client.log_batch(run_id, tags=[RunTag(LOGGED_TAG, "complete")])
    client.set_terminated(run_id, status, end_time=_epoch_ms(manifest.get("finished")))
    return run_id, changed


def _done(manifest: dict, uri: str, mlflow_run_id: str, changed) -> str:
    text = (
        f"qvm: run {manifest['run_id']} logged to MLflow at {_shown(uri)}: experiment "
        f"'{manifest['study']}', MLflow run {mlflow_run_id}"
    )
    return text + (f"; left out as changed since the run: {', '.join(changed)}" if changed else "")


def log_run_or_report(manifest: dict, uri: str, stream=None) -> str | None:
    """:func:`log_run`, saying on ``stream`` (stderr) what was logged or why nothing was.

    Any error of MLflow's (a store that cannot be reached or written, a server that refuses) is
    reported, not raised: the run's manifest and results are written before this is called and
    stay the record; the message gives the ``qvm runs export-mlflow`` command that logs it later.

    Returns
    -------
    str or None
        The MLflow run id, or None if logging failed.
    """
    stream = sys.stderr if stream is None else stream
    try:
        mlflow_run_id, changed = log_run(manifest, uri)
    except Exception as exc:  # any failure of the optional logging must leave the study intact
        print(
            f"qvm: MLflow error: could not log run {manifest['run_id']} to {_shown(uri)}: "
            f"{type(exc).__name__}: {exc}\nqvm: the run's manifest and results are written "
            f"({Path(manifest['results_dir']) / MANIFEST_NAME}); log it later with: qvm runs "
            f"export-mlflow {manifest['run_id']} --tracking-uri '{_shown(uri)}'",
            file=stream,
        )
        return None
    print(_done(manifest, uri, mlflow_run_id, changed), file=stream)
    return mlflow_run_id


def nothing_ran_hint(study_dir, uri: str) -> str | None:
    """What to say when a Snakemake call with a tracking URI ran no job ("Nothing to be done").

    Snakemake calls no handler then, so no run is logged: the study's last finished run (its
    ``run.json``), if any, can be logged with ``qvm runs export-mlflow``, which this names.

    Parameters
    ----------
    study_dir : str or Path
        ``results/<study>``.
    uri : str
        The tracking URI in force (shown with its password masked).

    Returns
    -------
    str or None
        The message, or None when the study has no finished run to log (none yet, or one still
        running, or a ``run.json`` that cannot be read: ``qvm runs verify`` says why).
    """
    try:
        manifest = json.loads((Path(study_dir) / MANIFEST_NAME).read_text())
        status = effective_status(manifest)
        run_id = manifest["run_id"]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    if status not in MLFLOW_STATUS:
        return None
    return (
        f"qvm: MLflow: no job ran, so nothing was logged to {_shown(uri)}; the study's last run, {run_id} "
        f"({status}), is logged with: qvm runs export-mlflow {run_id} --tracking-uri '{_shown(uri)}' "
        "(a run logged before is not logged twice)"
    )


def export_run(ref: str, results_dir="results", uri: str = "") -> str:
    """``qvm runs export-mlflow``: log a finished run from its manifest; return what was done.

    ``uri`` falls back to ``$MLFLOW_TRACKING_URI``; MLflow's errors come back as :class:`RunError`.
    """
    uri = tracking_uri(uri, source="--tracking-uri")
    if not uri:
        raise RunError(f"no tracking URI: give --tracking-uri or set {ENV_VAR}")
    manifest = resolve_run(ref, results_dir)
    try:
        mlflow_run_id, changed = log_run(manifest, uri)
    except RunError:
        raise
    except Exception as exc:  # MLflow's and its stores' exceptions, as one line for the command line
        raise RunError(f"MLflow at {_shown(uri)}: {type(exc).__name__}: {exc}") from exc
    return _done(manifest, uri, mlflow_run_id, changed)
