"""The error every study check raises, and where a key's value came from, for its message."""

__all__ = ["ConfigError"]


class ConfigError(ValueError):
    """A study configuration breaks a rule; the message names the file and the key."""


def _at(where, *keys) -> str:
    """Where the value of ``keys`` came from: a file name, or the source of each key in ``where``."""
    return where.label(*keys) if hasattr(where, "label") else str(where)
