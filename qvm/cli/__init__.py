"""The ``qvm`` command line: simulate, ride, iri, check, runs (:mod:`.main`), with the ride and road
commands in :mod:`.ride` and :mod:`.roads` and their shared checks in :mod:`.common`.

The top layer: it may import every part of qvm, and nothing imports it.
"""

from qvm.cli.main import main

__all__ = ["main"]
