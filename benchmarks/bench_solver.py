"""Benchmark of the batched exact solver against scipy's lsim and solve_ivp.

Everything is measured side by side in one process on the paper's road (Table 2 of Lajqi et
al. 2012) at 20 km/h, dt = 1 ms, 12 s (12,001 samples a run). It prints tables and asserts
nothing about timings:

1. ``qvm.simulate(..., keep_states=False)`` (method "exact") for growing batches of parameter
   sets drawn uniformly inside ``LAJQI2012.ranges``: best of 3 calls after one warm-up call,
   wall nanoseconds per run-step, and the part of each call spent in
   ``qvm.solve.foh.discretize_matrices`` (the batched matrix exponential) against the rest. The first call
   of the process (numba compile or cache load) is reported on its own.
2. Per-run cost of a loop of ``scipy.signal.lsim`` calls (interp=True: the input is linear
   between samples, the same first-order-hold road the exact solver integrates), of a loop of
   ``scipy.integrate.solve_ivp`` RK45 calls (default rtol/atol, max_step = dt) and of
   ``qvm.simulate(method="DOP853")`` (rtol 1e-10, atol 1e-13), against the batched solver.
3. Accuracy of each against ``qvm.simulate(method="exact")`` for the reference vehicle.
4. The nonlinear paths for the same batch sizes: the lift-off tyre on the exact path (one
   exact recurrence in contact, one in flight, RK4 with located switches on the steps where
   the tyre lands or lifts) and an asymmetric damper with cubic bump and rebound stops on the
   ``events`` method (fixed-step RK4 cut at every switch), each with its accuracy against
   DOP853 at rtol 1e-10 on the same sampled road, and its cost against the linear path.
5. The hand-written batched matrix exponential (``qvm.solve.foh.expm_taylor``, in balanced
   coordinates as the exact method calls it) against ``scipy.linalg.expm`` on the same stack of
   augmented 6x6 matrices: best of 3, and the largest difference relative to the largest entry.
6. The ride metrics in the loop (``comfort=True``: Wk sections, VDV, MTVV ring buffer, RMS
   tyre force and travel) on the linear and lift-off exact paths and on the events method:
   ns per run-step without and with them, off and on timed alternately (best of 3 each).

Run::

    .venv/bin/python benchmarks/bench_solver.py          # full run, about 5 minutes on an idle 2-core machine
    .venv/bin/python benchmarks/bench_solver.py --quick  # smoke run
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from contextlib import contextmanager

import numba
import numpy as np
import scipy
import scipy.integrate
import scipy.linalg
import scipy.signal

import qvm
from qvm.kernels.layout import LANES
from qvm.solve import foh, time_grid
from qvm.solve.exact import exact_kernel
from qvm.vehicle.model import state_matrices
from qvm.vehicle.parameters import LAJQI2012, Damper, Stop, Suspension

SPEED_KMH = 20.0
DT = 1e-3
DURATION = 12.0
N_SAMPLES = int(round(DURATION / DT)) + 1  # 12,001 samples, the "steps" of a run
REFERENCE_BATCH = 12288


def sample_params(n, seed):
    """n parameter sets uniform inside LAJQI2012.ranges, shape (n, 5)."""
    bounds = LAJQI2012.bounds
    rng = np.random.default_rng(seed)
    return bounds[:, 0] + (bounds[:, 1] - bounds[:, 0]) * rng.random((n, bounds.shape[0]))


def run_exact(params, road, **kwargs):
    return qvm.simulate(
        params, road, speed_kmh=SPEED_KMH, dt=DT, duration=DURATION, keep_states=False, **kwargs
    )


# the nonlinear suspension of tests/test_nonlinear.py: 3000/7000 N s/m damper, cubic bump stop
NONLINEAR = Suspension(
    damper=Damper.asymmetric(compression=3000.0, rebound=7000.0, reference=LAJQI2012.parameters.c_d),
    bump_stop=Stop(gap=0.03, stiffness=1.0e5, cubic=1.0e7),
    rebound_stop=Stop(gap=0.04, stiffness=1.0e5),
)
NONLINEAR_PATHS = {  # label: simulate() keywords
    "lift-off tyre, exact path": {"tire": "liftoff"},
    "asym. damper + stops, events": {"tire": "liftoff", "suspension": NONLINEAR},
}


@contextmanager
def discretize_timer():
    """Wrap qvm.solve.foh.discretize_matrices (looked up at call time by the exact method) to time it."""
    original = foh.discretize_matrices
    calls = []

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        out = original(*args, **kwargs)
        calls.append(time.perf_counter() - t0)
        return out

    foh.discretize_matrices = timed
    try:
        yield calls
    finally:
        foh.discretize_matrices = original


def augmented_stack(params):
    """The augmented first-order-hold matrices of every run, shape (n, 6, 6), unbalanced."""
    A, B = state_matrices(params)
    M = np.zeros((params.shape[0], 6, 6))
    M[:, :4, :4] = A * DT
    M[:, :4, 4] = B * DT
    M[:, 4, 5] = 1.0
    return M


def best_time(fn, repeats):
    """Best wall time of `repeats` back-to-back calls after a warm-up call (BLAS threads awake)."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_expm(params_all, sizes, repeats):
    """Rows of section 5: discretize_matrices (balancing + expm_taylor) against scipy.linalg.expm."""
    rows = []
    for n in sizes:
        p = params_all[:n]
        A, B = state_matrices(p)
        omega = np.sqrt((p[:, 0] + p[:, 2]) / p[:, 4])
        M = augmented_stack(p)
        ours = best_time(lambda: foh.discretize_matrices(A, B, DT, omega), repeats)  # noqa: B023
        scipy_time = best_time(lambda: scipy.linalg.expm(M), repeats)  # noqa: B023 (called at once)
        Ad, G0, G1 = foh.discretize_matrices(A, B, DT, omega)
        E = scipy.linalg.expm(M)
        diff = max(
            np.abs(Ad - E[:, :4, :4]).max(), np.abs(G0 - E[:, :4, 4]).max(), np.abs(G1 - E[:, :4, 5]).max()
        )
        rows.append(
            [
                f"{n:,}",
                fmt_time(ours),
                fmt_time(scipy_time),
                f"{scipy_time / ours:.1f}",
                f"{diff / np.abs(E).max():.1e}",
            ]
        )
    return rows


