# Run tracking (qvm.runs). The Snakefile's onstart/onsuccess/onerror handlers call these two
# functions: results/<study>/run.json is written as "running" when a run with jobs for this
# study starts, and replaced at its end ("complete", "partial", "incomplete" or "failed"); a
# copy of every finished manifest stays in results/<study>/runs/<run id>.json. Only the
# Snakemake side lives here (which jobs, which files, which times); what goes into a manifest
# is qvm.runs'.
#
# How the handlers learn about the run (docs/design.md, section 6). The handlers are
# Snakemake's documented hooks; the jobs are read through members of Snakemake's public plugin
# interfaces where those have them (DAGSchedulerInterface.needrun_jobs(); a job's output,
# benchmark and rule.name of JobExecutorInterface / SingleJobExecutorInterface). The rest has no
# public interface in Snakemake 9.x, so these internal reads stay, here and nowhere else, and
# tests/test_tracking.py pins each of them (test_the_snakemake_internals_of_tracking_smk_exist,
# and the manifests of the end-to-end runs):
#   workflow.dag           the DAG object; Snakemake gives a handler no other way to reach it
#                          (snakemake/snakemake#1884, open)
#   dag.targetjobs         the jobs asked for: whether the run is for the whole study ("all")
#   dag.jobs               every job of the DAG, up to date or not: a complete manifest lists
#                          the outputs of the jobs that did not have to run too
#   job.wildcards_dict     the job's name in the manifest (rule[wildcards])
#   workflow.persistence   .metadata(file).starttime/endtime: when a job without a benchmark
#                          table ran (benchmark tables, where rules have them, give the times)
#   workflow.touch         --touch runs no job: nothing to record
#   workflow.configfiles   the config files this run read
#   workflow.dryrun, workflow.is_main_process
#                          at exit, a call that ran nothing names export-mlflow (not in a dry run,
#                          nor in a job's own Snakemake process)
# Not used, and why: a logger plugin (snakemake-interface-logger-plugins) sees only the jobs
# that run, not the up-to-date ones nor the resolved config, must be a separate top-level
# module (snakemake_logger_plugin_<name>) and is on only with --logger, so a run without the
# flag would go unrecorded; --summary/--detailed-summary list every output of the DAG but as
# text from a second Snakemake process that builds the DAG again; --list-untracked answers
# for the whole working directory, where `qvm runs verify` answers for a run's study folder.
#
# MLflow (qvm.runs.mlflow): with config key mlflow_tracking_uri or $MLFLOW_TRACKING_URI set,
# every finished manifest is also logged as an MLflow run. The key is taken out of the config
# here, before any handler runs: where runs are logged (a URI may hold credentials) is not a
# setting of the study, so it stays out of the manifest's config and its hash. A URI that
# MLflow would not take, or mlflow not installed, is refused now, before any job. When nothing
# is to be done, Snakemake calls no handler: at exit, a call that started no run names the
# `qvm runs export-mlflow` command that logs the study's last one (qvm.runs.mlflow.nothing_ran_hint).
import atexit
import sys
from collections import Counter

import qvm.runs
import qvm.runs.mlflow

TRACKING = {}
try:
    MLFLOW_URI = qvm.runs.mlflow.tracking_uri(config.pop("mlflow_tracking_uri", ""))
except qvm.runs.RunError as exc:
    print(f"Config error: {exc}", file=sys.stderr)
    sys.exit(2)


def _hint_if_nothing_ran():
    try:
        hint = None
        if "started" not in TRACKING and not workflow.dryrun:
            hint = qvm.runs.mlflow.nothing_ran_hint(R, MLFLOW_URI)
    except Exception:  # a hint at exit must never turn a finished call into a traceback
        hint = None
    if hint:
        print(hint, file=sys.stderr)


if MLFLOW_URI and workflow.is_main_process:
    atexit.register(_hint_if_nothing_ran)


def _job_name(job):
    wildcards = ",".join(f"{k}={v}" for k, v in job.wildcards_dict.items())
    return f"{job.rule.name}[{wildcards}]" if wildcards else job.rule.name


def _ours(jobs):
    """The jobs of this study: in a fleet (workflow/rules/fleet.smk) the DAG has every vehicle's."""
    return [
        job
        for job in jobs
        if not job.output or any(str(f).startswith(f"{R}/") for f in job.output)
    ]


def tracking_start():
    """Write the "running" manifest, unless no job of this run writes into results/<study>/."""
    needrun = _ours(workflow.dag.needrun_jobs())
    ours = any(str(f).startswith(f"{R}/") for job in needrun for f in job.output)
    TRACKING["started"] = True  # Snakemake had jobs to run: the handlers log this run
    if workflow.touch or not ours:
        return
    TRACKING["needrun"] = {_job_name(job) for job in needrun}
    TRACKING["manifest"] = qvm.runs.start_run(
        config,
        configfiles=workflow.configfiles,
        targets=[_job_name(job) for job in workflow.dag.targetjobs],
        planned=dict(Counter(job.rule.name for job in needrun)),
        workflow_dir=workflow.basedir,
    )


def _metadata(job):
    """Snakemake's record of a job's first output (start and end time), if it has one."""
    try:
        return workflow.persistence.metadata(job.output[0]) if job.output else None
    except Exception:  # timings are nice to have; never fail a finished run over them
        return None


def _job_record(job):
    meta = _metadata(job)
    return {
        "rule": job.rule.name,
        "name": _job_name(job),
        "outputs": [str(f) for f in job.output],
        "benchmark": str(job.benchmark) if job.benchmark else None,
        "ran": _job_name(job) in TRACKING["needrun"],
        "starttime": getattr(meta, "starttime", None),
        "endtime": getattr(meta, "endtime", None),
    }


def tracking_finish(succeeded):
    """Replace the "running" manifest with the finished one (no-op if none was started)."""
    manifest = TRACKING.pop("manifest", None)
    if manifest is None:
        return
    manifest = qvm.runs.finish_run(
        manifest,
        succeeded=succeeded,
        whole_study=any(job.rule.name == "all" for job in workflow.dag.targetjobs),
        jobs=[_job_record(job) for job in _ours(workflow.dag.jobs)],
    )
    # finish_run never raises: a full disk or a damaged file is in the manifest, said here in a line
    for damage in manifest.get("damaged_outputs") or []:
        print(
            f"Integrity: {R}/{damage['path']}: {damage['reason']}; not recorded as this run's, "
            "the run is incomplete: rerun to rebuild it",
            file=sys.stderr,
        )
    if manifest.get("end_error"):
        print(
            f"Tracking error: run {manifest['run_id']}: {manifest['end_error']}",
            file=sys.stderr,
        )
    # after the manifest is written: an MLflow failure is reported, not raised
    if MLFLOW_URI:
        qvm.runs.mlflow.log_run_or_report(manifest, MLFLOW_URI)
