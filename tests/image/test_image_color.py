"""afford.image.rgb2hsv / rgb2gray / hsv_histogram against scikit-image."""

from __future__ import annotations

import numpy as np
import pytest

skimage_color = pytest.importorskip("skimage.color")

import afford  # noqa: E402

from image_crops import random_crops, structured_crops  # noqa: E402

CROPS = structured_crops() + random_crops(40)


def test_rgb2hsv_equals_skimage_on_uint8_crops() -> None:
    for crop in CROPS:
        np.testing.assert_allclose(afford.image.rgb2hsv(crop), skimage_color.rgb2hsv(crop), rtol=0, atol=1e-12)


def test_rgb2hsv_equals_skimage_on_every_8_bit_colour_sample() -> None:
    # 2^18 colours on a lattice that includes 0, 255 and every channel tie pattern.
    levels = np.unique(np.r_[np.arange(0, 256, 4), 255]).astype(np.uint8)
    r, g, b = np.meshgrid(levels, levels, levels, indexing="ij")
    rgb = np.stack([r, g, b], axis=-1).reshape(-1, 3)
    np.testing.assert_allclose(afford.image.rgb2hsv(rgb), skimage_color.rgb2hsv(rgb), rtol=0, atol=1e-12)


def test_rgb2hsv_equals_skimage_on_float_input_and_keeps_the_shape() -> None:
    rng = np.random.default_rng(5)
    rgb = rng.random((7, 9, 3))
    rgb[0, 0] = [0.5, 0.5, 0.5]
    rgb[0, 1] = [1.0, 1.0, 0.0]
    np.testing.assert_allclose(afford.image.rgb2hsv(rgb), skimage_color.rgb2hsv(rgb), rtol=0, atol=1e-12)
    assert afford.image.rgb2hsv(rgb[0, 0]).shape == (3,)
    assert afford.image.rgb2hsv(rng.random((2, 3, 4, 3))).shape == (2, 3, 4, 3)


def test_rgb2gray_equals_skimage() -> None:
    for crop in CROPS:
        np.testing.assert_allclose(afford.image.rgb2gray(crop), skimage_color.rgb2gray(crop), rtol=0, atol=1e-12)
    rgb = np.random.default_rng(2).random((30, 20, 3))
    np.testing.assert_allclose(afford.image.rgb2gray(rgb), skimage_color.rgb2gray(rgb), rtol=0, atol=1e-12)


@pytest.mark.parametrize("bins", [(64, 32, 32), (1, 1, 1), (7, 5, 3), (360, 100, 100)])
def test_hsv_histogram_is_the_documented_binning_of_skimage_hsv(bins: tuple[int, int, int]) -> None:
    for crop in CROPS[::3]:
        hsv = skimage_color.rgb2hsv(crop).reshape(-1, 3)
        want = []
        for channel, n in zip(hsv.T, bins):
            index = np.minimum(np.floor(channel * n), n - 1).astype(int)
            want.append(np.bincount(index, minlength=n) / len(channel))
        got = afford.image.hsv_histogram(crop, hue_bins=bins[0], saturation_bins=bins[1], value_bins=bins[2])
        np.testing.assert_allclose(got, np.concatenate(want), rtol=0, atol=1e-12)
