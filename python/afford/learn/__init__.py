"""Learning affordances: the estimators of the seed systems, scikit-learn style.

* :class:`ReliefF` (:mod:`afford.learn.relief`) -- a feature selector on the Rust ReliefF
  kernel, equal to skrebate's (seed 000).
* :mod:`afford.learn.protocol` -- seed 000's protocol per action (sections 4.2 / 5.1): episode
  splits (:func:`split_episodes`), ReliefF weights, a threshold tuned by linear-SVM accuracy,
  the final SVM (:func:`fit_action`, :func:`fit_traversability`), and pickle-free model files
  (:meth:`TraversabilityModel.save`, :func:`load`: JSON, ``.npy`` and allow-listed skops).
* :class:`DominanceNN` (:mod:`afford.learn.dominance`) -- seed 002's recogniser: column-maximum
  and dominance normalisation (eqs. 4.1-4.6) and the L1 nearest neighbour (eq. 4.7).
* :class:`OnlineTraversability` (:mod:`afford.learn.online`) -- seed 003's on-line clusterer
  (Algorithm 1, ``partial_fit``) and cell vote on the Rust kernel ``afford_core::cluster``.
* :mod:`afford.learn.bn` -- seed 001's affordance network: :func:`learn_structure` (hill
  climbing + simulated annealing over a cached decomposable BIC, eq. 5) returning pgmpy
  networks, :func:`bic_score`, likelihood-weighting queries, XMLBIF files (:func:`save_network`).
"""

from __future__ import annotations

from afford.learn.protocol import (
    K_GRID,
    ActionModel,
    ProtocolConfig,
    Splits,
    TraversabilityModel,
    fit_action,
    fit_traversability,
    load,
    split_episodes,
)
from afford.learn.bn import bic_score, learn_structure, save_network
from afford.learn.dominance import DominanceNN
from afford.learn.online import OnlineTraversability
from afford.learn.relief import ReliefF

__all__ = [
    "K_GRID",
    "ActionModel",
    "DominanceNN",
    "OnlineTraversability",
    "ProtocolConfig",
    "ReliefF",
    "Splits",
    "TraversabilityModel",
    "bic_score",
    "fit_action",
    "fit_traversability",
    "learn_structure",
    "load",
    "save_network",
    "split_episodes",
]


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
