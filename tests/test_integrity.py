"""Provenance that cannot be fooled, damage repaired (qvm.runs.integrity, workflow/rules/integrity.smk).

Unit tests on synthetic runs (start_run/finish_run on a temporary results folder), then the
scenarios end to end on a micro study through Snakemake: a forged result, truncated files and a
0-byte temporary file, a failed run, a held lock. The full disk is simulated by making every
manifest write raise OSError(ENOSPC).
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from qvm import runs
from qvm.runs import integrity
from qvm.runs import manifest as manifest_module
from qvm.store import read_table, write_table

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TIMEOUT = 600  # [s] per Snakemake call
MICRO = {
    "study": "micro",
    "vehicle": "config/vehicles/lajqi2012.yaml",
    "speeds_kmh": [40],
    "tire_models": ["linear"],
    "simulation": {"dt": 0.001, "duration": 3.0},
    "verification": {"amplitude": 0.1, "omega": 2.0, "duration": 1.0},
    "oat": {"speed_kmh": 40},
    "sobol": {"n_base": 16, "seed": 7, "bootstrap": 20, "chunk_size": 100000, "timeseries_rate_hz": 50},
    "figures": {"dpi": 50},
}
PART = "parts/sobol/tire=linear/speed_kmh=40/metrics-0000.parquet"
INDICES = "sobol/indices.parquet"


# --- synthetic runs --------------------------------------------------------------------------


def _config(study="synth"):
    return {
        "study": study,
        "vehicle": str(ROOT / "config/vehicles/lajqi2012.yaml"),
        "speeds_kmh": [40],
        "tire_models": ["linear"],
        "sobol": {"n_base": 16, "seed": 7, "chunk_size": 100},
    }


def _table(path: Path, value: float) -> str:
    write_table(pd.DataFrame({"speed_kmh": [40.0, 40.0], "ST": [value, 0.5]}), path)
    return str(path)


def _run(results: Path, files: dict, *, ran: bool, succeeded=True, study="synth", targets=("all",)):
    """One run of a synthetic study: write ``files`` (path: value) if ``ran``, then finish."""
    m = runs.start_run(_config(study), workflow_dir=ROOT, results_dir=results, targets=targets)
    outputs = []
    for rel, value in files.items():
        path = results / study / rel
        outputs.append(_table(path, value) if ran else str(path))
    job = {"rule": "tables", "name": "tables", "outputs": outputs, "ran": ran}
    return runs.finish_run(m, succeeded=succeeded, whole_study=targets == ("all",), jobs=[job])


@pytest.fixture
def results(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # manifests name their folders relative to the working directory
    return Path("results")


def test_a_run_records_a_hash_only_for_what_it_wrote(results):
    first = _run(results, {"a.parquet": 1.0, "b.parquet": 2.0}, ran=True)
    assert first["status"] == "complete"
    assert {r["written_by"] for r in first["outputs"].values()} == {first["run_id"]}
    second = _run(results, {"a.parquet": 1.0}, ran=False)  # a run that rewrote nothing
    assert second["previous_run"] == first["run_id"]
    assert second["outputs"]["a.parquet"]["written_by"] == first["run_id"]
    assert second["outputs"]["a.parquet"]["sha256"] == first["outputs"]["a.parquet"]["sha256"]


def test_a_file_changed_after_its_run_is_never_recorded_as_valid(results):
    first = _run(results, {"a.parquet": 1.0}, ran=True)
    path = results / "synth" / "a.parquet"
    before = path.stat()
    _table(path, 9.0)  # forged: same size, modification time put back
    os.utime(path, ns=(before.st_atime_ns, before.st_mtime_ns))
    assert path.stat().st_size == before.st_size
    second = _run(results, {"a.parquet": 1.0}, ran=False)
    assert second["status"] == "incomplete" and "a.parquet" not in second["outputs"]
    (damage,) = second["damaged_outputs"]
    assert damage["path"] == "a.parquet" and first["run_id"] in damage["reason"]
    check = runs.verify_run("synth", results)
    assert not check.ok and "FAILED" in str(check)


def test_a_run_of_some_targets_keeps_the_records_of_the_other_files(results):
    first = _run(results, {"a.parquet": 1.0, "b.parquet": 2.0}, ran=True)
    partial = _run(results, {"a.parquet": 3.0}, ran=True, targets=("a.parquet",))
    assert partial["status"] == "partial" and set(partial["outputs"]) == {"a.parquet"}
    run_id, records = integrity.latest_records(results / "synth")
    assert run_id == partial["run_id"]
    assert records["a.parquet"]["written_by"] == partial["run_id"]
    assert records["b.parquet"]["written_by"] == first["run_id"]  # from the run of the whole study
    b = results / "synth" / "b.parquet"
    before = b.stat()
    _table(b, 8.0)  # forged after the partial run, size and modification time restored
    os.utime(b, ns=(before.st_atime_ns, before.st_mtime_ns))
    assert [d.path for d in integrity.check_study(results / "synth", repair=False).damaged] == ["b.parquet"]
    last = _run(results, {"b.parquet": 2.0}, ran=False, targets=("b.parquet",))
    assert last["status"] == "incomplete" and [d["path"] for d in last["damaged_outputs"]] == ["b.parquet"]


def test_the_parse_check_moves_damaged_files_aside_and_removes_temp_files(results):
    _run(results, {"a.parquet": 1.0, "b.parquet": 2.0, "c.parquet": 3.0}, ran=True)
    study = results / "synth"
    with open(study / "a.parquet", "r+b") as f:  # truncated
        f.truncate(100)
    b = study / "b.parquet"
    before = b.stat()
    _table(b, 7.0)  # edited, size and modification time restored
    os.utime(b, ns=(before.st_atime_ns, before.st_mtime_ns))
    unrecorded = study / "parts" / "d.parquet"  # e.g. written by a killed run, then truncated
    _table(unrecorded, 4.0)
    unrecorded.write_bytes(unrecorded.read_bytes()[:50])
    temp = study / "parts" / ".e.parquet.abc123.tmp"
    temp.write_bytes(b"")
    dry = integrity.check_study(study, repair=False)
    assert sorted(d.path for d in dry.damaged) == ["a.parquet", "b.parquet", "parts/d.parquet"]
    assert (study / "a.parquet").is_file() and temp.is_file()  # a dry run moves nothing
    check = integrity.check_study(study)
    assert sorted(d.path for d in check.damaged) == ["a.parquet", "b.parquet", "parts/d.parquet"]
    for damage in check.damaged:
        assert not (study / damage.path).exists() and Path(damage.moved_to).is_file()
        assert damage.path in str(damage) and "moved to" in str(damage)
    assert (study / "c.parquet").is_file() and not temp.exists()
    assert check.removed_temp == ["parts/.e.parquet.abc123.tmp"]
    assert integrity.check_study(study).damaged == []  # damaged/ is not checked again


def test_files_a_killed_run_rewrote_are_kept_and_attributed_to_it(results):
    first = _run(results, {"a.parquet": 1.0, "b.parquet": 2.0}, ran=True)
    killed = runs.start_run(_config(), workflow_dir=ROOT, results_dir=results)  # never finishes
    study = results / "synth"
    _table(study / "a.parquet", 5.0)  # its job rewrote a.parquet (a new seed, say), then kill -9
    _table(study / "b.parquet", 6.0)
    with open(study / "b.parquet", "r+b") as f:  # ... and b.parquet was truncated since
        f.truncate(60)
    check = integrity.check_study(study, repair=False)
    assert [d.path for d in check.damaged] == ["b.parquet"]  # a.parquet is whole: Snakemake resumes
    third = _run(results, {"a.parquet": 1.0}, ran=False)
    assert third["status"] == "complete" and third["previous_run"] == first["run_id"]
    record = third["outputs"]["a.parquet"]
    assert record["written_by"] == killed["run_id"] and record["hashed_by"] == third["run_id"]


def test_an_untouched_study_is_checked_without_reading_a_file(results, monkeypatch):
    _run(results, {"a.parquet": 1.0, "b.parquet": 2.0}, ran=True)
    monkeypatch.setattr(integrity, "file_sha256", lambda path: pytest.fail(f"hashed {path}"))
    check = integrity.check_study(results / "synth")
    assert check.checked == 2 and check.hashed == 0 and check.damaged == []


def test_a_full_disk_still_ends_the_run_as_failed(results, monkeypatch):
    m = runs.start_run(_config(), workflow_dir=ROOT, results_dir=results)
    path = _table(results / "synth" / "a.parquet", 1.0)

    def full_disk(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(manifest_module, "write_json", full_disk)
    job = {"rule": "tables", "name": "tables", "outputs": [path], "ran": True}
    end = runs.finish_run(m, succeeded=False, whole_study=True, jobs=[job])  # the error handler
    assert end["status"] == "failed" and "No space left" in end["end_error"]
    for manifest in (results / "synth" / "run.json", results / "synth" / "runs" / f"{m['run_id']}.json"):
        recorded = json.loads(manifest.read_text())
        assert recorded["status"] == "failed" and recorded["end_recorded"] is False
    (row,) = runs.build_registry(results).itertuples()
    assert row.status == "failed" and row.outputs != "ok"
    assert not runs.verify_run("synth", results).ok
    assert [p.name for p in (results / "synth").rglob("*.failed")] == []  # the fallbacks were used


def test_a_failed_run_never_verifies_and_a_comparison_says_what_it_lacks(results):
    m = runs.start_run(_config("good"), workflow_dir=ROOT, results_dir=results)
    good = results / "good" / "metrics.parquet"
    write_table(
        pd.DataFrame({"case": ["speeds"], "speed_kmh": [40.0], "tire": ["linear"], "peak_body_acc": [2.0]}),
        good,
    )
    job = {"rule": "paper", "name": "paper", "outputs": [str(good)], "ran": True}
    assert runs.finish_run(m, succeeded=True, whole_study=True, jobs=[job])["headline"]
    m = runs.start_run(_config("bad"), workflow_dir=ROOT, results_dir=results)
    bad = runs.finish_run(
        m,
        succeeded=False,
        whole_study=True,
        jobs=[{"rule": "paper", "name": "paper", "outputs": ["results/bad/metrics.parquet"], "ran": True}],
    )
    assert bad["status"] == "failed" and bad["missing_outputs"] == ["metrics.parquet"]
    check = runs.verify_run("bad", results)
    assert not check.ok and check.not_written == ["metrics.parquet"] and "OK" not in str(check)
    text = runs.format_comparison(runs.compare_runs("good", "bad", results))
    assert "B: failed run; no headline metrics" in text and "metrics.parquet" in text
    assert "is the same" not in text
    registry = runs.build_registry(results).set_index("study")
    assert registry.loc["bad", "outputs"] == "failed run, 1 not written"
    assert registry.loc["good", "outputs"] == "ok"


def test_the_lock_note_says_whether_the_holder_is_alive(results):
    m = runs.start_run(_config(), workflow_dir=ROOT, results_dir=results)  # pid: this process
    locks = Path(".snakemake/locks")
    assert integrity.lock_holder(results / "synth", locks) is None  # no lock
    locks.mkdir(parents=True)
    (locks / "0.output.lock").write_text("results/synth/a.parquet\n")
    holder = integrity.lock_holder(results / "synth", locks)
    assert holder.alive and holder.run_id == m["run_id"] and holder.pid == os.getpid()
    assert "still running" in holder.message() and "do not --unlock" in holder.message()
    assert "STILL RUNNING: --unlock refused" in holder.message(unlocking=True)
    gone = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    path = results / "synth" / "run.json"
    recorded = json.loads(path.read_text())
    recorded["host"]["pid"] = int(gone.stdout)
    path.write_text(json.dumps(recorded))
    holder = integrity.lock_holder(results / "synth", locks)
    assert (
        holder.alive is False and "no longer running" in holder.message() and "--unlock" in holder.message()
    )
    assert integrity.lock_holder(results / "other", locks) is None  # the lock names no file of it


# --- the scenarios, end to end ---------------------------------------------------------------

slow = pytest.mark.slow


def _copy_project(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    for item in ("Snakefile", "workflow", "config"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item)
    (dest / "micro.yaml").write_text(yaml.safe_dump(MICRO))
    return dest


def _snakemake(workdir, *args):
    return subprocess.run(
        [SNAKEMAKE, "-j2", "--configfile", "micro.yaml", *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )


def _ok(run):
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-4000:]
    return run


def _manifest(workdir) -> dict:
    return json.loads((workdir / "results" / "micro" / "run.json").read_text())


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The micro study, run once to completion."""
    workdir = _copy_project(tmp_path_factory.mktemp("integrity") / "project")
    _ok(_snakemake(workdir))
    assert _manifest(workdir)["status"] == "complete"
    return workdir


