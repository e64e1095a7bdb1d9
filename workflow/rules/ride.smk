# The ride stage (config key `ride`, qvm.stages.ride and qvm.report.ride): the vehicle on ISO 8608
# random roads. Outputs under results/<study>/ride/ and figures/ride_*.png; RIDE_OUTPUTS is
# empty when ride.classes is (the default), so the bump study's DAG is unchanged.
import qvm.study.ride

RIDE = config["ride"]
RR = f"{R}/ride"
RIDE_SPEEDS = [qvm.study.layout.speed_label(v) for v in RIDE["speeds_kmh"]]
RIDE_FIGURES = ("road_psd", "transmissibility", "comfort", "sobol")

# the ride key's cross-key rules are checked with the others (qvm.study.config.check_study, common.smk)


# the keys of `ride` each rule uses, passed as params so that only their change reruns it
RIDE_SPECTRAL = {
    key: RIDE[key] for key in ("classes", "speeds_kmh", "band", "waviness")
}
RIDE_DESIGN = {"n_base": RIDE["n_base"]}
RIDE_CASES = {key: RIDE[key] for key in ("classes", "band", "waviness")}
RIDE_ANALYSIS = {
    key: RIDE[key]
    for key in ("classes", "metrics", "n_base", "time_domain", "sobol_time_domain")
}
# the lift-off tyre's time-domain Sobol runs (ride.sobol_time_domain): one job per (speed,
# chunk), every class and tyre model in it, as the bump study's sobol_chunk
RIDE_CHUNK_KEYS = (
    "classes",
    "band",
    "waviness",
    "n_base",
    "time_domain",
    "sobol_time_domain",
)
RIDE_CHUNK = {key: RIDE[key] for key in RIDE_CHUNK_KEYS}
RIDE_CHUNKS = [f"{i:04d}" for i in range(qvm.study.ride.ride_sobol_chunk_count(RIDE))]
RIDE_CHUNK_PARTS = expand(
    f"{R}/parts/ride/time_domain/metrics_v{{speed}}_{{chunk}}.parquet",
    speed=RIDE_SPEEDS,
    chunk=RIDE_CHUNKS,
)
RIDE_FIGURE_PATHS = {name: f"{R}/figures/ride_{name}.png" for name in RIDE_FIGURES}
# what rule all asks for: nothing without classes
RIDE_OUTPUTS = (
    [
        *[
            f"{RR}/{name}.parquet"
            for name in (
                "reference",
                "oat",
                "samples",
                "metrics",
                "metrics_time_domain",
                "indices",
                "time_domain",
            )
        ],
        f"{RR}/summary.md",
        *RIDE_FIGURE_PATHS.values(),
    ]
    if RIDE["classes"]
    else []
)


rule ride_reference:
    output:
        reference=f"{RR}/reference.parquet",
    log:
        f"{LOGS}/ride_reference.log",
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("parameters"),
        ride=RIDE_SPECTRAL,
    script:
        f"{SCRIPTS}/ride_reference.py"


rule ride_oat:
    output:
        oat=f"{RR}/oat.parquet",
    log:
        f"{LOGS}/ride_oat.log",
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("parameters", "ranges"),
        ride=RIDE_SPECTRAL,
    script:
        f"{SCRIPTS}/ride_oat.py"


rule ride_samples:
    output:
        samples=f"{RR}/samples.parquet",
    log:
        f"{LOGS}/ride_samples.log",
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("ranges"),
        ride=RIDE_DESIGN,
        sobol={"seed": config["sobol"]["seed"]},
    script:
        f"{SCRIPTS}/ride_samples.py"


rule ride_sobol_speed:
    input:
        samples=f"{RR}/samples.parquet",
    output:
        metrics=f"{R}/parts/ride/metrics_v{{speed}}.parquet",
    log:
        f"{LOGS}/ride_sobol_v{{speed}}.log",
    benchmark:
        f"{BENCH}/ride_sobol_v{{speed}}.tsv"
    # one job per speed, every class in it: one batched quadrature per class
    conda:
        "../envs/qvm.yaml"
    params:
        ride=RIDE_CASES,
        speed=lambda w: float(w.speed),
    script:
        f"{SCRIPTS}/ride_sobol_speed.py"


