"""``afford.cloud.normals(..., organised=(height, width))``: the pixel-rectangle neighbour search
of an organised cloud gives exactly the k-d tree's neighbourhoods, so the same normals bit for
bit as the unorganised call (whose equality with PCL 1.13 is tests/cloud/test_basics.py's), on
the real standard-tabletop Kinect frame and on a small one, for any thread count."""

from __future__ import annotations

import numpy as np
import pytest

import afford
from afford import cloud
from afford.scene import STANDARD_TABLETOP_KINECT as VIEW


def _frame(width: int, height: int) -> tuple[np.ndarray, int, int]:
    scene = afford.Scene.standard_tabletop()
    position, rotation = afford.look_at(VIEW["eye"], VIEW["target"])
    frame = afford.KinectCamera(width=width, height=height).render(scene, position=position, rotation=rotation)
    h, w = frame.shape
    return np.asarray(frame.points(), dtype=np.float64), h, w


def _same(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> None:
    # Bit for bit, NaN rows included (the same float32 results, widened).
    np.testing.assert_array_equal(a[0].view(np.uint64), b[0].view(np.uint64))
    np.testing.assert_array_equal(a[1].view(np.uint64), b[1].view(np.uint64))


def test_the_real_frame_gets_the_unorganised_normals_bit_for_bit() -> None:
    points, h, w = _frame(640, 480)
    assert (h, w) == (480, 640) and np.isfinite(points).all(axis=1).sum() > 200_000
    want = cloud.normals(points, k=16)
    one = cloud.normals(points, k=16, organised=(h, w), threads=1)
    two = cloud.normals(points, k=16, organised=(h, w), threads=2)
    _same(one, want)
    _same(two, want)
    assert np.isfinite(one[0]).all(axis=1).sum() > 200_000


@pytest.mark.parametrize("search", [{"k": 3}, {"k": 40}, {"radius_m": 0.01}, {"radius_m": 0.03}])
def test_a_small_frame_gets_the_unorganised_normals_bit_for_bit(search: dict[str, float]) -> None:
    points, h, w = _frame(96, 72)
    _same(cloud.normals(points, organised=(h, w), **search), cloud.normals(points, **search))
    # The same rows in world coordinates: not a camera-frame cloud, still exact.
    world = points[:, [2, 0, 1]] * np.array([1.0, -1.0, -1.0]) + np.array([0.1, 0.2, 1.4])
    vp = (0.1, 0.2, 1.4)
    _same(cloud.normals(world, viewpoint=vp, organised=(h, w), **search), cloud.normals(world, viewpoint=vp, **search))


def test_bad_organised_shapes_are_named() -> None:
    points, h, w = _frame(96, 72)
    for bad in [(h, w + 1), (0, w), (h * w, 0)]:
        with pytest.raises(afford.InvalidParameterError, match="organised"):
            cloud.normals(points, k=16, organised=bad)
    for bad in [5, "120x160", (1.5, 160), (120, 160, 1), None.__class__]:
        with pytest.raises(TypeError, match="organised"):
            cloud.normals(points, k=16, organised=bad)  # type: ignore[arg-type]
    with pytest.raises(afford.InvalidParameterError, match="k = 2"):
        cloud.normals(points, k=2, organised=(h, w))
