# A study over several roads (config key roads; qvm.stages.roads). The study workflow (the
# Snakefile, without the roads key) is loaded once per road as a Snakemake module with that
# road's config: study <study>_<road name>, its rules prefixed <name>_, its results in
# results/<study>_<name>/ exactly as a one-road study writes them, so every tool works on each.
# Then the comparison of the roads in results/<study>/roads/. Rules of different roads write to
# different folders, so Snakemake (and a cluster profile) runs them as one DAG.
import sys

import qvm.study.config
import qvm.study.sources
import qvm.stages.roads

# a refusal before any module is read: as in common.smk, the message alone, exit 2
try:
    ROADS_MEMBERS = qvm.stages.roads.road_members(
        config, qvm.study.sources.workflow_sources(workflow)
    )
except qvm.study.config.ConfigError as exc:
    print(f"Config error: {exc}", file=sys.stderr)
    sys.exit(2)

ROADS_STUDY = config["study"]
ROADS_R = f"results/{ROADS_STUDY}/{qvm.stages.roads.ROADS_SUBDIR}"
ROADS_LOGS = f"logs/{ROADS_STUDY}/{qvm.stages.roads.ROADS_SUBDIR}"

for member in ROADS_MEMBERS:
    member_module = member.module
    member_rules = f"{member.prefix}_"

    module:
        name: member_module
        snakefile:
            "../../Snakefile"
        config:
            qvm.stages.roads.member_config(config, member)

    use rule * from member_module as member_rules*


# each road's study as its module set it up: its globals (R, TIRES, tracking_start, ...)
ROADS_STUDIES = [globals()[member.module] for member in ROADS_MEMBERS]
ROADS_TIRES = ROADS_STUDIES[0].TIRES  # one config for all: the same tyre models
try:
    for member, study in zip(ROADS_MEMBERS, ROADS_STUDIES):
        qvm.stages.roads.check_member_config(member, study.config)
except qvm.study.config.ConfigError as exc:
    print(f"Config error: {exc}", file=sys.stderr)
    sys.exit(2)


# per road, in config order, the files of its study the comparison reads
ROADS_INPUTS = {
    name: [f"{study.R}/{name}" for study in ROADS_STUDIES]
    for name in ("metrics.parquet", "sobol/indices.parquet", "sobol/metrics.parquet")
}
ROADS_NAMES = [member.name for member in ROADS_MEMBERS]
ROADS_FIGURES = expand(f"{ROADS_R}/figures/st_{{tire}}.png", tire=ROADS_TIRES)
# every road's whole study (the files its rule all asks for), and the comparison
ROADS_OUTPUTS = [
    [getattr(rules, f"{member.prefix}_all").input for member in ROADS_MEMBERS],
    f"{ROADS_R}/indices.parquet",
    f"{ROADS_R}/metrics.parquet",
    f"{ROADS_R}/summary.md",
    ROADS_FIGURES,
]


rule combine_roads:
    input:
        metrics=ROADS_INPUTS["metrics.parquet"],
        indices=ROADS_INPUTS["sobol/indices.parquet"],
    output:
        indices=f"{ROADS_R}/indices.parquet",
        metrics=f"{ROADS_R}/metrics.parquet",
    log:
        f"{ROADS_LOGS}/combine.log",
    conda:
        "../envs/qvm.yaml"
    params:
        names=ROADS_NAMES,
    script:
        "../scripts/roads_combine.py"


rule summarize_roads:
    input:
        metrics=ROADS_INPUTS["metrics.parquet"],
        indices=ROADS_INPUTS["sobol/indices.parquet"],
        sobol_metrics=ROADS_INPUTS["sobol/metrics.parquet"],
    output:
        summary=f"{ROADS_R}/summary.md",
    log:
        f"{ROADS_LOGS}/summary.log",
    conda:
        "../envs/qvm.yaml"
    params:
        study=ROADS_STUDY,
        members=[
            {"name": m.name, "study": m.study, "road": m.road} for m in ROADS_MEMBERS
        ],
    script:
        "../scripts/roads_summary.py"


rule draw_roads:
    input:
        indices=ROADS_INPUTS["sobol/indices.parquet"],
        sobol_metrics=ROADS_INPUTS["sobol/metrics.parquet"],
    output:
        figures=ROADS_FIGURES,
    log:
        f"{ROADS_LOGS}/figures.log",
    conda:
        "../envs/qvm.yaml"
    params:
        study=ROADS_STUDY,
        names=ROADS_NAMES,
        tires=ROADS_TIRES,
        dpi=ROADS_STUDIES[0].DPI,
    script:
        "../scripts/roads_figures.py"
