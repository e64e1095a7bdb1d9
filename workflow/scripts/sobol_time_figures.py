# Time-resolved Sobol indices over the channels' variance: qvm.stages.figures.draw_time_index_figure.
import gc
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)
# A figure is thousands of small objects in reference cycles: with Python's default thresholds the
# collector ran hundreds of times a job, a tenth of its time. Collected less often: about 15 MB
# more at the peak (sobol_figures 255 -> 270 MB, paper_figures 347 -> 362 MB).
gc.set_threshold(10_000, 50, 100)

from qvm.stages.figures import draw_time_index_figure  # noqa: E402

draw_time_index_figure(
    snakemake.input.time,  # noqa: F821
    snakemake.input.variance,  # noqa: F821
    snakemake.params.road,  # noqa: F821
    snakemake.wildcards.tire,  # noqa: F821
    snakemake.output.figure,  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
    title=snakemake.params.title,  # noqa: F821
)
