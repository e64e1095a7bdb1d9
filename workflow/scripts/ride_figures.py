# Ride stage figures: road PSD, transmissibility, comfort, Sobol (qvm.report.ride.draw_ride_figures).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.report.ride import draw_ride_figures  # noqa: E402

draw_ride_figures(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.input.reference,  # noqa: F821
    snakemake.input.time_domain,  # noqa: F821
    snakemake.input.indices,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    dict(snakemake.output.items()),  # noqa: F821
    dpi=snakemake.params.dpi,  # noqa: F821
    time_domain_metrics_path=snakemake.input.time_domain_metrics,  # noqa: F821
)
