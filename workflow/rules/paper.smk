# The paper's stages, verification (Figs 5-6), speeds (Figs 8-11) and one at a time (Figs 12-14),
# in one job: their runs take a fraction of a second together (bench_solver.py), starting a job
# that simulates about 1.5 CPU-seconds (an interpreter, qvm's imports, numba loading the
# kernels; bench_study.py prints it). The per-stage metric parts and their gathered table are
# written as before; any edit of the vehicle file reruns the job.
rule paper:
    input:
        vehicle=config["vehicle"],
    output:
        verification=f"{R}/verification/sine.parquet",
        speeds=expand(f"{R}/speeds/v{{speed}}.parquet", speed=SPEEDS),
        oat=f"{R}/oat/oat.parquet",
        parts=[
            f"{R}/parts/metrics/verification.parquet",
            *expand(f"{R}/parts/metrics/speeds_v{{speed}}.parquet", speed=SPEEDS),
            f"{R}/parts/metrics/oat.parquet",
        ],
        metrics=f"{R}/metrics.parquet",
    log:
        f"{LOGS}/paper.log",
    benchmark:
        f"{BENCH}/paper.tsv"
    conda:
        "../envs/qvm.yaml"
    params:
        verification=config["verification"],
        speeds=[float(speed) for speed in SPEEDS],
        oat_speeds=OAT_SPEEDS,
        road=config["road"],
        simulation=config["simulation"],
        tire_models=TIRES,
    script:
        f"{SCRIPTS}/paper.py"
