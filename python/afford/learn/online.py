"""The on-line traversability classifier of seed 003 (Kim et al., sections III-D and III-E).

A scikit-learn style wrapper of the Rust kernel ``afford_core::cluster`` (Algorithm 1, the
weighted chi-square distance, equations 1 and 2). Reading of the paper, in short (the Rust module
documentation gives it line by line):

* **Features** are the 13-D patch vectors of :func:`afford.features.patches`: 5 height bins
  (columns 0..5) then 8 Laws-texture bins (columns 5..13), each summing to 1.
* **Distance** ``D(f, c) = w * chi2(texture) + (1 - w) * chi2(height)`` with
  ``chi2(a, b) = sum (a_j - b_j)^2 / (2 (a_j + b_j))``: the weight ``w`` (0.7) goes to the eight
  appearance bins, as the paper's sum over eight terms and its sentence ("the appearance features
  have more discriminative characteristics") say. ``D`` is in ``[0, 1]``.
* **Algorithm 1** per feature, in row order: no cluster -> new centre (step 1); nearest centre
  (over both labels) within ``r`` and the same label -> running-mean update (step 3); within
  ``r`` and the other label -> its count drops by one, and the cluster goes at zero (step 4);
  farther than ``r`` -> new centre (step 5), unless the count has reached ``max_clusters``:
  then ``r`` doubles until the feature is within ``r`` (step 2), so memory never exceeds the cap.
* **Prediction** (equation 2): with ``d_T``, ``d_NT`` the distances to the nearest traversable
  and non-traversable centres, a feature is *unknown* (-1) when both exceed the unknown radius
  (``unknown_radius``, default: the current ``r``), else traversable (1) iff
  ``d_NT >= ratio_threshold * d_T``, else non-traversable (0).
  :meth:`~OnlineTraversability.decision_function` is ``(d_NT - d_T) / (d_NT + d_T)`` in
  ``[-1, 1]``, a monotone function of the ratio: use it for ROC curves.
* **Cells** (equation 1): ``H(g) = 1`` iff the fraction of a cell's known features predicted
  traversable is ``>= vote_threshold``; unknown features abstain, and a cell with no known
  feature is unknown (-1).

Persistence is pickle-free, in the format family of seed 000's models:
:meth:`OnlineTraversability.save` writes ``model.json`` (format, parameters, the current radius,
the number of features seen) and ``centers.npy`` / ``traversable.npy`` / ``counts.npy``
(``allow_pickle=False``); :func:`afford.learn.load` reads it back. The clusterer's state is
exported from and restored into the Rust kernel exactly (float32 centres, the float32 radius), so
a loaded model predicts bit-identically and continues ``partial_fit`` identically. Pickling is
refused.
"""

from __future__ import annotations

import copy
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted, validate_data

from afford import _core, _validate
from afford.exceptions import DTypeError, InvalidParameterError, ShapeError

__all__ = ["MODEL_FORMAT", "N_FEATURES", "NON_TRAVERSABLE", "TRAVERSABLE", "UNKNOWN", "OnlineTraversability"]

MODEL_FORMAT = "afford.online_traversability"
"""``format`` of an :meth:`OnlineTraversability.save` directory's ``model.json``."""
MODEL_FORMAT_VERSION = 1

N_FEATURES: int = _core.N_PATCH_DIMS
"""Columns of a feature matrix: 5 height bins, then 8 texture bins."""
TRAVERSABLE = 1
"""Prediction code: traversable (``h(f) = 1``)."""
NON_TRAVERSABLE = 0
"""Prediction code: non-traversable (``h(f) = 0``)."""
UNKNOWN = -1
"""Prediction code: far from every cluster (or a cell without a known feature)."""

_DEFAULTS: dict[str, Any] = dict(_core.CLUSTER_DEFAULTS)
"""Algorithm 1's defaults, from their one home: afford-core's ``ClusterConfig::default()``."""


def _labels(y: ArrayLike, n: int) -> NDArray[np.bool_]:
    array = np.asarray(y)
    if array.ndim != 1 or array.shape[0] != n:
        raise ShapeError(f"y has shape {array.shape}, expected ({n},) to match X")
    if array.dtype == np.bool_:
        return np.ascontiguousarray(array)
    if array.dtype.kind not in "iuf":
        raise DTypeError(f"y must hold 0/1 or bool labels, got dtype {array.dtype}")
    bad = ~np.isin(array, (0, 1))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InvalidParameterError(f"invalid y[{i}] = {array[i]!r}: must be 0 (non-traversable) or 1 (traversable)")
    return np.ascontiguousarray(array == 1)


