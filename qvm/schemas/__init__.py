"""JSON Schemas of qvm's input files, shipped as package data, and the validator that reads them.

``config.schema.yaml``
    The study config (``config/config.yaml``): every key with its type, unit, bounds and default.
``vehicle.schema.yaml``
    The vehicle file (``config/vehicles/*.yaml``): name, source, parameters, ranges, suspension.

:func:`read_yaml_file` (and :func:`read_yaml` for text) is the one reader of qvm's YAML input
files, study configs and vehicle files alike: PyYAML's safe loader (no ``!!python`` tag builds an
object) with three refusals it does not make, each a :class:`YamlFileError` of one line naming
the file and the line: a file that is not UTF-8 text, an alias (``*name``; a few hundred bytes of
nested aliases expand to gigabytes, and no key of these files needs one) and a key given twice in
one mapping (YAML keeps the last one silently).

The files are read with :mod:`importlib.resources`, so an installed qvm (``pip install .``, not
only an editable checkout) validates outside the repository.

:mod:`jsonschema` does the validation. Two extensions, both documented jsonschema interfaces:
defaults are filled in while validating (``validators.extend`` of ``properties``, the recipe of
the jsonschema FAQ), and the type checker is stricter than JSON's: a ``number`` is finite (a
YAML ``.nan`` passes every bound, as ``nan <= 0`` and ``nan > 3600`` are both false) and an
``integer`` is written without a decimal point (JSON takes ``64.0`` as an integer; Python code
downstream does not). What a schema cannot say (a range that contains its reference, a duration
that is a whole number of steps) is checked by the module that reads the file.

The bottom layer with :mod:`qvm.kernels`: it imports no other part of qvm, so that every
layer that reads a file can validate it.
"""

from __future__ import annotations

import collections
import copy
import functools
import math
import numbers
import re
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

import jsonschema
import yaml

__all__ = [
    "SCHEMA_NAMES",
    "PlausibilityWarning",
    "YamlFileError",
    "read_yaml",
    "read_yaml_file",
    "load",
    "errors",
    "default",
    "describe",
    "typed_strings",
]

SCHEMA_NAMES = ("config", "vehicle")


def _finite_number(checker, instance):
    if isinstance(instance, bool) or not isinstance(instance, numbers.Real):
        return False
    return math.isfinite(instance)


def _integer(checker, instance):
    return isinstance(instance, numbers.Integral) and not isinstance(instance, bool)


def _fill_defaults(validate_properties):
    def properties(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, sub in properties.items():
                if "default" in sub:
                    instance.setdefault(name, copy.deepcopy(sub["default"]))
        yield from validate_properties(validator, properties, instance, schema)

    return properties


_Base = jsonschema.Draft202012Validator
_Validator = jsonschema.validators.extend(
    _Base,
    {"properties": _fill_defaults(_Base.VALIDATORS["properties"])},
    type_checker=_Base.TYPE_CHECKER.redefine_many({"number": _finite_number, "integer": _integer}),
)


class PlausibilityWarning(UserWarning):
    """A value is valid but implausible for a road vehicle or road, most likely a unit slip.

    Raised by the vehicle files (:mod:`qvm.vehicle.parameters`) and road profiles
    (:mod:`qvm.road.profile`) alike, so it lives at the bottom layer; a study refuses it unless
    its config accepts it (``accept_implausible_units``), the command line warns."""


class YamlFileError(ValueError):
    """A YAML input file cannot be read: not text, not YAML, an alias, a key twice; one line."""


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, reading 2.0e5 as a float as YAML 1.2 does (1.1 wants 2.0e+5), and
    refusing aliases and repeated keys (:func:`read_yaml`)."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.MarkedYAMLError(
                problem=f"an alias (*{event.anchor}) is not accepted in qvm's input files; "
                "expected each value written out",
                problem_mark=event.start_mark,
            )
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, (str, int, float, bool)) and key in seen:
                raise yaml.MarkedYAMLError(
                    problem=f"key {key!r} appears twice in one mapping (first on line {seen[key] + 1}); "
                    "expected each key once (YAML would keep the last silently)",
                    problem_mark=key_node.start_mark,
                )
            if isinstance(key, (str, int, float, bool)):
                seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def _one_line(exc: yaml.YAMLError) -> str:
    """A YAML error as one line: what broke, and where (line and column, from 1)."""
    if not isinstance(exc, yaml.MarkedYAMLError):
        return " ".join(str(exc).split())
    parts = []
    for text, mark in ((exc.context, exc.context_mark), (exc.problem, exc.problem_mark)):
        if text:
            parts.append(text + (f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""))
    if "constructor for the tag" in (exc.problem or ""):
        parts.append("expected plain values (a tag such as !!python builds objects, which qvm does not read)")
    return " ".join("; ".join(parts).split())


