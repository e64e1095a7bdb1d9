"""The stages of a study, one function each, called by the workflow's scripts.

Each function reads its inputs, runs the model through :mod:`qvm.solve`, and writes its
outputs with :mod:`qvm.store` (atomically). The results layout is DESIGN.md section 2.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from .columns import METRIC_NAMES, METRIC_UNITS
from .model import modes
from .parameters import PARAMETER_NAMES, load_vehicle
from .road import CosineBumps, SineInTime
from .sensitivity import (
    n_sobol_samples,
    oat_design,
    problem_from_spec,
    sobol_design,
    sobol_indices,
)
from .store import TableWriter, read_table, write_table

__all__ = [
    "run_verification",
    "run_speed",
    "run_oat",
    "gather_metrics",
    "make_sobol_samples",
    "run_sobol_chunk",
    "gather_sobol_metrics",
    "analyze_sobol",
    "write_summary",
    "speed_label",
]


def speed_label(speed) -> str:
    """Speed as it appears in file names: 10, 20, 40, 12.5. [km/h]"""
    return f"{float(speed):g}"


def _series(result, run=None, float32=False, **ids) -> dict:
    """Flat columns of the time series of some runs (all runs by default) plus id columns.

    ``float32`` stores the signals (not ``t``) in single precision.
    """
    ch = result.channels(dtype=np.float32 if float32 else np.float64)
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


def run_verification(vehicle_path, verification: dict, dt: float, series_path, metrics_path):
    """Reference vehicle on z_r = A sin(omega t), two solvers side by side (Figs 5-6).

    The paper's linear suspension: the exact solution and RK4 (the paper's method). A vehicle
    with nonlinear elements: the events method and DOP853 (rtol 1e-10) on the same road.
    """
    from .solve import simulate  # numba: imported by the jobs that simulate only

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
    from .solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    road = CosineBumps.from_config(road_config)
    series, metrics = [], []
    for tire in tire_models:
        result = simulate(
            spec, road, speed_kmh, dt=simulation["dt"], duration=simulation["duration"], tire=tire
        )
        series.append(pd.DataFrame(_series(result, tire=tire, speed_kmh=float(speed_kmh))))
        metrics.append(
            _metric_rows(result, case="speeds", method=result.method, tire=tire, speed_kmh=float(speed_kmh))
        )
    write_table(pd.concat(series, ignore_index=True), series_path)
    write_table(pd.concat(metrics, ignore_index=True), metrics_path)


def run_oat(vehicle_path, road_config: dict, speed_kmh: float, simulation: dict, series_path, metrics_path):
    """One-at-a-time runs of Table 3 at one speed (Figs 12-14), long format."""
    from .solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    design = oat_design(spec)
    result = simulate(
        design[list(PARAMETER_NAMES)],
        CosineBumps.from_config(road_config),
        speed_kmh,
        dt=simulation["dt"],
        duration=simulation["duration"],
        suspension=spec.suspension,
    )
    n_t = result.timepts.size
    ids = {
        "parameter": np.repeat(design["parameter"].to_numpy(), n_t),
        "level": np.repeat(design["level"].to_numpy(), n_t),
        "value": np.repeat(design["value"].to_numpy(), n_t),
        "speed_kmh": np.full(design.shape[0] * n_t, float(speed_kmh)),
    }
    write_table(_series(result, **ids), series_path)
    metrics = _metric_rows(
        result, case="oat", method=result.method, tire="linear", speed_kmh=float(speed_kmh)
    )
    metrics.insert(4, "parameter", design["parameter"])
    metrics.insert(5, "level", design["level"])
    metrics.insert(6, "value", design["value"])
    write_table(metrics, metrics_path)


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
    """The Sobol design: ``sample`` and the five parameters."""
    spec = load_vehicle(vehicle_path)
    X = sobol_design(
        problem_from_spec(spec), sobol["n_base"], second_order=sobol["second_order"], seed=sobol["seed"]
    )
    frame = pd.DataFrame(X, columns=list(PARAMETER_NAMES))
    frame.insert(0, "sample", np.arange(X.shape[0], dtype=np.int64))
    write_table(frame, out_path)


def chunk_count(sobol: dict) -> int:
    """Number of (speed, chunk) jobs per speed of the Sobol stage."""
    n = n_sobol_samples(sobol["n_base"], len(PARAMETER_NAMES), sobol["second_order"])
    return -(-n // sobol["chunk_size"])


_LANES = 32  # qvm.solve.LANES, written out so that the Snakefile does not import numba
SERIES_BATCH_BYTES = 96e6  # [B] time series held at once by a Sobol chunk job, whatever its size
_SERIES_BYTES_PER_POINT = 200  # float64 states and channels, float32 copies, Arrow buffers


def stored_points(simulation: dict, decimate: int) -> int:
    """Samples of each run's series that a Sobol chunk stores (0 when ``decimate`` is 0)."""
    steps = round(simulation["duration"] / simulation["dt"])
    return steps // decimate + 1 if decimate else 0


