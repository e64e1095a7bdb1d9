"""Names in the results layout (``results/<study>/``) that more than one layer writes or reads."""

__all__ = ["speed_label"]


def speed_label(speed) -> str:
    """Speed as it appears in file names: 10, 20, 40, 12.5. [km/h]"""
    return f"{float(speed):g}"
