"""The ``qvm`` command line (docs/design.md, section 2).

``qvm simulate``
    One vehicle over one road at one or more speeds: writes the time series to Parquet and
    prints the metrics, as a table or (``--json``) as JSON.
``qvm ride``, ``qvm iri``
    Spectral ride figures on an ISO 8608 road; the IRI of a profile (:mod:`qvm.cli.ride`).
``qvm optimize``
    Pareto-optimal and robust suspension design over chosen parameters (:mod:`qvm.cli.optimize`).
``qvm check CONFIG... [--config KEY=VALUE...]``
    Validates a study as the workflow does (:func:`qvm.stages.checks.resolve`), layered as
    Snakemake layers it, and prints the resolved config.
``qvm runs``
    Lists, compares and verifies tracked workflow runs and logs them to MLflow (:mod:`qvm.runs`).
``qvm warm-up``
    Compiles the solver's kernels into numba's cache once (:mod:`qvm.solve.warm`), as ``make``
    does after installing; a ``qvm simulate`` that would compile first says so.

Errors go to stderr with the file (or flag), the key and the rule, and exit with status 2;
warnings (an implausible vehicle parameter or road height, a run that leaves a measured road)
go to stderr as one line each.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings

import yaml

from qvm import schemas
from qvm.cli import optimize, ride, roads
from qvm.cli.common import ISSUED, check_speeds, default_speeds, format_table, warn, with_warnings
from qvm.measures.columns import METRIC_UNITS, RIDE_METRIC_UNITS
from qvm.road import KMH, ISO8608Road, RoadError, SampledProfile, SineInTime
from qvm.study.config import locate_road_files, locate_vehicle
from qvm.study.resources import simulate_memory_check
from qvm.study.sources import ConfigSources
from qvm.vehicle.parameters import LAJQI2012, VehicleFileError, load_vehicle

__all__ = ["main"]

RESULTS = "results"  # the default results folder of qvm runs and qvm check


def _simulate_command(args) -> int:
    spec = LAJQI2012 if args.vehicle is None else load_vehicle(args.vehicle)
    road = roads.road_from_args(args, "simulate")
    speeds = [None] if isinstance(road, SineInTime) else check_speeds(args.speed or default_speeds())
    if args.out and len(speeds) > 1 and "{speed}" not in args.out:
        raise ValueError(
            f"--out {args.out!r}: several speeds need a '{{speed}}' placeholder in the file name"
        )
    duration = _default_duration(road) if args.duration is None else args.duration
    durations = [roads.run_duration(road, speed, duration, args.dt, "simulate") for speed in speeds]
    _memory_preflight(args, max(durations))
    # the ride measures (computed in the solver loop, at about twice the cost per step): by
    # default on the random road only, where they are the point and a run lasts long enough to settle
    ride_on = args.comfort or isinstance(road, ISO8608Road)
    if args.settle is not None and not ride_on:
        raise ValueError("--settle applies to the ride measures: add --comfort (on for iso8608 roads)")
    settle = ride.settle_time(spec, args.settle, durations) if ride_on else None
    from qvm.runs.progress import Progress  # pandas (qvm.runs): not for qvm check or --help
    from qvm.solve import simulate  # numba only for the command that simulates

    _say_if_compiling(spec, args)
    progress = Progress(len(speeds), "qvm simulate")  # a line every 10 s when many speeds take long
    rows = []
    for speed, run_time in zip(speeds, durations, strict=True):
        _say_how_far(road, speed, run_time, args.duration)
        result = simulate(
            spec,
            road,
            speed,
            dt=args.dt,
            duration=run_time,
            method=args.method,
            keep_states=args.out is not None,
            tire=args.tire,
            comfort=ride_on,
            settle=settle if ride_on else 0.0,
        )
        if args.out:
            _write_series(result, args.out, spec, road, speed)
        row = {"speed_kmh": speed, **{name: float(result.metrics[name][0]) for name in METRIC_UNITS}}
        if ride_on:
            row |= {"settling_time": settle, **{n: float(result.metrics[n][0]) for n in RIDE_METRIC_UNITS}}
        rows.append(row)
        progress.advance(1)
    progress.finish()
    if args.json:
        print(json.dumps(with_warnings(rows)))
    else:
        print(spec.name)
        print(format_table(rows, METRIC_UNITS))
        if ride_on:
            print(f"\nride measures after the first {settle:.4g} s (settling time)")
            print(format_table(rows, RIDE_METRIC_UNITS))
    return 0


def _default_duration(road):
    """``--duration`` when not given: a profile CSV to its end, any other road the study default's."""
    if isinstance(road, SampledProfile):
        return roads.END
    return schemas.default("config", "simulation", "duration")


