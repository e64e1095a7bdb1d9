"""The compiled kernels' infrastructure: numba's cache keyed on every source a kernel inlines
(:mod:`.cache`) and the layouts of the arrays packed for the kernels (:mod:`.layout`).

The bottom layer with :mod:`qvm.schemas`: it imports no other part of qvm, so that the force
laws, the metrics and the solver can all compile with it.
"""
