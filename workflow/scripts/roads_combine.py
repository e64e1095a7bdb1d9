# The roads' indices and reference metrics in two tables, road first: qvm.stages.roads.combine_roads.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.roads import combine_roads  # noqa: E402

combine_roads(
    snakemake.params.names,  # noqa: F821
    indices=snakemake.input.indices,  # noqa: F821
    metrics=snakemake.input.metrics,  # noqa: F821
    indices_out=snakemake.output.indices,  # noqa: F821
    metrics_out=snakemake.output.metrics,  # noqa: F821
)
