"""How long the ride study's time-domain Sobol runs must be: indices and means against the
spectral route where nothing lifts off.

On class A no parameter set of the paper's vehicle leaves the road, so the lift-off tyre is the
linear one and its time-domain Sobol indices estimate the spectral ones (exact, no realisation
noise) on the same parameter sets. Every run uses the same generated road (seed 7, 5000 m, as
config/studies/lajqi2012_ride.yaml), so the gap is the realisation error of one road record,
which shrinks with the record's length. For each speed and duration this prints, per metric, the
largest |ST(time domain) - ST(spectral)| over the five parameters against the median bootstrap
half-width of the two combined, and the design mean's change against the spectral mean, with
the wall nanoseconds per run-step of the simulation (one thread; ride metrics in the loop).
It asserts nothing about timings.

Run::

    .venv/bin/python benchmarks/bench_ride_duration.py            # N = 256, about 3e9 run-steps
    .venv/bin/python benchmarks/bench_ride_duration.py --n-base 64  # quicker
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from qvm.measures.spectral import settling_time, stationary_rms
from qvm.road import ISO8608Road
from qvm.sensitivity.sobol import problem_from_spec, sobol_design, sobol_indices
from qvm.solve import simulate
from qvm.vehicle.parameters import load_vehicle

METRICS = ("rms_weighted_body_acc", "dlc", "rms_travel")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-base", type=int, default=256)
    parser.add_argument("--speeds", type=float, nargs="+", default=[20.0, 90.0])
    parser.add_argument("--durations", type=float, nargs="+", default=[25.0, 50.0, 100.0, 200.0])
    args = parser.parse_args(argv)
    numba.set_num_threads(1)
    spec = load_vehicle("config/vehicles/lajqi2012.yaml")
    problem = problem_from_spec(spec)
    X = sobol_design(problem, args.n_base, second_order=False, seed=7)
    road = ISO8608Road("A", length=5000.0, seed=7)
    settle = float(settling_time(spec.parameters)[0])
    print(f"class A, seed 7, N = {args.n_base} ({len(X)} runs), dt = 1 ms, settle {settle:.2f} s")
    for speed in args.speeds:
        spectral = stationary_rms(X, road, speed)
        for duration in args.durations:
            start = time.perf_counter()
            metrics = simulate(
                X,
                road,
                speed,
                dt=1e-3,
                duration=duration,
                tire="liftoff",
                keep_states=False,
                comfort=True,
                settle=settle,
            ).metrics
            ns = (time.perf_counter() - start) / (len(X) * round(duration / 1e-3)) * 1e9
            cells = []
            for metric in METRICS:
                a, _ = sobol_indices(problem, spectral[metric], second_order=False, num_resamples=200, seed=1)
                b, _ = sobol_indices(problem, metrics[metric], second_order=False, num_resamples=200, seed=1)
                gap = np.abs(a["ST"] - b["ST"]).max()
                half_width = np.median(np.hypot(a["ST_conf"], b["ST_conf"]))
                change = 100 * (metrics[metric].mean() / spectral[metric].mean() - 1)
                cells.append(
                    f"{metric} max|dST| {gap:.3f} (half-width {half_width:.3f}), mean {change:+.1f} %"
                )
            lifted = metrics["contact_loss_s"].max()
            print(
                f"{speed:g} km/h, {duration:g} s (max time off the road {lifted:g} s, {ns:.1f} ns/run-step): "
                + "; ".join(cells)
            )


if __name__ == "__main__":
    main()
