"""The experiments of the seed systems, one ``afford reproduce NAME`` command each.

Each writes ``report.json`` (the numbers, with the run's config, seed and versions),
``report.md`` (the numbers against the paper's targets, misses said as misses) and PNG figures
into ``--out DIR``; the same config and seed give the same report whatever the thread count.

Seed 000, Ugur & Sahin (a range-scanning robot learns which of seven moves the world affords):

* :mod:`~afford.experiments.traversability` -- ``reproduce traversability`` (section 5.1):
  dataset, ReliefF + linear SVM per action, accuracy, relevant cells (Figure 4), the model;
  :mod:`~afford.experiments.traversability_errors` explains where its classifiers err.
* :mod:`~afford.experiments.wander` -- ``reproduce wander`` (5.2): the learned models drive.
* :mod:`~afford.experiments.generalization` -- ``reproduce generalization`` (5.3, Table 1).
* :mod:`~afford.experiments.apertures` -- ``reproduce apertures`` (5.4, Figure 8).

Seed 003, Kim et al. (a robot learns outdoors, on line, that tall grass is passable):

* :mod:`~afford.experiments.online_traversability` -- ``reproduce online-traversability``
  (IV-B to IV-D): conventional and learning planners in the ``tall_grass`` and ``obstacles``
  worlds over several seeds (the driver), the ROC of Fig. 4 on held-out seeds
  (:mod:`~afford.experiments.online_traversability_roc`), the report
  (:mod:`~afford.experiments.online_traversability_report`), Figs. 4-8.

Seed 001, Chavez-Garcia et al. (a robot learns affordances as a Bayesian network):

* :mod:`~afford.experiments.affordances` -- ``reproduce affordances`` (section V): the
  interactions of ``collect affordances``, 10-fold CV loss by data size (Fig. 5), when Fig. 6's
  relations appear, the final network (Fig. 7), Table I's prediction errors and the queries.

:mod:`~afford.experiments.scan` -- ``reproduce scan``: one scan of a scene file (range image,
pixels per object, fast against reference path, timings). :mod:`afford.experiments._common` holds what they share (JSON, percentages).
"""

__all__: list[str] = []
"""Submodules only: import ``afford.experiments.<name>``."""


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
