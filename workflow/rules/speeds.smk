rule speed:
    # every speed in one job: a speed takes a tenth of a second, starting a job over a second
    output:
        series=expand(f"{R}/speeds/v{{speed}}.parquet", speed=SPEEDS),
        metrics=expand(f"{R}/parts/metrics/speeds_v{{speed}}.parquet", speed=SPEEDS),
    log:
        f"{LOGS}/speeds.log",
    benchmark:
        f"{BENCH}/speeds.tsv"
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("parameters", "suspension"),
        speeds=[float(speed) for speed in SPEEDS],
        road=config["road"],
        simulation=config["simulation"],
        tire_models=TIRES,
    script:
        f"{SCRIPTS}/speed.py"
