# The report's text and tables: the time-resolved index tables of every tyre model stacked
# (qvm.store.concat_tables), the index tables (qvm.report.summary.write_index_tables) and the
# human-readable summary (qvm.report.summary.write_summary).
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.report.summary import write_index_tables, write_summary  # noqa: E402
from qvm.road import road_label  # noqa: E402
from qvm.store import concat_tables  # noqa: E402

inp, out = snakemake.input, snakemake.output  # noqa: F821
for name in ("time", "aggregated", "variance"):  # [] without stored series
    if out[name]:
        concat_tables(inp[name], out[name])
write_index_tables(inp.indices, inp.s2, out.html, sobol_metrics_path=inp.sobol_metrics)
write_summary(
    inp.vehicle,
    inp.metrics,
    inp.indices,
    out.summary,
    sobol_metrics_path=inp.sobol_metrics,
    convergence_path=inp.convergence,
    distributions_path=inp.distributions,
    aggregated_path=out.aggregated or None,  # without stored series: none
    moment_free_path=inp.moment_free or None,  # unless sobol.moment_free
    morris_path=inp.morris or None,  # unless screening.morris.trajectories
    exceedance_path=inp.exceedance or None,  # unless sobol.exceedance
    exceedance_indices_path=inp.exceedance_indices or None,
    road=road_label(snakemake.config["road"]),  # noqa: F821
    samples_path=inp.samples,
)
