"""Point-cloud kernels for seeds 001 and 002, each the definition PCL uses.

Points are ``(N, 3)`` float arrays in metres (any real dtype; float32 Kinect clouds convert
exactly); rows with a NaN or infinite coordinate (Kinect holes) are skipped by every kernel and
keep their row numbers, so index results refer to the rows you passed. Each kernel's exact
definition (and where it departs from PCL) is in its Rust module doc, ``afford_core::cloud``.

* :func:`voxel_downsample` - ``pcl::VoxelGrid``: the centroid of every occupied voxel.
* :func:`normals` - ``pcl::NormalEstimation``: PCA over the k nearest or the radius
  neighbours, flipped towards the viewpoint, with PCL's ``float`` arithmetic.
* :func:`segment_planes` - seed 002 section 3.2: RANSAC planes (``pcl::SACSegmentation``),
  largest first, refit by least squares.
* :func:`euclidean_clusters` - ``pcl::EuclideanClusterExtraction``.

:data:`CLOUD_DEFAULTS` holds the seed-002 defaults. The cluster sizes (100 to 500 points,
section 3.2.1) are meant for a cloud voxel-downsampled at ``CLOUD_DEFAULTS["cluster_voxel_m"]``
(5 mm): the thesis names no resolution, and on a raw 640 x 480 frame one mug alone has some
2,000 points.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford.exceptions import ShapeError

__all__ = [
    "CLOUD_DEFAULTS",
    "euclidean_clusters",
    "normals",
    "segment_planes",
    "voxel_downsample",
]

CLOUD_DEFAULTS: dict[str, Any] = dict(_core.CLOUD_DEFAULTS)
"""Seed 002's defaults (section 3.2, 3.2.1): ``distance_m`` 0.02, ``max_iterations`` 100,
``min_inliers`` 400, ``remaining_fraction`` 0.4, ``seed`` 0, ``tolerance_m`` 0.05,
``min_size`` 100, ``max_size`` 500, and ``cluster_voxel_m`` 0.005, the cloud resolution the
cluster sizes are read for."""


def _points_array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """``value`` as a C-contiguous ``(N, 3)`` float64 array (NaN rows kept: the kernels skip
    them). The common input check of every ``afford.cloud`` kernel.

    Raises
    ------
    afford.DTypeError
        Not real numbers (bool, complex, strings, objects).
    afford.ShapeError
        Not ``(N, 3)``.
    """
    array = _validate.real_array(name, value)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ShapeError(f"{name} has shape {array.shape}, expected (N, 3) rows of (x, y, z)")
    return array


def _triple(name: str, value: Any) -> tuple[float, float, float]:
    array = _validate.real_array(name, value)
    if array.shape != (3,):
        raise ShapeError(f"{name} has shape {array.shape}, expected (3,) = (x, y, z)")
    x, y, z = (float(v) for v in array)
    return (x, y, z)


def voxel_downsample(points: ArrayLike, voxel_m: float) -> NDArray[np.float64]:
    """The centroid of every occupied voxel of side ``voxel_m`` (``pcl::VoxelGrid``).

    Voxel indices are PCL's (``floor(x / voxel_m)`` evaluated in float32, as PCL does), the
    output order is PCL's (ascending ``i + j nx + k nx ny``), centroids are float64 means.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The cloud (m); NaN rows are skipped.
    voxel_m : float
        Voxel side (m), > 0.

    Returns
    -------
    ndarray of float64, shape (M, 3)

    Raises
    ------
    afford.InvalidParameterError
        ``voxel_m`` not positive and finite; no finite point.
    afford.ShapeError, afford.DTypeError
        ``points`` not an ``(N, 3)`` real array.

    Examples
    --------
    >>> import afford
    >>> afford.cloud.voxel_downsample([[0.01, 0, 0], [0.03, 0, 0], [0.5, 0, 0]], 0.1).round(3)
    array([[0.02, 0.  , 0.  ],
           [0.5 , 0.  , 0.  ]])
    """
    return _core.voxel_downsample(_points_array("points", points), _validate.real("voxel_m", voxel_m))


def normals(
    points: ArrayLike,
    k: int | None = None,
    radius_m: float | None = None,
    viewpoint: ArrayLike = (0.0, 0.0, 0.0),
    *,
    threads: int | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Surface normals and curvature of every row (``pcl::NormalEstimation``).

    The covariance of each point's neighbourhood (the ``k`` nearest points, or every point
    strictly closer than ``radius_m``, the point itself included), its smallest eigenvector as
    the normal, flipped towards ``viewpoint``; curvature ``l0 / (l0 + l1 + l2)``. Computed with
    PCL's float32 operations in PCL's order (the values are float32 results, widened).

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The cloud (m); NaN rows are skipped and give NaN rows.
    k : int, optional
        Number of nearest neighbours, in ``[3, finite points]``. Exactly one of ``k`` and
        ``radius_m``.
    radius_m : float, optional
        Neighbourhood radius (m), > 0.
    viewpoint : array_like, shape (3,), default (0, 0, 0)
        Normals point towards it (the sensor: the origin of a camera-frame cloud).
    threads : int, optional
        Run on a pool of this many threads (default: all cores). Results do not depend on it.

    Returns
    -------
    normals : ndarray of float64, shape (N, 3)
        Unit normals; NaN for NaN rows and for points with fewer than 3 neighbours (as PCL).
    curvature : ndarray of float64, shape (N,)

    Raises
    ------
    afford.InvalidParameterError
        Neither or both of ``k`` / ``radius_m``; ``k`` below 3 or above the finite points;
        ``radius_m`` not positive; a non-finite viewpoint; no finite point.
    afford.ShapeError, afford.DTypeError, afford.InvalidTypeError
        Wrong shapes, dtypes or types.

    Examples
    --------
    >>> import numpy as np, afford
    >>> grid = np.array([[x, y, 1.0] for x in range(5) for y in range(5)]) * 0.01
    >>> n, c = afford.cloud.normals(grid, k=8)
    >>> n[12], c[12]
    (array([ 0.,  0., -1.]), np.float64(0.0))
    """
    cloud = _points_array("points", points)
    k_value = None if k is None else _validate.integer("k", k)
    radius = None if radius_m is None else _validate.real("radius_m", radius_m)
    vp = _triple("viewpoint", viewpoint)
    threads_value = None if threads is None else _validate.integer("threads", threads, minimum=1)
    return _core.normals(cloud, k_value, radius, vp, threads=threads_value)


