"""Design optimisation: evaluations per second on both routes, and the time to a converged front.

Prints, for the paper's vehicle:

1. the spectral route's evaluations per second (a population of 40 designs, class C, one speed),
2. the time-domain route's (the paper's bumps, lift-off tyre, 12 s at 1 ms, one speed), after
   one warm-up call that compiles the kernels,
3. for each problem of config/studies/lajqi2012_design.yaml: the run's wall time and evaluations,
   and the evaluations and time until the hypervolume is within 0.5 % of its final value.

Run: PYTHONPATH=$PWD python benchmarks/bench_optimize.py [--generations G]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from qvm.optimize.algorithms import run_optimization
from qvm.optimize.evaluate import Evaluator
from qvm.optimize.problem import DesignProblem
from qvm.road import ISO8608Spectrum, paper_road
from qvm.study.config import load_config
from qvm.study.optimize import problem_from_config, problem_names
from qvm.vehicle.parameters import LAJQI2012

ROOT = Path(__file__).resolve().parents[1]
CONVERGED = 0.005  # hypervolume within 0.5 % of its final value


def rate(problem, population=40, repeats=5):
    evaluator = Evaluator(problem)
    rng = np.random.default_rng(0)
    X = problem.lower + rng.random((population, len(problem.vary))) * (problem.upper - problem.lower)
    evaluator(X)  # warm-up: imports, numba compilation
    start = time.perf_counter()
    for _ in range(repeats):
        evaluator(X)
    return repeats * population / (time.perf_counter() - start)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, help="override the design study's generations")
    args = parser.parse_args()
    objectives, vary = ("rms_weighted_body_acc", "dlc"), ("k_s", "c_d")
    spectral = DesignProblem(LAJQI2012, vary, objectives, ISO8608Spectrum.of("C"), (72.0,))
    bumps = DesignProblem(LAJQI2012, vary, objectives, paper_road(), (72.0,), tire="liftoff")
    r_s, r_t = rate(spectral), rate(bumps, repeats=2)
    print(f"spectral route:    {r_s:10.0f} evaluations/s (class C, 72 km/h, population 40)")
    print(f"time-domain route: {r_t:10.0f} evaluations/s (bumps, lift-off tyre, 12 s at 1 ms, population 40)")
    print(f"ratio spectral / time domain: {r_s / r_t:.1f}")
    paths = [ROOT / "config/config.yaml", ROOT / "config/studies/lajqi2012_design.yaml"]
    config = load_config(*map(str, paths))
    settings = config["optimize"]
    generations = args.generations or settings["generations"]
    for name in problem_names(config):
        problem = problem_from_config(config, name)
        result = run_optimization(
            problem, population=settings["population"], generations=generations, seed=settings["seed"]
        )
        h = result.history
        final = h["hypervolume"].iloc[-1]
        within = h.index[(h["hypervolume"] - final).abs() <= CONVERGED * abs(final)]
        # converged: from the first generation after which it stays within 0.5 %
        stays = next(
            i for i in within if ((h["hypervolume"].loc[i:] - final).abs() <= CONVERGED * abs(final)).all()
        )
        share = h["evaluations"].loc[stays] / h["evaluations"].iloc[-1]
        print(
            f"{name} ({problem.route}): {result.evaluations} evaluations in {result.seconds:.2f} s; "
            f"hypervolume within 0.5 % of its final {final:.4f} from generation {h['generation'].loc[stays]} "
            f"({h['evaluations'].loc[stays]} evaluations, ~{share * result.seconds:.2f} s)"
        )


if __name__ == "__main__":
    main()
