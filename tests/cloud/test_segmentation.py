"""afford.cloud's segmentation glue and thread counts: off_plane_rows against a numpy mask, and
euclidean_clusters / vfh the same bit for bit on 1 and 2 threads (and equal to PCL's fixtures)."""

from __future__ import annotations

import numpy as np
import pytest

import afford
from afford import cloud

from .pcl_fixtures import cases, load
from .test_basics import _blobs, _planes_scene


def test_off_plane_rows_equal_a_numpy_mask() -> None:
    pts, _ = _planes_scene(5)
    planes = cloud.segment_planes(pts, seed=1)
    assert len(planes) >= 2
    keep = np.isfinite(pts).all(axis=1)
    for _coefficients, inliers in planes:
        keep[inliers] = False
    want = np.flatnonzero(keep)
    got = cloud.off_plane_rows(pts, planes)
    assert got.dtype == np.int64
    np.testing.assert_array_equal(got, want)
    # The inlier arrays alone, in any integer dtype, give the same rows.
    np.testing.assert_array_equal(cloud.off_plane_rows(pts, [i.astype(np.int32) for _, i in planes]), want)
    np.testing.assert_array_equal(cloud.off_plane_rows(pts, []), np.flatnonzero(np.isfinite(pts).all(axis=1)))


@pytest.mark.parametrize(
    ("planes", "error", "match"),
    [
        ([(np.zeros(4), np.array([0, 50]))], afford.InvalidParameterError, "planes"),
        ([(np.zeros(4), np.array([-1]))], afford.InvalidParameterError, "planes"),
        ([np.zeros((2, 2), dtype=np.int64)], afford.ShapeError, "planes"),
        ([np.array([0.5])], afford.ShapeError, "planes"),
        ("rows", afford.InvalidTypeError, "planes"),
    ],
)
def test_off_plane_rows_refuse_bad_planes(planes, error: type[Exception], match: str) -> None:  # type: ignore[no-untyped-def]
    pts = np.random.default_rng(0).uniform(0, 1, (50, 3))
    with pytest.raises(error, match=match):
        cloud.off_plane_rows(pts, planes)


@pytest.mark.parametrize("seed", [0, 1])
def test_euclidean_clusters_are_thread_independent(seed: int) -> None:
    pts = _blobs(seed)
    one = cloud.euclidean_clusters(pts, tolerance_m=0.03, min_size=1, max_size=len(pts), threads=1)
    two = cloud.euclidean_clusters(pts, tolerance_m=0.03, min_size=1, max_size=len(pts), threads=2)
    assert len(one) == len(two) > 1
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("case", cases())
@pytest.mark.parametrize("threads", [1, 2])
def test_euclidean_clusters_equal_pcl_on_any_thread_count(case: str, threads: int) -> None:
    f = load(case)
    p = f["params"]
    ours = cloud.euclidean_clusters(
        f["points"], tolerance_m=p["tolerance_m"], min_size=p["min_cluster_size"], max_size=p["max_cluster_size"], threads=threads
    )
    assert len(ours) == len(f["clusters"])
    for a, b in zip(ours, f["clusters"]):
        np.testing.assert_array_equal(a, b)


def test_vfh_is_thread_independent() -> None:
    rng = np.random.default_rng(7)
    directions = rng.normal(size=(6000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    directions[:, 2] = -np.abs(directions[:, 2])
    points = np.array([0.0, 0.0, 1.0]) + 0.05 * directions
    normals = directions.astype(np.float32).astype(np.float64)
    points[17] = np.nan
    one = cloud.vfh(points, normals, threads=1)
    two = cloud.vfh(points, normals, threads=2)
    assert one.tobytes() == two.tobytes() == cloud.vfh(points, normals).tobytes()
    assert abs(float(one[180:].sum()) - 100.0) < 1e-2
