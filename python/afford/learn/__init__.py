"""Learning affordances: ReliefF feature selection and the per-action SVM protocol of seed 000.

:class:`ReliefF` is a scikit-learn selector on the Rust ReliefF kernel; :mod:`afford.learn.protocol`
holds the protocol of sections 4.2 / 5.1 and the pickle-free model files (:func:`load`).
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
from afford.learn.online import OnlineTraversability
from afford.learn.relief import ReliefF

__all__ = [
    "K_GRID",
    "ActionModel",
    "OnlineTraversability",
    "ProtocolConfig",
    "ReliefF",
    "Splits",
    "TraversabilityModel",
    "fit_action",
    "fit_traversability",
    "load",
    "split_episodes",
]


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
