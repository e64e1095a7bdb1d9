"""A study's files against the records of the runs that wrote them, checked before any job reads them.

Every finished manifest records, for each output and intermediate file of the study, the sha256
and size of its bytes, the file's modification and status-change times (``mtime_ns``,
``ctime_ns``) and ``written_by``, the run that wrote those bytes. A run records a new hash only
for the files its own jobs wrote during the run; every other file keeps the record of the run
that wrote it, carried from manifest to manifest (:func:`carried_record`).

At the start of every workflow run (the Snakefile's parse, ``workflow/rules/integrity.smk``)
:func:`check_study` compares the study's files with their records (:func:`latest_records`):

* a file whose size differs from its record, or whose times differ and whose sha256 then differs
  too, is *damaged* (truncated, overwritten, edited): it is moved to
  ``results/<study>/damaged/<time>/`` with its path kept, so that Snakemake sees it missing and
  reruns the job that writes it, and every job downstream of it, from the inputs. The damaged
  copy is kept for inspection and no job reads it;
* a Parquet file that no finished run recorded (one written by a killed run) is checked by its
  footer (``pyarrow.parquet.read_metadata``): a file without a readable footer is damaged too;
* temporary files of :class:`qvm.store.atomic_path` (``.<name>.*.tmp``) left by a killed writer
  are removed.

Size and the two times cost one ``stat`` per file; a file is hashed only when a time differs,
so the check of an untouched study reads no file. ``ctime_ns`` cannot be set from user space:
an edit that restores the size and the modification time (``touch -r``) still changes it.

Nothing is checked or moved while Snakemake's lock on the study's files is held
(:func:`lock_holder`): the run that holds it may be writing them. :func:`lock_holder` says whether
that run is still alive (its pid, recorded in the ``running`` manifest, checked with
``os.kill(pid, 0)`` on the same host).
"""

from __future__ import annotations

import json
import os
import socket
from dataclasses import dataclass, field
from pathlib import Path

from qvm.runs.common import (
    DAMAGED_DIR,
    HISTORY_DIR,
    MANIFEST_NAME,
    NOT_OUTPUTS,
    READABLE_FORMATS,
    file_sha256,
    parse_iso,
    utc_now,
)

__all__ = [
    "DAMAGED_DIR",
    "FILE_VOLATILE_KEYS",
    "Damage",
    "IntegrityCheck",
    "LockHolder",
    "file_record",
    "carried_record",
    "latest_records",
    "check_study",
    "lock_holder",
    "pid_alive",
    "stale_temp_files",
    "interrupted_runs",
    "rewritten_by",
]

# keys of a file record that differ between two runs writing the same bytes
FILE_VOLATILE_KEYS = ("mtime_ns", "ctime_ns", "written_by", "hashed_by")
_FINISHED = ("complete", "partial", "incomplete", "failed")


def pid_alive(pid) -> bool:
    """Whether a process of this host with that pid exists (True when it cannot be told)."""
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError, ValueError, TypeError):
        return True  # exists but is not ours, or cannot tell
    return True


def file_record(path: Path, written_by: str | None) -> dict:
    """The record of a file as it is now: sha256, size [bytes], times [ns] and the run that wrote it."""
    st = path.stat()
    return {
        "sha256": file_sha256(path),
        "size": st.st_size,
        "mtime_ns": st.st_mtime_ns,
        "ctime_ns": st.st_ctime_ns,
        "written_by": written_by,
    }


def _same_stat(st: os.stat_result, record: dict) -> bool:
    return (
        st.st_size == record.get("size")
        and st.st_mtime_ns == record.get("mtime_ns")
        and st.st_ctime_ns == record.get("ctime_ns")
    )


def _mismatch(path: Path, st: os.stat_result, record: dict) -> tuple[str | None, bool]:
    """Why a file no longer holds the bytes of its record (None while it does), and whether that
    took hashing it: the size first, then the times, and the sha256 only when the times differ."""
    if st.st_size != record.get("size"):
        return _size_reason(st.st_size, record), False
    if _same_stat(st, record):
        return None, False
    if file_sha256(path) != record.get("sha256"):
        return f"its sha256 differs from the one run {record.get('written_by')} recorded (same size)", True
    return None, True


def carried_record(path: Path, record: dict) -> tuple[dict | None, str | None]:
    """A file that this run did not write, against its record: ``(record to keep, None)`` while
    its bytes are the recorded ones (times refreshed), else ``(None, reason)``."""
    st = path.stat()
    reason, _ = _mismatch(path, st, record)
    if reason:
        return None, reason
    return {**record, "mtime_ns": st.st_mtime_ns, "ctime_ns": st.st_ctime_ns}, None


def _size_reason(size: int, record: dict) -> str:
    return f"{size} bytes where run {record.get('written_by')} recorded {record.get('size')}"