def _say_how_far(road, speed, run_time, asked) -> None:
    """One line on stderr: a run to the road's end, or the part of a profile a run covers."""
    if speed is None:
        return
    profile = isinstance(road, SampledProfile)
    if asked == roads.END:
        print(f"qvm simulate: {speed:g} km/h to the road's end: {run_time:g} s", file=sys.stderr)
    elif asked is None and profile:
        print(
            f"qvm simulate: {speed:g} km/h over the whole profile ({road.length:g} m): {run_time:g} s; "
            "--duration SECONDS for less",
            file=sys.stderr,
        )
    elif profile and speed * KMH * run_time < road.length * (1 - 1e-9):
        covered = speed * KMH * run_time
        print(
            f"qvm simulate: {run_time:g} s at {speed:g} km/h cover {covered:.6g} m of the {road.length:g} m "
            f"profile {road.where} ({100 * covered / road.length:.3g} %); --duration {roads.END} runs to its end",
            file=sys.stderr,
        )


def _say_if_compiling(spec, args) -> None:
    """Say so when the run will compile solver kernels first (no cache yet: a fresh install)."""
    from qvm.solve.warm import cold_kernels  # numba, as qvm.solve: only for the command that simulates

    cold = cold_kernels(spec, args.tire, args.method, keep_states=args.out is not None)
    if cold:
        print(
            f"qvm simulate: compiling the solver ({', '.join(cold)}) with numba, once per installation: "
            "this first run takes about half a minute to a minute, the next ones start at once "
            "(`qvm warm-up` compiles ahead of time, as `make` does)",
            file=sys.stderr,
        )


def _memory_preflight(args, duration) -> None:
    """Refuse a run whose time grid would not fit in memory, before allocating it."""

    if not (math.isfinite(duration) and math.isfinite(args.dt) and args.dt > 0 and duration > 0):
        return  # the solver's own checks name the bad value
    flags = f"--duration {duration:g} s at --dt {args.dt:g} s"
    problem = simulate_memory_check(round(duration / args.dt), args.out is not None, flags)
    if problem:
        raise ValueError(problem)


def _write_series(result, pattern, spec, road, speed):
    from qvm.store import write_table  # pyarrow: only when --out asks for a table

    path = pattern.format(speed=f"{speed:g}" if speed is not None else "none")
    frame = result.to_frame(run=0)
    write_table(frame, path, metadata={"vehicle": spec.name, "road": repr(road), "speed_kmh": speed})
    print(f"wrote {path}", file=sys.stderr)


# --- qvm runs [compare A B | verify RUN | export-mlflow RUN]: the registry of runs (qvm.runs) ---------------------


def _results_folder(args) -> None:
    """Refuse a ``--results`` given that is not a folder (a typo would list "no runs" and exit 0);
    the default ``results`` may be absent (a fresh project: no runs yet)."""
    if args.results != RESULTS and not os.path.isdir(args.results):
        what = "is not a folder" if os.path.exists(args.results) else "does not exist"
        raise ValueError(
            f"--results {args.results}: {what}; expected the results folder holding <study>/run.json "
            "(default: results, in the project root)"
        )


def _dpi(text):
    """argparse type of ``--dpi``: an integer within the bounds of the config's figures.dpi."""
    bounds = schemas.load("config")["properties"]["figures"]["properties"]["dpi"]
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer; got {text!r}") from None
    if not bounds["minimum"] <= value <= bounds["maximum"]:
        raise argparse.ArgumentTypeError(
            f"must be within {bounds['minimum']} to {bounds['maximum']} dots per inch (the bounds of figures.dpi "
            f"in a study config); got {value}"
        )
    return value


