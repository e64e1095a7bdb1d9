"""Names in the results layout (``results/<study>/``) that more than one layer writes or reads."""

__all__ = ["speed_label", "oat_speeds", "oat_figure_name"]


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