COMFORT_PATHS = {  # label: simulate() keywords, section 6
    "linear tyre, exact path": {},
    **NONLINEAR_PATHS,
}


def bench_comfort(params_all, sizes, road, repeats):
    """Rows of section 6: ns per run-step of each path without and with the ride metrics."""
    rows = []
    for label, kwargs in COMFORT_PATHS.items():
        for n in sizes:
            p = params_all[:n]
            best = {False: np.inf, True: np.inf}
            for comfort in (False, True):  # warm-up (and the compile of the comfort=True branch)
                run_exact(p, road, comfort=comfort, **kwargs)
            for _ in range(repeats):
                for comfort in (False, True):
                    t0 = time.perf_counter()
                    run_exact(p, road, comfort=comfort, **kwargs)
                    best[comfort] = min(best[comfort], time.perf_counter() - t0)
            off, on = (best[c] / (n * N_SAMPLES) * 1e9 for c in (False, True))
            rows.append([label, f"{n:,}", f"{off:.2f}", f"{on:.2f}", f"{on / off:.2f}"])
    return rows


def cpu_model():
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def loadavg():
    try:
        return " / ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unavailable"


def fmt_time(seconds):
    if seconds >= 1:
        return f"{seconds:8.3f} s "
    if seconds >= 1e-3:
        return f"{seconds * 1e3:8.3f} ms"
    return f"{seconds * 1e6:8.3f} us"


