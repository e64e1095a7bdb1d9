# Ride stage: the reference vehicle's spectral stationary metrics per class and speed
# (qvm.ride_study.run_ride_reference).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.ride_study import run_ride_reference  # noqa: E402

run_ride_reference(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.output.reference,  # noqa: F821
)
