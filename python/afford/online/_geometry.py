"""Planar poses and frames shared by the seed-003 on-line navigation modules.

A planar pose is ``(x_m, y_m, yaw_rad)`` in the world frame (z up, yaw anticlockwise from +x);
the robot frame has x forward and y left, as everywhere in afford.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core
from afford.exceptions import InvalidParameterError, ShapeError

__all__ = ["ROBOT_LENGTH_M", "ROBOT_WIDTH_M", "as_pose3", "as_pose6", "as_xy", "to_robot", "to_world"]

ROBOT_LENGTH_M: float = float(_core.OUTDOOR_ROBOT_SIZE_M[0])
"""Length of the seed-003 robot (front to back), from its one home: afford-sim's
``outdoor::calibration::ROBOT_SIZE_M``, the body the simulator drives."""
ROBOT_WIDTH_M: float = float(_core.OUTDOOR_ROBOT_SIZE_M[1])
"""Width of the seed-003 robot (afford-sim's ``outdoor::calibration::ROBOT_SIZE_M``)."""

_POSE6_KEYS = ("x", "y", "z", "yaw", "pitch", "roll")


def _vector(name: str, value: Any, keys: tuple[str, ...]) -> NDArray[np.float64]:
    if isinstance(value, Mapping):
        try:
            value = [value[k] for k in keys]
        except KeyError as e:
            raise InvalidParameterError(f"invalid {name} = {dict(value)!r}: missing key {e}") from None
    array = np.asarray(value, dtype=np.float64).reshape(-1)
    if array.shape != (len(keys),):
        raise ShapeError(f"{name} has shape {array.shape}, expected ({len(keys)},) = {keys}")
    if not np.all(np.isfinite(array)):
        raise InvalidParameterError(f"invalid {name} = {array.tolist()}: must be finite")
    return array


def as_pose3(value: Any, name: str = "pose") -> NDArray[np.float64]:
    """``(x, y, yaw)`` from a sequence of 3 numbers or a mapping with those keys."""
    return _vector(name, value, ("x", "y", "yaw"))


def as_xy(value: Any, name: str = "point") -> NDArray[np.float64]:
    """``(x, y)`` from a sequence of 2 (or more: the rest is ignored) numbers or a mapping."""
    if isinstance(value, Mapping):
        return _vector(name, value, ("x", "y"))
    return _vector(name, np.asarray(value, dtype=np.float64).reshape(-1)[:2], ("x", "y"))


def as_pose6(value: Any, name: str = "pose") -> NDArray[np.float64]:
    """``(x, y, z, yaw, pitch, roll)`` from a sequence of 6 numbers or a mapping with those keys."""
    return _vector(name, value, _POSE6_KEYS)


def to_world(points_robot_m: ArrayLike, pose: ArrayLike) -> NDArray[np.float64]:
    """Robot-frame ``(n, 2)`` points to the world frame for the planar ``pose``."""
    p = np.asarray(points_robot_m, dtype=np.float64).reshape(-1, 2)
    x, y, yaw = np.asarray(pose, dtype=np.float64)[:3]
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([x + c * p[:, 0] - s * p[:, 1], y + s * p[:, 0] + c * p[:, 1]])


def to_robot(points_world_m: ArrayLike, pose: ArrayLike) -> NDArray[np.float64]:
    """World-frame ``(n, 2)`` points to the robot frame of the planar ``pose``."""
    p = np.asarray(points_world_m, dtype=np.float64).reshape(-1, 2)
    x, y, yaw = np.asarray(pose, dtype=np.float64)[:3]
    c, s = np.cos(yaw), np.sin(yaw)
    dx, dy = p[:, 0] - x, p[:, 1] - y
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy])
