"""Run tracking: manifests, the registry of runs, verification and run-to-run comparison.

Every workflow run that has jobs for a study writes ``results/<study>/run.json`` (the
*manifest*, layout :data:`MANIFEST_FORMAT`; docs/design.md, section 6):

1. at the start (Snakemake ``onstart``) with status ``running``: run id, study, start time,
   the resolved config (after the schema's defaults) and its sha256, the vehicle file and its
   sha256, git commit and dirty flag, Python and package versions, host, seeds, the sampler
   and analyzer that run (:mod:`qvm.runs.provenance`), the targets and the jobs planned;
2. at the end (``onsuccess``/``onerror``), replaced atomically, with status ``complete``,
   ``partial`` (only some targets were asked for), ``incomplete`` (a declared output is
   missing, or a file no longer matches its record) or ``failed`` (a job failed, the run was
   stopped with Ctrl-C, or its end could not be written), the end time, every output file with
   its sha256, size and the run that wrote it (a run hashes only what it wrote; other files keep
   their record: :mod:`~qvm.runs.integrity`), the wall time of each stage, headline metrics
   and the Sobol indices with their ranking. A copy of every finished manifest is kept in
   ``results/<study>/runs/<run id>.json``.

A run killed outright (``kill -9``, power cut) never reaches step 2: its manifest stays
``running``, and the registry shows it as ``interrupted`` once the process is gone. No path
leads from a failed or killed run to ``complete``.

Hashes are of file bytes. Every output of the workflow is byte-for-byte reproducible: Parquet
files carry no timestamps (pyarrow writes its version, the schema and the units, no time), PNG
figures carry none either (matplotlib writes its version only), and the Markdown and HTML are
plain text; the benchmark tables, which do carry times, are recorded as stage wall times,
not as outputs. Identical runs therefore give identical output hashes, and their manifests
differ only in the fields of :data:`VOLATILE_KEYS` and the timings of each stage
(:data:`STAGE_TIMING_KEYS`); :func:`stable_view` drops exactly those.

Modules: :mod:`~qvm.runs.manifest` (:func:`start_run`, :func:`finish_run`),
:mod:`~qvm.runs.provenance` (what a run is made of), :mod:`~qvm.runs.registry`
(:func:`build_registry`, ``qvm runs``: every manifest under ``results/`` as a table, written to
``results/runs.parquet``), :mod:`~qvm.runs.compare` (:func:`compare_runs`, ``qvm runs compare``)
and :mod:`~qvm.runs.verify` (:func:`verify_run`, ``qvm runs verify``: a run's files against
its manifest); :mod:`~qvm.runs.common` holds what they share. :mod:`~qvm.runs.mlflow` logs a
finished run to MLflow (config key ``mlflow_tracking_uri``, ``qvm runs export-mlflow``) and
:mod:`~qvm.runs.progress` reports the progress of long batches of runs in their logs;
:mod:`~qvm.runs.integrity` checks a study's files against their records before any job reads
them (damaged files moved aside and rebuilt) and says whether the run holding a lock is alive.

Units: metrics are in SI units as in :mod:`qvm.measures.outputs` (accelerations [m/s^2], forces [N],
travel [m], times [s]); wall and CPU times [s]; memory [MiB]; speeds [km/h].

May import: :mod:`qvm.report`, :mod:`qvm.plots` (the comparison figure), :mod:`qvm.study` and
every layer below. Not the stages: a stage reports progress through :mod:`~qvm.runs.progress`
and the workflow's tracking rules record the run.
"""

from qvm.runs.common import (
    HISTORY_DIR,
    MANIFEST_FORMAT,
    MANIFEST_NAME,
    READABLE_FORMATS,
    REGISTRY_NAME,
    STAGE_TIMING_KEYS,
    STATUSES,
    VOLATILE_KEYS,
    RunError,
    canonical_json,
    config_sha256,
    file_sha256,
)
from qvm.runs.compare import Comparison, compare_runs, comparison_figure, flat_differences, format_comparison
from qvm.runs.manifest import finish_run, new_run_id, read_manifest, stable_view, start_run
from qvm.runs.provenance import PACKAGES
from qvm.runs.registry import (
    build_registry,
    effective_status,
    find_manifests,
    format_registry,
    resolve_run,
    write_registry,
)
from qvm.runs.verify import Verification, verify_run

__all__ = [
    "MANIFEST_FORMAT",
    "READABLE_FORMATS",
    "MANIFEST_NAME",
    "HISTORY_DIR",
    "REGISTRY_NAME",
    "PACKAGES",
    "STATUSES",
    "VOLATILE_KEYS",
    "STAGE_TIMING_KEYS",
    "RunError",
    "file_sha256",
    "canonical_json",
    "config_sha256",
    "new_run_id",
    "start_run",
    "finish_run",
    "stable_view",
    "read_manifest",
    "find_manifests",
    "effective_status",
    "build_registry",
    "write_registry",
    "format_registry",
    "resolve_run",
    "Verification",
    "verify_run",
    "flat_differences",
    "Comparison",
    "compare_runs",
    "format_comparison",
    "comparison_figure",
]