def _read(path: Path) -> dict | None:
    """A run manifest, or None for a file that is not one (see :func:`qvm.runs.read_manifest`)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("format") in READABLE_FORMATS else None


def _finished_manifests_newest_first(study_dir: Path):
    """The study's finished manifests whose end was recorded, newest first (run.json, then runs/)."""
    paths = [study_dir / MANIFEST_NAME]
    history = study_dir / HISTORY_DIR
    if history.is_dir():
        paths += sorted(history.glob("*.json"), reverse=True)  # run ids sort by start time
    for path in paths:
        m = _read(path) if path.is_file() else None
        if m is not None and m.get("status") in _FINISHED and m.get("end_recorded", True):
            yield m


def latest_records(study_dir) -> tuple[str | None, dict]:
    """(run id of the newest finished manifest, the newest record of each file) of a study.

    Manifests that recorded their end are read newest first, down to the newest run of the whole
    study (target ``all``): a run of some targets only records the files of its jobs, the others
    keep the record of the run before. Records of manifests before ``written_by`` existed are
    attributed to that manifest's run.
    """
    newest, merged = None, {}
    for m in _finished_manifests_newest_first(Path(study_dir)):
        newest = newest or m["run_id"]
        for rel, rec in {**(m.get("outputs") or {}), **(m.get("intermediates") or {})}.items():
            merged.setdefault(rel, {**rec, "written_by": rec.get("written_by", m["run_id"])})
        if "all" in ((m.get("invocation") or {}).get("targets") or []):
            break
    return newest, merged


def interrupted_runs(study_dir, after: str | None) -> list[tuple[str, float]]:
    """(run id, start [s since the epoch]) of the study's runs that never recorded their end
    (killed: status ``running`` in ``runs/``) and started after run ``after``, oldest first."""
    history = Path(study_dir) / HISTORY_DIR
    found, floor = [], None
    for path in sorted(history.glob("*.json")) if history.is_dir() else []:
        m = _read(path)
        if m is None:
            continue
        if m["run_id"] == after:
            floor = m["started"]
        elif m.get("status") == "running":
            found.append((m["run_id"], m["started"]))
    return [
        (run, parse_iso(started).timestamp()) for run, started in found if floor is None or started > floor
    ]


def rewritten_by(path: Path, interrupted: list[tuple[str, float]]) -> str | None:
    """The interrupted run whose job wrote ``path`` (modified after that run started), if the file
    is whole: a Parquet file with a readable footer, a PNG ending in its IEND chunk; else None.

    Every file of a job reaches its path by a rename once complete (:class:`qvm.store.atomic_path`),
    so a file that a killed run's job wrote is whole; what a later truncation breaks is caught here.
    """
    mtime = path.stat().st_mtime
    writer = next((run for run, started in reversed(interrupted) if started <= mtime), None)
    if writer is None:
        return None
    if path.suffix == ".parquet" and _footer_problem(path):
        return None
    if path.suffix == ".png":
        with open(path, "rb") as f:
            f.seek(max(path.stat().st_size - len(_PNG_END), 0))
            if f.read() != _PNG_END:
                return None
    return writer


_PNG_END = b"IEND\xaeB`\x82"


@dataclass
class Damage:
    """A damaged file: path in the study folder, why, and where it was moved (None: not moved)."""

    path: str
    reason: str
    moved_to: str | None = None

    def __str__(self) -> str:
        if self.moved_to:
            return f"Integrity: {self.path}: {self.reason}; moved to {self.moved_to}, its job reruns"
        return f"Integrity: {self.path}: {self.reason}; a run will move it aside and rebuild it"


@dataclass
class IntegrityCheck:
    """What :func:`check_study` found: damaged files, temporary files removed, files checked."""

    study_dir: str
    records_of: str | None = None
    checked: int = 0
    hashed: int = 0
    footers: int = 0
    damaged: list = field(default_factory=list)
    removed_temp: list = field(default_factory=list)

    def lines(self) -> list[str]:
        out = [str(d) for d in self.damaged]
        if self.removed_temp:
            out.append(
                f"Integrity: removed {len(self.removed_temp)} temporary file(s) of an interrupted write "
                f"in {self.study_dir}: {', '.join(self.removed_temp[:3])}"
                + (" ..." if len(self.removed_temp) > 3 else "")
            )
        return out


def stale_temp_files(study_dir) -> list[Path]:
    """Temporary files of :class:`qvm.store.atomic_path` under a study folder (``.<name>.*.tmp``)."""
    study_dir = Path(study_dir)
    return sorted(p for p in study_dir.rglob(".*.tmp") if p.is_file()) if study_dir.is_dir() else []


def _skipped(rel: str) -> bool:
    return rel.split("/", 1)[0] in NOT_OUTPUTS  # damaged/ among them


def _footer_problem(path: Path) -> str | None:
    import pyarrow.parquet as pq  # reason: only for files no run recorded, rare; keeps the parse light

    try:
        pq.read_metadata(path)
    except Exception as exc:  # pyarrow raises ArrowInvalid, OSError, ...: any of them is damage
        return f"not a readable Parquet file ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})"
    return None


