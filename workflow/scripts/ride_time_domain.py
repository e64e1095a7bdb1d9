# Ride stage: the reference vehicle simulated on each class's generated road, next to the
# spectral values (qvm.stages.ride.run_time_domain).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.ride import run_time_domain  # noqa: E402

run_time_domain(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.params.simulation,  # noqa: F821
    snakemake.output.time_domain,  # noqa: F821
)
