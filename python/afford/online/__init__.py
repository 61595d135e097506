"""Seed 003 (Kim et al.): on-line self-supervised traversability and navigation.

* :mod:`~afford.online.local_map` -- egocentric 6 x 6 m local maps in a queue of N = 50;
* :mod:`~afford.online.labelling` -- labels from the robot's own experience;
* :mod:`~afford.online.maps` -- elevation, prediction and experience grids, the two cost maps;
* :mod:`~afford.online.planning` -- A* (Rust) with the robot's fallbacks;
* :mod:`~afford.online.follower` -- pure pursuit and the stuck recovery;
* :mod:`~afford.online.navigation` -- :func:`run_navigation`, the perceive-learn-plan-drive loop.

The classifier itself is :class:`afford.learn.OnlineTraversability`.
"""

from afford.online.follower import PurePursuit, StuckRecovery
from afford.online.labelling import Experience, ExperienceLabeller, blocked_block_points, footprint_points
from afford.online.local_map import LocalMap, LocalMapQueue
from afford.online.maps import CostConfig, ElevationMap, ExperienceMap, PredictionMap, WorldGrid, conventional_cost, learning_cost
from afford.online.navigation import MODES, NavigationResult, Snapshot, run_navigation
from afford.online.planning import Plan, plan_grid_path, plan_to_goal

__all__ = [
    "MODES",
    "CostConfig",
    "ElevationMap",
    "Experience",
    "ExperienceLabeller",
    "ExperienceMap",
    "LocalMap",
    "LocalMapQueue",
    "NavigationResult",
    "Plan",
    "PredictionMap",
    "PurePursuit",
    "Snapshot",
    "StuckRecovery",
    "WorldGrid",
    "blocked_block_points",
    "conventional_cost",
    "footprint_points",
    "learning_cost",
    "plan_grid_path",
    "plan_to_goal",
    "run_navigation",
]


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
