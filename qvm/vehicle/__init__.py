"""The vehicle: its parameters and files, the state-space model, the force laws, the tolerances.

- :mod:`.parameters`: the five parameters (k_s, c_d, k_t, m_s, m_u), their ranges, vehicle files
  and their checks, documented parameter sets (``LAJQI2012``);
- :mod:`.model`: the 2-DOF state-space model of eq. (14) in [1]_, its modes and frequency response;
- :mod:`.forces`: the force laws of the tyre (lift-off) and of nonlinear springs and dampers;
- :mod:`.distributions`: parameter distributions for the Sobol and tolerance studies.

May import: :mod:`qvm.kernels`, :mod:`qvm.schemas`. The vehicle knows no road, solver or study.

References
----------
.. [1] Lajqi, S., Gugler, J., Lajqi, N., Shala, A., Likaj, R. (2012). Modeling, simulation
   and sensitive analyzing of the terrain vehicle suspension system.
"""