def check_study(study_dir, *, repair: bool = True, now=None) -> IntegrityCheck:
    """Find the study's damaged files; with ``repair``, move them aside and remove temporary files.

    Parameters
    ----------
    study_dir : path-like
        ``results/<study>``.
    repair : bool
        Move each damaged file to ``damaged/<time>/<path>`` and delete stale temporary files;
        False only reports (a dry run).
    now : datetime, optional
        Time in the name of the folder the damaged files go to (UTC); default now.

    Returns
    -------
    IntegrityCheck
        Paths are relative to ``study_dir``.
    """
    study_dir = Path(study_dir)
    run_id, records = latest_records(study_dir)
    result = IntegrityCheck(study_dir=str(study_dir), records_of=run_id)
    if not study_dir.is_dir():
        return result
    interrupted = interrupted_runs(study_dir, run_id)
    for rel, record in records.items():
        path = study_dir / rel
        try:
            st = path.stat()
        except FileNotFoundError:
            continue  # missing: Snakemake rebuilds it
        result.checked += 1
        reason, hashed = _mismatch(path, st, record)
        result.hashed += hashed
        if reason and rewritten_by(path, interrupted) is None:  # a killed run's job may have rewritten it
            result.damaged.append(Damage(rel, reason))
    for path in sorted(study_dir.rglob("*.parquet")):
        rel = path.relative_to(study_dir).as_posix()
        if rel in records or path.name.startswith(".") or _skipped(rel) or not path.is_file():
            continue
        result.footers += 1
        problem = _footer_problem(path)
        if problem:
            result.damaged.append(Damage(rel, f"{problem}, and no run recorded it"))
    temp = stale_temp_files(study_dir)
    if repair:
        stamp = f"{(now or utc_now()):%Y%m%dT%H%M%SZ}"
        for damage in result.damaged:
            dest = study_dir / DAMAGED_DIR / stamp / damage.path
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(study_dir / damage.path, dest)
            damage.moved_to = dest.as_posix()
        for path in temp:
            path.unlink(missing_ok=True)
        result.removed_temp = [p.relative_to(study_dir).as_posix() for p in temp]
    return result


@dataclass
class LockHolder:
    """The run holding Snakemake's lock on a study's files, as far as its manifest tells."""

    study_dir: str
    run_id: str | None = None
    pid: int | None = None
    hostname: str | None = None
    started: str | None = None
    alive: bool | None = None  # None: no running manifest, or another host

    def message(self, unlocking: bool = False) -> str:
        where = f"Lock: Snakemake's lock on {self.study_dir}/ is held"
        if self.run_id is None:
            return (
                f"{where}, but no run of this study is recorded as running (a run with no job for "
                "it, or one stopped before it started its jobs): if no other Snakemake runs in this "
                "folder, --unlock is safe"
            )
        run = f"by run {self.run_id} (pid {self.pid} on {self.hostname}, started {self.started})"
        if self.alive is None:
            return (
                f"{where} {run}, on another host: whether it still runs cannot be told from here; "
                "--unlock only once it has ended"
            )
        if self.alive:
            if unlocking:
                return (
                    f"{where} {run}, which is STILL RUNNING: --unlock refused, it would let a second "
                    "run write the files this one is writing; wait for it or stop it (if you are sure "
                    "that pid is another process, remove .snakemake/locks/ by hand)"
                )
            return f"{where} {run}, which is still running: wait for it to end (or stop it); do not --unlock"
        return (
            f"{where} {run}, which is no longer running (its process is gone: killed, or the machine "
            "stopped): `snakemake --unlock` with the same --configfile is safe, then rerun with "
            "--rerun-incomplete"
        )


def _lock_lines(locks_dir: Path):
    if not locks_dir.is_dir():
        return
    for lock in sorted(locks_dir.glob("*.lock")):
        try:
            yield from (line.strip() for line in lock.read_text().splitlines())
        except OSError:
            continue


def lock_holder(study_dir, locks_dir=".snakemake/locks") -> LockHolder | None:
    """Who holds Snakemake's lock on files of ``study_dir`` (None: no lock names one of them).

    Snakemake's lock files (``.snakemake/locks/<n>.{input,output}.lock``) list the files a run
    reads and writes; the run's pid is in the study's ``running`` manifest (``host.pid``).
    """
    study_dir = Path(study_dir)
    prefix = study_dir.as_posix().rstrip("/") + "/"
    absolute = study_dir.resolve().as_posix().rstrip("/") + "/"
    if not any(line.startswith((prefix, absolute)) for line in _lock_lines(Path(locks_dir))):
        return None
    holder = LockHolder(study_dir=study_dir.as_posix())
    m = _read(study_dir / MANIFEST_NAME)
    if m is None or m.get("status") != "running":
        return holder
    host = m.get("host") or {}
    holder.run_id, holder.pid = m.get("run_id"), host.get("pid")
    holder.hostname, holder.started = host.get("hostname"), m.get("started")
    if host.get("hostname") == socket.gethostname():
        holder.alive = pid_alive(host.get("pid"))
    return holder
