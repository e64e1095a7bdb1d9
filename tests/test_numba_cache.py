"""The kernels' on-disk numba cache (qvm.kernels.cache): fresh after an edit, reused otherwise.

Each check runs a new interpreter on a temporary copy of the package, as a user's next
session would, and calls :func:`qvm.measures.outputs.fill_channels`: a cached kernel of
``qvm/measures/outputs.py`` that inlines the force laws of ``qvm/vehicle/forces.py``, the case a cache keyed
on the kernel's own file gets wrong.
"""

from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import qvm
from qvm.kernels import cache

PACKAGE = Path(qvm.__file__).parent

# prints the contact function of one sample and the kernel's cache hits and misses
PROBE = """
import json, numpy as np
from qvm.measures import outputs
params = np.array([[20000.0, 1500.0, 200000.0, 400.0, 50.0]])
states = np.zeros((1, 1, 4))
out = np.empty((11, 1, 1))
outputs.fill_channels(params, np.array([0.01]), states, True, np.zeros(2), np.zeros(3),
                      np.full(6, np.inf), False, out)
stats = outputs.fill_channels.stats
print(json.dumps({"contact": out[10, 0, 0], "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""


def _probe(root):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}  # the in-tree cache
    env["PYTHONPATH"] = str(root)
    done = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True, cwd=root
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def _index_files(package):
    return {p: p.stat().st_mtime_ns for p in package.rglob("outputs.fill_channels-*.nbi")}


@pytest.fixture
def package_copy(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "qvm", ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path


def test_an_edit_of_an_inlined_module_recompiles_and_an_unchanged_tree_reuses(package_copy):
    package = package_copy / "qvm"
    first = _probe(package_copy)
    assert first["misses"] == 1 and first["hits"] == 0, first  # compiled and saved
    index = _index_files(package)
    assert len(index) == 1

    again = _probe(package_copy)  # unchanged sources: loaded, index not rewritten
    assert again == {**first, "hits": 1, "misses": 0}
    assert _index_files(package) == index

    forces = package / "vehicle" / "forces.py"
    text = forces.read_text()
    edited = text.replace(
        "return f_static + k_t * (z_r - z_u)", "return 2.0 * (f_static + k_t * (z_r - z_u))"
    )
    assert edited != text
    forces.write_text(edited)
    after = _probe(package_copy)  # outputs.py untouched, forces.py changed: compiled again
    assert after["misses"] == 1 and after["hits"] == 0, after
    assert after["contact"] == 2.0 * first["contact"]  # exact: one more multiplication by 2


def test_a_damaged_cache_entry_is_compiled_again_and_replaced(package_copy):
    package = package_copy / "qvm"
    first = _probe(package_copy)
    (data,) = package.rglob("outputs.fill_channels-*.nbc")
    data.write_bytes(data.read_bytes()[: data.stat().st_size // 2])  # a copy cut short
    again = _probe(package_copy)  # the entry does not load: compiled, not a failure
    assert again == first
    assert _probe(package_copy) == {**first, "hits": 1, "misses": 0}  # and saved whole again


# qvm modules the kernel modules import for their Python-side helpers only: no compiled code
# and no constant of theirs is frozen into a kernel (outputs.metrics' as_batch, base.Problem's Road)
PYTHON_ONLY = {"vehicle.parameters", "road"}


def _qvm_imports(module):
    """The qvm modules that qvm.<module> imports, dotted below qvm (a package stands for itself)."""
    package = module.split(".")[:-1]
    for node in ast.walk(ast.parse((PACKAGE / f"{module.replace('.', '/')}.py").read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(
                    package[: len(package) - node.level + 1] + ([node.module] if node.module else [])
                )
            elif node.module and (node.module == "qvm" or node.module.startswith("qvm.")):
                base = node.module.removeprefix("qvm").removeprefix(".")
            else:
                continue
            for alias in node.names:
                name = f"{base}.{alias.name}" if base else alias.name
                yield name if (PACKAGE / f"{name.replace('.', '/')}.py").is_file() else base
        elif isinstance(node, ast.Import):
            yield from (a.name.removeprefix("qvm.") for a in node.names if a.name.startswith("qvm."))


def test_the_digest_covers_every_qvm_module_the_kernel_modules_import():
    covered = {
        p.relative_to(PACKAGE).with_suffix("").as_posix().replace("/", ".")
        for pattern in cache.KERNEL_SOURCES
        for p in PACKAGE.glob(pattern)
    }
    kernels = {m for m in covered if "@kernel_jit" in (PACKAGE / f"{m.replace('.', '/')}.py").read_text()}
    assert {
        "measures.outputs",
        "vehicle.forces",
        "solve.exact",
        "solve.events",
        "solve.foh",
        "solve.reference",
    } <= kernels
    imported = set()
    for module in kernels:
        for name in _qvm_imports(module):
            imported.add(name)
            assert name in covered or name in PYTHON_ONLY, (
                f"qvm.{module} imports qvm.{name}, which qvm.kernels.cache.KERNEL_SOURCES does not hash"
            )
    assert {
        "kernels.layout",
        "kernels.cache",
        "vehicle.model",
        "measures.columns",
    } <= imported  # the test reads imports