def _runs_list_command(args) -> int:
    from qvm import runs  # pandas: only for the runs commands

    _results_folder(args)
    registry = runs.build_registry(args.results)
    print(runs.format_registry(registry))
    if not args.no_write and not registry.empty:  # no runs, no registry (and no results/ made)
        path = runs.write_registry(args.results, registry)
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _runs_compare_command(args) -> int:
    from qvm import runs  # pandas: only for the runs commands

    _results_folder(args)
    comparison = runs.compare_runs(args.a, args.b, args.results)
    print(runs.format_comparison(comparison), end="")
    if args.figure:
        runs.comparison_figure(comparison, args.figure, dpi=args.dpi)
        print(f"wrote {args.figure}", file=sys.stderr)
    return 0


def _runs_verify_command(args) -> int:
    from qvm import runs  # pandas: only for the runs commands

    _results_folder(args)
    result = runs.verify_run(args.run, args.results)
    print(result)
    return 0 if result.ok else 1


def _runs_export_mlflow_command(args) -> int:
    from qvm.runs import mlflow  # mlflow: an optional extra, only for export-mlflow

    _results_folder(args)
    print(mlflow.export_run(args.run, args.results, args.tracking_uri))
    return 0


def _add_runs_parser(subparsers) -> None:
    """Register ``qvm runs`` (list), ``qvm runs compare A B``, ``verify RUN`` and ``export-mlflow RUN``."""

    def results_option(parser, default):
        parser.add_argument(
            "--results",
            default=default,
            help="the results folder holding <study>/run.json (default: results)",
        )

    runs = subparsers.add_parser(
        "runs", help="list tracked runs and write results/runs.parquet; compare or verify runs"
    )
    results_option(runs, RESULTS)
    runs.add_argument("--no-write", action="store_true", help="do not write results/runs.parquet")
    runs.set_defaults(func=_runs_list_command)
    sub = runs.add_subparsers(dest="runs_command")
    compare = sub.add_parser("compare", help="what differs between two runs (study names or run ids)")
    compare.add_argument("a", help="run A: a study name (its current run), a run id or a unique prefix")
    compare.add_argument("b", help="run B")
    compare.add_argument("--figure", help="also write a PNG of both runs' ST indices per metric and speed")
    compare.add_argument(
        "--dpi",
        type=_dpi,
        default=120,
        help="resolution of the figure, 50 to 600 [dots per inch] (default 120)",
    )
    results_option(compare, argparse.SUPPRESS)
    compare.set_defaults(func=_runs_compare_command)
    verify = sub.add_parser("verify", help="check a run's files against the sha256 in its manifest")
    verify.add_argument("run", help="a study name (its current run), a run id or a unique prefix")
    results_option(verify, argparse.SUPPRESS)
    verify.set_defaults(func=_runs_verify_command)
    export = sub.add_parser(
        "export-mlflow",
        help="log a finished run to MLflow from its manifest (e.g. after the tracking URI failed)",
        description="Log a finished run as an MLflow run in the experiment named after its study: "
        "params, metrics, tags and artifacts as the workflow logs them (qvm.runs.mlflow). A run "
        "logged before is not logged twice; its report.html is added if snakemake --report wrote "
        "it since. Needs the mlflow extra (pip install -e '.[mlflow]').",
    )
    export.add_argument("run", help="a study name (its current run), a run id or a unique prefix")
    export.add_argument(
        "--tracking-uri", default="", help="MLflow tracking URI (default: $MLFLOW_TRACKING_URI)"
    )
    results_option(export, argparse.SUPPRESS)
    export.set_defaults(func=_runs_export_mlflow_command)


def _warm_up_command(args) -> int:
    from qvm.solve.warm import warm  # numba: compiling is the point

    print(
        "qvm warm-up: compiling the solver's kernels with numba (once per installation) ...", file=sys.stderr
    )
    print(f"qvm warm-up: the solver's kernels are ready ({warm():.0f} s)", file=sys.stderr)
    return 0


