"""Where a workflow's study config came from, and its resolution from those sources.

Snakemake builds ``config`` from layers, each merged into the ones before by
``snakemake.utils.update_config`` (recursive: a mapping merges key by key, a list or a scalar
replaces what was there): the Snakefile's ``configfile:`` (``config/config.yaml``), then each
``--configfile`` in the order given, then the ``--config`` overrides. Two things follow that
the workflow corrects with what is here, in :func:`qvm.stages.checks.resolve` (called from
``workflow/rules/common.smk``):

- ``--config`` values are parsed with YAML's BaseLoader below the top level, so
  ``speeds_kmh=[20,40]`` arrives as ``['20', '40']``; the overrides are typed by the schema
  (:func:`qvm.schemas.typed_strings`) and merged again. Only the overrides: a string in a
  config file is what its author wrote, typed by a full YAML parser, and stays refused.
- the merged config no longer says which layer set a key; :class:`ConfigSources` does, so a
  message names the file (or ``--config``) a bad value came from rather than every file read.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping, Sequence

from qvm import schemas
from qvm.study.errors import ConfigError

__all__ = ["OVERRIDES", "ConfigError", "ConfigSources", "repeated_flags", "workflow_sources"]

OVERRIDES = "--config"  # the label of the command-line overrides in messages


def _merge(config: dict, overrides: Mapping) -> None:
    """Merge ``overrides`` into ``config`` in place, exactly as Snakemake merges its layers."""
    from snakemake.utils import update_config  # snakemake is loaded only where it merges

    update_config(config, overrides)


def _shown(path) -> str:
    """A config file's path as a user would type it: relative to the working directory if inside."""
    relative = os.path.relpath(os.path.abspath(path))
    return str(path) if relative.startswith("..") else relative


def read_config_file(path) -> dict:
    """A study config file's content, a mapping; refused naming the file otherwise.

    Read by :func:`qvm.schemas.read_yaml_file`: not text, not YAML, an alias, a key twice or a
    ``!!python`` tag is refused, as is a file that holds no mapping (empty, a list, a string).

    Raises
    ------
    ConfigError
        One line naming the file.
    """
    try:
        content = schemas.read_yaml_file(path, "config file")
    except schemas.YamlFileError as exc:
        raise ConfigError(str(exc)) from None
    if not isinstance(content, dict):
        got = "an empty file" if content is None else f"a {type(content).__name__}"
        raise ConfigError(
            f"{_shown(path)}: expected a mapping of study keys (study: ..., vehicle: ...); got {got}"
        )
    return content


def _labelled(value, label: str):
    """``value`` with every leaf (anything but a mapping) replaced by ``label``."""
    if isinstance(value, Mapping):
        return {key: _labelled(item, label) for key, item in value.items()}
    return label


