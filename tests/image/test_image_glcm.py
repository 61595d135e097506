"""afford.image.graycomatrix / graycoprops / quantize_gray against scikit-image."""

from __future__ import annotations

import numpy as np
import pytest

skimage_feature = pytest.importorskip("skimage.feature")

import afford  # noqa: E402

from image_crops import random_crops, structured_crops  # noqa: E402

ANGLE_SETS = [
    [0.0, np.pi / 4, np.pi / 2, 3 * np.pi / 4],
    [0.0],
    [-np.pi / 3, np.pi, 2.0, 5.5],
]
DISTANCE_SETS = [[1, 2, 4, 8], [1], [0, 1.5, 2.7, 3.5, 12]]


def _level_images() -> list[tuple[np.ndarray, int]]:
    rng = np.random.default_rng(3)
    images = []
    for levels in (2, 4, 8, 32, 256):
        for _ in range(6):
            h, w = rng.integers(1, 40, 2)
            images.append((rng.integers(0, levels, (h, w)).astype(np.uint8), levels))
    for crop in structured_crops()[::2]:
        images.append(((crop[..., 0] // 8).astype(np.uint8), 32))
    return images


@pytest.mark.parametrize("symmetric", [False, True])
@pytest.mark.parametrize("normed", [False, True])
def test_graycomatrix_equals_skimage(symmetric: bool, normed: bool) -> None:
    for k, (image, levels) in enumerate(_level_images()):
        distances = DISTANCE_SETS[k % 3]
        angles = ANGLE_SETS[(k // 3) % 3]
        want = skimage_feature.graycomatrix(image, distances, angles, levels=levels, symmetric=symmetric, normed=normed)
        got = afford.image.graycomatrix(image, distances, angles, levels=levels, symmetric=symmetric, normed=normed)
        assert got.shape == want.shape and got.dtype == want.dtype
        if normed:
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
        else:
            np.testing.assert_array_equal(got, want)


def test_graycomatrix_uint16_levels_and_the_uint8_default() -> None:
    rng = np.random.default_rng(4)
    image = rng.integers(0, 1000, (20, 30)).astype(np.uint16)
    want = skimage_feature.graycomatrix(image, [1, 3], [0, np.pi / 2], levels=1000)
    np.testing.assert_array_equal(afford.image.graycomatrix(image, [1, 3], [0, np.pi / 2], levels=1000), want)
    image8 = rng.integers(0, 256, (10, 10)).astype(np.uint8)
    np.testing.assert_array_equal(
        afford.image.graycomatrix(image8, [1], [0]), skimage_feature.graycomatrix(image8, [1], [0])
    )


@pytest.mark.parametrize("prop", ["contrast", "dissimilarity", "homogeneity", "energy", "correlation", "ASM"])
def test_graycoprops_equals_skimage(prop: str) -> None:
    rng = np.random.default_rng(6)
    for k, (image, levels) in enumerate(_level_images()):
        distances, angles = DISTANCE_SETS[k % 3], ANGLE_SETS[(k // 3) % 3]
        P = skimage_feature.graycomatrix(image, distances, angles, levels=levels, symmetric=bool(k % 2), normed=bool(k % 3))
        want = skimage_feature.graycoprops(P, prop)
        got = afford.image.graycoprops(P, prop)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    # Arbitrary non-negative matrices (not from an image), float and integer.
    for levels in (1, 2, 5, 16):
        P = rng.random((levels, levels, 2, 3)) * (rng.random((levels, levels, 2, 3)) < 0.5)
        np.testing.assert_allclose(afford.image.graycoprops(P, prop), skimage_feature.graycoprops(P, prop), rtol=1e-12, atol=1e-12)
        Pi = rng.integers(0, 5, (levels, levels, 1, 1))
        np.testing.assert_allclose(afford.image.graycoprops(Pi, prop), skimage_feature.graycoprops(Pi, prop), rtol=1e-12, atol=1e-12)


def test_quantize_gray_is_the_documented_floor() -> None:
    rng = np.random.default_rng(7)
    gray = rng.random((25, 35))
    gray[0, :4] = [0.0, 1.0, 0.5, 31 / 32]
    for levels in (1, 2, 32, 256, 65536):
        want = np.minimum(np.floor(gray * levels), levels - 1).astype(np.uint16)
        np.testing.assert_array_equal(afford.image.quantize_gray(gray, levels), want)


def test_glcm_part_inputs_come_from_skimage_gray() -> None:
    # The descriptor quantises afford's rgb2gray; skimage's (a BLAS product) may differ in the
    # last bit, which moves a level only for a grey within 1e-12 of a level boundary.
    from skimage.color import rgb2gray

    for crop in structured_crops() + random_crops(30):
        ours = afford.image.quantize_gray(afford.image.rgb2gray(crop), 32)
        scaled = rgb2gray(crop) * 32
        theirs = np.minimum(np.floor(scaled), 31)
        near_boundary = np.abs(scaled - np.rint(scaled)) < 1e-12
        assert np.array_equal(ours[~near_boundary], theirs[~near_boundary])
