"""What a figure job imports: what it draws with, not every figure's modules (issue 14).

Each job's script is a separate interpreter whose imports are start-up time paid on every run; the
figures need matplotlib's Figure and Agg, pandas and pyarrow, not pyplot (0.3 s: its figure
registry and backend machinery), nor scipy (the ride and road modules), nor numba (the solver).
Checked on ``sys.modules`` after the imports, not on a time.
"""

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "workflow" / "scripts"
# the plot module each job draws with (imported inside the qvm.stages.figures functions it calls)
DRAWN_WITH = {
    "sobol_figures.py": ["qvm.plots.sobol", "qvm.plots.distributions"],
    "sobol_time_figures.py": ["qvm.plots.time_indices"],
    "paper_figures.py": ["qvm.plots.paper"],
}
NOT_IMPORTED = {"matplotlib.pyplot", "scipy", "numba"}
# qvm.road imports scipy.fft (for its ISO 8608 roads) when imported: the paper script's road label
MAY_IMPORT_SCIPY = {"paper_figures.py"}


def _script_imports(script: Path) -> list[str]:
    """The modules a script imports at its top level."""
    found = []
    for node in ast.parse(script.read_text()).body:
        if isinstance(node, ast.Import):
            found += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            found.append(node.module)
    return found


@pytest.mark.parametrize("script", sorted(DRAWN_WITH))
def test_a_figure_job_imports_neither_pyplot_nor_numba(script):
    modules = _script_imports(SCRIPTS / script) + DRAWN_WITH[script]
    code = (
        "import importlib, json, sys\n"
        f"for name in {modules!r}: importlib.import_module(name)\n"
        f"print(json.dumps(sorted(m for m in {sorted(NOT_IMPORTED)!r} if m in sys.modules)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    allowed = {"scipy"} if script in MAY_IMPORT_SCIPY else set()
    assert set(json.loads(out.stdout)) <= allowed


def test_qvm_plots_imports_a_figure_module_on_first_use():
    code = (
        "import json, sys, qvm.plots as plots\n"
        "before = 'qvm.plots.ride' in sys.modules\n"
        "plots.sobol_indices_figure\n"
        "print(json.dumps([before, 'qvm.plots.sobol' in sys.modules, 'qvm.plots.ride' in sys.modules]))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == [False, True, False]


def test_qvm_plots_names_what_it_has():
    import qvm.plots

    for name in qvm.plots.__all__:
        assert callable(getattr(qvm.plots, name)) or name == "LABELS"
    with pytest.raises(AttributeError, match="no_such_figure"):
        qvm.plots.no_such_figure  # noqa: B018
