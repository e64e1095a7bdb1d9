# Speeds stage (Figs 8-11), every speed: qvm.study.run_speed.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.study import run_speed  # noqa: E402

for speed, series, metrics in zip(
    snakemake.params.speeds,  # noqa: F821
    snakemake.output.series,  # noqa: F821
    snakemake.output.metrics,  # noqa: F821
    strict=True,
):
    run_speed(
        snakemake.params.vehicle,  # noqa: F821
        snakemake.params.road,  # noqa: F821
        speed,
        snakemake.params.simulation,  # noqa: F821
        snakemake.params.tire_models,  # noqa: F821
        series,
        metrics,
    )
