"""afford.image.gaussian_filter / canny / edge_orientation_histogram against scipy.ndimage and
scikit-image."""

from __future__ import annotations

import numpy as np
import pytest

skimage_feature = pytest.importorskip("skimage.feature")
from scipy import ndimage as ndi  # noqa: E402

import afford  # noqa: E402

from image_crops import random_crops, structured_crops  # noqa: E402


def _gray_images() -> list[np.ndarray]:
    from skimage.color import rgb2gray

    images = [rgb2gray(c) for c in structured_crops() + random_crops(40)]
    rng = np.random.default_rng(8)
    # Smooth random fields with real structure, and a noisy disc.
    for side in (16, 50, 120):
        field = ndi.gaussian_filter(rng.random((side, side + 7)), 2.0)
        images.append((field - field.min()) / np.ptp(field))
    yy, xx = np.mgrid[0:80, 0:90]
    disc = ((yy - 40) ** 2 + (xx - 45) ** 2 < 25**2).astype(float)
    images.append(np.clip(disc * 0.8 + 0.1 + rng.normal(0, 0.03, disc.shape), 0, 1))
    return images


IMAGES = _gray_images()


@pytest.mark.parametrize("mode", ["reflect", "constant", "nearest", "mirror", "wrap"])
@pytest.mark.parametrize("sigma", [0.0, 0.5, 1.0, 1.7, 3.0, 9.0])
def test_gaussian_filter_equals_scipy(mode: str, sigma: float) -> None:
    rng = np.random.default_rng(9)
    # Sides from 2 up, including lines far shorter than the kernel.
    for h, w in [(2, 2), (2, 9), (5, 3), (20, 31), (64, 48)]:
        image = rng.random((h, w))
        want = ndi.gaussian_filter(image, sigma, mode=mode, cval=0.25, truncate=4.0)
        got = afford.image.gaussian_filter(image, sigma, mode=mode, cval=0.25)
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("sigma", [0.0, 0.6, 1.0, 1.4, 2.0, 3.3])
def test_canny_equals_skimage_with_default_thresholds(sigma: float) -> None:
    for image in IMAGES:
        want = skimage_feature.canny(image, sigma=sigma)
        np.testing.assert_array_equal(afford.image.canny(image, sigma=sigma), want)


@pytest.mark.parametrize(("low", "high"), [(0.0, 0.0), (0.05, 0.3), (0.2, 0.2), (0.02, 0.08)])
def test_canny_equals_skimage_with_thresholds(low: float, high: float) -> None:
    for image in IMAGES[::2]:
        want = skimage_feature.canny(image, 1.2, low, high)
        np.testing.assert_array_equal(afford.image.canny(image, 1.2, low, high), want)


@pytest.mark.parametrize("mode", ["reflect", "constant", "nearest", "mirror", "wrap"])
def test_canny_equals_skimage_in_every_mode(mode: str) -> None:
    for image in IMAGES[::3]:
        if min(image.shape) < 2 and mode == "mirror":
            continue  # scipy reads outside a one-pixel line in mirror mode
        want = skimage_feature.canny(image, 1.0, mode=mode, cval=0.3)
        np.testing.assert_array_equal(afford.image.canny(image, 1.0, mode=mode, cval=0.3), want)


def test_canny_on_uint8_scales_as_skimage() -> None:
    rng = np.random.default_rng(10)
    for _ in range(10):
        image = (ndi.gaussian_filter(rng.random((40, 50)), 1.5) * 255 * 3).clip(0, 255).astype(np.uint8)
        np.testing.assert_array_equal(afford.image.canny(image), skimage_feature.canny(image))
        np.testing.assert_array_equal(
            afford.image.canny(image, 1.0, 10, 40), skimage_feature.canny(image, 1.0, 10, 40)
        )


def _orientation_oracle(image: np.ndarray, bins: int, sigma: float) -> np.ndarray:
    # scikit-image's own smoothing and gradients (its _preprocess, constant mode) and edges.
    mask = np.ones(image.shape)
    bleed = ndi.gaussian_filter(mask, sigma, mode="constant") + np.finfo(float).eps
    smoothed = ndi.gaussian_filter(image, sigma, mode="constant") / bleed
    gy, gx = ndi.sobel(smoothed, axis=0), ndi.sobel(smoothed, axis=1)
    edges = skimage_feature.canny(image, sigma)
    theta = np.mod(np.arctan2(gy[edges], gx[edges]), np.pi)
    index = np.minimum(np.floor(theta / np.pi * bins), bins - 1).astype(int)
    counts = np.bincount(index, minlength=bins).astype(float)
    return counts / counts.sum() if counts.sum() else counts


@pytest.mark.parametrize("bins", [1, 8, 32, 180])
def test_edge_orientation_histogram_of_skimage_edges(bins: int) -> None:
    for image in IMAGES:
        got = afford.image.edge_orientation_histogram(image, bins, sigma=1.0)
        np.testing.assert_allclose(got, _orientation_oracle(image, bins, 1.0), rtol=0, atol=1e-12)
        assert got.sum() == pytest.approx(1.0) or not got.any()


def test_orientations_of_known_edges() -> None:
    # A horizontal step (bright below) has vertical gradients: theta = pi/2, the middle bin.
    image = np.zeros((30, 30))
    image[15:] = 1.0
    hist = afford.image.edge_orientation_histogram(image, 4)
    assert hist[2] == pytest.approx(1.0)
    # A diagonal step (bright lower right) points at 45 degrees: bin 1 of 6 ([30, 60) deg),
    # but for the ends of the line, where the border bends the gradient.
    diagonal = np.fromfunction(lambda r, c: (r + c > 30).astype(float), (31, 31))
    assert afford.image.edge_orientation_histogram(diagonal, 6)[1] > 0.8
