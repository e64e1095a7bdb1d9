# Screening (Morris elementary effects, its own design) and the Sobol indices of exceedance
# indicators (on the Sobol design): qvm.sensitivity.morris, qvm.sensitivity.exceedance.
# Both off by default (screening.morris.trajectories 0, sobol.exceedance empty).
MORRIS = config["screening"]["morris"]
EXCEEDANCE = config["sobol"]["exceedance"]
SCREENING_OUTPUTS = [
    *(
        [
            f"{R}/screening/morris.parquet",
            expand(f"{R}/figures/morris_{{tire}}.png", tire=TIRES),
        ]
        if MORRIS["trajectories"]
        else []
    ),
    *(
        [f"{R}/sobol/indices_exceedance.parquet", f"{R}/sobol/exceedance.parquet"]
        if EXCEEDANCE
        else []
    ),
]


rule morris:
    output:
        morris=f"{R}/screening/morris.parquet",
    log:
        f"{LOGS}/morris.log",
    benchmark:
        f"{BENCH}/morris.tsv"
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("ranges", "suspension"),
        road=config["road"],
        simulation=config["simulation"],
        morris=MORRIS,
        speeds=MORRIS["speeds_kmh"] or config["speeds_kmh"],
        tires=TIRES,
    script:
        f"{SCRIPTS}/morris_screening.py"


rule morris_figure:
    input:
        morris=f"{R}/screening/morris.parquet",
    output:
        figure=report(
            f"{R}/figures/morris_{{tire}}.png",
            caption="../report/morris.rst",
            category="5 Screening",
        ),
    log:
        f"{LOGS}/morris_figure_{{tire}}.log",
    conda:
        "../envs/qvm.yaml"
    params:
        dpi=DPI,
        title=f"{STUDY}: Morris screening, r = {MORRIS['trajectories']}",
    script:
        f"{SCRIPTS}/morris_figure.py"


rule sobol_exceedance:
    input:
        metrics=f"{R}/sobol/metrics.parquet",
    output:
        indices=f"{R}/sobol/indices_exceedance.parquet",
        probability=f"{R}/sobol/exceedance.parquet",
    log:
        f"{LOGS}/sobol_exceedance.log",
    benchmark:
        f"{BENCH}/sobol_exceedance.tsv"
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
        f"{SCRIPTS}/sobol_exceedance.py"
