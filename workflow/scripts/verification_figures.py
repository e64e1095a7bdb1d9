# Figs 5-6: qvm.figures.draw_verification_figures.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.figures import draw_verification_figures  # noqa: E402

draw_verification_figures(
    snakemake.input.series,  # noqa: F821
    snakemake.output.fig05,  # noqa: F821
    snakemake.output.fig06,  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
    amplitude=snakemake.params.amplitude,  # noqa: F821
    omega=snakemake.params.omega,  # noqa: F821
)
