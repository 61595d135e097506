"""afford.cloud.supervoxels: PCL's SupervoxelClustering on the PCL fixtures, and brute-force
checks of the voxels, labels and adjacency it returns."""

from __future__ import annotations

import numpy as np
import pytest

import afford
from afford.cloud import supervoxels

from .pcl_fixtures import cases, load

EPS32 = float(np.finfo(np.float32).eps)


def _tabletop(seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A table plane with two boxes' tops above it and a floating block: points, colours, normals."""
    rng = np.random.default_rng(seed)
    table = np.column_stack([rng.uniform(-0.4, 0.4, 6000), rng.uniform(0.5, 1.1, 6000), np.full(6000, 0.75)])
    top1 = np.column_stack([rng.uniform(-0.3, -0.1, 1500), rng.uniform(0.6, 0.8, 1500), np.full(1500, 0.85)])
    top2 = np.column_stack([rng.uniform(0.1, 0.3, 1500), rng.uniform(0.8, 1.0, 1500), np.full(1500, 0.95)])
    points = np.vstack([table, top1, top2])
    colors = np.vstack([np.tile([200.0, 180.0, 150.0], (6000, 1)), np.tile([220.0, 30.0, 30.0], (1500, 1)), np.tile([30.0, 30.0, 220.0], (1500, 1))])
    colors = np.clip(colors + rng.normal(0, 8, colors.shape), 0, 255).round()
    normals = np.tile([0.0, 0.0, 1.0], (len(points), 1)) + rng.normal(0, 0.05, points.shape)
    return points, colors, normals


def _pcl_keys(points: np.ndarray, voxel_m: float) -> np.ndarray:
    """PCL's adjacency-octree voxel keys (getKeyBitSize's evenly grown box), brute force."""
    p = points.astype(np.float32).astype(np.float64)
    res = float(np.float32(voxel_m))
    lo, hi = p.min(axis=0), p.max(axis=0)
    max_voxels = max(int(np.ceil((hi - lo - EPS32) / res).max()), 2)
    side = 2 ** int(np.ceil(np.log2(max_voxels) - EPS32)) * res
    over = (side - (hi - lo)) / 2
    lo = np.where(over > EPS32, lo - over, lo)
    return ((p - lo) / res).astype(np.int64)


def _run_fixture(case: str) -> tuple[dict, afford.cloud.Supervoxels]:  # type: ignore[type-arg]
    f = load(case)
    p = f["params"]
    sv = supervoxels(
        f["points"],
        f["colors"],
        f["normals_radius"][:, :3],
        p["sv_voxel_m"],
        p["sv_seed_m"],
        color_importance=p["sv_color_importance"],
        spatial_importance=p["sv_spatial_importance"],
        normal_importance=p["sv_normal_importance"],
    )
    return f, sv


@pytest.mark.parametrize("case", cases())
def test_labels_equal_to_pcl(case: str) -> None:
    f, sv = _run_fixture(case)
    pcl = f["supervoxels"]
    # PCL's labelled voxel cloud holds the labelled voxels only, by label; match them by centroid
    # (the same float32 sums in the same order give the same bits).
    ours = {tuple(np.float32(c).tolist()): int(label) for c, label in zip(sv.voxel_centroids, sv.voxel_labels)}
    assert len(ours) == len(sv.voxel_centroids)
    matched = [ours.get(tuple(row[:3].tolist())) for row in pcl]
    assert sum(m is not None for m in matched) == len(pcl), "every PCL voxel centroid is one of ours"
    agree = np.mean([m == int(row[3]) for m, row in zip(matched, pcl)])
    assert agree >= 0.95, f"labels agree on {agree:.1%} of PCL's voxels"
    assert np.count_nonzero(sv.voxel_labels) == len(pcl)
    assert set(sv.labels.tolist()) == set(np.unique(f["supervoxel_labels"]).tolist())


@pytest.mark.parametrize("case", cases())
def test_adjacency_equal_to_pcl(case: str) -> None:
    f, sv = _run_fixture(case)
    want = {k: v for k, v in f["supervoxel_adjacency"].items() if v}
    got = {k: v.tolist() for k, v in sv.adjacency.items() if len(v)}
    same = sum(got.get(k) == v for k, v in want.items())
    assert same >= 0.95 * len(want), f"{same} of {len(want)} adjacency lists equal"
    assert set(got) == set(want)


def test_voxels_are_the_means_of_their_points() -> None:
    points, colors, normals = _tabletop()
    points[::97] = np.nan
    sv = supervoxels(points, colors, normals, 0.01, 0.06)
    finite = np.isfinite(points).all(axis=1)
    assert (sv.point_voxels[~finite] == -1).all() and (sv.point_labels[~finite] == 0).all()
    keys = _pcl_keys(points[finite], 0.01)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    assert len(counts) == len(sv.voxel_centroids)
    vox = sv.point_voxels[finite]
    # Same partition of the points into voxels.
    assert len(np.unique(np.column_stack([inverse.ravel(), vox]), axis=0)) == len(counts)
    for name, values in [("voxel_centroids", points[finite]), ("voxel_colors", colors[finite])]:
        want = np.zeros((len(counts), 3))
        np.add.at(want, vox, values)
        want /= np.bincount(vox)[:, None]
        np.testing.assert_allclose(getattr(sv, name), want, rtol=0, atol=2e-5 * (1 if name == "voxel_centroids" else 255), err_msg=name)
    n_sum = np.zeros((len(counts), 3))
    np.add.at(n_sum, vox, normals[finite])
    np.testing.assert_allclose(sv.voxel_normals, n_sum / np.linalg.norm(n_sum, axis=1)[:, None], atol=1e-5)
    np.testing.assert_array_equal(sv.point_labels[finite], sv.voxel_labels[vox])


def test_labels_and_adjacency_are_consistent() -> None:
    points, colors, normals = _tabletop(1)
    sv = supervoxels(points, colors, normals, 0.01, 0.08)
    assert sv.iterations == int(np.float32(1.8) * np.float32(0.08) / np.float32(0.01)) - 1
    assert len(sv.labels) > 10
    assert (sv.voxel_labels > 0).mean() > 0.99  # dense planes: every voxel is reached
    labelled = sv.voxel_labels[sv.voxel_labels > 0]
    assert set(np.unique(labelled)) == set(sv.labels.tolist())
    np.testing.assert_array_equal(sv.sizes, [np.sum(sv.voxel_labels == label) for label in sv.labels])
    for i, label in enumerate(sv.labels):
        mine = sv.voxel_labels == label
        np.testing.assert_allclose(sv.centroids[i], sv.voxel_centroids[mine].mean(axis=0), atol=1e-5)
        np.testing.assert_allclose(sv.colors[i], sv.voxel_colors[mine].mean(axis=0), atol=1e-3)
    # Brute-force adjacency: voxels whose keys differ by at most 1 on every axis.
    keys = np.zeros((len(sv.voxel_centroids), 3), dtype=np.int64)
    keys[sv.point_voxels] = _pcl_keys(points, 0.01)
    want: dict[int, set[int]] = {int(label): set() for label in sv.labels}
    for a in range(len(keys)):
        near = np.flatnonzero(np.abs(keys - keys[a]).max(axis=1) <= 1)
        la = int(sv.voxel_labels[a])
        for b in near:
            lb = int(sv.voxel_labels[b])
            if la and lb and la != lb:
                want[la].add(lb)
    assert {k: set(v.tolist()) for k, v in sv.adjacency.items()} == want


def test_disjoint_surfaces_never_share_a_supervoxel() -> None:
    points, colors, normals = _tabletop(2)
    sv = supervoxels(points, colors, normals, 0.01, 0.1)
    z = points[:, 2]
    surfaces = [np.isclose(z, h) for h in (0.75, 0.85, 0.95)]
    label_sets = [set(np.unique(sv.point_labels[s]).tolist()) - {0} for s in surfaces]
    for i in range(3):
        for j in range(i + 1, 3):
            assert not label_sets[i] & label_sets[j]
            for label in label_sets[i]:
                assert not set(sv.adjacency[label].tolist()) & label_sets[j]


def test_same_result_for_any_thread_count() -> None:
    points, colors, normals = _tabletop(3)
    one = supervoxels(points, colors, normals, 0.01, 0.05, threads=1)
    two = supervoxels(points, colors, normals, 0.01, 0.05, threads=2)
    np.testing.assert_array_equal(one.voxel_labels, two.voxel_labels)
    assert one.centroids.tobytes() == two.centroids.tobytes()


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"voxel_m": 0.0}, "voxel_m"),
        ({"voxel_m": float("nan")}, "voxel_m"),
        ({"seed_m": -0.1}, "seed_m"),
        ({"seed_m": 0.01}, "seed_m"),
        ({"color_importance": -1.0}, "color_importance"),
        ({"normal_importance": float("inf")}, "normal_importance"),
    ],
)
def test_bad_values_name_the_parameter(kwargs: dict[str, float], name: str) -> None:
    points, colors, normals = _tabletop()
    args: dict[str, float] = {"voxel_m": 0.01, "seed_m": 0.05, **kwargs}
    with pytest.raises(afford.InvalidParameterError, match=name):
        supervoxels(points[:100], colors[:100], normals[:100], **args)  # type: ignore[arg-type]


