"""What is computed from a run: channels, metrics and their units, ride comfort, the spectral route, IRI.

- :mod:`.columns`: every column and metric with its unit, defined once; the tyre order;
- :mod:`.outputs`: the derived channels (eqs. (16), (17) in [1]_) and the scalar metrics, folded
  into the solver's kernels;
- :mod:`.comfort`: ISO 2631-1 frequency weighting Wk, a_w, VDV, MTVV;
- :mod:`.spectral`: the exact frequency-domain route for the linear model on a stationary road;
- :mod:`.iri`: the International Roughness Index (ASTM E1926).

May import: :mod:`qvm.vehicle`, :mod:`qvm.road`, :mod:`qvm.kernels`, :mod:`qvm.schemas`.
Not the solver: :mod:`qvm.solve` imports these to compute metrics as it steps.

References
----------
.. [1] Lajqi, S., Gugler, J., Lajqi, N., Shala, A., Likaj, R. (2012). Modeling, simulation
   and sensitive analyzing of the terrain vehicle suspension system.
"""
