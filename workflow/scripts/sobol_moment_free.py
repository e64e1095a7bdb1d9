# Borgonovo's delta and PAWN of every metric: qvm.stages.sensitivity.analyze_moment_free.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.sensitivity import analyze_moment_free  # noqa: E402

analyze_moment_free(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.input.samples,  # noqa: F821
    snakemake.input.metrics,  # noqa: F821
    snakemake.params.sobol,  # noqa: F821
    snakemake.params.speeds,  # noqa: F821
    snakemake.params.tires,  # noqa: F821
    snakemake.output.indices,  # noqa: F821
)
