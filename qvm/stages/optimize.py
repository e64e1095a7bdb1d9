"""The optimize stage of a study (config key ``optimize``): one design problem per job.

:func:`run_problem` poses ``optimize.problems.<name>`` (:func:`qvm.study.optimize.problem_from_config`),
runs it (:func:`qvm.optimize.algorithms.run_optimization`), takes the decisions
(:func:`qvm.optimize.decisions.decide`) and writes under ``results/<study>/optimize/<name>/``:

- ``pareto.parquet``: the feasible non-dominated designs sorted by the first objective: the varied
  parameters, every objective and constrained metric (SI units in the field metadata), each
  reliability constraint's probability, and ``knee`` (True on the knee's row);
- ``history.parquet``: generation, evaluations, best (the first objective's least feasible
  value), hypervolume (in the objectives scaled to the final front's ideal and nadir, reference point 1.1; NaN for one objective);
- ``decision.json``: the problem as posed, the route, the knee, the reference design's metrics,
  whether the front dominates it and by how much, and the verdict.

:func:`draw_figures` draws ``figures/pareto_<name>.png`` and ``figures/pareto_<name>_designs.png``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from qvm.measures.columns import ALL_METRIC_UNITS
from qvm.optimize.decisions import decide
from qvm.store import atomic_path, read_table, write_table
from qvm.study.optimize import problem_from_config
from qvm.vehicle.parameters import PARAMETER_UNITS

__all__ = ["HISTORY_UNITS", "run_problem", "draw_figures"]

HISTORY_UNITS = {"generation": "1", "evaluations": "1", "best": "", "hypervolume": "1"}


def _config(vehicle, road, simulation, settings, name, problem):
    return {
        "vehicle": vehicle,
        "road": road,
        "simulation": simulation,
        "optimize": {**settings, "problems": {name: problem}},
    }


def run_problem(vehicle, road, simulation, settings, name, problem, pareto_path, history_path, decision_path):
    """Run one design problem and write its front, history and decisions.

    Parameters
    ----------
    vehicle : str
        The study's vehicle file.
    road, simulation : dict
        The study config's ``road`` (for ``road: study``) and ``simulation`` (its ``dt``).
    settings : dict
        ``optimize.population``, ``generations`` and ``seed``.
    name : str
    problem : dict
        ``optimize.problems.<name>``.
    """
    from qvm.optimize.algorithms import run_optimization  # pymoo (and numba in the time domain)

    design = problem_from_config(_config(vehicle, road, simulation, settings, name, problem), name)

    def progress(line):
        print(f"optimize {name}: {line}", file=sys.stderr)

    result = run_optimization(
        design,
        population=settings["population"],
        generations=settings["generations"],
        seed=settings["seed"],
        progress=progress,
        labels={k: f"key 'optimize.{k}'" for k in ("population", "generations", "seed")},
    )
    decision = decide(result)
    progress(f"{result.evaluations} evaluations in {result.seconds:.3g} s: {decision.verdict}")
    front = result.front_frame()
    front["knee"] = np.arange(len(front)) == (decision.knee if decision.knee is not None else -1)
    units = {n: PARAMETER_UNITS[n] for n in design.vary} | {m: ALL_METRIC_UNITS[m] for m in design.metrics}
    units |= {c.text: "1" for c in design.reliability} | {"knee": ""}
    write_table(
        front, pareto_path, units=units, metadata={"route": design.route, "verdict": decision.verdict}
    )
    history = result.history.copy()
    write_table(history, history_path, units=HISTORY_UNITS | {"best": ALL_METRIC_UNITS[design.objectives[0]]})
    record = {
        "problem": name,
        "title": f"{name}: {design.describe_road()}, {design.aggregate} over "
        f"{', '.join(f'{v:g}' for v in design.speeds_kmh)} km/h, {design.tire} tyre ({design.route})",
        "route": design.route,
        "road": design.describe_road(),
        "speeds_kmh": list(design.speeds_kmh),
        "tire": design.tire,
        "objectives": list(design.objectives),
        "vary": list(design.vary),
        "bounds": {k: list(v) for k, v in design.bounds.items()},
        "constraints": [c.text for c in design.constraints],
        "robust": design.robust,
        "population": result.population,
        "generations": result.generations,
        "seed": result.seed,
        "evaluations": result.evaluations,
        "seconds": result.seconds,
        "designs": len(front),
        "hypervolume": None
        if history["hypervolume"].isna().all()
        else float(history["hypervolume"].iloc[-1]),
        "knee": decision.knee,
        "knee_method": decision.knee_method,
        "reference": decision.reference,
        "dominated": decision.placement.dominated,
        "reference_feasible": decision.placement.feasible,
        "compared_with": decision.placement.by,
        "change": decision.placement.change,
        "verdict": decision.verdict,
    }
    with atomic_path(decision_path) as tmp:
        tmp.write_text(json.dumps(record, indent=1) + "\n")


def draw_figures(pareto_path, history_path, decision_path, front_png, designs_png, dpi=120):
    """The problem's front and its designs in parameter space (:mod:`qvm.plots.optimize`)."""

    from qvm.plots.optimize import designs_figure, pareto_figure  # matplotlib: figure jobs only

    decision = json.loads(Path(decision_path).read_text())
    front = read_table(pareto_path)
    pareto_figure(front, read_table(history_path), decision, front_png, dpi=dpi)
    designs_figure(front, decision, designs_png, dpi=dpi)
