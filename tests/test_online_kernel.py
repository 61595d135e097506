"""afford._core.Perception (seed 003's per-frame perception in one Rust call) against the numpy
reference classes it replaced in the navigation loop: the same features, grids and labels, bit
for bit, on real camera frames."""

from __future__ import annotations

import numpy as np
import pytest

import afford
from afford import _core
from afford.camera import StereoCamera, Terrain, patch_features_of
from afford.learn import OnlineTraversability
from afford.online import ElevationMap, LocalMapQueue, PredictionMap, WorldGrid
from afford.online.navigation import PATCH_PX, VOTE_STRIDE, pixel_patch_rows
from afford.sim import OutdoorWorld

PATCH = dict(_core.PATCH_DEFAULTS)


def _perception(grid: WorldGrid, queue_size: int = 50) -> _core.Perception:
    return _core.Perception(grid.origin_m, grid.cell_m, grid.shape, queue_size=queue_size, local_side_m=6.0, vote_stride=VOTE_STRIDE,
                            patch_size=PATCH_PX, min_valid_fraction=PATCH["min_valid_fraction"], height_edges_m=tuple(PATCH["height_edges_m"]))


def _reregister_numpy(points: np.ndarray, true_pose6: np.ndarray, localized: np.ndarray) -> np.ndarray:
    # The numpy code the kernel replaced, kept here as the reference.
    out = np.array(points, dtype=np.float32, copy=True)
    dyaw = localized[2] - true_pose6[3]
    c, s = np.float32(np.cos(dyaw)), np.float32(np.sin(dyaw))
    dx = out[..., 0] - np.float32(true_pose6[0])
    dy = out[..., 1] - np.float32(true_pose6[1])
    out[..., 0] = np.float32(localized[0]) + c * dx - s * dy
    out[..., 1] = np.float32(localized[1]) + s * dx + c * dy
    return out


@pytest.fixture(scope="module")
def frames() -> tuple[WorldGrid, list[tuple[object, np.ndarray, np.ndarray]]]:
    world = OutdoorWorld(scenario="tall_grass", seed=2)
    camera = StereoCamera(seed=2)
    arrays = world.terrain_arrays()
    terrain = Terrain(**{k: arrays[k] for k in ("origin_m", "cell_m", "heights_m", "surface", "obstacles", "texture_seed")})
    out = []
    for i in range(4):
        report = world.step(0.5, 0.2 * (i % 2), 0.5)
        pose = np.asarray(report.pose, dtype=np.float64)
        # A localization error of a few centimetres and a few milliradians, as the world's GPS/IMU.
        localized = np.asarray(report.localized_pose, dtype=np.float64) + np.array([0.03, -0.02, 0.004])
        out.append((camera.render(terrain, pose, i), pose, localized))
    return WorldGrid.of_terrain(arrays), out


def test_reregistration_is_the_numpy_float32_arithmetic_bit_for_bit(frames) -> None:
    _, shots = frames
    for frame, pose, localized in shots:
        got = _core.reregister(np.ascontiguousarray(frame.points_m), tuple(pose), tuple(localized))
        want = _reregister_numpy(frame.points_m, pose, localized)
        assert np.array_equal(got, want, equal_nan=True)
        assert not np.array_equal(got, frame.points_m, equal_nan=True)  # the error did move them


def test_frames_give_the_reference_features_grids_and_labels(frames) -> None:
    grid, shots = frames
    kernel = _perception(grid)
    queue, elevation, prediction = LocalMapQueue(50, cell_m=grid.cell_m), ElevationMap(grid), PredictionMap(grid)
    model = None
    for k, (frame, pose, localized) in enumerate(shots):
        out = kernel.frame(np.ascontiguousarray(frame.points_m), frame.valid, frame.grey, frame.height_above_ground_m, frame.truth_class,
                           tuple(pose), tuple(localized), classifier=None if model is None else model._model)
        points = _reregister_numpy(frame.points_m, pose, localized)
        import dataclasses

        x, centres, index = patch_features_of(dataclasses.replace(frame, points_m=points))
        assert np.array_equal(out["features"], x) and np.array_equal(out["patch_index"], index)
        assert x.shape[0] > 100
        rows = pixel_patch_rows(frame.valid.shape, index)
        queue.push(x, centres, localized)
        cells = grid.flat_of(points[..., :2])
        elevation.update(points, frame.valid, frame.height_above_ground_m, flat=cells)
        assert np.array_equal(kernel.elevation_m, elevation.height_m, equal_nan=True)
        if model is not None:
            sub = (slice(None, None, 2), slice(None, None, 2))
            n_voted = prediction.update(model, x, rows[sub], points[sub], frame.valid[sub], flat=cells[sub])
            assert out["n_voted"] == n_voted > 0
            assert np.array_equal(out["predictions"], model.predict(x))
        else:
            assert out["predictions"] is None and out["n_voted"] == 0
        assert np.array_equal(kernel.prediction, prediction.label)
        # Majority truth class per patch: ground or grass here, never "no tag".
        assert set(np.unique(out["tags"])) <= {0, 1, 2, 5} and (out["tags"] >= 0).all()
        if k == 1:
            # Train on the first frames' features: later frames vote (both labels, so both answers occur).
            model = OnlineTraversability().partial_fit(x, (x[:, 4] < 0.5).astype(int))
    # Labelling: the world points of a strip ahead of the robot, twice (each feature once).
    pose = shots[-1][2]
    ahead = np.stack(np.meshgrid(np.arange(0.5, 5.0, 0.1), np.arange(-1.0, 1.0, 0.1), indexing="ij"), -1).reshape(-1, 2)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    world_xy = np.column_stack([pose[0] + c * ahead[:, 0] - s * ahead[:, 1], pose[1] + s * ahead[:, 0] + c * ahead[:, 1]])
    got_x, got_t = kernel.label(world_xy)
    want_x, want_t = queue.label_with_tags(world_xy, True)
    assert got_x.shape[0] == want_x.shape[0] > 50
    assert np.array_equal(got_x, want_x)
    assert kernel.label(world_xy)[0].shape[0] == 0
    assert kernel.n_unlabelled == queue.n_unlabelled


def test_bad_input_is_a_specific_error(frames) -> None:
    grid, shots = frames
    frame, pose, localized = shots[0]
    kernel = _perception(grid)
    with pytest.raises(afford.ShapeError, match="valid"):
        kernel.frame(np.ascontiguousarray(frame.points_m), frame.valid[:-1], frame.grey, frame.height_above_ground_m, None,
                     tuple(pose), tuple(localized))
    with pytest.raises(afford.InvalidParameterError, match="localized_pose"):
        kernel.frame(np.ascontiguousarray(frame.points_m), frame.valid, frame.grey, frame.height_above_ground_m, None,
                     tuple(pose), (np.nan, 0.0, 0.0))
    with pytest.raises(afford.InvalidParameterError, match="queue_size"):
        _perception(grid, queue_size=0)
    assert kernel.frames_pushed == 0
    with pytest.raises(afford.InvalidParameterError, match=r"points_xy_m\[0\]"):
        kernel.label(np.array([[np.nan, 0.0]]))
