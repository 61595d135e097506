"""A slow NumPy ReliefF with skrebate's semantics (binary labels, no missing values).

Test oracle only: every step mirrors ``skrebate.ReliefF`` (0.8.x) so that the Rust kernel can
be checked without skrebate installed. Features with at most ``discrete_threshold`` distinct
values are discrete (mismatch distance 0/1); the others are continuous, scaled by their range.
For mixed data the distance is ``m * mismatching fraction + L1 of range-scaled continuous values`` and a
continuous difference larger than the feature's standard deviation counts as 1 (skrebate's ramp).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.distance import cdist


def relieff_reference(x: NDArray[np.floating], y: NDArray[np.integer], n_neighbors: int = 10, discrete_threshold: int = 10) -> NDArray[np.float64]:
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y)
    n, m = x.shape
    n_unique = np.array([len(np.unique(x[:, j])) for j in range(m)])
    discrete = n_unique <= discrete_threshold
    cont = ~discrete
    mn, mx = x.min(axis=0), x.max(axis=0)
    rng = mx - mn
    sd = x.std(axis=0)
    mixed = bool(discrete.any() and cont.any())
    xc = (x[:, cont] - mn[cont]) / rng[cont]
    dist = np.zeros((n, n))
    if cont.any():
        dist += cdist(xc, xc, metric="cityblock")
    if discrete.any():
        xd = x[:, discrete]
        # scipy's hamming is the mismatching fraction; skrebate scales it by all m features
        mismatches = (xd[:, None, :] != xd[None, :, :]).sum(axis=2)
        dist += mismatches * (m / xd.shape[1]) if cont.any() else mismatches / xd.shape[1]
    np.fill_diagonal(dist, np.inf)
    scores = np.zeros(m)
    for i in range(n):
        order = np.argsort(dist[i], kind="stable")[: n - 1]
        same = y[order] == y[i]
        hits = order[same][:n_neighbors]
        misses = order[~same][:n_neighbors]
        for nn, sign in ((hits, -1.0), (misses, 1.0)):
            if nn.size == 0:
                continue
            raw = np.abs(x[nn] - x[i])
            diff = np.where(discrete, (raw != 0).astype(float), 0.0)
            with np.errstate(divide="ignore", invalid="ignore"):
                scaled = raw / rng
                if mixed:
                    scaled = np.where(raw > sd, 1.0, scaled)
            diff = np.where(cont, scaled, diff)
            scores += sign * diff.sum(axis=0) / nn.size
    return scores / n
