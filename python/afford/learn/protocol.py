"""The learning protocol of seed 000 (Ugur & Sahin, sections 4.2 and 5.1), per action.

Reading of the paper (where it is ambiguous, what afford does):

* **Splits by episode id.** 3,000 episodes; episodes ``[0, 1000)`` give the ReliefF weights,
  ``[1000, 2000)`` choose the threshold, the 2,000 together train the final SVM and
  ``[2000, 3000)`` are the test set, used for nothing but the reported accuracy. A dataset of
  ``N`` episodes is split the same way in thirds (``N // 3``, ``N // 3``, the rest).
* **Threshold candidates.** The paper optimises "the threshold" without saying over what. afford
  tries the thresholds that keep the top ``k`` features for a log-spaced grid of ``k``
  (:data:`K_GRID`, 5 .. 1,600 = 4.6 % of the features; the paper's optimum was 100-400; larger
  sets make LibSVM slow and, in our runs, gain at most about one tuning standard error). The
  threshold for ``k`` is the midpoint between the ``k``-th and ``(k+1)``-th largest weight, so
  ``weight > threshold`` keeps exactly those ``k`` features (where weights tie at the threshold,
  the top ``k`` in a stable ranking are kept).
* **Choosing it.** For each candidate a linear SVM (C = 1) is trained on the relief episodes'
  selected features and scored on the tuning episodes. The paper takes "the best performance";
  a tuning accuracy is itself uncertain (binomial standard error ``sqrt(p (1 - p) / n)``, about
  1.1 points for 1,000 episodes), so afford takes the fewest features whose tuning accuracy is
  within one standard error of the best (Breiman's one-standard-error rule, fixed before any
  test score was looked at). ``ProtocolConfig(one_se=False)`` takes the plain best.
* **The SVM.** "Linear kernel with tolerance parameter 1" is read as C = 1 of LibSVM's C-SVC
  with a linear kernel: :class:`sklearn.svm.SVC` (LibSVM) with ``kernel="linear", C=1``, after
  standardising each selected feature with the mean and deviation of the training rows only
  (the paper does not say whether it scaled; unscaled distances in metres next to histogram
  frequencies make LibSVM slow to converge).
* **Final model.** The SVM is refitted on the selected features of the relief + tuning
  episodes. The ReliefF weights are not recomputed on 2,000 episodes (the paper computes them on
  1,000).
* **One class only.** If an action's training labels hold one class (or the relief episodes
  fewer than two of one class), no feature is relevant: the model predicts the training
  majority (``n_selected = 0``). ReliefF uses ``min(n_neighbors, smallest class - 1)``
  neighbours, which only matters for tiny data sets.

Models are stored without pickle: ``model.json`` (selection, thresholds, tuning curve),
``weights.npy`` (ReliefF weights, ``allow_pickle=False``) and one skops file per action.
"""

from __future__ import annotations

import json
import os
import time
from concurrent.futures import ThreadPoolExecutor
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _fs
from afford.exceptions import InvalidParameterError
from afford.features import FEATURES_PER_CELL, GRID_COLS, N_FEATURES
from afford.learn.relief import ReliefF

__all__ = [
    "K_GRID",
    "ActionModel",
    "ProtocolConfig",
    "Splits",
    "TraversabilityModel",
    "fit_action",
    "fit_traversability",
    "load",
    "split_episodes",
]

K_GRID: tuple[int, ...] = (5, 10, 20, 35, 60, 100, 150, 250, 400, 650, 1000, 1600)
"""Candidate feature counts (log-spaced); each gives one threshold candidate."""

MODEL_FORMAT = "afford.traversability_model"
MODEL_FORMAT_VERSION = 1

# The only types a model's skops files may hold (checked before loading), besides _DATA_TYPES.
_TRUSTED = [
    "sklearn.pipeline.Pipeline",
    "sklearn.preprocessing._data.StandardScaler",
    "sklearn.svm._classes.SVC",
    "sklearn.dummy.DummyClassifier",
    "numpy.ndarray",
    "numpy.dtype",
    "builtins.slice",
]

# The plain data a skops schema is built of: containers, JSON scalars, numpy scalars.
_DATA_TYPES = frozenset(
    f"{module}.{name}"
    for module, names in (
        ("builtins", ("dict", "list", "tuple", "str", "int", "float", "bool", "NoneType")),
        ("numpy", ("float64", "float32", "int64", "int32", "bool", "bool_")),
    )
    for name in names
)