def segment_planes(
    points: ArrayLike,
    distance_m: float = CLOUD_DEFAULTS["distance_m"],
    max_iterations: int = CLOUD_DEFAULTS["max_iterations"],
    min_inliers: int = CLOUD_DEFAULTS["min_inliers"],
    remaining_fraction: float = CLOUD_DEFAULTS["remaining_fraction"],
    seed: int = CLOUD_DEFAULTS["seed"],
    *,
    threads: int | None = None,
) -> list[tuple[NDArray[np.float64], NDArray[np.int64]]]:
    """Seed 002's plane extraction (section 3.2): RANSAC planes, largest first.

    Each plane is ``pcl::SACSegmentation`` (plane model, RANSAC, at most ``max_iterations``
    hypotheses with PCL's adaptive stop at 0.99 confidence, inliers strictly closer than
    ``distance_m``, refit on its inliers by least squares and its inliers selected again); its
    inliers are removed and the next plane searched while the points left are at least
    ``remaining_fraction`` of the initial finite points. A plane with fewer than
    ``min_inliers`` inliers ends the search.

    The thesis prints 0.3 in its formula and 0.4 in its words; the default is 0.4, the value the
    text says was tuned (the printed formula is PCL's tutorial loop as written), which also
    stops earlier and so keeps small planar objects, the stated purpose.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The cloud (m); NaN rows are skipped.
    distance_m : float, default 0.02
    max_iterations : int, default 100
    min_inliers : int, default 400
    remaining_fraction : float, default 0.4
        In ``[0, 1]``.
    seed : int, default 0
        Plane ``i`` draws from ChaCha8 stream ``i`` of this seed.
    threads : int, optional
        Pool size (default: all cores); results do not depend on it.

    Returns
    -------
    list of (coefficients, inliers)
        ``coefficients`` ``(4,)`` float64 ``[a, b, c, d]`` with ``a x + b y + c z + d = 0``,
        unit normal, ``d >= 0`` (the origin on the normal's side); ``inliers`` ``(K,)``
        int64 rows, ascending. Empty if no plane has ``min_inliers`` inliers.

    Raises
    ------
    afford.InvalidParameterError
        A parameter out of range (named); no finite point.
    afford.ShapeError, afford.DTypeError, afford.InvalidTypeError
        Wrong shapes, dtypes or types.

    Examples
    --------
    >>> import numpy as np, afford
    >>> floor = np.array([[x, y, 0.0] for x in range(40) for y in range(40)]) * 0.025
    >>> [(c.round(6) + 0.0, len(i)) for c, i in afford.cloud.segment_planes(floor)]
    [(array([0., 0., 1., 0.]), 1600)]
    """
    cloud = _points_array("points", points)
    threads_value = None if threads is None else _validate.integer("threads", threads, minimum=1)
    return _core.segment_planes(
        cloud,
        _validate.real("distance_m", distance_m),
        _validate.integer("max_iterations", max_iterations),
        _validate.integer("min_inliers", min_inliers),
        _validate.real("remaining_fraction", remaining_fraction),
        _validate.integer("seed", seed, maximum=2**64 - 1),
        threads=threads_value,
    )


def euclidean_clusters(
    points: ArrayLike,
    tolerance_m: float = CLOUD_DEFAULTS["tolerance_m"],
    min_size: int = CLOUD_DEFAULTS["min_size"],
    max_size: int = CLOUD_DEFAULTS["max_size"],
) -> list[NDArray[np.int64]]:
    """Euclidean clusters (``pcl::EuclideanClusterExtraction``): the connected components of
    the points joined when strictly closer than ``tolerance_m``, kept if their size is in
    ``[min_size, max_size]``.

    The defaults are seed 002 section 3.2.1's (5 cm, 100 to 500 points), meant for a cloud
    voxel-downsampled at ``CLOUD_DEFAULTS["cluster_voxel_m"]`` (5 mm); pass other sizes for
    raw frames.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The cloud (m); NaN rows belong to no cluster.
    tolerance_m : float, default 0.05
    min_size, max_size : int, default 100, 500
        Clusters outside the range are dropped (not split).

    Returns
    -------
    list of ndarray of int64
        Each cluster's rows, ascending; clusters largest first (equal sizes: smallest row
        first), as PCL orders them.

    Raises
    ------
    afford.InvalidParameterError
        ``tolerance_m`` not positive; ``max_size < min_size``; no finite point.
    afford.ShapeError, afford.DTypeError, afford.InvalidTypeError
        Wrong shapes, dtypes or types.

    Examples
    --------
    >>> import afford
    >>> afford.cloud.euclidean_clusters([[0, 0, 0], [0.04, 0, 0], [1, 0, 0]], min_size=1)
    [array([0, 1]), array([2])]
    """
    return _core.euclidean_clusters(
        _points_array("points", points),
        _validate.real("tolerance_m", tolerance_m),
        _validate.integer("min_size", min_size),
        _validate.integer("max_size", max_size),
    )


def __dir__() -> list[str]:
    return sorted(__all__)
