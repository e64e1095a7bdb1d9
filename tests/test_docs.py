"""The snippets of the README and the user guide run, so that the documentation cannot drift.

Every page (README.md, docs/index.md, docs/guide/*.md) is read for its fenced code blocks, which
run in page order in one copy of the project (a sandbox shared by all pages) where the default
study has been run once at the tiny size of ``tests/data/docs_tiny.yaml``, standing in for the
``make run`` the pages assume. The convention, also told in the README's "Development" section:

- ``sh``/``bash`` and ``python`` fences run; other fences (yaml, text, plain) do not;
- in a shell fence each command (after ``\\`` continuations are joined and ``#`` comments dropped)
  is a ``qvm`` or a ``snakemake`` command, with or without the ``.venv/bin/`` prefix; anything
  else must be marked skip. A ``qvm`` command runs as written and must exit 0. A ``snakemake``
  command is a dry run (``-n``: the config resolved and validated, the DAG built, at the size
  written) and must exit 0;
- ``<!-- docs-test: tiny -->`` on the line before a shell fence runs its ``snakemake`` commands
  for real at the tiny size: ``tests/data/docs_tiny.yaml`` is layered after the command's own
  config files (or alone), so its study name and vehicle stay the snippet's;
- ``<!-- docs-test: file -->`` before a YAML fence writes the fence to the path named on its
  first line (``# config/vehicles/my_car.yaml``) in the sandbox, for the snippets after it;
- ``<!-- docs-test: skip REASON -->`` keeps a fence from running; the reason is required;
- the Python fences of one page share one namespace and run with the sandbox as working folder.

Dry runs read only, so up to two run at once; a real run, a ``qvm`` command or a Python snippet
waits for them. One test per page; its failure names the page, the line and the command.
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import shutil
import subprocess
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import pytest

from qvm.cli import main

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TINY = "tests/data/docs_tiny.yaml"  # relative to the sandbox
TIMEOUT = 600  # [s] for one snakemake invocation
PARALLEL_DRY_RUNS = 2

PAGES = [ROOT / "README.md", ROOT / "docs" / "index.md", *sorted((ROOT / "docs" / "guide").glob("*.md"))]
SHELL, PYTHON = {"sh", "bash", "shell", "console"}, {"python", "py", "python3"}
MARKER = re.compile(r"^\s*<!--\s*docs-test:\s*(?P<kind>\S+)\s*(?P<reason>.*?)\s*-->\s*$")
FENCE = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|~{3,})\s*(?P<lang>[\w+-]*)")


@dataclass
class Snippet:
    page: Path
    line: int  # 1-based line of the opening fence
    lang: str
    marker: str | None  # None, "skip", "tiny" or "file"
    reason: str
    text: str

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def snippets(page: Path) -> list[Snippet]:
    """The fenced blocks of a markdown page, with the docs-test marker on the line before each."""
    lines = page.read_text(encoding="utf-8").splitlines()
    found, i = [], 0
    while i < len(lines):
        opening = FENCE.match(lines[i])
        if not opening:
            i += 1
            continue
        indent, fence = len(opening["indent"]), opening["fence"]
        previous = next((lines[j] for j in range(i - 1, -1, -1) if lines[j].strip()), "")
        marker = MARKER.match(previous)
        body, j = [], i + 1
        while j < len(lines) and not re.match(rf"^\s*{re.escape(fence[0])}{{{len(fence)},}}\s*$", lines[j]):
            body.append(lines[j][indent:] if lines[j][:indent].strip() == "" else lines[j])
            j += 1
        found.append(
            Snippet(
                page,
                i + 1,
                opening["lang"].lower(),
                marker["kind"] if marker else None,
                marker["reason"] if marker else "",
                "\n".join(body) + "\n",
            )
        )
        i = j + 1
    return found


def commands(text: str) -> list[list[str]]:
    """The commands of a shell fence as argument lists: continuations joined, comments dropped."""
    joined = re.sub(r"\\\n", " ", text)
    return [tokens for line in joined.splitlines() if (tokens := shlex.split(line, comments=True))]


def with_tiny_size(args: list[str]) -> list[str]:
    """A snakemake command line with the tiny overlay after its own config files (or alone)."""
    args = list(args)
    for k, arg in enumerate(args):
        if arg in ("--configfile", "--configfiles"):
            end = k + 1
            while end < len(args) and not args[end].startswith("-"):
                end += 1
            return [*args[:end], TINY, *args[end:]]
    return [*args, "--configfile", TINY]


@pytest.fixture(scope="session")
def sandbox(tmp_path_factory) -> Path:
    """A copy of the project with the default study run at the tiny size (for ``make run``)."""
    root = tmp_path_factory.mktemp("docs_sandbox")
    for item in ("Snakefile", "workflow", "config", ".test", "tests/data"):
        src, dest = ROOT / item, root / item
        dest.parent.mkdir(parents=True, exist_ok=True)
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest)
    run = subprocess.run(
        [SNAKEMAKE, "-j2", "--configfile", TINY], cwd=root, capture_output=True, text=True, timeout=TIMEOUT
    )
    assert run.returncode == 0, f"the shared tiny study failed:\n{run.stderr[-4000:]}"
    return root


class Runner:
    """Runs one page's snippets in the sandbox."""

    def __init__(self, sandbox: Path):
        self.sandbox = sandbox
        self.namespace: dict = {"__name__": "__docs__"}
        self.dry_runs: list[tuple[str, list[str], subprocess.Popen]] = []

    def finish_dry_runs(self, keep: int = 0) -> None:
        while len(self.dry_runs) > keep:
            where, args, process = self.dry_runs.pop(0)
            out, err = process.communicate(timeout=TIMEOUT)
            assert process.returncode == 0, f"{where}: dry run of {shlex.join(args)} failed:\n{err[-3000:]}"

    def run(self, snippet: Snippet) -> None:
        if snippet.marker == "skip":
            assert snippet.reason, f"{snippet.where}: 'docs-test: skip' needs a reason"
            return
        if snippet.marker == "file":
            assert snippet.lang in ("yaml", "yml"), f"{snippet.where}: 'docs-test: file' marks a YAML fence"
            first = snippet.text.splitlines()[0]
            assert first.startswith("# "), f"{snippet.where}: a file fence names its path on its first line"
            path = self.sandbox / first[2:].split()[0]
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(snippet.text)
            return
        assert snippet.marker in (None, "tiny"), (
            f"{snippet.where}: unknown marker 'docs-test: {snippet.marker}'"
        )
        if snippet.lang in SHELL:
            for args in commands(snippet.text):
                self.shell(snippet, args)
        elif snippet.lang in PYTHON:
            assert snippet.marker is None, f"{snippet.where}: 'docs-test: tiny' marks a shell fence"
            self.finish_dry_runs()
            with contextlib.chdir(self.sandbox), warnings.catch_warnings():
                warnings.simplefilter("default")  # a reader sees warnings, they do not stop the snippet
                exec(compile(snippet.text, snippet.where, "exec"), self.namespace)
        else:
            assert snippet.marker is None, f"{snippet.where}: a {snippet.lang or 'plain'} fence does not run"

    def shell(self, snippet: Snippet, args: list[str]) -> None:
        program = args[0].removeprefix(".venv/bin/")
        args = [arg.replace("$PWD", str(self.sandbox)) for arg in args[1:]]
        shown = f"{snippet.where}: {program} {shlex.join(args)}"
        if program == "snakemake":
            if snippet.marker == "tiny":
                self.finish_dry_runs()
                run = subprocess.run(
                    [SNAKEMAKE, *with_tiny_size(args)],
                    cwd=self.sandbox,
                    capture_output=True,
                    text=True,
                    timeout=TIMEOUT,
                )
                assert run.returncode == 0, f"{shown} (tiny) failed:\n{run.stderr[-3000:]}"
            else:
                self.finish_dry_runs(keep=PARALLEL_DRY_RUNS - 1)
                process = subprocess.Popen(
                    [SNAKEMAKE, "-n", *args],
                    cwd=self.sandbox,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.PIPE,
                    text=True,
                )
                self.dry_runs.append((shown, args, process))
        elif program == "qvm":
            self.finish_dry_runs()
            out, err = io.StringIO(), io.StringIO()
            with (
                contextlib.chdir(self.sandbox),
                contextlib.redirect_stdout(out),
                contextlib.redirect_stderr(err),
                warnings.catch_warnings(),
            ):
                warnings.simplefilter("default")
                try:
                    status = main(args)
                except SystemExit as exc:  # argparse refusing a flag
                    status = exc.code
            assert status in (0, None), f"{shown} exited {status}:\n{err.getvalue()[-3000:]}"
        else:
            pytest.fail(
                f"{shown}: only qvm and snakemake commands run; mark the fence 'docs-test: skip REASON'"
            )


