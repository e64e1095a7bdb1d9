"""``qvm optimize``: Pareto-optimal (and robust) suspension design (:mod:`qvm.optimize`).

Prints the feasible non-dominated designs sorted by the first objective, the knee and where the
vehicle's reference design stands against the front; ``--json`` prints one object (``objectives``,
``vary``, ``constraints``, ``route``, ``evaluations``, ``pareto``, and the decisions). Progress goes
to stderr. Every bad input is one line on stderr naming the flag, exit status 2.
"""

from __future__ import annotations

import json
import sys

from qvm.cli import roads
from qvm.cli.common import check_speeds, format_table
from qvm.measures.columns import ALL_METRIC_UNITS
from qvm.optimize.problem import (
    AGGREGATES,
    DEFAULT_DT,
    DEFAULT_ROBUST_SAMPLES,
    ROUTES,
    DesignProblem,
    parse_bounds,
    parse_constraint,
)
from qvm.road import paper_road
from qvm.vehicle.parameters import LAJQI2012, PARAMETER_NAMES, PARAMETER_UNITS, load_vehicle

__all__ = ["add_optimize_parser", "problem_from_args", "result_object"]

DEFAULT_POPULATION = 40  # qvm.optimize.algorithms.DEFAULT_POPULATION (not imported: pymoo on use)
DEFAULT_GENERATIONS = 60


def _road(args):
    if args.road is None:
        roads._refuse_flags(args, roads.SPECTRUM_FLAGS, "a generated road (--road iso8608:...)")
        roads._refuse_flags(args, (("allow_offset", "--allow-offset"),), "a profile CSV (--road PROFILE.csv)")
        return paper_road()
    if roads.is_generated(args.road):
        roads._refuse_flags(args, (("allow_offset", "--allow-offset"),), "a profile CSV (--road PROFILE.csv)")
        return roads.spectrum_from_args(args)
    roads._refuse_flags(args, roads.SPECTRUM_FLAGS, "a generated road (--road iso8608:...)")
    return roads.profile_from_args(args, "optimize")


def problem_from_args(args) -> DesignProblem:
    """The design problem of the command line, every input checked."""
    spec = LAJQI2012 if args.vehicle is None else load_vehicle(args.vehicle)
    bounds = dict(parse_bounds(text) for text in args.bounds or ())
    return DesignProblem(
        spec=spec,
        vary=tuple(args.vary),
        objectives=tuple(args.objectives),
        road=_road(args),
        speeds_kmh=tuple(check_speeds(args.speed)),
        bounds=bounds,
        constraints=tuple(parse_constraint(text) for text in args.constraint or ()),
        tire=args.tire,
        aggregate=args.aggregate,
        route=args.route,
        robust=args.robust,
        robust_samples=args.robust_samples,
        seed=args.seed,
        dt=args.dt,
        duration=args.duration,
    )


def result_object(result, decision) -> dict:
    """The ``--json`` object of a result and its decisions."""
    p = result.problem
    history = result.history
    final_hv = float(history["hypervolume"].iloc[-1]) if len(history) else float("nan")
    return {
        "objectives": list(p.objectives),
        "vary": list(p.vary),
        "constraints": [c.text for c in p.constraints],
        "route": p.route,
        "evaluations": result.evaluations,
        "pareto": result.records(),
        "road": p.describe_road(),
        "speeds_kmh": list(p.speeds_kmh),
        "aggregate": p.aggregate,
        "tire": p.tire,
        "robust": p.robust,
        "seed": result.seed,
        "population": result.population,
        "generations": result.generations,
        "hypervolume": None if final_hv != final_hv else final_hv,
        "knee": None if decision.knee is None else result.records()[decision.knee],
        "knee_method": decision.knee_method,
        "reference": decision.reference | {"dominated": decision.placement.dominated},
        "verdict": decision.verdict,
    }


def _units(problem) -> dict:
    units = {name: PARAMETER_UNITS[name] for name in problem.vary}
    units |= {name: ALL_METRIC_UNITS[name] for name in problem.metrics}
    units |= {c.text: "1" for c in problem.reliability}
    return units


def _optimize_command(args) -> int:
    problem = problem_from_args(args)
    from qvm.optimize.algorithms import (  # pandas, pymoo: not for qvm --help
        check_sizes,
        run_optimization,
    )  # pymoo (and numba on the time domain) on use
    from qvm.optimize.decisions import decide  # pandas, pymoo: not for qvm --help

    check_sizes(args.population, args.generations, args.seed)

    def progress(line):
        print(f"qvm optimize: {line}", file=sys.stderr)

    progress(
        f"{problem.route} route, {len(problem.vary)} variable(s), {len(problem.objectives)} objective(s), "
        f"{len(problem.speeds_kmh)} speed(s), {args.population} x {args.generations} evaluations"
    )
    result = run_optimization(
        problem, population=args.population, generations=args.generations, seed=args.seed, progress=progress
    )
    decision = decide(result)
    progress(f"{result.evaluations} evaluations in {result.seconds:.3g} s; {len(result.X)} front design(s)")
    if args.out:
        from qvm.store import write_table  # pyarrow: only when --out asks for a table

        write_table(
            result.front_frame(),
            args.out,
            units=_units(problem),
            metadata={"route": problem.route, "verdict": decision.verdict},
        )
        progress(f"wrote {args.out}")
    if args.json:
        print(json.dumps(result_object(result, decision)))
        return 0
    print(
        f"{problem.spec.name}; {problem.describe_road()}; {problem.aggregate} over "
        f"{', '.join(f'{v:g}' for v in problem.speeds_kmh)} km/h, {problem.tire} tyre; {problem.route} route"
    )
    rows = [{"design": i, **row} for i, row in enumerate(result.records())]
    print(format_table(rows, _units(problem), first="design", first_label="design"))
    if decision.knee is not None:
        print(f"knee ({decision.knee_method}): design {decision.knee}")
    print(decision.verdict)
    return 0


