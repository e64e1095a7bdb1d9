# Figs 12-14: qvm.figures.draw_oat_figures.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.figures import draw_oat_figures  # noqa: E402

draw_oat_figures(
    snakemake.input.series,  # noqa: F821
    snakemake.params.speed,  # noqa: F821
    dict(snakemake.output.items()),  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
)
