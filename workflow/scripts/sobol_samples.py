# The Sobol design: qvm.stages.paper.make_sobol_samples.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.paper import make_sobol_samples  # noqa: E402

make_sobol_samples(snakemake.params.vehicle, snakemake.params.sobol, snakemake.output.samples)  # noqa: F821
