"""afford.learn.OnlineTraversability: Algorithm 1 through the wrapper, equations 1-2, errors."""

from __future__ import annotations

import copy
import pickle
from typing import Any

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.metrics import roc_auc_score
from sklearn.utils.estimator_checks import parametrize_with_checks

import afford
from afford.learn import OnlineTraversability


def feature(height_bin: int, texture: dict[int, float]) -> np.ndarray:
    f = np.zeros(13, dtype=np.float32)
    f[height_bin] = 1.0
    for k, v in texture.items():
        f[5 + k] = v
    return f


GROUND = feature(0, {0: 1.0})
TRUNK = feature(4, {3: 1.0})


def chi2(f: np.ndarray, c: np.ndarray, w: float = 0.7) -> float:
    """The paper's distance, from the page."""
    f, c = f.astype(np.float64), c.astype(np.float64)
    s = f + c
    t = np.divide((c - f) ** 2, 2 * s, out=np.zeros_like(s), where=s > 0)
    return float(w * t[5:].sum() + (1 - w) * t[:5].sum())


def stream(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Two classes of noisy 12 x 12-patch histograms that differ mostly in texture."""
    rng = np.random.default_rng(seed)
    y = rng.integers(0, 2, n)
    h_proto = np.array([[0.7, 0.2, 0.1, 0.0, 0.0], [0.5, 0.2, 0.2, 0.1, 0.0]])
    t_proto = np.array([[0.4, 0.3, 0.1, 0.1, 0.05, 0.05, 0.0, 0.0], [0.05, 0.05, 0.1, 0.4, 0.1, 0.3, 0.0, 0.0]])
    h = np.stack([rng.multinomial(144, h_proto[k]) for k in y]) / 144
    t = np.stack([rng.multinomial(144, t_proto[k]) for k in y]) / 144
    return np.hstack([h, t]).astype(np.float32), y


def test_init_stores_parameters_only_and_clones() -> None:
    model = OnlineTraversability(radius=0.1, max_clusters=7, weight=0.6, ratio_threshold=1.2, vote_threshold=0.6)
    assert model.get_params()["max_clusters"] == 7
    assert not hasattr(model, "_model")
    assert clone(model).get_params() == model.get_params()
    # Bad values are reported at the first fit, naming the parameter.
    with pytest.raises(afford.InvalidParameterError, match="weight"):
        OnlineTraversability(weight=1.5).partial_fit([GROUND], [1])
    with pytest.raises(afford.InvalidParameterError, match="radius"):
        OnlineTraversability(radius=-1.0).partial_fit([GROUND], [1])
    with pytest.raises(afford.InvalidParameterError, match="max_clusters"):
        OnlineTraversability(max_clusters=0).partial_fit([GROUND], [1])


def test_algorithm_1_step_by_step() -> None:
    model = OnlineTraversability(max_clusters=3)
    # Step 1: the first feature is a centre.
    model.partial_fit([GROUND], [1])
    assert model.n_clusters_ == 1 and model.cluster_counts_.tolist() == [1]
    np.testing.assert_array_equal(model.cluster_centers_[0], GROUND)
    # Step 3: within r, same label: running mean.
    near = feature(0, {0: 0.9, 1: 0.1})
    assert chi2(near, GROUND) <= 0.05
    model.partial_fit([near], [1])
    assert model.n_clusters_ == 1 and model.cluster_counts_.tolist() == [2]
    np.testing.assert_allclose(model.cluster_centers_[0], (GROUND + near) / 2, atol=1e-7)
    # Step 5: far: a new centre.
    model.partial_fit([TRUNK], [0])
    assert model.n_clusters_ == 2 and model.cluster_traversable_.tolist() == [True, False]
    # Step 4: within r of the trunk cluster with the other label: it loses its only example.
    model.partial_fit([TRUNK], [1])
    assert model.n_clusters_ == 1 and model.cluster_traversable_.tolist() == [True]
    # Step 2: at the cap, r doubles instead of adding a centre.
    for k in (2, 5):
        model.partial_fit([feature(2, {k: 1.0})], [0])
    assert model.n_clusters_ == 3 and model.radius_ == np.float32(0.05)
    model.partial_fit([feature(1, {7: 1.0})], [0])
    assert model.n_clusters_ == 3
    assert model.radius_ > 0.051 and np.log2(np.float32(model.radius_) / np.float32(0.05)) % 1 == 0
    assert model.n_seen_ == 7


def test_predict_decision_function_and_unknown() -> None:
    model = OnlineTraversability().partial_fit([GROUND, TRUNK], [1, 0])
    far = feature(2, {6: 1.0})
    assert model.predict([GROUND, TRUNK, far]).tolist() == [1, 0, -1]
    assert model.predict([GROUND]).dtype == np.int8
    scores = model.decision_function([GROUND, TRUNK, feature(0, {0: 0.5, 3: 0.5})])
    assert scores[0] == 1.0 and scores[1] == -1.0
    d_t, d_nt = model.distances([feature(0, {0: 0.5, 3: 0.5})])
    assert scores[2] == pytest.approx((d_nt[0] - d_t[0]) / (d_nt[0] + d_t[0]))
    assert d_t[0] == pytest.approx(chi2(feature(0, {0: 0.5, 3: 0.5}), GROUND), abs=1e-6)
    # Only one label seen: the score saturates, the other label's distance is inf.
    only = OnlineTraversability().partial_fit([GROUND], [True])
    assert only.decision_function([TRUNK])[0] == 1.0 and np.isinf(only.distances([TRUNK])[1][0])


def test_cells_vote_by_equation_1() -> None:
    model = OnlineTraversability().partial_fit([GROUND, TRUNK], [1, 0])
    far = feature(2, {6: 1.0})
    X = [GROUND, GROUND, TRUNK, TRUNK, TRUNK, far, GROUND]
    cells = [0, 0, 0, 1, 1, 2, -1]
    votes = model.cell_votes(X, cells, n_cells=4)
    assert votes["label"].tolist() == [1, 0, -1, -1]
    assert votes["n_traversable"].tolist() == [2, 0, 0, 0]
    assert votes["n_known"].tolist() == [3, 2, 0, 0]
    assert votes["n_features"].tolist() == [3, 2, 1, 0]
    assert model.predict_cells(X, cells).tolist() == [1, 0, -1]
    strict = clone(model).set_params(vote_threshold=0.9).partial_fit([GROUND, TRUNK], [1, 0])
    assert strict.predict_cells(X, cells).tolist() == [0, 0, -1]
    with pytest.raises(afford.InvalidParameterError, match=r"cells\[5\] = 2"):
        model.predict_cells(X, cells, n_cells=2)
    with pytest.raises(afford.ShapeError, match="cells"):
        model.predict_cells(X, cells[:3])


def test_learns_a_separable_stream_with_bounded_memory_and_deterministically() -> None:
    X, y = stream(6000, 0)
    model = OnlineTraversability(max_clusters=40)
    for start in range(0, 4000, 500):
        model.partial_fit(X[start : start + 500], y[start : start + 500])
        assert model.n_clusters_ <= 40
    test_X, test_y = X[4000:], y[4000:]
    assert roc_auc_score(test_y, model.decision_function(test_X)) > 0.95
    known = model.predict(test_X) >= 0
    assert (model.predict(test_X)[known] == test_y[known]).mean() > 0.9
    again = OnlineTraversability(max_clusters=40).fit(X[:4000], y[:4000])
    np.testing.assert_array_equal(again.cluster_centers_, model.cluster_centers_)
    np.testing.assert_array_equal(again.cluster_counts_, model.cluster_counts_)
    assert again.radius_ == model.radius_
    one = clone(again).set_params(threads=1).fit(X[:4000], y[:4000])
    np.testing.assert_array_equal(one.decision_function(test_X), again.decision_function(test_X))


def test_save_and_load_are_pickle_free_and_exact(tmp_path) -> None:
    X, y = stream(3000, 1)
    model = OnlineTraversability(max_clusters=20, weight=0.6).fit(X[:2000], y[:2000])
    assert model.radius_ > 0.05, "the cap was reached and r doubled: the saved radius matters"
    path = model.save(tmp_path / "online")
    assert sorted(p.name for p in path.iterdir()) == ["centers.npy", "counts.npy", "model.json", "traversable.npy"]
    for name in ("centers.npy", "counts.npy", "traversable.npy"):
        np.load(path / name, allow_pickle=False)  # plain arrays, no objects
    loaded = afford.learn.load(path)
    assert isinstance(loaded, OnlineTraversability) and loaded.get_params() == model.get_params()
    np.testing.assert_array_equal(loaded.cluster_centers_.view(np.uint32), model.cluster_centers_.view(np.uint32))
    assert loaded.radius_ == model.radius_ and loaded.n_seen_ == model.n_seen_
    # Bit-identical predictions, and training continues exactly as if never saved.
    np.testing.assert_array_equal(loaded.decision_function(X).view(np.uint64), model.decision_function(X).view(np.uint64))
    np.testing.assert_array_equal(loaded.predict(X), model.predict(X))
    loaded.partial_fit(X[2000:], y[2000:])
    model.partial_fit(X[2000:], y[2000:])
    np.testing.assert_array_equal(loaded.cluster_centers_.view(np.uint32), model.cluster_centers_.view(np.uint32))
    np.testing.assert_array_equal(loaded.cluster_counts_, model.cluster_counts_)
    assert loaded.radius_ == model.radius_
    # A different model gives different bytes: the comparison above can fail.
    other = OnlineTraversability(max_clusters=20, weight=0.6).fit(X[1:2000], y[1:2000])
    assert not np.array_equal(other.decision_function(X), afford.learn.load(path).decision_function(X))


def test_pickle_is_refused_and_copies_stay_exact() -> None:
    X, y = stream(500, 1)
    model = OnlineTraversability(max_clusters=20).fit(X, y)
    with pytest.raises(TypeError, match="save"):
        pickle.dumps(model)
    restored = copy.deepcopy(model)
    np.testing.assert_array_equal(restored.cluster_centers_, model.cluster_centers_)
    assert restored.radius_ == model.radius_ and restored.n_seen_ == model.n_seen_
    np.testing.assert_array_equal(restored.predict(X), model.predict(X))
    restored.partial_fit(X[:10], y[:10])  # still trainable, and independent
    assert restored.n_seen_ == model.n_seen_ + 10
    OnlineTraversability().fit(X, y)  # fit after fit restarts
    twice = OnlineTraversability(max_clusters=20).fit(X, y).fit(X, y)
    np.testing.assert_array_equal(twice.cluster_centers_, model.cluster_centers_)


def test_load_refuses_a_foreign_model_json(tmp_path) -> None:
    (tmp_path / "model.json").write_text('{"format": "afford.online_traversability", "format_version": 99}')
    with pytest.raises(afford.InvalidParameterError, match="v1"):
        afford.learn.load(tmp_path)


def test_bad_input_names_the_parameter() -> None:
    model = OnlineTraversability().partial_fit([GROUND], [1])
    bad = np.stack([GROUND, GROUND])
    bad[1, 7] = np.nan
    before = model.cluster_centers_.copy()
    with pytest.raises(afford.InvalidParameterError, match=r"X\[1, 7\]"):
        model.partial_fit(bad, [1, 1])
    np.testing.assert_array_equal(model.cluster_centers_, before)
    bad[1, 7] = -0.5
    with pytest.raises(ValueError, match=r"X\[1, 7\]"):
        model.predict(bad)
    with pytest.raises(ValueError, match="13"):
        model.partial_fit(np.zeros((2, 12)), [1, 1])
    with pytest.raises(afford.ShapeError, match="y"):
        model.partial_fit([GROUND, GROUND], [1])
    with pytest.raises(afford.InvalidParameterError, match=r"y\[1\]"):
        model.partial_fit([GROUND, GROUND], [1, 2])
    with pytest.raises(TypeError, match="y"):
        model.partial_fit([GROUND], ["yes"])
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError):
        OnlineTraversability().predict([GROUND])


# sklearn's conformance checks. The model's features are fixed: 13 columns (5 height bins, then
# 8 texture bins), non-negative; sklearn's generated data has 1-10 columns, so every check that
# fits on it meets the ShapeError the model raises for any other width. Those are expected to
# fail, with that reason; the checks that pass (constructor, get/set_params, clone, tags,
# not-fitted errors, repr, ...) run for real. Pickling is refused on purpose (save / load).
_WIDTH = "fits sklearn's generated X of 1-10 columns; the model takes exactly 13 (patch features)"
_EXPECTED_FAILED_CHECKS = {
    name: _WIDTH
    for name in (
        "check_fit_score_takes_y",
        "check_estimators_overwrite_params",
        "check_dont_overwrite_parameters",
        "check_estimators_fit_returns_self",
        "check_readonly_memmap_input",
        "check_n_features_in_after_fitting",
        "check_positive_only_tag_during_fit",
        "check_estimators_dtypes",
        "check_dtype_object",
        "check_pipeline_consistency",
        "check_estimators_nan_inf",
        "check_f_contiguous_array_estimator",
        "check_methods_sample_order_invariance",
        "check_methods_subset_invariance",
        "check_fit2d_1sample",
        "check_fit2d_1feature",
        "check_dict_unchanged",
        "check_fit_idempotent",
        "check_fit_check_is_fitted",
        "check_n_features_in",
        "check_fit2d_predict1d",
    )
}
_EXPECTED_FAILED_CHECKS["check_estimators_pickle"] = "pickle is refused on purpose: save(path) / afford.learn.load(path)"


@parametrize_with_checks([OnlineTraversability()], expected_failed_checks=lambda _: _EXPECTED_FAILED_CHECKS)
def test_sklearn_conventions(estimator: OnlineTraversability, check: Any) -> None:
    check(estimator)