class ConfigSources:
    """The layers of a merged config, lowest precedence first, and which one set each key.

    Parameters
    ----------
    layers : sequence of (str, Mapping)
        ``(label, content)`` of each layer in the order merged: a config file's shown path and
        its parsed content, and last :data:`OVERRIDES` with the ``--config`` mapping.
    """

    def __init__(self, layers: Sequence[tuple[str, Mapping]]):
        self.layers = [(label, content) for label, content in layers]
        self._origins: dict = {}
        for label, content in self.layers:
            _merge(self._origins, _labelled(content, label))

    @classmethod
    def read(cls, files=(), overrides=None, *, as_given=False) -> ConfigSources:
        """The config files in the order Snakemake merged them, then the ``--config`` overrides.

        Each file is read by :func:`read_config_file` (refused with a :class:`ConfigError`) and
        labelled by its path relative to the working directory (Snakemake's are absolute), or
        with ``as_given`` as it was given (``qvm check``: as the user typed it)."""
        layers = [(str(path) if as_given else _shown(path), read_config_file(path)) for path in files]
        if overrides:
            layers.append((OVERRIDES, dict(overrides)))
        return cls(layers)

    def merged(self) -> dict:
        """The config the layers make, merged as Snakemake merges them (before :func:`resolve`)."""
        config: dict = {}
        for _, content in self.layers:
            _merge(config, copy.deepcopy(dict(content)))
        return config

    @property
    def overrides(self) -> dict:
        """The ``--config`` overrides as they came (empty without any)."""
        return next((dict(content) for label, content in self.layers if label == OVERRIDES), {})

    def __str__(self) -> str:
        return ", ".join(label for label, _ in self.layers) or "config"

    def origin(self, key: str) -> list[str]:
        """The layers that set the dotted ``key`` (for a mapping, anything in it), in merge order.

        A list is set whole by one layer, so ``road.bumps.0.length`` comes from the layer that set
        ``road.bumps``. Empty if no layer set it: its value is the schema's default, or missing.
        """
        node = self._origins
        for part in key.split("."):
            if isinstance(node, str):
                return [node]
            if not isinstance(node, Mapping) or part not in node:
                return []
            node = node[part]
        if isinstance(node, str):
            return [node]
        found = set(_labelled_leaves(node))
        return [label for label, _ in self.layers if label in found]

    def label(self, *keys: str) -> str:
        """Where the values of ``keys`` came from, for the start of a message.

        One source for all: its label (``config/studies/x.yaml``, ``--config``); several: each
        with its keys (``config/config.yaml (simulation.dt, road.length); --config (speeds_kmh)``,
        ``default`` where no layer set the key); none set any: every layer, in merge order. A
        single layer is named alone: every value is its own or the schema's default.
        """
        if len(self.layers) == 1:
            return self.layers[0][0]
        found = [self.origin(key) for key in keys]
        if not any(found):
            return str(self)
        grouped: dict[str, list[str]] = {}  # the source(s) -> their keys, in the order of keys
        for key, labels in zip(keys, found, strict=True):
            grouped.setdefault(", ".join(labels) or "default", []).append(key)
        if len(grouped) == 1 and all(found):
            return next(iter(grouped))
        return "; ".join(f"{source} ({', '.join(names)})" for source, names in grouped.items())


def workflow_sources(workflow) -> ConfigSources:
    """The layers a running Snakemake workflow merged into ``config``, lowest first.

    No public interface in Snakemake 9.x says which is which; these reads are those of
    ``workflow/rules/common.smk`` (pinned by tests/test_config_overrides.py):
    ``workflow.configfiles`` (every config file read: the ``--configfile`` ones, then the
    Snakefile's), ``workflow.overwrite_configfiles`` (the ``--configfile`` ones),
    ``workflow.config_settings.config`` (the ``--config`` overrides as Snakemake parsed them) and
    ``workflow.config_settings.replace_workflow_config``.
    """
    settings = workflow.config_settings
    given = list(workflow.overwrite_configfiles)
    own = [] if settings.replace_workflow_config else workflow.configfiles[len(given) :]
    return ConfigSources.read([*own, *given], settings.config)


# Snakemake's flags whose values (nargs) a second occurrence replaces: argparse's "store" keeps
# the last, so `--configfile a.yaml --configfile b.yaml` reads b.yaml alone
REPEATABLE_FLAGS = {"--configfile": ("--configfile", "--configfiles"), "--config": ("--config", "-C")}


def repeated_flags(argv) -> list[str]:
    """A warning for each of Snakemake's ``--configfile`` and ``--config`` given more than once in
    ``argv`` (the command line, ``sys.argv``), whose earlier values Snakemake drops silently.

    Returns
    -------
    list of str
        One line each, naming what is dropped and the form that keeps all; empty if none.
    """
    argv = list(argv)
    found = []
    for name, spellings in REPEATABLE_FLAGS.items():
        groups = []  # the values after each occurrence, up to the next option
        for i, token in enumerate(argv):
            flag, _, inline = token.partition("=") if token.startswith("--") else (token, "", "")
            if flag in spellings:
                values = [inline] if inline else []
                for value in argv[i + 1 :]:
                    if value.startswith("-"):
                        break
                    values.append(value)
                groups.append(values)
        if len(groups) > 1:
            dropped = " ".join(v for values in groups[:-1] for v in values)
            every = " ".join(v for values in groups for v in values)
            found.append(
                f"{name} given {len(groups)} times: Snakemake keeps only the last ({' '.join(groups[-1])}) and "
                f"drops {dropped}; expected one {name} with all of them: {name} {every}"
            )
    return found


def _labelled_leaves(node):
    for item in node.values():
        if isinstance(item, Mapping):
            yield from _labelled_leaves(item)
        else:
            yield item
