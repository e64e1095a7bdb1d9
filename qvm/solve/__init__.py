"""Batched simulation of the quarter-vehicle model over one road.

Laid out as ``scipy.integrate._ivp``: a front end (:mod:`.ivp`: :func:`simulate`, the
:data:`METHODS` table from method name to runner, the input checks), the result object
(:mod:`.result`), the contract every runner keeps (:mod:`.base`), the first-order-hold
discretisation (:mod:`.foh`), one module per method (:mod:`.exact`, :mod:`.events`,
:mod:`.reference`) and the packed array layouts of the compiled kernels (:mod:`.layout`).
The methods, their accuracy and their cost are described in docs/design.md, section 4.

Methods
-------
``exact`` (default)
    The model is linear and time-invariant, so between two road samples it has an exact
    solution once the road is taken linear between samples (first-order hold)::

        x[k+1] = Ad x[k] + G0 z_r[k] + G1 (z_r[k+1] - z_r[k])

    Ad, G0 and G1 come from one matrix exponential of an augmented 6x6 matrix per parameter
    set; the recurrence runs in compiled code, parallel over the batch, and folds the metrics
    in as it goes, so a metrics-only run never holds a time series.
``events``
    Fixed-step RK4 on the piecewise-linear road, each step cut at the located instants where
    a force law switches branch (tyre lift-off, end stops, damper kinks); for the nonlinear
    suspensions.
``rk4``
    Classical fixed-step Runge-Kutta on the continuous road, the paper's method.
``RK45``, ``DOP853``, ``Radau``, ... (any :func:`scipy.integrate.solve_ivp` method)
    Adaptive integration, restarted at every road breakpoint and with the step bounded by dt,
    so no bump can be stepped over. With ``road_input="sampled"`` it integrates the same
    piecewise-linear road as the exact method, interval by interval.

The names below are imported on first use (PEP 562): ``import qvm.kernels.layout`` (the
Snakefile's lane count) does not pay for numba.

May import: :mod:`qvm.measures` (the metrics the kernels fold in), :mod:`qvm.vehicle`,
:mod:`qvm.road`, :mod:`qvm.kernels`. Not the store, the analyses or the study: a stage runs the
solver and writes what it returns.
"""

import importlib

_EXPORTS = {
    "LANES": "qvm.kernels.layout",
    "METHODS": ".ivp",
    "simulate": ".ivp",
    "time_grid": ".ivp",
    "SimulationResult": ".result",
    "discretize": ".foh",
    "auto_substeps": ".events",
    "check_time_step": "qvm.vehicle.model",
    "SAMPLES_PER_PERIOD": "qvm.vehicle.model",
}

__all__ = list(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'qvm.solve' has no attribute '{name}'")


def __dir__():
    return sorted([*globals(), *_EXPORTS])