@pytest.mark.parametrize("page", PAGES, ids=[p.relative_to(ROOT).as_posix() for p in PAGES])
def test_the_snippets_of_a_page_run(page, sandbox):
    runner = Runner(sandbox)
    try:
        for snippet in snippets(page):
            runner.run(snippet)
    finally:
        runner.finish_dry_runs()


def test_fences_are_found_with_their_markers(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(
        "text\n\n<!-- docs-test: skip needs a cluster -->\n```sh\nmake run  # no\n```\n\n"
        "1. a list item\n\n   ```python\n   x = 1\n   ```\n\n~~~yaml\na: 1\n~~~\n"
    )
    found = snippets(page)
    assert [(s.line, s.lang, s.marker, s.reason, s.text) for s in found] == [
        (4, "sh", "skip", "needs a cluster", "make run  # no\n"),
        (10, "python", None, "", "x = 1\n"),
        (14, "yaml", None, "", "a: 1\n"),
    ]


def test_shell_commands_and_the_tiny_overlay():
    text = ".venv/bin/snakemake -j2 \\\n  --configfile a.yaml b.yaml --config 'x={y: 1}'   # comment\n# only a comment\n"
    assert commands(text) == [
        [".venv/bin/snakemake", "-j2", "--configfile", "a.yaml", "b.yaml", "--config", "x={y: 1}"]
    ]
    assert with_tiny_size(["-j2", "--configfile", "a.yaml", "b.yaml", "--config", "x=1"]) == [
        "-j2", "--configfile", "a.yaml", "b.yaml", TINY, "--config", "x=1",
    ]  # fmt: skip
    assert with_tiny_size(["-j2", "--config", "study=x"]) == [
        "-j2",
        "--config",
        "study=x",
        "--configfile",
        TINY,
    ]


def test_every_page_of_the_site_is_in_the_nav():
    """mkdocs --strict fails on a page left out of the nav too; this says which, without a build."""
    nav = (ROOT / "mkdocs.yml").read_text()
    pages = sorted(p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md"))
    assert [p for p in pages if f" {p}\n" not in nav] == []


def test_the_api_reference_lists_every_module():
    """Every module of every package has its entry in docs/reference/<package>.md, and every
    package has its page: a module added without one would be missing from the site."""
    pages = {page.stem: page.read_text() for page in (ROOT / "docs" / "reference").glob("*.md")}
    missing = []
    for package in sorted(p for p in (ROOT / "qvm").iterdir() if (p / "__init__.py").is_file()):
        entries = set(re.findall(r"^::: (qvm\.[\w.]+)", pages.get(package.name, ""), flags=re.M))
        modules = {f"qvm.{package.name}", *(f"qvm.{package.name}.{m.stem}" for m in package.glob("*.py"))}
        missing += sorted(modules - entries - {f"qvm.{package.name}.__init__"})
    for module in sorted((ROOT / "qvm").glob("*.py")):
        if module.stem != "__init__" and module.stem not in pages:
            missing.append(f"qvm.{module.stem}")
    assert not missing, f"not in docs/reference/: {missing}"
