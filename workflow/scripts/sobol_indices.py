# Gather the Sobol chunks' metrics, then the indices of every metric, tyre model and speed and the
# metrics' distributions: qvm.stages.paper.gather_sobol_metrics, qvm.stages.paper.analyze_sobol and
# qvm.stages.sensitivity.write_output_distributions.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.paper import analyze_sobol, gather_sobol_metrics  # noqa: E402
from qvm.stages.sensitivity import write_output_distributions  # noqa: E402

gather_sobol_metrics(snakemake.input.parts, snakemake.output.metrics)  # noqa: F821
analyze_sobol(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.output.metrics,  # noqa: F821
    snakemake.params.sobol,  # noqa: F821
    snakemake.params.speeds,  # noqa: F821
    snakemake.params.tires,  # noqa: F821
    snakemake.output.indices,  # noqa: F821
    snakemake.output.s2,  # noqa: F821
    snakemake.output.convergence,  # noqa: F821
)
write_output_distributions(
    snakemake.output.metrics,  # noqa: F821
    snakemake.params.sobol,  # noqa: F821
    snakemake.output.distributions,  # noqa: F821
)
