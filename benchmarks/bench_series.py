"""The time-resolved Sobol analysis of stored series: its previous path against today's, in one process.

Reads a study's Sobol series (``<results>/sobol/timeseries/speed_kmh=*/tire=<model>/``, as the
``sobol_series_indices`` job does) and times, per speed, the two phases of
``qvm.stages.sensitivity.analyze_sobol_series`` both ways, alternating, best of ``--repeats``:

- *read*: every channel of every run into memory. Before: a pass over the parts per channel,
  each value placed by ``searchsorted`` and a scatter (kept below as ``old_read``). Now:
  ``read_series_block``, one pass for every channel, whole runs placed by a reshape.
- *analysis*: ``SeriesIndices.add`` of each channel. Before: per block of 64 time points the
  draw counts rebuilt, four moment terms, every time in the matrix product, constant or not
  (``OldSeriesIndices`` below). Now: the counts drawn once, two moment terms, constant times
  skipped, the point estimates from the bootstrap's own terms.

Prints wall and CPU seconds and their ratios, and the largest difference between the two paths'
indices; asserts nothing. Pin BLAS to one thread, as the workflow's job runs:

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_series.py
    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_series.py --results results/lajqi2012 --tire liftoff
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pyarrow.dataset as ds

from qvm.sensitivity.series import SeriesIndices
from qvm.sensitivity.sobol import _resampled_ratios, design_runs, sobol_problem
from qvm.stages.sensitivity import _time_grid, read_series_block
from qvm.vehicle.parameters import load_vehicle


def old_read(dataset, channel, n_samples, grid, lo, hi):
    """The previous ``read_series_block``: one channel, a pass over the parts, a scatter."""
    Y = np.empty((n_samples, hi - lo))
    for batch in dataset.to_batches(
        columns=["sample", "t", channel], batch_readahead=0, fragment_readahead=0
    ):
        t = batch.column("t").to_numpy()
        k = np.searchsorted(grid, t)
        if not np.array_equal(grid[np.minimum(k, grid.size - 1)], t):
            raise ValueError(f"{channel}: stored times off the grid")
        keep = (k >= lo) & (k < hi)
        Y[batch.column("sample").to_numpy()[keep], k[keep] - lo] = batch.column(channel).to_numpy()[keep]
    return Y


def old_resampled_moments(A, B, AB, r):
    """The previous ``qvm.sensitivity.sobol._resampled_moments`` (without S2): counts per 64 resamples."""
    N, D, T = AB.shape
    terms = [A, B, A * A, B * B]
    terms += [B * (AB[:, j] - A) for j in range(D)]
    terms += [0.5 * (A - AB[:, j]) ** 2 for j in range(D)]
    F = np.stack(terms, axis=1).reshape(N, len(terms) * T)
    R = r.shape[1]
    means = np.empty((R, F.shape[1]))
    for lo in range(0, R, 64):
        rb = r[:, lo : lo + 64]
        counts = np.bincount((rb + N * np.arange(rb.shape[1])).ravel(), minlength=N * rb.shape[1])
        means[lo : lo + rb.shape[1]] = counts.reshape(rb.shape[1], N) @ F / N
    means = means.reshape(R, len(terms), T)
    mean_y = 0.5 * (means[:, 0] + means[:, 1])
    var = 0.5 * (means[:, 2] + means[:, 3]) - mean_y**2
    drawn = np.zeros(N, dtype=bool)
    drawn[r.ravel()] = True
    varies = np.ptp(np.concatenate([A[drawn], B[drawn]]), axis=0) > np.finfo(float).eps
    return var, np.where(varies, means[:, 4:], 0.0)


class OldSeriesIndices:
    """The previous ``SeriesIndices`` (per-time indices only; the aggregate's sums are alike)."""

    def __init__(self, n_params, n_samples, num_resamples, seed, conf_level=0.95):
        self.D, self.step = n_params, 2 * n_params + 2
        self.N = n_samples // self.step
        self.r = np.random.default_rng(seed).integers(self.N, size=(self.N, num_resamples))
        self.z = NormalDist().inv_cdf(0.5 + conf_level / 2)

    def add(self, Y):
        Y = np.asarray(Y, dtype=float)
        parts = [self._block(Y[:, lo : lo + 64]) for lo in range(0, Y.shape[1], 64)]
        return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}

    def _block(self, Y):
        N, D, T = self.N, self.D, Y.shape[1]
        std = Y.std(axis=0)
        constant = std == 0.0
        Z = ((Y - Y.mean(axis=0)) / np.where(constant, 1.0, std)).reshape(N, self.step, T)
        A, B, AB = Z[:, 0], Z[:, -1], Z[:, 1 : D + 1]
        var = np.var(np.concatenate([A, B]), axis=0)
        numerators = np.concatenate(
            [np.mean(B[:, None] * (AB - A[:, None]), axis=0), 0.5 * np.mean((A[:, None] - AB) ** 2, axis=0)]
        )
        point = np.divide(numerators, var, out=np.zeros_like(numerators), where=var > np.finfo(float).eps)
        r_s1, r_st, _ = _resampled_ratios(*old_resampled_moments(A, B, AB, self.r), D, [])
        out = {
            "S1": point[:D].T,
            "S1_conf": self.z * r_s1.std(axis=0, ddof=1).T,
            "ST": point[D:].T,
            "ST_conf": self.z * r_st.std(axis=0, ddof=1).T,
        }
        return {key: np.where(constant[:, None], np.nan, value) for key, value in out.items()}


