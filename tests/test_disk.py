"""A disk that fills up: the workflow refuses a study too large for it, and a job that runs out of
space mid-write leaves no output (qvm.store's atomic writes) and reruns to the same bytes.

A full disk is imitated with a file-size limit (RLIMIT_FSIZE) in a subprocess: a write past it
fails with EFBIG as one on a full disk fails with ENOSPC, through the same code path.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from workflow_helpers import SNAKEMAKE, make_project

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"
LIMIT = 200_000  # [B] the file-size limit: the chunk's series part below takes ~1.5 MB

# one Sobol chunk of a small study: N = 16 (192 runs), 3 s at 1 ms, series at 50 Hz
CHUNK = """
import errno, resource, signal, sys
from qvm.study.config import load_config
from qvm.stages.paper import make_sobol_samples, run_sobol_chunk
out, limit = sys.argv[1], int(sys.argv[2])
config = load_config({config!r})
config["sobol"].update(n_base=16, chunk_size=192)
config["simulation"]["duration"] = 3.0
make_sobol_samples(config["vehicle"], config["sobol"], out + "/samples.parquet")
if limit:
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit: OSError(EFBIG)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
try:
    run_sobol_chunk(config["vehicle"], out + "/samples.parquet", config["road"], 40, "linear",
                    config["simulation"], 0, 192, 20, out + "/metrics.parquet", out + "/series.parquet")
except OSError as exc:
    sys.exit(3 if exc.errno == errno.EFBIG else 1)
"""


def _chunk(out: Path, limit: int = 0) -> subprocess.CompletedProcess:
    out.mkdir(exist_ok=True)
    script = CHUNK.format(config=str(CONFIG))
    return subprocess.run(
        [sys.executable, "-c", script, str(out), str(limit)], cwd=ROOT, capture_output=True, text=True
    )


@pytest.mark.slow
def test_a_chunk_that_runs_out_of_space_leaves_nothing_and_reruns_identically(tmp_path):
    reference = _chunk(tmp_path / "reference")
    assert reference.returncode == 0, reference.stderr[-2000:]
    assert (tmp_path / "reference" / "series.parquet").stat().st_size > LIMIT  # the limit bites

    full = _chunk(tmp_path / "rerun", limit=LIMIT)
    assert full.returncode == 3, full.stderr[-2000:]  # failed on EFBIG, not on anything else
    left = sorted(p.name for p in (tmp_path / "rerun").iterdir())
    assert left == ["samples.parquet"]  # no series, no metrics, no temporary file

    rerun = _chunk(tmp_path / "rerun")  # space freed
    assert rerun.returncode == 0, rerun.stderr[-2000:]
    for name in ("series.parquet", "metrics.parquet"):
        assert (tmp_path / "rerun" / name).read_bytes() == (tmp_path / "reference" / name).read_bytes()


def _workflow(workdir: Path, *args) -> subprocess.CompletedProcess:
    # 2^20 base samples with every series channel at full rate: ~7 TB, more than any test
    # machine has (at 2^16 the default channels are ~160 GB, which a large disk holds)
    big = "sobol={n_base: 1048576, timeseries_rate_hz: 1000, chunk_size: 65536, timeseries_channels: all}"
    return subprocess.run(
        [SNAKEMAKE, "-j1", "--configfile", "tiny.yaml", "--config", big, *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=600,
    )


@pytest.mark.slow
def test_the_workflow_refuses_a_study_too_large_for_the_disk_before_any_job(tmp_path):
    workdir = make_project(tmp_path)
    run = _workflow(workdir)
    assert run.returncode == 2
    assert "study tiny: about" in run.stderr and "Disk error: results/tiny needs about" in run.stderr
    for key in ("sobol.n_base", "sobol.timeseries_rate_hz", "simulation.duration", "speeds_kmh"):
        assert key in run.stderr
    assert "timeseries_rate_hz: 0" in run.stderr and "Traceback" not in run.stderr
    assert not (workdir / "results").exists() and not (workdir / ".snakemake" / "locks").exists()


@pytest.mark.slow
@pytest.mark.parametrize("args", [["-n"], ["--lint"]], ids=["dry-run", "lint"])
def test_commands_that_write_nothing_print_the_estimate_and_are_not_refused(tmp_path, args):
    run = _workflow(make_project(tmp_path), *args)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "study tiny: about" in run.stderr and "Disk error" not in run.stderr


def test_short_flag_clusters_with_dry_run_write_nothing():
    # writes_nothing is defined in disk.smk; run its source alone
    source = (ROOT / "workflow" / "rules" / "disk.smk").read_text()
    code = source[: source.index("if workflow.is_main_process")]
    space = {}
    exec(compile(textwrap.dedent(code), "disk.smk", "exec"), space)  # noqa: S102
    writes_nothing = space["writes_nothing"]
    assert writes_nothing(["-np"]) and writes_nothing(["--dry-run"]) and writes_nothing(["--report=r.html"])
    assert not writes_nothing(["-j2", "--configfile", "tiny.yaml", "--config", "sobol={n_base: 64}"])
