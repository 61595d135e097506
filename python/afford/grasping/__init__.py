"""Seed 002's active grasping (chapter 5): the model-based object tracker of section 5.2
(:mod:`afford.grasping.tracker`) and the rig's transforms of section 5.3 that turn its tracked
point into the gripper's and the base's frames.
"""

from __future__ import annotations

from afford.grasping import tracker as _tracker
from afford.grasping.tracker import (
    TRACKER_DEFAULTS,
    ObjectTracker,
    Track,
    TrackerModel,
    camera_to_base_m,
    camera_to_gripper_m,
    camera_to_neck_m,
    camera_to_world_m,
)

# The package's public names are the tracker module's (one list, kept there).
__all__ = list(_tracker.__all__)

def __dir__() -> list[str]:
    return sorted(__all__)
