# Sobol index charts and the output distributions: qvm.stages.figures.draw_sobol_figures and
# qvm.plots.distributions.draw_distributions_figure.
import gc
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)
# A figure is thousands of small objects in reference cycles: with Python's default thresholds the
# collector ran hundreds of times a job, a tenth of its time. Collected less often: about 15 MB
# more at the peak (sobol_figures 255 -> 270 MB, paper_figures 347 -> 362 MB).
gc.set_threshold(10_000, 50, 100)

from qvm.plots.distributions import draw_distributions_figure  # noqa: E402
from qvm.stages.figures import draw_sobol_figures  # noqa: E402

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
draw_distributions_figure(
    snakemake.input.sobol_metrics,  # noqa: F821
    snakemake.input.metrics,  # noqa: F821
    snakemake.wildcards.tire,  # noqa: F821
    snakemake.params.n_base,  # noqa: F821
    snakemake.params.metrics,  # noqa: F821
    snakemake.output.distributions,  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
    title=snakemake.params.distributions_title,  # noqa: F821
)
