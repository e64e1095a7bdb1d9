# Optimize stage: a problem's Pareto front and its designs in parameter space (qvm.stages.optimize.draw_figures).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.optimize import draw_figures  # noqa: E402

inp, out = snakemake.input, snakemake.output  # noqa: F821
draw_figures(inp.pareto, inp.history, inp.decision, out.front, out.designs, dpi=snakemake.params.dpi)  # noqa: F821
