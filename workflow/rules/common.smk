# Shared settings and helpers. Paths: results/<study>/<stage>/..., logs/<study>/<rule>...,
# results/<study>/benchmarks/<rule>.tsv (snakemake benchmark:); parts under results/<study>/parts/.
import sys
from pathlib import Path

from snakemake.utils import min_version

import qvm.schemas
import qvm.stages.checks
import qvm.study.config
import qvm.study.layout
import qvm.study.resources
import qvm.study.sources
import qvm.vehicle.parameters

min_version("9.0")


# The layers Snakemake merged into `config`, lowest first (qvm.study.sources): the Snakefile's
# configfile, each --configfile, the --config overrides. No public interface in Snakemake 9.x
# says which is which; these reads, pinned by tests/test_config_overrides.py, stay here:
#   workflow.configfiles                 every config file read: the --configfile ones, then the Snakefile's
#   workflow.overwrite_configfiles       the --configfile ones
#   workflow.config_settings.config      the --config overrides, values as Snakemake parsed them
#   workflow.config_settings.replace_workflow_config   --replace-workflow-config dropped the Snakefile's
def config_sources():
    settings = workflow.config_settings
    given = list(workflow.overwrite_configfiles)
    own = [] if settings.replace_workflow_config else workflow.configfiles[len(given) :]
    return qvm.study.sources.ConfigSources.read([*own, *given], settings.config)


# validated once, against qvm/schemas/config.schema.yaml (package data), filling its defaults:
# qvm's validator rather than snakemake.utils.validate, as its message names the layer and the
# key a value came from and it refuses NaN; then the cross-key rules, the vehicle file and the
# study's existing results. A refusal is printed as its message alone and exits 2: an exception
# raised here would be printed with this file's name and line, and a traceback, as if the
# workflow were at fault.
# a second --configfile (or --config) replaces the first in Snakemake's parser: say so
for _line in qvm.study.sources.repeated_flags(sys.argv):
    print(f"Config warning: {_line}", file=sys.stderr)
try:
    qvm.stages.checks.resolve(config, config_sources())
except qvm.study.config.ConfigError as exc:
    print(f"Config error: {exc}", file=sys.stderr)
    sys.exit(2)

STUDY = config["study"]
R = f"results/{STUDY}"
LOGS = f"logs/{STUDY}"
BENCH = f"{R}/benchmarks"
SPEEDS = [qvm.study.layout.speed_label(v) for v in config["speeds_kmh"]]
TIRES = config["tire_models"]
OAT_SPEEDS = qvm.study.layout.oat_speeds(config["oat"])


def each_tire(pattern):
    """``pattern`` once per tyre model of the study: {tire} filled in, other wildcards kept."""
    return [pattern.replace("{tire}", tire) for tire in TIRES]


MOMENT_FREE = config["sobol"]["moment_free"]
# stored Sobol series, and their time-resolved indices: none with sobol.timeseries_rate_hz 0
SERIES = qvm.study.config.decimation(config) > 0
# a grouped vehicle file has a smaller design: N (2G + 2) runs for G groups
N_CHUNKS = qvm.study.resources.chunk_count(
    config["sobol"], qvm.study.resources.design_factors(config)
)
CHUNKS = [f"{i:04d}" for i in range(N_CHUNKS)]
DPI = config["figures"]["dpi"]
SCRIPTS = "../scripts"

# The parts of the vehicle file each stage uses, passed as params so that Snakemake reruns a
# stage when its part changes and only then (an input file would rerun every stage).
VEHICLE_DATA = qvm.schemas.read_yaml_file(config["vehicle"], "vehicle file")


def vehicle_part(*keys):
    part = {key: VEHICLE_DATA.get(key) for key in keys}
    if "suspension" in keys and (VEHICLE_DATA.get("suspension") or {}).get("damper"):
        part["c_d"] = VEHICLE_DATA["parameters"][
            "c_d"
        ]  # the damper curve belongs to this c_d
    return part


