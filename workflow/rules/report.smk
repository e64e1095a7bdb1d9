rule paper_figures:
    # the paper's figures (5-6, 8-11, 12-14) in one job: drawing them takes seconds, starting a
    # job that imports matplotlib about one CPU-second
    input:
        verification=f"{R}/verification/sine.parquet",
        speeds=expand(f"{R}/speeds/v{{speed}}.parquet", speed=SPEEDS),
        oat=f"{R}/oat/oat.parquet",
    output:
        fig05=report(
            figure("fig05"), caption="../report/fig05.rst", category="1 Verification"
        ),
        fig06=report(
            figure("fig06"), caption="../report/fig06.rst", category="1 Verification"
        ),
        fig08=report(
            figure("fig08"), caption="../report/fig08.rst", category="2 Speeds"
        ),
        fig09=report(
            figure("fig09"), caption="../report/fig09.rst", category="2 Speeds"
        ),
        fig10=report(
            figure("fig10"), caption="../report/fig10.rst", category="2 Speeds"
        ),
        fig11=report(
            figure("fig11"), caption="../report/fig11.rst", category="2 Speeds"
        ),
        tire_models=report(
            f"{R}/figures/speeds_tire_models.png",
            caption="../report/speeds_tire_models.rst",
            category="2 Speeds",
        ),
        fig12=report(
            figure("fig12"), caption="../report/fig12.rst", category="3 One at a time"
        ),
        fig13=report(
            figure("fig13"), caption="../report/fig13.rst", category="3 One at a time"
        ),
        fig14=report(
            figure("fig14"), caption="../report/fig14.rst", category="3 One at a time"
        ),
        # Figs 12-14 at the other speeds of oat.speed_kmh, speed by speed
        oat_more=[
            report(
                path, caption="../report/oat_speeds.rst", category="3 One at a time"
            )
            for path in oat_figures_more()
        ],
    log:
        f"{LOGS}/paper_figures.log",
    conda:
        "../envs/qvm.yaml"
    params:
        dpi=DPI,
        amplitude=config["verification"]["amplitude"],
        omega=config["verification"]["omega"],
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("parameters"),
        speeds=SPEEDS,
        oat_speeds=OAT_SPEEDS,
    script:
        f"{SCRIPTS}/paper_figures.py"


rule sobol_figures:
    input:
        indices=f"{R}/sobol/indices.parquet",
        s2=f"{R}/sobol/indices_s2.parquet",
        convergence=f"{R}/sobol/convergence.parquet",
        sobol_metrics=f"{R}/sobol/metrics.parquet",
        metrics=f"{R}/metrics.parquet",
    output:
        convergence=report(
            f"{R}/figures/sobol_convergence_{{tire}}.png",
            caption="../report/sobol_convergence.rst",
            category="4 Sobol",
        ),
        indices=report(
            f"{R}/figures/sobol_indices_{{tire}}.png",
            caption="../report/sobol_indices.rst",
            category="4 Sobol",
        ),
        s2=report(
            f"{R}/figures/sobol_s2_{{tire}}.png",
            caption="../report/sobol_s2.rst",
            category="4 Sobol",
        ),
        distributions=report(
            f"{R}/figures/distributions_{{tire}}.png",
            caption="../report/distributions.rst",
            category="4 Sobol",
        ),
    log:
        f"{LOGS}/sobol_figures_{{tire}}.log",
    priority: 10
    conda:
        "../envs/qvm.yaml"
    params:
        dpi=DPI,
        title=f"{STUDY}: Sobol indices, N = {config['sobol']['n_base']}",
        distributions_title=f"{STUDY}: output distributions",
        n_base=config["sobol"]["n_base"],
        metrics=config["sobol"]["metrics"],
    script:
        f"{SCRIPTS}/sobol_figures.py"


rule summary:
    # the report's text and tables in one job, the last of the study: each of them reads a few
    # small tables, in less time than a job takes to start
    input:
        vehicle=config["vehicle"],
        metrics=f"{R}/metrics.parquet",
        indices=f"{R}/sobol/indices.parquet",
        s2=f"{R}/sobol/indices_s2.parquet",
        sobol_metrics=f"{R}/sobol/metrics.parquet",
        samples=f"{R}/sobol/samples.parquet",
        convergence=f"{R}/sobol/convergence.parquet",
        distributions=f"{R}/sobol/distributions.parquet",
        # the time-resolved indices of each tyre model (sobol_series_indices), stacked here
        time=(
            each_tire(
                f"{R}/parts/sobol/series_indices/tire={{tire}}/indices_time.parquet"
            )
            if SERIES
            else []
        ),
        aggregated=(
            each_tire(
                f"{R}/parts/sobol/series_indices/tire={{tire}}/indices_aggregated.parquet"
            )
            if SERIES
            else []
        ),
        variance=(
            each_tire(
                f"{R}/parts/sobol/series_indices/tire={{tire}}/variance_time.parquet"
            )
            if SERIES
            else []
        ),
        moment_free=f"{R}/sobol/indices_moment_free.parquet" if MOMENT_FREE else [],
        morris=f"{R}/screening/morris.parquet" if MORRIS["trajectories"] else [],
        exceedance=f"{R}/sobol/exceedance.parquet" if EXCEEDANCE else [],
        exceedance_indices=f"{R}/sobol/indices_exceedance.parquet" if EXCEEDANCE else [],
        optimize=OPT_DECISIONS,  # its section of summary.md (qvm.report.optimize)
    output:
        summary=report(
            f"{R}/summary.md", caption="../report/summary.rst", category="0 Summary"
        ),
        html=report(
            f"{R}/tables/indices.html",
            caption="../report/indices.rst",
            category="4 Sobol",
        ),
        time=f"{R}/sobol/indices_time.parquet" if SERIES else [],
        aggregated=f"{R}/sobol/indices_aggregated.parquet" if SERIES else [],
        variance=f"{R}/sobol/variance_time.parquet" if SERIES else [],
    log:
        f"{LOGS}/summary.log",
    conda:
        "../envs/qvm.yaml"
    script:
        f"{SCRIPTS}/summary.py"


rule sobol_time_figures:
    input:
        # the tyre's own part: the figure need not wait for the tables of every tyre model
        time=f"{R}/parts/sobol/series_indices/tire={{tire}}/indices_time.parquet",
        variance=f"{R}/parts/sobol/series_indices/tire={{tire}}/variance_time.parquet",
    output:
        figure=report(
            f"{R}/figures/sobol_time_{{tire}}.png",
            caption="../report/sobol_time_indices.rst",
            category="4 Sobol",
        ),
    log:
        f"{LOGS}/sobol_time_figures_{{tire}}.log",
    conda:
        "../envs/qvm.yaml"
    params:
        dpi=DPI,
        road=config["road"],
        title=f"{STUDY}: first-order Sobol indices over time, N = {config['sobol']['n_base']}",
    script:
        f"{SCRIPTS}/sobol_time_figures.py"
