"""Design optimisation: from sensitivity to choice (``qvm optimize``, the optimize stage).

A :class:`~qvm.optimize.problem.DesignProblem` names the design variables (any of the five
parameters, over the vehicle file's ranges or explicit bounds, the others at the vehicle's
reference values), the objectives (metrics, minimised), the constraints (``M<=X``; in robust mode
also ``P(M>X)<=p``) and the operating points (road, speeds, tyre): a design is judged by its worst
case over the speeds. Two evaluation routes (:mod:`.evaluate`), chosen by what is asked:

* ``spectral``: the linear model on an ISO 8608 road, stationary metrics, by
  :func:`qvm.measures.spectral.stationary_rms`, exact, vectorised over the population;
* ``time-domain``: everything else (the paper's bumps, profile CSVs, peak metrics, the lift-off
  tyre, nonlinear suspensions) through :func:`qvm.solve.simulate`, a population per batch, one
  generated road for every candidate (common random numbers).

:mod:`.algorithms` runs pymoo (NSGA-II for two or three objectives, differential evolution for
one), seeded, and keeps the hypervolume per generation; :mod:`.decisions` picks the knee of the
front and places the vehicle's reference design against it; :mod:`.robust` judges a candidate
over the vehicle file's ``distributions`` taken as tolerances around it (mean + k std, and
reliability constraints).

Layer: beside :mod:`qvm.sensitivity`. May import qvm.store, qvm.solve, qvm.measures,
qvm.vehicle, qvm.road, qvm.kernels and qvm.schemas; never qvm.study, qvm.stages, qvm.report,
qvm.plots, qvm.runs or qvm.cli. Importable without Snakemake; numba (through qvm.solve) and
pymoo are imported on use.
"""

from qvm.optimize.problem import (
    AGGREGATES,
    ROUTES,
    Constraint,
    DesignProblem,
    OptimizeError,
    Reliability,
    parse_bounds,
    parse_constraint,
)

__all__ = [
    "AGGREGATES",
    "ROUTES",
    "Constraint",
    "DesignProblem",
    "OptimizeError",
    "Reliability",
    "parse_bounds",
    "parse_constraint",
]
