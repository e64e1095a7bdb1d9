"""The optimize stage through Snakemake at a tiny size: two problems, one per route.

The stage's own numerics are tested in test_optimize.py; here the workflow: the outputs of the
results layout with their units, the front's designs re-evaluated outside the workflow to the
same metrics, the figures written, the summary section, and a rerun with nothing to do.
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
from workflow_helpers import SNAKEMAKE, TIMEOUT, make_project

from qvm.optimize.evaluate import Evaluator
from qvm.store import read_table, read_units
from qvm.study.config import load_config
from qvm.study.optimize import problem_from_config

pytestmark = pytest.mark.slow

STUDY = "tiny_opt"
CONFIG = f"""\
study: {STUDY}
speeds_kmh: [40]
tire_models: [linear]
simulation: {{dt: 0.001, duration: 3.0}}
verification: {{amplitude: 0.1, omega: 2.0, duration: 1.0}}
oat: {{speed_kmh: 40}}
figures: {{dpi: 50}}
optimize:
  population: 8
  generations: 4
  seed: 3
  problems:
    spectral_c:
      objectives: [rms_weighted_body_acc, dlc]
      vary: [c_d]
      constraints: ["rms_travel<=0.02"]
      road: "iso8608:C"
      speeds_kmh: [40, 72]
      tire: linear
    bumps:
      objectives: [rms_weighted_body_acc]
      vary: [c_d]
      road: study
      speeds_kmh: [40]
      tire: liftoff
"""
PROBLEMS = ("spectral_c", "bumps")


def _targets():
    out = []
    for problem in PROBLEMS:
        out += [
            f"results/{STUDY}/optimize/{problem}/{name}" for name in ("pareto.parquet", "history.parquet")
        ]
        out += [
            f"results/{STUDY}/figures/pareto_{problem}.png",
            f"results/{STUDY}/figures/pareto_{problem}_designs.png",
        ]
    return out


def _snakemake(workdir, *args):
    return subprocess.run(
        [SNAKEMAKE, *_targets(), "-j2", "--configfile", "opt.yaml", *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    workdir = make_project(tmp_path_factory.mktemp("optimize_stage"))
    (workdir / "opt.yaml").write_text(CONFIG)
    run = _snakemake(workdir)
    assert run.returncode == 0, run.stderr[-4000:]
    return workdir


def test_each_problem_writes_its_front_history_and_figures(project):
    results = project / "results" / STUDY
    for problem in PROBLEMS:
        pareto = read_table(results / "optimize" / problem / "pareto.parquet")
        units = read_units(results / "optimize" / problem / "pareto.parquet")
        assert len(pareto) >= 1 and units["c_d"] == "N*s/m" and units["rms_weighted_body_acc"] == "m/s^2"
        history = read_table(results / "optimize" / problem / "history.parquet")
        assert list(history["generation"]) == list(range(1, 5))
        assert np.all(np.diff(history["evaluations"]) > 0)
        decision = json.loads((results / "optimize" / problem / "decision.json").read_text())
        assert "verdict" in json.dumps(decision)
        for suffix in ("", "_designs"):
            png = results / "figures" / f"pareto_{problem}{suffix}.png"
            assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000


def test_front_designs_re_evaluate_to_the_same_metrics(project):
    """A front design evaluated again outside the workflow gives the metrics the table holds."""
    config = load_config(project / "config" / "config.yaml", project / "opt.yaml")
    for name in PROBLEMS:
        pareto = read_table(project / "results" / STUDY / "optimize" / name / "pareto.parquet")
        problem = problem_from_config(
            config, name, vehicle=project / "config" / "vehicles" / "lajqi2012.yaml"
        )
        evaluation = Evaluator(problem)(pareto[list(problem.vary)].to_numpy())
        for metric in problem.metrics:
            np.testing.assert_allclose(evaluation.metrics[metric], pareto[metric], rtol=1e-9, err_msg=metric)


def test_the_constraint_holds_on_every_front_design(project):
    pareto = read_table(project / "results" / STUDY / "optimize" / "spectral_c" / "pareto.parquet")
    assert (pareto["rms_travel"] <= 0.02).all()


def test_rerun_has_nothing_to_do(project):
    run = _snakemake(project, "-n")
    assert run.returncode == 0 and "Nothing to be done" in run.stdout + run.stderr