def print_table(title, header, rows, note=None):
    rows = [[str(c) for c in row] for row in rows]
    header = [str(h) for h in header]
    widths = [max(len(c) for c in col) for col in zip(header, *rows, strict=True)]
    line = "  ".join("-" * w for w in widths)

    def fmt_row(cells):
        first = cells[0].ljust(widths[0])
        rest = (c.rjust(w) for c, w in zip(cells[1:], widths[1:], strict=True))
        return "  ".join([first, *rest])

    print(f"\n{title}")
    print(line)
    print(fmt_row(header))
    print(line)
    for row in rows:
        print(fmt_row(row))
    print(line)
    for text in note or ():
        print(f"  {text}")


def bench_batched(params_all, sizes, road, repeats, **kwargs):
    """Best-of-`repeats` wall time of the solver per batch size, with the discretize split."""
    results = []
    for n in sizes:
        p = params_all[:n]
        run_exact(p, road, **kwargs)  # warm-up: page faults, thread pool, caches
        walls, cpus, discs = [], [], []
        for _ in range(repeats):
            with discretize_timer() as calls:
                c0, t0 = time.process_time(), time.perf_counter()
                run_exact(p, road, **kwargs)
                walls.append(time.perf_counter() - t0)
                cpus.append(time.process_time() - c0)
            discs.append(sum(calls))
        best = int(np.argmin(walls))
        results.append(
            {"n": n, "wall": walls[best], "worst": max(walls), "cpu": cpus[best], "disc": discs[best]}
        )
    return results


def lsim_run(params_row, t, u, x0):
    """One scipy.signal.lsim call, first-order hold on the input (interp=True)."""
    A, B = state_matrices(params_row)
    C = np.eye(4)[:2]  # outputs z_u, z_s
    D = np.zeros((2, 1))
    system = scipy.signal.StateSpace(A[0], B[0][:, None], C, D)
    _, _, xout = scipy.signal.lsim(system, U=u, T=t, X0=x0, interp=True)
    return xout


def rk45_run(params_row, t, u, x0):
    """One solve_ivp RK45 call, default rtol/atol, max_step = dt, on the sampled (FOH) road."""
    A, B = state_matrices(params_row)
    Ar, Br = A[0], B[0]

    def rhs(time_, x):
        return Ar @ x + Br * np.interp(time_, t, u)

    sol = scipy.integrate.solve_ivp(rhs, (t[0], t[-1]), x0, method="RK45", t_eval=t, max_step=t[1] - t[0])
    if not sol.success:
        raise RuntimeError(f"RK45 failed: {sol.message}")
    return sol.y.T, sol.nfev


def time_loop(fn, param_rows, t, u, x0):
    """Time fn over the parameter rows; returns per-run seconds and the first run's output."""
    outputs = []
    t0 = time.perf_counter()
    for row in param_rows:
        outputs.append(fn(row, t, u, x0))
    return (time.perf_counter() - t0) / len(param_rows), outputs[0]


