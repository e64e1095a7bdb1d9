# Sobol index charts: qvm.figures.draw_sobol_figures.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.figures import draw_sobol_figures  # noqa: E402

draw_sobol_figures(
    snakemake.input.indices,  # noqa: F821
    snakemake.input.s2,  # noqa: F821
    snakemake.input.convergence,  # noqa: F821
    snakemake.wildcards.tire,  # noqa: F821
    dict(snakemake.output.items()),  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
    title=snakemake.params.title,  # noqa: F821
    sobol_metrics_path=snakemake.input.sobol_metrics,  # noqa: F821
)
