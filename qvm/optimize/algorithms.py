"""The optimisers: pymoo's NSGA-II for two or three objectives, differential evolution for one.

Both are seeded (the same problem, population, generations and seed give the same front) and
run a whole population per evaluation call (:class:`qvm.optimize.evaluate.Evaluator`).
Constraints reach pymoo as G <= 0 (``metric / limit - 1``, ``P - p``), which both algorithms
treat by feasibility first (a feasible design beats an infeasible one, two infeasible ones
compare by their violation).

Each generation's feasible non-dominated set is kept; after the run the hypervolume of every
generation's set is taken with pymoo's indicator in the objectives normalised by the final
front (ideal 0, nadir 1, reference point 1.1 in each objective), so the history of one run is on
one scale. With one objective the history holds the best value per generation and no
hypervolume (NaN).

Why pymoo: NSGA-II with constraint domination, the hypervolume indicator and the decision
making (high trade-off points, pseudo-weights) in one seeded package, vectorised evaluation of
a population; the spectral route makes an evaluation cheaper than the algorithm's own
bookkeeping, so nothing faster is to be had from a compiled optimiser.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from qvm.optimize.evaluate import Evaluation, Evaluator
from qvm.optimize.problem import DesignProblem

__all__ = [
    "DEFAULT_POPULATION",
    "DEFAULT_GENERATIONS",
    "HV_REFERENCE",
    "OptimizationResult",
    "run_optimization",
    "check_sizes",
    "hypervolume",
    "nondominated",
]

DEFAULT_POPULATION = 40
DEFAULT_GENERATIONS = 60
HV_REFERENCE = 1.1  # reference point of the normalised hypervolume, in each objective [-]
MAX_POPULATION = 10000
MAX_GENERATIONS = 10000


def nondominated(F: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of F (minimisation), duplicates kept once."""
    F = np.asarray(F, dtype=float)
    keep = []
    for i in range(F.shape[0]):
        dominated = np.any(np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1))
        duplicate = any(np.array_equal(F[i], F[j]) for j in keep)
        if not dominated and not duplicate:
            keep.append(i)
    return np.array(keep, dtype=int)


def hypervolume(F: np.ndarray, ideal: np.ndarray, nadir: np.ndarray) -> float:
    """pymoo's hypervolume of F normalised by (ideal, nadir), reference point HV_REFERENCE. [-]"""
    from pymoo.indicators.hv import Hypervolume  # on use: pymoo loads its operators at import

    F = np.atleast_2d(np.asarray(F, dtype=float))
    if F.size == 0:
        return 0.0
    span = np.where(nadir > ideal, nadir - ideal, 1.0)
    indicator = Hypervolume(ref_point=np.full(F.shape[1], HV_REFERENCE), norm_ref_point=False)
    return float(indicator.do((F - ideal) / span))


@dataclass
class OptimizationResult:
    """A finished optimisation.

    Attributes
    ----------
    problem : DesignProblem
    X : ndarray, shape (n_front, n_vary)
        The feasible non-dominated designs, sorted by the first objective [SI units].
    evaluation : Evaluation
        Their metrics (the optimiser's own evaluations, not recomputed).
    history : DataFrame
        generation, evaluations, best (the first objective's least feasible value), hypervolume.
    evaluations : int
        Candidates evaluated.
    seconds : float
        Wall time of the run. [s]
    population, generations, seed : int
    """

    problem: DesignProblem
    X: np.ndarray
    evaluation: Evaluation
    history: pd.DataFrame
    evaluations: int
    seconds: float
    population: int
    generations: int
    seed: int
    runs: int = 0
    extra: dict = field(default_factory=dict)

    @property
    def F(self) -> np.ndarray:
        return self.evaluation.objectives(self.problem)

    def front_frame(self) -> pd.DataFrame:
        """The front as a table: varied parameters, every objective and constrained metric,
        the reliability constraints' probabilities; sorted by the first objective."""
        frame = pd.DataFrame(self.X, columns=list(self.problem.vary))
        for name in self.problem.metrics:
            frame[name] = self.evaluation.metrics[name]
        for text, prob in self.evaluation.probabilities.items():
            frame[text] = prob
        return frame

    def records(self) -> list[dict]:
        return [{k: float(v) for k, v in row.items()} for row in self.front_frame().to_dict("records")]


class _Recorder:
    """pymoo callback: each generation's feasible non-dominated objectives and the count."""

    def __init__(self, progress=None, every=10):
        from pymoo.core.callback import Callback  # pymoo: 2.4 s to import, only when optimising

        recorder = self

        class _Callback(Callback):
            def notify(self, algorithm):
                recorder.notify(algorithm)

        self.callback = _Callback()
        self.progress = progress
        self.every = every
        self.rows = []  # (generation, evaluations, F of the feasible non-dominated set)

    def notify(self, algorithm):
        opt = algorithm.opt
        F = opt.get("F")
        feasible = opt.get("FEAS").ravel() if opt.get("FEAS") is not None else np.ones(len(F), bool)
        F = F[feasible] if len(F) else F
        self.rows.append((algorithm.n_gen, algorithm.evaluator.n_eval, np.array(F, dtype=float)))
        if self.progress is not None and (algorithm.n_gen % self.every == 0 or algorithm.n_gen == 1):
            best = f"{F[:, 0].min():.6g}" if len(F) else "none feasible"
            self.progress(
                f"generation {algorithm.n_gen}: {algorithm.evaluator.n_eval} evaluations, "
                f"{len(F)} feasible non-dominated, best first objective {best}"
            )


