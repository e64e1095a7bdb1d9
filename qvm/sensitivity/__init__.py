"""Sensitivity analyses: designs and indices, each a pure computation on arrays and tables.

- :mod:`.sobol`: one-at-a-time and Sobol designs, Sobol indices (SALib's estimators);
- :mod:`.series`: time-resolved Sobol indices of the stored series;
- :mod:`.moment_free`: the moment-free delta index (Borgonovo) through SALib;
- :mod:`.morris`: Morris elementary-effects screening;
- :mod:`.exceedance`: indices of the probability of exceeding a limit;
- :mod:`.degenerate`: the rule that flags a metric whose variance is an artefact.

May import: :mod:`qvm.store`, :mod:`qvm.solve`, :mod:`qvm.measures`, :mod:`qvm.vehicle`,
:mod:`qvm.road` and below. Not the study config, the stages, the report or the plots: a stage
calls an analysis and a figure, an analysis never draws.
"""
