# The roads study's summary.md: qvm.stages.roads.write_roads_summary.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.roads import write_roads_summary  # noqa: E402

write_roads_summary(
    snakemake.params.study,  # noqa: F821
    snakemake.params.members,  # noqa: F821
    snakemake.output.summary,  # noqa: F821
    metrics=snakemake.input.metrics,  # noqa: F821
    indices=snakemake.input.indices,  # noqa: F821
    sobol_metrics=snakemake.input.sobol_metrics,  # noqa: F821
)
