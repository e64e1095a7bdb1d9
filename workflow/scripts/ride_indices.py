# Ride stage: gather the speeds' Sobol metrics (spectral and time domain), then S1 and ST per
# class, speed and tyre model (qvm.stages.ride.analyze_ride_sobol).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.ride import analyze_ride_sobol  # noqa: E402

analyze_ride_sobol(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.input.parts,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.params.sobol,  # noqa: F821
    snakemake.output.metrics,  # noqa: F821
    snakemake.output.indices,  # noqa: F821
    time_domain_parts=list(snakemake.input.time_domain_parts),  # noqa: F821
    time_domain_metrics_path=snakemake.output.time_domain_metrics,  # noqa: F821
)
