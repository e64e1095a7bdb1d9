# The roads study's figures, ST by road per tyre model: qvm.stages.roads.draw_roads_figures.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.roads import draw_roads_figures  # noqa: E402

draw_roads_figures(
    snakemake.params.study,  # noqa: F821
    snakemake.params.names,  # noqa: F821
    dict(zip(snakemake.params.tires, snakemake.output.figures, strict=True)),  # noqa: F821
    indices=snakemake.input.indices,  # noqa: F821
    sobol_metrics=snakemake.input.sobol_metrics,  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
)