class OnlineTraversability(BaseEstimator):  # type: ignore[misc]
    """On-line chi-square clusterer and majority-vote cell classifier (seed 003, Algorithm 1).

    Parameters
    ----------
    radius : float, default 0.05
        Initial cluster radius ``r`` (the paper's 0.05); doubles whenever a feature would
        otherwise add a cluster beyond ``max_clusters``.
    max_clusters : int, default 1000
        Cap on the number of clusters of both labels together (finite memory).
    weight : float, default 0.7
        ``w`` of the distance: the weight of the 8 texture bins; the 5 height bins get ``1 - w``.
    ratio_threshold : float, default 1.0
        ``theta'`` of equation 2: traversable iff ``d_NT / d_T >= ratio_threshold``.
    vote_threshold : float, default 0.5
        ``theta`` of equation 1: a cell is traversable iff at least this fraction of its known
        features is.
    unknown_radius : float, optional
        A feature farther than this from every cluster is unknown; default: the current radius.
    threads : int, optional
        Predict on a rayon pool of exactly this many threads (training is sequential).

    Attributes
    ----------
    cluster_centers_ : ndarray of float32, shape (n_clusters, 13)
    cluster_traversable_ : ndarray of bool, shape (n_clusters,)
    cluster_counts_ : ndarray of uint32, shape (n_clusters,)
    radius_ : float
        The current radius (``radius`` times a power of two).
    n_clusters_ : int
    n_seen_ : int
        Features given to :meth:`partial_fit` so far.
    classes_ : ndarray
        ``[0, 1]``.
    n_features_in_ : int
        13.

    Examples
    --------
    >>> import numpy as np
    >>> from afford.learn import OnlineTraversability
    >>> ground = np.r_[[1, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 0, 0]]
    >>> trunk = np.r_[[0, 0, 0, 0, 1], [0, 0, 0, 1, 0, 0, 0, 0]]
    >>> model = OnlineTraversability().partial_fit([ground, trunk], [1, 0])
    >>> model.predict([ground, trunk, np.r_[[0.5, 0.5, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0, 1]]]).tolist()
    [1, 0, -1]
    >>> model.predict_cells([ground, ground, trunk], cells=[0, 0, 2], n_cells=4).tolist()
    [1, -1, 0, -1]
    """

    def __init__(
        self,
        radius: float = _DEFAULTS["radius"],
        max_clusters: int = _DEFAULTS["max_clusters"],
        weight: float = _DEFAULTS["weight"],
        ratio_threshold: float = _DEFAULTS["ratio_threshold"],
        vote_threshold: float = _DEFAULTS["vote_threshold"],
        unknown_radius: float | None = _DEFAULTS["unknown_radius"],
        threads: int | None = None,
    ) -> None:
        self.radius = radius
        self.max_clusters = max_clusters
        self.weight = weight
        self.ratio_threshold = ratio_threshold
        self.vote_threshold = vote_threshold
        self.unknown_radius = unknown_radius
        self.threads = threads

    def _config(self) -> dict[str, Any]:
        def real(name: str) -> float:
            value = getattr(self, name)
            return _validate.real(name, value)

        return {
            "radius": real("radius"),
            "max_clusters": _validate.integer("max_clusters", self.max_clusters, minimum=1),
            "weight": real("weight"),
            "ratio_threshold": real("ratio_threshold"),
            "vote_threshold": real("vote_threshold"),
            "unknown_radius": None if self.unknown_radius is None else real("unknown_radius"),
        }

    def _X(self, X: ArrayLike, *, reset: bool) -> NDArray[np.float32]:
        # NaN and negative values are checked by the core, which names the row and column.
        array = validate_data(self, X, dtype=np.float32, ensure_all_finite=False, reset=reset, ensure_min_samples=0)
        if array.shape[1] != N_FEATURES:
            raise ShapeError(f"X has shape {array.shape}, expected (n, {N_FEATURES}): 5 height bins then 8 texture bins")
        return np.ascontiguousarray(array, dtype=np.float32)

    def partial_fit(self, X: ArrayLike, y: ArrayLike) -> OnlineTraversability:
        """Algorithm 1 over the rows of ``X`` in order, with labels ``y`` (1 or True: traversable,
        0 or False: non-traversable). The first call starts an empty model. On an error the model
        is unchanged.

        Raises
        ------
        afford.InvalidParameterError
            NaN, infinite or negative features (naming ``X[i, j]``), labels other than 0/1, bad
            parameters.
        afford.ShapeError
            ``X`` not ``(n, 13)`` or ``y`` not ``(n,)``.
        """
        first = not hasattr(self, "_model")
        if first:
            model = _core.OnlineClusterer(**self._config())
        x = self._X(X, reset=first)
        labels = _labels(y, x.shape[0])
        if first:
            self._model = model
            self.classes_ = np.array([NON_TRAVERSABLE, TRAVERSABLE])
        self._model.partial_fit(x, labels)
        return self

    def fit(self, X: ArrayLike, y: ArrayLike) -> OnlineTraversability:
        """Forgets everything, then :meth:`partial_fit`."""
        if hasattr(self, "_model"):
            del self._model
        return self.partial_fit(X, y)

    def _predict_all(self, X: ArrayLike) -> tuple[NDArray[np.int8], NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
        check_is_fitted(self, "_model")
        labels, scores, d_t, d_nt = self._model.predict(self._X(X, reset=False), threads=_validate.threads(self.threads))
        return labels, scores, d_t, d_nt

    def predict(self, X: ArrayLike) -> NDArray[np.int8]:
        """Per row: 1 traversable, 0 non-traversable, -1 unknown (equation 2)."""
        return self._predict_all(X)[0]

    def decision_function(self, X: ArrayLike) -> NDArray[np.float64]:
        """Per row ``(d_NT - d_T) / (d_NT + d_T)`` in ``[-1, 1]``: higher is more traversable
        (+1: only traversable clusters exist; -1: only non-traversable ones; 0: no cluster)."""
        return self._predict_all(X)[1].astype(np.float64)

    def distances(self, X: ArrayLike) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        """``(d_T, d_NT)``: per row, the distance to the nearest traversable and non-traversable
        centre (``inf`` when there is none)."""
        _, _, d_t, d_nt = self._predict_all(X)
        return d_t, d_nt

    def cell_votes(self, X: ArrayLike, cells: ArrayLike, n_cells: int | None = None) -> dict[str, NDArray[Any]]:
        """Equation 1 with its counts: ``label`` (int8, 1 / 0 / -1), ``n_traversable``,
        ``n_known`` and ``n_features`` (uint32), each of shape ``(n_cells,)``.

        ``cells[i]`` is the local-map cell of row ``i`` (a flat index ``< n_cells``; negative: the
        row is outside the map and ignored). ``n_cells`` defaults to ``max(cells) + 1``.
        """
        check_is_fitted(self, "_model")
        x = self._X(X, reset=False)
        ids = np.asarray(cells)
        if ids.ndim != 1 or ids.shape[0] != x.shape[0]:
            raise ShapeError(f"cells has shape {ids.shape}, expected ({x.shape[0]},) to match X")
        if ids.size and ids.dtype.kind not in "iu":
            raise DTypeError(f"cells must hold integer cell ids, got dtype {ids.dtype}")
        ids = np.ascontiguousarray(ids, dtype=np.int64)
        if n_cells is None:
            n_cells = int(ids.max()) + 1 if ids.size and ids.max() >= 0 else 0
        n = _validate.integer("n_cells", n_cells)
        label, n_t, n_known, n_features = self._model.classify_cells(x, ids, n, threads=_validate.threads(self.threads))
        return {"label": label, "n_traversable": n_t, "n_known": n_known, "n_features": n_features}

    def predict_cells(self, X: ArrayLike, cells: ArrayLike, n_cells: int | None = None) -> NDArray[np.int8]:
        """``H(g)`` of equation 1 per cell ``0..n_cells``: 1 traversable, 0 non-traversable,
        -1 unknown (no known feature in the cell). See :meth:`cell_votes`."""
        return self.cell_votes(X, cells, n_cells)["label"]

    @property
    def cluster_centers_(self) -> NDArray[np.float32]:
        check_is_fitted(self, "_model")
        centers: NDArray[np.float32] = self._model.centers
        return centers

    @property
    def cluster_traversable_(self) -> NDArray[np.bool_]:
        check_is_fitted(self, "_model")
        traversable: NDArray[np.bool_] = self._model.traversable
        return traversable

    @property
    def cluster_counts_(self) -> NDArray[np.uint32]:
        check_is_fitted(self, "_model")
        counts: NDArray[np.uint32] = self._model.counts
        return counts

    @property
    def radius_(self) -> float:
        check_is_fitted(self, "_model")
        return float(self._model.current_radius)

    @property
    def n_clusters_(self) -> int:
        check_is_fitted(self, "_model")
        return int(self._model.n_clusters)

    @property
    def n_seen_(self) -> int:
        check_is_fitted(self, "_model")
        return int(self._model.n_seen)

    def __sklearn_is_fitted__(self) -> bool:
        return hasattr(self, "_model")

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the model, pickle-free, into the directory ``path`` (created if needed).

        Parameters
        ----------
        path : str or path-like
            Directory to write ``model.json``, ``centers.npy``, ``traversable.npy`` and
            ``counts.npy`` into; read it back with :func:`afford.learn.load`.

        Returns
        -------
        pathlib.Path
            The directory.
        """
        check_is_fitted(self, "_model")
        root = Path(path)
        root.mkdir(parents=True, exist_ok=True)
        np.save(root / "centers.npy", np.asarray(self._model.centers, dtype=np.float32), allow_pickle=False)
        np.save(root / "traversable.npy", np.asarray(self._model.traversable, dtype=np.bool_), allow_pickle=False)
        np.save(root / "counts.npy", np.asarray(self._model.counts, dtype=np.uint32), allow_pickle=False)
        document = {
            "format": MODEL_FORMAT,
            "format_version": MODEL_FORMAT_VERSION,
            "params": self.get_params(),
            # The float32 radius as a float64 holds it exactly; JSON round-trips float64 exactly.
            "current_radius": float(self._model.current_radius),
            "n_seen": int(self._model.n_seen),
            "n_features_in": int(self.n_features_in_),
        }
        (root / "model.json").write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
        return root

    def __reduce__(self) -> Any:
        raise TypeError(
            "OnlineTraversability is not pickled (a user may load it): use save(path) and afford.learn.load(path)"
        )

    def __deepcopy__(self, memo: dict[int, Any]) -> OnlineTraversability:
        # In-process copies stay possible: the clusterer's exact state goes through Rust.
        other = OnlineTraversability(**copy.deepcopy(self.get_params(), memo))
        other.__dict__.update(copy.deepcopy({k: v for k, v in self.__dict__.items() if k != "_model"}, memo))
        if hasattr(self, "_model"):
            other._model = _restore(self._model.centers, self._model.traversable, self._model.counts,
                                    float(self._model.current_radius), int(self._model.n_seen), other._config())
        return other


def _restore(centers: Any, traversable: Any, counts: Any, current_radius: float, n_seen: int,
             config: dict[str, Any]) -> Any:
    return _core.OnlineClusterer.from_state(
        np.ascontiguousarray(np.asarray(centers, dtype=np.float32).reshape(-1, N_FEATURES)),
        np.ascontiguousarray(traversable, dtype=np.bool_),
        np.ascontiguousarray(counts, dtype=np.uint32),
        current_radius=current_radius,
        n_seen=n_seen,
        **config,
    )


def _load(root: Path, document: dict[str, Any]) -> OnlineTraversability:
    """Rebuilds a saved model (called by :func:`afford.learn.load` for ``MODEL_FORMAT``)."""
    if document.get("format_version") != MODEL_FORMAT_VERSION:
        raise InvalidParameterError(f"{root / 'model.json'} is not a {MODEL_FORMAT} v{MODEL_FORMAT_VERSION} file")
    params = dict(document["params"])
    model = OnlineTraversability(**params)
    centers = np.load(root / "centers.npy", allow_pickle=False)
    traversable = np.load(root / "traversable.npy", allow_pickle=False)
    counts = np.load(root / "counts.npy", allow_pickle=False)
    if centers.dtype != np.float32 or traversable.dtype != np.bool_ or counts.dtype != np.uint32:
        raise InvalidParameterError(f"{root}: centers / traversable / counts have dtypes {centers.dtype}, "
                                    f"{traversable.dtype}, {counts.dtype}; expected float32, bool, uint32")
    model._model = _restore(centers, traversable, counts, float(document["current_radius"]),
                            int(document["n_seen"]), model._config())
    model.classes_ = np.array([NON_TRAVERSABLE, TRAVERSABLE])
    model.n_features_in_ = int(document["n_features_in"])
    return model


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
