# The optimize stage (config key `optimize`, qvm.stages.optimize, docs/guide/optimisation.md): one
# job per design problem, then its figures. Outputs under results/<study>/optimize/<problem>/ and
# figures/pareto_<problem>*.png; OPTIMIZE_OUTPUTS is empty without problems (the default), so
# the other studies' DAGs are unchanged. The cross-key rules are checked with the others
# (qvm.study.optimize.check_optimize from qvm.study.config.check_study, common.smk).
import qvm.study.optimize

OPT = config["optimize"]
OPT_PROBLEMS = qvm.study.optimize.problem_names(config)
RO = f"{R}/optimize"
# the settings every problem shares, passed as params so that only their change reruns it
OPT_SETTINGS = {key: OPT[key] for key in ("population", "generations", "seed")}
OPT_DECISIONS = expand(f"{RO}/{{problem}}/decision.json", problem=OPT_PROBLEMS)
OPTIMIZE_OUTPUTS = [
    *expand(
        f"{RO}/{{problem}}/{{table}}.parquet",
        problem=OPT_PROBLEMS,
        table=("pareto", "history"),
    ),
    *OPT_DECISIONS,
    *expand(f"{R}/figures/pareto_{{problem}}.png", problem=OPT_PROBLEMS),
    *expand(f"{R}/figures/pareto_{{problem}}_designs.png", problem=OPT_PROBLEMS),
]


wildcard_constraints:
    problem="|".join(OPT_PROBLEMS) or "no-problem",


rule optimize_problem:
    output:
        pareto=f"{RO}/{{problem}}/pareto.parquet",
        history=f"{RO}/{{problem}}/history.parquet",
        decision=f"{RO}/{{problem}}/decision.json",
    log:
        f"{LOGS}/optimize_{{problem}}.log",
    conda:
        "../envs/qvm.yaml"
    params:
        vehicle=config["vehicle"],
        vehicle_data=vehicle_part("parameters"),
        road=config["road"],
        simulation=config["simulation"],
        settings=OPT_SETTINGS,
        problem=lambda wildcards: OPT["problems"][wildcards.problem],
    script:
        f"{SCRIPTS}/optimize_problem.py"


rule optimize_figures:
    input:
        pareto=f"{RO}/{{problem}}/pareto.parquet",
        history=f"{RO}/{{problem}}/history.parquet",
        decision=f"{RO}/{{problem}}/decision.json",
    output:
        front=report(
            f"{R}/figures/pareto_{{problem}}.png",
            caption="../report/optimize_pareto.rst",
            category="6 Optimisation",
        ),
        designs=report(
            f"{R}/figures/pareto_{{problem}}_designs.png",
            caption="../report/optimize_designs.rst",
            category="6 Optimisation",
        ),
    log:
        f"{LOGS}/optimize_figures_{{problem}}.log",
    conda:
        "../envs/qvm.yaml"
    params:
        dpi=DPI,
    script:
        f"{SCRIPTS}/optimize_figures.py"
