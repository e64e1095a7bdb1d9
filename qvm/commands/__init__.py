"""The parts of the ``qvm`` command line beyond :mod:`qvm.cli` (docs/design.md, section 2).

:mod:`.common`
    What every verb shares: the speed limits of the study config's schema, the ride measures'
    units, warnings on stderr, tables.
:mod:`.roads`
    The road options: ``--road`` (the paper's bumps, a profile CSV or ``iso8608:<class>``),
    the generated road's flags, the length of a run against the road's.
:mod:`.ride`
    ``qvm ride`` (the spectral stationary figures of the linear model), ``qvm iri`` and the
    time-domain ride measures that ``qvm simulate`` adds on random and measured roads.
"""

__all__ = []