def _add_warm_up_parser(subparsers) -> None:
    subparsers.add_parser(
        "warm-up",
        help="compile the solver's kernels into numba's cache once, ahead of the first simulation",
        description="Compile the solver's kernels (numba) for the paper's vehicle and its study: the exact "
        "kernel with every tyre model and its channels, and the RK4 kernel (qvm.solve.warm), into numba's "
        "on-disk cache, as `make` does after installing (python -m qvm.solve.warm). Run it once after "
        "pip install: the first qvm simulate, snakemake study or test then starts at once instead of "
        "compiling for about half a minute. A vehicle with nonlinear elements compiles its events "
        "kernel on its first use. The cache follows numba's rules: NUMBA_CACHE_DIR if set, else the "
        "package's __pycache__, else the user's cache folder.",
    ).set_defaults(func=_warm_up_command)


def _overrides(given) -> dict:
    """The ``--config KEY=VALUE`` overrides of ``qvm check``, parsed as Snakemake parses its own."""
    if not given:
        return {}
    if len(given) > 1:
        warn(
            "check",
            f"--config given {len(given)} times: Snakemake keeps only the last ({' '.join(given[-1])}), and "
            f"so does qvm check; the others are dropped: expected one --config with every KEY=VALUE",
        )
    from snakemake.cli import parse_config  # Snakemake's own parser of --config: import on use

    try:
        return parse_config(given[-1])
    except ValueError as exc:
        raise ValueError(
            f"--config {' '.join(given[-1])}: {exc}; expected KEY=VALUE, e.g. speeds_kmh=[20,40]"
        ) from None


def _check_command(args) -> int:
    from qvm.stages.checks import resolve  # the workflow's validation path (pandas for the guard)

    overrides = _overrides(args.overrides)
    sources = ConfigSources.read(args.config, overrides, as_given=True)
    config = sources.merged()
    vehicle = None
    if "vehicle" not in overrides and isinstance(config.get("vehicle"), str):
        vehicle = locate_vehicle(config, *args.config)  # from the config file's folder up, too
    road_files = (
        {} if "road" in overrides or "roads" in overrides else locate_road_files(config, *args.config)
    )
    resolve(config, sources, results_dir=args.results, vehicle=vehicle, road_files=road_files)
    shown = vehicle or config["vehicle"]
    print(f"# {sources}: valid; vehicle file {shown}")
    print(yaml.safe_dump(config, sort_keys=False), end="")
    return 0


def _add_check_parser(subparsers) -> None:
    check = subparsers.add_parser(
        "check",
        help="validate a study config and its vehicle file as the workflow does; print the resolved config",
        description="Validate a study as the workflow does before any job (qvm.stages.checks.resolve): "
        "the config's schema (qvm/schemas/config.schema.yaml), the cross-key rules, the vehicle file "
        "(qvm/schemas/vehicle.schema.yaml) and road profiles, unit slips (an error unless "
        "accept_implausible_units: true), and the guard of the study's earlier results. Prints the "
        "config with the schema's defaults filled in as YAML. Several files are layered as Snakemake "
        "layers the Snakefile's config/config.yaml and each --configfile, then the --config overrides: "
        "'qvm check config/config.yaml config/studies/passenger_car.yaml --config study=x "
        "speeds_kmh=[20,40]'. A relative 'vehicle' path is looked up in the working directory first and, "
        "if absent there, in the config file's folder and each of its parents. Exits 0 if valid, else "
        "prints the file (or --config), the key and the rule broken to stderr and exits 2.",
    )
    check.add_argument(
        "config",
        nargs="+",
        help="study config file(s) (YAML), merged in order, e.g. config/config.yaml config/studies/x.yaml",
    )
    check.add_argument(
        "--config",
        dest="overrides",
        nargs="+",
        action="append",
        metavar="KEY=VALUE",
        help="override keys as snakemake --config does, after the files, e.g. --config study=x "
        "'speeds_kmh=[20, 40]' simulation={dt: 0.0005}",
    )
    check.add_argument(
        "--results",
        default=RESULTS,
        help="the results folder whose <study>/run.json guards the study's vehicle (default: results)",
    )
    check.set_defaults(func=_check_command)


