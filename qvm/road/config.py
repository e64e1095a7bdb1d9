"""The road of a study config: one mapping, one of three types, built into a :class:`Road`.

A study config's ``road`` (and each entry of ``roads``) is a mapping with a ``type``:

* ``bumps`` (the default when ``type`` is absent): the paper's cosine bumps, ``bumps`` and
  ``length`` (:meth:`CosineBumps.from_config`);
* ``iso8608``: a generated ISO 8608 road (:class:`ISO8608Road`), ``class`` (a letter A-H) or
  ``gd_n0`` [m^3], ``length`` [m], ``seed``, optional ``waviness`` and ``band`` [cycles/m];
* ``csv``: a profile CSV (:meth:`SampledProfile.from_csv`), ``path``, optional
  ``moving_average`` and ``allow_offset``, and ``sha256``, the file's, which
  :func:`qvm.study.config.check_study` fills in so that a config's hash covers the file's content.

The rules are those of ``qvm simulate --road`` (the same constructors check the values) and one
more for a study: a run must not drive past a generated road's end, where it repeats, nor past a
profile's, where ``qvm simulate`` would hold the last height (:func:`driven_past_end`).
"""

from __future__ import annotations

import copy
import hashlib
from pathlib import Path

from qvm.road.base import KMH, CosineBumps, Road, RoadError
from qvm.road.iso8608 import ISO8608_BAND, ISO8608_WAVINESS, ISO8608Road
from qvm.road.profile import SampledProfile

__all__ = [
    "ROAD_TYPES",
    "ROAD_KEYS",
    "LENGTH_RTOL",
    "road_type",
    "road_label",
    "road_description",
    "road_config",
    "road_from_config",
    "driven_past_end",
    "file_sha256",
]

ROAD_TYPES = ("bumps", "iso8608", "csv")
# the keys each type of road reads; any other key is refused, except those of INHERITED
ROAD_KEYS = {
    "bumps": ("type", "length", "bumps"),
    "iso8608": ("type", "class", "gd_n0", "length", "seed", "waviness", "band"),
    "csv": ("type", "path", "moving_average", "allow_offset", "sha256"),
}
# keys the default config's road has (config/config.yaml: the paper's bumps, their length): a
# study file that sets another type inherits them from the layers below (Snakemake merges a
# mapping key by key), so a road of another type drops them instead of refusing them
INHERITED = ("bumps", "length")
# a run may reach this relative slack past a road's end (rounding of speed x time)
LENGTH_RTOL = 1e-9


def road_type(road: dict) -> str:
    """The type of a road mapping: its ``type``, ``bumps`` when absent."""
    kind = road.get("type", "bumps")
    if kind not in ROAD_TYPES:
        raise RoadError(f"'type' must be one of {', '.join(ROAD_TYPES)}; got {kind!r}")
    return kind


def _level(road: dict) -> str:
    """An ISO 8608 road's level: "class C" or "G_d(n0) = 0.000256 m^3"."""
    return f"class {road['class']}" if road.get("class") else f"G_d(n0) = {road['gd_n0']:g} m^3"


def road_label(road: dict) -> str:
    """The road in words, for headings: "the bumps", "an ISO 8608 class C road (seed 7)",
    "the profile roads/x.csv"."""
    kind = road_type(road)
    if kind == "bumps":
        return "the bumps"
    if kind == "csv":
        return f"the profile {road['path']}"
    return f"an ISO 8608 {_level(road)} road (seed {road['seed']})"


def road_description(road: dict) -> str:
    """One line for a road with the keys that fix it, for a table of roads."""
    kind = road_type(road)
    if kind == "bumps":
        bumps = ", ".join(f"{b['height']:g} m at {b['start']:g} m" for b in road["bumps"])
        return f"cosine bumps ({len(road['bumps'])}: {bumps}), {road.get('length', 0):g} m"
    if kind == "iso8608":
        extra = "".join(f", {key} {value}" for key, value in road.items() if key in ("waviness", "band"))
        return f"ISO 8608 {_level(road)}, {road['length']:g} m, seed {road['seed']}{extra}"
    options = [key for key in ("moving_average", "allow_offset") if road.get(key)]
    return f"profile `{road['path']}`{' (' + ', '.join(options) + ')' if options else ''}"