@pytest.fixture
def copy(finished, tmp_path):
    """A copy of the finished project (results, Snakemake's metadata, modification times)."""
    dest = tmp_path / "project"
    shutil.copytree(finished, dest, symlinks=True)
    return dest


@slow
def test_a_forged_result_is_rebuilt_and_never_reported_as_a_change(finished, copy):
    first = _manifest(finished)
    path = copy / "results" / "micro" / INDICES
    before = path.stat()
    forged = read_table(path)
    forged.loc[0, "ST"] += 0.25
    write_table(forged, path)
    os.utime(path, ns=(before.st_atime_ns, before.st_mtime_ns))
    (copy / "dpi.yaml").write_text("figures: {dpi: 51}\n")  # a run that rewrites only figures
    run = _ok(_snakemake(copy, "--configfile", "micro.yaml", "dpi.yaml"))
    assert f"Integrity: {INDICES}:" in run.stderr and "moved to" in run.stderr
    second = _manifest(copy)
    assert second["status"] == "complete"
    assert second["outputs"][INDICES]["sha256"] == first["outputs"][INDICES]["sha256"]
    assert second["outputs"][INDICES]["written_by"] == second["run_id"]  # rebuilt by this run
    assert second["indices"] == first["indices"]
    (kept,) = (copy / "results" / "micro" / "damaged").rglob("indices.parquet")
    assert read_table(kept).loc[0, "ST"] == forged.loc[0, "ST"]  # the forged copy is kept aside
    comparison = runs.compare_runs(first["run_id"], "micro", copy / "results")
    assert (comparison.indices["B - A"].fillna(0) == 0).all()
    assert "none: every headline metric and ST index is the same" in runs.format_comparison(comparison)
    assert runs.verify_run("micro", copy / "results").ok
    summary = (copy / "results" / "micro" / "summary.md").read_text()
    assert summary == (finished / "results" / "micro" / "summary.md").read_text()


