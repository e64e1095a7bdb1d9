"""The stages of a study that run the model, one function each, called by the workflow's scripts.

Each function reads its inputs, runs the model through :mod:`qvm.solve`, and writes its
outputs with :mod:`qvm.store` (atomically): the verification, speeds and one-at-a-time stages of
the paper and the Sobol stage (design, chunks, indices). The results layout is docs/design.md,
section 2. What a chunk job holds and asks the scheduler for is :mod:`qvm.study.resources`; the
summary, the tables and the figures made from these outputs are :mod:`qvm.report.summary`.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from qvm.measures.columns import METRIC_NAMES
from qvm.road import SineInTime, road_from_config
from qvm.runs.progress import Progress
from qvm.sensitivity.sobol import (
    design_case,
    design_runs,
    oat_design,
    sobol_design,
    sobol_indices,
    sobol_problem,
)
from qvm.store import TableWriter, read_table, write_table
from qvm.study.layout import speed_label
from qvm.study.resources import series_batch_runs, stored_points
from qvm.vehicle.parameters import PARAMETER_NAMES, load_vehicle

__all__ = [
    "run_verification",
    "run_speed",
    "run_oat",
    "gather_metrics",
    "make_sobol_samples",
    "run_sobol_chunk",
    "gather_sobol_metrics",
    "analyze_sobol",
]


def _series(result, run=None, float32=False, channels=None, **ids) -> dict:
    """Flat columns of the time series of some runs (all runs by default) plus id columns.

    ``float32`` stores the signals (not ``t``) in single precision; ``channels`` names the
    channels kept besides ``t`` (all by default), in the order of docs/design.md, section 2.
    """
    ch = result.channels(dtype=np.float32 if float32 else np.float64)
    if channels is not None:
        ch = {name: values for name, values in ch.items() if name == "t" or name in channels}
    rows = slice(None) if run is None else slice(run, run + 1)
    n = ch["t"][rows].size
    data = {
        key: np.full(n, value) if not isinstance(value, np.ndarray) else value for key, value in ids.items()
    }
    data.update({name: np.ascontiguousarray(values[rows]).reshape(-1) for name, values in ch.items()})
    return data


def _metric_rows(result, **ids) -> pd.DataFrame:
    frame = result.metrics_frame()
    for i, (key, value) in enumerate(ids.items()):
        frame.insert(i, key, value)
    return frame


def _ride(simulation: dict) -> dict:
    """The ride metrics of a run: on, over t >= settle, when ``sobol.metrics`` names one (the
    config resolves ``simulation.settle`` then); off otherwise, as in the paper's study."""
    settle = simulation.get("settle")
    return {"comfort": settle is not None, "settle": settle or 0.0}


def run_verification(vehicle_path, verification: dict, dt: float, series_path, metrics_path):
    """Reference vehicle on z_r = A sin(omega t), two solvers side by side (Figs 5-6).

    The paper's linear suspension: the exact solution and RK4 (the paper's method). A vehicle
    with nonlinear elements: the events method and DOP853 (rtol 1e-10) on the same road.
    """
    from qvm.solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    road = SineInTime(amplitude=verification["amplitude"], omega=verification["omega"])
    series, metrics = [], []
    methods = ("exact", "rk4") if spec.suspension.is_linear else ("events", "DOP853")
    for method in methods:
        result = simulate(
            spec, road, dt=dt, duration=verification["duration"], method=method, road_input="sampled"
        )
        series.append(pd.DataFrame(_series(result, method=method)))
        metrics.append(_metric_rows(result, case="verification", method=method, tire="linear"))
    write_table(pd.concat(series, ignore_index=True), series_path)
    write_table(pd.concat(metrics, ignore_index=True), metrics_path)


