"""Argument normalisation shared by the wrappers: types, dtypes and shapes.

Value rules (finite, ranges, overlaps) live in the Rust core; this module only turns Python
arguments into the plain types the native module takes, and raises TypeError / ShapeError
naming the argument where that is impossible.
"""

from __future__ import annotations

import functools
import inspect
import operator
import re
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from afford.exceptions import DTypeError, InvalidParameterError, InvalidTypeError, ShapeError

_REAL_KINDS = "iuf"
_INT_KINDS = "iu"


def type_error(name: str, value: Any, expected: str) -> InvalidTypeError:
    """The one wording of a wrong type: the parameter, the value (shortened) and what it must be."""
    shown = repr(value)
    if len(shown) > 60:
        shown = shown[:57] + "..."
    return InvalidTypeError(f"{name} must be {expected}, got {shown} ({type(value).__name__})")


_F = TypeVar("_F", bound=Callable[..., Any])
# PyO3's message when it cannot convert an argument: "argument 'x': must be real number, not str".
_PYO3_ARGUMENT = re.compile(r"argument '(\w+)': (.*)", re.S)


def native_types(fn: _F) -> _F:
    """Decorates a wrapper whose arguments go to ``afford._core`` as they are: PyO3's TypeError
    for an argument it cannot convert becomes :class:`afford.InvalidTypeError` naming the
    parameter, the value and PyO3's expected type."""
    signature = inspect.signature(fn)

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except InvalidTypeError:
            raise
        except TypeError as e:
            match = _PYO3_ARGUMENT.match(str(e))
            if match is None:
                raise
            name, reason = match.groups()
            bound = signature.bind_partial(*args, **kwargs).arguments
            value = f" = {bound[name]!r}" if name in bound else ""
            raise InvalidTypeError(f"invalid type for {name}{value}: {reason}") from None

    return wrapper  # type: ignore[return-value]


def real(name: str, value: Any) -> float:
    """A Python float from an int or float (numpy scalars included); bools, strings, None and
    everything else raise :class:`afford.InvalidTypeError`. Values are checked by the core."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise type_error(name, value, "a real number")
    return float(value)


def boolean(name: str, value: Any) -> bool:
    """A bool (numpy's included); 0/1 and strings are refused."""
    if not isinstance(value, (bool, np.bool_)):
        raise type_error(name, value, "a bool")
    return bool(value)


def text(name: str, value: Any) -> str:
    """A str."""
    if not isinstance(value, str):
        raise type_error(name, value, "a str")
    return value


def integer(name: str, value: Any, *, minimum: int = 0, maximum: int = 2**63 - 1) -> int:
    """An int in ``[minimum, maximum]`` (bools and floats are refused)."""
    if isinstance(value, (bool, np.bool_)) or isinstance(value, (float, np.floating)):
        raise type_error(name, value, "an int")
    try:
        number = operator.index(value)
    except TypeError:
        raise type_error(name, value, "an int") from None
    if not minimum <= number <= maximum:
        raise InvalidParameterError(f"invalid {name} = {number}: must be in [{minimum}, {maximum}]")
    return number


def workers(value: Any) -> int | None:
    """A collection's ``workers``: ``None`` (all cores) or a positive int; anything else is an
    :class:`InvalidParameterError` naming it (a collect's documented error, not a TypeError)."""
    if value is not None and (not isinstance(value, int) or isinstance(value, bool) or value < 1):
        raise InvalidParameterError(f"invalid workers = {value!r}: must be a positive integer")
    return value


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
    if value is None or isinstance(value, (str, bytes, int, float)):
        raise type_error(name, value, "three numbers (lx, ly, lz)")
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
