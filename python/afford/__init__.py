"""afford: a fast, reproducible laboratory for robots that learn affordances.

The public API: scene primitives (:class:`Box`, :class:`Sphere`, :class:`Cylinder`,
:class:`Scene`), the laser :class:`Scanner` and its :class:`RangeImage`, the
:mod:`afford.features` of seed 000, and the exception tree rooted at :class:`AffordError`.
The native code lives in ``afford._core`` (Rust, PyO3); use this package rather than that module.
"""

from __future__ import annotations

from afford import _core
from afford.exceptions import (
    AffordError,
    DatasetError,
    DTypeError,
    InvalidParameterError,
    ParseError,
    SceneError,
    ShapeError,
)
from afford.scene import Box, Cylinder, Scene, SceneObject, Sphere
from afford.scanner import RangeImage, Scanner
from afford import camera, data, features, sim

__version__: str = _core.__version__
"""The afford version (the Rust crates and the Python package share it)."""

__all__ = [
    "AffordError",
    "Box",
    "DatasetError",
    "Cylinder",
    "DTypeError",
    "InvalidParameterError",
    "ParseError",
    "RangeImage",
    "Scanner",
    "Scene",
    "SceneError",
    "SceneObject",
    "ShapeError",
    "Sphere",
    "__version__",
    "camera",
    "data",
    "features",
    "sim",
]
