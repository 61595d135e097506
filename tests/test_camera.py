"""afford.camera: the seed-003 stereo-like camera and its terrain."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import afford
from afford import camera as cam


def flat_terrain(surface_code: int = 0, obstacles: list[dict[str, float | str]] | None = None) -> cam.Terrain:
    nx, ny = 121, 81
    heights = np.zeros((ny, nx), np.float32)
    surface = np.full((ny - 1, nx - 1), surface_code, np.uint8)
    return cam.Terrain((-2.0, -8.0), 0.2, heights, surface, obstacles or [], texture_seed=3)


POSE = (0.0, 0.0, 0.2, 0.0, 0.0, 0.0)


def test_frame_shapes_dtypes_and_read_only_arrays() -> None:
    frame = cam.StereoCamera().render(flat_terrain(), POSE, 0)
    assert frame.shape == (192, 256)
    assert frame.points_m.shape == (192, 256, 3) and frame.points_m.dtype == np.float32
    for name, dtype in [("valid", np.bool_), ("range_m", np.float32), ("grey", np.float32),
                        ("height_above_ground_m", np.float32), ("truth_class", np.uint8)]:
        array = getattr(frame, name)
        assert array.shape == (192, 256) and array.dtype == dtype, name
        assert not array.flags.writeable
    assert np.isnan(frame.range_m[~frame.valid]).all()
    assert np.isfinite(frame.range_m[frame.valid]).all()
    assert ((frame.grey >= 0) & (frame.grey <= 1)).all()
    # The top rows see the sky, the bottom rows the ground.
    assert (frame.truth_class[0] == cam.PIXEL_CLASSES.index("sky")).all()
    assert (frame.truth_class[-1] == cam.PIXEL_CLASSES.index("ground")).all()
    assert np.abs(frame.height_above_ground_m[frame.valid]).max() < 0.5


def test_tall_grass_reads_as_tall_structure() -> None:
    frame = cam.StereoCamera().render(flat_terrain(1), POSE, 0)
    grass = frame.valid & (frame.truth_class == cam.PIXEL_CLASSES.index("tall_grass"))
    assert grass.sum() > 5000
    assert np.median(frame.height_above_ground_m[grass]) > 0.3


def test_frames_repeat_and_differ_by_index() -> None:
    terrain = flat_terrain(0, [{"kind": "tree", "x_m": 4.0, "y_m": 0.5, "radius_m": 0.15, "length_m": 3.0}])
    camera = cam.StereoCamera(seed=5)
    a, b = camera.render(terrain, POSE, 7), camera.render(terrain, POSE, 7, threads=1)
    np.testing.assert_array_equal(a.range_m, b.range_m)
    np.testing.assert_array_equal(a.valid, b.valid)
    c = camera.render(terrain, POSE, 8)
    assert not np.array_equal(a.valid, c.valid)
    np.testing.assert_array_equal(a.grey, c.grey)
    assert (a.truth_class == cam.PIXEL_CLASSES.index("tree")).sum() > 100


def test_patch_features_of_a_frame() -> None:
    frame = cam.StereoCamera().render(flat_terrain(2), POSE, 0)
    features, centres, index = cam.patch_features_of(frame)
    assert features.shape[1] == 13 and features.dtype == np.float32
    assert centres.shape == (features.shape[0], 2) and index.shape == (features.shape[0],)
    assert 0 < features.shape[0] <= 336 and index.max() < 336
    np.testing.assert_allclose(features[:, :5].sum(axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(features[:, 5:].sum(axis=1), 1.0, atol=1e-5)


def test_terrain_round_trips_and_refuses_bad_input() -> None:
    obstacles = [{"kind": "log", "x_m": 3.0, "y_m": 0.0, "yaw_rad": 1.0, "radius_m": 0.2, "length_m": 2.0}]
    terrain = flat_terrain(0, obstacles)
    assert terrain.obstacles == obstacles
    assert terrain.heights_m.shape == (81, 121) and terrain.surface.shape == (80, 120)
    assert terrain.surface_height_at(0.0, 0.0) == 0.0
    heights, surface = np.zeros((5, 6)), np.zeros((4, 5), np.uint8)
    with pytest.raises(afford.ShapeError, match="surface"):
        cam.Terrain((0.0, 0.0), 1.0, heights, np.zeros((5, 5), np.uint8))
    bad = surface.copy()
    bad[1, 2] = 7
    with pytest.raises(afford.InvalidParameterError, match=r"surface\[1, 2\]"):
        cam.Terrain((0.0, 0.0), 1.0, heights, bad)
    with pytest.raises(afford.InvalidParameterError, match=r"obstacles\[0\].kind"):
        cam.Terrain((0.0, 0.0), 1.0, heights, surface, [{**obstacles[0], "kind": "rock"}])
    with pytest.raises(afford.InvalidParameterError, match="cell_m"):
        cam.Terrain((0.0, 0.0), -1.0, heights, surface)


def test_camera_refuses_bad_values_by_name() -> None:
    with pytest.raises(afford.InvalidParameterError, match="dropout_base"):
        cam.StereoCamera(dropout_base=1.5)
    with pytest.raises(afford.InvalidParameterError, match="h_fov_rad"):
        cam.StereoCamera(h_fov_rad=float("nan"))
    camera = cam.StereoCamera()
    with pytest.raises(afford.InvalidParameterError, match=r"robot_pose\[4\] \(pitch\)"):
        camera.render(flat_terrain(), (0.0, 0.0, 0.0, 0.0, 2.0, 0.0))
    with pytest.raises(afford.ShapeError, match="robot_pose"):
        camera.render(flat_terrain(), (0.0, 0.0, 0.0))


def test_docstring_examples() -> None:
    result = doctest.testmod(cam, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def test_the_default_camera_is_the_documented_pinhole() -> None:
    """Behaviour, not bookkeeping: the default 256 x 192 camera with a 70 deg field of view,
    0.3 m ahead of and 1.0 m above the base and pitched 20 deg down, sees each valid point of a
    flat terrain along its pixel's pinhole ray."""
    camera = cam.StereoCamera()
    frame = camera.render(flat_terrain(), POSE)
    h, w = frame.shape
    assert (h, w) == (192, 256)
    f = (w / 2) / np.tan(np.radians(70.0) / 2)
    assert camera.focal_px == pytest.approx(f, rel=1e-12)
    np.testing.assert_allclose(frame.origin_m, [0.3, 0.0, 0.2 + 1.0], atol=1e-12)
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    a, b, c = f, w / 2 - (cols + 0.5), h / 2 - (rows + 0.5)  # x forward, y left, z up
    t = np.radians(20.0)
    expected = np.stack([a * np.cos(t) + c * np.sin(t), b, -a * np.sin(t) + c * np.cos(t)], axis=-1)
    expected /= np.linalg.norm(expected, axis=-1, keepdims=True)
    seen = frame.points_m.astype(np.float64) - frame.origin_m
    seen /= np.linalg.norm(seen, axis=-1, keepdims=True)
    valid = frame.valid
    assert valid.mean() > 0.5
    angle = np.arccos(np.clip((seen * expected).sum(-1)[valid], -1.0, 1.0))
    assert np.percentile(angle, 99) < 1e-3, np.percentile(angle, [50, 99, 100])
    # The horizon: rays above it miss the ground, so the top rows are (nearly) empty.
    assert valid[: h // 10].mean() < valid[h // 2 :].mean()


def test_python_defaults_are_read_from_the_core() -> None:
    """The wrappers take their defaults from the core and the bindings require every keyword."""
    from afford import _core

    with pytest.raises(TypeError):
        _core.StereoCamera()  # type: ignore[call-arg]
