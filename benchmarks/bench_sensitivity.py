"""qvm's one-product Sobol bootstrap against SALib's ``analyze``, side by side in one process.

Both estimate S1, ST and S2 with bootstrap intervals from the same design (Sobol G function,
5 parameters, second order); the ratio of their best wall times is what the docstring of
``qvm.sensitivity.sobol._bootstrap`` quotes. Pin BLAS to one thread for figures that hold up under
load: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_sensitivity.py``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from SALib.analyze import sobol as salib_sobol
from SALib.test_functions import Sobol_G

from qvm.sensitivity.sobol import sobol_design, sobol_indices

G_COEFFICIENTS = np.array([0.0, 1.0, 4.5, 9.0, 99.0])  # Sobol G: x1 dominates, x5 is inert


def best_of(call, args, kwargs, repeats: int) -> float:
    """Smallest wall time of ``repeats`` calls of ``call(*args, **kwargs)`` [s]."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call(*args, **kwargs)
        times.append(time.perf_counter() - start)
    return min(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[1024, 4096], help="base samples N")
    parser.add_argument("--resamples", type=int, default=500, help="bootstrap resamples")
    args = parser.parse_args(argv)
    names = [f"x{i + 1}" for i in range(G_COEFFICIENTS.size)]
    problem = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    print(f"{'N':>6} {'qvm [ms]':>10} {'SALib [ms]':>11} {'ratio':>7}")
    for n_base in args.n:
        y = Sobol_G.evaluate(sobol_design(problem, n_base, second_order=True, seed=5), G_COEFFICIENTS)
        options = {"num_resamples": args.resamples, "seed": 8608}
        ours = best_of(sobol_indices, (problem, y), options, 7)
        salib = best_of(salib_sobol.analyze, (problem, y), options, 3)
        print(f"{n_base:>6} {ours * 1e3:>10.1f} {salib * 1e3:>11.0f} {salib / ours:>6.0f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