def series_batch_runs(n_points: int) -> int:
    """Runs simulated and written at once by a Sobol chunk job that stores ``n_points``
    samples of each run's series: a whole number of the kernel's lanes within
    :data:`SERIES_BATCH_BYTES`."""
    runs = int(SERIES_BATCH_BYTES // (_SERIES_BYTES_PER_POINT * n_points))
    return max(_LANES, runs - runs % _LANES)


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
):
    """Simulate one chunk of the Sobol design at one speed with one tyre model.

    Writes the chunk's metrics and, when ``decimate`` > 0, its decimated time series as one
    part of the partitioned dataset ``sobol/timeseries/speed_kmh=<v>/tire=<model>/``. With
    series the chunk is simulated and written a batch of :func:`series_batch_runs` runs at a
    time, so that the job's memory is bounded by that batch, not by ``chunk_size``. (A run's
    result does not depend on the batch it is in.)
    """
    from .solve import simulate  # numba: imported by the jobs that simulate only

    spec = load_vehicle(vehicle_path)
    samples = read_table(samples_path)
    part = samples.iloc[chunk * chunk_size : (chunk + 1) * chunk_size]
    if part.empty:
        raise ValueError(
            f"chunk {chunk} of size {chunk_size} is past the {len(samples)} samples of {samples_path}"
        )
    keep = decimate > 0
    road = CosineBumps.from_config(road_config)
    batch = series_batch_runs(stored_points(simulation, decimate)) if keep else len(part)
    ids = part["sample"].to_numpy()
    params = part[list(PARAMETER_NAMES)].to_numpy()
    metrics = {}
    series = TableWriter(
        series_path, metadata={"speed_kmh": speed_label(speed_kmh), "tire": tire, "decimate": decimate}
    )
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
            )
            for name, values in result.metrics.items():
                metrics.setdefault(name, []).append(values)
            if keep:
                # decimated series are for looking at, not for metrics: float32 halves the dataset
                series.write(
                    _series(result, float32=True, sample=np.repeat(ids[lo : lo + batch], result.timepts.size))
                )
        if not keep:
            series.write({"sample": np.empty(0, np.int64)})
        frame = pd.DataFrame({"sample": ids, "speed_kmh": float(speed_kmh), "tire": tire})
        for name, values in metrics.items():
            values = np.concatenate(values)
            frame[name] = values.astype(np.int64) if name == "contact_loss_events" else values
        write_table(frame, metrics_path)  # before the series, which is renamed in at the end


def gather_sobol_metrics(paths, out_path):
    frame = pd.concat([read_table(p) for p in paths], ignore_index=True)
    frame = frame.sort_values(["tire", "speed_kmh", "sample"], kind="stable", ignore_index=True)
    write_table(frame, out_path)


CONVERGENCE_FRACTIONS = (8, 4, 2)  # indices are also estimated from the first N/8, N/4, N/2 base samples
CONVERGENCE_RESAMPLES = 100  # bootstrap resamples of those diagnostic estimates
MIN_CONVERGENCE_N = 8


