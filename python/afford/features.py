"""Traversability features of seed 000 (Ugur & Sahin, section 4.1).

From a range image (the standard is 720 x 720):

1. **Downscale** 2 x 2 by the mean to 360 x 360. A downscaled pixel is *valid* iff at least
   one of its four children hit; its range is the mean of the children that hit (or of all
   four, i.e. ``max_range_m``, when none hit).
2. **Points** ``p = range * d`` in the scanner frame (x forward, y left, z up), ``d`` the
   direction of the centre of the 2 x 2 block.
3. **Cells**: a 30 x 30 grid of 12 x 12 downscaled pixels; cell ``(0, 0)`` is the top left.
4. **Normals** ``n = dh x dv`` from central differences of neighbouring points (one-sided where
   a neighbour is invalid or outside the cell, none where both are), oriented toward the
   scanner. Neighbours never cross a cell border, so a cell's features depend on its own pixels
   only and a cell-restricted scan gives exactly the full scan's features for its cells.
5. **Angles** in the scanner frame: latitude ``phi = asin(n_z / |n|)`` in ``[-pi/2, pi/2]``,
   binned ``min(17, floor((phi + pi/2) / 10 deg))`` (bin 17 = ``[80, 90]`` deg: flat ground);
   longitude ``theta = atan2(n_y, n_x)`` in ``[-pi, pi]``, binned
   ``min(17, floor((theta + pi) / 20 deg))`` (a surface facing the scanner from straight ahead
   has ``theta = +-180`` deg, bins 17 | 0).
6. **Per cell, 39 float32 values** in this order: ``dist_min``, ``dist_max``, ``dist_mean`` (m,
   over all 144 downscaled ranges, misses reading ``max_range_m``), then ``phi_b00 .. phi_b17``
   and ``theta_b00 .. theta_b17``: counts divided by the cell's 144 pixels (frequencies; a
   histogram sums to at most 1).

Layout: cell ``k = row * 30 + col`` occupies indices ``k * 39 .. k * 39 + 39`` of the 35,100
values; :func:`traversability_layout` gives every index's ``(row, col, group, bin)`` and name,
e.g. ``r12c15_dist_min`` or ``r12c15_phi_b07``.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford.scanner import RangeImage

__all__ = [
    "FEATURES_PER_CELL",
    "FEATURE_GROUPS",
    "GRID_COLS",
    "GRID_ROWS",
    "N_FEATURES",
    "feature_index",
    "traversability",
    "traversability_layout",
]

N_FEATURES: int = _core.N_FEATURES
"""Features of a full image: 30 * 30 * 39 = 35,100."""
FEATURES_PER_CELL: int = _core.FEATURES_PER_CELL
"""Features of one cell: 3 distances + 18 phi bins + 18 theta bins = 39."""
GRID_ROWS: int = _core.GRID_ROWS
"""Rows of the cell grid (30)."""
GRID_COLS: int = _core.GRID_COLS
"""Columns of the cell grid (30)."""
FEATURE_GROUPS: tuple[str, ...] = tuple(_core.FEATURE_GROUPS)
"""The groups, in order within a cell: ``dist_min``, ``dist_max``, ``dist_mean``, ``phi``, ``theta``."""

LAYOUT_DTYPE = np.dtype([("row", np.uint16), ("col", np.uint16), ("group", "U9"), ("bin", np.uint16), ("name", "U16")])
"""The record of one feature in :func:`traversability_layout`."""


def traversability(image: RangeImage, cells: ArrayLike | None = None, *, threads: int | None = None) -> NDArray[np.float32]:
    """The traversability features of a range image.

    Parameters
    ----------
    image : afford.RangeImage
        A scan whose width and height are divisible by 60 (e.g. 720 x 720). It may be
        cell-restricted if it covers the cells asked for.
    cells : array_like of int, shape (K, 2), optional
        Only these ``(row, col)`` grid cells. Duplicates are dropped and the cells are taken in
        row-major order (sorted), whatever order they are given in.
    threads : int, optional
        Run on a pool of exactly this many threads (default: rayon's global pool).

    Returns
    -------
    ndarray of float32, shape (35100,) or (K' * 39,)
        All features in the layout of :func:`traversability_layout`, or the 39-value blocks of
        the K' distinct requested cells in sorted order.

    Raises
    ------
    afford.InvalidParameterError
        An image size not divisible by 60, a cell outside the grid or not scanned.
    TypeError
        ``image`` is not a RangeImage.

    Examples
    --------
    >>> import afford
    >>> image = afford.Scanner().scan(afford.Scene.standard())
    >>> afford.features.traversability(image).shape
    (35100,)
    >>> afford.features.traversability(image, cells=[(29, 0)]).shape
    (39,)
    """
    if not isinstance(image, RangeImage):
        raise TypeError(f"image must be an afford.RangeImage, not {type(image).__name__}")
    return _core.traversability_features(image._native, _validate.cells(cells), threads=_validate.threads(threads))


def feature_index(row: int, col: int) -> int:
    """The first index of cell ``(row, col)``'s block of 39 features: ``(row * 30 + col) * 39``."""
    row = _validate.integer("row", row, maximum=GRID_ROWS - 1)
    col = _validate.integer("col", col, maximum=GRID_COLS - 1)
    return (row * GRID_COLS + col) * FEATURES_PER_CELL


@lru_cache(maxsize=1)
def _layout() -> NDArray[Any]:
    rows, cols, groups, bins = _core.feature_layout()
    layout = np.empty(N_FEATURES, dtype=LAYOUT_DTYPE)
    layout["row"] = rows
    layout["col"] = cols
    layout["group"] = np.asarray(FEATURE_GROUPS)[groups]
    layout["bin"] = bins
    layout["name"] = _core.feature_names()
    layout.setflags(write=False)
    return layout


def traversability_layout() -> NDArray[Any]:
    """What every feature index means.

    Returns
    -------
    ndarray, shape (35100,), structured dtype :data:`LAYOUT_DTYPE`
        Record ``i`` describes feature ``i``: ``row`` and ``col`` of its grid cell (0..29, row 0
        at the top, column 0 at the far left), ``group`` (one of :data:`FEATURE_GROUPS`),
        ``bin`` (0..17 for the histograms, 0 for the distances) and ``name`` such as
        ``r12c15_phi_b07``. Read-only.

    Examples
    --------
    >>> import afford
    >>> layout = afford.features.traversability_layout()
    >>> [str(name) for name in layout["name"][[0, 10, 35099]]]
    ['r00c00_dist_min', 'r00c00_phi_b07', 'r29c29_theta_b17']
    """
    return _layout()
