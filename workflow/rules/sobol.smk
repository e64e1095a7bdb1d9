rule sobol_samples:
    output:
        samples=f"{R}/sobol/samples.parquet",
    log:
        f"{LOGS}/sobol_samples.log",
    # the Sobol stage is the critical path: start it first, fill idle cores with the rest
    priority: 30
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("ranges"),
        sobol=config["sobol"],
    script:
        f"{SCRIPTS}/sobol_samples.py"


rule sobol_chunk:
    input:
        samples=f"{R}/sobol/samples.parquet",
    output:
        metrics=each_tire(
            f"{R}/parts/sobol/tire={{tire}}/speed_kmh={{speed}}/metrics-{{chunk}}.parquet"
        ),
        series=each_tire(
            f"{R}/sobol/timeseries/speed_kmh={{speed}}/tire={{tire}}/part-{{chunk}}.parquet"
        ),
    log:
        f"{LOGS}/sobol_chunk_v{{speed}}_{{chunk}}.log",
    benchmark:
        f"{BENCH}/sobol_chunk_v{{speed}}_{{chunk}}.tsv"
    # one job per (speed, chunk), every tyre model in it: one interpreter and numba start-up
    # for all of them
    priority: 20
    conda:
        "../envs/qvm.yaml"
    # the numba kernel runs as many threads as the job has: one each for two jobs side by side
    # on a laptop; the SLURM profile sets more (set-threads) and asks for as many CPUs
    threads: 1
    resources:
        mem_mb=sobol_chunk_mem_mb,
        runtime=sobol_chunk_runtime,
        cpus_per_task=lambda wildcards, threads: threads,
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("suspension"),
        speed=lambda w: float(w.speed),
        chunk=lambda w: int(w.chunk),
        chunk_size=config["sobol"]["chunk_size"],
        decimate=qvm.study.config.decimation(config),
        # sample, t and these (sobol.timeseries_channels)
        channels=qvm.study.resources.stored_channels(config["sobol"]),
        road=config["road"],
        simulation=config["simulation"],
        tires=TIRES,
    script:
        f"{SCRIPTS}/sobol_chunk.py"


rule sobol_indices:
    input:
        parts=expand(
            f"{R}/parts/sobol/tire={{tire}}/speed_kmh={{speed}}/metrics-{{chunk}}.parquet",
            tire=TIRES,
            speed=SPEEDS,
            chunk=CHUNKS,
        ),
    output:
        metrics=f"{R}/sobol/metrics.parquet",
        indices=f"{R}/sobol/indices.parquet",
        s2=f"{R}/sobol/indices_s2.parquet",
        convergence=f"{R}/sobol/convergence.parquet",
        distributions=f"{R}/sobol/distributions.parquet",
    log:
        f"{LOGS}/sobol_indices.log",
    benchmark:
        f"{BENCH}/sobol_indices.tsv"
    # gathers the chunks' metrics and analyses every tyre model and speed in one job: the
    # analysis of one takes ~0.1 s, starting a job over a second
    priority: 10
    conda:
        "../envs/qvm.yaml"
    resources:
        mem_mb=sobol_indices_mem_mb,
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("ranges"),
        sobol=config["sobol"],
        speeds=[float(speed) for speed in SPEEDS],
        tires=TIRES,
    script:
        f"{SCRIPTS}/sobol_indices.py"


rule sobol_series_indices:
    # one job per tyre model: the analysis is most of the study's work after the chunks (its
    # bootstrap, one BLAS thread), so the two run side by side; the summary job stacks them
    input:
        series=expand(
            f"{R}/sobol/timeseries/speed_kmh={{speed}}/tire={{{{tire}}}}/part-{{chunk}}.parquet",
            speed=SPEEDS,
            chunk=CHUNKS,
        ),
    output:
        time=f"{R}/parts/sobol/series_indices/tire={{tire}}/indices_time.parquet",
        aggregated=f"{R}/parts/sobol/series_indices/tire={{tire}}/indices_aggregated.parquet",
        variance=f"{R}/parts/sobol/series_indices/tire={{tire}}/variance_time.parquet",
    log:
        f"{LOGS}/sobol_series_indices_{{tire}}.log",
    benchmark:
        f"{BENCH}/sobol_series_indices_{{tire}}.tsv"
    # the critical path after the chunks: before the figures and tables of the scalar indices
    priority: 15
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("ranges"),
        sobol=config["sobol"],
        speeds=[float(speed) for speed in SPEEDS],
        tires=lambda w: [w.tire],
    script:
        f"{SCRIPTS}/sobol_series_indices.py"


rule sobol_moment_free:
    input:
        samples=f"{R}/sobol/samples.parquet",
        metrics=f"{R}/sobol/metrics.parquet",
    output:
        indices=f"{R}/sobol/indices_moment_free.parquet",
    log:
        f"{LOGS}/sobol_moment_free.log",
    benchmark:
        f"{BENCH}/sobol_moment_free.tsv"
    priority: 10
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("ranges"),
        sobol=config["sobol"],
        speeds=[float(speed) for speed in SPEEDS],
        tires=TIRES,
    script:
        f"{SCRIPTS}/sobol_moment_free.py"
