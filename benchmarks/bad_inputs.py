"""Count how the bad-input corpus of tests/data/bad fares through the ``qvm`` command line.

Each case runs in a fresh interpreter, from the project root, under a 6 GiB address-space
limit (an input that would allocate terabytes fails fast instead of swapping the machine):

==============  ==========================================================================
``config/``     ``qvm check FILE`` (the workflow's validation path)
``vehicle/``    ``qvm simulate --vehicle FILE --speed 20 --duration 2 --out TMP``
``road/``       ``qvm simulate --road FILE --speed 20 --duration 2 --out TMP``
``implausible`` the same ``qvm simulate``: loads, and must warn (a unit slip)
``cli/``        ``qvm`` with the arguments in the file (``{tmp}``: a fresh folder); a file
                whose first line says ``expect: warned`` must exit 0 with a warning
==============  ==========================================================================

Outcomes: *refused cleanly* (exit 2, one error line on stderr naming the file, no traceback),
*refused unclearly* (exit 2 but several lines, or not naming the file), *crash* (a traceback,
another exit status, a timeout or the memory limit), *silently accepted* (exit 0 where a refusal
was due, or no warning where one was), *warned* (the warning due, naming the file; exit 0, or 2
when the run is refused after it for another reason).

Usage::

    python benchmarks/bad_inputs.py            # counts, then each case that is not as due
    python benchmarks/bad_inputs.py --all      # every case with its outcome

The code counted is that of ``PYTHONPATH`` (else the installed qvm), not of the working directory:
``PYTHONPATH=/path/to/checkout python benchmarks/bad_inputs.py`` counts that checkout's code on this corpus.
"""

from __future__ import annotations

import argparse
import collections
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BAD = ROOT / "tests" / "data" / "bad"
MEMORY_LIMIT = 6 * 2**30  # [B] address space of each case
TIMEOUT = 300  # [s] per case (the first simulate compiles the solver: ~45 s)
RUN = "import sys; from qvm.cli.main import main; sys.exit(main(sys.argv[1:]))"
SIMULATE = ["--speed", "20", "--duration", "2", "--out", "{tmp}/out.parquet"]
OUTCOMES = ("refused cleanly", "warned", "refused unclearly", "crash", "silently accepted")


def cases():
    """(name, arguments, path named in the message or None, expected outcome) of every case."""
    for path in sorted((BAD / "config").glob("*.yaml")):
        yield path, ["check", _rel(path)], _rel(path), "refused cleanly"
    for kind, flag, suffix in (("vehicle", "--vehicle", ".yaml"), ("road", "--road", ".csv")):
        for path in sorted((BAD / kind).glob(f"*{suffix}")):
            yield path, ["simulate", flag, _rel(path), *SIMULATE], _rel(path), "refused cleanly"
    for path in sorted((BAD / "implausible").glob("*.*")):
        flag = "--vehicle" if path.suffix == ".yaml" else "--road"
        yield path, ["simulate", flag, _rel(path), *SIMULATE], _rel(path), "warned"
    for path in sorted((BAD / "cli").glob("*.args")):
        lines = path.read_text().splitlines()
        arguments = " ".join(line for line in lines if not line.startswith("#")).split()
        due = "warned" if "expect: warned" in lines[0] else "refused cleanly"
        yield path, arguments, None, due


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def _limit():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run_case(arguments, named, due):
    """The outcome of one case and the last lines of its stderr."""
    with tempfile.TemporaryDirectory() as tmp:
        argv = [a.replace("{tmp}", tmp) for a in arguments]
        try:
            proc = subprocess.run(
                [sys.executable, "-P", "-c", RUN, *argv],  # -P: PYTHONPATH or the install, not the cwd,
                cwd=ROOT,
                capture_output=True,
                text=True,
                errors="replace",
                timeout=TIMEOUT,
                preexec_fn=_limit,
                env=os.environ | {"PYTHONWARNINGS": "default"},
            )
        except subprocess.TimeoutExpired:
            return "crash", f"timeout after {TIMEOUT} s"
    err = proc.stderr.strip().splitlines()
    tail = "\n".join(err[-3:])
    if "Traceback" in proc.stderr or proc.returncode not in (0, 2):
        return "crash", f"exit {proc.returncode}: {tail}"
    warned = any(": warning: " in line and (named is None or named in line) for line in err)
    if due == "warned":  # the warning is what is due; a refusal after it (a step too coarse) is clean too
        return ("warned" if warned else "silently accepted"), tail
    if proc.returncode == 0:
        return "silently accepted", tail
    errors = [line for line in err if ": error: " in line]
    # argparse prints its usage before the error line; the usage is not a second message
    other = [line for line in err if ": error: " not in line and ": warning: " not in line]
    other = [line for line in other if not line.startswith(("usage:", " "))]
    clean = len(errors) == 1 and not other and (named is None or named in errors[0])
    return ("refused cleanly" if clean else "refused unclearly"), tail


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--all", action="store_true", help="print every case with its outcome")
    args = parser.parse_args(argv)
    counts = collections.Counter()
    report = []
    for path, arguments, named, due in cases():
        outcome, tail = run_case(arguments, named, due)
        counts[outcome] += 1
        if args.all or outcome != due:
            report.append(
                f"{_rel(path)}: {outcome} (due: {due})\n    {tail.replace(chr(10), chr(10) + '    ')}"
            )
    total = sum(counts.values())
    print(f"{total} cases: " + ", ".join(f"{counts[name]} {name}" for name in OUTCOMES))
    if report:
        print("\n".join(report))
    return 0 if counts["crash"] == counts["silently accepted"] == counts["refused unclearly"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
