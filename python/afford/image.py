"""Seed 002's 2D global descriptors of RGB crops (HSV histogram, GLCM texture, edge orientations).
"""

from __future__ import annotations

__all__: list[str] = []


def __dir__() -> list[str]:
    return sorted(__all__)
