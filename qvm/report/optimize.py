"""The optimize stage's section of summary.md (``templates/optimize_section.md.j2``).

:func:`optimize_context` reads each problem's ``decision.json`` and ``pareto.parquet`` under
``results/<study>/optimize/`` into plain rows for the template; None without an optimize stage.
"""

from __future__ import annotations

import json
from pathlib import Path

from qvm.measures.columns import ALL_METRIC_UNITS
from qvm.store import read_table
from qvm.vehicle.parameters import PARAMETER_UNITS

__all__ = ["optimize_context"]


def _unit(name):
    return PARAMETER_UNITS.get(name) or ALL_METRIC_UNITS.get(name, "")


def optimize_context(study_dir) -> list[dict] | None:
    """One row per design problem (sorted by name): its decision record, the front's extremes and
    knee as design rows, the units of the columns; None when the study has no optimize folder."""
    root = Path(study_dir) / "optimize"
    if not root.is_dir():
        return None
    problems = []
    for path in sorted(root.glob("*/decision.json")):
        record = json.loads(path.read_text())
        front = read_table(path.parent / "pareto.parquet")
        columns = [
            *record["vary"],
            *dict.fromkeys(record["objectives"] + [c for c in front.columns if c in ALL_METRIC_UNITS]),
        ]
        rows = []
        if len(front):
            picks = {
                "least " + record["objectives"][0]: 0,
                "least " + record["objectives"][-1]: len(front) - 1,
            }
            if record["knee"] is not None:
                picks["knee"] = record["knee"]
            for label, i in picks.items():
                rows.append({"label": label, "cells": [float(front[c].iloc[i]) for c in columns]})
        rows.append(
            {"label": "reference", "cells": [record["reference"].get(c, float("nan")) for c in columns]}
        )
        problems.append(record | {"columns": [(c, _unit(c)) for c in columns], "rows": rows})
    return problems or None
