# Ride stage: the Sobol design, first and total order (qvm.stages.ride.make_ride_samples).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.ride import make_ride_samples  # noqa: E402

make_ride_samples(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.params.sobol,  # noqa: F821
    snakemake.output.samples,  # noqa: F821
)
