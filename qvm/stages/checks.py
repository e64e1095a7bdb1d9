"""The checks of a whole study before any job: one path for the workflow and ``qvm check``.

:func:`resolve` is what the Snakefile runs on the config Snakemake merged (``workflow/rules/
common.smk``): the overrides typed, the schema's defaults filled in, every rule of
:func:`qvm.study.config.check_study` (the stages' own rules among them), and
:func:`check_baseline`, which guards the results of an earlier run of the study, recorded in its
manifest (:mod:`qvm.runs`): this module sits above both the study config and the run registry.
"""

from __future__ import annotations

from pathlib import Path

from qvm import schemas
from qvm.study.config import (
    ConfigError,
    _at,
    check_not_a_vehicle_file,
    check_roads_layers,
    check_study,
    validate_schema,
)
from qvm.study.sources import OVERRIDES, ConfigSources, _merge

__all__ = ["check_baseline", "resolve"]


def check_baseline(config: dict, where="config", *, replace=False, results_dir="results") -> None:
    """Refuse a run that would replace a study's results with those of another vehicle.

    The study's manifest (``results/<study>/run.json``, :mod:`qvm.runs`) records the vehicle
    file its results were made with, path and sha256. A run of the same study with a vehicle
    file at another path and with other content would overwrite them, typically by a
    ``--config vehicle=...`` that forgot ``study=...``. The same file edited in place is the
    study's own vehicle changing (Snakemake reruns what depends on it) and passes, as does a
    copy with the same content. No manifest, no guard: a fresh study.

    Parameters
    ----------
    config : dict
        The validated config (``study`` and ``vehicle``, a path relative to the working directory).
    where : str or ConfigSources
        Where the config came from, for the message.
    replace : bool
        The ``replace_results`` key: replace the results anyway.
    results_dir : path-like
        The ``results/`` folder.

    Raises
    ------
    ConfigError
        Naming both vehicle files and the two ways on.
    """
    from qvm.runs import (  # pandas: not in the Snakefile's parse
        MANIFEST_NAME,
        RunError,
        file_sha256,
        read_manifest,
    )

    manifest_path = Path(results_dir) / config["study"] / MANIFEST_NAME
    if replace or not manifest_path.is_file():
        return
    try:
        recorded = read_manifest(manifest_path).get("vehicle") or {}
    except RunError:  # not a qvm manifest (qvm runs says so): no record of a vehicle to keep
        return
    vehicle, sha256 = config["vehicle"], file_sha256(config["vehicle"])
    if not recorded.get("sha256") or recorded["sha256"] == sha256:
        return
    if Path(recorded["path"]).resolve() == Path(vehicle).resolve():
        return
    raise ConfigError(
        f"{_at(where, 'vehicle', 'study')}: key 'vehicle' = {vehicle}: the results of study "
        f"'{config['study']}' in {manifest_path.parent}/ were made with another vehicle, "
        f"{recorded['path']} (sha256 {recorded['sha256'][:12]}, see {manifest_path}); this run "
        f"(vehicle sha256 {sha256[:12]}) would replace them. Expected a study name of its own, e.g. "
        f"--config study={Path(vehicle).stem} (or study: in a study file), or --config "
        f"replace_results=true to replace them"
    )


def resolve(
    config: dict, sources: ConfigSources, *, results_dir="results", vehicle=None, road_files=None
) -> dict:
    """Type the overrides, validate with defaults, check, and guard the study's results; in place.

    Parameters
    ----------
    config : dict
        Snakemake's merged ``config``; modified in place: overrides typed, the schema's defaults
        filled in, ``replace_results`` taken out (a permission of this run, not a setting).
    sources : ConfigSources
        The layers ``config`` was merged from.
    results_dir : path-like
        The ``results/`` folder, where :func:`check_baseline` looks for the study.
    vehicle : path-like, optional
        Where the vehicle file is, if not at ``config["vehicle"]`` relative to the working
        directory (``qvm check`` finds it from the config file's folder too).
    road_files : dict, optional
        Road key -> its profile CSV, likewise (:func:`qvm.study.config.locate_road_files`).

    Returns
    -------
    dict
        ``config``.

    Raises
    ------
    qvm.study.config.ConfigError
        At the first rule broken, naming the key and the layer its value came from.
    """
    for label, content in sources.layers:
        if label != OVERRIDES:
            check_not_a_vehicle_file(content, label)
    _merge(config, schemas.typed_strings(sources.overrides, "config"))
    check_roads_layers(config, sources)
    validate_schema(config, where=sources)
    replace = config.pop("replace_results")
    accept = config.pop("accept_implausible_units")  # a permission of this run, as replace_results
    check_study(config, where=sources, vehicle=vehicle, road_files=road_files, accept_implausible=accept)
    if vehicle is not None:
        config_vehicle, config["vehicle"] = config["vehicle"], str(vehicle)
    check_baseline(config, where=sources, replace=replace, results_dir=results_dir)
    if vehicle is not None:
        config["vehicle"] = config_vehicle
    return config
