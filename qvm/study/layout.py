"""Names in the results layout (``results/<study>/``) that more than one layer writes or reads."""

import re

__all__ = [
    "MAX_CHUNKS",
    "SPEED_LABEL_PATTERN",
    "speed_label",
    "speed_label_problem",
    "oat_speeds",
    "oat_figure_name",
]

# chunk ids of the Sobol parts are four digits (part-0000.parquet; the workflow's wildcard)
MAX_CHUNKS = 9999
# a speed label in a file name (the workflow's wildcard constraint of {speed})
SPEED_LABEL_PATTERN = r"[0-9]+(\.[0-9]+)?"


def speed_label(speed) -> str:
    """Speed as it appears in file names: 10, 20, 40, 12.5. [km/h]"""
    return f"{float(speed):g}"


def oat_speeds(oat: dict) -> list[float]:
    """The speeds of the one-at-a-time stage, ``oat.speed_kmh`` (one number or a list) as a list. [km/h]"""
    value = oat["speed_kmh"]
    return [float(v) for v in value] if isinstance(value, (list, tuple)) else [float(value)]


def oat_figure_name(base: str, speed, speeds) -> str:
    """File stem of a one-at-a-time figure (Figs 12-14): ``base`` at the first of ``speeds``, as
    the paper's, and ``<base>_v<speed>`` at the others."""
    return base if float(speed) == float(speeds[0]) else f"{base}_v{speed_label(speed)}"


def speed_label_problem(speeds) -> str | None:
    """Why ``speeds`` cannot name their files, or None: a label with an exponent (1e-05, not
    matched by the workflow's wildcard) or that does not give the speed back (two speeds that
    share a label would write one file). [km/h]"""
    seen = {}
    for speed in speeds:
        label = speed_label(speed)
        if not re.fullmatch(SPEED_LABEL_PATTERN, label):
            return f"{speed!r} km/h is labelled {label!r} in file names, which must be plain decimals"
        if float(label) != float(speed):
            twin = f" as is {seen[label]!r}" if label in seen else ""
            return (
                f"{speed!r} km/h is labelled {label!r} in file names (6 significant digits){twin}; "
                "that label is another speed"
            )
        seen[label] = speed
    return None
