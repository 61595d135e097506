"""afford.image.descriptor_2d: each part equal to scikit-image on random and structured crops;
the layout, the batch form and its thread-count independence."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

skimage = pytest.importorskip("skimage")
from skimage.color import rgb2hsv  # noqa: E402
from skimage.feature import canny, graycomatrix, graycoprops  # noqa: E402

import afford  # noqa: E402
import afford.image  # noqa: E402

from image_crops import random_crops, structured_crops  # noqa: E402

CROPS = structured_crops() + random_crops(40, seed=12, max_side=90)
PROPS = ["contrast", "dissimilarity", "homogeneity", "energy", "correlation", "ASM"]
DISTANCES = [1, 2, 4, 8]
ANGLES = [0, np.pi / 4, np.pi / 2, 3 * np.pi / 4]


def _oracle(crop: np.ndarray) -> np.ndarray:
    """The descriptor from scikit-image's functions and numpy, following the module doc."""
    hsv = rgb2hsv(crop).reshape(-1, 3)
    parts = []
    for channel, n in zip(hsv.T, (64, 32, 32)):
        parts.append(np.bincount(np.minimum(np.floor(channel * n), n - 1).astype(int), minlength=n) / len(channel))
    # Grey: afford's rgb2gray (tested equal to skimage's within 1e-12 in test_image_color.py);
    # skimage's BLAS product can differ in the last bit, which would move a quantisation level
    # or an NMS tie without saying anything about the kernels compared here.
    gray = afford.image.rgb2gray(crop)
    levels = np.minimum(np.floor(gray * 32), 31).astype(np.uint8)
    P = graycomatrix(levels, DISTANCES, ANGLES, levels=32, symmetric=True, normed=True)
    parts += [graycoprops(P, prop).ravel() for prop in PROPS]
    from scipy import ndimage as ndi

    bleed = ndi.gaussian_filter(np.ones(gray.shape), 1.0, mode="constant") + np.finfo(float).eps
    smoothed = ndi.gaussian_filter(gray, 1.0, mode="constant") / bleed
    gy, gx = ndi.sobel(smoothed, axis=0), ndi.sobel(smoothed, axis=1)
    edges = canny(gray, 1.0, 0.1, 0.2)
    theta = np.mod(np.arctan2(gy[edges], gx[edges]), np.pi)
    counts = np.bincount(np.minimum(np.floor(theta / np.pi * 32), 31).astype(int), minlength=32).astype(float)
    parts.append(counts / counts.sum() if counts.sum() else counts)
    return np.concatenate(parts)


def test_descriptor_equals_the_scikit_image_oracle() -> None:
    for crop in CROPS:
        got = afford.image.descriptor_2d(crop)
        assert got.shape == (256,) and got.dtype == np.float64
        np.testing.assert_allclose(got, _oracle(crop), rtol=1e-12, atol=1e-12)


def test_the_split_is_128_colour_96_texture_32_edges() -> None:
    names = afford.image.descriptor_2d_names()
    assert len(names) == afford.image.DESCRIPTOR_2D_DIM == 256
    assert names[63] == "hue_b63" and names[64] == "saturation_b00" and names[96] == "value_b00"
    assert names[128] == "glcm_contrast_d1_a0" and names[143] == "glcm_contrast_d8_a135"
    assert names[144] == "glcm_dissimilarity_d1_a0" and names[223] == "glcm_ASM_d8_a135"
    assert names[224] == "edge_b00" and names[255] == "edge_b31"
    crop = CROPS[-1]
    d = afford.image.descriptor_2d(crop)
    for part in (slice(0, 64), slice(64, 96), slice(96, 128)):
        assert d[part].sum() == pytest.approx(1.0)


def test_a_configured_descriptor_has_the_documented_length() -> None:
    crop = CROPS[20]
    d = afford.image.descriptor_2d(
        crop, hue_bins=16, saturation_bins=4, value_bins=4, glcm_distances=[1, 3], glcm_angles_rad=[0.0], edge_bins=8
    )
    assert d.shape == (16 + 4 + 4 + 6 * 2 * 1 + 8,)
    assert len(afford.image.descriptor_2d_names(glcm_distances=[1, 3], glcm_angles_rad=[0.0])) == 128 + 12 + 32


def test_batch_equals_singles_on_one_and_two_threads() -> None:
    crops = CROPS[::4]
    singles = np.stack([afford.image.descriptor_2d(c) for c in crops])
    one = afford.image.descriptors_2d(crops, threads=1)
    two = afford.image.descriptors_2d(crops, threads=2)
    assert one.tobytes() == two.tobytes() == singles.tobytes()


def test_docstring_examples() -> None:
    result = doctest.testmod(afford.image, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def test_module_dir_is_all() -> None:
    assert dir(afford.image) == sorted(afford.image.__all__)
