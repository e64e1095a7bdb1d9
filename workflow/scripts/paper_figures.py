# The paper's figures in one job: qvm.stages.figures.draw_verification_figures, draw_speed_figures and
# draw_oat_figures.
import gc
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)
# A figure is thousands of small objects in reference cycles: with Python's default thresholds the
# collector ran hundreds of times a job, a tenth of its time. Collected less often: about 15 MB
# more at the peak (sobol_figures 255 -> 270 MB, paper_figures 347 -> 362 MB).
gc.set_threshold(10_000, 50, 100)

from qvm.road import road_label, road_type  # noqa: E402
from qvm.stages.figures import draw_oat_figures, draw_speed_figures, draw_verification_figures  # noqa: E402

inp, out, params = snakemake.input, snakemake.output, snakemake.params  # noqa: F821
road = snakemake.config["road"]  # noqa: F821
draw_verification_figures(
    inp.verification, out.fig05, out.fig06, dpi=params.dpi, amplitude=params.amplitude, omega=params.omega
)
draw_speed_figures(
    params.vehicle,
    dict(zip(params.speeds, inp.speeds, strict=True)),
    {key: out[key] for key in ("fig08", "fig09", "fig10", "fig11", "tire_models")},
    dpi=params.dpi,
    road=None if road_type(road) == "bumps" else road_label(road),  # the paper's title on its bumps
)
# Figs 12-14 per speed of oat.speed_kmh: the first speed under the paper's names, then the others
# in oat_more, three a speed
more = list(out.oat_more)
keys = ("fig12", "fig13", "fig14")
paths = {key: [out[key], *more[k :: len(keys)]] for k, key in enumerate(keys)}
draw_oat_figures(inp.oat, params.oat_speeds, paths, dpi=params.dpi)