def analyze_sobol(
    vehicle_path, metrics_path, sobol: dict, speeds_kmh, tires, indices_path, s2_path, convergence_path=None
):
    """S1, ST (and S2) with bootstrap intervals for every metric at each speed and tyre model.

    ``speeds_kmh`` and ``tires`` are one value or a list each; the tables hold the tyre models,
    then the speeds, in that order. With
    ``convergence_path`` it also writes S1 and ST estimated from the first N/8, N/4 and N/2
    base samples (a prefix of a scrambled Sobol' design is a valid smaller design) next to N,
    so a user sees whether N was enough.
    """
    spec = load_vehicle(vehicle_path)
    problem = problem_from_spec(spec)
    n_expected = n_sobol_samples(sobol["n_base"], problem["num_vars"], sobol["second_order"])
    block = n_expected // sobol["n_base"]  # model runs per base sample
    frames = read_table(metrics_path)
    first, second, convergence = [], [], []
    for tire, speed_kmh in itertools.product(
        [tires] if isinstance(tires, str) else tires, np.atleast_1d(speeds_kmh).astype(float)
    ):
        frame = frames[(frames["tire"] == tire) & (frames["speed_kmh"] == speed_kmh)].sort_values("sample")
        if not np.array_equal(frame["sample"].to_numpy(), np.arange(n_expected)):
            raise ValueError(
                f"{metrics_path}: {tire} tyre at {speed_kmh:g} km/h has {len(frame)} samples; "
                f"expected 0..{n_expected - 1}"
            )
        ids = {"speed_kmh": speed_kmh, "tire": tire}
        for metric in sobol["metrics"]:
            y = frame[metric].to_numpy()
            for fraction in CONVERGENCE_FRACTIONS if convergence_path is not None else ():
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
                convergence.append(part.assign(n_base=n_base, metric=metric, **ids))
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


# --- summary ------------------------------------------------------------------------------

CI_FLAG = 0.05  # an index whose interval half-width exceeds this is flagged as not converged


