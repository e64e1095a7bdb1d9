"""The figures of a study: the paper's Figs 5-14 (:mod:`.paper`), the Sobol index charts
(:mod:`.sobol`), the ride stage's figures (:mod:`.ride`) a fleet's comparison (:mod:`.fleet`) and a roads study's (:mod:`.roads`),
on a shared layout (:mod:`.layout`) and fast collections (:mod:`.artists`).

Every function takes tables as read from the results layout and writes one PNG.

The functions are imported on first use (:func:`__getattr__`): a figure job imports the module it
draws with and what that needs, not every figure's (the ride figures need scipy, for one), and no
module imports ``matplotlib.pyplot`` (figures are files, drawn by Agg).

May import: :mod:`qvm.sensitivity`, :mod:`qvm.store`, :mod:`qvm.measures`, :mod:`qvm.vehicle`,
:mod:`qvm.road` and below. Not the study config, the stages or the report: a figure is given
its tables and draws them.
"""

import importlib

# the module of each public name, imported when the name is first asked for
_MODULES = {
    "verification_figure": "paper",
    "speeds_figure": "paper",
    "tire_models_figure": "paper",
    "oat_figure": "paper",
    "sobol_indices_figure": "sobol",
    "sobol_s2_figure": "sobol",
    "sobol_convergence_figure": "sobol",
    "st_comparison_figure": "sobol",
    "road_psd_figure": "ride",
    "transmissibility_figure": "ride",
    "comfort_figure": "ride",
    "ride_sobol_figure": "ride",
    "fleet_st_figure": "fleet",
    "roads_st_figure": "roads",
    "LABELS": "layout",
}

__all__ = list(_MODULES)


def __getattr__(name):
    if name not in _MODULES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_MODULES[name]}", __name__), name)
    globals()[name] = value  # once imported, an ordinary attribute
    return value


def __dir__():
    return sorted({*globals(), *_MODULES})
