# Run tracking (qvm.runs). The handlers in the Snakefile call these two functions:
# results/<study>/run.json is written as "running" when a run with jobs for this study starts,
# and replaced at its end ("complete", "partial", "incomplete" or "failed"); a copy of every
# finished manifest stays in results/<study>/runs/<run id>.json. Only the Snakemake side lives
# here (which jobs, which files, which times); what goes into a manifest is qvm.runs'.
from collections import Counter

import qvm.runs

TRACKING = {}


def _job_name(job):
    wildcards = ",".join(f"{k}={v}" for k, v in job.wildcards_dict.items())
    return f"{job.rule.name}[{wildcards}]" if wildcards else job.rule.name


def tracking_start():
    """Write the "running" manifest, unless no job of this run writes into results/<study>/."""
    needrun = list(workflow.dag.needrun_jobs())
    ours = any(str(f).startswith(f"{R}/") for job in needrun for f in job.output)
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
    outputs = [str(f) for f in job.output]
    meta = _metadata(job)
    return {
        "rule": job.rule.name,
        "name": _job_name(job),
        "outputs": outputs,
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
    qvm.runs.finish_run(
        manifest,
        succeeded=succeeded,
        whole_study=any(job.rule.name == "all" for job in workflow.dag.targetjobs),
        jobs=[_job_record(job) for job in workflow.dag.jobs],
    )
