"""afford.rgbd: the Kinect + HD camera rig of seed 002."""

from __future__ import annotations

import math

import numpy as np
import pytest

import afford
from afford import rgbd

# A 64 x 48 Kinect with the real one's field of view (keeps the tests fast).
SMALL = rgbd.Intrinsics(64, 48, 521.1204 / 10, 520.5478 / 10, (313.4031 + 0.5) / 10 - 0.5, (256.14 + 0.5) / 10 - 0.5)


def test_width_and_height_resize_the_intrinsics() -> None:
    assert rgbd.KINECT_INTRINSICS.resized(64, 48) == pytest.approx(SMALL)
    camera = afford.KinectCamera(width=64, height=48)
    assert camera.intrinsics == pytest.approx(SMALL)
    assert afford.ColorCamera(width=128, height=96).intrinsics[:2] == (128, 96)
    with pytest.raises(afford.InvalidParameterError, match="width"):
        afford.KinectCamera(width=0)


def box_scene() -> afford.Scene:
    return afford.Scene(objects=[afford.Box(size=(0.3, 0.6, 0.5), x=1.5, y=0.0)])


def test_defaults_are_seed_002s_calibration() -> None:
    k = afford.KinectCamera().intrinsics
    assert k == (640, 480, 521.1204, 520.5478, 313.4031, 256.1400)
    c = afford.ColorCamera().intrinsics
    assert c == (1280, 960, 990.2451, 989.2745, 670.8475, 418.1278)
    rig = afford.CameraRig()
    np.testing.assert_array_equal(
        rig.rotation, [[0.9996, -0.0123, -0.0262], [0.0125, 0.9999, 0.0072], [0.0261, -0.0075, 0.9996]]
    )
    np.testing.assert_allclose(rig.translation_m, np.array([14.7016, 40.8244, 0.6894]) / 1000, rtol=1e-12)
    assert afford.KinectCamera().effects["min_depth_m"] == 0.45
    off = afford.KinectCamera(noise=False).effects
    assert off["depth_noise"] == "off" and off["min_depth_m"] == 0.0 and off["edge_dropout"] == 0.0
    # An explicit keyword overrides noise=False.
    assert afford.KinectCamera(noise=False, min_depth_m=0.45).effects["min_depth_m"] == 0.45


def test_frame_shapes_and_dtypes() -> None:
    position, rotation = afford.look_at((0.0, 0.0, 1.0), (1.5, 0.0, 0.25))
    frame = afford.KinectCamera(intrinsics=SMALL).render(box_scene(), position=position, rotation=rotation, seed=3)
    assert isinstance(frame, afford.RgbdFrame)
    assert frame.shape == (48, 64)
    assert frame.depth.shape == (48, 64) and frame.depth.dtype == np.float32
    assert frame.rgb.shape == (48, 64, 3) and frame.rgb.dtype == np.uint8
    assert frame.object_index.shape == (48, 64) and frame.object_index.dtype == np.int32
    assert frame.valid.shape == (48, 64) and frame.valid.dtype == np.bool_
    assert frame.points().shape == (48 * 64, 3) and frame.points().dtype == np.float32
    assert frame.points_world().shape == (48 * 64, 3)
    assert not frame.depth.flags.writeable
    np.testing.assert_array_equal(np.isnan(frame.depth), ~frame.valid)
    np.testing.assert_array_equal(np.isnan(frame.points()).any(axis=1), ~frame.valid.ravel())
    assert set(np.unique(frame.object_index)) <= {0, rgbd.OBJECT_INDEX_FLOOR, rgbd.OBJECT_INDEX_NOTHING}
    assert (frame.object_index == 0).sum() > 50
    # Uniform illumination: the box shows its (uniform) appearance colour exactly, the floor its albedo.
    box_rgb = frame.rgb[frame.object_index == 0]
    assert (box_rgb == box_rgb[0]).all()
    floor = np.round(np.array(rgbd.RGBD_DEFAULTS["floor_albedo"]) * 255)
    np.testing.assert_array_equal(frame.rgb[frame.object_index == -1][0], floor)


def test_look_at_against_the_cross_product_construction() -> None:
    eye, target = np.array([0.3, -0.2, 1.4]), np.array([2.0, 0.7, 0.3])
    position, rotation = afford.look_at(eye, target)
    np.testing.assert_array_equal(position, eye)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    np.testing.assert_allclose(rotation, np.column_stack([right, down, forward]), atol=1e-12)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    assert down[2] < 0  # the image is upright
    with pytest.raises(afford.InvalidParameterError, match="target"):
        afford.look_at((1, 2, 3), (1, 2, 3))
    with pytest.raises(afford.InvalidParameterError, match="up"):
        afford.look_at((0, 0, 0), (0, 0, 1))


