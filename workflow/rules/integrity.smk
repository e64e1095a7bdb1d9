# Integrity (qvm.runs.integrity): before Snakemake builds the DAG, the study's files are checked
# against the records of the runs that wrote them (one stat per file; a hash only when a file's
# times changed; a Parquet footer for a file no finished run recorded). A damaged file
# (truncated, overwritten, edited) is moved to results/<study>/damaged/<time>/ and named on
# stderr, so that Snakemake sees it missing and reruns its job, and what depends on it, from the
# inputs: no job reads it and no good output is deleted by a job failing on it. Temporary files of
# a killed writer are removed. Commands that write nothing (disk.smk's writes_nothing) only report.
#
# Nothing is touched while Snakemake's lock names a file of the study: the run that holds it may be
# writing them. Then one line says whether that run is alive (its pid, from its "running"
# manifest) before Snakemake's own lock message suggests --unlock; --unlock itself is refused
# (exit 2) while that run is alive.
import qvm.runs.integrity

if workflow.is_main_process:
    LOCK_HOLDER = qvm.runs.integrity.lock_holder(R)
    UNLOCKING = "--unlock" in sys.argv[1:]
    if LOCK_HOLDER is not None:
        print(LOCK_HOLDER.message(unlocking=UNLOCKING), file=sys.stderr)
        if UNLOCKING and LOCK_HOLDER.alive:
            sys.exit(2)
    else:
        for line in qvm.runs.integrity.check_study(
            R, repair=not writes_nothing(sys.argv[1:])
        ).lines():
            print(line, file=sys.stderr)