def run_speed(
    vehicle_path,
    road_config: dict,
    speed_kmh: float,
    simulation: dict,
    tire_models,
    series_path,
    metrics_path,
):
    """Reference vehicle on the bump road at one speed, once per tyre model (Figs 8-11)."""
    from qvm.solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    road = road_from_config(road_config)
    series, metrics = [], []
    for tire in tire_models:
        result = simulate(
            spec,
            road,
            speed_kmh,
            dt=simulation["dt"],
            duration=simulation["duration"],
            tire=tire,
            **_ride(simulation),
        )
        series.append(pd.DataFrame(_series(result, tire=tire, speed_kmh=float(speed_kmh))))
        metrics.append(
            _metric_rows(result, case="speeds", method=result.method, tire=tire, speed_kmh=float(speed_kmh))
        )
    write_table(pd.concat(series, ignore_index=True), series_path)
    write_table(pd.concat(metrics, ignore_index=True), metrics_path)


def run_oat(vehicle_path, road_config: dict, speeds_kmh, simulation: dict, series_path, metrics_path):
    """One-at-a-time runs of Table 3 at each speed of ``speeds_kmh`` (one or a list; Figs 12-14),
    long format: the speeds stacked, in the given order, told apart by ``speed_kmh`` [km/h]."""
    from qvm.solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    design = oat_design(spec)
    road = road_from_config(road_config)
    series, metrics = [], []
    for speed_kmh in np.atleast_1d(speeds_kmh).astype(float):
        result = simulate(
            design[list(PARAMETER_NAMES)],
            road,
            speed_kmh,
            dt=simulation["dt"],
            duration=simulation["duration"],
            suspension=spec.suspension,
            **_ride(simulation),
        )
        n_t = result.timepts.size
        ids = {
            "parameter": np.repeat(design["parameter"].to_numpy(), n_t),
            "level": np.repeat(design["level"].to_numpy(), n_t),
            "value": np.repeat(design["value"].to_numpy(), n_t),
            "speed_kmh": np.full(design.shape[0] * n_t, float(speed_kmh)),
        }
        series.append(pd.DataFrame(_series(result, **ids)))
        frame = _metric_rows(
            result, case="oat", method=result.method, tire="linear", speed_kmh=float(speed_kmh)
        )
        frame.insert(4, "parameter", design["parameter"])
        frame.insert(5, "level", design["level"])
        frame.insert(6, "value", design["value"])
        metrics.append(frame)
    write_table(pd.concat(series, ignore_index=True), series_path)
    write_table(pd.concat(metrics, ignore_index=True), metrics_path)


def gather_metrics(paths, out_path):
    """Stack the per-stage metric tables into ``metrics.parquet``."""
    frames = [read_table(p) for p in paths]
    frame = pd.concat(frames, ignore_index=True)
    columns = [
        "case",
        "method",
        "tire",
        "speed_kmh",
        "parameter",
        "level",
        "value",
        *PARAMETER_NAMES,
        *METRIC_NAMES,
    ]
    write_table(frame.reindex(columns=columns), out_path)


def make_sobol_samples(vehicle_path, sobol: dict, out_path):
    """The Sobol design: ``sample`` and the five parameters, drawn from the vehicle file's
    distributions and grouped by its groups (:func:`qvm.sensitivity.sobol.sobol_problem`)."""
    spec = load_vehicle(vehicle_path)
    X = sobol_design(
        sobol_problem(spec), sobol["n_base"], second_order=sobol["second_order"], seed=sobol["seed"]
    )
    frame = pd.DataFrame(X, columns=list(PARAMETER_NAMES))
    frame.insert(0, "sample", np.arange(X.shape[0], dtype=np.int64))
    write_table(frame, out_path)


def _chunk_of(samples_path, chunk: int, chunk_size: int) -> pd.DataFrame:
    """Rows ``chunk * chunk_size`` up to the next chunk of the Sobol design."""
    # streamed: a chunk job holds its own rows of the design, not the whole design (786,432 rows
    # at N = 65536) in Arrow and pandas copies
    samples = pq.ParquetFile(samples_path)
    lo, hi = chunk * chunk_size, (chunk + 1) * chunk_size
    rows, start = [], 0
    for batch in samples.iter_batches(batch_size=min(chunk_size, 65536)):
        if start + batch.num_rows > lo:
            rows.append(batch.slice(max(lo - start, 0), hi - max(lo, start)))
        start += batch.num_rows
        if start >= hi:
            break
    if not rows:
        raise ValueError(
            f"chunk {chunk} of size {chunk_size} is past the {samples.metadata.num_rows} samples of {samples_path}"
        )
    return pa.Table.from_batches(rows).to_pandas()


