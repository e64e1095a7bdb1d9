# Disk (qvm.study.resources.disk_check): the study's stored bytes and its largest job's memory,
# estimated from the config, printed (stderr, one line) before any job runs; a study that would
# not fit in the free space of its results folder is refused here, at parse time, before
# Snakemake locks the folder, as common.smk refuses a config. The files already in results/<study>
# count as written. Commands that write nothing (-n, --lint, --report, --dag, ...) are never
# refused: Snakemake does not tell the Snakefile its mode, so the command line is read.
import re

WRITES_NOTHING = {
    "--dry-run",
    "--dryrun",
    "--lint",
    "--report",
    "--dag",
    "--rulegraph",
    "--filegraph",
    "--d3dag",
    "--summary",
    "--detailed-summary",
    "--list-rules",
    "--list-target-rules",
    "--list-changes",
    "--print-compilation",
    "--touch",
    "--unlock",
    "--cleanup-metadata",
    "--delete-all-output",
    "--delete-temp-output",
}


def writes_nothing(argv):
    """True when the command line asks for a mode that runs no job (``-n`` also in ``-np``)."""
    return any(
        arg.split("=")[0] in WRITES_NOTHING
        or re.fullmatch(r"-[a-zA-Z]*[nlt][a-zA-Z]*", arg)
        for arg in argv
    )


if workflow.is_main_process:
    DISK_LINE, DISK_REFUSAL = qvm.study.resources.disk_check(config, R)
    print(DISK_LINE, file=sys.stderr)
    if DISK_REFUSAL and not writes_nothing(sys.argv[1:]):
        print(f"Disk error: {DISK_REFUSAL}", file=sys.stderr)
        sys.exit(2)