rule ride_sobol_chunk:
    input:
        samples=f"{RR}/samples.parquet",
    output:
        metrics=f"{R}/parts/ride/time_domain/metrics_v{{speed}}_{{chunk}}.parquet",
    log:
        f"{LOGS}/ride_sobol_chunk_v{{speed}}_{{chunk}}.log",
    benchmark:
        f"{BENCH}/ride_sobol_chunk_v{{speed}}_{{chunk}}.tsv"
    # the ride stage's critical path, as the bump study's chunks
    priority: 20
    conda:
        "../envs/qvm.yaml"
    # one kernel thread per job, two jobs side by side on a laptop (see sobol_chunk)
    threads: 1
    resources:
        # the bump study's memory and run time model (qvm.study.resources) for a metrics-only job
        mem_mb=lambda w, attempt: qvm.study.resources.ride_sobol_chunk_resources(
            config, attempt
        )["mem_mb"],
        runtime=lambda w, attempt: qvm.study.resources.ride_sobol_chunk_resources(
            config, attempt
        )["runtime"],
        cpus_per_task=lambda wildcards, threads: threads,
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("suspension"),
        ride=RIDE_CHUNK,
        simulation={"dt": config["simulation"]["dt"]},
        speed=lambda w: float(w.speed),
        chunk=lambda w: int(w.chunk),
    script:
        f"{SCRIPTS}/ride_sobol_chunk.py"


rule ride_indices:
    input:
        parts=expand(f"{R}/parts/ride/metrics_v{{speed}}.parquet", speed=RIDE_SPEEDS),
        time_domain_parts=RIDE_CHUNK_PARTS,
    output:
        metrics=f"{RR}/metrics.parquet",
        time_domain_metrics=f"{RR}/metrics_time_domain.parquet",
        indices=f"{RR}/indices.parquet",
    log:
        f"{LOGS}/ride_indices.log",
    benchmark:
        f"{BENCH}/ride_indices.tsv"
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("ranges"),
        ride=RIDE_ANALYSIS,
        sobol={
            key: config["sobol"][key]
            for key in ("bootstrap", "bootstrap_seed", "confidence")
        },
    script:
        f"{SCRIPTS}/ride_indices.py"


rule ride_time_domain:
    output:
        time_domain=f"{RR}/time_domain.parquet",
    log:
        f"{LOGS}/ride_time_domain.log",
    benchmark:
        f"{BENCH}/ride_time_domain.tsv"
    # the ride stage's longest job: start it with the bump study's Sobol chunks
    priority: 20
    conda:
        "../envs/qvm.yaml"
    threads: 1
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("parameters", "suspension"),
        ride=RIDE,
        simulation=config["simulation"],
    script:
        f"{SCRIPTS}/ride_time_domain.py"


rule ride_figures:
    input:
        reference=f"{RR}/reference.parquet",
        time_domain=f"{RR}/time_domain.parquet",
        indices=f"{RR}/indices.parquet",
        time_domain_metrics=f"{RR}/metrics_time_domain.parquet",
    output:
        road_psd=report(
            RIDE_FIGURE_PATHS["road_psd"],
            caption="../report/ride_road_psd.rst",
            category="5 Ride",
        ),
        transmissibility=report(
            RIDE_FIGURE_PATHS["transmissibility"],
            caption="../report/ride_transmissibility.rst",
            category="5 Ride",
        ),
        comfort=report(
            RIDE_FIGURE_PATHS["comfort"],
            caption="../report/ride_comfort.rst",
            category="5 Ride",
        ),
        sobol=report(
            RIDE_FIGURE_PATHS["sobol"],
            caption="../report/ride_sobol.rst",
            category="5 Ride",
        ),
    log:
        f"{LOGS}/ride_figures.log",
    benchmark:
        f"{BENCH}/ride_figures.tsv"
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("parameters"),
        ride=RIDE,
        dpi=DPI,
    script:
        f"{SCRIPTS}/ride_figures.py"


rule ride_summary:
    input:
        reference=f"{RR}/reference.parquet",
        oat=f"{RR}/oat.parquet",
        indices=f"{RR}/indices.parquet",
        time_domain=f"{RR}/time_domain.parquet",
        bump_indices=f"{R}/sobol/indices.parquet",
        metrics=f"{RR}/metrics.parquet",
        time_domain_metrics=f"{RR}/metrics_time_domain.parquet",
    output:
        summary=report(
            f"{RR}/summary.md", caption="../report/ride_summary.rst", category="5 Ride"
        ),
    log:
        f"{LOGS}/ride_summary.log",
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("parameters"),
        ride=RIDE,
        dt=config["simulation"]["dt"],
    script:
        f"{SCRIPTS}/ride_summary.py"
