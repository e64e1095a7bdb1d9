"""Decisions, not just points: the front's knee and the reference design against the front.

The knee is the front's high trade-off point (pymoo's ``HighTradeoffPoints`` on the objectives
normalised by the front: the design that loses most in the other objectives per unit gained
when left); where no point stands out (or with fewer than four designs), the compromise of
equal pseudo-weights (pymoo's ``PseudoWeights``). The reference design, the vehicle file's
values of the design variables, is evaluated like any candidate and placed against the front:
dominated or not, by which front design (the one that improves every objective by the largest
least share), by how much in each objective, and a one-line verdict.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from qvm.measures.columns import ALL_METRIC_UNITS, format_number
from qvm.optimize.evaluate import Evaluator
from qvm.vehicle.parameters import PARAMETER_UNITS

__all__ = ["knee", "Placement", "place_reference", "verdict", "Decision", "decide"]

MIN_KNEE_DESIGNS = 4  # fewer designs than this: no neighbourhood to judge a trade-off by


def _normalised(F):
    F = np.atleast_2d(np.asarray(F, dtype=float))
    ideal, nadir = F.min(axis=0), F.max(axis=0)
    return (F - ideal) / np.where(nadir > ideal, nadir - ideal, 1.0)


def knee(F) -> tuple[int | None, str]:
    """Index of the front's knee in F (n, m) and how it was chosen.

    Returns
    -------
    index : int or None
        None for an empty front; 0 for one objective or one design.
    method : str
        ``high trade-off`` or ``equal pseudo-weights`` (or ``single design``).
    """
    F = np.atleast_2d(np.asarray(F, dtype=float))
    if F.shape[0] == 0:
        return None, "no design"
    if F.shape[1] == 1 or F.shape[0] == 1:
        return int(np.argmin(F[:, 0])), "single design"
    Fn = _normalised(F)
    if F.shape[0] >= MIN_KNEE_DESIGNS:
        with warnings.catch_warnings():
            # pymoo imports scipy.spatial.ckdtree (deprecated there); a trade-off of a point
            # against itself is 0/0, NaN, and skipped by pymoo
            warnings.simplefilter("ignore")
            from pymoo.mcdm.high_tradeoff import HighTradeoffPoints  # on use: pymoo

            found = HighTradeoffPoints().do(Fn)
        if found is not None and len(found):
            found = np.atleast_1d(found)
            return int(found[np.argmin(np.linalg.norm(Fn[found], axis=1))]), "high trade-off"
    from pymoo.mcdm.pseudo_weights import PseudoWeights  # pymoo: 2.4 s to import, only when deciding

    index = PseudoWeights(np.full(F.shape[1], 1.0 / F.shape[1])).do(Fn)
    return int(np.atleast_1d(index)[0]), "equal pseudo-weights"


@dataclass
class Placement:
    """The reference design against the front.

    Attributes
    ----------
    dominated : bool
        Some front design is at least as good in every objective and better in one.
    feasible : bool
        The reference meets every constraint.
    by : int or None
        Index of the front design chosen to compare with: the dominating one with the largest
        least relative improvement, else the nearest in the normalised objectives.
    change : dict of str to float
        Relative change of each objective from the reference to that design, (F_front - F_ref) / F_ref. [-]
    """

    dominated: bool
    feasible: bool
    by: int | None
    change: dict


def place_reference(front_F, reference_F, objectives, feasible=True) -> Placement:
    """Place the reference design's objectives (m,) against the front's (n, m)."""
    F = np.atleast_2d(np.asarray(front_F, dtype=float))
    ref = np.asarray(reference_F, dtype=float).ravel()
    if F.shape[0] == 0:
        return Placement(False, bool(feasible), None, {})
    dominating = np.flatnonzero(np.all(F <= ref, axis=1) & np.any(F < ref, axis=1))
    # relative to the reference; an objective the reference has at 0 (contact_loss_s): absolute
    scale = np.where(ref != 0, np.abs(ref), 1.0)
    relative = (F - ref) / scale
    if dominating.size:
        by = int(dominating[np.argmax((-relative[dominating]).min(axis=1))])
    else:
        both = np.vstack([F, ref])
        lo, hi = both.min(axis=0), both.max(axis=0)
        span = np.where(hi > lo, hi - lo, 1.0)
        by = int(np.argmin(np.linalg.norm((F - ref) / span, axis=1)))
    change = {name: float(relative[by, j]) for j, name in enumerate(objectives)}
    return Placement(bool(dominating.size), bool(feasible), by, change)


def _value(name, value):
    unit = PARAMETER_UNITS.get(name) or ALL_METRIC_UNITS.get(name, "")
    unit = "" if unit in ("", "1") else f" {unit}"
    return f"{name} = {format_number(value)}{unit}"


def verdict(vary, front_X, reference_x, objectives, placement: Placement, knee_index) -> str:
    """One line an engineer can act on, e.g. where the reference damping sits against the front."""
    X = np.atleast_2d(np.asarray(front_X, dtype=float))
    if X.shape[0] == 0:
        return "no feasible design found: relax the constraints or widen the bounds"
    parts = []
    first = 0  # the front is sorted by the first objective: row 0 is its optimum
    for j, name in enumerate(vary):
        ratio = reference_x[j] / X[first, j]
        lo, hi = X[:, j].min(), X[:, j].max()
        where = "above" if reference_x[j] > hi else "below" if reference_x[j] < lo else "within"
        span = (
            f"the front's value {format_number(lo)}"
            if format_number(lo) == format_number(hi)
            else f"the front's range {format_number(lo)}-{format_number(hi)}"
        )
        parts.append(
            f"reference {_value(name, reference_x[j])} is {ratio:.2g}x the {objectives[0]} optimum "
            f"({format_number(X[first, j])}) and {where} {span}"
        )
    line = "; ".join(parts)
    if placement.by is not None:
        changes = ", ".join(f"{name} {100 * placement.change[name]:+.1f} %" for name in objectives)
        target = ", ".join(_value(name, X[placement.by, j]) for j, name in enumerate(vary))
        if placement.dominated:
            line += f". It is dominated: {target} gives {changes}"
        else:
            line += f". It is not dominated; the nearest front design {target} gives {changes}"
    if not placement.feasible:
        line += " (the reference violates a constraint)"
    if knee_index is not None and len(objectives) > 1:
        line += "; knee " + ", ".join(_value(name, X[knee_index, j]) for j, name in enumerate(vary))
    return line + "."


@dataclass
class Decision:
    """The knee, the reference design's evaluation and placement, and the verdict of a result.

    Attributes
    ----------
    knee : int or None
        Row of the knee in the result's front.
    knee_method : str
    reference : dict of str to float
        The reference design's variables and metrics (the same evaluation as every candidate).
    placement : Placement
    verdict : str
    """

    knee: int | None
    knee_method: str
    reference: dict
    placement: Placement
    verdict: str


def decide(result) -> Decision:
    """The decisions of an :class:`qvm.optimize.algorithms.OptimizationResult`."""

    problem = result.problem
    ref_x = problem.reference_x
    evaluation = Evaluator(problem)(ref_x[None, :])
    reference = {name: float(ref_x[j]) for j, name in enumerate(problem.vary)}
    reference |= {name: float(evaluation.metrics[name][0]) for name in problem.metrics}
    reference |= {text: float(p[0]) for text, p in evaluation.probabilities.items()}
    F = result.F if len(result.X) else np.empty((0, len(problem.objectives)))
    index, method = knee(F)
    placement = place_reference(
        F,
        evaluation.objectives(problem)[0],
        problem.objectives,
        feasible=bool(evaluation.feasible(problem)[0]),
    )
    line = verdict(problem.vary, result.X, ref_x, problem.objectives, placement, index)
    return Decision(index, method, reference, placement, line)
