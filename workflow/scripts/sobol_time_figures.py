# Time-resolved Sobol indices over the channels' variance: qvm.figures.draw_time_index_figure.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.figures import draw_time_index_figure  # noqa: E402

draw_time_index_figure(
    snakemake.input.time,  # noqa: F821
    snakemake.input.variance,  # noqa: F821
    snakemake.params.road,  # noqa: F821
    snakemake.wildcards.tire,  # noqa: F821
    snakemake.output.figure,  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
    title=snakemake.params.title,  # noqa: F821
)