def _chunk_metrics(ids, speed_kmh: float, tire: str, batches: dict) -> pd.DataFrame:
    """The metrics table of a chunk from the metrics of its batches (name to list of arrays)."""
    frame = pd.DataFrame({"sample": ids, "speed_kmh": float(speed_kmh), "tire": tire})
    for name, values in batches.items():
        values = np.concatenate(values)
        frame[name] = values.astype(np.int64) if name == "contact_loss_events" else values
    return frame


# runs per solver call of a chunk without stored series: about 0.5 s of the linear path for
# 12 s at 1 ms (5 ns per run-step), seconds to minutes on the events path, so a progress line
# can come between calls, and still thousands of runs for the solver's threads to share
METRICS_BATCH_RUNS = 8192


def run_sobol_chunk(
    vehicle_path,
    samples_path,
    road_config: dict,
    speed_kmh: float,
    tire: str,
    simulation: dict,
    chunk: int,
    chunk_size: int,
    decimate: int,
    metrics_path,
    series_path,
    channels=None,
):
    """Simulate one chunk of the Sobol design at one speed with one tyre model.

    Writes the chunk's metrics and, when ``decimate`` > 0, its decimated time series as one
    part of the partitioned dataset ``sobol/timeseries/speed_kmh=<v>/tire=<model>/``: ``sample``,
    ``t`` and the ``channels`` (names of docs/design.md, section 2; every channel when None;
    the workflow passes those of ``sobol.timeseries_channels``, :func:`qvm.study.resources.stored_channels`). With
    series the chunk is simulated and written a batch of :func:`qvm.study.resources.series_batch_runs`
    runs at a time, so that the job's memory is bounded by that batch, not by ``chunk_size``;
    without, :data:`METRICS_BATCH_RUNS` at a time. (A run's result does not depend on the batch
    it is in.) Progress (runs done, rate, time left) goes to stderr, the job's log, every
    :data:`qvm.runs.progress.PROGRESS_INTERVAL_S` (:class:`qvm.runs.progress.Progress`).
    """
    from qvm.solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    part = _chunk_of(samples_path, chunk, chunk_size)
    keep = decimate > 0
    road = road_from_config(road_config)
    batch = series_batch_runs(stored_points(simulation, decimate)) if keep else METRICS_BATCH_RUNS
    ids = part["sample"].to_numpy()
    params = part[list(PARAMETER_NAMES)].to_numpy()
    metrics = {}
    series = TableWriter(
        series_path, metadata={"speed_kmh": speed_label(speed_kmh), "tire": tire, "decimate": decimate}
    )
    progress = Progress(len(part), f"sobol chunk {chunk:04d}, {speed_label(speed_kmh)} km/h, {tire} tyre")
    with series:
        for lo in range(0, len(part), batch):
            result = simulate(
                params[lo : lo + batch],
                road,
                speed_kmh,
                dt=simulation["dt"],
                duration=simulation["duration"],
                keep_states=keep,
                decimate=max(decimate, 1),
                tire=tire,
                suspension=spec.suspension,
                **_ride(simulation),
            )
            for name, values in result.metrics.items():
                metrics.setdefault(name, []).append(values)
            if keep:
                # decimated series are for looking at, not for metrics: float32 halves the dataset
                series.write(
                    _series(
                        result,
                        float32=True,
                        channels=channels,
                        sample=np.repeat(ids[lo : lo + batch], result.timepts.size),
                    )
                )
            progress.advance(min(batch, len(part) - lo))
        if not keep:
            series.write({"sample": np.empty(0, np.int64)})
        # the metrics before the series, which is renamed in at the end
        write_table(_chunk_metrics(ids, speed_kmh, tire, metrics), metrics_path)
    progress.finish()