def read_yaml(text: str, where: str = "YAML text"):
    """Parse one YAML document of a qvm input file, safely.

    Parameters
    ----------
    text : str
    where : str
        Names the source (a file path) in messages.

    Returns
    -------
    object
        What the document holds (None for an empty one): mappings, lists, strings, numbers,
        booleans, dates, as PyYAML's safe loader builds them.

    Raises
    ------
    YamlFileError
        ``"<where>: not valid YAML: ..."`` on one line: a syntax error, a tag the safe loader has
        no constructor for (``!!python/...``), an alias, or a key twice in one mapping.
    """
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        raise YamlFileError(f"{where}: not valid YAML: {_one_line(exc)}") from None


def read_yaml_file(path, what: str = "YAML file"):
    """Read and parse a YAML input file with :func:`read_yaml`.

    Parameters
    ----------
    path : path-like
    what : str
        What the file should be (``"config file"``, ``"vehicle file"``), for the messages.

    Raises
    ------
    YamlFileError
        The file missing or unreadable, not UTF-8 text (a binary file), or what :func:`read_yaml` refuses.
    """
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise YamlFileError(f"{path}: {what} not found") from None
    except OSError as exc:
        raise YamlFileError(f"{path}: cannot read the {what}: {exc.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise YamlFileError(
            f"{path}: not a text file: byte {exc.object[exc.start]:#04x} at offset {exc.start} is not "
            f"UTF-8; expected a {what} in YAML"
        ) from None
    if "\x00" in text:
        raise YamlFileError(
            f"{path}: not a text file: a NUL byte at offset {text.index(chr(0))}; expected a {what} in YAML"
        )
    return read_yaml(text, str(path))


@functools.cache
def load(name: str) -> dict:
    """The schema ``name`` (one of :data:`SCHEMA_NAMES`) as a mapping; do not modify it."""
    if name not in SCHEMA_NAMES:
        raise KeyError(f"unknown schema {name!r}; valid: {list(SCHEMA_NAMES)}")
    text = resources.files(__name__).joinpath(f"{name}.schema.yaml").read_text()
    # libyaml's parser where PyYAML has it (the same safe constructors): the pure-Python one took
    # 0.15 s a schema, paid by every workflow start and every job that reads a vehicle file
    return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))  # noqa: S506


def errors(instance, name: str, *at: str) -> list[jsonschema.ValidationError]:
    """Validate ``instance`` against schema ``name``, filling defaults in place.

    Parameters
    ----------
    instance : object
        The parsed file (or a part of it, see ``at``).
    name : str
        One of :data:`SCHEMA_NAMES`.
    *at : str
        Keys of a sub-schema to validate against instead of the whole one, e.g.
        ``("properties", "parameters")``; its ``$ref`` still resolve against the whole schema.

    Returns
    -------
    list of jsonschema.ValidationError
        Every error, the shallowest first and, at one key, a wrong type before a broken bound.
    """
    validator = _Validator(load(name))
    if at:
        validator = validator.evolve(schema=functools.reduce(dict.__getitem__, at, load(name)))
    found = [_alternative(error) for error in validator.iter_errors(instance)]
    return sorted(found, key=_order)


