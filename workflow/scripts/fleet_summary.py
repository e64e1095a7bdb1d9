# The fleet's summary.md: qvm.stages.fleet.write_fleet_summary.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.fleet import write_fleet_summary  # noqa: E402

write_fleet_summary(
    snakemake.params.fleet,  # noqa: F821
    snakemake.params.members,  # noqa: F821
    snakemake.output.summary,  # noqa: F821
    metrics=snakemake.input.metrics,  # noqa: F821
    indices=snakemake.input.indices,  # noqa: F821
    sobol_metrics=snakemake.input.sobol_metrics,  # noqa: F821
)
