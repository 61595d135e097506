"""Every bad input of issue 2 item 6 raises the right exception, naming the parameter and value."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import afford
import afford.learn

INF, NAN = math.inf, math.nan


def test_exception_tree() -> None:
    for cls in (afford.InvalidParameterError, afford.SceneError, afford.ShapeError, afford.ParseError, afford.DatasetError):
        assert issubclass(cls, afford.AffordError) and issubclass(cls, ValueError)
    assert issubclass(afford.InvalidTypeError, afford.AffordError) and issubclass(afford.InvalidTypeError, TypeError)
    assert issubclass(afford.DTypeError, afford.InvalidTypeError)
    assert issubclass(afford.CorruptShardError, afford.DatasetError) and issubclass(afford.DatasetLockedError, afford.DatasetError)
    assert issubclass(afford.StorageError, afford.AffordError) and issubclass(afford.StorageError, OSError)
    # Every class of afford.exceptions is exported from afford itself.
    assert set(afford.exceptions.__all__) <= set(afford.__all__)


# --- issue 18 item 3: every bad type is an InvalidTypeError naming parameter, value and type ---


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: afford.Box(size=(0.4, 0.4, 0.3), x="1.0", y=0), "x must be a real number, got '1.0' (str)"),
        (lambda: afford.Sphere(radius=0.2, x=None, y=0), "x must be a real number, got None (NoneType)"),
        (lambda: afford.Scene(objects=["s"]), "objects[0] must be an afford scene object (afford.Box, afford.Sphere, afford.Cylinder, afford.Ellipsoid, afford.Capsule, afford.HollowCylinder, afford.Frustum or afford.Compound), got 's' (str)"),
        (lambda: afford.Box(size=None, x=0, y=0), "size must be three numbers (lx, ly, lz), got None (NoneType)"),
        (lambda: afford.Cylinder(radius=0.1, length=0.5, x=0, y=0, lying=1), "lying must be a bool, got 1 (int)"),
        (lambda: afford.Sphere(radius=True, x=0, y=0), "radius must be a real number, got True (bool)"),
        (lambda: afford.Scene.from_json(b"{}"), "text must be a str, got b'{}' (bytes)"),
    ],
)
def test_the_issues_bad_types_are_invalid_type_errors(make: Callable[[], Any], message: str) -> None:
    with pytest.raises(afford.InvalidTypeError) as info:
        make()
    assert str(info.value) == message
    assert isinstance(info.value, TypeError) and isinstance(info.value, afford.AffordError)


def test_bad_types_through_the_bindings_name_parameter_and_value() -> None:
    # Arguments the wrappers hand to afford._core as they are: PyO3's TypeError is re-raised.
    with pytest.raises(afford.InvalidTypeError) as info:
        afford.Scanner(h_fov_rad="wide")
    assert str(info.value).startswith("invalid type for h_fov_rad = 'wide': ")
    scanner, scene = afford.Scanner(width=60, height=60), afford.Scene.standard()
    with pytest.raises(afford.InvalidTypeError) as info:
        scanner.scan(scene, (0.0, 0.0, 0.0), noise_std_m="0.1")
    assert str(info.value).startswith("invalid type for noise_std_m = '0.1': ")
    with pytest.raises(afford.InvalidTypeError, match=r"^invalid type for path = 3: "):
        scanner.scan(scene, (0.0, 0.0, 0.0), path=3)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: afford.camera.StereoCamera(baseline_m="0.12"), ["baseline_m", "'0.12'", "real number"]),
        (lambda: afford.camera.StereoCamera(seed=1.5), ["seed", "1.5", "an int"]),
        (lambda: afford.camera.StereoCamera().render("terrain", (0, 0, 0, 0, 0, 0)), ["terrain", "'terrain'", "OutdoorWorld"]),
        (lambda: afford.camera.patch_features_of(None), ["frame", "None", "CameraFrame"]),  # type: ignore[arg-type]
        (lambda: afford.sim.OutdoorWorld(scenario=3), ["scenario", "3", "a str"]),  # type: ignore[arg-type]
        (lambda: afford.sim.OutdoorWorld().step("0.5", 0.0, 1.0), ["v_m_s", "'0.5'", "real number"]),
        (lambda: afford.sim.TraversabilityWorld.random(seed=0, kinds="box"), ["kinds", "'box'"]),
        (lambda: afford.features.traversability("image"), ["image", "'image'", "RangeImage"]),
        (lambda: afford.features.patch_grid("192", 256), ["height", "'192'", "an int"]),
        (lambda: afford.sim.TraversabilityWorld.random(seed="1"), ["seed", "'1'", "an int"]),
        (lambda: afford.sim.TraversabilityWorld.random(seed=1, n_objects=2.0), ["n_objects", "2.0", "an int"]),
        (lambda: afford.sim.TraversabilityWorld(objects=[]).try_action(3), ["name", "3", "a str"]),
        (lambda: afford.learn.ReliefF(n_neighbors="3").fit(np.zeros((10, 3)), np.arange(10) % 2), ["n_neighbors", "'3'", "an int"]),
        (lambda: afford.features.patches(np.zeros((24, 24, 3)), np.ones((24, 24), dtype=int), np.zeros((24, 24))), ["valid", "bool"]),
    ],
)
def test_bad_types_in_camera_sim_and_features(make: Callable[[], Any], words: list[str]) -> None:
    _raises(afford.InvalidTypeError, make, *words)


def _raises(exc: type[BaseException], fn: Callable[[], Any], *words: str) -> None:
    with pytest.raises(exc) as info:
        fn()
    message = str(info.value)
    for word in words:
        assert word in message, f"{word!r} not in {message!r}"


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: afford.Sphere(radius=NAN, x=0, y=0), ["radius", "NaN"]),
        (lambda: afford.Sphere(radius=INF, x=0, y=0), ["radius", "inf"]),
        (lambda: afford.Sphere(radius=-0.1, x=0, y=0), ["radius", "-0.1"]),
        (lambda: afford.Sphere(radius=0.0, x=0, y=0), ["radius", "0"]),
        (lambda: afford.Sphere(radius=1e3, x=0, y=0), ["radius", "1000"]),
        (lambda: afford.Box(size=(0.2, -1.0, 0.2), x=0, y=0), ["size.ly", "-1"]),
        (lambda: afford.Box(size=(NAN, 0.2, 0.2), x=0, y=0), ["size.lx", "NaN"]),
        (lambda: afford.Box(size=(0.2, 0.2, INF), x=0, y=0), ["size.lz", "inf"]),
        (lambda: afford.Box(size=(0.2, 0.2, 0.2), x=NAN, y=0), ["x", "NaN"]),
        (lambda: afford.Box(size=(0.2, 0.2, 0.2), x=0, y=1e6), ["y", "1000000"]),
        (lambda: afford.Box(size=(0.2, 0.2, 0.2), x=0, y=0, yaw=INF), ["yaw", "inf"]),
        (lambda: afford.Cylinder(radius=0.1, length=-2, x=0, y=0), ["length", "-2"]),
        (lambda: afford.Cylinder(radius=INF, length=0.5, x=0, y=0, lying=True), ["radius", "inf"]),
    ],
)
def test_bad_object_values(make: Callable[[], Any], words: list[str]) -> None:
    _raises(afford.InvalidParameterError, make, *words)


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: afford.Sphere(radius="big", x=0, y=0), ["radius"]),
        (lambda: afford.Box(size=(0.2, 0.2, 0.2), x="1", y=0), ["x"]),
        (lambda: afford.Box(size=("a", "b", "c"), x=0, y=0), ["size", "<U1"]),
        (lambda: afford.Cylinder(radius=0.1, length=0.5, x=0, y=0, lying="yes"), ["lying", "str"]),
        (lambda: afford.Scene(objects=[afford.Sphere(radius=0.1, x=0, y=0), "box"]), ["objects[1]", "str"]),
        (lambda: afford.Scene(objects=3), ["objects", "int"]),
        (lambda: afford.Scene(objects=[], description=3), ["description"]),
    ],
)
def test_bad_object_types(make: Callable[[], Any], words: list[str]) -> None:
    _raises(afford.InvalidTypeError, make, *words)


def test_patch_grid_of_zero_patch_size_is_a_value_error() -> None:
    _raises(afford.InvalidParameterError, lambda: afford.features.patch_grid(192, 256, 0), "patch_size", "0")


def test_box_size_of_wrong_length() -> None:
    _raises(afford.ShapeError, lambda: afford.Box(size=(0.2, 0.2), x=0, y=0), "size", "(2,)")


def test_overlapping_objects() -> None:
    objects = [
        afford.Sphere(radius=0.3, x=1.0, y=0.0),
        afford.Box(size=(0.2, 0.2, 0.2), x=3.0, y=0.0),
        afford.Box(size=(0.4, 0.4, 0.4), x=1.2, y=0.1),
    ]
    _raises(afford.SceneError, lambda: afford.Scene(objects=objects), "objects[0]", "objects[2]", "overlap")


def test_out_of_range_object_in_a_scene_file() -> None:
    text = '{"objects": [{"kind": "sphere", "radius": 0.2, "x": 1e9, "y": 0}]}'
    _raises(afford.InvalidParameterError, lambda: afford.Scene.from_json(text), "objects[0].x", "1000000000")


def test_unparsable_scene_file() -> None:
    _raises(afford.ParseError, lambda: afford.Scene.from_json("{not json"), "scene JSON")
    _raises(afford.ParseError, lambda: afford.Scene.from_json('{"objects": [{"kind": "cone", "x": 0, "y": 0}]}'), "cone")


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"width": 0}, ["width", "0"]),
        ({"height": 0}, ["height", "0"]),
        ({"width": 100_000}, ["width", "100000"]),
        ({"height": 10**30}, ["height"]),
        ({"width": -5}, ["width", "-5"]),
        ({"h_fov_rad": 0.0}, ["h_fov_rad", "0"]),
        ({"h_fov_rad": -1.0}, ["h_fov_rad", "-1"]),
        ({"h_fov_rad": 2 * math.pi + 0.01}, ["h_fov_rad", "6.29"]),
        ({"h_fov_rad": NAN}, ["h_fov_rad", "NaN"]),
        ({"v_fov_rad": 0.0}, ["v_fov_rad", "0"]),
        ({"v_fov_rad": INF}, ["v_fov_rad", "inf"]),
        ({"max_range_m": 0.0}, ["max_range_m", "0"]),
        ({"max_range_m": NAN}, ["max_range_m", "NaN"]),
        ({"pitch_top_rad": 2.0}, ["pitch_top_rad", "2"]),
        ({"mount_height_m": -0.4}, ["mount_height_m", "-0.4"]),
    ],
)
def test_bad_scanner_values(kwargs: dict[str, Any], words: list[str]) -> None:
    _raises(afford.InvalidParameterError, lambda: afford.Scanner(**kwargs), *words)


def test_full_circle_fov_is_allowed() -> None:
    afford.Scanner(width=60, height=60, h_fov_rad=2 * math.pi)


@pytest.mark.parametrize(
    ("kwargs", "word"), [({"width": 72.0}, "width"), ({"height": True}, "height"), ({"h_fov_rad": "wide"}, "h_fov_rad")]
)
def test_bad_scanner_types(kwargs: dict[str, Any], word: str) -> None:
    _raises(afford.InvalidTypeError, lambda: afford.Scanner(**kwargs), word)


def test_scanner_positional_arguments_are_refused() -> None:
    with pytest.raises(TypeError):
        afford.Scanner(720, 720)  # type: ignore[misc]


@pytest.fixture(scope="module")
def tiny() -> tuple[afford.Scanner, afford.Scene]:
    return afford.Scanner(width=60, height=60), afford.Scene.standard()


def test_bad_robot_pose(tiny: tuple[afford.Scanner, afford.Scene]) -> None:
    scanner, scene = tiny
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, (0.0, NAN, 0.0)), "robot_pose.y", "NaN")
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, (INF, 0.0, 0.0)), "robot_pose.x", "inf")
    _raises(afford.ShapeError, lambda: scanner.scan(scene, (0.0, 0.0)), "robot_pose", "(2,)")
    _raises(afford.ShapeError, lambda: scanner.scan(scene, [[0.0, 0.0, 0.0]]), "robot_pose", "(1, 3)")
    _raises(TypeError, lambda: scanner.scan(scene, ("a", "b", "c")), "robot_pose", "dtype")
    _raises(TypeError, lambda: scanner.scan(scene, np.array([1j, 0, 0])), "robot_pose", "complex")
    _raises(TypeError, lambda: scanner.scan("scene", (0.0, 0.0, 0.0)), "scene", "str")


def test_bad_robot_poses(tiny: tuple[afford.Scanner, afford.Scene]) -> None:
    scanner, scene = tiny
    _raises(afford.ShapeError, lambda: scanner.scan_batch(scene, np.zeros((4, 2))), "robot_poses", "(4, 2)")
    _raises(afford.ShapeError, lambda: scanner.scan_batch(scene, np.zeros(3)), "robot_poses", "(3,)")
    _raises(afford.ShapeError, lambda: scanner.scan_batch(scene, np.zeros((2, 3, 1))), "robot_poses")
    _raises(afford.ShapeError, lambda: scanner.scan_batch(scene, [[0, 0, 0], [0, 0]]), "robot_poses")
    _raises(TypeError, lambda: scanner.scan_batch(scene, np.zeros((2, 3), dtype=complex)), "robot_poses", "complex")
    _raises(TypeError, lambda: scanner.scan_batch(scene, np.zeros((2, 3), dtype=bool)), "robot_poses", "bool")
    poses = np.zeros((3, 3))
    poses[2, 1] = NAN
    _raises(afford.InvalidParameterError, lambda: scanner.scan_batch(scene, poses), "robot_poses[2].y", "NaN")


def test_bad_scan_options(tiny: tuple[afford.Scanner, afford.Scene]) -> None:
    scanner, scene = tiny
    pose = (0.0, 0.0, 0.0)
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, pose, path="slow"), "path", "slow")
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, pose, noise_std_m=-0.1), "noise_std_m", "-0.1")
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, pose, noise_std_m=NAN), "noise_std_m", "NaN")
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, pose, noise_seed=-1), "noise_seed", "-1")
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, pose, threads=0), "threads", "0")
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, pose, cells=[(30, 0)]), "cells", "(30, 0)")
    _raises(afford.InvalidParameterError, lambda: scanner.scan(scene, pose, cells=[(-1, 2)]), "cells", "(-1, 2)")
    _raises(afford.ShapeError, lambda: scanner.scan(scene, pose, cells=[1, 2]), "cells", "(2,)")
    _raises(TypeError, lambda: scanner.scan(scene, pose, cells=[(0.5, 1.0)]), "cells", "float")
    _raises(TypeError, lambda: scanner.scan(scene, pose, noise_seed=1.5), "noise_seed", "float")
    odd = afford.Scanner(width=50, height=60)
    _raises(afford.InvalidParameterError, lambda: odd.scan(scene, pose, cells=[(0, 0)]), "cells", "divisible")


def test_bad_feature_inputs(tiny: tuple[afford.Scanner, afford.Scene]) -> None:
    scanner, scene = tiny
    _raises(TypeError, lambda: afford.features.traversability(np.zeros((720, 720))), "image", "ndarray")
    odd = afford.Scanner(width=90, height=60).scan(scene)
    _raises(afford.InvalidParameterError, lambda: afford.features.traversability(odd), "image", "60")
    restricted = scanner.scan(scene, cells=[(0, 0)])
    _raises(afford.InvalidParameterError, lambda: afford.features.traversability(restricted), "image")
    image = scanner.scan(scene)
    _raises(afford.InvalidParameterError, lambda: afford.features.traversability(image, cells=[(0, 30)]), "cells")


def test_range_image_is_not_built_directly() -> None:
    _raises(TypeError, lambda: afford.RangeImage(None), "Scanner.scan")  # type: ignore[arg-type]
