"""The stages of a study, one module each: what a workflow job calls.

- :mod:`.paper`: the paper's verification, bump speeds, one-at-a-time and Sobol chunks;
- :mod:`.sensitivity`: the Sobol, time-resolved, moment-free, Morris and exceedance analyses of a study;
- :mod:`.ride`: the ride stage (ISO 8608 roads, ISO 2631-1 comfort), spectral and time domain;
- :mod:`.roads`, :mod:`.fleet`: roads and vehicles as a study dimension;
- :mod:`.figures`: the figure jobs of the paper and Sobol stages.

A stage reads its inputs, calls the analyses and measures below it, writes tables through
:mod:`qvm.store`, and hands figures to :mod:`qvm.plots` and summaries to :mod:`qvm.report`.
It may import every layer below :mod:`qvm.runs`; only :mod:`qvm.runs` and :mod:`qvm.cli`
import it. A new stage is a new module here plus its rules in ``workflow/rules/``.

This ``__init__`` imports nothing: the Snakefile imports single stage modules for their
resource functions without paying for the others.
"""