def check_sizes(population, generations, seed, labels=None):
    """Refuse a population, generation count or seed out of bounds, naming it by ``labels``."""
    labels = {"population": "--population", "generations": "--generations", "seed": "--seed"} | (labels or {})
    for key, value, lo, hi in (
        ("population", population, 4, MAX_POPULATION),
        ("generations", generations, 1, MAX_GENERATIONS),
        ("seed", seed, 0, 2**32 - 1),
    ):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or not lo <= value <= hi:
            raise ValueError(f"{labels.get(key, key)}: expected an integer in [{lo}, {hi}]; got {value!r}")


def run_optimization(
    problem: DesignProblem,
    *,
    population=DEFAULT_POPULATION,
    generations=DEFAULT_GENERATIONS,
    seed=None,
    progress=None,
    labels=None,
) -> OptimizationResult:
    """Optimise a design problem with pymoo.

    Parameters
    ----------
    problem : DesignProblem
    population, generations : int
        Population size and number of generations; evaluations = population x generations.
    seed : int, optional
        The optimiser's seed; default the problem's.
    progress : callable(str), optional
        Receives a line every tenth generation.
    labels : dict, optional
        Names of population, generations and seed in messages (flags or config keys).

    Returns
    -------
    OptimizationResult
    """
    from pymoo.core.problem import Problem  # pymoo: 2.4 s to import, only when optimising
    from pymoo.optimize import minimize  # pymoo: 2.4 s to import, only when optimising

    seed = problem.seed if seed is None else seed
    check_sizes(population, generations, seed, labels)
    evaluator = Evaluator(problem)
    n_obj = len(problem.objectives)

    class _Problem(Problem):
        def __init__(self):
            super().__init__(
                n_var=len(problem.vary),
                n_obj=n_obj,
                n_ieq_constr=len(problem.constraints),
                xl=problem.lower,
                xu=problem.upper,
            )

        def _evaluate(self, X, out, *args, **kwargs):
            ev = evaluator(X)
            out["F"] = ev.objectives(problem)
            if problem.constraints:
                out["G"] = ev.constraint_values(problem)

    if n_obj == 1:
        from pymoo.algorithms.soo.nonconvex.de import DE  # pymoo: 2.4 s to import, only when optimising

        algorithm = DE(pop_size=population, variant="DE/rand/1/bin", CR=0.9, dither="vector")
    else:
        from pymoo.algorithms.moo.nsga2 import NSGA2  # pymoo: 2.4 s to import, only when optimising

        algorithm = NSGA2(pop_size=population, eliminate_duplicates=True)
    recorder = _Recorder(progress)
    start = time.perf_counter()
    res = minimize(
        _Problem(),
        algorithm,
        ("n_gen", generations),
        seed=int(seed),
        callback=recorder.callback,
        verbose=False,
        save_history=False,
    )
    seconds = time.perf_counter() - start
    X = _front(res)
    evaluation = evaluator(X) if len(X) else None
    evaluator.evaluations -= len(X)  # the front's metrics recomputed for the table: not a search step
    if evaluation is not None:
        order = np.argsort(evaluation.metrics[problem.objectives[0]], kind="stable")
        X = X[order]
        evaluation = Evaluation(
            {k: v[order] for k, v in evaluation.metrics.items()},
            {k: v[order] for k, v in evaluation.probabilities.items()},
            {k: v[:, order] for k, v in evaluation.per_speed.items()},
        )
    else:
        evaluation = Evaluation({m: np.empty(0) for m in problem.metrics}, {}, {})
    history = _history(recorder.rows, evaluation.objectives(problem) if len(X) else None, n_obj)
    return OptimizationResult(
        problem=problem,
        X=X,
        evaluation=evaluation,
        history=history,
        evaluations=int(res.algorithm.evaluator.n_eval),
        seconds=seconds,
        population=int(population),
        generations=int(generations),
        seed=int(seed),
        runs=evaluator.runs,
    )


def _front(res) -> np.ndarray:
    """The feasible non-dominated designs of the final population (pymoo's ``res.opt``)."""
    opt = res.opt
    if opt is None or len(opt) == 0:
        return np.empty((0, res.problem.n_var))
    feasible = opt.get("FEAS").ravel()
    X = np.atleast_2d(opt.get("X"))[feasible]
    F = np.atleast_2d(opt.get("F"))[feasible]
    if len(X) == 0:
        return np.empty((0, res.problem.n_var))
    keep = nondominated(F)
    return X[keep][: 1 if F.shape[1] == 1 else None]


def _history(rows, final_F, n_obj) -> pd.DataFrame:
    ideal = nadir = None
    if final_F is not None and n_obj > 1:
        ideal, nadir = final_F.min(axis=0), final_F.max(axis=0)
    records = []
    for generation, evaluations, F in rows:
        best = float(F[:, 0].min()) if len(F) else np.nan
        hv = hypervolume(F, ideal, nadir) if ideal is not None else np.nan
        records.append(
            {"generation": generation, "evaluations": evaluations, "best": best, "hypervolume": hv}
        )
    return pd.DataFrame(records, columns=["generation", "evaluations", "best", "hypervolume"])