def test_bad_arrays() -> None:
    points, colors, normals = _tabletop()
    with pytest.raises(afford.ShapeError, match="colors"):
        supervoxels(points, colors[:10], normals, 0.01, 0.05)
    with pytest.raises(afford.ShapeError, match="normals"):
        supervoxels(points, colors, normals[:, :2], 0.01, 0.05)
    bad = colors.copy()
    bad[5, 1] = 300.0
    with pytest.raises(afford.InvalidParameterError, match=r"colors\[5, 1\]"):
        supervoxels(points, bad, normals, 0.01, 0.05)
    with pytest.raises(afford.InvalidParameterError, match="points"):
        supervoxels(np.full((10, 3), np.nan), colors[:10], normals[:10], 0.01, 0.05)
    with pytest.raises(afford.InvalidParameterError, match="points"):
        supervoxels(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), 0.01, 0.05)
    with pytest.raises(afford.InvalidTypeError):
        supervoxels(points, colors, normals, "0.01", 0.05)  # type: ignore[arg-type]


@pytest.mark.parametrize("case", cases())
def test_features_lab_and_pcl_fpfh(case: str) -> None:
    from skimage.color import rgb2lab

    f = load(case)
    p = f["params"]
    sv = supervoxels(
        f["points"], f["colors"], f["normals_radius"][:, :3], p["sv_voxel_m"], p["sv_seed_m"],
        color_importance=p["sv_color_importance"], spatial_importance=p["sv_spatial_importance"],
        normal_importance=p["sv_normal_importance"], fpfh_radius_m=p["fpfh_radius_m"],
    )
    assert sv.features is not None and sv.features.shape == (len(sv.labels), 39)
    np.testing.assert_array_equal(sv.features[:, :3], sv.centroids)
    np.testing.assert_allclose(sv.features[:, 3:6], rgb2lab(sv.colors[None] / 255.0)[0], rtol=0, atol=1e-6)
    # FPFH: PCL's own histogram (the fixture) of the labelled point nearest each centroid.
    points = f["points"].astype(np.float64)
    for i, label in enumerate(sv.labels):
        rows = np.flatnonzero(sv.point_labels == label)
        d2 = ((points[rows] - sv.centroids[i]) ** 2).sum(axis=1)
        rep = rows[np.argmin(d2)]
        np.testing.assert_allclose(sv.features[i, 6:], f["fpfh"][rep], rtol=0, atol=1e-4, err_msg=f"supervoxel {label}")
    assert supervoxels(f["points"], f["colors"], f["normals_radius"][:, :3], 0.01, 0.05).features is None
    with pytest.raises(afford.InvalidParameterError, match="fpfh_radius_m"):
        supervoxels(f["points"], f["colors"], f["normals_radius"][:, :3], 0.01, 0.05, fpfh_radius_m=0.0)
