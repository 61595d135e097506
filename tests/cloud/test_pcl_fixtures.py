"""The PCL fixtures themselves, checked against independent numpy / scipy definitions.

These tests guard the oracle (a wrong fixture would let a wrong kernel pass): PCL's outputs must
agree with brute-force float64 versions of the same definitions (voxel centroids, PCA normals
over the same neighbourhoods, connected components of the tolerance graph).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .pcl_fixtures import cases, load

CASES = cases()


def test_cases_present() -> None:
    assert len(CASES) >= 2
    for case in CASES:
        f = load(case)
        n = f["cloud"].shape[0]
        assert f["cloud"].dtype == np.float32 and f["cloud"].shape == (n, 6)
        assert f["normals_k"].shape == f["normals_radius"].shape == (n, 4)
        assert f["fpfh"].shape == (n, 33)
        assert f["vfh"].shape == (len(f["clusters"]), 308)
        assert 0 < (~f["finite"]).sum() <= 40, "a few NaN rows, to check skipping"


@pytest.mark.parametrize("case", CASES)
def test_voxel_grid_is_the_centroid_per_voxel_in_index_order(case: str) -> None:
    f = load(case)
    pts = f["points"][f["finite"]].astype(np.float64)
    inv = 1.0 / np.float32(f["params"]["voxel_m"])
    ijk = np.floor(pts * inv).astype(np.int64)
    ijk -= ijk.min(axis=0)
    dims = ijk.max(axis=0) + 1
    index = ijk[:, 0] + ijk[:, 1] * dims[0] + ijk[:, 2] * dims[0] * dims[1]
    keys, inverse = np.unique(index, return_inverse=True)
    centroids = np.zeros((keys.size, 3))
    np.add.at(centroids, inverse, pts)
    centroids /= np.bincount(inverse)[:, None]
    assert f["voxel_grid"].shape == centroids.shape
    np.testing.assert_allclose(f["voxel_grid"], centroids, rtol=0, atol=2e-6)


def _pca_normals(pts: np.ndarray, neighbourhoods: list[np.ndarray], viewpoint: np.ndarray) -> np.ndarray:
    """Per point: the covariance (bias=True, centred on the neighbourhood mean, float64) of its
    neighbourhood, its smallest eigenvector turned to the viewpoint and the curvature
    w[0] / sum(w). All neighbourhoods at once (one batched eigh), not a Python loop per point."""
    sizes = np.array([len(nb) for nb in neighbourhoods])
    flat = np.concatenate(neighbourhoods).astype(np.int64)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    q = pts[flat]
    mean = np.add.reduceat(q, starts, axis=0) / sizes[:, None]
    d = q - np.repeat(mean, sizes, axis=0)
    cov = np.add.reduceat(d[:, :, None] * d[:, None, :], starts, axis=0) / sizes[:, None, None]
    w, v = np.linalg.eigh(cov)
    n = v[:, :, 0]
    n[np.einsum("ij,ij->i", viewpoint - pts, n) < 0] *= -1.0
    out = np.empty((pts.shape[0], 4))
    out[:, :3] = n
    out[:, 3] = w[:, 0] / w.sum(axis=1)
    return out


def _pca_normals_loop(pts: np.ndarray, neighbourhoods: list[np.ndarray], viewpoint: np.ndarray) -> np.ndarray:
    """The per-point definition (np.cov + eigh), kept to check the batched one on a sample."""
    out = np.full((pts.shape[0], 4), np.nan)
    for i, nb in enumerate(neighbourhoods):
        q = pts[nb]
        cov = np.cov(q.T, bias=True)
        w, v = np.linalg.eigh(cov)
        n = v[:, 0]
        if np.dot(viewpoint - pts[i], n) < 0:
            n = -n
        out[i, :3] = n
        out[i, 3] = w[0] / w.sum()
    return out


def _assert_normals_equal(pcl: np.ndarray, ours: np.ndarray) -> None:
    # Same orientation convention. PCL's PCA runs in float32, this one in float64: measured
    # over the five cases, 99 % of the points agree within 1e-6 per component and the worst
    # (two smallest eigenvalues a little over the 1 % of the trace make_fixtures.py demands)
    # within 5.2e-5.
    diff = np.abs(pcl[:, :3] - ours[:, :3]).max(axis=1)
    assert diff.max() < 1e-4 and np.percentile(diff, 99) < 1e-6, (diff.max(), np.percentile(diff, 99))
    np.testing.assert_allclose(pcl[:, 3], ours[:, 3], rtol=0, atol=2e-6)


@pytest.mark.parametrize("case", CASES)
def test_normals_are_pca_of_the_same_neighbourhoods(case: str) -> None:
    f = load(case)
    fin = f["finite"]
    pts = f["points"][fin].astype(np.float64)
    vp = np.asarray(f["params"]["viewpoint"], dtype=np.float64)
    tree = cKDTree(pts)
    _, knn = tree.query(pts, k=f["params"]["k"])
    _assert_normals_equal(f["normals_k"][fin], _pca_normals(pts, list(knn), vp))
    radius = [np.asarray(nb) for nb in tree.query_ball_point(pts, f["params"]["radius_m"])]
    _assert_normals_equal(f["normals_radius"][fin], _pca_normals(pts, radius, vp))
    assert np.isnan(f["normals_k"][~fin]).all() and np.isnan(f["normals_radius"][~fin]).all()


@pytest.mark.parametrize("case", CASES)
def test_batched_pca_normals_equal_the_per_point_definition(case: str) -> None:
    # The batched oracle above against np.cov + eigh point by point, on the first 400 points.
    f = load(case)
    pts = f["points"][f["finite"]].astype(np.float64)[:400]
    vp = np.asarray(f["params"]["viewpoint"], dtype=np.float64)
    tree = cKDTree(pts)
    _, knn = tree.query(pts, k=f["params"]["k"])
    radius = [np.asarray(nb) for nb in tree.query_ball_point(pts, f["params"]["radius_m"])]
    for hoods in (list(knn), radius):
        # The 400-point sample leaves some radius neighbourhoods with the point alone: a zero
        # covariance, whose curvature 0 / 0 both definitions give as NaN. Only there.
        with np.errstate(invalid="ignore"):
            batched, loop = _pca_normals(pts, hoods, vp), _pca_normals_loop(pts, hoods, vp)
        alone = np.array([len(np.unique(pts[nb], axis=0)) == 1 for nb in hoods])
        np.testing.assert_array_equal(np.isnan(loop[:, 3]), alone)
        np.testing.assert_allclose(batched, loop, rtol=0, atol=1e-9)


@pytest.mark.parametrize("case", CASES)
def test_clusters_are_the_components_of_the_tolerance_graph(case: str) -> None:
    f = load(case)
    p = f["params"]
    rows = np.flatnonzero(f["finite"])
    pts = f["points"][rows].astype(np.float64)
    pairs = cKDTree(pts).query_pairs(p["tolerance_m"], output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(pts), len(pts)))
    _, labels = connected_components(graph, directed=False)
    sizes = np.bincount(labels)
    expected = {
        frozenset(rows[labels == lab].tolist())
        for lab in np.flatnonzero((sizes >= p["min_cluster_size"]) & (sizes <= p["max_cluster_size"]))
    }
    got = [c.tolist() for c in f["clusters"]]
    assert {frozenset(c) for c in got} == expected
    assert all(c == sorted(c) for c in got)
    assert [len(c) for c in got] == sorted((len(c) for c in got), reverse=True)


@pytest.mark.parametrize("case", CASES)
def test_histograms_are_normalised_as_pcl_does(case: str) -> None:
    f = load(case)
    fin = f["finite"]
    fpfh = f["fpfh"][fin].reshape(-1, 3, 11).astype(np.float64)
    np.testing.assert_allclose(fpfh.sum(axis=2), 100.0, atol=1e-3)  # three 11-bin parts of 100
    assert np.isnan(f["fpfh"][~fin]).all()
    vfh = f["vfh"].astype(np.float64)
    np.testing.assert_allclose(vfh[:, 180:].sum(axis=1), 100.0, atol=1e-2)  # viewpoint part


@pytest.mark.parametrize("case", CASES)
def test_supervoxel_adjacency_is_symmetric_over_the_labels(case: str) -> None:
    f = load(case)
    labels = set(np.unique(f["supervoxel_labels"]).tolist())
    adjacency = f["supervoxel_adjacency"]
    assert set(adjacency) == labels and 0 not in labels
    assert len(labels) == f["params"]["supervoxels"]
    for label, neighbours in adjacency.items():
        assert neighbours == sorted(set(neighbours)) and label not in neighbours
        assert all(label in adjacency[n] for n in neighbours)
