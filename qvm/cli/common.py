"""What the ``qvm`` verbs share: speed limits from the config schema, units, warnings, tables."""

from __future__ import annotations

import functools
import sys

from qvm import schemas

__all__ = [
    "SPEED_SCHEMA",
    "ISSUED",
    "default_speeds",
    "check_speeds",
    "warn",
    "with_warnings",
    "format_table",
]

# where the study config's schema keeps the bounds of one speed: one set of limits for the
# workflow and the command line
SPEED_SCHEMA = ("properties", "speeds_kmh", "items")
FIRST_COLUMN = 14  # width of a table's first column [characters]
COLUMN = 22  # width of every other column [characters]


def default_speeds() -> list[float]:
    """The study config's default speeds (``speeds_kmh``). [km/h]"""
    return schemas.default("config", "speeds_kmh")


def check_speeds(speeds) -> list[float]:
    """The speeds, each checked against the bounds of ``speeds_kmh`` in the config schema. [km/h]

    Raises
    ------
    ValueError
        Naming ``--speed``, the value, the rule broken and the bounds.
    """
    for speed in speeds:
        found = schemas.errors(speed, "config", *SPEED_SCHEMA)
        if found:
            bounds = functools.reduce(dict.__getitem__, SPEED_SCHEMA, schemas.load("config"))
            rule = "must be finite" if found[0].validator == "type" else found[0].message
            raise ValueError(
                f"--speed {speed:g} km/h: {rule}; a speed must be > "
                f"{bounds['exclusiveMinimum']:g} and <= {bounds['maximum']:g} km/h, the bounds of a "
                "study's speeds_kmh (qvm/schemas/config.schema.yaml)"
            )
    return list(speeds)


# (speed [km/h] or None for every run, message) of each warning of the running command, in order
ISSUED: list[tuple[float | None, str]] = []


def warn(command: str, message, speed=None) -> None:
    """Write a warning of ``qvm COMMAND`` to stderr, one line, and keep it in :data:`ISSUED`.

    Parameters
    ----------
    speed : float, optional
        The speed whose run the warning is about; None: every run (the vehicle, the road). [km/h]
    """
    print(f"qvm {command}: warning: {message}", file=sys.stderr)
    ISSUED.append((speed, str(message)))


def with_warnings(rows, key="speed_kmh") -> list[dict]:
    """``rows`` (one per speed) each with ``warnings``: the messages of :data:`ISSUED` about its speed
    or about every run, for the ``--json`` output."""
    return [{**row, "warnings": [m for s, m in ISSUED if s is None or s == row[key]]} for row in rows]


def _cell(value) -> str:
    if isinstance(value, str):
        return f"  {value}"  # text (a comfort label) last in a row, left-aligned
    return f"{value:>{COLUMN}.6g}"


def format_table(rows, units, first="speed_kmh", first_label="speed [km/h]") -> str:
    """A table: a header of names, a line of units, a row per item, 6 significant digits.

    Parameters
    ----------
    rows : list of dict
        Each holds ``first`` (a number, or None printed as "-") and every key of ``units``.
    units : dict of str to str
        The columns after the first, in order, and their units ("" for none).
    """
    lines = [
        f"{first_label:>{FIRST_COLUMN}}" + "".join(f"{name:>{COLUMN}}" for name in units),
        " " * FIRST_COLUMN
        + "".join(f"{'[' + unit + ']' if unit else '':>{COLUMN}}" for unit in units.values()),
    ]
    for row in rows:
        label = "-" if row[first] is None else f"{row[first]:g}"
        lines.append(f"{label:>{FIRST_COLUMN}}" + "".join(_cell(row[name]) for name in units))
    return "\n".join(lines)