@slow
def test_truncated_files_and_a_stale_temp_file_are_repaired_and_good_output_kept(finished, copy):
    first = _manifest(finished)
    study = copy / "results" / "micro"
    for rel in (PART, INDICES):
        with open(study / rel, "r+b") as f:
            f.truncate((study / rel).stat().st_size // 2)
    temp = (study / PART).with_name(".metrics-0000.parquet.x1y2z3.tmp")  # a kill -9 mid-write
    temp.write_bytes(b"")
    run = _ok(_snakemake(copy))
    assert f"Integrity: {PART}:" in run.stderr and f"Integrity: {INDICES}:" in run.stderr
    assert "removed 1 temporary file" in run.stderr and not temp.exists()
    second = _manifest(copy)
    assert second["status"] == "complete"
    for rel, record in first["outputs"].items():  # every output back, the same bytes
        assert second["outputs"][rel]["sha256"] == record["sha256"], rel
    assert second["intermediates"][PART]["sha256"] == first["intermediates"][PART]["sha256"]
    assert runs.verify_run("micro", copy / "results").ok


@slow
def test_a_failed_run_is_not_ok_anywhere(finished, copy):
    (copy / "workflow" / "scripts" / "paper.py").write_text("raise RuntimeError('broken on purpose')\n")
    run = _snakemake(copy, "--forcerun", "paper")
    assert run.returncode != 0
    failed = _manifest(copy)
    assert failed["status"] == "failed" and failed["missing_outputs"]
    check = runs.verify_run("micro", copy / "results")
    assert not check.ok and "FAILED" in str(check)
    before = _manifest(finished)["run_id"]
    text = runs.format_comparison(runs.compare_runs(before, "micro", copy / "results"))
    assert "B: failed run; no headline metrics" in text and "declared outputs never written" in text
    assert "is the same" not in text
    registry = runs.build_registry(copy / "results").set_index("run_id")
    assert registry.loc[failed["run_id"], "outputs"].startswith("failed run")


@slow
def test_a_held_lock_is_named_with_whether_its_run_is_alive(copy):
    path = copy / "results" / "micro" / "run.json"
    recorded = json.loads(path.read_text())
    recorded.update(status="running", run_id="20990101T000000Z-abcdef")
    recorded["host"]["pid"] = os.getpid()  # alive: this process
    path.write_text(json.dumps(recorded))
    locks = copy / ".snakemake" / "locks"
    locks.mkdir(parents=True, exist_ok=True)
    (locks / "0.output.lock").write_text(f"results/micro/{INDICES}\n")
    run = _snakemake(copy, "-n")
    assert "Lock: Snakemake's lock on results/micro/ is held by run 20990101T000000Z-abcdef" in run.stderr
    assert "still running" in run.stderr and "do not --unlock" in run.stderr
    unlock = _snakemake(copy, "--unlock")
    assert unlock.returncode == 2 and "--unlock refused" in unlock.stderr
    assert (locks / "0.output.lock").is_file()  # the live run's lock stays
