"""The exception tree of afford, rooted at :class:`AffordError`.

Every error afford raises on bad input is an :class:`AffordError` and also the builtin a
caller would expect: invalid values are :class:`ValueError`, wrong types or dtypes are
:class:`TypeError`. Messages name the offending parameter and its value, e.g.
``invalid radius = -1: must be in (0, 100]``.

The native module ``afford._core`` raises these classes; its single mapping from the Rust
error enums lives in ``crates/afford-py/src/errors.rs``.
"""

from __future__ import annotations

__all__ = [
    "AffordError",
    "CorruptShardError",
    "DTypeError",
    "DatasetError",
    "DatasetLockedError",
    "InvalidParameterError",
    "InvalidTypeError",
    "ParseError",
    "SceneError",
    "ShapeError",
    "StorageError",
]


class AffordError(Exception):
    """Base class of every error afford raises on purpose."""


class InvalidParameterError(AffordError, ValueError):
    """A parameter is NaN, infinite or outside its valid range."""


class SceneError(AffordError, ValueError):
    """A scene is inconsistent: two of its objects interpenetrate."""


class ShapeError(AffordError, ValueError):
    """An array has the wrong shape."""


class ParseError(AffordError, ValueError):
    """A scene file could not be parsed."""


class InvalidTypeError(AffordError, TypeError):
    """A parameter has the wrong type (e.g. a string where a number is needed)."""


class DTypeError(InvalidTypeError):
    """An array has the wrong dtype (e.g. complex or strings where reals are needed)."""


class DatasetError(AffordError, ValueError):
    """A dataset directory is not a dataset, holds another config, or a shard is missing or corrupt."""


class CorruptShardError(DatasetError):
    """A committed shard is missing, truncated, or its bytes differ from its manifest sha256."""


class DatasetLockedError(DatasetError):
    """Another process is writing the dataset directory (its advisory lock is held)."""


class StorageError(AffordError, OSError):
    """The filesystem refused an operation: a path that cannot be created, a read-only
    directory, a full disk, a file where a directory should be. The message names the path
    and the cause; ``errno`` is the underlying one."""


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
