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

    @property
    def ok(self) -> bool:
        """No file changed, missing or untracked."""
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
            lines += [f"  {label:9s} {p}" for p in paths]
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
    if m.get("status") == "running":
        raise RunError(f"run {m['run_id']} has status '{effective_status(m)}': it recorded no output hashes")
    study_dir = Path(m["_path"]).parent if m.get("_current") else Path(m["_path"]).parent.parent
    expected = {**m.get("outputs", {}), **m.get("intermediates", {})}
    result = Verification(run_id=m["run_id"], study=m.get("study", ""), current=bool(m.get("_current")))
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
