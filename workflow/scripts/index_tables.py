# Index tables for the report: qvm.report.write_index_tables.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.report import write_index_tables  # noqa: E402

write_index_tables(
    snakemake.input.indices,  # noqa: F821
    snakemake.input.s2,  # noqa: F821
    snakemake.output.html,  # noqa: F821
    sobol_metrics_path=snakemake.input.sobol_metrics,  # noqa: F821
)
