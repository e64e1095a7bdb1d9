# Ride stage summary: ride/summary.md (qvm.report.ride.write_ride_summary).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.report.ride import write_ride_summary  # noqa: E402

write_ride_summary(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.input.reference,  # noqa: F821
    snakemake.input.oat,  # noqa: F821
    snakemake.input.indices,  # noqa: F821
    snakemake.input.time_domain,  # noqa: F821
    snakemake.input.bump_indices,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.output.summary,  # noqa: F821
    metrics_path=snakemake.input.metrics,  # noqa: F821
    time_domain_metrics_path=snakemake.input.time_domain_metrics,  # noqa: F821
    dt=snakemake.params.dt,  # noqa: F821
)
