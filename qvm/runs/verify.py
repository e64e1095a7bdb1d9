"""A run's files against the sha256 in its manifest (``qvm runs verify``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from qvm.runs.common import NOT_OUTPUTS, RunError, file_sha256
from qvm.runs.registry import effective_status, resolve_run

__all__ = ["Verification", "verify_run"]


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
    status: str = "complete"
    not_written: list = field(default_factory=list)
    """Outputs the run declared and never wrote (its manifest's ``missing_outputs``)."""
    damaged: list = field(default_factory=list)
    """Outputs the run found no longer matching their record (``damaged_outputs``)."""
    end_error: str | None = None

    @property
    def ok(self) -> bool:
        """The run finished what it was asked (``complete`` or ``partial``), wrote every output it
        declared, and no file changed, is missing or untracked."""
        finished = self.status in ("complete", "partial") and self.end_error is None
        return finished and not (
            self.changed or self.missing or self.untracked or self.not_written or self.damaged
        )

    def __str__(self) -> str:
        lines = [f"run {self.run_id} ({self.study}): {self.checked} files checked against the manifest"]
        if not self.current:
            lines.append("note: a later run of this study has replaced this run's files")
        if self.status not in ("complete", "partial"):
            lines.append(f"status: {self.status}: the run did not complete, its files are not a whole result")
        if self.end_error:
            lines.append(f"note: {self.end_error}")
        for label, paths in (
            ("changed", self.changed),
            ("missing", self.missing),
            ("untracked", self.untracked),
            ("not written", self.not_written),
            ("damaged", self.damaged),
        ):
            lines += [f"  {label:11s} {p}" for p in paths]
        if self.ok:
            lines.append("OK: every file matches its sha256")
        elif self.changed or self.missing or self.untracked or self.not_written or self.damaged:
            lines.append("FAILED: the files do not match the manifest")
        else:
            lines.append(f"FAILED: the run is {self.status}, not complete")
        return "\n".join(lines)


def verify_run(ref: str, results_dir="results") -> Verification:
    """Check every output and intermediate file of a run against the sha256 in its manifest.

    For a run of the whole study it also lists *untracked* files: files in the study folder
    that the run did not write (e.g. Sobol chunks of an earlier chunk size, which a reader of
    the partitioned time series would pick up). A ``partial`` run wrote only some files, so the
    others are not its business and are not listed. Benchmarks, the report, the manifest and
    its history are not outputs and are not checked.

    A run that did not complete (``failed``, ``incomplete``, or one whose end could not be
    recorded) never verifies: its outputs that were never written are listed as ``not written``.
    """
    m = resolve_run(ref, results_dir)
    if m.get("status") == "running":
        raise RunError(f"run {m['run_id']} has status '{effective_status(m)}': it recorded no output hashes")
    study_dir = Path(m["_path"]).parent if m.get("_current") else Path(m["_path"]).parent.parent
    expected = {**m.get("outputs", {}), **m.get("intermediates", {})}
    result = Verification(
        run_id=m["run_id"],
        study=m.get("study", ""),
        current=bool(m.get("_current")),
        status=m.get("status", "complete"),
        not_written=list(m.get("missing_outputs") or []),
        damaged=[f"{d['path']} ({d['reason']})" for d in m.get("damaged_outputs") or []],
        end_error=m.get("end_error"),
    )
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
        if rel.split("/", 1)[0] in NOT_OUTPUTS or path.name.startswith(".") or rel in expected:
            continue
        result.untracked.append(rel)
    return result
