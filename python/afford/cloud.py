"""Point-cloud kernels for seeds 001 and 002, each the definition PCL uses.

Points are ``(N, 3)`` float arrays in metres; rows with a NaN (Kinect holes) are skipped.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford.exceptions import ShapeError

__all__: list[str] = [
    "SUPERVOXEL_DEFAULTS",
    "Supervoxels",
    "mean_shift",
    "supervoxels",
]

SUPERVOXEL_DEFAULTS: dict[str, float] = dict(_core.SUPERVOXEL_DEFAULTS)
"""PCL SupervoxelClustering's default importances (colour 0.1, spatial 0.4, normal 1.0)."""


def _rows(name: str, value: ArrayLike, width: int) -> NDArray[np.float64]:
    array = _validate.real_array(name, value)
    if array.ndim != 2 or array.shape[1] != width:
        raise ShapeError(f"{name} has shape {array.shape}, expected (n, {width})")
    return array


def mean_shift(
    features: ArrayLike,
    bandwidth: float,
    *,
    bin_seeding: bool = False,
    min_bin_freq: int = 1,
    cluster_all: bool = True,
    max_iter: int = 300,
    threads: int | None = None,
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Mean shift with a flat kernel: ``sklearn.cluster.MeanShift``'s definition, step for step
    (seed 001 groups supervoxel features with it, its ref. 18).

    Every sample (or, with ``bin_seeding``, every grid cell of side ``bandwidth`` holding at
    least ``min_bin_freq`` samples) seeds a climb to the mean of the samples within
    ``bandwidth``, until it moves by at most ``1e-3 * bandwidth`` or ``max_iter`` times; end
    points are sorted by how many samples their last window held, a centre within ``bandwidth``
    of a more populated one is dropped, and each sample takes its nearest centre.

    Parameters
    ----------
    features : array_like, shape (n, d)
        Samples (finite).
    bandwidth : float
        Kernel radius, > 0 (scikit-learn's ``bandwidth``; no estimate is made here).
    bin_seeding, min_bin_freq, cluster_all, max_iter
        As scikit-learn's ``MeanShift``; with ``cluster_all=False`` samples farther than
        ``bandwidth`` from every centre get label -1.
    threads : int, optional
        Run on a pool of this many threads (the result is the same for any count).

    Returns
    -------
    labels : ndarray of int64, shape (n,)
    centers : ndarray of float64, shape (k, d)
        Most populated first, as scikit-learn's ``cluster_centers_``.

    Raises
    ------
    afford.InvalidParameterError
        Non-positive ``bandwidth``, a non-finite sample, ``min_bin_freq < 1``, or no sample
        within ``bandwidth`` of any seed.

    >>> labels, centers = mean_shift([[1, 1], [2, 1], [1, 0], [4, 7], [3, 5], [3, 6]], 2.0)
    >>> labels.tolist()
    [1, 1, 1, 0, 0, 0]
    """
    x = _validate.real_array("features", features)
    if x.ndim != 2:
        raise ShapeError(f"features has shape {x.shape}, expected (n, d)")
    labels, centers, _ = _core.mean_shift(
        x,
        _validate.real("bandwidth", bandwidth),
        bin_seeding=_validate.boolean("bin_seeding", bin_seeding),
        min_bin_freq=_validate.integer("min_bin_freq", min_bin_freq),
        cluster_all=_validate.boolean("cluster_all", cluster_all),
        max_iter=_validate.integer("max_iter", max_iter),
        threads=_validate.threads(threads),
    )
    return labels, centers


@dataclass(frozen=True, repr=False)
class Supervoxels:
    """VCCS supervoxels of one cloud (:func:`supervoxels`). Labels start at 1; 0 is "none".

    Voxels are in PCL's order (the adjacency octree's depth-first order); supervoxels in
    ascending label order (gaps where a seed's supervoxel emptied, as in PCL).
    """

    voxel_centroids: NDArray[np.float64]
    """(V, 3) mean position of each voxel's points (m)."""
    voxel_colors: NDArray[np.float64]
    """(V, 3) mean colour of each voxel's points (0..255)."""
    voxel_normals: NDArray[np.float64]
    """(V, 3) unit normal of each voxel (normalised sum of its points' finite normals)."""
    voxel_labels: NDArray[np.uint32]
    """(V,) supervoxel label of each voxel."""
    point_voxels: NDArray[np.int64]
    """(N,) each input point's voxel, -1 for a skipped (non-finite) point."""
    point_labels: NDArray[np.uint32]
    """(N,) each input point's supervoxel label."""
    labels: NDArray[np.uint32]
    """(S,) the supervoxels' labels, ascending."""
    centroids: NDArray[np.float64]
    """(S, 3) each supervoxel's centroid (mean of its voxel centroids, m)."""
    colors: NDArray[np.float64]
    """(S, 3) each supervoxel's mean voxel colour (0..255)."""
    normals: NDArray[np.float64]
    """(S, 3) each supervoxel's unit normal."""
    sizes: NDArray[np.int64]
    """(S,) number of voxels in each supervoxel."""
    adjacency: dict[int, NDArray[np.uint32]]
    """label -> ascending labels of the adjacent supervoxels."""
    iterations: int
    """Expansion passes run: ``int(1.8 seed_m / voxel_m) - 1``."""

    def __repr__(self) -> str:
        return f"Supervoxels({len(self.labels)} supervoxels over {len(self.voxel_labels)} voxels)"


def supervoxels(
    points: ArrayLike,
    colors: ArrayLike,
    normals: ArrayLike,
    voxel_m: float,
    seed_m: float,
    *,
    color_importance: float = SUPERVOXEL_DEFAULTS["color_importance"],
    spatial_importance: float = SUPERVOXEL_DEFAULTS["spatial_importance"],
    normal_importance: float = SUPERVOXEL_DEFAULTS["normal_importance"],
    threads: int | None = None,
) -> Supervoxels:
    """VCCS supervoxels (Papon et al. 2013) as PCL 1.13's ``SupervoxelClustering`` computes them
    with input normals and ``extract()`` (seed 001, section III-A); the steps, and PCL's quirks
    kept on purpose, are in ``afford_core::cloud::supervoxels``.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Points (m); rows with a non-finite coordinate are skipped.
    colors : array_like, shape (N, 3)
        RGB per point in [0, 255] (e.g. a uint8 image's colours).
    normals : array_like, shape (N, 3)
        A normal per point (e.g. :func:`normals`); non-finite normals add nothing to their voxel.
    voxel_m : float
        Voxel side (m), > 0.
    seed_m : float
        Seed resolution (m), > ``voxel_m / 0.9``.
    color_importance, spatial_importance, normal_importance : float
        Weights (>= 0) of the colour (RGB / 255), spatial (m / ``seed_m``) and normal
        (1 - |cos|) distances; PCL's defaults.
    threads : int, optional
        Run on a pool of this many threads (the result is the same for any count).

    Returns
    -------
    Supervoxels

    Raises
    ------
    afford.InvalidParameterError
        A non-positive resolution, ``seed_m`` too small for one pass, a negative importance, a
        colour outside [0, 255], or no finite point.
    afford.ShapeError
        Arrays not ``(N, 3)`` or of different lengths.
    """
    p = _rows("points", points, 3)
    c = _rows("colors", colors, 3)
    n = _rows("normals", normals, 3)
    out: dict[str, Any] = _core.supervoxels(
        p,
        c,
        n,
        _validate.real("voxel_m", voxel_m),
        _validate.real("seed_m", seed_m),
        color_importance=_validate.real("color_importance", color_importance),
        spatial_importance=_validate.real("spatial_importance", spatial_importance),
        normal_importance=_validate.real("normal_importance", normal_importance),
        threads=_validate.threads(threads),
    )
    labels = out["labels"]
    out["adjacency"] = {int(label): neighbours for label, neighbours in zip(labels, out["adjacency"])}
    return Supervoxels(**out)


def __dir__() -> list[str]:
    return sorted(__all__)
