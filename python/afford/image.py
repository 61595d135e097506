"""Seed 002's 2D global descriptors of RGB crops (section 4.1.1): an HSV colour histogram, GLCM
texture properties and a Canny edge-orientation histogram, concatenated into one vector.

Every kernel is scikit-image's (0.26) definition and is tested equal to it: :func:`rgb2hsv` and
:func:`rgb2gray` (``skimage.color``), :func:`graycomatrix` and :func:`graycoprops`
(``skimage.feature``), :func:`canny` (``skimage.feature.canny``, its Gaussian
``scipy.ndimage.gaussian_filter``: :func:`gaussian_filter`). Value ranges are scikit-image's:
float channels in [0, 1], 8-bit channels scaled by ``1 / 255``, **hue as a fraction of a turn in
[0, 1)** (not degrees), grey ``0.2125 R + 0.7154 G + 0.0721 B``, angles in radians with image
rows growing downwards.

The descriptor (:func:`descriptor_2d`) has seed 002's D1 = 256 values (section 4.2; section
4.1.1's 252 is not used: 256 is the one that adds up with the 308 VFH bins to the D = 564 of
section 4.2). With the defaults, :data:`DESCRIPTOR_2D_DEFAULTS`:

============  ==================================================================================
indices       values
============  ==================================================================================
0..64         hue histogram, 64 bins over [0, 1), frequencies (sums to 1)
64..96        saturation histogram, 32 bins over [0, 1], frequencies (sums to 1)
96..128       value histogram, 32 bins over [0, 1], frequencies (sums to 1)
128..224      GLCM properties: contrast, dissimilarity, homogeneity, energy, correlation, ASM
              (property-major), each for distances 1, 2, 4, 8 px x angles 0, 45, 90, 135 deg
              (distance-major): ``graycoprops(graycomatrix(q, d, a, levels=32,
              symmetric=True, normed=True), prop).ravel()``
224..256      edge orientations: 32 bins over [0, pi), frequencies over the Canny edge pixels
              (all zero when the crop has no edge)
============  ==================================================================================

Grey for the GLCM and Canny is :func:`rgb2gray`; the GLCM levels are ``q = min(floor(gray * 32),
31)`` (:func:`quantize_gray`); the edges are ``canny(gray, sigma=1, low_threshold=0.1,
high_threshold=0.2)``; an edge pixel's orientation is ``atan2(gy, gx)`` of its Sobel gradient
(``gy`` down the rows, ``gx`` along the columns) folded into [0, pi), so an edge and its
opposite polarity count alike. The histograms are normalised per crop; the GLCM properties keep
their own scales (contrast runs up to 31^2). Seed 002 normalises each feature by its maximum
over the learning set (eq. 4.1) before weighting: that is the recogniser's step, not this one.
:func:`descriptor_2d_names` names each value (``hue_b00`` .. ``glcm_contrast_d1_a45`` ..
``edge_b31``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford.exceptions import DTypeError, InvalidParameterError, ShapeError

__all__ = [
    "BOUNDARY_MODES",
    "DESCRIPTOR_2D_DEFAULTS",
    "DESCRIPTOR_2D_DIM",
    "GLCM_PROPERTIES",
    "canny",
    "descriptor_2d",
    "descriptor_2d_names",
    "descriptors_2d",
    "edge_orientation_histogram",
    "gaussian_filter",
    "graycomatrix",
    "graycoprops",
    "hsv_histogram",
    "quantize_gray",
    "rgb2gray",
    "rgb2hsv",
]

DESCRIPTOR_2D_DEFAULTS: dict[str, Any] = dict(_core.DESCRIPTOR_2D_DEFAULTS)
"""The descriptor's keywords and defaults, from afford-core's ``Descriptor2dConfig::default()``."""
DESCRIPTOR_2D_DIM: int = _core.DESCRIPTOR_2D_DIM
"""Length of the default descriptor: 128 colour + 96 texture + 32 edge values = 256."""
GLCM_PROPERTIES: tuple[str, ...] = tuple(_core.GLCM_PROPERTIES)
"""The texture properties, in descriptor order: contrast, dissimilarity, homogeneity, energy,
correlation, ASM (scikit-image's names)."""
BOUNDARY_MODES: tuple[str, ...] = tuple(_core.BOUNDARY_MODES)
"""scipy.ndimage's border modes: reflect, constant, nearest, mirror, wrap."""


def __dir__() -> list[str]:
    return sorted(__all__)


def _array(name: str, value: Any) -> NDArray[Any]:
    try:
        return np.asarray(value)
    except ValueError as e:  # ragged nested sequences
        raise ShapeError(f"{name} is not a rectangular array: {e}") from None


def _rgb_pixels(name: str, value: ArrayLike) -> tuple[NDArray[Any], tuple[int, ...]]:
    """``value`` as C-contiguous ``(N, 3)`` uint8 or float64 pixels, and its leading shape."""
    array = _array(name, value)
    if array.dtype != np.uint8 and array.dtype.kind != "f":
        raise DTypeError(f"{name} must be uint8 (0..255) or float (0..1) RGB, got dtype {array.dtype}")
    if array.ndim < 1 or array.shape[-1] != 3:
        raise ShapeError(f"{name} has shape {array.shape}, expected (..., 3) RGB channels last")
    dtype = np.uint8 if array.dtype == np.uint8 else np.float64
    return np.ascontiguousarray(array.reshape(-1, 3), dtype=dtype), array.shape[:-1]


def rgb2hsv(rgb: ArrayLike) -> NDArray[np.float64]:
    """HSV of RGB pixels, equal to ``skimage.color.rgb2hsv``.

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        uint8 channels (0..255, scaled by ``1 / 255``) or float channels in [0, 1] (computed in
        float64, also for float32 input).

    Returns
    -------
    ndarray of float64, shape (..., 3)
        Hue as a fraction of a turn in [0, 1) (0 for greys), saturation and value in [0, 1].

    Raises
    ------
    afford.InvalidParameterError
        An empty array, or a float channel outside [0, 1] or NaN.
    afford.DTypeError, afford.ShapeError
        Another dtype, or a last axis other than 3.

    Examples
    --------
    >>> import numpy as np, afford
    >>> afford.image.rgb2hsv(np.array([[0, 255, 0]], dtype=np.uint8)).tolist()
    [[0.3333333333333333, 1.0, 1.0]]
    """
    pixels, lead = _rgb_pixels("rgb", rgb)
    native = _core.rgb8_to_hsv if pixels.dtype == np.uint8 else _core.rgb_to_hsv
    return native(pixels).reshape(*lead, 3)


def rgb2gray(rgb: ArrayLike) -> NDArray[np.float64]:
    """Grey ``0.2125 R + 0.7154 G + 0.0721 B`` of RGB pixels, as ``skimage.color.rgb2gray``.

    Summed left to right; scikit-image uses a BLAS product whose last bit depends on the BLAS
    build, so the two agree within about 1e-16, not always bit for bit.

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        As :func:`rgb2hsv`.

    Returns
    -------
    ndarray of float64, shape (...)
        Grey in [0, 1].
    """
    pixels, lead = _rgb_pixels("rgb", rgb)
    native = _core.rgb8_to_gray if pixels.dtype == np.uint8 else _core.rgb_to_gray
    return native(pixels).reshape(lead)


def hsv_histogram(
    rgb: ArrayLike,
    *,
    hue_bins: int = DESCRIPTOR_2D_DEFAULTS["hue_bins"],
    saturation_bins: int = DESCRIPTOR_2D_DEFAULTS["saturation_bins"],
    value_bins: int = DESCRIPTOR_2D_DEFAULTS["value_bins"],
) -> NDArray[np.float64]:
    """The HSV colour histogram of RGB pixels: hue, saturation and value histograms concatenated.

    Each channel's bins split [0, 1] equally, a value ``x`` falling in ``min(floor(x * bins),
    bins - 1)``; each histogram holds frequencies (it sums to 1).

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        As :func:`rgb2hsv`.
    hue_bins, saturation_bins, value_bins : int
        Bins of each channel, in ``[1, 4096]``.

    Returns
    -------
    ndarray of float64, shape (hue_bins + saturation_bins + value_bins,)
    """
    hsv = rgb2hsv(rgb).reshape(-1, 3)
    return _core.hsv_histogram(
        hsv,
        hue_bins=_validate.integer("hue_bins", hue_bins),
        saturation_bins=_validate.integer("saturation_bins", saturation_bins),
        value_bins=_validate.integer("value_bins", value_bins),
    )


def _gray_image(name: str, value: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """A 2-D grey image as float64, and the scale its dtype's range maps to [0, 1] by."""
    array = _array(name, value)
    if array.ndim != 2:
        raise ShapeError(f"{name} has shape {array.shape}, expected (H, W)")
    if array.dtype in (np.uint8, np.uint16):
        scale = float(np.iinfo(array.dtype).max)
        # scikit-image's img_as_float: a multiply by 1 / max.
        return np.multiply(array, 1.0 / scale, dtype=np.float64), scale
    if array.dtype.kind != "f":
        raise DTypeError(f"{name} must be a float, uint8 or uint16 image, got dtype {array.dtype}")
    return np.ascontiguousarray(array, dtype=np.float64), 1.0


def quantize_gray(gray: ArrayLike, levels: int) -> NDArray[np.uint16]:
    """Grey levels ``min(floor(gray * levels), levels - 1)`` of a float grey image in [0, 1].

    Parameters
    ----------
    gray : array_like of float, shape (H, W)
        E.g. :func:`rgb2gray` of a crop.
    levels : int
        Number of levels, in ``[1, 65536]``.

    Returns
    -------
    ndarray of uint16, shape (H, W)
    """
    array = _array("gray", gray)
    if array.dtype.kind != "f":
        raise DTypeError(f"gray must be a float image in [0, 1], got dtype {array.dtype}")
    if array.ndim != 2:
        raise ShapeError(f"gray has shape {array.shape}, expected (H, W)")
    return _core.quantize_gray(np.ascontiguousarray(array, dtype=np.float64), _validate.integer("levels", levels))


def _reals(name: str, value: ArrayLike) -> list[float]:
    array = _validate.real_array(name, value)
    if array.ndim != 1:
        raise ShapeError(f"{name} has shape {array.shape}, expected a 1-D sequence")
    return [float(v) for v in array]


def graycomatrix(
    image: ArrayLike,
    distances: ArrayLike,
    angles: ArrayLike,
    levels: int | None = None,
    symmetric: bool = False,
    normed: bool = False,
) -> NDArray[Any]:
    """Grey-level co-occurrence matrices, equal to ``skimage.feature.graycomatrix``.

    ``P[i, j, d, a]`` counts the pixels of level ``i`` whose neighbour at row offset
    ``round(sin(angles[a]) * distances[d])`` and column offset ``round(cos(angles[a]) *
    distances[d])`` has level ``j`` (rows grow downwards: angle pi/2 pairs a pixel with the one
    below it; rounding is half away from zero).

    Parameters
    ----------
    image : array_like of unsigned int, shape (H, W)
        Levels in ``[0, levels)``.
    distances : array_like of float, shape (nd,)
        Pair distances in pixels, ``>= 0``.
    angles : array_like of float, shape (na,)
        Pair angles in radians.
    levels : int, optional
        Number of grey levels, in ``[1, 65536]``; required unless ``image`` is uint8 (256).
    symmetric : bool, default False
        Count each pair both ways (``P + P^T``).
    normed : bool, default False
        Divide each matrix by its sum (an empty matrix stays zero), as float64.

    Returns
    -------
    ndarray, shape (levels, levels, nd, na)
        uint32 counts, or float64 frequencies with ``normed``.

    Raises
    ------
    afford.InvalidParameterError
        A level ``>= levels``, a negative level, an empty image, a bad distance, angle or
        ``levels`` (also a missing one for non-uint8 images), or more than 2^27 counts in all.
    afford.DTypeError
        A float or bool image (scikit-image refuses float images too).
    """
    array = _array("image", image)
    if array.dtype.kind not in "iu":
        raise DTypeError(f"image must hold integer grey levels, got dtype {array.dtype}")
    if array.ndim != 2:
        raise ShapeError(f"image has shape {array.shape}, expected (H, W)")
    if levels is None:
        if array.dtype != np.uint8:
            raise InvalidParameterError(
                f"invalid levels = None: required for dtype {array.dtype} (only uint8 defaults to 256)"
            )
        levels = 256
    levels = _validate.integer("levels", levels, minimum=1, maximum=65536)
    if array.size and array.min() < 0:
        raise InvalidParameterError(f"invalid image: a level {int(array.min())} is negative")
    if array.size and array.max() >= levels:
        raise InvalidParameterError(
            f"invalid image: a level {int(array.max())} must be smaller than levels = {levels}"
        )
    native = _core.graycomatrix(
        np.ascontiguousarray(array, dtype=np.uint16),
        _reals("distances", distances),
        _reals("angles", angles),
        levels,
        _validate.boolean("symmetric", symmetric),
        _validate.boolean("normed", normed),
    )
    return np.ascontiguousarray(np.transpose(native, (2, 3, 0, 1)))


def graycoprops(P: ArrayLike, prop: str = "contrast") -> NDArray[np.float64]:
    """A texture property of co-occurrence matrices, equal to ``skimage.feature.graycoprops``.

    Each matrix is first divided by its sum. With ``p`` the normalised matrix and ``i``, ``j``
    the levels: contrast ``sum p (i-j)^2``, dissimilarity ``sum p |i-j|``, homogeneity
    ``sum p / (1 + (i-j)^2)``, ASM ``sum p^2``, energy ``sqrt(ASM)``, correlation
    ``sum p (i - mu_i)(j - mu_j) / (sigma_i sigma_j)`` (1 where either sigma is below 1e-15).

    Parameters
    ----------
    P : array_like, shape (levels, levels, nd, na)
        Counts or frequencies (finite, ``>= 0``), e.g. from :func:`graycomatrix`.
    prop : str, default "contrast"
        One of :data:`GLCM_PROPERTIES`.

    Returns
    -------
    ndarray of float64, shape (nd, na)
    """
    if not isinstance(prop, str):
        raise _validate.type_error("prop", prop, "a str")
    array = _validate.real_array("P", P)
    if array.ndim != 4 or array.shape[0] != array.shape[1]:
        raise ShapeError(f"P has shape {array.shape}, expected (levels, levels, distances, angles)")
    levels, _, nd, na = array.shape
    if array.size == 0:
        raise InvalidParameterError(f"invalid P: shape {array.shape} holds no matrix")
    matrices = np.ascontiguousarray(np.transpose(array, (2, 3, 0, 1)).reshape(nd * na, levels, levels))
    return _core.graycoprops(matrices, [prop]).reshape(nd, na)


def _mode(mode: str) -> str:
    if not isinstance(mode, str):
        raise _validate.type_error("mode", mode, "a str")
    return mode


def gaussian_filter(
    image: ArrayLike, sigma: float, *, mode: str = "reflect", cval: float = 0.0, truncate: float = 4.0
) -> NDArray[np.float64]:
    """``scipy.ndimage.gaussian_filter`` of a 2-D image (the smoothing inside :func:`canny`).

    Parameters
    ----------
    image : array_like, shape (H, W)
        Float, or uint8 / uint16 scaled to [0, 1].
    sigma : float
        Standard deviation in pixels, ``>= 0`` (below 1e-15 the image is copied, as scipy).
    mode : str, default "reflect"
        One of :data:`BOUNDARY_MODES`.
    cval : float, default 0.0
        The value past the border in ``constant`` mode.
    truncate : float, default 4.0
        Kernel radius ``int(truncate * sigma + 0.5)``.

    Returns
    -------
    ndarray of float64, shape (H, W)
    """
    gray, _ = _gray_image("image", image)
    return _core.gaussian_filter(
        gray,
        _validate.real("sigma", sigma),
        mode=_mode(mode),
        cval=_validate.real("cval", cval),
        truncate=_validate.real("truncate", truncate),
    )


def _thresholds(low: float | None, high: float | None, scale: float) -> tuple[float, float]:
    # scikit-image: None means 0.1 / 0.2 in float units; given ones are in the dtype's units.
    low_f = 0.1 if low is None else _validate.real("low_threshold", low) / scale
    high_f = 0.2 if high is None else _validate.real("high_threshold", high) / scale
    return low_f, high_f


def canny(
    image: ArrayLike,
    sigma: float = 1.0,
    low_threshold: float | None = None,
    high_threshold: float | None = None,
    *,
    mode: str = "constant",
    cval: float = 0.0,
) -> NDArray[np.bool_]:
    """Canny edges, equal to ``skimage.feature.canny`` (without a mask or quantiles).

    Gaussian smoothing (:func:`gaussian_filter`, truncate 4; in ``constant`` mode divided by the
    smoothed image of ones), Sobel gradients, non-maximum suppression with bilinear
    interpolation (never on the one-pixel border) and hysteresis over 8-connected components;
    the operations are scikit-image's in the same order, so the edge maps are equal.

    Parameters
    ----------
    image : array_like, shape (H, W)
        Float (computed in float64), or uint8 / uint16 scaled to [0, 1] as scikit-image does.
    sigma : float, default 1.0
        Gaussian standard deviation, pixels, ``>= 0``.
    low_threshold, high_threshold : float, optional
        Hysteresis thresholds on the gradient magnitude, ``0 <= low <= high``; in the image
        dtype's units (divided by 255 for uint8), default 0.1 and 0.2 of the [0, 1] range.
    mode : str, default "constant"
        Border mode of the smoothing, one of :data:`BOUNDARY_MODES`.
    cval : float, default 0.0
        The value past the border in ``constant`` mode.

    Returns
    -------
    ndarray of bool, shape (H, W)

    Raises
    ------
    afford.InvalidParameterError
        An empty image, a NaN pixel, a negative sigma or threshold, ``high < low``, an unknown
        mode.
    """
    gray, scale = _gray_image("image", image)
    low, high = _thresholds(low_threshold, high_threshold, scale)
    return _core.canny(
        gray,
        sigma=_validate.real("sigma", sigma),
        low_threshold=low,
        high_threshold=high,
        mode=_mode(mode),
        cval=_validate.real("cval", cval),
    )


def edge_orientation_histogram(
    image: ArrayLike,
    bins: int = DESCRIPTOR_2D_DEFAULTS["edge_bins"],
    *,
    sigma: float = 1.0,
    low_threshold: float | None = None,
    high_threshold: float | None = None,
    mode: str = "constant",
    cval: float = 0.0,
) -> NDArray[np.float64]:
    """The histogram of the orientations of :func:`canny`'s edge pixels.

    An edge pixel's orientation is ``theta = atan2(gy, gx)`` of its Sobel gradient on the
    smoothed image (``gy`` along axis 0, down; ``gx`` along axis 1, right) folded into [0, pi);
    it falls in bin ``min(floor(theta / pi * bins), bins - 1)``. The histogram holds frequencies
    over the edge pixels (it sums to 1), or zeros when there is no edge.

    Parameters
    ----------
    image, sigma, low_threshold, high_threshold, mode, cval
        As :func:`canny`.
    bins : int, default 32
        Number of bins, in ``[1, 4096]``.

    Returns
    -------
    ndarray of float64, shape (bins,)
    """
    gray, scale = _gray_image("image", image)
    low, high = _thresholds(low_threshold, high_threshold, scale)
    return _core.edge_orientation_histogram(
        gray,
        _validate.integer("bins", bins),
        sigma=_validate.real("sigma", sigma),
        low_threshold=low,
        high_threshold=high,
        mode=_mode(mode),
        cval=_validate.real("cval", cval),
    )


_INT_KEYS = ("hue_bins", "saturation_bins", "value_bins", "glcm_levels", "edge_bins")
_REAL_KEYS = ("canny_sigma", "canny_low_threshold", "canny_high_threshold")
_LIST_KEYS = ("glcm_distances", "glcm_angles_rad")


def _config(options: dict[str, Any], owner: str) -> dict[str, Any]:
    """The full descriptor config: the defaults overridden by ``options``, types checked."""
    unknown = {k: v for k, v in options.items() if k not in DESCRIPTOR_2D_DEFAULTS}
    _validate.renamed_keywords(owner, unknown, {"glcm_angles": "glcm_angles_rad"})
    config = {**DESCRIPTOR_2D_DEFAULTS, **options}
    out: dict[str, Any] = {}
    for key in _INT_KEYS:
        out[key] = _validate.integer(key, config[key])
    for key in _REAL_KEYS:
        out[key] = _validate.real(key, config[key])
    for key in _LIST_KEYS:
        out[key] = _reals(key, config[key])
    return out


def _crop(name: str, value: ArrayLike) -> NDArray[np.uint8]:
    array = _array(name, value)
    if array.dtype != np.uint8:
        raise DTypeError(f"{name} must be a uint8 RGB crop, got dtype {array.dtype}")
    if array.ndim != 3 or array.shape[2] != 3:
        raise ShapeError(f"{name} has shape {array.shape}, expected (H, W, 3)")
    return np.ascontiguousarray(array)


def descriptor_2d(rgb: ArrayLike, **config: Any) -> NDArray[np.float64]:
    """Seed 002's 2D global descriptor of one RGB crop (the layout is in the module doc).

    Parameters
    ----------
    rgb : array_like of uint8, shape (H, W, 3)
        The crop (e.g. a Kinect box projected into the HD image), at least 1 x 1.
    **config
        Any key of :data:`DESCRIPTOR_2D_DEFAULTS`: ``hue_bins`` (64), ``saturation_bins`` (32),
        ``value_bins`` (32), ``glcm_levels`` (32, in [2, 256]), ``glcm_distances`` (1, 2, 4, 8
        px), ``glcm_angles_rad`` (0, pi/4, pi/2, 3 pi/4), ``canny_sigma`` (1.0),
        ``canny_low_threshold`` (0.1), ``canny_high_threshold`` (0.2), ``edge_bins`` (32).

    Returns
    -------
    ndarray of float64, shape (dim,)
        ``dim = hue_bins + saturation_bins + value_bins + 6 * len(glcm_distances) *
        len(glcm_angles_rad) + edge_bins``, 256 with the defaults.

    Raises
    ------
    afford.InvalidParameterError
        An empty crop or a bad setting, naming it.
    afford.DTypeError, afford.ShapeError, afford.InvalidTypeError
        A crop that is not (H, W, 3) uint8, or an unknown keyword.

    Examples
    --------
    >>> import numpy as np, afford
    >>> crop = np.zeros((40, 30, 3), dtype=np.uint8)
    >>> afford.image.descriptor_2d(crop).shape
    (256,)
    """
    return _core.descriptor_2d(_crop("rgb", rgb), _config(config, "descriptor_2d"))


def descriptors_2d(crops: Sequence[ArrayLike], *, threads: int | None = None, **config: Any) -> NDArray[np.float64]:
    """:func:`descriptor_2d` of many crops (of any sizes) in parallel: ``(len(crops), dim)``.

    Each crop is described alone, so the rows equal :func:`descriptor_2d` and do not depend on
    ``threads`` (a pool of exactly that many threads; default rayon's global pool).
    """
    if isinstance(crops, np.ndarray) and crops.ndim == 4:
        crops = list(crops)
    if not isinstance(crops, Sequence):
        raise _validate.type_error("crops", crops, "a sequence of (H, W, 3) uint8 arrays")
    arrays = [_crop(f"crops[{i}]", c) for i, c in enumerate(crops)]
    return _core.descriptors_2d(arrays, _config(config, "descriptors_2d"), threads=_validate.threads(threads))


def descriptor_2d_names(**config: Any) -> list[str]:
    """The name of each value of :func:`descriptor_2d` for ``config``: ``hue_b00`` ..
    ``saturation_b00`` .. ``value_b00`` .. ``glcm_<property>_d<distance>_a<degrees>`` ..
    ``edge_b00`` ..

    >>> import afford
    >>> names = afford.image.descriptor_2d_names()
    >>> names[0], names[129], names[255]
    ('hue_b00', 'glcm_contrast_d1_a45', 'edge_b31')
    """
    return _core.descriptor_2d_names(_config(config, "descriptor_2d_names"))
