"""The experiments of the seed systems, each one ``afford reproduce NAME`` command.

Seed 000 (Ugur & Sahin): :mod:`~afford.experiments.traversability` (section 5.1),
:mod:`~afford.experiments.wander` (5.2), :mod:`~afford.experiments.generalization` (5.3, Table 1)
and :mod:`~afford.experiments.apertures` (5.4, Figure 8).
"""
