# Ride stage: one parameter at a time over its range, spectral, per class and speed
# (qvm.stages.ride.run_ride_oat).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.ride import run_ride_oat  # noqa: E402

run_ride_oat(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.output.oat,  # noqa: F821
)
