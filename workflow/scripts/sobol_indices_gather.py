# Stack the per-tyre-model index tables: qvm.study.concat_tables.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.study import concat_tables  # noqa: E402

concat_tables(snakemake.input.indices, snakemake.output.indices)  # noqa: F821
concat_tables(snakemake.input.s2, snakemake.output.s2)  # noqa: F821
concat_tables(snakemake.input.convergence, snakemake.output.convergence)  # noqa: F821
