"""afford.features.patches: the grid, the histograms, Laws masks against scipy, errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

import afford
import afford.learn  # the clusterer test below uses afford.learn.OnlineTraversability
from afford import features

H, W = 192, 256


def frame(seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    rows, cols = np.mgrid[0:H, 0:W].astype(np.float32)
    points = np.stack([10.0 - rows * 0.04, (W / 2 - cols) * 0.02, rng.random((H, W)) * 0.8], axis=-1).astype(np.float32)
    valid = rng.random((H, W)) > 0.2
    grey = (0.5 + 0.3 * np.sin(0.6 * cols) * np.cos(0.3 * rows) + 0.1 * rng.standard_normal((H, W))).astype(np.float32)
    return points, valid, grey


def test_laws_responses_equal_scipy_convolve_with_reflected_borders() -> None:
    _, _, grey = frame(1)
    grey = grey[:40, :53]
    responses = features.laws_responses(grey)
    masks = features.laws_masks()
    assert responses.shape == (8, 40, 53) and masks.shape == (8, 5, 5)
    assert features.LAWS_MASK_NAMES == ("L5E5", "E5L5", "L5S5", "S5L5", "L5W5", "W5L5", "L5R5", "R5L5")
    vectors = {"L5": [1, 4, 6, 4, 1], "E5": [-1, -2, 0, 2, 1], "S5": [-1, 0, 2, 0, -1], "W5": [-1, 2, 0, -2, 1], "R5": [1, -4, 6, -4, 1]}
    for i, name in enumerate(features.LAWS_MASK_NAMES):
        a, b = np.array(vectors[name[:2]], float), np.array(vectors[name[2:]], float)
        np.testing.assert_allclose(masks[i], np.outer(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)), atol=1e-7)
        reference = ndimage.convolve(grey.astype(np.float64), masks[i].astype(np.float64), mode="reflect")
        np.testing.assert_allclose(responses[i], reference, atol=2e-5, err_msg=name)


def test_the_paper_frame_gives_up_to_336_normalised_13d_features() -> None:
    points, valid, grey = frame()
    out = features.patches(points, np.ones((H, W), bool), grey)
    assert out.features.shape == (336, 13) and out.features.dtype == np.float32
    assert out.grid_shape == (16, 21) and out.grid_offset == (0, 2)
    np.testing.assert_allclose(out.features[:, :5].sum(axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(out.features[:, 5:].sum(axis=1), 1.0, atol=1e-6)
    # Patch k = (i, j) covers rows 12 i .., columns 2 + 12 j ..; check one against numpy.
    k = 5 * 21 + 7
    assert (out.rows[k], out.cols[k]) == (5, 7)
    r, c = slice(60, 72), slice(86, 98)
    z = points[r, c, 2].ravel()
    expected_h = np.bincount(np.searchsorted([0.05, 0.15, 0.30, 0.60], z, side="right"), minlength=5) / z.size
    np.testing.assert_allclose(out.features[k, :5], expected_h, atol=1e-6)
    argmax = np.argmax(np.abs(features.laws_responses(grey)), axis=0)
    expected_t = np.bincount(argmax[r, c].ravel(), minlength=8) / 144
    np.testing.assert_allclose(out.features[k, 5:], expected_t, atol=1e-6)
    np.testing.assert_allclose(out.centers_xy[k], points[r, c, :2].reshape(-1, 2).mean(axis=0), atol=1e-5)


def test_only_patches_with_more_than_half_valid_range_are_kept() -> None:
    points, valid, grey = frame()
    valid = np.ones((H, W), bool)
    valid[0:12, 2:14] = False
    valid[0:12, 2:8] = True  # patch (0, 0): exactly half valid -> dropped
    valid[0:12, 14:26] = False
    valid[0:12, 14:20] = True
    valid[0, 20] = True  # patch (0, 1): 73 of 144 -> kept
    points[~valid] = np.nan
    out = features.patches(points, valid, grey)
    assert out.features.shape[0] == 335
    assert (out.rows[0], out.cols[0]) == (0, 1) and out.valid_fraction[0] == pytest.approx(73 / 144)
    heights = np.full((H, W), 0.7, np.float32)
    lifted = features.patches(points, valid, grey, heights=heights)
    np.testing.assert_array_equal(lifted.features[:, :5], np.tile([0, 0, 0, 0, 1], (335, 1)))
    assert features.patches(points, valid, grey, min_valid_fraction=0.49).features.shape[0] == 336


def striped_frame(seed: int, vertical: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`frame`'s points with stripes running down the rows (``vertical``) or along them."""
    points, valid, _ = frame(seed)
    rng = np.random.default_rng(seed + 1000)
    rows, cols = np.mgrid[0:H, 0:W].astype(np.float32)
    phase = cols if vertical else rows
    grey = 0.5 + 0.3 * np.sin(1.3 * phase + rng.random()) + 0.05 * rng.standard_normal((H, W))
    return points, valid, grey.astype(np.float32)


