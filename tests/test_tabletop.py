"""afford.tabletop: seed 002's localisation and description, checked against the ground truth
and against whole-image renders."""

from __future__ import annotations

import numpy as np
import pytest

import afford
from afford import objects as O
from afford import tabletop as T
from afford.exceptions import InvalidParameterError


@pytest.fixture(scope="module")
def rig() -> afford.CameraRig:
    return afford.CameraRig()


def _view(name: str, elevation: float, yaw: float):
    obj = next(o for o in O.object_set() if o.name == name)
    scene = O.turntable_scene(obj, yaw=yaw)
    position, rotation = O.view_pose(obj, elevation)
    return obj, scene, position, rotation


@pytest.mark.parametrize(("name", "elevation"), [("coffee_mug_2", 30.0), ("cereal_box_1", 60.0), ("banana_3", 45.0)])
def test_localise_finds_the_object_and_its_hd_box_matches_the_truth(rig, name, elevation) -> None:
    obj, scene, position, rotation = _view(name, elevation, 0.4)
    kinect, hd = rig.render(scene, position=position, rotation=rotation, seed=5)
    found = T.localise(kinect, rig)
    assert found, name
    target = np.asarray(rotation).T @ (np.asarray(O.view_target(obj)) - np.asarray(position))
    best = min(found, key=lambda c: np.linalg.norm(c.centroid - target))
    truth = T.hd_box_of(hd.object_index, len(scene.objects) - 1)
    assert truth is not None
    assert T.box_iou(best.hd_box, truth) >= 0.7, (best.hd_box, truth)
    # The Kinect box holds the object's own pixels (ground truth) but for those within the
    # plane's 2 cm of the table top, which RANSAC takes as the table's.
    height = np.asarray(kinect.points_world(), dtype=np.float64)[:, 2].reshape(np.asarray(kinect.depth).shape)
    mine = (np.asarray(kinect.object_index) == len(scene.objects) - 1) & (height > 0.75 + 0.025)
    rows, cols = np.nonzero(mine)
    u0, v0, u1, v1 = best.kinect_box
    inside = (cols >= u0) & (cols <= u1) & (rows >= v0) & (rows <= v1)
    assert inside.mean() >= 0.97


def test_an_hd_window_is_the_same_pixels_as_the_whole_image(rig) -> None:
    _obj, scene, position, rotation = _view("soda_can_3", 45.0, 1.1)
    whole = rig.render(scene, position=position, rotation=rotation).color
    window = (500, 250, 799, 649)
    part = T.render_hd_window(rig, scene, window, position=position, rotation=rotation)
    x0, y0, x1, y1 = window
    np.testing.assert_array_equal(np.asarray(part.rgb), np.asarray(whole.rgb)[y0:y1 + 1, x0:x1 + 1])
    np.testing.assert_array_equal(np.asarray(part.object_index), np.asarray(whole.object_index)[y0:y1 + 1, x0:x1 + 1])


def test_describe_reads_the_same_crop_from_a_window_as_from_the_whole_image(rig) -> None:
    _obj, scene, position, rotation = _view("food_box_2", 45.0, 0.7)
    kinect, hd = rig.render(scene, position=position, rotation=rotation, seed=2)
    obj = T.localise(kinect, rig)[0]
    window = T.hd_window(rig.color.intrinsics, obj.hd_box)
    part = T.render_hd_window(rig, scene, window, position=position, rotation=rotation)
    whole = T.describe(obj, hd.rgb)
    windowed = T.describe(obj, part.rgb, hd_origin=window[:2])
    assert whole.shape == (T.DESCRIPTOR_DIMS["2d"] + T.DESCRIPTOR_DIMS["vfh"],)
    np.testing.assert_array_equal(whole, windowed)


def test_describe_in_one_native_call_equals_the_kernels_one_after_another(rig) -> None:
    # The joint call runs the 2D and 3D halves side by side; the values must be the public
    # kernels' bit for bit (seed 002's recognition report is computed from them).
    for name, elevation, distance in (("food_box_2", 45.0, 0.7), ("soda_can_1", 30.0, 0.8)):
        _obj, scene, position, rotation = _view(name, elevation, distance)
        kinect, hd = rig.render(scene, position=position, rotation=rotation, seed=3)
        obj = T.localise(kinect, rig)[0]
        got = T.describe(obj, hd.rgb)
        want = T._describe_reference(obj, hd.rgb)
        assert got.dtype == want.dtype == np.float64
        np.testing.assert_array_equal(got.view(np.uint64), want.view(np.uint64))


def test_localise_in_one_native_call_equals_the_kernels_one_after_another(rig) -> None:
    # Same candidates bit for bit: points, Kinect boxes, depths and HD boxes.
    for name, elevation, distance, seed in (("cereal_box_1", 30.0, 0.8, 4), ("coffee_mug_2", 60.0, 0.7, 5)):
        _obj, scene, position, rotation = _view(name, elevation, distance)
        kinect = rig.kinect.render(scene, position=position, rotation=rotation, seed=seed)
        got, want = T.localise(kinect, rig), T._localise_reference(kinect, rig)
        assert len(got) == len(want) >= 1
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g.points.view(np.uint64), w.points.view(np.uint64))
            assert (g.kinect_box, g.hd_box) == (w.kinect_box, w.hd_box)
            assert g.depth_m == w.depth_m


def test_localise_on_the_standard_tabletop_equals_the_kernels_on_1_and_2_threads(rig) -> None:
    # The frame `afford bench perception` times (several objects, a table, the floor beyond):
    # the native call from the depth image equals the public kernels one after another.
    from afford.scene import STANDARD_TABLETOP_KINECT as view

    position, rotation = afford.look_at(view["eye"], view["target"])
    kinect = rig.kinect.render(afford.Scene.standard_tabletop(), position=position, rotation=rotation)
    want = T._localise_reference(kinect, rig)
    assert len(want) >= 5
    for threads in (1, 2):
        got = T.localise(kinect, rig, threads=threads)
        assert len(got) == len(want)
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g.points.view(np.uint64), w.points.view(np.uint64))
            assert (g.kinect_box, g.hd_box, g.depth_m) == (w.kinect_box, w.hd_box, w.depth_m)


def test_box_iou_equals_the_pixel_count_iou() -> None:
    rng = np.random.default_rng(1)
    def box():
        (x0, x1), (y0, y1) = np.sort(rng.integers(0, 30, 2)), np.sort(rng.integers(0, 30, 2))
        return (float(x0), float(y0), float(x1), float(y1))

    for _ in range(50):
        a, b = box(), box()
        grid_a = np.zeros((32, 32), bool)
        grid_b = np.zeros((32, 32), bool)
        grid_a[int(a[1]):int(a[3]) + 1, int(a[0]):int(a[2]) + 1] = True
        grid_b[int(b[1]):int(b[3]) + 1, int(b[0]):int(b[2]) + 1] = True
        assert T.box_iou(a, b) == pytest.approx((grid_a & grid_b).sum() / (grid_a | grid_b).sum())


def test_bad_input_is_named(rig) -> None:
    with pytest.raises(InvalidParameterError, match="voxel"):
        T.localise(None, rig, voxel=0.01)
    with pytest.raises(InvalidParameterError, match="box"):
        T.hd_window(rig.color.intrinsics, (5000.0, 5000.0, 5100.0, 5100.0))
