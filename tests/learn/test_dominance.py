"""DominanceNN against eqs. 4.1-4.7 written out element by element, and against scikit-learn's
brute-force L1 neighbours."""

from __future__ import annotations

import math
import pickle
from typing import Any

import numpy as np
import pytest
from sklearn.neighbors import KNeighborsClassifier, NearestNeighbors
from sklearn.utils.estimator_checks import parametrize_with_checks

from afford.exceptions import InvalidParameterError
from afford.learn import DominanceNN, load


def _thesis_recogniser(F: list[list[float]], labels: list[Any], g: list[float]) -> tuple[Any, list[float]]:
    """Eqs. 4.1-4.7 as printed, in loops (non-negative features, no all-zero column)."""
    n, d = len(F), len(F[0])
    m = [max(F[i][j] for i in range(n)) for j in range(d)]  # 4.2
    F_bar = [[F[i][j] / m[j] for j in range(d)] for i in range(n)]  # 4.1
    w = []
    for j in range(d):
        mu = sum(F_bar[i][j] for i in range(n)) / n  # 4.4
        std = math.sqrt(sum((F_bar[i][j] - mu) ** 2 for i in range(n)) / n)
        w.append(1.0 / mu * math.log2(1.0 / mu * std + 2.0))  # 4.3
    F_hat = [[F_bar[i][j] * w[j] for j in range(d)] for i in range(n)]  # 4.5
    g_hat = [g[j] * w[j] / m[j] for j in range(d)]  # 4.6
    dist = [sum(abs(g_hat[j] - F_hat[i][j]) for j in range(d)) for i in range(n)]  # 4.7
    return labels[dist.index(min(dist))], dist


@pytest.fixture
def views() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    centres = rng.gamma(2.0, 1.0, size=(4, 12)) * rng.uniform(0.1, 30.0, size=12)  # columns of unequal scales
    y = np.repeat(np.array(["can", "cup", "box", "ball"]), 6)
    X = np.repeat(centres, 6, axis=0) * rng.uniform(0.7, 1.3, size=(24, 12))
    queries = centres[[0, 1, 2, 3, 1, 0]] * rng.uniform(0.6, 1.4, size=(6, 12))
    return X, y, queries


def test_normalised_distances_and_labels_equal_the_thesis_equations(views):
    X, y, queries = views
    model = DominanceNN().fit(X, y)
    distances, _ = model.kneighbors(queries, n_neighbors=len(X))
    order = model.kneighbors(queries, n_neighbors=len(X), return_distance=False)
    for q, query in enumerate(queries):
        label, expected = _thesis_recogniser(X.tolist(), y.tolist(), query.tolist())
        assert model.predict(query[None])[0] == label
        got = np.empty(len(X))
        got[order[q]] = distances[q]
        np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_without_normalisation_it_is_sklearns_one_nearest_l1_neighbour(views):
    X, y, queries = views
    ours = DominanceNN(normalize=False).fit(X, y)
    theirs = KNeighborsClassifier(n_neighbors=1, metric="manhattan", algorithm="brute").fit(X, y)
    assert ours.predict(queries).tolist() == theirs.predict(queries).tolist()
    d_ours, i_ours = ours.kneighbors(queries, n_neighbors=5)
    d_theirs, i_theirs = NearestNeighbors(n_neighbors=5, metric="manhattan", algorithm="brute").fit(X).kneighbors(queries)
    np.testing.assert_array_equal(i_ours, i_theirs)
    np.testing.assert_allclose(d_ours, d_theirs, rtol=1e-12)


def test_normalisation_changes_the_answer_where_one_column_dominates_raw_l1():
    # Column 1 has a large scale and is noise; column 0 separates the classes. Raw L1 follows the
    # noise, the column-maximum normalisation does not.
    X = np.array([[1.0, 500.0], [1.0, 100.0], [0.0, 480.0], [0.0, 120.0]])
    y = np.array(["a", "a", "b", "b"])
    query = np.array([[1.0, 470.0]])
    assert DominanceNN(normalize=False).fit(X, y).predict(query)[0] == "b"
    assert DominanceNN().fit(X, y).predict(query)[0] == "a"


def test_an_all_zero_column_drops_out_and_ties_go_to_the_first_row():
    X = np.array([[1.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    model = DominanceNN().fit(X, ["first", "second", "third"])
    assert model.scale_[1] == 0.0
    # The second column's 1e6 is ignored; rows 0 and 1 are equally near: row 0 wins.
    assert model.predict([[1.0, 1e6]]).tolist() == ["first"]
    assert model.kneighbors([[1.0, 1e6]], n_neighbors=2, return_distance=False).tolist() == [[0, 1]]


def test_negative_columns_use_absolute_maxima_and_means():
    X = np.array([[-1.0, 2.0], [0.5, 4.0], [-0.5, 1.0]])
    model = DominanceNN().fit(X, [0, 1, 2])
    np.testing.assert_allclose(model.column_max_, [1.0, 4.0])
    assert np.isfinite(model.weights_).all() and (model.weights_ > 0).all()


def test_saved_and_loaded_it_predicts_the_same_and_refuses_pickle(views, tmp_path):
    X, y, queries = views
    model = DominanceNN().fit(X, y)
    loaded = load(model.save(tmp_path / "model"))
    assert isinstance(loaded, DominanceNN)
    assert loaded.predict(queries).tolist() == model.predict(queries).tolist()
    np.testing.assert_array_equal(loaded.kneighbors(queries, 3)[0], model.kneighbors(queries, 3)[0])
    with pytest.raises(TypeError, match="save"):
        pickle.dumps(model)


def test_bad_input_is_named(views):
    X, y, _ = views
    model = DominanceNN().fit(X, y)
    with pytest.raises(InvalidParameterError, match="n_neighbors"):
        model.kneighbors(X[:1], n_neighbors=len(X) + 1)
    bad = X.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        DominanceNN().fit(bad, y)
    with pytest.raises(ValueError, match="features"):
        model.predict(X[:, :5])
    with pytest.raises(TypeError, match="normalize"):
        DominanceNN(normalize="yes").fit(X, y)


@parametrize_with_checks(
    [DominanceNN(), DominanceNN(normalize=False)],
    expected_failed_checks=lambda _: {"check_estimators_pickle": "pickle is refused on purpose: save(path) / afford.learn.load(path)"},
)
def test_sklearn_conventions(estimator: DominanceNN, check: Any) -> None:
    check(estimator)
