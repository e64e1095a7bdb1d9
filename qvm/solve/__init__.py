"""Batched simulation of the quarter-vehicle model over one road (see :mod:`qvm.solve.ivp`)."""

from .ivp import *  # noqa: F403
from .ivp import LANES, __all__, _discretize_matrices, _exact_kernel, auto_substeps  # noqa: F401
