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
        predicted = model[name].predict(x)
        assert 0 < predicted.mean() < 1, "a constant prediction would round-trip trivially"
        np.testing.assert_array_equal(loaded[name].selected, model[name].selected)
        np.testing.assert_array_equal(loaded[name].predict(x), predicted)
        np.testing.assert_array_equal(loaded[name].estimator.decision_function(x[:, model[name].selected]),
                                      model[name].estimator.decision_function(x[:, model[name].selected]))
    np.testing.assert_array_equal(loaded.weights, model.weights)


def test_cell_features_give_the_full_prediction(tmp_path: Path) -> None:
    x, labels = _data()
    s = split_episodes(np.arange(len(x)))
    # 20 features: the relevant one and noise scattered over many cells.
    config = ProtocolConfig(n_neighbors=5, k_grid=(20,))
    model = fit_traversability(x, labels, s, ["a"], config, progress=False)["a"]
    flat = np.unique(model.selected // afford.features.FEATURES_PER_CELL)
    assert len(model.cells) == flat.size > 1
    full = model.predict(x)
    assert 0 < full.mean() < 1, "both answers must occur, or agreement proves nothing"
    for row, expected in zip(x, full):
        compact = np.concatenate([row[k * 39 : (k + 1) * 39] for k in flat])
        assert model.predict_cells(compact) == bool(expected)


def test_one_class_gives_a_constant_model() -> None:
    x, _ = _data()
    s = split_episodes(np.arange(len(x)))
    model, _ = fit_action("a", x, np.ones(len(x), dtype=bool), s, CONFIG)
    assert model.constant is True and model.selected.size == 0 and model.predict(x).all()


def test_load_refuses_what_is_not_a_model(tmp_path: Path) -> None:
    with pytest.raises(afford.InvalidParameterError, match="model.json"):
        load(tmp_path)
    (tmp_path / "model.json").write_text('{"format": "something.else", "format_version": 1}')
    with pytest.raises(afford.InvalidParameterError, match="afford.traversability_model"):
        load(tmp_path)


# ---------------------------------------------------------------------------------------------
# The skops allow-list: a model file naming a type outside the SVM pipeline's is refused, unloaded.

_CALLS: list[object] = []


def _record(x: object) -> object:
    """A function a tampered file may reference: loading must never reach it."""
    _CALLS.append(x)
    return x


def _saved_model(root: Path) -> Path:
    x, labels = _data()
    model = fit_traversability(x, labels, split_episodes(np.arange(len(x))), ["a", "b"], CONFIG, progress=False)
    assert model["a"].constant is None, "the test needs a fitted SVM to replace"
    return model.save(root)


def _foreign_estimators() -> dict[str, tuple[object, str]]:
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import Pipeline
    from sklearn.preprocessing import FunctionTransformer, StandardScaler

    x, labels = _data()
    logistic = LogisticRegression().fit(x[:, :3], labels[:, 0])
    return {
        # sklearn estimators skops trusts by default, yet not on the model's list.
        "estimator": (logistic, "sklearn.linear_model._logistic.LogisticRegression"),
        "nested": (Pipeline([("scale", StandardScaler()), ("svm", logistic)]), "LogisticRegression"),
        # A function reference, the classic payload.
        "function": (Pipeline([("f", FunctionTransformer(func=_record))]), "_record"),
    }


@pytest.mark.parametrize("case", ["estimator", "nested", "function"])
def test_load_refuses_a_skops_file_holding_a_foreign_type(tmp_path: Path, case: str, monkeypatch: pytest.MonkeyPatch) -> None:
    import skops.io as sio

    root = _saved_model(tmp_path / "m")
    foreign, type_name = _foreign_estimators()[case]
    sio.dump(foreign, root / "a.skops")  # the file model.json names for action "a"
    loaded: list[object] = []
    real_load = sio.load
    monkeypatch.setattr(sio, "load", lambda file, **kw: loaded.append(file) or real_load(file, **kw))
    with pytest.raises(afford.InvalidParameterError, match="allow-list") as error:
        load(root)
    assert type_name in str(error.value) and "a.skops" in str(error.value)
    assert not any(Path(str(f)).name == "a.skops" for f in loaded), "the foreign file must not reach skops.io.load"
    assert _CALLS == []


def test_load_refuses_a_model_json_pointing_at_another_file(tmp_path: Path) -> None:
    import skops.io as sio

    root = _saved_model(tmp_path / "m")
    elsewhere = tmp_path / "elsewhere.skops"
    sio.dump(_foreign_estimators()["estimator"][0], elsewhere)
    document = json.loads((root / "model.json").read_text())
    for target in ("../elsewhere.skops", str(elsewhere)):
        document["actions"]["a"]["estimator"] = target
        (root / "model.json").write_text(json.dumps(document))
        with pytest.raises(afford.InvalidParameterError, match="inside the model directory"):
            load(root)
    # A file name inside the directory that holds a foreign type is caught by the type check.
    (root / "other.skops").write_bytes(elsewhere.read_bytes())
    document["actions"]["a"]["estimator"] = "other.skops"
    (root / "model.json").write_text(json.dumps(document))
    with pytest.raises(afford.InvalidParameterError, match="LogisticRegression"):
        load(root)


def test_load_refuses_an_estimator_file_that_is_not_skops(tmp_path: Path) -> None:
    root = _saved_model(tmp_path / "m")
    (root / "a.skops").write_bytes(b"\x80\x04 not a zip archive")
    with pytest.raises(afford.InvalidParameterError, match="not a skops file"):
        load(root)


def test_the_allow_list_admits_every_type_the_protocol_saves(tmp_path: Path) -> None:
    """Scaled and unscaled SVM pipelines and the constant model all load (the list is not too tight)."""
    x, labels = _data()
    labels[:, 1] = True  # action "b" has one class: a constant model, no skops file
    s = split_episodes(np.arange(len(x)))
    for standardize in (True, False):
        config = ProtocolConfig(n_neighbors=5, k_grid=(1, 5, 20), standardize=standardize)
        model = fit_traversability(x, labels, s, ["a", "b"], config, progress=False)
        loaded = load(model.save(tmp_path / f"m{standardize}"))
        np.testing.assert_array_equal(loaded["a"].predict(x), model["a"].predict(x))
        assert loaded["b"].constant is True and loaded["b"].predict(x).all()
