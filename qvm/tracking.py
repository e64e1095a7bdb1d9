"""Run manifests, the registry of runs, and run-to-run comparison.

Every workflow run that has jobs for a study writes ``results/<study>/run.json`` (the
*manifest*, layout :data:`MANIFEST_FORMAT`):

1. at the start (Snakemake ``onstart``) with status ``running``: run id, study, start time,
   the resolved config (after the schema's defaults) and its sha256, the vehicle file and its
   sha256, git commit and dirty flag, Python and package versions, host, seeds and sampler
   settings, the targets and the jobs planned;
2. at the end (``onsuccess``/``onerror``), replaced atomically, with status ``complete``,
   ``partial`` (only some targets were asked for), ``incomplete`` (a declared output is
   missing) or ``failed`` (a job failed or the run was stopped with Ctrl-C), the end time,
   every output file with its sha256 and size, the wall time of each stage, headline metrics
   and the Sobol indices with their ranking. A copy of every finished manifest is kept in
   ``results/<study>/runs/<run id>.json``.

A run killed outright (``kill -9``, power cut) never reaches step 2: its manifest stays
``running``, and the registry shows it as ``interrupted`` once the process is gone. No path
leads from a failed or killed run to ``complete``.

Hashes are of file bytes. Every output of the workflow is byte-for-byte reproducible: Parquet
files carry no timestamps (pyarrow writes its version, the schema and the units, no time), PNG
figures carry none either (matplotlib writes its version only), and the Markdown and HTML are
plain text; the benchmark tables, which do carry times, are recorded as stage wall times,
not as outputs. Identical runs therefore give identical output hashes, and their manifests
differ only in the fields of :data:`VOLATILE_KEYS` and the timings of each stage
(:data:`STAGE_TIMING_KEYS`); :func:`stable_view` drops exactly those.

The registry (:func:`build_registry`, ``qvm runs``) is a table of every manifest under
``results/``, written to ``results/runs.parquet``; :func:`compare_runs` (``qvm runs compare``)
shows what differs between two runs and :func:`verify_run` (``qvm runs verify``) checks a run's
files against its manifest.

Units: metrics are in SI units as in :mod:`qvm.outputs` (accelerations [m/s^2], forces [N],
travel [m], times [s]); wall and CPU times [s]; memory [MiB]; speeds [km/h].
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import platform
import secrets
import socket
import subprocess
import sys
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

__all__ = [
    "MANIFEST_FORMAT",
    "MANIFEST_NAME",
    "HISTORY_DIR",
    "REGISTRY_NAME",
    "PACKAGES",
    "STATUSES",
    "VOLATILE_KEYS",
    "STAGE_TIMING_KEYS",
    "RunError",
    "file_sha256",
    "canonical_json",
    "config_sha256",
    "new_run_id",
    "start_run",
    "finish_run",
    "stable_view",
    "read_manifest",
    "find_manifests",
    "effective_status",
    "build_registry",
    "write_registry",
    "format_registry",
    "resolve_run",
    "Verification",
    "verify_run",
    "flat_differences",
    "Comparison",
    "compare_runs",
    "format_comparison",
    "comparison_figure",
    "add_runs_parser",
]

MANIFEST_FORMAT = "qvm-run-manifest/1"
MANIFEST_NAME = "run.json"
HISTORY_DIR = "runs"  # results/<study>/runs/<run id>.json: every finished manifest
REGISTRY_NAME = "runs.parquet"
PACKAGES = (
    "qvm",
    "numpy",
    "scipy",
    "SALib",
    "pandas",
    "pyarrow",
    "snakemake",
    "numba",
    "llvmlite",
    "matplotlib",
    "PyYAML",
    "jsonschema",
)
STATUSES = ("running", "complete", "partial", "incomplete", "failed", "interrupted")
# top-level manifest keys that differ between two runs of the same config on the same code
VOLATILE_KEYS = ("run_id", "started", "finished", "wall_time_s", "host")
# keys of each stage record that are timings
STAGE_TIMING_KEYS = ("started", "finished", "wall_time_s", "cpu_time_s", "max_rss_mib")
# files of a study folder that are not outputs of its jobs
_NOT_OUTPUTS = (MANIFEST_NAME, HISTORY_DIR, "benchmarks", "report.html")
_INTERMEDIATE_DIR = "parts"
_HASH_BLOCK = 1 << 20  # [bytes] read size while hashing
_GIT_TIMEOUT = 20  # [s]


class RunError(ValueError):
    """A run reference or manifest that cannot be used; the message says what was expected."""


# --- hashing and small helpers ------------------------------------------------------------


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


def new_run_id(now: datetime | None = None) -> str:
    """A sortable, unique run id: UTC start time and 6 random hex digits, e.g. ``20250101T120000Z-1a2b3c``."""
    now = now or datetime.now(UTC)
    return f"{now:%Y%m%dT%H%M%SZ}-{secrets.token_hex(3)}"


def _now() -> datetime:
    return datetime.now(UTC)


def _iso(moment: datetime) -> str:
    return moment.isoformat(timespec="milliseconds").replace("+00:00", "Z")


def _parse_iso(text: str) -> datetime:
    return datetime.fromisoformat(text.replace("Z", "+00:00"))


def _finite_or_none(value):
    """JSON has no NaN: undefined numbers (e.g. ST of a metric that never varies) become null."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _write_json(data: dict, path: Path) -> None:
    from .store import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False, default=str) + "\n")


