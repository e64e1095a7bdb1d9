"""What a run is made of: package versions, code, host, vehicle file and the Sobol design and analysis.

Each probe returns one section of the manifest (:func:`qvm.runs.start_run`). The sampler and the
analyzer are named from the function objects that the workflow's stages call, so that the record
follows the code (``tests/test_tracking.py`` checks that those functions call the SALib functions
named here, and nothing else of SALib's Sobol modules).
"""

from __future__ import annotations

import hashlib
import os
import platform
import socket
import subprocess
from importlib import metadata
from pathlib import Path

import yaml

from qvm.runs.common import file_sha256
from qvm.sensitivity.sobol import n_sobol_samples, sobol_design, sobol_indices
from qvm.vehicle.parameters import PARAMETER_NAMES, load_vehicle

__all__ = [
    "PACKAGES",
    "SAMPLER_CALLS",
    "ANALYZER_CALLS",
    "ANALYZER_ESTIMATORS",
    "versions",
    "code",
    "host",
    "vehicle",
    "sampling",
    "qualified_name",
]

PACKAGES = (
    "qvm",
    "numpy",
    "scipy",
    "SALib",
    "pandas",
    "pyarrow",
    "snakemake",
    "numba",
    "llvmlite",
    "matplotlib",
    "PyYAML",
    "jsonschema",
)
# SALib functions that qvm.sensitivity.sobol.sobol_design and sobol_indices call (strings: importing
# SALib costs about 0.6 s, which every run's start would pay for a name)
SAMPLER_CALLS = ("SALib.sample.sobol.sample",)
ANALYZER_CALLS = ()  # SALib's estimators are written out in qvm.sensitivity.sobol (no scipy.stats import)
# the SALib estimators the analyzer computes, the same expressions (tests/test_sensitivity.py)
ANALYZER_ESTIMATORS = (
    "SALib.analyze.sobol.first_order",
    "SALib.analyze.sobol.total_order",
    "SALib.analyze.sobol.second_order",
)
_SOBOL_KEYS = ("seed", "n_base", "second_order", "bootstrap", "bootstrap_seed", "confidence", "chunk_size")
_GIT_TIMEOUT = 20  # [s]


def _version(package: str) -> str | None:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None


def versions() -> dict:
    """Python and the version of each of :data:`PACKAGES` (None when not installed)."""
    return {
        "python": platform.python_version(),
        "python_implementation": platform.python_implementation(),
        **{name: _version(name) for name in PACKAGES},
    }


def _git(args, cwd) -> str | None:
    try:
        run = subprocess.run(
            ["git", *args], cwd=cwd, capture_output=True, text=True, timeout=_GIT_TIMEOUT, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return run.stdout if run.returncode == 0 else None


def _tree_sha256(root: Path, paths) -> str:
    """sha256 over (relative path, file sha256) of the given files, in sorted order."""
    digest = hashlib.sha256()
    for path in sorted(paths, key=lambda p: p.relative_to(root).as_posix()):
        digest.update(f"{path.relative_to(root).as_posix()}\0{file_sha256(path)}\n".encode())
    return digest.hexdigest()


def _source_files(folder: Path) -> list[Path]:
    """Every file under a folder except Python's byte-code caches."""
    return [
        p for p in folder.rglob("*") if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"
    ]


def code(workflow_dir) -> dict:
    """Git commit and dirty flag of the workflow's checkout, and content hashes of the code.

    The dirty flag counts tracked files only (``git status --untracked-files=no``); the two
    hashes say what ran even when the checkout is dirty or not a git checkout:
    ``qvm_source_sha256`` covers every file of the installed ``qvm`` package (its sub-packages,
    schemas and templates included), ``workflow_sha256`` the Snakefile and ``workflow/``.
    """
    workflow_dir = Path(workflow_dir).resolve()
    commit = _git(["rev-parse", "HEAD"], workflow_dir)
    status = _git(["status", "--porcelain", "--untracked-files=no"], workflow_dir) if commit else None
    package = Path(__file__).resolve().parents[1]
    workflow_files = [workflow_dir / "Snakefile"] if (workflow_dir / "Snakefile").is_file() else []
    if (workflow_dir / "workflow").is_dir():
        workflow_files += _source_files(workflow_dir / "workflow")
    return {
        "git_commit": commit.strip() if commit else None,
        "git_dirty": bool(status.strip()) if status is not None else None,
        "qvm_source_sha256": _tree_sha256(package, _source_files(package)),
        "workflow_sha256": _tree_sha256(workflow_dir, workflow_files) if workflow_files else None,
    }


def host() -> dict:
    """Machine and process of the run (the pid tells a live run from an interrupted one)."""
    return {
        "hostname": socket.gethostname(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "pid": os.getpid(),
        "workdir": str(Path.cwd()),
    }


def vehicle(path) -> dict:
    """The vehicle file as it was read: path, sha256 and its content (every key, as written)."""
    path = Path(path)
    if not path.is_file():
        return {"path": str(path), "sha256": None, "data": None}
    return {"path": str(path), "sha256": file_sha256(path), "data": yaml.safe_load(path.read_text())}


def qualified_name(function) -> str:
    """``module.qualname`` of a function object, e.g. ``qvm.sensitivity.sobol.sobol_indices``."""
    return f"{function.__module__}.{function.__qualname__}"


def sampling(config: dict) -> dict:
    """The Sobol design and analysis of a study: functions, SALib version, seeds and sizes.

    ``sampler`` and ``analyzer`` are ``{"function", "calls", "SALib"}``: the qvm function that
    ran (named from the function object), the SALib functions it calls and SALib's version; the
    analyzer calls none, and its ``estimators`` are the SALib estimators it computes.
    ``samples_per_speed`` and ``chunks_per_speed`` follow from ``n_base`` and ``chunk_size``.
    """

    salib = _version("SALib")
    sobol = config.get("sobol", {})
    out = {
        "sampler": {"function": qualified_name(sobol_design), "calls": list(SAMPLER_CALLS), "SALib": salib},
        "analyzer": {
            "function": qualified_name(sobol_indices),
            "calls": list(ANALYZER_CALLS),
            "estimators": list(ANALYZER_ESTIMATORS),
            "SALib": salib,
        },
        **{key: sobol.get(key) for key in _SOBOL_KEYS},
    }
    if sobol.get("n_base") and sobol.get("chunk_size"):
        # a grouped vehicle file's design has N (2G + 2) runs for G groups
        factors = load_vehicle(config["vehicle"]).n_factors if config.get("vehicle") else len(PARAMETER_NAMES)
        n = n_sobol_samples(sobol["n_base"], factors, bool(sobol.get("second_order")))
        out["samples_per_speed"] = n
        out["chunks_per_speed"] = -(-n // sobol["chunk_size"])
    return out
