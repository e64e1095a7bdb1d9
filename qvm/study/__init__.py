"""What a study is: its config and where each layer came from, the rules of its stages, its cost.

- :mod:`.config`: reading, layering and validating a study config (:func:`~.config.check_study`);
- :mod:`.sources`: where each key of a layered config came from, for the messages;
- :mod:`.ride`: the ride stage's config rules and cost model (no simulation);
- :mod:`.resources`: memory, run time and disk of every job, before any job runs;
- :mod:`.layout`: the results layout's names (file labels of speeds).

The study layer validates; it runs nothing. It may import :mod:`qvm.optimize`,
:mod:`qvm.sensitivity`, :mod:`qvm.store`, :mod:`qvm.measures`, :mod:`qvm.vehicle`,
:mod:`qvm.road` and :mod:`qvm.schemas`; never a stage, the report, the plots or the run
registry. The Snakefile imports it, so no module here imports numba, matplotlib or scipy at the
top.
"""