def road_config(road: dict) -> dict:
    """The keys of ``road`` that its type reads: a copy, without the inherited keys of another type.

    Raises
    ------
    RoadError
        ``type`` unknown, or a key that belongs to another type (``seed`` on the bumps, ``path``
        on an ISO 8608 road), or neither or both of ``class`` and ``gd_n0``.
    """
    kind = road_type(road)
    allowed = ROAD_KEYS[kind]
    foreign = [key for key in road if key not in allowed and key not in INHERITED]
    if foreign:
        owners = {key: [t for t, keys in ROAD_KEYS.items() if key in keys] for key in foreign}
        said = "; ".join(f"'{key}' belongs to type {' or '.join(owners[key]) or '(none)'}" for key in foreign)
        raise RoadError(
            f"type {kind}{' (the default)' if 'type' not in road else ''} reads {', '.join(allowed[1:])}; {said}"
        )
    own = {key: copy.deepcopy(value) for key, value in road.items() if key in allowed}
    if kind == "iso8608":
        levels = [key for key in ("class", "gd_n0") if key in own]
        if len(levels) != 1:
            raise RoadError(
                "type iso8608 needs exactly one of 'class' (an ISO 8608 class letter A-H) and 'gd_n0' "
                f"(G_d(n0) in m^3); got {levels or 'neither'}"
            )
        missing = [key for key in ("length", "seed") if key not in own]
        if missing:
            raise RoadError(
                f"type iso8608 needs {' and '.join(repr(k) for k in missing)}: a generated road is fixed by "
                "its length [m] and the seed of its phases, e.g. {length: 1000, seed: 7}"
            )
    if kind == "csv" and "path" not in own:
        raise RoadError("type csv needs 'path', the profile CSV (header distance,height, metres)")
    return own


def file_sha256(path) -> str:
    """sha256 of a file's bytes, hex."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def road_from_config(road: dict, where: str = "road", path=None) -> Road:
    """The road of a study config's ``road`` mapping (or of one entry of ``roads``).

    Parameters
    ----------
    road : dict
        The mapping (see the module docstring).
    where : str
        Names the key in messages, e.g. ``"config/x.yaml: key 'road'"``.
    path : path-like, optional
        Where the profile CSV is, if not at ``road["path"]`` (relative to the working
        directory): :func:`qvm.study.config.check_study` finds it relative to the config file.

    Raises
    ------
    RoadError
        The mapping or the CSV breaks a rule; the message starts with ``where``.
    """
    try:
        own = road_config(road)
    except RoadError as exc:
        raise RoadError(f"{where}: {exc}") from None
    kind = road_type(own)
    if kind == "bumps":
        try:
            return CosineBumps.from_config({"bumps": own["bumps"], "length": own.get("length")})
        except RoadError as exc:
            raise RoadError(f"{where}: {exc}") from None
    if kind == "iso8608":
        return ISO8608Road(
            own.get("class", own.get("gd_n0")),
            length=own["length"],
            seed=own["seed"],
            waviness=own.get("waviness", ISO8608_WAVINESS),
            band=tuple(own.get("band", ISO8608_BAND)),
            where=f"{where} (type iso8608)",
        )
    source = Path(own["path"] if path is None else path)
    profile = SampledProfile.from_csv(
        source,
        allow_offset=bool(own.get("allow_offset", False)),
        moving_average=bool(own.get("moving_average", False)),
    )
    recorded = own.get("sha256")
    if recorded is not None and recorded != file_sha256(source):
        raise RoadError(
            f"{where}: 'sha256' = {recorded[:12]}... is not that of {source} ({file_sha256(source)[:12]}...): "
            "the profile changed since the config recorded it; expected the file it names, or no sha256"
        )
    return profile


def driven_past_end(road: Road, speed_kmh: float, duration: float) -> float:
    """How far a run of ``duration`` at ``speed_kmh`` drives past a generated road's or a
    profile's end (0 if it stays on it; a bump road is flat beyond its bumps: always 0). [m]
    """
    if not isinstance(road, (ISO8608Road, SampledProfile)):
        return 0.0
    distance = speed_kmh * KMH * duration
    return distance - road.length if distance > road.length * (1 + LENGTH_RTOL) else 0.0
