"""afford: a fast, reproducible laboratory for robots that learn affordances.

The public API: scene primitives (:class:`Box`, :class:`Sphere`, :class:`Cylinder`,
:class:`Scene`, read from and written to scene files), the laser :class:`Scanner` and its
:class:`RangeImage`, seed 002's RGB-D rig (:class:`KinectCamera`, :class:`ColorCamera`,
:class:`CameraRig`, :func:`look_at`, :class:`RgbdFrame`; :mod:`afford.rgbd`), the exception tree
rooted at :class:`AffordError` (every bad value is also a ValueError, every bad type an
:class:`InvalidTypeError`, also a TypeError), and the submodules:
:mod:`afford.features` (seed 000's range-image features, seed 003's patch features),
:mod:`afford.sim` (the traversability and outdoor worlds), :mod:`afford.camera` (seed 003's
stereo-like camera), :mod:`afford.objects` (seed 002's household object set),
:mod:`afford.data` (datasets), and, imported on use, :mod:`afford.learn`,
:mod:`afford.online`, :mod:`afford.experiments`, :mod:`afford.bench`, :mod:`afford.viz` and
:mod:`afford.hypotheses` (seed 001's tabletop perception).
The native code lives in ``afford._core`` (Rust, PyO3); use this package rather than that module.
"""

from __future__ import annotations

from afford import _core
from afford.exceptions import (
    AffordError,
    CorruptShardError,
    DatasetError,
    DatasetLockedError,
    DTypeError,
    InvalidParameterError,
    InvalidTypeError,
    ParseError,
    SceneError,
    ShapeError,
    StorageError,
)
from afford.scene import (
    Box,
    Capsule,
    Checker,
    Compound,
    Cylinder,
    Ellipsoid,
    Frustum,
    HollowCylinder,
    LabelBand,
    Noise,
    Scene,
    SceneObject,
    Sphere,
    Stripes,
    Uniform,
)
from afford.scanner import RangeImage, Scanner
from afford.rgbd import CameraRig, ColorCamera, KinectCamera, RgbdFrame, look_at
from afford import camera, cloud, data, features, image, objects, rgbd, sim

__version__: str = _core.__version__
"""The afford version (the Rust crates and the Python package share it)."""

__all__ = [
    "AffordError",
    "Box",
    "CameraRig",
    "Capsule",
    "Checker",
    "ColorCamera",
    "Compound",
    "CorruptShardError",
    "Cylinder",
    "DTypeError",
    "DatasetError",
    "DatasetLockedError",
    "Ellipsoid",
    "Frustum",
    "HollowCylinder",
    "InvalidParameterError",
    "InvalidTypeError",
    "KinectCamera",
    "LabelBand",
    "Noise",
    "ParseError",
    "RangeImage",
    "RgbdFrame",
    "Scanner",
    "Scene",
    "SceneError",
    "SceneObject",
    "ShapeError",
    "Sphere",
    "StorageError",
    "Stripes",
    "Uniform",
    "__version__",
    "camera",
    "cloud",
    "data",
    "features",
    "image",
    "look_at",
    "objects",
    "rgbd",
    "sim",
]


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