def add_optimize_parser(subparsers, tires) -> None:
    """Register ``qvm optimize``; ``tires`` are the tyre models of the config schema."""
    opt = subparsers.add_parser(
        "optimize",
        help="Pareto-optimal (and robust) design of the suspension: NSGA-II over chosen parameters",
        description="Minimise one to three metrics over chosen parameters (the others at the vehicle's "
        "reference values), under upper bounds on metrics, at the worst case over the speeds: NSGA-II "
        "(pymoo) for two or three objectives, differential evolution for one, seeded. The spectral route "
        "(exact) serves the linear model on an ISO 8608 road for the stationary metrics; anything else "
        "runs in the time domain through the batched solver (one generated road for every candidate). "
        "Prints the feasible non-dominated designs sorted by the first objective, the knee and where the "
        "vehicle's reference design stands (docs/guide/optimisation.md).",
    )
    opt.add_argument("--vehicle", help="vehicle file (YAML); default: the paper's Table 1 vehicle")
    opt.add_argument(
        "--road",
        help="iso8608:<class letter A-H | G_d(n0) in m^3>, or a profile CSV 'distance,height' [m]; "
        "default: the paper's bumps",
    )
    opt.add_argument("--speed", type=float, nargs="+", required=True, help="speed(s) [km/h]")
    opt.add_argument("--tire", choices=tires, default=tires[0], help="tyre contact: linear or liftoff")
    opt.add_argument(
        "--objectives",
        nargs="+",
        required=True,
        metavar="M",
        help=f"1 to 3 metrics to minimise: {', '.join(ALL_METRIC_UNITS)}",
    )
    opt.add_argument(
        "--vary",
        nargs="+",
        required=True,
        metavar="P",
        help=f"design variables: {', '.join(PARAMETER_NAMES)}",
    )
    opt.add_argument(
        "--bounds",
        nargs="+",
        metavar="P=LO:HI",
        help="bounds of design variables [SI units]; default the vehicle file's ranges",
    )
    opt.add_argument(
        "--constraint",
        action="append",
        metavar="'M<=X'",
        help="upper bound on a metric in its SI unit, e.g. 'rms_travel<=0.01' (repeatable); with --robust "
        "also 'P(M>X)<=p'",
    )
    opt.add_argument(
        "--population",
        type=roads.integer,
        default=DEFAULT_POPULATION,
        help=f"population size (default {DEFAULT_POPULATION})",
    )
    opt.add_argument(
        "--generations",
        type=roads.integer,
        default=DEFAULT_GENERATIONS,
        help=f"generations (default {DEFAULT_GENERATIONS})",
    )
    opt.add_argument(
        "--seed",
        type=roads.integer,
        default=1,
        help="seed of the optimiser, tolerance sample and generated road (default 1)",
    )
    opt.add_argument(
        "--robust",
        type=float,
        metavar="K",
        help="robust design: each metric as mean + K std over the vehicle file's distributions taken as "
        "tolerances around each candidate",
    )
    opt.add_argument(
        "--robust-samples",
        type=roads.integer,
        default=DEFAULT_ROBUST_SAMPLES,
        help=f"size of the fixed tolerance sample (default {DEFAULT_ROBUST_SAMPLES})",
    )
    opt.add_argument(
        "--aggregate",
        choices=AGGREGATES,
        default="worst",
        help="over the speeds: worst case (default) or mean",
    )
    opt.add_argument(
        "--route",
        choices=("auto", *ROUTES),
        default="auto",
        help="evaluation route (default auto: spectral where exact)",
    )
    opt.add_argument(
        "--dt", type=float, default=DEFAULT_DT, help=f"time-domain step [s] (default {DEFAULT_DT:g})"
    )
    opt.add_argument(
        "--duration",
        type=float,
        help="time-domain run [s]; default 12 on bumps, the road's end on a profile, settling + 60 on iso8608",
    )
    roads.add_generated_road_arguments(opt, realisation=False)
    opt.add_argument(
        "--allow-offset", action="store_true", help="accept a profile CSV that does not start at 0 m"
    )
    opt.add_argument(
        "--out", metavar="FRONT.parquet", help="write the front to Parquet (units in the schema)"
    )
    opt.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: objectives, vary, constraints, route, evaluations, pareto (and the knee, "
        "reference and verdict)",
    )

    def error(message):  # argparse's usage + message, as one line like every other refusal
        print(f"qvm optimize: error: {message}", file=sys.stderr)
        sys.exit(2)

    opt.error = error
    opt.set_defaults(func=_optimize_command)
