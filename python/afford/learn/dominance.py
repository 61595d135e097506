"""Seed 002's recogniser: dominance-weighted normalisation and the L1 nearest neighbour
(the thesis, section 4.2, eqs. 4.1-4.7).

Fitting stacks the training descriptors into ``F`` (one row per view) and, with
``normalize=True``:

* divides each column by its maximum ``m(j) = max_i F(i, j)`` (eqs. 4.1, 4.2);
* weighs each column by its dominance ``w(j) = (1 / mu_j) log2(sigma_j / mu_j + 2)``, with
  ``mu_j`` and ``sigma_j`` the mean and the (population) standard deviation of the normalised
  column over all training views (eqs. 4.3, 4.4), and stores ``F_hat = F_bar * w`` (eq. 4.5).

A query ``g`` becomes ``g_hat = g * w / m`` (eq. 4.6) and takes the label of the training row at
the smallest L1 distance ``d(i) = sum_j |g_hat(j) - F_hat(i, j)|`` (eq. 4.7); ties go to the
first such row. ``normalize=False`` is the plain L1 nearest neighbour on the raw descriptors
(the "without normalization" rows of Table 4.1).

Where the thesis is silent:

* a column that is zero in every training view carries no information: its scale is 0 (it
  drops out of every distance) instead of a division by zero;
* the thesis's features are non-negative (histograms, GLCM properties) except GLCM correlation
  (in [-1, 1]); for columns with negative values the maximum and the mean are taken of the
  absolute values, which is eqs. 4.2 and 4.4 exactly wherever a column is non-negative.

Persistence is pickle-free like afford's other models: :meth:`DominanceNN.save` writes
``model.json`` and ``.npy`` files, :func:`afford.learn.load` reads them back.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.distance import cdist
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from afford import _validate
from afford.exceptions import InvalidParameterError

__all__ = ["MODEL_FORMAT", "DominanceNN", "dominance_scale"]

MODEL_FORMAT = "afford.dominance_nn"
"""``format`` of a :meth:`DominanceNN.save` directory's ``model.json``."""
MODEL_FORMAT_VERSION = 1

_CHUNK_ROWS = 2048
"""Queries per block of the distance matrix (bounds its memory at 2048 x n_train doubles)."""


