"""Household scenes (seeds 001 and 002): supports, fixed scenery, appearance, the new shapes and
compounds; JSON round trip, errors naming the field, and the scanner seeing a mug on a table."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import afford

TABLE_TOP_M = 0.30


def mug(x: float = 1.0, y: float = 0.0, yaw: float = 0.0) -> afford.Compound:
    cup = afford.HollowCylinder(
        outer_radius=0.04,
        height=0.1,
        wall_thickness=0.005,
        bottom_thickness=0.008,
        x=0.0,
        y=0.0,
        color=(0.9, 0.9, 0.85),
        texture=afford.LabelBand(z_min_m=-0.02, z_max_m=0.02, color=(0.8, 0.1, 0.1)),
        seed=3,
    )
    # A handle: a lying capsule pitched upright, beside the cup.
    handle = afford.Capsule(radius=0.006, length=0.06, lying=True, x=0.052, y=0.0, z=0.044, pitch=math.pi / 2)
    return afford.Compound(parts=[cup, handle], x=x, y=y, z=TABLE_TOP_M, yaw=yaw)


def table() -> afford.Compound:
    top = afford.Box(size=(0.6, 0.8, 0.04), x=0.0, y=0.0, z=TABLE_TOP_M - 0.04, color=(0.55, 0.35, 0.2))
    legs = [
        afford.Box(size=(0.04, 0.04, TABLE_TOP_M - 0.04), x=sx * 0.26, y=sy * 0.36)
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    return afford.Compound(parts=[top, *legs], x=1.0, y=0.0, fixed=True)


def household_scene() -> afford.Scene:
    return afford.Scene(
        objects=[
            table(),
            mug(),
            afford.Ellipsoid(semi_axes=(0.04, 0.04, 0.035), x=1.1, y=0.2, z=TABLE_TOP_M, color=(0.7, 0.1, 0.1)),
            afford.Frustum(bottom_radius=0.03, top_radius=0.05, height=0.08, x=0.9, y=-0.2, z=TABLE_TOP_M),
            afford.Sphere(radius=0.1, x=2.5, y=1.0, texture=afford.Checker(cell_m=0.05, color=(1, 1, 1)), seed=7),
        ],
        description="a mug on a table",
    )


def test_new_keywords_store_normalised_values_and_defaults_stay() -> None:
    box = afford.Box(size=(1, 1, 1), x=0, y=0, z=1, color=(1, 0, 0), fixed=True)
    assert (box.z, box.fixed, box.color, box.seed) == (1.0, True, (1.0, 0.0, 0.0), 0)
    assert box._native.center == (0.0, 0.0, 1.5)
    plain = afford.Sphere(radius=0.2, x=0.5, y=0.0)
    assert (plain.z, plain.fixed, plain.color, plain.texture) == (0.0, False, (0.5, 0.5, 0.5), afford.Uniform())
    assert hash(plain) == hash(afford.Sphere(radius=0.2, x=0.5, y=0.0))
    assert afford.Ellipsoid(semi_axes=(0.1, 0.2, 0.3), x=0, y=0)._native.center == (0.0, 0.0, 0.3)
    assert afford.Capsule(radius=0.1, length=0.5, x=0, y=0, lying=True)._native.center[2] == pytest.approx(0.1)
    assert afford.Frustum(bottom_radius=0.1, top_radius=0.0, height=0.4, x=0, y=0, z=0.5)._native.center[2] == 0.7


def test_a_household_scene_round_trips_through_json(tmp_path: Path) -> None:
    scene = household_scene()
    path = tmp_path / "kitchen.json"
    scene.save(path)
    record = json.loads(path.read_text())
    assert record["schema"] == 3
    assert [o["kind"] for o in record["objects"]] == ["compound", "compound", "ellipsoid", "frustum", "sphere"]
    assert record["objects"][0]["fixed"] is True
    assert record["objects"][1]["parts"][0]["texture"]["kind"] == "label_band"
    again = afford.Scene.load(path)
    assert again == scene
    assert again.objects[1].parts[1].pitch == pytest.approx(math.pi / 2)
    # Old scenes still write schema 2.
    assert json.loads(afford.Scene(objects=[afford.Sphere(radius=0.2, x=1, y=0)]).to_json())["schema"] == 2


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda: afford.HollowCylinder(outer_radius=0.04, height=0.1, wall_thickness=-0.001, bottom_thickness=0.01, x=0, y=0),
            "invalid wall_thickness = -0.001: must be in (0, outer_radius = 0.04)",
        ),
        (
            lambda: afford.HollowCylinder(outer_radius=0.04, height=0.1, wall_thickness=0.04, bottom_thickness=0.01, x=0, y=0),
            "invalid wall_thickness = 0.04: must be in (0, outer_radius = 0.04)",
        ),
        (
            lambda: afford.HollowCylinder(outer_radius=0.04, height=0.1, wall_thickness=0.01, bottom_thickness=0.1, x=0, y=0),
            "invalid bottom_thickness = 0.1: must be in (0, height = 0.1)",
        ),
        (
            lambda: afford.Frustum(bottom_radius=0.1, top_radius=-0.01, height=0.1, x=0, y=0),
            "invalid top_radius = -0.01: must be in [0, 100]",
        ),
        (
            lambda: afford.Capsule(radius=0.1, length=0.1, x=0, y=0),
            "invalid length = 0.1: a capsule's length (tip to tip) must be at least 2 * radius = 0.2",
        ),
        (lambda: afford.Compound(parts=[], x=0, y=0), "invalid parts = []: a compound needs at least one part"),
        (lambda: afford.Box(size=(1, 1, 1), x=0, y=0, color=(0, 1.5, 0)), "invalid color.g = 1.5: must be in [0, 1]"),
        (
            lambda: afford.Sphere(radius=0.1, x=0, y=0, texture=afford.Noise(scale_m=0.01, amplitude=3)),
            "invalid texture.amplitude = 3: must be in [0, 1]",
        ),
        (
            lambda: afford.Compound(parts=[afford.Sphere(radius=0.1, x=0, y=0, fixed=True)], x=0, y=0),
            "invalid parts[0].fixed = true: parts move with their compound: set fixed on the compound",
        ),
        (
            lambda: afford.Scene(objects=[afford.Box(size=(1, 1, 1), x=0, y=0, pitch=0.1)]),
            "invalid objects[0].pitch = 0.1: only a compound's parts may be tilted: wrap the shape in a Compound",
        ),
    ],
)
def test_bad_values_name_the_field(make: object, message: str) -> None:
    with pytest.raises(afford.InvalidParameterError) as info:
        make()  # type: ignore[operator]
    assert str(info.value) == message
    assert isinstance(info.value, ValueError)


def test_bad_types_and_unknown_texture_kinds() -> None:
    with pytest.raises(TypeError):
        afford.Sphere(radius=0.1, x=0, y=0, texture="stripes")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        afford.Compound(parts=[afford.Scene()], x=0, y=0)
    text = '{"objects": [{"kind": "sphere", "radius": 0.1, "x": 0, "y": 0, "texture": {"kind": "plaid"}}]}'
    with pytest.raises(afford.ParseError, match=r"objects\[0\]\.texture: unknown variant `plaid`"):
        afford.Scene.from_json(text)
    with pytest.raises(afford.InvalidParameterError, match="unknown variant `w`"):
        afford.Sphere(radius=0.1, x=0, y=0, texture=afford.Stripes(period_m=0.1, color=(1, 1, 1), axis="w"))


def test_objects_resting_on_a_table_touch_it_but_sinking_into_it_overlaps() -> None:
    household_scene()
    sunk = afford.Box(size=(0.1, 0.1, 0.1), x=1.0, y=0.3, z=TABLE_TOP_M - 0.01)
    with pytest.raises(afford.SceneError):
        afford.Scene(objects=[table(), sunk])


def test_the_scanner_sees_the_mug_on_the_table_at_the_right_range() -> None:
    scene = household_scene()
    scanner = afford.Scanner()
    image = scanner.scan(scene)
    reference = scanner.scan(scene, path="reference")
    assert np.array_equal(image.hit, reference.hit)
    assert np.max(np.abs(image.ranges - reference.ranges)) <= 1e-4
    config = scanner
    origin = np.array([config.mount_forward_m, 0.0, config.mount_height_m])
    rows, cols = np.nonzero(image.object_index == 1)
    assert rows.size > 100, "the mug is in view"
    checked = 0
    for r, c in zip(rows, cols):
        pitch = config.pitch_top_rad - (r + 0.5) * config.v_fov_rad / config.height
        yaw = config.h_fov_rad / 2 - (c + 0.5) * config.h_fov_rad / config.width
        d = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), math.sin(pitch)])
        # Independent oracle: the ray against the cup's outer wall (axis at (1, 0), radius 4 cm).
        o = origin - np.array([1.0, 0.0, 0.0])
        a, b, cc = d[0] ** 2 + d[1] ** 2, o[0] * d[0] + o[1] * d[1], o[0] ** 2 + o[1] ** 2 - 0.04**2
        disc = b * b - a * cc
        if disc <= 0:
            continue
        t = (-b - math.sqrt(disc)) / a
        z = origin[2] + t * d[2]
        if TABLE_TOP_M + 0.001 < z < TABLE_TOP_M + 0.099:  # the outer wall, not the rim or handle
            assert image.ranges[r, c] == pytest.approx(t, abs=1e-5)
            checked += 1
    assert checked > 50