def test_points_world_of_a_box_face_lie_on_the_face() -> None:
    # The box's near face is the plane x = 1.35, |y| <= 0.3, 0 <= z <= 0.5.
    position, rotation = afford.look_at((0.0, 0.1, 0.3), (1.5, 0.0, 0.25))
    frame = afford.KinectCamera(noise=False, intrinsics=SMALL).render(box_scene(), position=position, rotation=rotation)
    on_box = (frame.object_index == 0).ravel()
    points = frame.points_world()[on_box]
    assert len(points) > 100
    np.testing.assert_allclose(points[:, 0], 1.35, atol=1e-5)
    assert (np.abs(points[:, 1]) <= 0.3 + 1e-5).all()
    assert ((points[:, 2] >= -1e-5) & (points[:, 2] <= 0.5 + 1e-5)).all()
    # Camera-frame points project back to their pixels and carry the depth as z.
    cam = frame.points().reshape(48, 64, 3)
    v, u = np.nonzero(frame.valid)
    np.testing.assert_allclose(cam[v, u, 2], frame.depth[v, u], rtol=1e-6)
    np.testing.assert_allclose(SMALL.fx * cam[v, u, 0] / cam[v, u, 2] + SMALL.cx, u, atol=1e-3)
    np.testing.assert_allclose(SMALL.fy * cam[v, u, 1] / cam[v, u, 2] + SMALL.cy, v, atol=1e-3)
    # And world = R camera + position.
    world = cam[v, u].astype(np.float64) @ rotation.T + position
    np.testing.assert_allclose(world, frame.points_world().reshape(48, 64, 3)[v, u], atol=1e-5)


def test_noise_off_gives_the_exact_floor_distance() -> None:
    h = 1.2
    position, rotation = afford.look_at((0.0, 0.0, h), (2.0, 0.5, 0.0))
    camera = afford.KinectCamera(noise=False, intrinsics=SMALL)
    frame = camera.render(afford.Scene(objects=[]), position=position, rotation=rotation)
    v, u = np.mgrid[0:48, 0:64]
    rays = np.stack([(u - SMALL.cx) / SMALL.fx, (v - SMALL.cy) / SMALL.fy, np.ones_like(u, dtype=float)], axis=-1)
    dz = rays @ rotation[2]  # world z component of each ray
    expected = np.where(dz < 0, -h / np.where(dz < 0, dz, -1.0), np.nan)
    np.testing.assert_array_equal(np.isnan(frame.depth), np.isnan(expected))
    np.testing.assert_allclose(frame.depth, expected, rtol=1e-6)


def test_the_blind_zone_holds_no_depth_but_the_colour_stays() -> None:
    scene = afford.Scene(objects=[afford.Box(size=(0.2, 3.0, 3.0), x=0.5, y=0.0)])  # face at 0.4 m
    position, rotation = afford.look_at((0.0, 0.0, 1.0), (1.0, 0.0, 1.0))
    frame = afford.KinectCamera(intrinsics=SMALL).render(scene, position=position, rotation=rotation)
    assert (frame.object_index == 0).all()
    assert not frame.valid.any()
    assert (frame.rgb == frame.rgb[0, 0]).all() and frame.rgb[0, 0].any()
    exact = afford.KinectCamera(noise=False, intrinsics=SMALL).render(scene, position=position, rotation=rotation)
    assert exact.valid.all() and exact.depth[24, 32] == pytest.approx(0.4, abs=1e-6)


def test_frames_are_seeded_and_equal_for_any_thread_count_and_path() -> None:
    scene = afford.Scene.standard()
    position, rotation = afford.look_at((-0.5, 0.0, 1.0), (2.0, 0.0, 0.2))
    camera = afford.KinectCamera(intrinsics=SMALL)
    one = camera.render(scene, position=position, rotation=rotation, seed=5, threads=1)
    two = camera.render(scene, position=position, rotation=rotation, seed=5, threads=2)
    np.testing.assert_array_equal(one.depth, two.depth)
    np.testing.assert_array_equal(one.rgb, two.rgb)
    other = camera.render(scene, position=position, rotation=rotation, seed=6)
    assert not np.array_equal(one.depth, other.depth, equal_nan=True)
    exact = afford.KinectCamera(noise=False, intrinsics=SMALL)
    fast = exact.render(scene, position=position, rotation=rotation)
    reference = exact.render(scene, position=position, rotation=rotation, path="reference")
    np.testing.assert_array_equal(fast.valid, reference.valid)
    np.testing.assert_allclose(fast.depth, reference.depth, atol=1e-4)


def test_a_directional_light_shades_lambertian() -> None:
    light = rgbd.Light(direction=(0.0, 0.0, 2.0), diffuse=0.5, ambient=0.25)
    position, rotation = afford.look_at((0.0, 0.0, 1.0), (1.5, 0.0, 0.0))
    frame = afford.ColorCamera(intrinsics=SMALL).render(
        afford.Scene(objects=[]), position=position, rotation=rotation, light=light, floor_color=(0.8, 0.4, 0.2)
    )
    floor = frame.rgb[frame.object_index == -1]
    np.testing.assert_array_equal(floor[0], np.round(np.array([0.8, 0.4, 0.2]) * 0.75 * 255))


