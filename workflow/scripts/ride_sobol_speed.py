# Ride stage: the spectral metrics of every Sobol sample on every class at one speed
# (qvm.stages.ride.run_ride_sobol_speed).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.ride import run_ride_sobol_speed  # noqa: E402

run_ride_sobol_speed(
    snakemake.input.samples,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.params.speed,  # noqa: F821
    snakemake.output.metrics,  # noqa: F821
)
