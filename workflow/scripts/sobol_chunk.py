# One (speed, chunk) job of the Sobol stage, every tyre model: qvm.stages.paper.run_sobol_chunk.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

import numba  # noqa: E402

# as many kernel threads as the job was given: more would compete with the jobs beside it
numba.set_num_threads(min(snakemake.threads, numba.config.NUMBA_NUM_THREADS))  # noqa: F821

from qvm.stages.paper import run_sobol_chunk  # noqa: E402

for tire, metrics, series in zip(
    snakemake.params.tires,  # noqa: F821
    snakemake.output.metrics,  # noqa: F821
    snakemake.output.series,  # noqa: F821
    strict=True,
):
    run_sobol_chunk(
        snakemake.params.vehicle,  # noqa: F821
        snakemake.input.samples,  # noqa: F821
        snakemake.params.road,  # noqa: F821
        snakemake.params.speed,  # noqa: F821
        tire,
        snakemake.params.simulation,  # noqa: F821
        snakemake.params.chunk,  # noqa: F821
        snakemake.params.chunk_size,  # noqa: F821
        snakemake.params.decimate,  # noqa: F821
        metrics,
        series,
        channels=snakemake.params.channels,  # noqa: F821
    )
