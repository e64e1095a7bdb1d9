# Shared settings and helpers. Paths: results/<study>/<stage>/..., logs/<study>/<rule>...,
# results/<study>/benchmarks/<rule>.tsv (snakemake benchmark:); parts under results/<study>/parts/.
from pathlib import Path

from snakemake.utils import min_version, validate

import qvm.config
import qvm.parameters
import qvm.sensitivity
import qvm.study

min_version("9.0")


CONFIG_FILES = ", ".join(map(str, workflow.configfiles)) or "config"
# the same schema twice: qvm's check names the config file and key in its message, then
# snakemake's validate as the workflow template does; defaults are filled by the first
qvm.config.validate_schema(config, where=CONFIG_FILES)
validate(config, "../schemas/config.schema.yaml")
qvm.config.check_study(config, where=CONFIG_FILES)

STUDY = config["study"]
R = f"results/{STUDY}"
LOGS = f"logs/{STUDY}"
BENCH = f"{R}/benchmarks"
SPEEDS = [qvm.study.speed_label(v) for v in config["speeds_kmh"]]
TIRES = config["tire_models"]
OAT_SPEED = config["oat"]["speed_kmh"]


def each_tire(pattern):
    """``pattern`` once per tyre model of the study: {tire} filled in, other wildcards kept."""
    return [pattern.replace("{tire}", tire) for tire in TIRES]


N_CHUNKS = qvm.study.chunk_count(config["sobol"])
CHUNKS = [f"{i:04d}" for i in range(N_CHUNKS)]
DPI = config["figures"]["dpi"]
SCRIPTS = "../scripts"

# The parts of the vehicle file each stage uses, passed as params so that Snakemake reruns a
# stage when its part changes and only then (an input file would rerun every stage).
VEHICLE_DATA = qvm.parameters.read_yaml(Path(config["vehicle"]).read_text())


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
        f"{R}/figures/speeds_tire_models.png",
        expand(f"{R}/figures/sobol_indices_{{tire}}.png", tire=TIRES),
        expand(f"{R}/figures/sobol_s2_{{tire}}.png", tire=TIRES),
        expand(f"{R}/figures/sobol_convergence_{{tire}}.png", tire=TIRES),
        f"{R}/sobol/convergence.parquet",
        f"{R}/summary.md",
        f"{R}/tables/indices.html",
    ]


# Cluster resources of sobol_chunk (workflow/profiles/slurm; README "Scaling out"). A chunk job
# holds its interpreter and libraries (~270 MB) plus the decimated time series of one batch of
# its samples (qvm.study.series_batch_runs, ~96 MB of them whatever the chunk size), ~210 bytes
# per (sample, stored time point) at the peak while they are converted and written (float64
# states, float32 copies, Arrow buffers); its run time is tyre models * chunk_size * steps run-steps
# of the numba kernel (19 ns each on 2 threads for the linear tyre, 51 ns with lift-off, 145 ns
# for a nonlinear suspension's events method, on this shared machine) plus start-up and, on a
# fresh checkout, the JIT compilation (~1 min). Calibrated on the true peak RSS and wall time of
# sobol_chunk jobs (benchmarks/slurm/calibrate_chunk_memory.py) and asked for with margin (1.5x
# the memory, 10x the slowest kernel's time + 2 min, at least 10 min), doubled on a retry.
import math

SOBOL_CHUNK_BASE_MB = 270  # interpreter, numpy/numba/pandas/pyarrow, samples, metrics
SOBOL_CHUNK_MB_PER_SAMPLE = 0.001  # per-run arrays of the solver and the metrics
SOBOL_CHUNK_MB_PER_POINT = 210e-6  # per (sample, stored time point)
# [s] per run and time step on 2 threads, any integration path
SOBOL_CHUNK_SECONDS_PER_STEP = 3e-7


def sobol_chunk_resources(config, attempt=1):
    """mem_mb [MB] and runtime [min] of one sobol_chunk job of this study."""
    sobol = config["sobol"]
    samples = qvm.sensitivity.n_sobol_samples(
        sobol["n_base"], len(qvm.parameters.PARAMETER_NAMES), sobol["second_order"]
    )
    chunk = min(
        sobol["chunk_size"], samples
    )  # the largest chunk holds at most every sample
    steps = round(config["simulation"]["duration"] / config["simulation"]["dt"])
    decimate = qvm.config.decimation(config)
    # the job simulates and writes its series a batch of runs at a time (qvm.study)
    per_run = qvm.study.stored_points(config["simulation"], decimate)
    points = (
        min(chunk, qvm.study.series_batch_runs(per_run)) * per_run if per_run else 0
    )
    peak_mb = (
        SOBOL_CHUNK_BASE_MB
        + SOBOL_CHUNK_MB_PER_SAMPLE * chunk
        + SOBOL_CHUNK_MB_PER_POINT * points
    )
    seconds = len(config["tire_models"]) * chunk * steps * SOBOL_CHUNK_SECONDS_PER_STEP
    return {
        "mem_mb": 256 * math.ceil(1.5 * peak_mb / 256) * attempt,
        "runtime": max(10, math.ceil(2 + 10 * seconds / 60)) * attempt,
    }


def sobol_chunk_mem_mb(wildcards, attempt):
    return sobol_chunk_resources(config, attempt)["mem_mb"]


def sobol_chunk_runtime(wildcards, attempt):
    return sobol_chunk_resources(config, attempt)["runtime"]