def gather_sobol_metrics(paths, out_path):
    """Stack the chunks' metric parts into ``sobol/metrics.parquet``, by tyre, speed and sample."""
    frame = pd.concat([read_table(p) for p in paths], ignore_index=True)
    frame = frame.sort_values(["tire", "speed_kmh", "sample"], kind="stable", ignore_index=True)
    write_table(frame, out_path)


CONVERGENCE_FRACTIONS = (8, 4, 2)  # indices are also estimated from the first N/8, N/4, N/2 base samples
CONVERGENCE_RESAMPLES = 100  # bootstrap resamples of those diagnostic estimates
MIN_CONVERGENCE_N = 8


def _prefix_estimates(problem: dict, y, sobol: dict, block: int) -> list[pd.DataFrame]:
    """S1 and ST from the first N/8, N/4 and N/2 base samples (each at least MIN_CONVERGENCE_N)."""
    estimates = []
    for fraction in CONVERGENCE_FRACTIONS:
        n_base = sobol["n_base"] // fraction
        if n_base < MIN_CONVERGENCE_N:
            continue
        part, _ = sobol_indices(
            problem,
            y[: n_base * block],
            second_order=sobol["second_order"],
            with_s2=False,
            num_resamples=CONVERGENCE_RESAMPLES,
            conf_level=sobol["confidence"],
            seed=sobol["bootstrap_seed"],
        )
        estimates.append(part.assign(n_base=n_base))
    return estimates


def analyze_sobol(
    vehicle_path, metrics_path, sobol: dict, speeds_kmh, tires, indices_path, s2_path, convergence_path=None
):
    """S1, ST (and S2) with bootstrap intervals for every metric at each speed and tyre model.

    ``speeds_kmh`` and ``tires`` are one value or a list each; the tables hold the tyre models,
    then the speeds, in that order. With ``convergence_path`` it also writes S1 and ST estimated
    from the first N/8, N/4 and N/2 base samples (a prefix of a scrambled Sobol' design is a
    valid smaller design) next to N, so a user sees whether N was enough.
    """
    problem = sobol_problem(load_vehicle(vehicle_path))
    n_expected = design_runs(problem, sobol["n_base"], sobol["second_order"])
    block = n_expected // sobol["n_base"]  # model runs per base sample
    frames = read_table(metrics_path)
    first, second, convergence = [], [], []
    for tire, speed_kmh in itertools.product(
        [tires] if isinstance(tires, str) else tires, np.atleast_1d(speeds_kmh).astype(float)
    ):
        frame = design_case(frames, tire, speed_kmh, n_expected, metrics_path)
        ids = {"speed_kmh": speed_kmh, "tire": tire}
        for metric in sobol["metrics"]:
            y = frame[metric].to_numpy()
            if convergence_path is not None:
                convergence += [
                    e.assign(metric=metric, **ids) for e in _prefix_estimates(problem, y, sobol, block)
                ]
            s1, s2 = sobol_indices(
                problem,
                y,
                second_order=sobol["second_order"],
                num_resamples=sobol["bootstrap"],
                conf_level=sobol["confidence"],
                seed=sobol["bootstrap_seed"],
            )
            convergence.append(s1.assign(n_base=sobol["n_base"], metric=metric, **ids))
            for table, out in ((s1, first), (s2, second)):
                table.insert(0, "metric", metric)
                table.insert(0, "tire", tire)
                table.insert(0, "speed_kmh", speed_kmh)
                out.append(table)
    write_table(pd.concat(first, ignore_index=True), indices_path)
    write_table(pd.concat(second, ignore_index=True), s2_path)
    if convergence_path is not None:
        conv = pd.concat(convergence, ignore_index=True)
        columns = ["speed_kmh", "tire", "metric", "n_base", "parameter", "S1", "S1_conf", "ST", "ST_conf"]
        write_table(conv[columns], convergence_path)  # metric order of the config, N ascending
