"""Bad input to afford.image: a ValueError or TypeError naming the parameter, never a panic."""

from __future__ import annotations

import numpy as np
import pytest

import afford
from afford.exceptions import DTypeError, InvalidParameterError, InvalidTypeError, ShapeError

CROP = np.zeros((8, 9, 3), dtype=np.uint8)
GRAY = np.zeros((8, 9))


@pytest.mark.parametrize(
    ("call", "error", "words"),
    [
        (lambda: afford.image.descriptor_2d(np.zeros((0, 5, 3), np.uint8)), InvalidParameterError, "rgb"),
        (lambda: afford.image.descriptor_2d(np.zeros((5, 0, 3), np.uint8)), InvalidParameterError, "rgb"),
        (lambda: afford.image.descriptor_2d(CROP.astype(np.float64)), DTypeError, "rgb"),
        (lambda: afford.image.descriptor_2d(CROP[..., :2]), ShapeError, "rgb"),
        (lambda: afford.image.descriptor_2d(CROP[0]), ShapeError, "rgb"),
        (lambda: afford.image.descriptor_2d(CROP, hue_bins=0), InvalidParameterError, "hue_bins"),
        (lambda: afford.image.descriptor_2d(CROP, edge_bins=5000), InvalidParameterError, "edge_bins"),
        (lambda: afford.image.descriptor_2d(CROP, value_bins=2.5), InvalidTypeError, "value_bins"),
        (lambda: afford.image.descriptor_2d(CROP, glcm_levels=1), InvalidParameterError, "glcm_levels"),
        (lambda: afford.image.descriptor_2d(CROP, glcm_distances=[]), InvalidParameterError, "glcm_distances"),
        (lambda: afford.image.descriptor_2d(CROP, glcm_distances=[1, -2]), InvalidParameterError, "glcm_distances[1]"),
        (lambda: afford.image.descriptor_2d(CROP, glcm_angles_rad=[np.nan]), InvalidParameterError, "glcm_angles_rad[0]"),
        (lambda: afford.image.descriptor_2d(CROP, canny_sigma=-1), InvalidParameterError, "sigma"),
        (lambda: afford.image.descriptor_2d(CROP, canny_low_threshold=0.5), InvalidParameterError, "high_threshold"),
        (lambda: afford.image.descriptor_2d(CROP, glcm_angles=[0.0]), InvalidTypeError, "glcm_angles_rad"),
        (lambda: afford.image.descriptor_2d(CROP, bins=3), InvalidTypeError, "bins"),
        (lambda: afford.image.descriptors_2d([CROP, np.zeros((0, 3, 3), np.uint8)]), InvalidParameterError, "crops[1]"),
        (lambda: afford.image.descriptors_2d([CROP, CROP[..., 0]]), ShapeError, "crops[1]"),
        (lambda: afford.image.descriptors_2d([CROP], threads=0), InvalidParameterError, "threads"),
        (lambda: afford.image.descriptors_2d(CROP[0, 0, 0]), InvalidTypeError, "crops"),
        (lambda: afford.image.rgb2hsv(np.zeros((0, 3))), InvalidParameterError, "rgb"),
        (lambda: afford.image.rgb2hsv([[0.5, np.nan, 0.1]]), InvalidParameterError, "rgb[0, 1]"),
        (lambda: afford.image.rgb2hsv([[0.5, 1.5, 0.1]]), InvalidParameterError, "rgb[0, 1]"),
        (lambda: afford.image.rgb2hsv(np.zeros((4, 4), np.int64)), DTypeError, "rgb"),
        (lambda: afford.image.rgb2hsv(np.zeros((4, 4))), ShapeError, "rgb"),
        (lambda: afford.image.rgb2gray("red"), DTypeError, "rgb"),
        (lambda: afford.image.hsv_histogram(CROP, hue_bins=-1), InvalidParameterError, "hue_bins"),
        (lambda: afford.image.hsv_histogram(CROP, saturation_bins=None), InvalidTypeError, "saturation_bins"),
        (lambda: afford.image.graycomatrix(GRAY, [1], [0]), DTypeError, "image"),
        (lambda: afford.image.graycomatrix(np.zeros((3, 3), np.int32), [1], [0]), InvalidParameterError, "levels"),
        (lambda: afford.image.graycomatrix(np.full((3, 3), 9, np.uint8), [1], [0], levels=8), InvalidParameterError, "image"),
        (lambda: afford.image.graycomatrix(np.full((3, 3), -1, np.int8), [1], [0], levels=8), InvalidParameterError, "image"),
        (lambda: afford.image.graycomatrix(np.zeros((0, 3), np.uint8), [1], [0]), InvalidParameterError, "image"),
        (lambda: afford.image.graycomatrix(np.zeros((3, 3), np.uint8), [], [0]), InvalidParameterError, "distances"),
        (lambda: afford.image.graycomatrix(np.zeros((3, 3), np.uint8), [1], [np.inf]), InvalidParameterError, "angles[0]"),
        (lambda: afford.image.graycomatrix(np.zeros((3, 3), np.uint8), [1], [0], levels=0), InvalidParameterError, "levels"),
        (lambda: afford.image.graycomatrix(np.zeros((3, 3), np.uint16), [1] * 300, [0] * 300, levels=65536), InvalidParameterError, "levels"),
        (lambda: afford.image.graycomatrix(np.zeros((3, 3), np.uint8), [1], [0], symmetric=1), InvalidTypeError, "symmetric"),
        (lambda: afford.image.graycoprops(np.ones((4, 4, 1, 1)), "entropy"), InvalidParameterError, "prop"),
        (lambda: afford.image.graycoprops(np.ones((4, 4, 1, 1)), 3), InvalidTypeError, "prop"),
        (lambda: afford.image.graycoprops(np.ones((4, 3, 1, 1))), ShapeError, "P"),
        (lambda: afford.image.graycoprops(np.full((2, 2, 1, 1), np.nan)), InvalidParameterError, "P"),
        (lambda: afford.image.graycoprops(-np.ones((2, 2, 1, 1))), InvalidParameterError, "P"),
        (lambda: afford.image.canny(np.zeros((0, 4))), InvalidParameterError, "image"),
        (lambda: afford.image.canny(np.zeros((4, 4, 3))), ShapeError, "image"),
        (lambda: afford.image.canny(np.zeros((4, 4), bool)), DTypeError, "image"),
        (lambda: afford.image.canny(np.full((4, 4), np.nan)), InvalidParameterError, "image[0, 0]"),
        (lambda: afford.image.canny(GRAY, sigma=np.inf), InvalidParameterError, "sigma"),
        (lambda: afford.image.canny(GRAY, 1.0, 0.3, 0.1), InvalidParameterError, "high_threshold"),
        (lambda: afford.image.canny(GRAY, mode="same"), InvalidParameterError, "mode"),
        (lambda: afford.image.canny(GRAY, sigma="1"), InvalidTypeError, "sigma"),
        (lambda: afford.image.canny(GRAY, sigma=1e6), InvalidParameterError, "sigma"),
        (lambda: afford.image.edge_orientation_histogram(GRAY, 0), InvalidParameterError, "edge_bins"),
        (lambda: afford.image.gaussian_filter(GRAY, 1.0, truncate=-1), InvalidParameterError, "truncate"),
        (lambda: afford.image.gaussian_filter(GRAY, 1.0, cval=np.nan), InvalidParameterError, "cval"),
        (lambda: afford.image.quantize_gray(GRAY + 2, 8), InvalidParameterError, "gray"),
        (lambda: afford.image.quantize_gray(GRAY, 0), InvalidParameterError, "levels"),
        (lambda: afford.image.quantize_gray(GRAY.astype(np.uint8), 8), DTypeError, "gray"),
    ],
)
def test_bad_input_names_the_parameter(call, error: type, words: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(error) as info:
        call()
    assert words in str(info.value)
    assert issubclass(error, (ValueError, TypeError))


def test_tiny_crops_are_described_not_refused() -> None:
    # 1 x 1: one colour, empty co-occurrence matrices (properties 0, correlation 1), no edges.
    d = afford.image.descriptor_2d(np.array([[[10, 200, 30]]], np.uint8))
    assert np.isfinite(d).all() and d.shape == (256,)
    assert not d[224:].any()
