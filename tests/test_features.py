"""Traversability features: size, layout, cells, consistency with the scan."""

from __future__ import annotations

import numpy as np
import pytest

import afford
from afford import features


def test_full_image_gives_35100_float32(standard_image: afford.RangeImage) -> None:
    values = features.traversability(standard_image)
    assert values.shape == (35100,) and values.dtype == np.float32
    assert np.isfinite(values).all()
    assert features.N_FEATURES == 35100 and features.FEATURES_PER_CELL == 39
    assert (features.GRID_ROWS, features.GRID_COLS) == (30, 30)


def test_layout_names_every_index() -> None:
    layout = features.traversability_layout()
    assert layout.shape == (35100,)
    assert len(set(layout["name"].tolist())) == 35100
    assert layout[0]["name"] == "r00c00_dist_min"
    index = features.feature_index(12, 15) + 3 + 7
    record = layout[index]
    assert (record["row"], record["col"], record["group"], record["bin"]) == (12, 15, "phi", 7)
    assert record["name"] == "r12c15_phi_b07"
    assert layout[-1]["name"] == "r29c29_theta_b17"
    assert tuple(np.unique(layout["group"]).tolist()) == tuple(sorted(features.FEATURE_GROUPS))
    counts = {g: int(np.count_nonzero(layout["group"] == g)) for g in features.FEATURE_GROUPS}
    assert counts == {"dist_min": 900, "dist_max": 900, "dist_mean": 900, "phi": 16200, "theta": 16200}
    assert not layout.flags.writeable


def test_cells_select_blocks_in_sorted_order(standard_image: afford.RangeImage) -> None:
    full = features.traversability(standard_image)
    some = features.traversability(standard_image, cells=[(12, 15), (0, 3), (12, 15)])
    assert some.shape == (2 * 39,)
    first, second = features.feature_index(0, 3), features.feature_index(12, 15)
    np.testing.assert_array_equal(some, np.concatenate([full[first : first + 39], full[second : second + 39]]))
    assert features.traversability(standard_image, cells=[]).shape == (0,)


def test_cell_restricted_scan_gives_the_same_features(
    scanner: afford.Scanner, standard_scene: afford.Scene, standard_image: afford.RangeImage
) -> None:
    cells = [(29, 0), (10, 10), (15, 14)]
    restricted = scanner.scan(standard_scene, cells=cells)
    np.testing.assert_array_equal(
        features.traversability(restricted, cells=cells), features.traversability(standard_image, cells=cells)
    )


def test_per_cell_values_are_consistent(standard_image: afford.RangeImage) -> None:
    blocks = features.traversability(standard_image).reshape(900, 39)
    dmin, dmax, dmean = blocks[:, 0], blocks[:, 1], blocks[:, 2]
    assert (dmin <= dmean + 1e-5).all() and (dmean <= dmax + 1e-5).all()
    assert (dmax <= standard_image.max_range_m + 1e-5).all()
    phi, theta = blocks[:, 3:21], blocks[:, 21:39]
    assert (phi >= 0).all() and (phi.sum(axis=1) <= 1 + 1e-5).all()
    np.testing.assert_allclose(phi.sum(axis=1), theta.sum(axis=1), atol=1e-5)
    # bottom-left cell: flat ground seen from above, normals point up (phi bin 17)
    ground = blocks[29 * 30 + 0]
    assert ground[3 + 17] > 0.9


def test_thread_count_does_not_change_features(standard_image: afford.RangeImage) -> None:
    np.testing.assert_array_equal(
        features.traversability(standard_image, threads=1), features.traversability(standard_image, threads=2)
    )


def test_feature_index_bounds() -> None:
    assert features.feature_index(29, 29) == 35100 - 39
    with pytest.raises(afford.InvalidParameterError, match="row"):
        features.feature_index(30, 0)
