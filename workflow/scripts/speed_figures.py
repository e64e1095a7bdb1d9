# Figs 8-11: qvm.figures.draw_speed_figures.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.figures import draw_speed_figures  # noqa: E402

draw_speed_figures(
    snakemake.params.vehicle,  # noqa: F821
    dict(zip(snakemake.params.speeds, snakemake.input.series, strict=True)),  # noqa: F821
    dict(snakemake.output.items()),  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
)
