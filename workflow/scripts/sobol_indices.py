# Sobol indices for every metric at every speed, one tyre model: qvm.study.analyze_sobol.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.study import analyze_sobol  # noqa: E402

analyze_sobol(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.input.metrics,  # noqa: F821
    snakemake.params.sobol,  # noqa: F821
    snakemake.params.speeds,  # noqa: F821
    snakemake.wildcards.tire,  # noqa: F821
    snakemake.output.indices,  # noqa: F821
    snakemake.output.s2,  # noqa: F821
    snakemake.output.convergence,  # noqa: F821
)
