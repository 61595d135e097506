"""Argument normalisation shared by the wrappers: types, dtypes and shapes.

Value rules (finite, ranges, overlaps) live in the Rust core; this module only turns Python
arguments into the plain types the native module takes, and raises TypeError / ShapeError
naming the argument where that is impossible.
"""

from __future__ import annotations

import operator
from typing import Any

import numpy as np
from numpy.typing import NDArray

from afford.exceptions import DTypeError, InvalidParameterError, InvalidTypeError, ShapeError

_REAL_KINDS = "iuf"
_INT_KINDS = "iu"


def integer(name: str, value: Any, *, minimum: int = 0, maximum: int = 2**63 - 1) -> int:
    """An int in ``[minimum, maximum]`` (bools and floats are refused)."""
    if isinstance(value, bool) or isinstance(value, (float, np.floating)):
        raise TypeError(f"{name} must be an int, not {type(value).__name__}")
    try:
        number = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an int, not {type(value).__name__}") from None
    if not minimum <= number <= maximum:
        raise InvalidParameterError(f"invalid {name} = {number}: must be in [{minimum}, {maximum}]")
    return number


def real_array(name: str, value: Any) -> NDArray[np.float64]:
    """``value`` as a float64 array; ints convert, bools, complex, strings and objects do not."""
    try:
        array = np.asarray(value)
    except ValueError as e:  # ragged nested sequences
        raise ShapeError(f"{name} is not a rectangular array: {e}") from None
    if array.dtype.kind not in _REAL_KINDS:
        raise DTypeError(f"{name} must hold real numbers, got dtype {array.dtype}")
    return np.ascontiguousarray(array, dtype=np.float64)


def size3(name: str, value: Any) -> tuple[float, float, float]:
    """Three extents ``(lx, ly, lz)`` as floats (their values are checked by the core)."""
    array = real_array(name, value)
    if array.shape != (3,):
        raise ShapeError(f"{name} has shape {array.shape}, expected (3,) = (lx, ly, lz)")
    lx, ly, lz = (float(v) for v in array)
    return (lx, ly, lz)


def robot_pose(value: Any, name: str = "robot_pose") -> tuple[float, float, float]:
    """A pose ``(x, y, yaw)`` as three floats."""
    array = real_array(name, value)
    if array.shape != (3,):
        raise ShapeError(f"{name} has shape {array.shape}, expected (3,) = (x, y, yaw)")
    x, y, yaw = (float(v) for v in array)
    return (x, y, yaw)


def robot_poses(value: Any) -> NDArray[np.float64]:
    """Poses as a C-contiguous ``(N, 3)`` float64 array."""
    array = real_array("robot_poses", value)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ShapeError(f"robot_poses has shape {array.shape}, expected (N, 3) rows of (x, y, yaw)")
    return array


def cells(value: Any) -> list[tuple[int, int]] | None:
    """Grid cells as a list of ``(row, col)`` int pairs, or None for all."""
    if value is None:
        return None
    try:
        array = np.asarray(value)
    except ValueError as e:
        raise ShapeError(f"cells is not a rectangular array: {e}") from None
    if array.size == 0:
        return []
    if array.dtype.kind not in _INT_KINDS:
        raise DTypeError(f"cells must hold integer (row, col) pairs, got dtype {array.dtype}")
    if array.ndim != 2 or array.shape[1] != 2:
        raise ShapeError(f"cells has shape {array.shape}, expected (K, 2) rows of (row, col)")
    return [(int(r), int(c)) for r, c in array.tolist()]


def threads(value: Any) -> int | None:
    """None (rayon's global pool) or a positive thread count."""
    if value is None:
        return None
    return integer("threads", value, minimum=1, maximum=1024)


def renamed_keywords(owner: str, unknown: dict[str, Any], renamed: dict[str, str]) -> None:
    """Refuses keywords ``owner`` does not take, naming the new keyword of a renamed one."""
    for name in unknown:
        if name in renamed:
            raise InvalidTypeError(
                f"{owner} got the old keyword {name!r}: it is now {renamed[name]!r} (units in names)"
            )
        raise InvalidTypeError(f"{owner} got an unexpected keyword argument {name!r}")


def out_array(name: str, value: Any, shape: tuple[int, ...], dtype: type) -> NDArray[Any]:
    """A writeable C-contiguous array of exactly ``shape`` and ``dtype`` to write results into."""
    if not isinstance(value, np.ndarray):
        raise InvalidTypeError(f"{name} must be a numpy array, not {type(value).__name__}")
    if value.dtype != np.dtype(dtype):
        raise DTypeError(f"{name} must have dtype {np.dtype(dtype)}, got {value.dtype}")
    if value.shape != shape:
        raise ShapeError(f"{name} has shape {value.shape}, expected {shape}")
    if not value.flags.writeable:
        raise InvalidParameterError(f"invalid {name}: the array is read-only")
    if not value.flags.c_contiguous:
        raise InvalidParameterError(f"invalid {name}: the array must be C-contiguous")
    return value
