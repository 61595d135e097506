"""Point-cloud kernels for seeds 001 and 002, each the definition PCL uses.

Points are ``(N, 3)`` float arrays in metres; rows with a NaN (Kinect holes) are skipped.
"""

from __future__ import annotations

__all__: list[str] = []


def __dir__() -> list[str]:
    return sorted(__all__)