def write_summary(
    vehicle_path,
    metrics_path,
    indices_path,
    speeds_kmh,
    out_path,
    sobol_metrics_path=None,
    convergence_path=None,
):
    """A short human-readable summary of the study (Markdown)."""
    spec = load_vehicle(vehicle_path)
    metrics = read_table(metrics_path)
    indices = read_table(indices_path)
    lines = [f"# Study summary: {spec.name}", ""]

    m = modes(spec.parameters)
    lines += [
        "## Reference vehicle",
        "",
        "| parameter | value |",
        "|---|---|",
        *[f"| {k} | {v:g} |" for k, v in spec.parameters.as_dict().items()],
        f"| body mode | {m.natural_frequency_hz[0, 0]:.3f} Hz, damping ratio {m.damping_ratio[0, 0]:.3f} |",
        f"| wheel mode | {m.natural_frequency_hz[0, 1]:.3f} Hz, damping ratio {m.damping_ratio[0, 1]:.3f} |",
        "",
    ]

    speeds_all = metrics[metrics["case"] == "speeds"]
    tires = list(dict.fromkeys(speeds_all["tire"]))
    for tire in tires:
        speeds = speeds_all[speeds_all["tire"] == tire].set_index("speed_kmh").sort_index()
        base = speeds.index.min()
        ref = speeds.loc[base]
        lines += [
            f"## Reference vehicle over the bumps, {tire} tyre",
            "",
            f"Ratios are to the slowest speed, {base:g} km/h.",
            "",
            "| speed [km/h] | peak a_s [m/s²] | ratio | RMS a_s [m/s²] | peak f_tire [N] | ratio | min f_z [N] "
            "| max travel [m] | ratio | off the road [s] | events |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for speed, row in speeds.iterrows():
            lines.append(
                f"| {speed:g} | {row.peak_body_acc:.3f} | {row.peak_body_acc / ref.peak_body_acc:.2f} "
                f"| {row.rms_body_acc:.3f} | {row.peak_tire_force:.0f} | {row.peak_tire_force / ref.peak_tire_force:.2f} "
                f"| {row.min_tire_force:.0f} | {row.max_travel:.4f} | {row.max_travel / ref.max_travel:.2f} "
                f"| {row.contact_loss_s:.3f} | {int(row.contact_loss_events)} |"
            )
        lines.append("")
    lines += [
        "With the linear tyre of the paper a negative min f_z means the tyre pulls the wheel down onto "
        "the road: the real tyre has left it for the time in the 'off the road' column. The lift-off "
        "tyre only pushes (f_z >= 0) and lets the wheel fly.",
        "",
    ]
    if len(tires) > 1:
        pivot = speeds_all.pivot_table(index="speed_kmh", columns="tire", values=list(METRIC_NAMES))
        header = " | ".join(
            f"{m} {t}" for m in ("peak_body_acc", "peak_tire_force", "contact_loss_s") for t in tires
        )
        lines += [
            "## Tyre models side by side",
            "",
            f"| speed [km/h] | {header} |",
            "|---|" + "---|" * (3 * len(tires)),
        ]
        for speed in pivot.index:
            cells = " | ".join(
                f"{pivot.loc[speed, (m, t)]:.4g}"
                for m in ("peak_body_acc", "peak_tire_force", "contact_loss_s")
                for t in tires
            )
            lines.append(f"| {speed:g} | {cells} |")
        lines.append("")

    if sobol_metrics_path is not None:
        sm = read_table(sobol_metrics_path)
        lines += [
            "## Tyre off the road across the Sobol design",
            "",
            "| tyre | speed [km/h] | runs that leave the road | mean time off [s] | max [s] |",
            "|---|---|---|---|---|",
        ]
        for (tire, speed), g in sm.groupby(["tire", "speed_kmh"]):
            lifted = g["contact_loss_s"] > 0
            lines.append(
                f"| {tire} | {speed:g} | {lifted.mean() * 100:.1f} % of {len(g)} | {g['contact_loss_s'].mean():.4f} | {g['contact_loss_s'].max():.4f} |"
            )
        lines.append("")

    lines += ["## Parameter ranking by total Sobol index ST", ""]
    rankings = {}
    for metric, group in indices.groupby("metric", sort=False):
        lines += [
            f"### {metric} [{METRIC_UNITS[metric]}]",
            "",
            "| tyre | speed [km/h] | ranking (ST ± half-width) |",
            "|---|---|---|",
        ]
        for (tire, speed), g in group.groupby(["tire", "speed_kmh"], sort=False):
            if g["ST"].isna().all():
                lines.append(f"| {tire} | {speed:g} | undefined: the metric does not vary over the design |")
                continue
            g = g.sort_values("ST", ascending=False)
            rankings[(metric, speed, tire)] = list(g["parameter"])
            ranking = ", ".join(f"{r.parameter} {r.ST:.3f} ± {r.ST_conf:.3f}" for r in g.itertuples())
            lines.append(f"| {tire} | {speed:g} | {ranking} |")
        lines.append("")
    index_tires = list(dict.fromkeys(indices["tire"]))
    if len(index_tires) > 1:
        first, other = index_tires[0], index_tires[1]
        lines += [
            f"## How the ranking changes from the {first} to the {other} tyre",
            "",
            f"| metric | speed [km/h] | {first} | {other} |",
            "|---|---|---|---|",
        ]
        for (metric, speed, tire), order in rankings.items():
            if tire != first or (metric, speed, other) not in rankings:
                continue
            changed = order != rankings[(metric, speed, other)]
            other_order = " > ".join(rankings[(metric, speed, other)])
            lines.append(
                f"| {metric} | {speed:g} | {' > '.join(order)} | {'**' + other_order + '**' if changed else 'same'} |"
            )
        lines += ["", "Bold: the order of the parameters by ST differs between the two tyre models.", ""]
    lines += ["## Convergence", ""]
    if convergence_path is not None:
        conv = read_table(convergence_path)
        n_full = conv["n_base"].max()
        lines += [
            f"Largest change of any ST between N/2 and N = {n_full}, and the widest ST interval at N "
            f"(flagged when above {CI_FLAG}); figures/sobol_convergence_<tyre>.png shows N/8 ... N.",
            "",
            "| tyre | metric | speed [km/h] | max abs(ST(N) - ST(N/2)) | max ST half-width | |",
            "|---|---|---|---|---|---|",
        ]
        for (tire, metric, speed), g in conv.groupby(["tire", "metric", "speed_kmh"], sort=False):
            full = g[g["n_base"] == n_full].set_index("parameter")
            half = g[g["n_base"] == n_full // 2].set_index("parameter")
            if full["ST"].isna().all():
                continue
            change = (full["ST"] - half["ST"]).abs().max() if not half.empty else float("nan")
            width = full["ST_conf"].max()
            flag = "not converged" if (width > CI_FLAG or change > CI_FLAG) else ""
            lines.append(f"| {tire} | {metric} | {speed:g} | {change:.3f} | {width:.3f} | {flag} |")
        lines.append("")
    wide = indices[(indices["S1_conf"] > CI_FLAG) | (indices["ST_conf"] > CI_FLAG)]
    if wide.empty:
        lines.append(f"Every S1 and ST confidence half-width is at most {CI_FLAG}.")
    else:
        lines.append(
            f"{len(wide)} index rows have a confidence half-width above {CI_FLAG}; a larger N would tighten them:"
        )
        lines.append("")
        for r in wide.itertuples():
            lines.append(
                f"- {r.metric}, {r.tire} tyre at {r.speed_kmh:g} km/h, {r.parameter}: S1 {r.S1:.3f} ± {r.S1_conf:.3f}, ST {r.ST:.3f} ± {r.ST_conf:.3f}"
            )
    lines.append("")
    from .store import atomic_path

    with atomic_path(out_path) as tmp:
        tmp.write_text("\n".join(lines))


# --- figures ------------------------------------------------------------------------------


def draw_verification_figures(series_path, fig05, fig06, dpi=120):
    from . import plots

    series = read_table(series_path)
    title = "Verification on z_r = 0.1 sin(2t): exact solution vs Runge-Kutta"
    plots.verification_figure(series, ["z_s", "z_u"], fig05, title=f"Fig. 5 — {title}", dpi=dpi)
    plots.verification_figure(series, ["v_s", "v_u"], fig06, title=f"Fig. 6 — {title}", dpi=dpi)


def draw_speed_figures(vehicle_path, series_paths: dict, out: dict, dpi=120):
    """Figs 8-11 (linear tyre) and the tyre-model overlay from the speeds stage.

    ``series_paths`` by speed; ``out`` by figure key (fig08 ... fig11, tire_models).
    """
    from . import plots
    from .model import static_tire_load

    spec = load_vehicle(vehicle_path)
    tables = {float(speed): read_table(path) for speed, path in series_paths.items()}
    frames = {speed: table[table["tire"] == "linear"] for speed, table in tables.items()}
    plots.tire_models_figure(tables, out["tire_models"], dpi=dpi)
    plots.speeds_figure(
        frames, "z_r", out["fig08"], title="Fig. 8 — double cosine road bumps seen at each speed", dpi=dpi
    )
    plots.speeds_figure(frames, "a_s", out["fig09"], title="Fig. 9 — vertical body acceleration", dpi=dpi)
    plots.speeds_figure(
        frames,
        "f_z",
        out["fig10"],
        title="Fig. 10 — total vertical tyre force (linear tyre model)",
        dpi=dpi,
        static_load=float(static_tire_load(spec.parameters)[0]),
    )
    plots.speeds_figure(frames, "travel", out["fig11"], title="Fig. 11 — suspension travel", dpi=dpi)


def draw_oat_figures(series_path, speed_kmh, out: dict, dpi=120):
    from . import plots

    series = read_table(series_path)
    suffix = f"one parameter at a time over Table 3, {speed_kmh:g} km/h"
    plots.oat_figure(series, "a_s", out["fig12"], title=f"Fig. 12 — body acceleration, {suffix}", dpi=dpi)
    plots.oat_figure(series, "f_z", out["fig13"], title=f"Fig. 13 — total tyre force, {suffix}", dpi=dpi)
    plots.oat_figure(series, "travel", out["fig14"], title=f"Fig. 14 — suspension travel, {suffix}", dpi=dpi)


def draw_sobol_figures(
    indices_path, s2_path, convergence_path, tire, out: dict, dpi=120, title="Sobol indices"
):
    """S1/ST bars, S2 heat maps and convergence of one tyre model."""
    from . import plots

    def rows(path):
        return read_table(path, filters=[("tire", "==", tire)])

    title = f"{title}, {tire} tyre"
    plots.sobol_indices_figure(rows(indices_path), out["indices"], title=title, dpi=dpi)
    plots.sobol_s2_figure(rows(s2_path), out["s2"], title=title, dpi=dpi)
    plots.sobol_convergence_figure(rows(convergence_path), out["convergence"], title=title, dpi=dpi)


def write_index_tables(indices_path, s2_path, out_html):
    """The index tables as one HTML page for the report."""
    from .store import atomic_path

    first = read_table(indices_path)
    second = read_table(s2_path)
    html = [
        "<html><head><meta charset='utf-8'><title>Sobol indices</title></head><body>",
        "<h2>First-order and total Sobol indices (conf = confidence half-width)</h2>",
        first.to_html(index=False, float_format=lambda v: f"{v:.4f}"),
        "<h2>Second-order Sobol indices</h2>",
        second.to_html(index=False, float_format=lambda v: f"{v:.4f}"),
        "</body></html>",
    ]
    with atomic_path(out_html) as tmp:
        tmp.write_text("\n".join(html))