def _alternative(error):
    """For a key with alternatives (``oneOf``: a number or a list), the error of the alternative the
    value was meant as (jsonschema's best_match: ``-10`` breaks the number's bound, not "valid under
    none"), keeping the key's description where the alternative has none."""
    if error.validator not in ("oneOf", "anyOf") or not error.context:
        return error
    best = jsonschema.exceptions.best_match([error])
    # detached from the alternatives, its path the whole path (a caller may prefix it, as the fleet's)
    path, schema_path = collections.deque(best.absolute_path), collections.deque(best.absolute_schema_path)
    best.path = best.relative_path = path  # jsonschema keeps both names of one deque
    best.schema_path = best.relative_schema_path = schema_path
    best.parent = None
    if "description" in error.schema and "description" not in best.schema:
        best.schema = {**best.schema, "description": error.schema["description"]}
    return best


def _order(error):
    path = [(0, key) if isinstance(key, int) else (1, str(key)) for key in error.absolute_path]
    return len(path), path, error.validator != "type"


def default(name: str, *keys: str):
    """The default the schema ``name`` gives the key at ``keys``, e.g. ``default("config", "simulation", "dt")``."""
    schema = load(name)
    for key in keys:
        schema = schema["properties"][key]
    return copy.deepcopy(schema["default"])


def typed_strings(instance, name: str):
    """A copy of ``instance`` with each string typed where schema ``name`` wants a number or a boolean.

    For values that lost their types on the way in: Snakemake's ``--config`` parses each value
    with YAML's BaseLoader, so ``speeds_kmh=[20,40]`` arrives as ``['20', '40']`` and
    ``simulation={dt: 0.002}`` as ``{'dt': '0.002'}``. Where the key's schema says ``integer``,
    a string of digits becomes an int; ``number``, an int or else a float (``"20"`` -> 20, as
    the same value written in a file would be, so the speed labels of file names do not change);
    ``boolean``, ``true`` / ``false`` in any case. A key whose schema allows a string, an unknown
    key and a string that does not parse are kept as they came, for the validator to name.

    Parameters
    ----------
    instance : object
        A mapping, list or scalar shaped like (part of) a file of schema ``name``.
    name : str
        One of :data:`SCHEMA_NAMES`.
    """
    return _typed(instance, load(name), load(name))


def _typed(value, schema, root):
    if "$ref" in schema:  # a local reference, "#/properties/road"
        schema = functools.reduce(dict.__getitem__, schema["$ref"].lstrip("#/").split("/"), root)
    alternatives = schema.get("oneOf") or schema.get("anyOf")
    if alternatives:  # a number or a list (oat.speed_kmh): the alternative of the value's shape
        shape = "array" if isinstance(value, list) else "object" if isinstance(value, Mapping) else None
        fits = [alt for alt in alternatives if shape in _types(alt)] if shape else []
        if fits:
            return _typed(value, fits[0], root)
        if isinstance(value, str):
            kinds = [kind for alt in alternatives for kind in _types(alt)]
            return value if "string" in kinds else _parsed(value, kinds)
    if isinstance(value, str):
        kinds = _types(schema)
        return value if "string" in kinds else _parsed(value, kinds)
    if isinstance(value, Mapping):
        properties = schema.get("properties", {})
        others = schema.get("additionalProperties")  # the schema of keys it does not name (roads)
        others = others if isinstance(others, dict) else {}
        return {key: _typed(item, properties.get(key, others), root) for key, item in value.items()}
    if isinstance(value, list):
        return [_typed(item, schema.get("items", {}), root) for item in value]
    return value