PAPER_FIGURES = {
    "fig05": "fig05_displacements",
    "fig06": "fig06_velocities",
    "fig08": "fig08_road",
    "fig09": "fig09_body_acceleration",
    "fig10": "fig10_tire_force",
    "fig11": "fig11_suspension_travel",
    "fig12": "fig12_oat_body_acceleration",
    "fig13": "fig13_oat_tire_force",
    "fig14": "fig14_oat_suspension_travel",
}


wildcard_constraints:
    speed=r"[0-9]+(\.[0-9]+)?",
    chunk=r"[0-9]{4}",
    tire=r"linear|liftoff",


def figure(key):
    return f"{R}/figures/{PAPER_FIGURES[key]}.png"


OAT_KEYS = ("fig12", "fig13", "fig14")


def oat_figures_more():
    """Figs 12-14 at each oat.speed_kmh after the first (the first keeps the paper's names)."""
    return [
        f"{R}/figures/{qvm.study.layout.oat_figure_name(PAPER_FIGURES[key], speed, OAT_SPEEDS)}.png"
        for speed in OAT_SPEEDS[1:]
        for key in OAT_KEYS
    ]


def all_outputs():
    return [
        f"{R}/verification/sine.parquet",
        expand(f"{R}/speeds/v{{speed}}.parquet", speed=SPEEDS),
        f"{R}/oat/oat.parquet",
        f"{R}/metrics.parquet",
        f"{R}/sobol/samples.parquet",
        f"{R}/sobol/metrics.parquet",
        f"{R}/sobol/indices.parquet",
        f"{R}/sobol/indices_s2.parquet",
        expand(
            f"{R}/sobol/timeseries/speed_kmh={{speed}}/tire={{tire}}/part-{{chunk}}.parquet",
            speed=SPEEDS,
            tire=TIRES,
            chunk=CHUNKS,
        ),
        [figure(key) for key in PAPER_FIGURES],
        oat_figures_more(),
        f"{R}/figures/speeds_tire_models.png",
        expand(f"{R}/figures/sobol_indices_{{tire}}.png", tire=TIRES),
        expand(f"{R}/figures/sobol_s2_{{tire}}.png", tire=TIRES),
        expand(f"{R}/figures/sobol_convergence_{{tire}}.png", tire=TIRES),
        f"{R}/sobol/convergence.parquet",
        # delta and PAWN only when asked for (sobol.moment_free): their cost is a multiple of the study's
        [f"{R}/sobol/indices_moment_free.parquet"] if MOMENT_FREE else [],
        # time-resolved indices need stored series: none with sobol.timeseries_rate_hz 0
        (
            [
                f"{R}/sobol/indices_time.parquet",
                f"{R}/sobol/indices_aggregated.parquet",
                f"{R}/sobol/variance_time.parquet",
                expand(f"{R}/figures/sobol_time_{{tire}}.png", tire=TIRES),
            ]
            if SERIES
            else []
        ),
        f"{R}/summary.md",
        f"{R}/tables/indices.html",
        # Morris screening and exceedance indices, when asked for (workflow/rules/screening.smk)
        SCREENING_OUTPUTS,
    ]


# Cluster resources of sobol_chunk (workflow/profiles/slurm; docs/guide/scaling.md): the
# memory and run time model of a chunk job and its calibration are in qvm.study.resources.


def sobol_chunk_mem_mb(wildcards, attempt):
    return qvm.study.resources.sobol_chunk_resources(config, attempt)["mem_mb"]


def sobol_chunk_runtime(wildcards, attempt):
    return qvm.study.resources.sobol_chunk_resources(config, attempt)["runtime"]


# sobol_indices holds every run's metrics: its memory grows with N (qvm.study.resources.sobol_indices_peak_mb)
def sobol_indices_mem_mb(wildcards, attempt):
    peak = qvm.study.resources.sobol_indices_peak_mb(config)
    return qvm.study.resources.job_request(peak, 0, attempt)["mem_mb"]
