"""Gymnasium environments for afford's worlds (issue 16; the optional extra ``rl``).

``import afford.envs`` registers them, after which ``gymnasium.make`` finds them by id (or
without the import: ``gymnasium.make("afford.envs:afford/Traversability-v0")``):

============================  ==========================================================
``afford/Traversability-v0``  seed 000's room (:class:`TraversabilityEnv`): ``Discrete(7)``
                              actions, the 35,100 features or the 720 x 720 range image,
                              reward 1 for an action that physically succeeded.
``afford/Outdoor-v0``         seed 003's outdoor world (:class:`OutdoorEnv`): continuous
                              ``(v, omega)`` commands held 0.5 s, the robot's own senses
                              or its stereo camera, reward the progress to the goal.
``afford/Tabletop-v0``        seed 001's tabletop (:class:`TabletopEnv`): an action of
                              ``TABLETOP_ACTIONS`` on the point seen at a pixel of the
                              head Kinect's RGB-D frame, reward 1 when an object moved.
``afford/Household-v0``       seed 002's mobile manipulator (:class:`HouseholdEnv`): base,
                              hip and gripper commands at 10 Hz, the Kinect frame and the
                              body's sensors, reward 1 for a grasp held 2 s.
============================  ==========================================================

:class:`TraversabilityVectorEnv` is its vectorised form: one Rust call per batch step acts,
scans and computes features in every sub-environment in parallel
(``gymnasium.make_vec("afford/Traversability-v0", num_envs=N, vectorization_mode="vector_entry_point")``).

Requires ``pip install 'afford[rl]'`` (gymnasium); importing this module without it raises
ImportError saying so.
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as e:  # pragma: no cover - exercised only without the extra
    raise ImportError("afford.envs needs gymnasium: pip install 'afford[rl]'") from e

from afford.envs.household import HouseholdEnv
from afford.envs.outdoor import OutdoorEnv
from afford.envs.tabletop import TabletopEnv
from afford.envs.traversability import TraversabilityEnv, TraversabilityVectorEnv

__all__ = ["ENV_IDS", "HouseholdEnv", "OutdoorEnv", "TabletopEnv", "TraversabilityEnv", "TraversabilityVectorEnv", "register_envs"]

ENV_IDS: tuple[str, ...] = ("afford/Traversability-v0", "afford/Outdoor-v0", "afford/Tabletop-v0", "afford/Household-v0")
"""The ids :func:`register_envs` registers."""


def register_envs() -> None:
    """Registers every afford environment with Gymnasium (idempotent; run on import)."""
    if "afford/Traversability-v0" not in gymnasium.registry:
        gymnasium.register(
            id="afford/Traversability-v0",
            entry_point="afford.envs.traversability:TraversabilityEnv",
            vector_entry_point="afford.envs.traversability:TraversabilityVectorEnv",
        )
    if "afford/Outdoor-v0" not in gymnasium.registry:
        gymnasium.register(id="afford/Outdoor-v0", entry_point="afford.envs.outdoor:OutdoorEnv")
    if "afford/Tabletop-v0" not in gymnasium.registry:
        gymnasium.register(id="afford/Tabletop-v0", entry_point="afford.envs.tabletop:TabletopEnv")
    if "afford/Household-v0" not in gymnasium.registry:
        gymnasium.register(id="afford/Household-v0", entry_point="afford.envs.household:HouseholdEnv")


register_envs()


def __dir__() -> list[str]:
    return sorted(__all__)
