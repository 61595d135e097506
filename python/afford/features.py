"""Traversability features of seed 000 (Ugur & Sahin, section 4.1), and the 13-D patch
features of seed 003 (Kim et al., section III-F; :func:`patches`, at the end of this module).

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

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford import exceptions as afford_exceptions
from afford.scanner import RangeImage

__all__ = [
    "FEATURES_PER_CELL",
    "FEATURE_GROUPS",
    "GRID_COLS",
    "GRID_ROWS",
    "LAWS_MASK_NAMES",
    "N_FEATURES",
    "PatchFeatures",
    "feature_index",
    "laws_masks",
    "laws_responses",
    "patch_grid",
    "patches",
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
        raise _validate.type_error("image", image, "an afford.RangeImage")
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


# --- Seed 003: patch features (Kim et al., section III-F) -------------------------------------

_PATCH_DEFAULTS: dict[str, Any] = dict(_core.PATCH_DEFAULTS)
"""The patch features' defaults, from their one home: afford-core's ``PatchConfig::default()``."""

PATCH_PX: int = _core.PATCH_PX
"""Side of a square patch in pixels (12, the paper's): afford-core's ``PATCH_PX``."""
N_PATCH_DIMS: int = _core.N_PATCH_DIMS
"""Dimensions of a patch feature (13): ``N_HEIGHT_BINS`` height bins, then ``N_TEXTURE_BINS``."""
N_HEIGHT_BINS: int = _core.N_HEIGHT_BINS
"""Bins of the height histogram (5), feature indices ``0..5``."""
N_TEXTURE_BINS: int = _core.N_TEXTURE_BINS
"""Bins of the Laws-texture histogram (8, one per mask), feature indices ``5..13``."""

LAWS_MASK_NAMES: tuple[str, ...] = tuple(_core.LAWS_MASK_NAMES)
"""The eight Laws masks in texture-bin order: ``L5E5, E5L5, L5S5, S5L5, L5W5, W5L5, L5R5, R5L5``."""


@dataclass(frozen=True)
class PatchFeatures:
    """The 13-D features of the kept patches of one image, in row-major patch order."""

    features: NDArray[np.float32]
    """``(K, 13)``: the 5-bin height histogram, then the 8-bin Laws-texture histogram."""
    centers_xy: NDArray[np.float32]
    """``(K, 2)``: mean ``(x, y)`` of each patch's valid points (m), to find its local-map cell."""
    rows: NDArray[np.int32]
    """``(K,)``: patch row in the grid (0 at the top)."""
    cols: NDArray[np.int32]
    """``(K,)``: patch column in the grid (0 at the left)."""
    valid_fraction: NDArray[np.float32]
    """``(K,)``: fraction of the patch's pixels with a range return (> ``min_valid_fraction``)."""
    grid_shape: tuple[int, int]
    """``(rows, cols)`` of the whole grid: ``(16, 21)`` at 192 x 256."""
    grid_offset: tuple[int, int]
    """Pixel ``(row, col)`` of the top-left corner of patch ``(0, 0)``: ``(0, 2)`` at 192 x 256."""

    def __repr__(self) -> str:
        rows, cols = self.grid_shape
        return f"PatchFeatures({self.features.shape[0]} of {rows * cols} patches kept, {self.features.shape[1]} features each, grid {rows}x{cols})"


def _image(name: str, value: ArrayLike, dtype: type, shape: tuple[int, ...] | None) -> NDArray[Any]:
    array = np.asarray(value)
    if dtype is np.bool_:
        if array.dtype != np.bool_:
            raise afford_exceptions.DTypeError(f"{name} must be a boolean array, got dtype {array.dtype}")
    else:
        array = _validate.real_array(name, array)
    if shape is not None and array.shape != shape:
        raise afford_exceptions.ShapeError(f"{name} has shape {array.shape}, expected {shape}")
    return np.ascontiguousarray(array, dtype=dtype)


def patch_grid(height: int, width: int, patch_size: int = PATCH_PX) -> tuple[int, int, int, int]:
    """``(rows, cols, row_offset, col_offset)`` of the centred patch grid of an ``height`` x
    ``width`` image, as :func:`patches` cuts it (``afford_core::features::patches::PatchGrid``):
    ``rows = H // p``, ``cols = W // p``, offsets ``(H - rows p) // 2`` and ``(W - cols p) // 2``.
    Patch ``(i, j)`` covers rows ``row_offset + i p ..+ p`` and columns ``col_offset + j p ..+ p``.

    Parameters
    ----------
    height, width : int
        Image size (pixels), ``>= 0``.
    patch_size : int, default PATCH_PX
        Patch side (pixels), in ``[1, 4096]``.

    Raises
    ------
    afford.InvalidParameterError
        ``patch_size`` outside ``[1, 4096]`` or a negative size, naming it.
    TypeError
        A non-integer argument.

    >>> patch_grid(192, 256)
    (16, 21, 0, 2)
    """
    return _core.patch_grid(
        _validate.integer("height", height), _validate.integer("width", width), _validate.integer("patch_size", patch_size)
    )


def patches(
    points: ArrayLike,
    valid: ArrayLike,
    grey: ArrayLike,
    *,
    heights: ArrayLike | None = None,
    patch_size: int = _PATCH_DEFAULTS["patch_size"],
    min_valid_fraction: float = _PATCH_DEFAULTS["min_valid_fraction"],
    height_edges_m: tuple[float, float, float, float] = tuple(_PATCH_DEFAULTS["height_edges_m"]),  # type: ignore[assignment]
) -> PatchFeatures:
    """The 13-D patch features of seed 003 (Kim et al., section III-F) of one camera frame.

    The image is cut into a centred grid of ``patch_size`` x ``patch_size`` patches
    (``H // p`` x ``W // p``; 192 x 256 gives 16 x 21 = 336 patches, columns 2..254). A patch is
    kept iff strictly more than ``min_valid_fraction`` of its pixels are valid. Its features are
    a 5-bin histogram of the valid pixels' heights (bin edges ``height_edges_m``: below 0.05 m,
    0.05-0.15, 0.15-0.30, 0.30-0.60, 0.60 m and above) and an 8-bin histogram, over all its
    pixels, of the Laws mask with the largest absolute response (:data:`LAWS_MASK_NAMES`; the
    unit-norm masks are convolved over the whole grey image with reflected borders, as
    ``scipy.ndimage.convolve(grey, mask, mode="reflect")``), each normalised to sum 1. The full
    definition is in the Rust module ``afford_core::features::patches``.

    Parameters
    ----------
    points : array_like of float, shape (H, W, 3)
        Per-pixel ``(x, y, z)`` in metres in the robot or world frame (z up); ignored (may be
        NaN) where ``valid`` is False.
    valid : array_like of bool, shape (H, W)
        True where the range sensor returned a point.
    grey : array_like of float, shape (H, W)
        Grey levels (the camera gives ``[0, 1]``), finite everywhere.
    heights : array_like of float, shape (H, W), optional
        Heights (m) to histogram instead of ``points[..., 2]``, e.g. above the local ground plane.
    patch_size, min_valid_fraction, height_edges_m
        The paper's 12, 0.5 and afford's bin edges.

    Raises
    ------
    afford.InvalidParameterError
        Non-finite grey levels, or points / heights where valid (naming the pixel); bad parameters.
    afford.ShapeError
        Arrays of mismatched shapes.

    Examples
    --------
    >>> import numpy as np, afford
    >>> h, w = 192, 256
    >>> points = np.zeros((h, w, 3), np.float32); valid = np.ones((h, w), bool)
    >>> grey = np.random.default_rng(0).random((h, w), dtype=np.float32)
    >>> out = afford.features.patches(points, valid, grey)
    >>> out.features.shape, out.grid_shape, out.grid_offset
    ((336, 13), (16, 21), (0, 2))
    """
    pts = _image("points", points, np.float32, None)
    if pts.ndim != 3 or pts.shape[2] != 3:
        raise afford_exceptions.ShapeError(f"points has shape {pts.shape}, expected (H, W, 3)")
    hw = (pts.shape[0], pts.shape[1])
    mask = _image("valid", valid, np.bool_, hw)
    grey_array = _image("grey", grey, np.float32, hw)
    height_array = None if heights is None else _image("heights", heights, np.float32, hw)
    edges = _validate.real_array("height_edges_m", height_edges_m)
    if edges.shape != (4,):
        raise afford_exceptions.ShapeError(f"height_edges_m has shape {edges.shape}, expected (4,)")
    e0, e1, e2, e3 = (float(v) for v in edges)
    out = _core.patch_features(
        pts, mask, grey_array, height_array,
        patch_size=_validate.integer("patch_size", patch_size, minimum=1),
        min_valid_fraction=_validate.real("min_valid_fraction", min_valid_fraction),
        height_edges_m=(e0, e1, e2, e3),
    )
    rows, cols, row_offset, col_offset = out["grid"]
    return PatchFeatures(
        features=out["features"], centers_xy=out["centers_xy"], rows=out["rows"], cols=out["cols"],
        valid_fraction=out["valid_fraction"], grid_shape=(rows, cols), grid_offset=(row_offset, col_offset),
    )


def laws_masks() -> NDArray[np.float32]:
    """The eight unit-norm 5 x 5 Laws masks in texture-bin order, shape ``(8, 5, 5)``:
    ``mask[i] = outer(A, B) / (|A| |B|)`` for the pairs of :data:`LAWS_MASK_NAMES`."""
    return _core.laws_masks()


def laws_responses(grey: ArrayLike) -> NDArray[np.float32]:
    """The signed responses of the eight masks over a grey image, shape ``(8, H, W)``: equal to
    ``scipy.ndimage.convolve(grey, laws_masks()[i], mode="reflect")``."""
    array = _validate.real_array("grey", grey)
    if array.ndim != 2:
        raise afford_exceptions.ShapeError(f"grey has shape {array.shape}, expected (H, W)")
    return _core.laws_responses(np.ascontiguousarray(array, dtype=np.float32))


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
