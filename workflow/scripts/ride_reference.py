# Ride stage: the reference vehicle's spectral stationary metrics per class and speed
# (qvm.stages.ride.run_ride_reference).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.ride import run_ride_reference  # noqa: E402

run_ride_reference(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.output.reference,  # noqa: F821
)