def test_features_of_two_textures_train_a_clusterer_that_separates_them() -> None:
    # Two labels from distinct textures (vertical vs horizontal stripes, the same heights):
    # trained on some frames of each, the clusterer must tell unseen frames of the two apart.
    def data(seeds: range, vertical: bool) -> np.ndarray:
        return np.vstack([features.patches(*striped_frame(s, vertical)).features for s in seeds])

    train_v, train_h = data(range(0, 3), True), data(range(0, 3), False)
    X = np.vstack([train_v, train_h])
    y = np.r_[np.ones(len(train_v), int), np.zeros(len(train_h), int)]
    order = np.random.default_rng(0).permutation(len(y))
    model = afford.learn.OnlineTraversability().partial_fit(X[order], y[order])
    test_v, test_h = data(range(10, 12), True), data(range(10, 12), False)
    pred_v, pred_h = model.predict(test_v), model.predict(test_h)
    assert (pred_v == 1).mean() > 0.9, np.unique(pred_v, return_counts=True)
    assert (pred_h == 0).mean() > 0.9, np.unique(pred_h, return_counts=True)
    assert model.decision_function(test_v).mean() > model.decision_function(test_h).mean()


def test_patch_grid_refuses_a_zero_patch_size_by_name() -> None:
    assert features.patch_grid(192, 256) == (16, 21, 0, 2)
    assert features.patch_grid(192, 256, features.PATCH_PX) == (16, 21, 0, 2)
    assert features.patch_grid(100, 50, 7) == (14, 7, 1, 0)
    with pytest.raises(afford.InvalidParameterError, match="patch_size = 0"):
        features.patch_grid(192, 256, 0)
    with pytest.raises(afford.InvalidParameterError, match="patch_size"):
        features.patches(*frame(), patch_size=0)
    with pytest.raises(TypeError, match="patch_size"):
        features.patch_grid(192, 256, 2.5)  # type: ignore[arg-type]
    with pytest.raises(afford.InvalidParameterError, match="height"):
        features.patch_grid(-1, 256)


def test_bad_input_names_the_argument() -> None:
    points, valid, grey = frame()
    with pytest.raises(afford.ShapeError, match="valid"):
        features.patches(points, valid[:-1], grey)
    with pytest.raises(afford.ShapeError, match="points"):
        features.patches(points[..., :2], valid, grey)
    with pytest.raises(TypeError, match="valid"):
        features.patches(points, valid.astype(int), grey)
    bad = grey.copy()
    bad[3, 4] = np.nan
    with pytest.raises(afford.InvalidParameterError, match=r"grey\[3, 4\]"):
        features.patches(points, valid, bad)
    pts = points.copy()
    valid = valid.copy()
    valid[5, 6] = True
    pts[5, 6, 0] = np.inf
    with pytest.raises(afford.InvalidParameterError, match=r"points\[5, 6, 0\]"):
        features.patches(pts, valid, grey)
    with pytest.raises(afford.InvalidParameterError, match="height_edges_m"):
        features.patches(points, valid, grey, height_edges_m=(0.3, 0.2, 0.4, 0.5))
    with pytest.raises(afford.InvalidParameterError, match="image"):
        features.patches(points[:5], valid[:5], grey[:5])
