"""afford.cloud basics (voxel grid, normals, RANSAC planes, Euclidean clusters) against PCL 1.13's
outputs on the checked-in fixtures and against independent numpy / scipy oracles."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

import afford
from afford import cloud

from .pcl_fixtures import cases, load

CASES = cases()


# --- PCL equality ------------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES)
def test_voxel_grid_equals_pcl(case: str) -> None:
    f = load(case)
    ours = cloud.voxel_downsample(f["points"], f["params"]["voxel_m"])
    # Same voxels in the same order; PCL sums its centroids in float32 (its fixture agrees with
    # a float64 mean to 2e-6 m, tests/cloud/test_pcl_fixtures.py), ours are float64 means.
    assert ours.shape == f["voxel_grid"].shape
    np.testing.assert_allclose(ours, f["voxel_grid"], rtol=0, atol=2e-6)


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("search", ["k", "radius"])
def test_normals_equal_pcl_within_1e6(case: str, search: str) -> None:
    f = load(case)
    p = f["params"]
    if search == "k":
        n, c = cloud.normals(f["points"], k=p["k"], viewpoint=p["viewpoint"])
        want = f["normals_k"]
    else:
        n, c = cloud.normals(f["points"], radius_m=p["radius_m"], viewpoint=p["viewpoint"])
        want = f["normals_radius"]
    assert n.shape == (f["points"].shape[0], 3) and c.shape == (f["points"].shape[0],)
    nan = ~f["finite"]
    assert np.isnan(n[nan]).all() and np.isnan(c[nan]).all()
    np.testing.assert_array_equal(np.isnan(n), np.isnan(want[:, :3]))
    ok = ~np.isnan(want[:, 0])
    np.testing.assert_allclose(n[ok], want[ok, :3], rtol=0, atol=1e-6)
    np.testing.assert_allclose(c[ok], want[ok, 3], rtol=0, atol=1e-6)


@pytest.mark.parametrize("case", CASES)
def test_euclidean_clusters_equal_pcl(case: str) -> None:
    f = load(case)
    p = f["params"]
    ours = cloud.euclidean_clusters(
        f["points"], tolerance_m=p["tolerance_m"], min_size=p["min_cluster_size"], max_size=p["max_cluster_size"]
    )
    assert len(ours) == len(f["clusters"])
    for a, b in zip(ours, f["clusters"]):  # the same partition, in PCL's order
        np.testing.assert_array_equal(a, b)


# --- independent oracles ----------------------------------------------------------------------


def _blobs(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    parts = [rng.normal(rng.uniform(-1, 1, 3), rng.uniform(0.005, 0.05), (rng.integers(5, 400), 3)) for _ in range(25)]
    pts = np.concatenate(parts)
    pts[rng.choice(len(pts), 7, replace=False)] = np.nan
    return pts


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_euclidean_clusters_are_the_connected_components(seed: int) -> None:
    pts = _blobs(seed)
    finite = np.isfinite(pts).all(axis=1)
    rows = np.flatnonzero(finite)
    tol = 0.03
    pairs = cKDTree(pts[rows]).query_pairs(tol, output_type="ndarray")
    # query_pairs keeps d <= r; PCL's (and ours) is d < r: drop exact ties.
    d = np.linalg.norm(pts[rows][pairs[:, 0]] - pts[rows][pairs[:, 1]], axis=1)
    pairs = pairs[d < tol]
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(rows), len(rows)))
    _, labels = connected_components(graph, directed=False)
    want = [rows[labels == lab] for lab in np.unique(labels)]
    want = [w for w in want if 10 <= len(w) <= 300]
    want.sort(key=lambda w: (-len(w), w[0]))
    got = cloud.euclidean_clusters(pts, tolerance_m=tol, min_size=10, max_size=300)
    assert [g.tolist() for g in got] == [w.tolist() for w in want]


def test_voxel_downsample_equals_a_numpy_mean_per_voxel() -> None:
    rng = np.random.default_rng(4)
    # float32 values (as Kinect clouds), so the float32 voxel rule and numpy's agree exactly.
    pts = rng.uniform([-0.5, -0.4, 0.6], [0.5, 0.4, 1.8], (5000, 3)).astype(np.float32).astype(np.float64)
    pts[::101] = np.nan
    voxel = 0.03
    finite = pts[np.isfinite(pts).all(axis=1)]
    ijk = np.floor(finite.astype(np.float32) * np.float32(1 / np.float32(voxel))).astype(np.int64)
    keys, inverse = np.unique(ijk[:, ::-1], axis=0, return_inverse=True)  # sorted by (k, j, i)
    inverse = inverse.ravel()
    want = np.zeros((len(keys), 3))
    np.add.at(want, inverse, finite)
    want /= np.bincount(inverse)[:, None]
    got = cloud.voxel_downsample(pts, voxel)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_normals_of_a_plane_face_the_viewpoint_and_nan_rows_stay_nan() -> None:
    rng = np.random.default_rng(5)
    xy = rng.uniform(-0.3, 0.3, (2000, 2))
    pts = np.column_stack([xy, 1.0 + 0.2 * xy[:, 0]])  # plane z = 1 + 0.2 x
    pts[10] = np.nan
    n, c = cloud.normals(pts, radius_m=0.05, viewpoint=(0, 0, 0))
    want = np.array([0.2, 0.0, -1.0]) / np.sqrt(1.04)
    ok = np.isfinite(n).all(axis=1)
    assert not ok[10] and ok.sum() == 1999
    np.testing.assert_allclose(n[ok], np.broadcast_to(want, (1999, 3)), atol=2e-6)
    assert np.abs(c[ok]).max() < 1e-6


# --- RANSAC ------------------------------------------------------------------------------------


def _planes_scene(seed: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """A floor, a table top and a wall (5 mm noise) with small boxes on the table."""
    rng = np.random.default_rng(seed)
    floor = np.column_stack([rng.uniform(-1, 2.5, 30000), rng.uniform(-1.5, 1.5, 30000), np.zeros(30000)])
    table = np.column_stack([rng.uniform(0.5, 1.5, 12000), rng.uniform(-0.5, 0.5, 12000), np.full(12000, 0.75)])
    wall = np.column_stack([np.full(9000, 2.5), rng.uniform(-1.5, 1.5, 9000), rng.uniform(0, 2, 9000)])
    boxes = [np.column_stack([rng.uniform(-0.04, 0.04, (300, 2)) + c, rng.uniform(0.78, 0.85, 300)]) for c in [(0.7, -0.3), (1.0, 0.1)]]
    pts = np.concatenate([floor, table, wall, *boxes]) + rng.normal(0, 0.005, (51600, 3))
    pts[::997] = np.nan
    truth = [np.array([0, 0, 1, 0.0]), np.array([0, 0, 1, -0.75]), np.array([1, 0, 0, -2.5])]
    return pts, truth


@pytest.mark.parametrize("seed", [0, 1])
def test_segment_planes_finds_the_known_planes_within_1_degree_and_5_mm(seed: int) -> None:
    pts, truth = _planes_scene(seed)
    planes = cloud.segment_planes(pts, remaining_fraction=0.0, seed=seed)
    assert len(planes) >= 3
    sizes = [len(i) for _, i in planes]
    assert sizes[:3] == sorted(sizes[:3], reverse=True)
    for (coef, inliers), want in zip(planes, truth):
        dot = float(coef[:3] @ want[:3])
        assert np.degrees(np.arccos(min(1.0, abs(dot)))) < 1.0
        assert abs(coef[3] - np.sign(dot) * want[3]) < 0.005
        assert coef[3] >= 0 and np.isclose(np.linalg.norm(coef[:3]), 1.0)
        assert inliers.dtype == np.int64 and np.all(np.diff(inliers) > 0)
        # Inliers are exactly the finite rows strictly within distance_m of the returned plane
        # among those left by the previous planes.
        assert np.all(np.abs(pts[inliers] @ coef[:3] + coef[3]) < 0.02)


def test_segment_planes_is_seeded_and_thread_independent() -> None:
    pts, _ = _planes_scene(2)
    a = cloud.segment_planes(pts, seed=3, threads=1)
    b = cloud.segment_planes(pts, seed=3, threads=2)
    assert len(a) == len(b) > 0
    for (ca, ia), (cb, ib) in zip(a, b):
        assert ca.tobytes() == cb.tobytes()
        np.testing.assert_array_equal(ia, ib)


def test_normals_are_thread_independent() -> None:
    pts, _ = _planes_scene(3)
    n1, c1 = cloud.normals(pts[:20000], k=10, threads=1)
    n2, c2 = cloud.normals(pts[:20000], k=10, threads=2)
    assert n1.tobytes() == n2.tobytes() and c1.tobytes() == c2.tobytes()


def test_defaults_are_seed_002s() -> None:
    d = cloud.CLOUD_DEFAULTS
    assert (d["distance_m"], d["max_iterations"], d["min_inliers"]) == (0.02, 100, 400)
    assert (d["tolerance_m"], d["min_size"], d["max_size"], d["remaining_fraction"]) == (0.05, 100, 500, 0.4)


# --- bad input ---------------------------------------------------------------------------------

GOOD = np.random.default_rng(0).uniform(0, 1, (50, 3))


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: cloud.normals(np.zeros((0, 3)), k=3), "points"),
        (lambda: cloud.normals(np.full((5, 3), np.nan), k=3), "points"),
        (lambda: cloud.normals(GOOD, k=51), "k = 51"),
        (lambda: cloud.normals(GOOD, k=2), "k = 2"),
        (lambda: cloud.normals(GOOD, radius_m=0.0), "radius_m = 0"),
        (lambda: cloud.normals(GOOD, radius_m=-1.0), "radius_m = -1"),
        (lambda: cloud.normals(GOOD), "k / radius_m"),
        (lambda: cloud.normals(GOOD, k=5, radius_m=0.1), "k / radius_m"),
        (lambda: cloud.normals(GOOD, k=5, viewpoint=(0, np.nan, 0)), "viewpoint"),
        (lambda: cloud.voxel_downsample(GOOD, 0.0), "voxel_m = 0"),
        (lambda: cloud.voxel_downsample(np.zeros((0, 3)), 0.1), "points"),
        (lambda: cloud.segment_planes(GOOD, distance_m=-0.1), "distance_m = -0.1"),
        (lambda: cloud.segment_planes(GOOD, remaining_fraction=2.0), "remaining_fraction = 2"),
        (lambda: cloud.segment_planes(GOOD, max_iterations=0), "max_iterations = 0"),
        (lambda: cloud.segment_planes(np.zeros((0, 3))), "points"),
        (lambda: cloud.euclidean_clusters(GOOD, tolerance_m=0.0), "tolerance_m = 0"),
        (lambda: cloud.euclidean_clusters(GOOD, min_size=10, max_size=5), "max_size = 5"),
        (lambda: cloud.euclidean_clusters(np.zeros((0, 3))), "points"),
    ],
)
def test_bad_values_name_the_parameter(call, match: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(afford.InvalidParameterError, match=match) as info:
        call()
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("call", "error"),
    [
        (lambda: cloud.normals(np.zeros((5, 2)), k=3), afford.ShapeError),
        (lambda: cloud.normals(np.zeros(6), k=3), afford.ShapeError),
        (lambda: cloud.normals(np.zeros((5, 3), dtype=bool), k=3), afford.DTypeError),
        (lambda: cloud.normals(GOOD, k=3.0), afford.InvalidTypeError),
        (lambda: cloud.normals(GOOD, k=3, viewpoint=(0, 0)), afford.ShapeError),
        (lambda: cloud.voxel_downsample(GOOD, "0.1"), afford.InvalidTypeError),
        (lambda: cloud.segment_planes([["a", "b", "c"]]), afford.DTypeError),
        (lambda: cloud.euclidean_clusters(GOOD, min_size=-1), afford.InvalidParameterError),
    ],
)
def test_bad_types_and_shapes_are_refused(call, error: type[Exception]) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(error):
        call()


def test_nan_rows_are_skipped_and_keep_their_numbers() -> None:
    pts = np.array([[0, 0, 0], [np.nan, 0, 0], [0.01, 0, 0], [5, 5, 5]], dtype=np.float32)
    clusters = cloud.euclidean_clusters(pts, tolerance_m=0.05, min_size=1)
    assert [c.tolist() for c in clusters] == [[0, 2], [3]]
    assert cloud.voxel_downsample(pts, 1.0).shape == (2, 3)


def test_docstring_examples_run() -> None:
    result = doctest.testmod(cloud, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 4 and result.failed == 0
