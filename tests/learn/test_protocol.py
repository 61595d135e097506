"""The protocol of seed 000: splits, test data never used, pickle-free save / load."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import afford
from afford.learn import ProtocolConfig, fit_action, fit_traversability, load, split_episodes


def _data(n: int = 90, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, afford.features.N_FEATURES)).astype(np.float32)
    labels = np.column_stack([x[:, 100] + 0.3 * rng.normal(size=n) > 0, x[:, 20000] > 0])
    return x, labels


CONFIG = ProtocolConfig(n_neighbors=5, k_grid=(1, 5, 20))


def test_split_in_thirds_by_episode_id() -> None:
    ids = np.array([5, 0, 8, 1, 7, 2, 6, 3, 4], dtype=np.uint64)
    s = split_episodes(ids)
    assert sorted(ids[s.relief]) == [0, 1, 2] and sorted(ids[s.tuning]) == [3, 4, 5] and sorted(ids[s.test]) == [6, 7, 8]
    assert s.episode_ranges(ids) == {"relief": [0, 3], "tuning": [3, 6], "test": [6, 9]}
    big = split_episodes(np.arange(3000))
    assert (big.relief.min(), big.relief.max(), big.tuning.min(), big.tuning.max(), big.test.min()) == (0, 999, 1000, 1999, 2000)


def test_test_rows_are_never_read() -> None:
    x, labels = _data()
    s = split_episodes(np.arange(len(x)))
    model, weights = fit_action("a", x, labels[:, 0], s, CONFIG)
    # Scramble the test rows: selection, threshold and SVM must not change.
    x2, y2 = x.copy(), labels[:, 0].copy()
    x2[s.test] = np.random.default_rng(9).normal(size=x2[s.test].shape)
    y2[s.test] = ~y2[s.test]
    model2, weights2 = fit_action("a", x2, y2, s, CONFIG)
    np.testing.assert_array_equal(weights, weights2)
    np.testing.assert_array_equal(model.selected, model2.selected)
    assert model.tuning == model2.tuning
    np.testing.assert_array_equal(model.predict(x[s.test]), model2.predict(x[s.test]))
    assert 100 in model.selected


def test_save_and_load_round_trip(tmp_path: Path) -> None:
    x, labels = _data()
    s = split_episodes(np.arange(len(x)))
    model = fit_traversability(x, labels, s, ["a", "b"], CONFIG, progress=False)
    model.save(tmp_path / "m")
    assert not list((tmp_path / "m").glob("*.pkl"))
    document = json.loads((tmp_path / "m" / "model.json").read_text())
    assert document["actions"]["a"]["selected"] == model["a"].selected.tolist()
    loaded = load(tmp_path / "m")
    for name in ("a", "b"):
        np.testing.assert_array_equal(loaded[name].selected, model[name].selected)
        np.testing.assert_array_equal(loaded[name].predict(x), model[name].predict(x))
    np.testing.assert_array_equal(loaded.weights, model.weights)


def test_cell_features_give_the_full_prediction(tmp_path: Path) -> None:
    x, labels = _data()
    s = split_episodes(np.arange(len(x)))
    model = fit_traversability(x, labels, s, ["a"], CONFIG, progress=False)["a"]
    flat = np.unique(model.selected // afford.features.FEATURES_PER_CELL)
    compact = np.concatenate([x[0, k * 39 : (k + 1) * 39] for k in flat])
    assert model.predict_cells(compact) == bool(model.predict(x[0]))


def test_one_class_gives_a_constant_model() -> None:
    x, _ = _data()
    s = split_episodes(np.arange(len(x)))
    model, _ = fit_action("a", x, np.ones(len(x), dtype=bool), s, CONFIG)
    assert model.constant is True and model.selected.size == 0 and model.predict(x).all()


def test_load_refuses_what_is_not_a_model(tmp_path: Path) -> None:
    with pytest.raises(afford.InvalidParameterError):
        load(tmp_path)
