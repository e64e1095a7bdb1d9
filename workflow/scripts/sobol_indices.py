# Gather the Sobol chunks' metrics, then the indices of every metric, tyre model and speed:
# qvm.study.gather_sobol_metrics and qvm.study.analyze_sobol.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.study import analyze_sobol, gather_sobol_metrics  # noqa: E402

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
