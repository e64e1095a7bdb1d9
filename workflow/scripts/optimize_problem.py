# Optimize stage: one design problem's front, history and decisions (qvm.stages.optimize.run_problem).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.optimize import run_problem  # noqa: E402

run_problem(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.params.road,  # noqa: F821
    snakemake.params.simulation,  # noqa: F821
    snakemake.params.settings,  # noqa: F821
    snakemake.wildcards.problem,  # noqa: F821
    snakemake.params.problem,  # noqa: F821
    snakemake.output.pareto,  # noqa: F821
    snakemake.output.history,  # noqa: F821
    snakemake.output.decision,  # noqa: F821
)
