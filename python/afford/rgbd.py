"""Seed 002's RGB-D rig: :class:`KinectCamera`, :class:`ColorCamera`, :class:`CameraRig`, :func:`look_at`.
"""

from __future__ import annotations

__all__: list[str] = []


def __dir__() -> list[str]:
    return sorted(__all__)