def test_the_rig_follows_eqs_3_6_and_3_8_to_3_12() -> None:
    rig = afford.CameraRig()
    R, T = rig.rotation, rig.translation_m
    u, v, z = np.array([100.0, 420.0, 100.0, 420.0]), np.array([200.0, 200.0, 330.0, 330.0]), 1.3
    xk = (u - 313.4031) / 521.1204 * z
    yk = (v - 256.1400) / 520.5478 * z
    xyz1 = np.stack([xk, yk, np.full(4, z), np.ones(4)])
    xc, yc = (np.column_stack([R, T]) @ xyz1)[:2]
    x, y = xc / z * 990.2451 + 670.8475, yc / z * 989.2745 + 418.1278
    want = (x.min(), y.min(), x.max(), y.max())
    assert rig.project_box(100.0, 200.0, 420.0, 330.0, z) == pytest.approx(want, abs=1e-9)
    assert rig.project_pixel(100.0, 200.0, z) == pytest.approx((x[0], y[0]), abs=1e-9)
    # The HD camera's pose puts a world point at R X_k + T (R's nearest rotation: within 1e-3).
    position, rotation = afford.look_at((0.2, 0.0, 1.3), (2.0, 0.4, 0.5))
    pc, rc = rig.color_pose(position=position, rotation=rotation)
    world = np.array([1.8, 0.2, 0.7])
    in_kinect = rotation.T @ (world - position)
    in_color = rc.T @ (world - pc)
    np.testing.assert_allclose(in_color, R @ in_kinect + T, atol=1e-3)
    small = afford.CameraRig(afford.KinectCamera(intrinsics=SMALL), afford.ColorCamera(intrinsics=SMALL))
    frames = small.render(box_scene(), position=position, rotation=rotation, seed=1)
    assert frames.kinect.shape == frames.color.shape == (48, 64)
    np.testing.assert_allclose(frames.color.position, pc)
    with pytest.raises(afford.InvalidParameterError, match="depth_m"):
        rig.project_box(0, 0, 1, 1, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"intrinsics": (64, 48, math.nan, 50.0, 32.0, 24.0)}, "fx"),
        ({"intrinsics": (0, 48, 50.0, 50.0, 32.0, 24.0)}, "width"),
        ({"intrinsics": (64, 48, 50.0, 50.0, math.inf, 24.0)}, "cx"),
        ({"edge_dropout": 2.0}, "edge_dropout"),
        ({"depth_noise": "gauss"}, "depth_noise"),
        ({"max_depth_m": 0.2}, "max_depth_m"),
    ],
)
def test_bad_cameras_are_refused_by_name(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(afford.InvalidParameterError, match=name) as info:
        afford.KinectCamera(**kwargs)  # type: ignore[arg-type]
    assert isinstance(info.value, ValueError)


def test_bad_poses_and_arguments_are_refused_by_name() -> None:
    camera = afford.KinectCamera(intrinsics=SMALL)
    scene = box_scene()
    with pytest.raises(afford.InvalidParameterError, match="position"):
        camera.render(scene, position=(math.nan, 0, 1), rotation=np.eye(3))
    with pytest.raises(afford.InvalidParameterError, match="rotation"):
        camera.render(scene, position=(0, 0, 1), rotation=np.diag([1.0, 1.0, 1.1]))
    with pytest.raises(afford.InvalidParameterError, match="rotation"):
        camera.render(scene, position=(0, 0, 1), rotation=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(afford.ShapeError, match="rotation"):
        camera.render(scene, position=(0, 0, 1), rotation=np.eye(2))
    with pytest.raises(afford.InvalidTypeError, match="scene"):
        camera.render("scene", position=(0, 0, 1), rotation=np.eye(3))  # type: ignore[arg-type]
    with pytest.raises(afford.InvalidTypeError, match="path"):
        camera.render(scene, position=(0, 0, 1), rotation=np.eye(3), path="slow")  # type: ignore[arg-type]
    with pytest.raises(afford.InvalidParameterError, match="floor_albedo"):
        camera.render(scene, position=(0, 0, 1), rotation=np.eye(3), floor_color=(2.0, 0, 0))
    with pytest.raises(afford.InvalidParameterError, match="light.direction"):
        camera.render(scene, position=(0, 0, 1), rotation=np.eye(3), light=rgbd.Light(direction=(0, 0, 0)))
    with pytest.raises(afford.InvalidTypeError, match="intrinsics"):
        afford.KinectCamera(intrinsics=(1, 2))  # type: ignore[arg-type]
    with pytest.raises(afford.InvalidParameterError, match="rotation"):
        afford.CameraRig(rotation=np.ones((3, 3)))


def test_module_lists_its_api() -> None:
    assert dir(rgbd) == sorted(rgbd.__all__)
    for name in ("KinectCamera", "ColorCamera", "CameraRig", "look_at", "RgbdFrame"):
        assert getattr(afford, name) is getattr(rgbd, name)


def test_docstring_examples() -> None:
    import doctest

    result = doctest.testmod(rgbd, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 2 and result.failed == 0