def _skops_types(file: Path) -> set[str]:
    """Every type named anywhere in the schema of skops file ``file``.

    skops' own ``get_untrusted_types`` lists only what skops does not trust by default, and it
    trusts every scikit-learn estimator; the allow-list must see all of them.

    Raises
    ------
    afford.InvalidParameterError
        ``file`` is missing or not a skops archive.
    """
    import zipfile

    try:
        with zipfile.ZipFile(file) as archive:
            schema = json.loads(archive.read("schema.json"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as error:
        raise InvalidParameterError(f"estimator file {str(file)!r} is not a skops file: {error}") from None
    found: set[str] = set()
    stack: list[Any] = [schema]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            if "__module__" in node and "__class__" in node:
                found.add(f"{node['__module__']}.{node['__class__']}")
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)
    return found


@dataclass(frozen=True, kw_only=True)
class ProtocolConfig:
    """Parameters of the protocol (the defaults are the paper's where it gives them)."""

    n_neighbors: int = 10
    discrete_threshold: int = 10
    svm_c: float = 1.0
    k_grid: Sequence[int] = K_GRID
    standardize: bool = True
    one_se: bool = True
    threads: int | None = None

    def to_dict(self) -> dict[str, Any]:
        """The config as JSON-ready values.

        Returns
        -------
        dict
            Every field by name, ``k_grid`` as a list of ints (what report.json records).
        """
        d = asdict(self)
        d["k_grid"] = [int(k) for k in self.k_grid]
        return d


@dataclass(frozen=True)
class Splits:
    """Row indices of the three disjoint parts of a dataset."""

    relief: NDArray[np.intp]
    tuning: NDArray[np.intp]
    test: NDArray[np.intp]

    @property
    def train(self) -> NDArray[np.intp]:
        """relief + tuning: the final SVM's training rows."""
        return np.concatenate([self.relief, self.tuning])

    def episode_ranges(self, episode_ids: ArrayLike) -> dict[str, list[int]]:
        """The episode ids each part spans.

        Parameters
        ----------
        episode_ids : array_like of int, shape (n_rows,)
            The episode id of every row these splits index.

        Returns
        -------
        dict of str to [int, int]
            ``{"relief" | "tuning" | "test": [first id, last id + 1]}`` (``[0, 0]`` if empty).
        """
        ids = np.asarray(episode_ids)
        return {name: [int(ids[rows].min()), int(ids[rows].max()) + 1] if rows.size else [0, 0]
                for name, rows in (("relief", self.relief), ("tuning", self.tuning), ("test", self.test))}


def split_episodes(episode_ids: ArrayLike) -> Splits:
    """Splits rows by episode id into thirds: the lowest ``N // 3`` ids for ReliefF, the next
    ``N // 3`` for tuning, the rest for the test (3,000 episodes: 1,000 / 1,000 / 1,000).

    Parameters
    ----------
    episode_ids : array_like of int, shape (N,)
        The episode id of every row, in any order.

    Returns
    -------
    Splits
        Row indices (into ``episode_ids``) of the relief, tuning and test parts.

    Raises
    ------
    afford.InvalidParameterError
        Fewer than 6 episodes.
    """
    ids = np.asarray(episode_ids)
    order = np.argsort(ids, kind="stable")
    third = ids.size // 3
    if third < 2:
        raise InvalidParameterError(f"invalid dataset size = {ids.size}: need at least 6 episodes to split in thirds")
    return Splits(relief=order[:third], tuning=order[third : 2 * third], test=order[2 * third :])


def _make_svm(config: ProtocolConfig) -> Any:
    from sklearn.pipeline import Pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    steps: list[tuple[str, Any]] = []
    if config.standardize:
        steps.append(("scale", StandardScaler()))
    steps.append(("svm", SVC(kernel="linear", C=float(config.svm_c))))
    return Pipeline(steps)


def _constant(label: bool) -> Any:
    from sklearn.dummy import DummyClassifier

    return DummyClassifier(strategy="constant", constant=bool(label)).fit(np.zeros((2, 1)), [bool(label), not bool(label)])


def _threshold_for_top(weights: NDArray[np.float64], k: int) -> float:
    ordered = np.sort(weights)[::-1]
    if k >= ordered.size:
        return float(ordered[-1] - 1.0)
    return float((ordered[k - 1] + ordered[k]) / 2.0)


@dataclass
class ActionModel:
    """What was learned for one action: the relevant features and the SVM on them."""

    action: str
    selected: NDArray[np.intp]
    """Indices of the relevant features, ascending."""
    threshold: float
    """ReliefF weight threshold (features strictly above it are relevant)."""
    estimator: Any
    """A fitted sklearn classifier on ``features[:, selected]``."""
    tuning: list[dict[str, float]] = field(default_factory=list)
    """The tuning curve: ``{"k", "threshold", "tuning_accuracy"}`` per candidate."""
    constant: bool | None = None
    """The predicted label if the training labels held one class, else None."""

    @property
    def cells(self) -> list[tuple[int, int]]:
        """The distinct ``(row, col)`` grid cells holding relevant features, row-major."""
        flat = np.unique(self.selected // FEATURES_PER_CELL)
        return [(int(k // GRID_COLS), int(k % GRID_COLS)) for k in flat]

    def cell_positions(self) -> NDArray[np.intp]:
        """Where each selected feature sits in ``afford.features.traversability(image, cells=self.cells)``.

        Returns
        -------
        numpy.ndarray of intp, shape (n_selected,)
            Positions in the compact vector of :attr:`cells`' features, in :attr:`selected` order.
        """
        flat = np.unique(self.selected // FEATURES_PER_CELL)
        position = np.searchsorted(flat, self.selected // FEATURES_PER_CELL)
        return np.asarray(position * FEATURES_PER_CELL + self.selected % FEATURES_PER_CELL, dtype=np.intp)

    def predict(self, features: ArrayLike) -> NDArray[np.bool_]:
        """Predicted success from full 35,100-feature vectors.

        Parameters
        ----------
        features : array_like of float32, shape (n, 35100) or (35100,)
            :func:`afford.features.traversability` vectors.

        Returns
        -------
        numpy.ndarray of bool, shape (n,), or numpy.bool_ for one vector
            True where the action is predicted to succeed.

        Raises
        ------
        afford.InvalidParameterError
            The vectors are not 35,100 long.
        """
        x, single = _full_features(features)
        out = self._predict_selected(x[:, self.selected])
        return out[0] if single else out  # type: ignore[return-value]

    def decision_function(self, features: ArrayLike) -> NDArray[np.float64]:
        """The SVM's signed margin per row (positive: success predicted).

        Parameters
        ----------
        features : array_like of float32, shape (n, 35100) or (35100,)
            :func:`afford.features.traversability` vectors.

        Returns
        -------
        numpy.ndarray of float64, shape (n,), or numpy.float64 for one vector
            The margin; a constant model (its training labels held one class) gives +inf or
            -inf: it is certain by construction.

        Raises
        ------
        afford.InvalidParameterError
            The vectors are not 35,100 long.
        """
        x, single = _full_features(features)
        if self.constant is not None:
            out = np.full(x.shape[0], np.inf if self.constant else -np.inf)
        else:
            out = np.asarray(self.estimator.decision_function(x[:, self.selected]), dtype=np.float64)
        return out[0] if single else out  # type: ignore[return-value]

    def __repr__(self) -> str:
        what = f"constant {self.constant}" if self.constant is not None else type(self.estimator).__name__
        return f"ActionModel({self.action!r}, {self.selected.size} features in {len(self.cells)} cells, threshold {self.threshold:.4g}, {what})"

    def predict_cells(self, cell_features: ArrayLike) -> bool:
        """Predicted success from the features of :attr:`cells` only (one scan).

        Parameters
        ----------
        cell_features : array_like of float32, shape (len(cells) * 39,)
            ``afford.features.traversability(image, cells=self.cells)``.

        Returns
        -------
        bool
            Whether the action is predicted to succeed.

        Raises
        ------
        afford.InvalidParameterError
            The vector's size is not 39 per cell of :attr:`cells`.
        """
        x = np.asarray(cell_features, dtype=np.float32).reshape(-1)
        expected = len(self.cells) * FEATURES_PER_CELL
        if x.size != expected:
            raise InvalidParameterError(f"invalid cell features of size {x.size}: expected {expected} for {len(self.cells)} cells")
        return bool(self._predict_selected(x[self.cell_positions()][None, :])[0])

    def _predict_selected(self, x: NDArray[np.float32]) -> NDArray[np.bool_]:
        if self.constant is not None:
            return np.full(x.shape[0], self.constant, dtype=bool)
        return np.asarray(self.estimator.predict(x), dtype=bool)


def _full_features(features: ArrayLike) -> tuple[NDArray[np.float32], bool]:
    x = np.asarray(features, dtype=np.float32)
    single = x.ndim == 1
    x = np.atleast_2d(x)
    if x.shape[1] != N_FEATURES:
        raise InvalidParameterError(f"invalid features of shape {x.shape}: expected (n, {N_FEATURES})")
    return x, single


class TraversabilityModel:
    """One :class:`ActionModel` per action, with the ReliefF weights they were selected from.

    Parameters
    ----------
    actions : mapping of str to ActionModel
        The per-action models, in :data:`afford.sim.ACTIONS` order for a full model.
    weights : numpy.ndarray of float64, shape (n_actions, 35100)
        Each action's ReliefF weights, rows in ``actions`` order.
    meta : mapping, optional
        JSON-ready facts saved with the model (the protocol config).
    """

    def __init__(self, actions: Mapping[str, ActionModel], weights: NDArray[np.float64], meta: Mapping[str, Any] | None = None) -> None:
        self.actions: dict[str, ActionModel] = dict(actions)
        self.weights = np.asarray(weights, dtype=np.float64)
        """ReliefF weights, shape (n_actions, 35100), rows in :attr:`actions` order."""
        self.meta: dict[str, Any] = dict(meta or {})

    def __getitem__(self, action: str) -> ActionModel:
        return self.actions[action]

    def predict(self, features: ArrayLike) -> dict[str, NDArray[np.bool_]]:
        """Predicted success of every action from full feature vectors.

        Parameters
        ----------
        features : array_like of float32, shape (n, 35100) or (35100,)
            :func:`afford.features.traversability` vectors.

        Returns
        -------
        dict of str to numpy.ndarray of bool
            :meth:`ActionModel.predict` per action name.
        """
        return {name: model.predict(features) for name, model in self.actions.items()}

    def decision_function(self, features: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """Every action's signed margin (positive: success) from full feature vectors.

        Parameters
        ----------
        features : array_like of float32, shape (n, 35100) or (35100,)
            :func:`afford.features.traversability` vectors.

        Returns
        -------
        dict of str to numpy.ndarray of float64
            :meth:`ActionModel.decision_function` per action name.
        """
        return {name: model.decision_function(features) for name, model in self.actions.items()}

    def __repr__(self) -> str:
        sizes = [m.selected.size for m in self.actions.values()]
        span = f"{min(sizes)}-{max(sizes)}" if sizes and min(sizes) != max(sizes) else str(sizes[0] if sizes else 0)
        return f"TraversabilityModel({len(self.actions)} actions, {span} features each)"

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes ``path/model.json``, ``path/weights.npy`` and ``path/<action>.skops`` (no pickle).

        Each file is written to a temporary file and renamed, ``model.json`` (what
        :func:`load` opens first) last, so an interrupted save never leaves a torn file.

        Parameters
        ----------
        path : str or os.PathLike
            The model directory, created if missing; files in it are overwritten.

        Returns
        -------
        pathlib.Path
            ``path``, for :func:`load`.

        Raises
        ------
        afford.StorageError
            ``path`` cannot be created or written (names the path and the cause).
        """
        import skops.io as sio

        root = _fs.ensure_directory(path, parameter="path")
        entries = {}
        for name, model in self.actions.items():
            file = f"{name}.skops"
            if model.constant is None:
                estimator = model.estimator
                _fs.atomic_write_with(root / file, lambda f: sio.dump(estimator, f))
            entries[name] = {
                "selected": [int(i) for i in model.selected],
                "threshold": float(model.threshold),
                "cells": [list(c) for c in model.cells],
                "constant": model.constant,
                "estimator": file if model.constant is None else None,
                "tuning": model.tuning,
            }
        _fs.atomic_write_with(root / "weights.npy", lambda f: np.save(f, self.weights, allow_pickle=False))
        document = {
            "format": MODEL_FORMAT,
            "format_version": MODEL_FORMAT_VERSION,
            "n_features": N_FEATURES,
            "actions": entries,
            "meta": self.meta,
        }
        _fs.atomic_write_text(root / "model.json", json.dumps(document, indent=1) + "\n")
        return root


def load(path: str | os.PathLike[str]) -> Any:
    """Loads a model written by :meth:`TraversabilityModel.save` (no pickle: JSON, ``.npy``
    without objects and skops files restricted to the SVM pipeline's types) or by
    :meth:`afford.learn.OnlineTraversability.save` or :meth:`afford.learn.DominanceNN.save`
    (JSON and ``.npy``) or by :func:`afford.learn.bn.save_network` (XMLBIF + JSON), as
    ``model.json``'s ``format`` says.

    Parameters
    ----------
    path : str or os.PathLike
        The model directory, or a ``reproduce traversability`` output directory holding it in
        ``model/``.

    Returns
    -------
    TraversabilityModel, OnlineTraversability, DominanceNN or pgmpy DiscreteBayesianNetwork
        The saved model; its predictions equal the saved model's.

    Raises
    ------
    afford.InvalidParameterError
        Not a model directory, an estimator entry that is not a file name inside it, or a skops
        file that holds a type outside the SVM pipeline's (nothing of it is loaded).
    """
    import skops.io as sio

    root = Path(path)
    if not (root / "model.json").exists() and (root / "model" / "model.json").exists():
        root = root / "model"
    if not (root / "model.json").exists():
        raise InvalidParameterError(f"path = {str(path)!r} holds no model.json")
    document = json.loads((root / "model.json").read_text())
    from afford.learn import bn, dominance, online

    if document.get("format") == bn.MODEL_FORMAT:
        return bn._load(root, document)
    if document.get("format") == online.MODEL_FORMAT:
        return online._load(root, document)
    if document.get("format") == dominance.MODEL_FORMAT:
        return dominance._load(root, document)
    if document.get("format") != MODEL_FORMAT or document.get("format_version") != MODEL_FORMAT_VERSION:
        raise InvalidParameterError(f"{root / 'model.json'} is not a {MODEL_FORMAT} v{MODEL_FORMAT_VERSION} file")
    weights = np.load(root / "weights.npy", allow_pickle=False)
    actions = {}
    for name, entry in document["actions"].items():
        estimator = None
        if entry["estimator"] is not None:
            file_name = str(entry["estimator"])
            # A bare file name inside the model directory: model.json cannot point elsewhere.
            if Path(file_name).name != file_name or file_name in ("", ".", ".."):
                raise InvalidParameterError(
                    f"estimator = {file_name!r} of action {name!r} in {root / 'model.json'}: "
                    "expected a file name inside the model directory"
                )
            file = root / file_name
            allowed = _DATA_TYPES.union(_TRUSTED)
            types = _skops_types(file).union(sio.get_untrusted_types(file=file))
            untrusted = sorted(t for t in types if t not in allowed)
            if untrusted:
                raise InvalidParameterError(f"{file} holds types outside the model's allow-list: {untrusted}")
            estimator = sio.load(file, trusted=_TRUSTED)
        actions[name] = ActionModel(
            action=name,
            selected=np.asarray(entry["selected"], dtype=np.intp),
            threshold=float(entry["threshold"]),
            estimator=estimator,
            tuning=list(entry.get("tuning", [])),
            constant=entry.get("constant"),
        )
    return TraversabilityModel(actions, weights, document.get("meta", {}))


def fit_action(
    action: str,
    features: NDArray[np.float32],
    labels: NDArray[np.bool_],
    splits: Splits,
    config: ProtocolConfig = ProtocolConfig(),
    *,
    weights: NDArray[np.float64] | None = None,
    timings: dict[str, float] | None = None,
) -> tuple[ActionModel, NDArray[np.float64]]:
    """Runs the protocol for one action (labels: that action's column).

    Only ``splits.relief`` rows reach ReliefF, only ``splits.relief`` / ``splits.tuning`` rows
    reach the threshold choice and the SVMs; ``splits.test`` rows are never read here.

    Parameters
    ----------
    action : str
        The action's name (stored in the model).
    features : numpy.ndarray of float32, shape (n_rows, n_features)
        One row per episode (35,100 features for seed 000).
    labels : numpy.ndarray of bool, shape (n_rows,)
        This action's outcome per row.
    splits : Splits
        Which rows are relief, tuning and test (:func:`split_episodes`).
    config : ProtocolConfig, optional
        Neighbours, threshold grid, SVM C, scaling, the one-standard-error rule, threads.
    weights : numpy.ndarray of float64, shape (n_features,), optional
        Precomputed ReliefF weights of the relief rows (skips ReliefF).
    timings : dict, optional
        Adds the seconds spent under ``"relief"`` and ``"svm"``.

    Returns
    -------
    (ActionModel, numpy.ndarray of float64)
        The model (a constant one if the training labels hold one class) and the ReliefF
        weights, shape (n_features,).
    """
    timings = timings if timings is not None else {}
    y = np.asarray(labels, dtype=bool)
    train = splits.train
    n_features = features.shape[1]
    # ReliefF needs n_neighbors below the smallest class; tiny data sets (tests) get fewer.
    smallest = int(min(np.count_nonzero(y[splits.relief]), np.count_nonzero(~y[splits.relief])))
    if np.unique(y[train]).size < 2 or smallest < 2:
        label = bool(np.mean(y[train]) >= 0.5)
        w = np.zeros(n_features) if weights is None else weights
        return ActionModel(action=action, selected=np.zeros(0, dtype=np.intp), threshold=float("inf"), estimator=None, constant=label), w

    start = time.perf_counter()
    if weights is None:
        n_neighbors = min(config.n_neighbors, smallest - 1)
        relief = ReliefF(n_neighbors=n_neighbors, discrete_threshold=config.discrete_threshold, threads=config.threads)
        weights = relief.fit(features[splits.relief], y[splits.relief]).feature_importances_
    timings["relief"] = timings.get("relief", 0.0) + time.perf_counter() - start

    start = time.perf_counter()
    order = np.argsort(-weights, kind="stable")
    y_relief, y_tune = y[splits.relief], y[splits.tuning]

    def candidate(k: int) -> dict[str, float]:
        cols = np.sort(order[:k])
        # np.ix_ copies only the k columns of the rows, never whole 35,100-feature rows.
        svm = _make_svm(config).fit(features[np.ix_(splits.relief, cols)], y_relief)
        accuracy = float(np.mean(svm.predict(features[np.ix_(splits.tuning, cols)]) == y_tune))
        return {"k": k, "threshold": _threshold_for_top(weights, k), "tuning_accuracy": accuracy}

    # LibSVM releases the GIL: the candidates train side by side (results in grid order).
    grid = sorted({min(int(k), n_features) for k in config.k_grid}, reverse=True)
    with ThreadPoolExecutor(max_workers=config.threads or os.cpu_count() or 1) as pool:
        curve = sorted(pool.map(candidate, grid), key=lambda c: c["k"])
    best_accuracy = max(c["tuning_accuracy"] for c in curve)
    slack = 0.5 / max(1, y_tune.size)
    if config.one_se:
        slack = max(slack, float(np.sqrt(best_accuracy * (1.0 - best_accuracy) / max(1, y_tune.size))))
    best = min((c for c in curve if c["tuning_accuracy"] >= best_accuracy - slack), key=lambda c: c["k"])
    # The top k by weight (stable order): the same as weight > threshold unless weights tie there.
    selected = np.sort(order[: int(best["k"])]).astype(np.intp)
    final = _make_svm(config).fit(features[np.ix_(train, selected)], y[train])
    timings["svm"] = timings.get("svm", 0.0) + time.perf_counter() - start
    return ActionModel(action=action, selected=selected, threshold=float(best["threshold"]), estimator=final, tuning=curve), weights


def fit_traversability(
    features: NDArray[np.float32],
    labels: NDArray[np.bool_],
    splits: Splits,
    actions: Sequence[str],
    config: ProtocolConfig = ProtocolConfig(),
    *,
    progress: bool = True,
    timings: dict[str, float] | None = None,
    on_action: Callable[[str], None] | None = None,
) -> TraversabilityModel:
    """:func:`fit_action` for every action (columns of ``labels`` in ``actions`` order).

    Parameters
    ----------
    features : numpy.ndarray of float32, shape (n_rows, n_features)
        One row per episode.
    labels : numpy.ndarray of bool, shape (n_rows, len(actions))
        Each action's outcome per row.
    splits : Splits
        Which rows are relief, tuning and test (:func:`split_episodes`).
    actions : sequence of str
        The action names, in ``labels``' column order.
    config : ProtocolConfig, optional
        As for :func:`fit_action`; saved in the model's ``meta``.
    progress : bool, default True
        Show a progress bar over the actions.
    timings : dict, optional
        Adds the seconds spent under ``"relief"`` and ``"svm"``.
    on_action : callable, optional
        Called with each action's name before it is fitted.

    Returns
    -------
    TraversabilityModel
        The per-action models and their ReliefF weights, shape (len(actions), n_features).
    """
    from tqdm import tqdm

    models = {}
    weights = np.zeros((len(actions), features.shape[1]))
    for a, action in enumerate(tqdm(actions, desc="learn", unit="action", disable=not progress)):
        if on_action is not None:
            on_action(action)
        models[action], weights[a] = fit_action(action, features, labels[:, a], splits, config, timings=timings)
    return TraversabilityModel(models, weights, {"config": config.to_dict()})


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
