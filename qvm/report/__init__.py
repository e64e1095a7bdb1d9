"""Summaries of a study: summary.md and the HTML index tables, rendered from Jinja2 templates.

- :mod:`.summary`: the default study's summary and index tables;
- :mod:`.ride`: the ride stage's summary and figures.

May import: :mod:`qvm.plots` (the ride report draws its figures), :mod:`qvm.study` and every
layer below. Not the stages or the run registry.
"""
