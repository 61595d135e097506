"""ReliefF feature weighting (Kononenko 1994) as a scikit-learn feature selector.

The weights come from the Rust kernel ``afford_core::relief::relieff`` (rayon over samples, GIL
released), which reproduces skrebate's ``ReliefF``: the same neighbours (``n_neighbors``
nearest hits and misses under skrebate's mixed distance), the same per-feature differences and
the same normalisation, so the weights equal skrebate's within 1e-6.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.feature_selection import SelectorMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from afford import _core, _validate
from afford.exceptions import InvalidParameterError

__all__ = ["ReliefF"]


class ReliefF(SelectorMixin, BaseEstimator):  # type: ignore[misc]
    """ReliefF feature weights and selection by weight.

    Parameters
    ----------
    n_neighbors : int, default 10
        Nearest hits and nearest misses per sample (skrebate's ``n_neighbors``). Must be smaller
        than the number of samples.
    discrete_threshold : int, default 10
        A feature with at most this many distinct values in ``X`` is discrete (its difference is
        0 or 1); the others are continuous (difference scaled by the feature's range).
        skrebate's ``categorical_threshold`` (``discrete_threshold`` in skrebate < 0.7).
    n_features_to_select : int, default 10
        :meth:`transform` keeps this many features of highest weight (capped at the number of
        features), unless ``threshold`` is set.
    threshold : float, optional
        If set, :meth:`transform` keeps the features whose weight is strictly above it.
    threads : int, optional
        Compute on a rayon pool of exactly this many threads (default: all cores).

    Attributes
    ----------
    feature_importances_ : ndarray of float64, shape (n_features,)
        The ReliefF weights, in ``[-1, 1]``; higher is more relevant.
    n_features_in_ : int
    classes_ : ndarray
        The class labels seen in ``fit``.

    Examples
    --------
    >>> import numpy as np
    >>> from afford.learn import ReliefF
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(80, 5)); y = (X[:, 2] > 0).astype(int)
    >>> int(np.argmax(ReliefF(n_neighbors=5).fit(X, y).feature_importances_))
    2
    """

    def __init__(
        self,
        n_neighbors: int = 10,
        discrete_threshold: int = 10,
        n_features_to_select: int = 10,
        threshold: float | None = None,
        threads: int | None = None,
    ) -> None:
        self.n_neighbors = n_neighbors
        self.discrete_threshold = discrete_threshold
        self.n_features_to_select = n_features_to_select
        self.threshold = threshold
        self.threads = threads

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        return tags

    def fit(self, X: ArrayLike, y: ArrayLike) -> ReliefF:
        """Computes :attr:`feature_importances_`.

        Parameters
        ----------
        X : array_like of float, shape (n_samples, n_features)
            Finite values (computed in float32).
        y : array_like, shape (n_samples,)
            Class labels, at least two classes.

        Returns
        -------
        ReliefF
            ``self``, fitted.

        Raises
        ------
        ValueError
            NaN or infinite values, a single class, fewer than two samples, or
            ``n_neighbors >= n_samples``; bad parameter values (afford.InvalidParameterError).
        afford.InvalidTypeError
            A parameter that is not an int.
        """
        X, y = validate_data(self, X, y, dtype=np.float32, ensure_min_samples=2, y_numeric=False)
        X = np.asarray(X)
        check_classification_targets(y)
        for name in ("n_neighbors", "discrete_threshold", "n_features_to_select"):
            _validate.integer(name, getattr(self, name), minimum=1 if name != "discrete_threshold" else 0)
        n_samples, n_features = X.shape
        if self.n_neighbors >= n_samples:
            raise InvalidParameterError(f"invalid n_neighbors = {self.n_neighbors}: must be smaller than n_samples = {n_samples}")
        self.classes_, codes = np.unique(y, return_inverse=True)
        if self.classes_.size < 2:
            raise ValueError(f"y holds one class only ({self.classes_[0]!r}); ReliefF needs at least 2 classes")
        weights = _core.relieff(
            np.ascontiguousarray(X, dtype=np.float32),
            np.ascontiguousarray(codes, dtype=np.int64),
            n_neighbors=int(self.n_neighbors),
            discrete_threshold=int(self.discrete_threshold),
            threads=self.threads,
        )
        self.feature_importances_: NDArray[np.float64] = np.asarray(weights, dtype=np.float64)
        return self

    def _mask(self, threshold: float | None, n_features_to_select: int) -> NDArray[np.bool_]:
        check_is_fitted(self, "feature_importances_")
        weights = self.feature_importances_
        if threshold is not None:
            threshold = float(threshold)
            if not np.isfinite(threshold):
                raise ValueError(f"invalid threshold = {threshold!r}: must be finite")
            return np.asarray(weights > threshold)
        k = min(int(n_features_to_select), weights.size)
        mask = np.zeros(weights.size, dtype=bool)
        mask[np.argsort(-weights, kind="stable")[:k]] = True
        return mask

    def _get_support_mask(self) -> NDArray[np.bool_]:
        return self._mask(self.threshold, self.n_features_to_select)

    def get_support(self, indices: bool = False, threshold: float | None = None) -> NDArray[Any]:
        """The selected features: a boolean mask, or their indices if ``indices``.

        Parameters
        ----------
        indices : bool, default False
            Return the selected features' indices instead of a mask.
        threshold : float, optional
            Overrides the estimator's selection rule for this call: the features whose weight is
            strictly above it.

        Returns
        -------
        numpy.ndarray
            A boolean mask, shape (n_features,), or the ascending indices of the selected
            features.

        Raises
        ------
        sklearn.exceptions.NotFittedError
            Before :meth:`fit`.
        ValueError
            A non-finite ``threshold``.
        """
        mask = self._get_support_mask() if threshold is None else self._mask(threshold, self.n_features_to_select)
        return mask if not indices else np.flatnonzero(mask)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
