"""Point-cloud kernels for seeds 001 and 002, each the definition PCL uses.

Points are ``(N, 3)`` float arrays in metres; rows with a NaN (Kinect holes) are skipped.

Descriptors (PCL 1.13's ``FPFHEstimation`` and ``VFHEstimation``, computed in float32 with
PCL's order of operations so that the bins are PCL's): :func:`fpfh` per point, :func:`vfh`
per object. The definitions, step by step, are in afford-core's ``cloud::fpfh`` and
``cloud::vfh`` module docs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford.exceptions import ShapeError

__all__: list[str] = ["FPFH_LEN", "VFH_LEN", "fpfh", "vfh"]

FPFH_LEN: int = _core.FPFH_LEN
"""Length of an FPFH signature: 3 angular features x 11 bins = 33."""
VFH_LEN: int = _core.VFH_LEN
"""Length of a VFH signature: 4 shape features x 45 bins + 128 viewpoint bins = 308."""


def _rows3(name: str, value: Any) -> NDArray[np.float64]:
    """``value`` as a C-contiguous ``(N, 3)`` float64 array."""
    array = _validate.real_array(name, value)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ShapeError(f"{name} has shape {array.shape}, expected (N, 3)")
    return array


def fpfh(points: ArrayLike, normals: ArrayLike, radius_m: float, *, threads: int | None = None) -> NDArray[np.float32]:
    """Fast Point Feature Histograms (PCL 1.13 ``FPFHEstimation``), one per point.

    For each point, the SPFH over its neighbours within ``radius_m`` (the pair features
    ``f1 = atan2(w.n2, u.n2)``, ``f2 = v.n2``, ``f3 = u.d / |d|`` of its Darboux frame, 11 bins
    each, ``100 / (n - 1)`` per pair); then the FPFH: the neighbours' SPFH weighted by one over
    the *squared* distance (PCL's weight), each 11-bin part scaled to sum to 100. As in PCL, the
    point's own SPFH is not added.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Points in metres; rows with a non-finite coordinate are skipped.
    normals : array_like, shape (N, 3)
        Unit normals, one per point (e.g. :func:`normals` with ``radius_m``); rows with a
        non-finite component are skipped.
    radius_m : float
        Neighbourhood radius (strict: a point at exactly ``radius_m`` is outside).
    threads : int, optional
        Run on a pool of exactly this many threads (default: rayon's global pool). The result
        is bit-identical for any thread count.

    Returns
    -------
    ndarray of float32, shape (N, 33)
        ``f1`` bins 0..10, ``f2`` bins 11..21, ``f3`` bins 22..32. A row whose point or normal
        is not finite is NaN (and no other row uses it); a point with no neighbour but itself
        is all zeros.

    Raises
    ------
    afford.InvalidParameterError
        Empty ``points``, no row with a finite point and normal, ``radius_m`` not finite and
        positive.
    afford.ShapeError
        ``points`` or ``normals`` not ``(N, 3)``, or of different lengths.
    TypeError
        Non-numeric arrays or ``radius_m``.

    Examples
    --------
    >>> import numpy as np, afford
    >>> grid = np.stack(np.meshgrid(np.arange(5), np.arange(5)), -1).reshape(-1, 2) * 0.01
    >>> points = np.c_[grid, np.zeros(25)]
    >>> normals = np.tile([0.0, 0.0, 1.0], (25, 1))
    >>> h = afford.cloud.fpfh(points, normals, radius_m=0.025)
    >>> h.shape, float(h[12, 5]), float(h[12, 16]), float(h[12, 27])
    ((25, 33), 100.0, 100.0, 100.0)
    """
    points_array = _rows3("points", points)
    normals_array = _rows3("normals", normals)
    if normals_array.shape[0] != points_array.shape[0]:
        raise ShapeError(f"normals has shape {normals_array.shape}, expected ({points_array.shape[0]}, 3): one per point")
    radius = _validate.real("radius_m", radius_m)
    result: NDArray[np.float32] = _core.fpfh(points_array, normals_array, radius, threads=_validate.threads(threads))
    return result


def vfh(points: ArrayLike, normals: ArrayLike, viewpoint: ArrayLike = (0.0, 0.0, 0.0)) -> NDArray[np.float32]:
    """The Viewpoint Feature Histogram of one object (PCL 1.13 ``VFHEstimation``, defaults).

    The pair features between the centroid (with the mean normal) and every point, binned
    into 45 bins each for ``f1``, ``f2``, ``f3`` (PCL 1.13 bins all three as angles), ``100 /
    (n - 1)`` per point; the 45 distance bins stay zero (PCL's ``size_component_`` is off);
    then 128 bins of the angle between each normal and the direction from the centroid to the
    viewpoint, ``100 / n`` per point.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The object's points in metres; rows with a non-finite coordinate are skipped.
    normals : array_like, shape (N, 3)
        One unit normal per point; rows with a non-finite component are skipped.
    viewpoint : array_like, shape (3,)
        The sensor position in the points' frame (default the origin, a camera-frame cloud).

    Returns
    -------
    ndarray of float32, shape (308,)
        ``f1`` bins 0..44, ``f2`` 45..89, ``f3`` 90..134, distance 135..179 (zeros), viewpoint
        180..307.

    Raises
    ------
    afford.InvalidParameterError
        Empty ``points``, fewer than two rows with a finite point and normal, a non-finite
        ``viewpoint``.
    afford.ShapeError
        ``points`` or ``normals`` not ``(N, 3)``, of different lengths, or ``viewpoint`` not
        three numbers.

    Examples
    --------
    >>> import numpy as np, afford
    >>> grid = np.stack(np.meshgrid(np.arange(10), np.arange(10)), -1).reshape(-1, 2) * 0.01
    >>> points = np.c_[grid, np.ones(100)]
    >>> normals = np.tile([0.0, 0.0, -1.0], (100, 1))
    >>> h = afford.cloud.vfh(points, normals)
    >>> h.shape, round(float(h[180:].sum()), 3)
    ((308,), 100.0)
    """
    points_array = _rows3("points", points)
    normals_array = _rows3("normals", normals)
    if normals_array.shape[0] != points_array.shape[0]:
        raise ShapeError(f"normals has shape {normals_array.shape}, expected ({points_array.shape[0]}, 3): one per point")
    view = _validate.real_array("viewpoint", viewpoint)
    if view.shape != (3,):
        raise ShapeError(f"viewpoint has shape {view.shape}, expected (3,) = (x, y, z)")
    vx, vy, vz = (float(v) for v in view)
    result: NDArray[np.float32] = _core.vfh(points_array, normals_array, (vx, vy, vz))
    return result


def __dir__() -> list[str]:
    return sorted(__all__)
