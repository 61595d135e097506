"""The experiments of the seed systems, each one ``afford reproduce NAME`` command.

Seed 000 (Ugur & Sahin): :mod:`~afford.experiments.traversability` (section 5.1),
:mod:`~afford.experiments.wander` (5.2), :mod:`~afford.experiments.generalization` (5.3, Table 1)
and :mod:`~afford.experiments.apertures` (5.4, Figure 8); seed 003 (Kim et al.):
:mod:`~afford.experiments.online_traversability`; and :mod:`~afford.experiments.scan` (one scan of
a scene file, ``afford reproduce scan``).
"""

__all__: list[str] = []
"""Submodules only: import ``afford.experiments.<name>``."""


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