def _add_simulate_parser(subparsers, tires) -> None:
    sim = subparsers.add_parser("simulate", help="simulate one vehicle on one road and print its metrics")
    sim.add_argument("--vehicle", help="vehicle file (YAML); default: the paper's Table 1 vehicle")
    speeds = " ".join(f"{v:g}" for v in default_speeds())
    sim.add_argument("--speed", type=float, nargs="+", help=f"speed(s) [km/h]; default: {speeds}")
    sim.add_argument(
        "--out", help="Parquet file for the time series; '{speed}' in the name for several speeds"
    )
    group = sim.add_mutually_exclusive_group()
    group.add_argument(
        "--road",
        help="road profile CSV with header 'distance,height' [m], or a generated ISO 8608 road "
        "iso8608:<class letter A-H | G_d(n0) in m^3> (with --road-length and --seed); "
        "default: the paper's bumps",
    )
    group.add_argument(
        "--sine",
        type=float,
        nargs=2,
        metavar=("AMPLITUDE", "OMEGA"),
        help="sine road in time, z_r = AMPLITUDE sin(OMEGA t) [m, rad/s]",
    )
    roads.add_generated_road_arguments(sim)
    roads.add_profile_arguments(sim)
    # the defaults of a study config (qvm/schemas/config.schema.yaml): the paper's study
    dt, duration = (schemas.default("config", "simulation", key) for key in ("dt", "duration"))
    sim.add_argument("--dt", type=float, default=dt, help=f"time step [s] (default {dt:g})")
    sim.add_argument(
        "--duration",
        type=roads.duration,
        help=f"simulated time [s], or '{roads.END}': to the end of the road at each speed (road length / "
        f"speed, down to a whole step); default: {roads.END} on a profile CSV (the whole profile), "
        f"{duration:g} s on any other road",
    )
    ride.add_ride_measure_arguments(sim)
    sim.add_argument(
        "--method",
        default="auto",
        help="auto (default: exact for the linear model, events otherwise), exact, events, rk4, "
        "or a solve_ivp method such as DOP853",
    )
    sim.add_argument(
        "--tire",
        choices=tires,
        default=tires[0],  # the schema lists the paper's first
        help="tyre contact: linear (the paper; pulls when f_z < 0) or liftoff (pushes only)",
    )
    sim.add_argument(
        "--json",
        action="store_true",
        help="print the metrics as JSON: a list with one object per speed, keys speed_kmh and every "
        "metric; with the ride measures also settling_time [s] and " + ", ".join(RIDE_METRIC_UNITS) + "; "
        "and warnings: the warnings that apply to the run (a unit slip, a run that leaves the road), "
        "as printed on stderr",
    )
    sim.set_defaults(func=_simulate_command)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="qvm", description="Quarter-vehicle suspension simulation.")
    sub = parser.add_subparsers(dest="command", required=True)
    tires = schemas.load("config")["properties"]["tire_models"]["items"]["enum"]
    _add_simulate_parser(sub, tires)
    ride.add_ride_parser(sub, tires)
    ride.add_iri_parser(sub)
    optimize.add_optimize_parser(sub, tires)
    _add_check_parser(sub)
    _add_runs_parser(sub)  # qvm runs [compare A B | verify RUN | export-mlflow RUN]
    _add_warm_up_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    ISSUED.clear()  # the warnings of this command (--json lists them)
    with warnings.catch_warnings():
        # qvm's warnings (PlausibilityWarning) as one line on stderr, not with a source line
        warnings.filterwarnings("default", category=UserWarning)
        warnings.showwarning = lambda message, *_: warn(args.command, message)
        try:
            return args.func(args)
        except BrokenPipeError:  # the reader left (`qvm check ... | head`): not an error of ours
            # Python would still try to flush stdout at exit and complain: point it at devnull
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 0
        except (VehicleFileError, RoadError, ValueError, KeyError, OSError) as exc:
            print(f"qvm {args.command}: error: {exc}", file=sys.stderr)
            return 2


if __name__ == "__main__":
    sys.exit(main())
