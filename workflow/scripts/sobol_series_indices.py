# Time-resolved and aggregated Sobol indices of the stored series: qvm.stages.sensitivity.analyze_sobol_series.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.sensitivity import analyze_sobol_series  # noqa: E402

analyze_sobol_series(
    snakemake.params.vehicle,  # noqa: F821
    snakemake.input.series,  # noqa: F821
    snakemake.params.sobol,  # noqa: F821
    snakemake.params.speeds,  # noqa: F821
    snakemake.params.tires,  # noqa: F821
    snakemake.output.time,  # noqa: F821
    snakemake.output.aggregated,  # noqa: F821
    snakemake.output.variance,  # noqa: F821
)
