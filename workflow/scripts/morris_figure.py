# mu* against sigma per metric for one tyre model: qvm.stages.figures.draw_morris_figures.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.figures import draw_morris_figures  # noqa: E402

draw_morris_figures(
    snakemake.input.morris,  # noqa: F821
    snakemake.wildcards.tire,  # noqa: F821
    snakemake.output.figure,  # noqa: F821
    title=snakemake.params.title,  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
)