def _parsed(text: str, kinds: list[str]):
    """``text`` as the first of ``kinds`` it parses as, else unchanged."""
    for kind in kinds:
        if kind in ("integer", "number") and re.fullmatch(r"[+-]?[0-9]+", text.strip()):
            return int(text)
        if kind == "number":
            try:
                return float(text)
            except ValueError:
                continue
        if kind == "boolean" and text.strip().lower() in ("true", "false"):
            return text.strip().lower() == "true"
    return text


# the rule a failed keyword states, from the error (jsonschema's own wording for the rest)
_TYPE_WORDS = {"number": "a number", "integer": "an integer", "string": "a string", "object": "a mapping"}
_TYPE_WORDS |= {"array": "a list", "boolean": "true or false", "null": "null"}
_BOUNDS = {"exclusiveMinimum": ">", "minimum": ">=", "exclusiveMaximum": "<", "maximum": "<="}


def _types(schema) -> list[str]:
    kinds = schema.get("type", "object" if "properties" in schema else [])
    return [kinds] if isinstance(kinds, str) else [kind for kind in kinds if kind != "null"]


def _rule(error) -> str:
    value, keyword, limit = error.instance, error.validator, error.validator_value
    if keyword == "type":
        if isinstance(value, float) and not math.isfinite(value):
            return "must be finite"
        return "must be " + " or ".join(_TYPE_WORDS[kind] for kind in _types(error.schema))
    if keyword in _BOUNDS:
        return f"must be {_BOUNDS[keyword]} {limit:g}"
    if keyword in ("minItems", "maxItems"):
        same = error.schema.get("minItems") == error.schema.get("maxItems")
        count = "exactly" if same else "at least" if keyword == "minItems" else "at most"
        return f"must hold {count} {limit} items"
    if keyword in ("minLength", "pattern"):
        return "must not be empty or blank"
    return f"breaks the rule {keyword}: {error.message}"


def _expected(schema) -> str:
    kinds = _types(schema)
    units = re.findall(r"\[([^\]]+)\]", schema.get("description", ""))
    unit = f" in {units[-1]}" if units else ""
    if kinds and kinds[0] in ("number", "integer"):
        bound = "".join(f" {op} {schema[key]:g}" for key, op in _BOUNDS.items() if key in schema)
        return f"a value{bound}{unit}"
    if kinds and kinds[0] == "object":
        return f"a mapping with keys {list(schema.get('properties', {}))}"
    if kinds and kinds[0] == "string":
        return "a non-empty string" if schema.get("minLength") else "a string"
    if kinds and kinds[0] == "array":
        size = schema.get("minItems") if schema.get("minItems") == schema.get("maxItems") else None
        return f"a list of {size} values" if size else "a list"
    return "a value the schema allows"


def describe(error, where: str) -> str:
    """One line for a schema error of a file: the file, the key, the rule, what was expected and what came.

    Keys are written as in the file: ``ranges.c_d[1]`` is the second item of ``ranges: {c_d: [...]}``.
    The key's description from the schema follows in parentheses.
    """
    key = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in error.absolute_path).lstrip(".")
    schema, value = error.schema, error.instance
    about = f" ({schema['description'].strip()})" if key and "description" in schema else ""
    if error.validator == "required":
        missing = [name for name in error.validator_value if name not in value]
        if not key:
            wanted = schema["properties"][missing[0]]
            return (
                f"{where}: missing key '{missing[0]}'; expected {_expected(wanted)} ({wanted['description']})"
            )
        return f"{where}: '{key}' is missing {missing}; expected {_expected(schema)}{about}"
    if error.validator == "additionalProperties":
        allowed = list(schema.get("properties", {}))
        unknown = [name for name in value if name not in allowed]
        inside = f" in '{key}'" if key else ""
        return f"{where}: unknown key(s) {unknown}{inside}; valid keys are {allowed}"
    subject = f"'{key}'" if key else "the file"
    return f"{where}: {subject} {_rule(error)}; expected {_expected(schema)} instead of {value!r}{about}"