# --- what a run is made of ----------------------------------------------------------------


def _versions() -> dict:
    versions = {
        "python": platform.python_version(),
        "python_implementation": platform.python_implementation(),
    }
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def _git(args, cwd) -> str | None:
    try:
        run = subprocess.run(
            ["git", *args], cwd=cwd, capture_output=True, text=True, timeout=_GIT_TIMEOUT, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return run.stdout if run.returncode == 0 else None


def _tree_sha256(root: Path, paths) -> str:
    """sha256 over (relative path, file sha256) of the given files, in sorted order."""
    digest = hashlib.sha256()
    for path in sorted(paths, key=lambda p: p.relative_to(root).as_posix()):
        digest.update(f"{path.relative_to(root).as_posix()}\0{file_sha256(path)}\n".encode())
    return digest.hexdigest()


def _code(workflow_dir) -> dict:
    """Git commit and dirty flag of the workflow's checkout, and content hashes of the code.

    The dirty flag counts tracked files only (``git status --untracked-files=no``); the two
    source hashes say what ran even when the checkout is dirty or not a git checkout.
    """
    workflow_dir = Path(workflow_dir).resolve()
    commit = _git(["rev-parse", "HEAD"], workflow_dir)
    status = _git(["status", "--porcelain", "--untracked-files=no"], workflow_dir) if commit else None
    package = Path(__file__).resolve().parent
    workflow_files = [workflow_dir / "Snakefile"] if (workflow_dir / "Snakefile").is_file() else []
    if (workflow_dir / "workflow").is_dir():
        workflow_files += [
            p
            for p in (workflow_dir / "workflow").rglob("*")
            if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"
        ]
    return {
        "git_commit": commit.strip() if commit else None,
        "git_dirty": bool(status.strip()) if status is not None else None,
        "qvm_source_sha256": _tree_sha256(package, package.glob("*.py")),
        "workflow_sha256": _tree_sha256(workflow_dir, workflow_files) if workflow_files else None,
    }


def _host() -> dict:
    return {
        "hostname": socket.gethostname(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "pid": os.getpid(),
        "workdir": str(Path.cwd()),
    }


def _vehicle(path) -> dict:
    """The vehicle file as it was read: path, sha256 and its content (every key, as written)."""
    path = Path(path)
    if not path.is_file():
        return {"path": str(path), "sha256": None, "data": None}
    return {"path": str(path), "sha256": file_sha256(path), "data": yaml.safe_load(path.read_text())}


def _sampling(config: dict) -> dict:
    from .parameters import PARAMETER_NAMES
    from .sensitivity import n_sobol_samples

    sobol = config.get("sobol", {})
    out = {
        "sampler": "SALib.sample.sobol.sample (Saltelli's scheme on a scrambled Sobol' sequence)",
        "analyzer": "SALib.analyze.sobol.analyze (bootstrap confidence intervals)",
        **{
            key: sobol.get(key)
            for key in (
                "seed",
                "n_base",
                "second_order",
                "bootstrap",
                "bootstrap_seed",
                "confidence",
                "chunk_size",
            )
        },
    }
    if sobol.get("n_base") and sobol.get("chunk_size"):
        n = n_sobol_samples(sobol["n_base"], len(PARAMETER_NAMES), bool(sobol.get("second_order")))
        out["samples_per_speed"] = n
        out["chunks_per_speed"] = -(-n // sobol["chunk_size"])
    return out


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
    now = now or _now()
    study = config["study"]
    study_dir = Path(results_dir) / study
    config = copy.deepcopy(config)
    manifest = {
        "format": MANIFEST_FORMAT,
        "run_id": new_run_id(now),
        "study": study,
        "status": "running",
        "started": _iso(now),
        "finished": None,
        "wall_time_s": None,
        "results_dir": str(study_dir),
        "config": config,
        "config_sha256": config_sha256(config),
        "configfiles": [
            {"path": _relative(p), "sha256": file_sha256(p) if Path(p).is_file() else None}
            for p in configfiles
        ],
        "vehicle": _vehicle(config["vehicle"]),
        "sampling": _sampling(config),
        "code": _code(workflow_dir),
        "versions": _versions(),
        "host": _host(),
        "invocation": {
            "argv": list(sys.argv if argv is None else argv),
            "targets": sorted(set(targets)),
            "jobs_planned": dict(sorted((planned or {}).items())),
        },
        "outputs": {},
        "intermediates": {},
        "stages": {},
        "headline": None,
        "indices": None,
        "top_indices": None,
    }
    # the history copy is written now too, so that a run killed before its end stays on record
    _write_json(manifest, study_dir / HISTORY_DIR / f"{manifest['run_id']}.json")
    _write_json(manifest, study_dir / MANIFEST_NAME)
    return manifest


def _relative(path) -> str:
    """A path relative to the working directory when it is inside it (Snakemake makes some absolute)."""
    path = Path(path)
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(path)


def _file_record(path: Path) -> dict:
    return {"sha256": file_sha256(path), "size": path.stat().st_size}


def _stage(job: dict) -> dict:
    """Timings of one job: from its benchmark table when it has one, else Snakemake's metadata."""
    record = {"rule": job["rule"], "ran_in_this_run": bool(job.get("ran"))}
    start, end = job.get("starttime"), job.get("endtime")
    record["started"] = _iso(datetime.fromtimestamp(start, UTC)) if start else None
    record["finished"] = _iso(datetime.fromtimestamp(end, UTC)) if end else None
    record["wall_time_s"] = round(end - start, 3) if start and end else None
    record["cpu_time_s"] = None
    record["max_rss_mib"] = None
    record["source"] = "snakemake metadata" if start and end else None
    bench = job.get("benchmark")
    if bench and Path(bench).is_file():
        table = pd.read_csv(bench, sep="\t")
        if len(table):
            row = table.iloc[-1]
            record["wall_time_s"] = _finite_or_none(row.get("s"))
            record["cpu_time_s"] = _finite_or_none(row.get("cpu_time"))
            record["max_rss_mib"] = _finite_or_none(row.get("max_rss"))
            record["source"] = f"benchmark {bench}"
    return record


def _tires(frame: pd.DataFrame) -> pd.Series:
    """The tyre model of each row; tables from before the lift-off model have only the linear one."""
    return frame["tire"] if "tire" in frame else pd.Series("linear", index=frame.index)


def _headline(study_dir: Path) -> tuple[dict | None, list | None, list | None]:
    """Headline metrics of the reference vehicle, the Sobol indices and their ranking.

    Everything is per tyre model (``tire``: linear, liftoff) as well as per speed [km/h].
    """
    from .columns import METRIC_UNITS
    from .store import read_table

    headline = indices = top = None
    metrics_path = study_dir / "metrics.parquet"
    if metrics_path.is_file():
        metrics = read_table(metrics_path)
        speeds = metrics[metrics["case"] == "speeds"].assign(tire=lambda f: _tires(f))
        speeds = speeds.sort_values(["tire", "speed_kmh"], kind="stable")
        names = [m for m in METRIC_UNITS if m in speeds]
        reference = [
            {
                "speed_kmh": float(row["speed_kmh"]),
                "tire": row["tire"],
                **{m: _finite_or_none(row[m]) for m in names},
            }
            for _, row in speeds.iterrows()
        ]
        worst = {}
        for tire, g in speeds.groupby("tire", sort=False):
            worst[tire] = {
                m: _finite_or_none(g[m].min() if m == "min_tire_force" else g[m].max()) for m in names
            }
        headline = {"units": {m: METRIC_UNITS[m] for m in names}, "reference": reference, "worst": worst}
        sobol_metrics = study_dir / "sobol" / "metrics.parquet"
        if sobol_metrics.is_file():
            sm = read_table(sobol_metrics)
            sm = sm.assign(tire=_tires(sm))
            headline["sobol_liftoff_fraction"] = [
                {"speed_kmh": float(speed), "tire": tire, "fraction": float((g["contact_loss_s"] > 0).mean())}
                for (tire, speed), g in sm.groupby(["tire", "speed_kmh"], sort=False)
            ]
    indices_path = study_dir / "sobol" / "indices.parquet"
    if indices_path.is_file():
        table = read_table(indices_path)
        table = table.assign(tire=_tires(table))
        columns = ["S1", "S1_conf", "ST", "ST_conf"]
        indices = [
            {
                "speed_kmh": float(r.speed_kmh),
                "tire": r.tire,
                "metric": r.metric,
                "parameter": r.parameter,
                **{c: _finite_or_none(getattr(r, c)) for c in columns},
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
                    "ST": _finite_or_none(best["ST"]),
                    "ST_conf": _finite_or_none(best["ST_conf"]),
                    "ranking": [p for p, v in zip(g["parameter"], g["ST"], strict=True) if np.isfinite(v)],
                }
            )
    return headline, indices, top


def finish_run(
    manifest: dict,
    *,
    succeeded: bool,
    whole_study: bool,
    jobs=(),
    now: datetime | None = None,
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
        The final manifest. Status: ``failed`` if not ``succeeded``; otherwise ``partial`` if not
        ``whole_study``, ``incomplete`` if a declared output is missing, else ``complete``.
    """
    now = now or _now()
    manifest = copy.deepcopy(manifest)
    study_dir = Path(manifest["results_dir"])
    outputs, intermediates, missing, stages = {}, {}, [], {}
    for job in jobs:
        for out in job.get("outputs", ()):
            path = Path(out)
            try:
                rel = path.relative_to(study_dir).as_posix()
            except ValueError:
                continue  # another study's or a comparison's file
            target = intermediates if rel.split("/", 1)[0] == _INTERMEDIATE_DIR else outputs
            if path.is_file():
                target[rel] = _file_record(path)
            elif path.is_dir():  # directory() outputs: every file inside
                for sub in sorted(p for p in path.rglob("*") if p.is_file()):
                    target[sub.relative_to(study_dir).as_posix()] = _file_record(sub)
            else:
                missing.append(rel)
        if job.get("outputs") or job.get("benchmark"):
            stages[job["name"]] = _stage(job)
    if not succeeded:
        status = "failed"
    elif not whole_study:
        status = "partial"
    elif missing:
        status = "incomplete"
    else:
        status = "complete"
    manifest["status"] = status
    manifest["finished"] = _iso(now)
    manifest["wall_time_s"] = round((now - _parse_iso(manifest["started"])).total_seconds(), 3)
    manifest["outputs"] = dict(sorted(outputs.items()))
    manifest["intermediates"] = dict(sorted(intermediates.items()))
    manifest["missing_outputs"] = sorted(missing)
    manifest["stages"] = dict(sorted(stages.items()))
    if succeeded:
        manifest["headline"], manifest["indices"], manifest["top_indices"] = _headline(study_dir)
    _write_json(manifest, study_dir / HISTORY_DIR / f"{manifest['run_id']}.json")
    _write_json(manifest, study_dir / MANIFEST_NAME)
    return manifest


def stable_view(manifest: dict) -> dict:
    """The manifest without what legitimately differs between two runs of the same config.

    Drops :data:`VOLATILE_KEYS` (run id, times, host and process) and the timings of each
    stage (:data:`STAGE_TIMING_KEYS`); keeps everything else, output hashes included.
    """
    view = {k: copy.deepcopy(v) for k, v in manifest.items() if k not in VOLATILE_KEYS}
    for stage in view.get("stages", {}).values():
        for key in STAGE_TIMING_KEYS:
            stage.pop(key, None)
        stage.pop("source", None)  # names the benchmark file or the metadata, per run the same
    return view


# --- the registry ----------------------------------------------------------------------------


def read_manifest(path) -> dict:
    """Read one manifest, refusing files that are not qvm run manifests."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise RunError(f"{path}: not a readable run manifest ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT:
        raise RunError(f"{path}: not a run manifest; expected format '{MANIFEST_FORMAT}'")
    data["_path"] = str(path)
    return data


def find_manifests(results_dir="results") -> list[dict]:
    """Every run under ``results_dir``: the current ``run.json`` of each study and the history.

    A run appears once (by run id); ``_current`` is True for the run whose manifest is the
    study's ``run.json``. Sorted by start time.
    """
    results_dir = Path(results_dir)
    runs: dict[str, dict] = {}
    for path in sorted(results_dir.glob(f"*/{MANIFEST_NAME}")):
        try:
            m = read_manifest(path)
        except RunError:
            continue
        m["_current"] = True
        runs[m["run_id"]] = m
    for path in sorted(results_dir.glob(f"*/{HISTORY_DIR}/*.json")):
        try:
            m = read_manifest(path)
        except RunError:
            continue
        if m["run_id"] not in runs:
            m["_current"] = False
            runs[m["run_id"]] = m
    return sorted(runs.values(), key=lambda m: (m["started"], m["run_id"]))


def _pid_alive(pid) -> bool:
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError, ValueError, TypeError):
        return True  # exists but is not ours, or cannot tell
    return True


def effective_status(manifest: dict) -> str:
    """The recorded status, except that a ``running`` run whose process is gone is ``interrupted``."""
    status = manifest.get("status", "running")
    host = manifest.get("host") or {}
    if status == "running" and host.get("hostname") == socket.gethostname():
        if not _pid_alive(host.get("pid")):
            return "interrupted"
    return status


def _outputs_state(manifest: dict) -> str:
    """Cheap check of a run's files by size and modification time (``verify`` hashes them)."""
    if not manifest.get("_current"):
        return "superseded"
    if not manifest.get("finished"):
        return ""
    study_dir = Path(manifest["_path"]).parent
    finished = _parse_iso(manifest["finished"]).timestamp()
    changed = missing = 0
    for rel, rec in {**manifest.get("outputs", {}), **manifest.get("intermediates", {})}.items():
        path = study_dir / rel
        if not path.is_file():
            missing += 1
        elif path.stat().st_size != rec["size"] or path.stat().st_mtime > finished:
            changed += 1
    parts = [f"{changed} changed"] if changed else []
    parts += [f"{missing} missing"] if missing else []
    return ", ".join(parts) or "ok"


_HEADLINE_COLUMNS = {  # registry column: how the metric is reduced over the speeds
    "peak_body_acc": "max",
    "rms_body_acc": "max",
    "peak_tire_force": "max",
    "min_tire_force": "min",
    "max_travel": "max",
    "contact_loss_s": "max",
}
_TOP_COLUMNS = ("peak_body_acc", "peak_tire_force", "max_travel")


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
    data = vehicle.get("data") or {}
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
        "vehicle_name": data.get("name"),
        "vehicle_path": vehicle.get("path"),
        "vehicle_sha256": vehicle.get("sha256"),
        "config_sha256": m.get("config_sha256"),
        "speeds_kmh": ",".join(f"{float(v):g}" for v in config.get("speeds_kmh", [])),
        "tire_models": ",".join(tires),
        "n_base": sobol.get("n_base"),
        "seed": sobol.get("seed"),
        "git_commit": (m.get("code") or {}).get("git_commit"),
        "git_dirty": (m.get("code") or {}).get("git_dirty"),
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


_REGISTRY_TEXT = (
    "run_id study status current started finished vehicle vehicle_name vehicle_path vehicle_sha256 "
    "config_sha256 tire_models seed git_commit git_dirty qvm_version outputs manifest headline_tire"
).split()


def _registry_units(columns) -> dict:
    """Unit of every registry column: metric columns (and their per-tyre copies) carry the metric's."""
    from .columns import METRIC_UNITS

    units = {}
    for column in columns:
        base = next((m for m in METRIC_UNITS if column == m or column.startswith(f"{m}_")), None)
        if column in _REGISTRY_TEXT or column.startswith("top_st_"):
            units[column] = ""
        elif base is not None:
            units[column] = METRIC_UNITS[base]
        else:
            units[column] = {"wall_time_s": "s", "speeds_kmh": "km/h", "n_base": "1"}.get(column, "")
    return units


def write_registry(results_dir="results", registry: pd.DataFrame | None = None) -> Path:
    """Write the registry to ``results_dir/runs.parquet`` (units in the field metadata)."""
    from .store import write_table

    registry = build_registry(results_dir) if registry is None else registry
    units = _registry_units(registry.columns)
    floats = [c for c, u in units.items() if u not in ("", "km/h", "1")]
    frame = registry.astype({c: float for c in floats})
    frame["n_base"] = frame["n_base"].astype("Int64")
    frame["seed"] = frame["seed"].astype("Int64")
    frame["git_dirty"] = frame["git_dirty"].astype("boolean")
    for column in frame.columns:
        if frame[column].dtype == object:
            frame[column] = frame[column].astype("string")
    return write_table(frame, Path(results_dir) / REGISTRY_NAME, units=units)


def _cell(value) -> str:
    if value is None or (isinstance(value, (float, np.floating)) and not math.isfinite(value)):
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (float, np.floating)):
        # four significant digits, without an exponent for forces of some kN [N]
        return f"{value:.0f}" if 1e4 <= abs(value) < 1e9 else f"{value:.4g}"
    return str(value)


def _format_table(frame: pd.DataFrame) -> str:
    """Plain-text table: text left-aligned, numbers right-aligned, NaN and None as '-'."""
    if frame.empty:
        return "(none)"
    columns = [str(c) for c in frame.columns]
    cells = [[_cell(v) for v in row] for row in frame.itertuples(index=False)]
    numeric = [
        pd.api.types.is_numeric_dtype(frame[c]) and not pd.api.types.is_bool_dtype(frame[c]) for c in frame
    ]
    widths = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(columns)]

    def line(values):
        parts = [v.rjust(w) if num else v.ljust(w) for v, w, num in zip(values, widths, numeric, strict=True)]
        return "  ".join(parts).rstrip()

    return "\n".join([line(columns), *(line(row) for row in cells)])


def format_registry(registry: pd.DataFrame) -> str:
    """The registry as a text table (what ``qvm runs`` prints)."""
    from .columns import METRIC_UNITS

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
            f"peak a_s [{METRIC_UNITS['peak_body_acc']}]": registry["peak_body_acc"],
            f"peak f_tire [{METRIC_UNITS['peak_tire_force']}]": registry["peak_tire_force"],
            f"min f_z [{METRIC_UNITS['min_tire_force']}]": registry["min_tire_force"],
            f"max travel [{METRIC_UNITS['max_travel']}]": registry["max_travel"],
            "top ST a_s": registry["top_st_peak_body_acc"],
            "top ST f_tire": registry["top_st_peak_tire_force"],
            "outputs": registry["outputs"],
        }
    )
    return (
        _format_table(view)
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


# --- verification ----------------------------------------------------------------------------


@dataclass
class Verification:
    """Result of :func:`verify_run`: paths relative to the study folder."""

    run_id: str
    study: str
    checked: int = 0
    changed: list = field(default_factory=list)
    missing: list = field(default_factory=list)
    untracked: list = field(default_factory=list)
    current: bool = True

    @property
    def ok(self) -> bool:
        return not (self.changed or self.missing or self.untracked)

    def __str__(self) -> str:
        lines = [f"run {self.run_id} ({self.study}): {self.checked} files checked against the manifest"]
        if not self.current:
            lines.append("note: a later run of this study has replaced this run's files")
        for label, paths in (
            ("changed", self.changed),
            ("missing", self.missing),
            ("untracked", self.untracked),
        ):
            for p in paths:
                lines.append(f"  {label:9s} {p}")
        lines.append(
            "OK: every file matches its sha256" if self.ok else "FAILED: the files do not match the manifest"
        )
        return "\n".join(lines)


def verify_run(ref: str, results_dir="results") -> Verification:
    """Check every output and intermediate file of a run against the sha256 in its manifest.

    For a run of the whole study it also lists *untracked* files: files in the study folder
    that the run did not write (e.g. Sobol chunks of an earlier chunk size, which a reader of
    the partitioned time series would pick up). A ``partial`` run wrote only some files, so the
    others are not its business and are not listed. Benchmarks, the report, the manifest and
    its history are not outputs and are not checked.
    """
    m = resolve_run(ref, results_dir)
    study_dir = Path(m["_path"]).parent if m.get("_current") else Path(m["_path"]).parent.parent
    expected = {**m.get("outputs", {}), **m.get("intermediates", {})}
    result = Verification(run_id=m["run_id"], study=m.get("study", ""), current=bool(m.get("_current")))
    if m.get("status") == "running":
        raise RunError(f"run {m['run_id']} has status '{effective_status(m)}': it recorded no output hashes")
    for rel, rec in expected.items():
        path = study_dir / rel
        result.checked += 1
        if not path.is_file():
            result.missing.append(rel)
        elif path.stat().st_size != rec["size"] or file_sha256(path) != rec["sha256"]:
            result.changed.append(rel)
    files = sorted(p for p in study_dir.rglob("*") if p.is_file()) if m.get("status") != "partial" else []
    for path in files:
        rel = path.relative_to(study_dir).as_posix()
        if rel.split("/", 1)[0] in _NOT_OUTPUTS or path.name.startswith(".") or rel in expected:
            continue
        result.untracked.append(rel)
    return result


# --- comparison ------------------------------------------------------------------------------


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


_MISSING = "(absent)"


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
    rows = []
    for r in reference:
        for metric, value in r.items():
            if metric not in ("speed_kmh", "tire"):
                rows.append(
                    {
                        "speed_kmh": r["speed_kmh"],
                        "tire": r.get("tire", "linear"),
                        "metric": metric,
                        "value": value,
                    }
                )
    return pd.DataFrame(rows, columns=["speed_kmh", "tire", "metric", "value"])


def _index_frame(m: dict) -> pd.DataFrame:
    columns = ["speed_kmh", "tire", "metric", "parameter", "ST", "ST_conf"]
    rows = [
        {c: r.get(c, "linear" if c == "tire" else None) for c in columns} for r in (m.get("indices") or [])
    ]
    return pd.DataFrame(rows, columns=columns)


def compare_runs(ref_a: str, ref_b: str, results_dir="results") -> Comparison:
    """Compare two runs: config keys, vehicle, versions, code, outputs, metrics, ST indices.

    Parameters
    ----------
    ref_a, ref_b : str
        Run ids, unique prefixes or study names (see :func:`resolve_run`).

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
    from .columns import METRIC_UNITS
    from .parameters import PARAMETER_NAMES

    a, b = resolve_run(ref_a, results_dir), resolve_run(ref_b, results_dir)
    vehicle_a = {"sha256": a["vehicle"].get("sha256"), **(a["vehicle"].get("data") or {})}
    vehicle_b = {"sha256": b["vehicle"].get("sha256"), **(b["vehicle"].get("data") or {})}
    outs_a, outs_b = a.get("outputs", {}), b.get("outputs", {})
    common = sorted(set(outs_a) & set(outs_b))
    outputs = {
        "same": [p for p in common if outs_a[p]["sha256"] == outs_b[p]["sha256"]],
        "different": [p for p in common if outs_a[p]["sha256"] != outs_b[p]["sha256"]],
        "only_a": sorted(set(outs_a) - set(outs_b)),
        "only_b": sorted(set(outs_b) - set(outs_a)),
    }
    ma, mb = _metric_frame(a), _metric_frame(b)
    metrics = ma.merge(mb, on=["speed_kmh", "tire", "metric"], how="outer", suffixes=("_a", "_b"), sort=False)
    metrics = metrics.rename(columns={"value_a": "A", "value_b": "B"})
    metrics.insert(3, "unit", metrics["metric"].map(lambda k: METRIC_UNITS.get(k, "")))
    metrics[["A", "B"]] = metrics[["A", "B"]].astype(float)
    metrics["B - A"] = metrics["B"] - metrics["A"]
    with np.errstate(divide="ignore", invalid="ignore"):
        metrics["(B - A)/|A|"] = metrics["B - A"] / metrics["A"].abs()
    # rows grouped by tyre model (the paper's linear one first), metric, speed, parameter
    rank = {name: i for i, name in enumerate(["linear", "liftoff", *METRIC_UNITS, *PARAMETER_NAMES])}

    def key(column):
        return column if column.name == "speed_kmh" else column.map(lambda v: rank.get(v, len(rank)))

    metrics = metrics.sort_values(["tire", "metric", "speed_kmh"], key=key, ignore_index=True)
    ia, ib = _index_frame(a), _index_frame(b)
    indices = ia.merge(
        ib, on=["speed_kmh", "tire", "metric", "parameter"], how="outer", suffixes=("_A", "_B"), sort=False
    )
    indices = indices.astype({"ST_A": float, "ST_B": float, "ST_conf_A": float, "ST_conf_B": float})
    indices["B - A"] = indices["ST_B"] - indices["ST_A"]
    indices = indices[
        ["speed_kmh", "tire", "metric", "parameter", "ST_A", "ST_conf_A", "ST_B", "ST_conf_B", "B - A"]
    ]
    indices = indices.sort_values(["tire", "metric", "speed_kmh", "parameter"], key=key, ignore_index=True)
    return Comparison(
        a=a,
        b=b,
        config=flat_differences(a.get("config"), b.get("config")),
        vehicle=flat_differences(vehicle_a, vehicle_b),
        versions=flat_differences(a.get("versions"), b.get("versions")),
        code=flat_differences(a.get("code"), b.get("code")),
        sampling=flat_differences(a.get("sampling"), b.get("sampling")),
        outputs=outputs,
        metrics=metrics,
        indices=indices,
    )


def _differences_block(title: str, rows: list, same: str) -> list[str]:
    if not rows:
        return [f"{title}: {same}", ""]
    frame = pd.DataFrame([(k, _short(va), _short(vb)) for k, va, vb in rows], columns=["key", "A", "B"])
    return [f"{title} ({len(rows)} differ)", _indent(_format_table(frame)), ""]


def _short(value, width=48) -> str:
    text = json.dumps(value, default=str) if not isinstance(value, str) else value
    return text if len(text) <= width else text[: width - 3] + "..."


def _indent(text: str, by: str = "  ") -> str:
    return "\n".join(by + line for line in text.splitlines())


def format_comparison(comparison: Comparison) -> str:
    """The comparison as text (what ``qvm runs compare`` prints)."""
    a, b = comparison.a, comparison.b
    lines = []
    for label, m in (("A", a), ("B", b)):
        name = ((m.get("vehicle") or {}).get("data") or {}).get("name", "?")
        lines.append(
            f"{label}: {m['run_id']}  study {m.get('study')}  {effective_status(m)}  "
            f"config {m.get('config_sha256', '')[:12]}  vehicle {name}"
        )
    lines.append("")
    lines += _differences_block("config", comparison.config, "identical")
    lines += _differences_block("vehicle", comparison.vehicle, "identical")
    lines += _differences_block("package versions", comparison.versions, "identical")
    lines += _differences_block("code", comparison.code, "identical")
    o = comparison.outputs
    lines += [
        f"outputs: {len(o['same'])} identical, {len(o['different'])} different, "
        f"{len(o['only_a'])} only in A, {len(o['only_b'])} only in B",
        "",
    ]
    if not comparison.metrics.empty:
        lines += [
            "headline metrics, reference vehicle over the bumps",
            _indent(_format_table(comparison.metrics)),
            "",
        ]
    if not comparison.indices.empty:
        lines += [
            "total Sobol indices ST (conf: confidence half-width)",
            _indent(_format_table(comparison.indices)),
            "",
        ]
    return "\n".join(lines).rstrip() + "\n"


def comparison_figure(comparison: Comparison, path, *, dpi=120) -> Path:
    """The two runs' ST indices per metric and speed, side by side (one PNG)."""
    from .plots import st_comparison_figure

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


# --- command line ----------------------------------------------------------------------------


def _list_command(args) -> int:
    registry = build_registry(args.results)
    print(format_registry(registry))
    if not args.no_write and not registry.empty:  # no runs, no registry (and no results/ made)
        path = write_registry(args.results, registry)
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _compare_command(args) -> int:
    comparison = compare_runs(args.a, args.b, args.results)
    print(format_comparison(comparison), end="")
    if args.figure:
        comparison_figure(comparison, args.figure, dpi=args.dpi)
        print(f"wrote {args.figure}", file=sys.stderr)
    return 0


def _verify_command(args) -> int:
    result = verify_run(args.run, args.results)
    print(result)
    return 0 if result.ok else 1


def add_runs_parser(subparsers) -> None:
    """Register ``qvm runs`` (list), ``qvm runs compare A B`` and ``qvm runs verify RUN``."""
    import argparse

    def results_option(parser, default):
        parser.add_argument(
            "--results",
            default=default,
            help="the results folder holding <study>/run.json (default: results)",
        )

    runs = subparsers.add_parser(
        "runs", help="list tracked runs and write results/runs.parquet; compare or verify runs"
    )
    results_option(runs, "results")
    runs.add_argument("--no-write", action="store_true", help="do not write results/runs.parquet")
    runs.set_defaults(func=_list_command)
    sub = runs.add_subparsers(dest="runs_command")
    compare = sub.add_parser("compare", help="what differs between two runs (study names or run ids)")
    compare.add_argument("a", help="run A: a study name (its current run), a run id or a unique prefix")
    compare.add_argument("b", help="run B")
    compare.add_argument("--figure", help="also write a PNG of both runs' ST indices per metric and speed")
    compare.add_argument("--dpi", type=int, default=120, help="resolution of the figure (default 120)")
    results_option(compare, argparse.SUPPRESS)
    compare.set_defaults(func=_compare_command)
    verify = sub.add_parser("verify", help="check a run's files against the sha256 in its manifest")
    verify.add_argument("run", help="a study name (its current run), a run id or a unique prefix")
    results_option(verify, argparse.SUPPRESS)
    verify.set_defaults(func=_verify_command)
