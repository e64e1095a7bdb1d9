# A study over a fleet of vehicles (config key fleet; qvm.stages.fleet). The study workflow (the
# Snakefile, without the fleet key) is loaded once per vehicle as a Snakemake module with that
# vehicle's config: study <fleet name>_<file stem>, its rules prefixed <stem>_, its results in
# results/<study>/ exactly as a one-vehicle study writes them, so every tool works on each.
# Then the comparison of the vehicles in results/fleets/<fleet name>/. Rules of different
# vehicles write to different folders, so Snakemake (and a cluster profile) runs them as one DAG.
import sys

import qvm.study.config
import qvm.stages.fleet

# a refusal before any module is read: as in common.smk, the message alone, exit 2
try:
    FLEET_MEMBERS = qvm.stages.fleet.fleet_members(config["fleet"])
except qvm.study.config.ConfigError as exc:
    print(f"Config error: {exc}", file=sys.stderr)
    sys.exit(2)

FLEET = config["fleet"]["name"]
FLEET_R = f"{qvm.stages.fleet.FLEET_DIR}/{FLEET}"
FLEET_LOGS = f"logs/fleets/{FLEET}"

for member in FLEET_MEMBERS:
    member_module = member.module
    member_rules = f"{member.prefix}_"

    module:
        name: member_module
        snakefile:
            "../../Snakefile"
        config:
            qvm.stages.fleet.member_config(config, member)

    use rule * from member_module as member_rules*


# each vehicle's study as its module set it up: its globals (R, TIRES, tracking_start, ...)
FLEET_STUDIES = [globals()[member.module] for member in FLEET_MEMBERS]
FLEET_TIRES = FLEET_STUDIES[0].TIRES  # one config for all: the same tyre models
try:
    for member, study in zip(FLEET_MEMBERS, FLEET_STUDIES):
        qvm.stages.fleet.check_member_config(member, study.config)
except qvm.study.config.ConfigError as exc:
    print(f"Config error: {exc}", file=sys.stderr)
    sys.exit(2)


# per vehicle, in fleet order, the files of its study the comparison reads
FLEET_INPUTS = {
    name: [f"{study.R}/{name}" for study in FLEET_STUDIES]
    for name in ("metrics.parquet", "sobol/indices.parquet", "sobol/metrics.parquet")
}
FLEET_FIGURES = expand(f"{FLEET_R}/figures/st_{{tire}}.png", tire=FLEET_TIRES)
# every vehicle's whole study (the files its rule all asks for), and the fleet's comparison
FLEET_OUTPUTS = [
    [getattr(rules, f"{member.prefix}_all").input for member in FLEET_MEMBERS],
    f"{FLEET_R}/summary.md",
    FLEET_FIGURES,
]
FLEET_PARAMS = [
    {
        "label": member.prefix,
        "name": member.name,
        "study": member.study,
        "vehicle": member.vehicle,
    }
    for member in FLEET_MEMBERS
]


rule compare_fleet:
    input:
        metrics=FLEET_INPUTS["metrics.parquet"],
        indices=FLEET_INPUTS["sobol/indices.parquet"],
        sobol_metrics=FLEET_INPUTS["sobol/metrics.parquet"],
    output:
        summary=f"{FLEET_R}/summary.md",
    log:
        f"{FLEET_LOGS}/summary.log",
    conda:
        "../envs/qvm.yaml"
    params:
        fleet=FLEET,
        members=FLEET_PARAMS,
    script:
        "../scripts/fleet_summary.py"


rule draw_fleet:
    input:
        indices=FLEET_INPUTS["sobol/indices.parquet"],
        sobol_metrics=FLEET_INPUTS["sobol/metrics.parquet"],
    output:
        figures=FLEET_FIGURES,
    log:
        f"{FLEET_LOGS}/figures.log",
    conda:
        "../envs/qvm.yaml"
    params:
        fleet=FLEET,
        members=FLEET_PARAMS,
        tires=FLEET_TIRES,
        dpi=FLEET_STUDIES[0].DPI,
    script:
        "../scripts/fleet_figures.py"
