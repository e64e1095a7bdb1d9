"""Interrupted runs: killed jobs and killed workflows never leave a file taken as complete.

Every Sobol chunk job writes its metrics part, then its time-series part, each through a
temporary file renamed over the target (qvm.store.atomic_path). To kill a job at a known point
rather than by luck, the runs here load a ``sitecustomize`` hook (PYTHONPATH) that holds the
first rename onto a Sobol time-series part: at that moment the chunk's metrics part is complete
under its final name, the series is complete in its temporary file, and the job is not done.
The test then kills, and checks what a rerun makes of it. The scenarios, run one after the other
in one project directory (the tiny Sobol stage of tests/workflow_helpers.py, 4 chunk jobs):

1. power loss: the whole run (snakemake and its jobs) gets SIGKILL;
2. a job gets SIGKILL (the OOM killer), snakemake lives on;
3. Ctrl-C: SIGINT to snakemake and its jobs (the terminal's foreground process group);

and a last rerun (``--rerun-incomplete``) must give tables identical to the uninterrupted
reference run. The hook also drives the unit test of atomic writes without Snakemake.

A writer killed before its rename leaves its hidden temporary file (``.part-0001.parquet.*.tmp``)
behind; nothing removes it, and Parquet dataset readers skip it (names starting with '.').
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import psutil  # a dependency of snakemake
import pyarrow.dataset as ds
import pytest
from workflow_helpers import (
    CHUNK_SIZE,
    STUDY,
    TIMEOUT,
    command,
    differences,
    make_project,
    snakemake,
    study_run,
)

from qvm.store import read_table, write_table

HOOK = textwrap.dedent(
    '''
    """Test hook: hold the first os.replace onto a path containing $QVM_TEST_HOLD_MATCH."""
    import os
    import time

    _match = os.environ.get("QVM_TEST_HOLD_MATCH")
    _flag = os.environ.get("QVM_TEST_HOLD_FLAG")
    if _match and _flag:
        _replace = os.replace

        def _holding_replace(src, dst, *args, **kwargs):
            if _match in os.fspath(dst):
                try:  # only the first writer of this run holds
                    os.close(os.open(_flag + ".lock", os.O_CREAT | os.O_EXCL | os.O_WRONLY))
                except FileExistsError:
                    pass
                else:
                    with open(_flag + ".tmp", "w") as fh:
                        fh.write(f"{os.getpid()}\\n{os.fspath(src)}\\n{os.fspath(dst)}\\n")
                    _replace(_flag + ".tmp", _flag)
                    time.sleep(600)  # until the test kills this process
            return _replace(src, dst, *args, **kwargs)

        os.replace = _holding_replace
    '''
)
SERIES = "/sobol/timeseries/"
HOLD_TIMEOUT = 300  # [s] for a run to reach the held rename


@pytest.fixture(scope="module")
def hook(tmp_path_factory):
    directory = tmp_path_factory.mktemp("hook")
    (directory / "sitecustomize.py").write_text(HOOK)
    return directory


def _env(hook, flag=None, match=SERIES):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(hook), env.get("PYTHONPATH")]))
    if flag is not None:
        env["QVM_TEST_HOLD_MATCH"] = match
        env["QVM_TEST_HOLD_FLAG"] = str(flag)
    return env


class Held:
    """A process started in its own session, held at a rename by the hook."""

    def __init__(self, args, cwd, env, flag, log):
        self.cwd = Path(cwd)
        self.flag = Path(flag)
        self.log = Path(log)
        # the processes of a terminal take Ctrl-C; a suite started in the background by a
        # non-interactive shell (`pytest &`) has SIGINT ignored, which its children would inherit
        previous = signal.signal(signal.SIGINT, signal.SIG_DFL)
        try:
            with self.log.open("w") as out:
                self.proc = subprocess.Popen(
                    args, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True
                )
        finally:
            signal.signal(signal.SIGINT, previous)
        self.pgid = self.proc.pid

    def wait_for_hold(self):
        """(pid of the held writer, its temporary file, its target) once it holds."""
        deadline = time.monotonic() + HOLD_TIMEOUT
        while not self.flag.exists():
            if self.proc.poll() is not None:
                pytest.fail(f"exited {self.proc.returncode} before holding:\n{self.output()[-3000:]}")
            if time.monotonic() > deadline:
                pytest.fail(f"no hold within {HOLD_TIMEOUT} s:\n{self.output()[-3000:]}")
            time.sleep(0.02)
        pid, src, dst = self.flag.read_text().split("\n")[:3]
        return int(pid), self.cwd / src, self.cwd / dst  # an absolute path stays as it is

    def output(self) -> str:
        return self.log.read_text()

    def members(self):
        alive = []
        for proc in psutil.process_iter(["pid", "status"]):
            try:
                if os.getpgid(proc.pid) == self.pgid and proc.info["status"] != psutil.STATUS_ZOMBIE:
                    alive.append(proc.pid)
            except (ProcessLookupError, psutil.Error):
                continue
        return alive

    def kill_all(self):
        """SIGKILL every process of the session started here, and wait until they are gone."""
        try:
            os.killpg(self.pgid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.proc.wait(timeout=60)
        deadline = time.monotonic() + 60
        while self.members() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not self.members()

    def wait(self, timeout=TIMEOUT):
        try:
            return self.proc.wait(timeout=timeout)
        finally:
            if self.proc.poll() is None or self.members():
                self.kill_all()


def _chunk_outputs(results: Path, series_part: Path):
    """The metrics part written by the same chunk job as a Sobol time-series part."""
    chunk = series_part.stem.split("-")[1]
    tire = series_part.parent.name
    speed = series_part.parent.parent.name
    return results / "parts" / "sobol" / tire / speed / f"metrics-{chunk}.parquet"


def _incomplete_markers(workdir: Path):
    directory = workdir / ".snakemake" / "incomplete"
    return sorted(p for p in directory.iterdir() if p.is_file()) if directory.is_dir() else []


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory, hook):
    """Scenarios 1-3 and the final rerun in one project directory; what each stage saw."""
    t0 = time.monotonic()
    workdir = make_project(tmp_path_factory.mktemp("interrupted"))
    results = workdir / "results" / STUDY
    seen = {"workdir": workdir, "results": results}
    started = []

    def start(name, *args):
        flag = workdir / f"held-{name}"
        held = Held(command(*args), workdir, _env(hook, flag), flag, workdir / f"{name}.log")
        started.append(held)
        return held

    try:
        # 1. power loss while chunk k's series is complete in its temporary file
        run = start("power_loss")
        pid, tmp, target = run.wait_for_hold()
        metrics_part = _chunk_outputs(results, target)
        seen["1_before_kill"] = {
            "tmp": tmp.exists(),
            "target": target.exists(),
            "metrics": metrics_part.exists(),
        }
        run.kill_all()
        seen["1_after_kill"] = {
            "tmp": tmp.exists(),
            "target": target.exists(),
            "metrics": metrics_part.exists(),
            "metrics_rows": len(read_table(metrics_part)) if metrics_part.exists() else 0,
            "incomplete": _incomplete_markers(workdir),
            "locks": sorted((workdir / ".snakemake" / "locks").glob("*")),
            "series_files": ds.dataset(target.parent, format="parquet").files,
        }
        seen["1_rerun"] = snakemake(workdir)
        seen["1_unlock"] = snakemake(workdir, "--unlock")
        seen["1_metrics_part"] = metrics_part
        seen["1_target"] = target

        seen["times"] = [("power loss", time.monotonic())]
        # 2. SIGKILL to one job of a rerun; snakemake lives on
        run = start("job_killed", "--rerun-incomplete")
        pid, tmp, target = run.wait_for_hold()
        metrics_part = _chunk_outputs(results, target)
        os.kill(pid, signal.SIGKILL)
        seen["2_returncode"] = run.wait()
        seen["2_output"] = run.output()
        seen["2_after"] = {"target": target.exists(), "metrics": metrics_part.exists(), "tmp": tmp.exists()}

        seen["times"].append(("job killed", time.monotonic()))
        # 3. Ctrl-C to snakemake while a job holds (a chunk killed in 1 may still be marked
        # incomplete: a plain rerun refuses, as test 2 checks, so rerun as its message says)
        run = start("ctrl_c", "--rerun-incomplete")
        pid, tmp, target = run.wait_for_hold()
        metrics_part = _chunk_outputs(results, target)
        os.killpg(run.pgid, signal.SIGINT)  # a terminal's Ctrl-C reaches the whole foreground group
        seen["3_returncode"] = run.wait()  # TIMEOUT: a loaded CI machine takes its time to stop
        seen["3_output"] = run.output()
        seen["3_after"] = {
            "target": target.exists(),
            "metrics": metrics_part.exists(),
            "incomplete": _incomplete_markers(workdir),
        }

        seen["times"].append(("ctrl-c", time.monotonic()))
        # the last rerun, as snakemake's message tells a user after an interruption
        seen["final"] = snakemake(workdir, "--rerun-incomplete")
        seen["times"].append(("final", time.monotonic()))
        stamps = [t0] + [t for _, t in seen["times"]]
        print(
            "stage wall times [s]:",
            {n: round(b - a, 1) for (n, _), a, b in zip(seen["times"], stamps, stamps[1:], strict=False)},
        )
    finally:
        for held in started:
            if held.proc.poll() is None or held.members():
                held.kill_all()
    return seen


pytestmark = pytest.mark.slow


def test_power_loss_leaves_no_complete_looking_series(interrupted):
    before, after = interrupted["1_before_kill"], interrupted["1_after_kill"]
    target = interrupted["1_target"]
    # held: the series is complete in its temporary file, absent under its name
    assert before == {"tmp": True, "target": False, "metrics": True}
    # killed: it never appears under its name; readers of the dataset skip the hidden temp file
    assert after["target"] is False and after["tmp"] is True
    assert all(not Path(f).name.startswith(".") for f in after["series_files"])
    assert str(target) not in after["series_files"]
    # the metrics part of the same job is complete under its name but marked incomplete
    assert after["metrics"] is True and after["metrics_rows"] == CHUNK_SIZE
    assert after["incomplete"] and after["locks"]


def test_a_plain_rerun_does_not_take_the_killed_jobs_outputs_as_done(interrupted):
    rerun = interrupted["1_rerun"]
    output = rerun.stdout + rerun.stderr
    name = interrupted["1_metrics_part"].relative_to(interrupted["workdir"]).as_posix()
    # refused: the complete-looking metrics part is listed as incomplete (checked before the
    # stale lock, which would refuse too), and nothing ran
    assert rerun.returncode != 0
    assert "IncompleteFilesException" in output and name in output, output[-3000:]
    assert "--rerun-incomplete" in output
    assert "localrule" not in output
    assert interrupted["1_unlock"].returncode == 0


def test_a_sigkilled_job_fails_the_run_and_its_outputs_are_removed(interrupted):
    assert interrupted["2_returncode"] != 0
    output = interrupted["2_output"]
    assert "Error in rule sobol_chunk" in output, output[-3000:]
    assert interrupted["2_after"]["target"] is False
    assert interrupted["2_after"]["metrics"] is False, "the failed job's metrics part was kept"


def test_ctrl_c_stops_the_run_without_complete_looking_outputs(interrupted):
    assert interrupted["3_returncode"] != 0
    after = interrupted["3_after"]
    assert after["target"] is False
    # the held job's metrics part is either removed or left marked incomplete
    assert after["metrics"] is False or after["incomplete"], interrupted["3_output"][-3000:]


def test_the_rerun_completes_the_study_identical_to_an_uninterrupted_run(interrupted, tmp_path_factory):
    final = interrupted["final"]
    assert final.returncode == 0, final.stderr[-4000:]
    reference = study_run(tmp_path_factory)
    assert differences(reference, interrupted["results"]) == []
    assert not _incomplete_markers(interrupted["workdir"])


# --- atomic writes, without Snakemake -----------------------------------------------------

WRITER = """
import sys
import numpy as np
from qvm.store import write_table
n = int(sys.argv[2])
write_table({"t": np.arange(n) * 1e-3, "z_s": np.full(n, float(sys.argv[3]))}, sys.argv[1])
"""


def _held_writer(hook, target, value, flag, log):
    args = [sys.executable, "-c", WRITER, str(target), "200000", str(value)]
    return Held(args, target.parent, _env(hook, flag, match=target.name), flag, log)


def test_a_killed_writer_never_leaves_a_partial_file(hook, tmp_path):
    directory = tmp_path / "timeseries"
    directory.mkdir()
    target = directory / "part-0000.parquet"
    # first write: killed while its complete temporary file waits to be renamed
    writer = _held_writer(hook, target, 1.0, tmp_path / "held-1", tmp_path / "1.log")
    pid, tmp, dst = writer.wait_for_hold()
    assert dst == target and tmp.parent == directory and tmp.name.startswith(".")
    writer.kill_all()
    assert not target.exists() and tmp.exists()
    assert ds.dataset(directory, format="parquet").count_rows() == 0  # the hidden temp file is skipped

    # an old version stays whole while a killed writer was replacing it
    write_table({"t": [0.0, 1e-3], "z_s": [7.0, 7.0]}, target)
    old = read_table(target)
    writer = _held_writer(hook, target, 2.0, tmp_path / "held-2", tmp_path / "2.log")
    writer.wait_for_hold()
    writer.kill_all()
    pd.testing.assert_frame_equal(read_table(target), old)
    assert ds.dataset(directory, format="parquet").count_rows() == 2

    # and a writer that is not killed replaces it whole
    done = subprocess.run(
        [sys.executable, "-c", WRITER, str(target), "1000", "3.0"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    frame = read_table(target)
    assert len(frame) == 1000 and (frame["z_s"] == 3.0).all()
