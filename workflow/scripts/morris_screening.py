# Morris elementary effects of every metric, speed and tyre model: qvm.sensitivity.morris.run_morris.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.sensitivity.morris import run_morris  # noqa: E402

run_morris(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.params.road,  # noqa: F821
    snakemake.params.simulation,  # noqa: F821
    snakemake.params.morris,  # noqa: F821
    snakemake.params.speeds,  # noqa: F821
    snakemake.params.tires,  # noqa: F821
    snakemake.output.morris,  # noqa: F821
)
