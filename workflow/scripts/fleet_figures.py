# The fleet's figures, ST by vehicle per tyre model: qvm.stages.fleet.draw_fleet_figures.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.fleet import draw_fleet_figures  # noqa: E402

draw_fleet_figures(
    snakemake.params.fleet,  # noqa: F821
    snakemake.params.members,  # noqa: F821
    dict(zip(snakemake.params.tires, snakemake.output.figures, strict=True)),  # noqa: F821
    indices=snakemake.input.indices,  # noqa: F821
    sobol_metrics=snakemake.input.sobol_metrics,  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
)
