"""qvm: quarter-vehicle suspension model, batched simulation and sensitivity analysis.

The names below are imported on first use (PEP 562), so that ``import qvm.study.config`` or a
workflow job that only reads tables does not pay for numba and the solver.
"""

import importlib
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("qvm")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

_EXPORTS = {
    "PARAMETER_NAMES": "vehicle.parameters",
    "Vehicle": "vehicle.parameters",
    "VehicleSpec": "vehicle.parameters",
    "as_batch": "vehicle.parameters",
    "load_vehicle": "vehicle.parameters",
    "state_matrices": "vehicle.model",
    "static_tire_load": "vehicle.model",
    "static_deflection": "vehicle.model",
    "modes": "vehicle.model",
    "frequency_response": "vehicle.model",
    "CosineBumps": "road",
    "SampledProfile": "road",
    "SineInTime": "road",
    "paper_road": "road",
    "ISO8608Road": "road",
    "ISO8608Spectrum": "road",
    "stationary_rms": "measures.spectral",
    "comfort_metrics": "measures.comfort",
    "comfort_label": "measures.comfort",
    "SimulationResult": "solve",
    "simulate": "solve",
}

__all__ = list(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'qvm' has no attribute '{name}'")


def __dir__():
    return sorted([*globals(), *_EXPORTS])
