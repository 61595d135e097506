"""The household object set (afford.objects): its design rules, checked on the built set and on
what the Kinect sees of it."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

import afford
from afford import objects as O
from afford.exceptions import InvalidParameterError
from afford.rgbd import RGBD_DEFAULTS
from afford.scene import Checker, LabelBand, Noise, Stripes


@pytest.fixture(scope="module")
def object_set() -> tuple[O.ObjectInstance, ...]:
    return O.object_set()


def _luminance(color: tuple[float, float, float]) -> float:
    r, g, b = color
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def _first(objects, name):
    return next(o for o in objects if o.name == name)


def test_the_set_is_every_category_times_five_named_like_the_washington_set(object_set):
    assert Counter(o.category for o in object_set) == {c: 5 for c in O.CATEGORIES}
    assert len(O.CATEGORIES) >= 10
    assert len({o.name for o in object_set}) == len(object_set)
    assert [o.name for o in object_set[:2]] == ["soda_can_1", "soda_can_2"]


def test_the_same_seed_builds_the_same_set_and_another_seed_another(object_set):
    assert O.object_set(seed=O.OBJECT_SET_SEED) == object_set
    other = O.object_set(seed=O.OBJECT_SET_SEED + 1)
    assert [o.name for o in other] == [o.name for o in object_set]
    assert sum(a.parts != b.parts for a, b in zip(other, object_set)) >= len(object_set) - 5  # soda cans may only differ in texture seed


def test_instances_vary_in_size_within_twenty_percent_except_the_standard_soda_can(object_set):
    for category in O.CATEGORIES:
        heights = np.array([o.height_m for o in object_set if o.category == category])
        if category == "soda_can":
            assert np.ptp(heights) == 0.0
            continue
        assert len(np.unique(heights)) == len(heights), category
        # Every size is a nominal size times a factor in [0.8, 1.2]: the ratio of two is at most 1.5.
        assert heights.max() / heights.min() <= 1.2 / 0.8 + 1e-12, category


def test_soda_cans_share_one_shape_and_differ_in_colour(object_set):
    cans = [o.parts[0] for o in object_set if o.category == "soda_can"]
    assert len({(c.radius, c.length) for c in cans}) == 1
    assert len({c.color for c in cans}) == len(cans)


def test_the_first_mug_carries_the_first_soda_cans_print(object_set):
    can = _first(object_set, "soda_can_1").parts[0]
    cup = _first(object_set, "coffee_mug_1").parts[0]
    assert isinstance(cup, afford.HollowCylinder) and isinstance(can, afford.Cylinder)
    assert cup.color == can.color
    assert isinstance(cup.texture, LabelBand) and cup.texture == can.texture


def test_no_surface_is_dark_enough_for_the_kinect_to_drop_it(object_set):
    """The darkest albedo of every part (its print colour too; noise darkens by its amplitude)
    stays above the Kinect's black-surface threshold."""
    threshold = RGBD_DEFAULTS["kinect_effects"]["black_albedo"]
    for o in object_set:
        for part in o.parts:
            colors = [part.color]
            if isinstance(part.texture, (Stripes, Checker, LabelBand)):
                colors.append(part.texture.color)
            darken = 1.0 - part.texture.amplitude if isinstance(part.texture, Noise) else 1.0
            for color in colors:
                assert _luminance(color) * darken > threshold, (o.name, color)


@pytest.mark.parametrize("elevation_deg", O.VIEW_ELEVATIONS_DEG)
def test_every_instance_stands_on_the_turntable_inside_its_stated_footprint(object_set, elevation_deg):
    """What the Kinect sees of each object (exact depth) lies inside the cylinder its metadata
    gives, and reaches close to its stated top: the metadata describes the real geometry."""
    kinect = afford.KinectCamera(noise=False)
    x, y = O.TURNTABLE_XY
    for o in object_set[::3]:
        scene = O.turntable_scene(o, yaw=1.0)
        position, rotation = O.view_pose(o, elevation_deg)
        frame = kinect.render(scene, position=position, rotation=rotation)
        mine = np.asarray(frame.object_index).ravel() == len(scene.objects) - 1
        points = np.asarray(frame.points_world(), dtype=np.float64).reshape(-1, 3)[mine]
        assert len(points) >= 500, o.name
        radial = np.hypot(points[:, 0] - x, points[:, 1] - y)
        top = 0.75 + o.height_m
        assert radial.max() <= o.footprint_radius_m + 1e-3, o.name
        assert points[:, 2].min() >= 0.75 - 1e-3 and points[:, 2].max() <= top + 1e-3, o.name
        assert points[:, 2].max() >= 0.75 + 0.8 * o.height_m, o.name


def test_view_pose_looks_at_the_objects_mid_height_from_the_elevation(object_set):
    o = _first(object_set, "cereal_box_1")
    position, rotation = O.view_pose(o, 45.0, distance_m=1.0)
    forward = rotation[:, 2]
    assert math.degrees(math.asin(-forward[2])) == pytest.approx(45.0)
    target = position + 1.0 * forward
    assert target == pytest.approx([*O.TURNTABLE_XY, 0.75 + o.height_m / 2])


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: O.object_set(instances=0), "instances"),
        (lambda: O.object_set(instances=7), "instances"),
        (lambda: O.object_set(seed=-1), "seed"),
        (lambda: O.view_pose(O.object_set()[0], 90.0), "elevation_deg"),
        (lambda: O.view_pose(O.object_set()[0], 30.0, distance_m=0.0), "distance_m"),
    ],
)
def test_bad_arguments_name_the_parameter(call, name):
    with pytest.raises(InvalidParameterError, match=name):
        call()


def test_turntable_scene_refuses_what_is_not_an_instance():
    with pytest.raises(TypeError, match="obj"):
        O.turntable_scene("soda_can_1")