def time_simulate(params, road, **kwargs):
    t0 = time.perf_counter()
    res = qvm.simulate(params, road, speed_kmh=SPEED_KMH, dt=DT, duration=DURATION, **kwargs)
    return (time.perf_counter() - t0) / res.n_runs, res


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="small batches and fewer scipy runs (smoke run)")
    parser.add_argument("--seed", type=int, default=20120, help="seed of the parameter draws")
    parser.add_argument(
        "--no-compile", action="store_true", help="skip the fresh (uncached) compile of the kernel"
    )
    args = parser.parse_args(argv)

    if args.quick:
        sizes, repeats, n_lsim, n_rk45, n_dop = [1, 100, 1024], 3, 2, 1, 1
    else:
        sizes, repeats, n_lsim, n_rk45, n_dop = [1, 100, REFERENCE_BATCH, 100_000], 3, 5, 2, 2
    ref_batch = REFERENCE_BATCH if REFERENCE_BATCH in sizes else max(sizes)

    print("qvm solver benchmark" + (" (--quick)" if args.quick else ""))
    print(f"  command     : {' '.join([os.path.basename(sys.executable), *sys.argv])}")
    print(f"  python      : {platform.python_version()} ({platform.platform()})")
    print(f"  cpu         : {cpu_model()}")
    print(f"  cpu count   : os.cpu_count() = {os.cpu_count()}, usable = {len(os.sched_getaffinity(0))}")
    print(f"  numba       : {numba.__version__}, threads = {numba.get_num_threads()}")
    print(f"  numpy/scipy : {np.__version__} / {scipy.__version__}")
    print(f"  load average: {loadavg()} (1/5/15 min, at start)")
    print(f"  qvm         : {qvm.__version__}, kernel lanes = {LANES}")
    print(
        f"  problem     : paper road at {SPEED_KMH:g} km/h, dt = {DT:g} s, {DURATION:g} s "
        f"-> {N_SAMPLES} samples a run; seed = {args.seed}"
    )

    road = qvm.paper_road()
    params_all = sample_params(max(sizes), args.seed)

    # --- first call of the process: numba compile or cache load -------------------------------
    t0 = time.perf_counter()
    run_exact(params_all[:1], road)
    first_call = time.perf_counter() - t0
    stats = exact_kernel.stats
    cache = f"cache hits {sum(stats.cache_hits.values())}, misses {sum(stats.cache_misses.values())}"
    t0 = time.perf_counter()
    run_exact(params_all[:1], road)
    second_call = time.perf_counter() - t0
    compile_rows = [
        ["first qvm.simulate call (1 run)", fmt_time(first_call), cache],
        ["second call (1 run)", fmt_time(second_call), "compiled"],
    ]
    if not args.no_compile:
        fresh = numba.njit(parallel=True)(exact_kernel.py_func)  # no cache: a real compile
        t0 = time.perf_counter()
        fresh.compile(exact_kernel.signatures[0])
        fresh_compile = time.perf_counter() - t0
        compile_rows.append(["fresh compile of exact_kernel", fmt_time(fresh_compile), "no cache"])
    print_table(
        "0. Compilation / first call",
        ["what", "time", "note"],
        compile_rows,
        note=[
            f"numba threading layer: {numba.threading_layer()}",
            "the fresh compile reuses the already-compiled inlined metric helpers of qvm.measures.outputs",
        ],
    )

    # --- 1. batched exact solver -------------------------------------------------------------
    batched = bench_batched(params_all, sizes, road, repeats)
    rows = []
    for r in batched:
        n, wall, disc = r["n"], r["wall"], r["disc"]
        rows.append(
            [
                f"{n:,}",
                fmt_time(wall),
                f"{r['worst'] / wall:.2f}",
                f"{r['cpu'] / wall:.2f}",
                fmt_time(wall / n),
                f"{wall / (n * N_SAMPLES) * 1e9:.2f}",
                f"{wall / (n * N_SAMPLES) * 1e9 * numba.get_num_threads():.2f}",
                fmt_time(disc),
                fmt_time(wall - disc),
                f"{100 * disc / wall:.1f}",
            ]
        )
    print_table(
        f"1. Batched exact solver, qvm.simulate(keep_states=False), best of {repeats} after a warm-up",
        [
            "runs",
            "wall/call",
            "worst/best",
            "cpu/wall",
            "per run",
            "ns/run-step",
            "core-ns/run-step",
            "discretize",
            "rest",
            "discretize %",
        ],
        rows,
        note=[
            f"run-steps = runs x {N_SAMPLES}; ns/run-step is wall time, core-ns multiplies by the "
            f"{numba.get_num_threads()} numba threads",
            "discretize = the numba Taylor expm of the 6x6 augmented matrices of every run "
            "(qvm.solve.foh.discretize_matrices), timed inside the same call;",
            "rest = road sampling, coefficient packing and the compiled recurrence with in-loop metrics;",
            "cpu/wall = process CPU time / wall time of the best call (up to the thread count when "
            "nothing else competes)",
        ],
    )
    per_run_batched = {r["n"]: r["wall"] / r["n"] for r in batched}
    base = per_run_batched[ref_batch]

    # --- 2. per-run cost of the scipy loops ----------------------------------------------------
    ref = LAJQI2012.parameters.as_array()
    t = time_grid(DT, DURATION)
    u = np.ascontiguousarray(road.elevation(t, SPEED_KMH), dtype=float)
    x0 = np.array([u[0], u[0], 0.0, 0.0])
    # the reference vehicle first (its output is kept for section 3), then random draws
    loop_params = np.vstack([ref, params_all[1 : max(n_lsim, n_rk45, n_dop)]])

    lsim_t, lsim_x = time_loop(lsim_run, loop_params[:n_lsim], t, u, x0)
    rk45_t, (rk45_x, rk45_nfev) = time_loop(rk45_run, loop_params[:n_rk45], t, u, x0)
    dop_t, dop_res = time_simulate(loop_params[:n_dop], road, method="DOP853", keep_states=True)
    dops_t, dops_res = time_simulate(ref, road, method="DOP853", road_input="sampled", keep_states=True)

    rows = [
        [f"qvm exact, batch of {n:,}", "-", fmt_time(v), f"{v / base:.3g}"]
        for n, v in per_run_batched.items()
    ]
    rows += [
        ["scipy.signal.lsim loop (interp=True, FOH)", n_lsim, fmt_time(lsim_t), f"{lsim_t / base:.3g}"],
        ["solve_ivp RK45 loop (default tol, max_step=dt)", n_rk45, fmt_time(rk45_t), f"{rk45_t / base:.3g}"],
        ["qvm.simulate DOP853 (rtol 1e-10, continuous road)", n_dop, fmt_time(dop_t), f"{dop_t / base:.3g}"],
        ["qvm.simulate DOP853 (rtol 1e-10, road_input=sampled)", 1, fmt_time(dops_t), f"{dops_t / base:.3g}"],
    ]
    print_table(
        "2. Per-run cost",
        ["method", "runs timed", "per run", f"x batched@{ref_batch:,}"],
        rows,
        note=[
            f"ratio = per-run time / per-run time of the batched exact solver at {ref_batch:,} runs "
            f"({fmt_time(base).strip()})",
            "lsim and RK45 loops: state_matrices + one call per parameter set on the same sampled road "
            "and time grid",
            f"RK45 used {rk45_nfev} right-hand-side evaluations for the reference run (np.interp road)",
            "DOP853 continuous: road function, restarted at the bump edges; sampled: the FOH road, "
            "restarted at every sample",
        ],
    )

    # --- 3. accuracy against the exact solution ------------------------------------------------
    exact = qvm.simulate(ref, road, speed_kmh=SPEED_KMH, dt=DT, duration=DURATION, method="exact").states[0]
    candidates = [
        ("scipy.signal.lsim (interp=True, FOH)", lsim_x),
        ("solve_ivp RK45 (default tol, max_step=dt)", rk45_x),
        ("qvm DOP853 rtol 1e-10, continuous road", dop_res.states[0]),
        ("qvm DOP853 rtol 1e-10, road_input=sampled", dops_res.states[0]),
    ]
    rows = []
    for name, states in candidates:
        dzu = np.max(np.abs(states[:, 0] - exact[:, 0]))
        dzs = np.max(np.abs(states[:, 1] - exact[:, 1]))
        rows.append([name, f"{dzs:.3e}", f"{dzu:.3e}"])
    print_table(
        "3. Accuracy against qvm.simulate(method='exact'), reference vehicle (Table 1)",
        ["method", "max|dz_s| [m]", "max|dz_u| [m]"],
        rows,
        note=[
            f"over all {N_SAMPLES} samples; scale: max|z_s| = {np.max(np.abs(exact[:, 1])):.4f} m, "
            f"max|z_u| = {np.max(np.abs(exact[:, 0])):.4f} m",
            "lsim, RK45 and DOP853 'sampled' integrate the same piecewise-linear road as the exact method;",
            "DOP853 'continuous' integrates the cosine road itself, so its difference includes the "
            "exact method's FOH road error",
        ],
    )
    # --- 4. nonlinear paths --------------------------------------------------------------------
    linear_ns = {r["n"]: r["wall"] / (r["n"] * N_SAMPLES) * 1e9 for r in batched}
    rows = []
    for label, kwargs in NONLINEAR_PATHS.items():
        for r in bench_batched(params_all, sizes, road, 1 if max(sizes) > 10_000 else repeats, **kwargs):
            ns = r["wall"] / (r["n"] * N_SAMPLES) * 1e9
            rows.append(
                [label, f"{r['n']:,}", fmt_time(r["wall"]), f"{ns:.2f}", f"{ns / linear_ns[r['n']]:.2f}"]
            )
    print_table(
        "4. Nonlinear paths, qvm.simulate(keep_states=False), same batches",
        ["path", "runs", "wall/call", "ns/run-step", "x linear"],
        rows,
        note=[
            "best of 1 call after a warm-up for the full run's large batches (a 100k events call takes ~40 s)",
            "lift-off: the tyre leaves the road on these bumps in every draw; events: substeps per run "
            "from its fastest mode",
        ],
    )
    rows = []
    for label, kwargs in NONLINEAR_PATHS.items():
        fast = qvm.simulate(ref, road, speed_kmh=SPEED_KMH, dt=DT, duration=DURATION, **kwargs)
        truth = qvm.simulate(
            ref,
            road,
            speed_kmh=SPEED_KMH,
            dt=DT,
            duration=DURATION,
            method="DOP853",
            road_input="sampled",
            **kwargs,
        )
        dz = np.max(np.abs(fast.states[0, :, :2] - truth.states[0, :, :2]))
        dpeak = abs(fast.metrics["peak_body_acc"][0] / truth.metrics["peak_body_acc"][0] - 1)
        dloss = abs(fast.metrics["contact_loss_s"][0] - truth.metrics["contact_loss_s"][0])
        rows.append([label, fast.method, f"{dz:.2e}", f"{dpeak:.1e}", f"{dloss:.1e}"])
    print_table(
        "4b. Nonlinear accuracy against DOP853 (rtol 1e-10, same sampled road), reference vehicle",
        ["path", "method", "max|dz| [m]", "peak a_s rel.", "contact loss [s]"],
        rows,
    )
    print_table(
        "5. Batched matrix exponential: qvm.solve.foh (balanced Taylor, numba) against scipy.linalg.expm",
        ["runs", "qvm foh", "scipy expm", "x faster", "max diff / max entry"],
        bench_expm(params_all, sizes, repeats),
        note=[
            f"best of {repeats} back-to-back calls after a warm-up; both on the augmented 6x6 matrices of the same runs "
            "(qvm: balancing included)",
            "this ratio is why the exact method keeps its own expm (docstring of qvm.solve.foh)",
        ],
    )
    print_table(
        "6. Ride metrics in the loop: qvm.simulate(keep_states=False) without and with comfort=True",
        ["path", "runs", "ns/run-step off", "ns/run-step on", "on / off"],
        bench_comfort(params_all, sizes, road, repeats),
        note=[
            "off and on alternate, best of each; the study's bump runs keep comfort off (the default)",
        ],
    )
    print(f"\nload average at end: {loadavg()} (1/5/15 min; timings are wall clock, shared machine)")


if __name__ == "__main__":
    main()
