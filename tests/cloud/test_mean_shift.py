"""afford.cloud.mean_shift against scikit-learn's MeanShift (the definition it follows)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.cluster import MeanShift

import afford
from afford.cloud import mean_shift


def _blobs(seed: int, n: int, d: int, k: int, spread: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-10.0, 10.0, size=(k, d))
    return centres[rng.integers(0, k, size=n)] + rng.normal(0.0, spread, size=(n, d))


def _supervoxel_like(seed: int, n: int) -> np.ndarray:
    """39-D rows shaped like seed 001's features: xyz (m), Lab, 33 FPFH bins summing to 300."""
    rng = np.random.default_rng(seed)
    xyz = rng.normal(0.0, 0.05, size=(n, 3)) + rng.integers(0, 3, size=(n, 1)) * 0.3
    lab = rng.uniform([0, -60, -60], [100, 60, 60], size=(n, 3))
    hist = rng.dirichlet(np.ones(11), size=(n, 3)).reshape(n, 33) * 100.0
    return np.hstack([xyz, lab, hist])


DATASETS = {
    "blobs-2d": (_blobs(0, 120, 2, 4, 0.8), 2.0),
    "blobs-3d": (_blobs(1, 150, 3, 5, 1.0), 2.5),
    "blobs-5d-overlapping": (_blobs(2, 100, 5, 3, 3.0), 3.0),
    "uniform-2d": (np.random.default_rng(3).uniform(0, 10, size=(100, 2)), 1.5),
    "supervoxel-39d": (_supervoxel_like(4, 60), 60.0),
    "integers-1d": (np.array([[0.0], [1.0], [2.0], [10.0], [11.0], [30.0]]), 1.5),
}


def _sklearn(x: np.ndarray, bandwidth: float, **kwargs: object) -> tuple[np.ndarray, np.ndarray]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its "binning failed" fallback warning
        model = MeanShift(bandwidth=bandwidth, **kwargs).fit(x)  # type: ignore[arg-type]
    return model.labels_, model.cluster_centers_


@pytest.mark.parametrize("name", sorted(DATASETS))
@pytest.mark.parametrize("bin_seeding", [False, True])
def test_equal_to_sklearn(name: str, bin_seeding: bool) -> None:
    x, bandwidth = DATASETS[name]
    try:
        want_labels, want_centers = _sklearn(x, bandwidth, bin_seeding=bin_seeding)
    except ValueError as e:  # every bin seed far from the samples (39-D cells of side 60)
        assert "No point was within bandwidth" in str(e)
        with pytest.raises(afford.InvalidParameterError, match="bandwidth"):
            mean_shift(x, bandwidth, bin_seeding=bin_seeding)
        return
    labels, centers = mean_shift(x, bandwidth, bin_seeding=bin_seeding)
    assert centers.shape == want_centers.shape
    np.testing.assert_allclose(centers, want_centers, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(labels, want_labels)
    assert labels.dtype == np.int64


def test_options_equal_to_sklearn() -> None:
    x, bandwidth = DATASETS["blobs-2d"]
    for kwargs in [
        {"cluster_all": False},
        {"max_iter": 2},
        {"max_iter": 0},
        {"bin_seeding": True, "min_bin_freq": 5},
    ]:
        want_labels, want_centers = _sklearn(x, 1.0, **kwargs)
        labels, centers = mean_shift(x, 1.0, **kwargs)  # type: ignore[arg-type]
        np.testing.assert_allclose(centers, want_centers, rtol=0, atol=1e-6, err_msg=str(kwargs))
        np.testing.assert_array_equal(labels, want_labels, err_msg=str(kwargs))
    assert bandwidth > 0


def test_same_result_for_any_thread_count() -> None:
    x, bandwidth = DATASETS["blobs-3d"]
    one = mean_shift(x, bandwidth, threads=1)
    two = mean_shift(x, bandwidth, threads=2)
    np.testing.assert_array_equal(one[0], two[0])
    assert one[1].tobytes() == two[1].tobytes()


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"bandwidth": 0.0}, "bandwidth"),
        ({"bandwidth": -1.0}, "bandwidth"),
        ({"bandwidth": float("nan")}, "bandwidth"),
        ({"bandwidth": 1.0, "min_bin_freq": 0}, "min_bin_freq"),
    ],
)
def test_bad_values_name_the_parameter(kwargs: dict[str, float], name: str) -> None:
    with pytest.raises(afford.InvalidParameterError, match=name):
        mean_shift([[0.0, 0.0], [1.0, 1.0]], **kwargs)  # type: ignore[arg-type]


def test_bad_arrays() -> None:
    with pytest.raises(afford.InvalidParameterError, match=r"features\[1, 0\]"):
        mean_shift([[0.0, 0.0], [np.nan, 1.0]], 1.0)
    with pytest.raises(afford.ShapeError):
        mean_shift([1.0, 2.0], 1.0)
    with pytest.raises(ValueError, match="features"):
        mean_shift(np.zeros((0, 2)), 1.0)
    with pytest.raises(afford.DTypeError):
        mean_shift([["a", "b"]], 1.0)
    with pytest.raises(afford.InvalidTypeError):
        mean_shift([[0.0]], "1")  # type: ignore[arg-type]