def timed(call, *args):
    """(result, [wall seconds, CPU seconds]) of ``call(*args)``."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = call(*args)
    return result, [time.perf_counter() - wall, time.process_time() - cpu]


def read_before(dataset, channels, n_samples, grid):
    return {c: old_read(dataset, c, n_samples, grid, 0, grid.size) for c in channels}


def read_now(dataset, channels, n_samples, grid):
    return read_series_block(dataset, channels, n_samples, grid, 0, grid.size)


def analyse_before(problem, sobol, series):
    R, seed = sobol["bootstrap"], sobol["bootstrap_seed"]
    return [OldSeriesIndices(problem["num_vars"], len(Y), R, seed).add(Y) for Y in series.values()]


def analyse_now(problem, sobol, series):
    options = {
        "second_order": sobol["second_order"],
        "num_resamples": sobol["bootstrap"],
        "seed": sobol["bootstrap_seed"],
    }
    return [SeriesIndices(problem, len(Y), **options).add(Y) for Y in series.values()]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path("results/lajqi2012"), help="a study's results")
    parser.add_argument("--tire", default="linear", help="tyre model whose series to analyse")
    parser.add_argument("--repeats", type=int, default=3, help="best of this many runs of each path")
    args = parser.parse_args(argv)
    run = args.results / "run.json"
    if not run.is_file():
        print(f"{run}: no study here; run the default study first (snakemake -j2)", file=sys.stderr)
        return 2
    config = json.loads(run.read_text())["config"]
    sobol, channels = config["sobol"], config["sobol"]["time_channels"]
    problem = sobol_problem(load_vehicle(config["vehicle"]))
    n_samples = design_runs(problem, sobol["n_base"], sobol["second_order"])
    cases = sorted((args.results / "sobol/timeseries").glob(f"speed_kmh=*/tire={args.tire}"))
    print(f"{n_samples} runs, {sobol['bootstrap']} resamples; best of {args.repeats}, wall (CPU) [s]")
    print(f"{'case':<16} {'phase':<9} {'before':>13} {'now':>13} {'ratio':>7}   max |now - before|")
    totals = np.zeros((2, 2))
    for case in cases:
        dataset = ds.dataset(sorted(str(p) for p in case.glob("part-*.parquet")), format="parquet")
        grid = _time_grid(dataset)
        best = np.full((2, 2, 2), np.inf)  # phase, before / now, wall / CPU
        for _ in range(args.repeats):
            before, t_before = timed(read_before, dataset, channels, n_samples, grid)
            now, t_now = timed(read_now, dataset, channels, n_samples, grid)
            best[0] = np.minimum(best[0], [t_before, t_now])
        read_difference = max(np.max(np.abs(before[c] - now[c])) for c in channels)
        for _ in range(args.repeats):
            out_before, t_before = timed(analyse_before, problem, sobol, before)
            out_now, t_now = timed(analyse_now, problem, sobol, now)
            best[1] = np.minimum(best[1], [t_before, t_now])
        index_difference = max(
            np.nanmax(np.abs(a[key] - b[key])) for a, b in zip(out_before, out_now, strict=True) for key in a
        )
        for k, (phase, difference) in enumerate((("read", read_difference), ("analysis", index_difference))):
            (b_wall, b_cpu), (n_wall, n_cpu) = best[k]
            totals[k] += b_wall, n_wall
            print(
                f"{case.parent.name:<16} {phase:<9} {b_wall:>6.2f} ({b_cpu:.2f}) {n_wall:>6.2f} ({n_cpu:.2f}) "
                f"{b_wall / n_wall:>6.1f}x   {difference:.1e}"
            )
    for k, phase in enumerate(("read", "analysis")):
        print(
            f"{'all speeds':<16} {phase:<9} {totals[k, 0]:>13.2f} {totals[k, 1]:>13.2f} {totals[k, 0] / totals[k, 1]:>6.1f}x"
        )
    both = totals.sum(axis=0)
    print(f"{'all speeds':<16} {'both':<9} {both[0]:>13.2f} {both[1]:>13.2f} {both[0] / both[1]:>6.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
