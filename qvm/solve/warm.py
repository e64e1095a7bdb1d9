"""Compile, or load from numba's cache, the kernels a study of the paper's vehicle runs.

``qvm warm-up``, or ``python -m qvm.solve.warm`` (``make`` runs it after installing): the exact kernel with its
channels (every tyre model, metrics only or with series) and the RK4 kernel of the paper's
verification, and the channels in float64 and float32. Without it, the first study on a fresh checkout compiles them in its first jobs,
several of them at once, each the same kernels. A vehicle with nonlinear elements compiles the
events kernel on its first use, as before. Prints the seconds it took to stderr.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from qvm.kernels.cache import is_cached
from qvm.measures.outputs import fill_channels
from qvm.road import CosineBumps, SineInTime
from qvm.solve.events import _events_kernel
from qvm.solve.exact import exact_kernel
from qvm.solve.ivp import _resolve_method, simulate
from qvm.solve.reference import _rk4_kernel
from qvm.vehicle.model import force_model
from qvm.vehicle.parameters import LAJQI2012

__all__ = ["cold_kernels", "warm"]


def cold_kernels(spec, tire="linear", method="auto", keep_states=False) -> list[str]:
    """The kernels a run of ``spec`` needs that numba's cache does not hold: compiled on first use.

    Parameters
    ----------
    spec : VehicleSpec
    tire, method : str
        As :func:`qvm.solve.simulate` takes them; ``"auto"`` is resolved as it resolves it (a
        ``solve_ivp`` method has no cached kernel of its own).
    keep_states : bool
        The run keeps its states and so computes its channels (:func:`qvm.measures.outputs.fill_channels`).

    Returns
    -------
    list of str
        The names of the kernels to compile, empty when every one is cached.
    """
    resolved = _resolve_method(method, force_model(spec.suspension, tire), tire)
    kernels = {"exact": [exact_kernel], "events": [_events_kernel], "rk4": [_rk4_kernel]}
    needed = kernels.get(resolved, []) + ([fill_channels] if keep_states else [])
    return [kernel.__name__ for kernel in needed if not is_cached(kernel)]


def warm() -> float:
    """Run each kernel of the paper's study once on a few steps; returns the seconds taken."""
    start = time.perf_counter()
    flat = CosineBumps.from_config({"length": 5.0, "bumps": []})
    for tire in ("linear", "liftoff"):
        result = simulate(
            LAJQI2012, flat, 10, dt=1e-3, duration=0.01, tire=tire, keep_states=True, decimate=5
        )
        for dtype in (np.float64, np.float32):  # the paper's series; the Sobol series (qvm.stages.paper)
            result.channels(dtype=dtype)
    simulate(LAJQI2012, SineInTime(0.1, 2.0), dt=1e-3, duration=0.01, method="rk4", road_input="sampled")
    return time.perf_counter() - start


if __name__ == "__main__":
    print(f"qvm: the solver's kernels are ready ({warm():.0f} s)", file=sys.stderr)
