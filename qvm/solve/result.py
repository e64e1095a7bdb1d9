"""The result object of :func:`qvm.solve.simulate`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from qvm.measures import outputs
from qvm.vehicle.model import ForceModel
from qvm.vehicle.parameters import PARAMETER_NAMES

__all__ = ["SimulationResult"]


@dataclass
class SimulationResult:
    """Result of :func:`simulate` for a batch of parameter sets on one road.

    Attributes
    ----------
    params : ndarray, shape (n_runs, 5)
        Parameter sets, columns ordered as PARAMETER_NAMES.
    timepts : ndarray, shape (n_out,)
        Output times (every ``decimate``-th sample of the full grid). [s]
    road : ndarray, shape (n_out,)
        Road height z_r at the output times. [m]
    states : ndarray, shape (n_runs, n_out, 4) or None
        (z_u, z_s, v_u, v_s) at the output times; None for a metrics-only run.
    metrics : dict of str to ndarray, shape (n_runs,)
        The metrics of :mod:`qvm.measures.outputs`, always from the full-rate solution (the ride
        metrics too when ``simulate`` was called with ``comfort=True``).
    dt : float
        Step of the full-rate grid. [s]
    speed_kmh : float or None
    method : str
        The method that ran ("exact", "events", "rk4" or a solve_ivp method).
    forces : ForceModel or None
        The force laws (None: the paper's linear model).
    info : dict
        Solver details, e.g. ``substeps`` of the events method.
    settle : float
        Start of the stationary measures among the metrics. [s]
    """

    params: np.ndarray
    timepts: np.ndarray
    road: np.ndarray
    states: np.ndarray | None
    metrics: dict[str, np.ndarray]
    dt: float
    speed_kmh: float | None
    method: str
    forces: ForceModel | None = None
    info: dict = field(default_factory=dict)
    settle: float = 0.0

    @property
    def n_runs(self) -> int:
        return self.params.shape[0]

    def channels(self, dtype=np.float64) -> dict[str, np.ndarray]:
        """Every channel of docs/design.md, section 2, arrays of shape (n_runs, n_out).

        ``dtype`` is that of every channel but ``t`` (computed in double precision either way).
        """
        if self.states is None:
            raise ValueError("this run kept no states (keep_states=False); rerun with keep_states=True")
        ch = outputs.channels(self.params, self.timepts, self.road, self.states, self.forces, dtype=dtype)
        del ch["contact"]
        return ch

    def to_frame(self, run: int | None = None):
        """Time series as a long DataFrame (columns of docs/design.md, section 2, plus ``run``)."""
        import pandas as pd  # pandas: a solver job that writes no table need not import it

        ch = self.channels()
        runs = range(self.n_runs) if run is None else [run]
        frames = []
        for r in runs:
            frame = pd.DataFrame({name: np.asarray(values[r]) for name, values in ch.items()})
            if run is None:
                frame.insert(0, "run", r)
            frames.append(frame)
        return pd.concat(frames, ignore_index=True)

    def metrics_frame(self):
        """Parameters and metrics, one row a run."""
        import pandas as pd  # pandas: a solver job that writes no table need not import it

        frame = pd.DataFrame(self.params, columns=list(PARAMETER_NAMES))
        for name, values in self.metrics.items():
            frame[name] = values
        frame["contact_loss_events"] = frame["contact_loss_events"].astype("int64")
        return frame
