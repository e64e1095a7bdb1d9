# Sobol indices of exceedance indicators and their probabilities: qvm.sensitivity.exceedance.analyze_exceedance.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.sensitivity.exceedance import analyze_exceedance  # noqa: E402

analyze_exceedance(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.input.metrics,  # noqa: F821
    snakemake.params.sobol,  # noqa: F821
    snakemake.params.speeds,  # noqa: F821
    snakemake.params.tires,  # noqa: F821
    snakemake.output.indices,  # noqa: F821
    snakemake.output.probability,  # noqa: F821
)
