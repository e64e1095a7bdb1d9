# Ride stage: one (speed, chunk) job of the lift-off tyre's time-domain Sobol runs, every class
# and tyre model (qvm.stages.ride.run_ride_sobol_chunk).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

import numba  # noqa: E402

# as many kernel threads as the job was given: more would compete with the jobs beside it
numba.set_num_threads(min(snakemake.threads, numba.config.NUMBA_NUM_THREADS))  # noqa: F821

from qvm.stages.ride import run_ride_sobol_chunk  # noqa: E402

run_ride_sobol_chunk(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.input.samples,  # noqa: F821
    snakemake.params.ride,  # noqa: F821
    snakemake.params.simulation,  # noqa: F821
    snakemake.params.speed,  # noqa: F821
    snakemake.params.chunk,  # noqa: F821
    snakemake.output.metrics,  # noqa: F821
)