def dominance_scale(F: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The column maxima ``m`` (eq. 4.2) and dominance weights ``w`` (eqs. 4.3, 4.4) of the
    training matrix ``F`` (views x features); see the module docstring for zero and negative
    columns.

    Returns
    -------
    m, w : ndarray of float64, shape (n_features,)
        A query ``g`` is normalised as ``g * w / m`` (eq. 4.6; 0 where ``m`` is 0).
    """
    F = np.asarray(F, dtype=np.float64)
    m = np.abs(F).max(axis=0)
    safe_m = np.where(m > 0, m, 1.0)
    F_bar = F / safe_m
    mu = np.abs(F_bar).mean(axis=0)
    sigma = F_bar.std(axis=0)
    safe_mu = np.where(mu > 0, mu, 1.0)
    w = np.where(mu > 0, np.log2(sigma / safe_mu + 2.0) / safe_mu, 0.0)
    return m, w


class DominanceNN(ClassifierMixin, BaseEstimator):  # type: ignore[misc]
    """L1 nearest neighbour over dominance-normalised descriptors (seed 002, eqs. 4.1-4.7).

    Parameters
    ----------
    normalize : bool, default True
        Column-maximum and dominance normalisation (eqs. 4.1-4.6); False: plain L1 on the raw
        descriptors.

    Attributes
    ----------
    classes_ : ndarray
        The labels seen in :meth:`fit`, sorted.
    column_max_ : ndarray of float64, shape (n_features,)
        ``m`` (eq. 4.2); ones without normalisation.
    weights_ : ndarray of float64, shape (n_features,)
        ``w`` (eq. 4.3); ones without normalisation.
    scale_ : ndarray of float64, shape (n_features,)
        ``w / m``, applied to every query (eq. 4.6; 0 for all-zero columns).
    train_ : ndarray of float64, shape (n_train, n_features)
        ``F_hat`` (eq. 4.5), the matrix queries are matched against.
    train_labels_ : ndarray of int64, shape (n_train,)
        Each training row's index into ``classes_``.
    n_features_in_ : int

    Examples
    --------
    >>> from afford.learn import DominanceNN
    >>> X = [[1.0, 0.0, 5.0], [0.9, 0.1, 1.0], [0.0, 1.0, 5.0], [0.1, 0.9, 1.0]]
    >>> model = DominanceNN().fit(X, ["can", "can", "cup", "cup"])
    >>> model.predict([[0.8, 0.2, 4.0]]).tolist()
    ['can']
    """

    def __init__(self, normalize: bool = True) -> None:
        self.normalize = normalize

    def fit(self, X: ArrayLike, y: ArrayLike) -> DominanceNN:
        """Stores the (normalised) training matrix.

        Parameters
        ----------
        X : array_like, shape (n_views, n_features)
            Descriptors, finite.
        y : array_like, shape (n_views,)
            Labels (instance or category names, or ints).
        """
        normalize = _validate.boolean("normalize", self.normalize)
        checked_X, checked_y = validate_data(self, X, y, dtype=np.float64, ensure_min_samples=1, reset=True)
        F: NDArray[np.float64] = np.asarray(checked_X, dtype=np.float64)
        check_classification_targets(checked_y)
        self.classes_, labels = np.unique(checked_y, return_inverse=True)
        if normalize:
            m, w = dominance_scale(F)
            self.column_max_, self.weights_ = m, w
            self.scale_ = _query_scale(m, w)
        else:
            ones = np.ones(F.shape[1])
            self.column_max_, self.weights_, self.scale_ = ones, ones.copy(), ones.copy()
        self.train_ = np.ascontiguousarray(F * self.scale_)
        self.train_labels_ = labels.astype(np.int64)
        return self

    def _queries(self, X: ArrayLike) -> NDArray[np.float64]:
        check_is_fitted(self, "train_")
        checked = np.asarray(validate_data(self, X, dtype=np.float64, reset=False), dtype=np.float64)
        return np.ascontiguousarray(checked * self.scale_)

    def kneighbors(
        self, X: ArrayLike, n_neighbors: int = 1, return_distance: bool = True
    ) -> tuple[NDArray[np.float64], NDArray[np.int64]] | NDArray[np.int64]:
        """The ``n_neighbors`` training rows nearest each query in L1 (eq. 4.7), nearest first
        (ties: the lower row first), as scikit-learn's ``KNeighborsMixin.kneighbors``.

        Returns
        -------
        distances : ndarray of float64, shape (n_queries, n_neighbors)
            Only when ``return_distance``.
        indices : ndarray of int64, shape (n_queries, n_neighbors)
            Rows of ``train_``.
        """
        queries = self._queries(X)
        n_train = self.train_.shape[0]
        k = _validate.integer("n_neighbors", n_neighbors, minimum=1)
        if k > n_train:
            raise InvalidParameterError(f"invalid n_neighbors = {k}: must be at most the {n_train} training views")
        distances = np.empty((len(queries), k))
        indices = np.empty((len(queries), k), dtype=np.int64)
        for start in range(0, len(queries), _CHUNK_ROWS):
            block = cdist(queries[start:start + _CHUNK_ROWS], self.train_, metric="cityblock")
            # A stable sort keeps the lower row first among equal distances.
            order = np.argsort(block, axis=1, kind="stable")[:, :k]
            indices[start:start + len(block)] = order
            distances[start:start + len(block)] = np.take_along_axis(block, order, axis=1)
        return (distances, indices) if return_distance else indices

    def predict(self, X: ArrayLike) -> NDArray[Any]:
        """The label of each query's nearest training view (eq. 4.7)."""
        queries = self._queries(X)
        nearest = np.empty(len(queries), dtype=np.int64)
        for start in range(0, len(queries), _CHUNK_ROWS):
            # argmin returns the first minimum: ties go to the lower row, as in kneighbors.
            nearest[start:start + _CHUNK_ROWS] = cdist(queries[start:start + _CHUNK_ROWS], self.train_,
                                                       metric="cityblock").argmin(axis=1)
        return self.classes_[self.train_labels_[nearest]]  # type: ignore[no-any-return]

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the model, pickle-free, into the directory ``path`` (created if needed):
        ``model.json`` (format, parameters, labels) and ``train.npy``, ``train_labels.npy``,
        ``column_max.npy``, ``weights.npy``; read it back with :func:`afford.learn.load`.

        Raises
        ------
        afford.InvalidParameterError
            Labels that JSON cannot hold exactly (only str, int and bool labels are saved).
        """
        check_is_fitted(self, "train_")
        classes = self.classes_.tolist()
        if not all(isinstance(c, (str, int, bool)) for c in classes):
            raise InvalidParameterError(f"invalid classes_ = {self.classes_!r}: only str, int or bool labels can be saved")
        root = Path(path)
        root.mkdir(parents=True, exist_ok=True)
        from afford import _fs

        for name in ("train", "train_labels", "column_max", "weights"):
            _fs.atomic_write(root / f"{name}.npy", _npy(getattr(self, f"{name}_")))
        document = {
            "format": MODEL_FORMAT,
            "format_version": MODEL_FORMAT_VERSION,
            "params": self.get_params(),
            "classes": classes,
            "n_features_in": int(self.n_features_in_),
        }
        _fs.atomic_write_text(root / "model.json", json.dumps(document, indent=1) + "\n")
        return root

    def __reduce__(self) -> Any:
        raise TypeError("DominanceNN is not pickled (a user may load it): use save(path) and afford.learn.load(path)")


def _query_scale(m: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
    """``w / m`` of eq. 4.6, 0 for all-zero columns."""
    return np.where(m > 0, w / np.where(m > 0, m, 1.0), 0.0)


def _npy(array: NDArray[Any]) -> bytes:
    import io

    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(array), allow_pickle=False)
    return buffer.getvalue()


def _load(root: Path, document: dict[str, Any]) -> DominanceNN:
    """Rebuilds a saved model (called by :func:`afford.learn.load` for ``MODEL_FORMAT``)."""
    if document.get("format_version") != MODEL_FORMAT_VERSION:
        raise InvalidParameterError(f"{root / 'model.json'} is not a {MODEL_FORMAT} v{MODEL_FORMAT_VERSION} file")
    model = DominanceNN(**document["params"])
    arrays = {name: np.load(root / f"{name}.npy", allow_pickle=False)
              for name in ("train", "train_labels", "column_max", "weights")}
    n_features = int(document["n_features_in"])
    train, labels = arrays["train"], arrays["train_labels"]
    classes = np.asarray(document["classes"])
    if (train.ndim != 2 or train.shape[1] != n_features or train.dtype != np.float64 or labels.shape != (len(train),)
            or labels.dtype != np.int64 or (len(labels) and not 0 <= labels.min() <= labels.max() < len(classes))):
        raise InvalidParameterError(f"{root}: train.npy / train_labels.npy do not match model.json")
    model.classes_ = classes
    model.train_, model.train_labels_ = train, labels
    model.column_max_, model.weights_ = arrays["column_max"], arrays["weights"]
    model.scale_ = _query_scale(model.column_max_, model.weights_) if model.normalize else np.ones(n_features)
    model.n_features_in_ = n_features
    return model


def __dir__() -> list[str]:
    return sorted(__all__)
