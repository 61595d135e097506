"""Scene primitives: construction, conventions, JSON round trip against the shipped file."""

from __future__ import annotations

import dataclasses
import json
import math
from importlib import resources
from pathlib import Path

import pytest

import afford

STANDARD_JSON = json.loads((resources.files("afford") / "data" / "standard_scene.json").read_text())


def test_primitives_store_normalised_floats() -> None:
    box = afford.Box(size=(1, 2, 3), x=1, y=-2)
    assert box.size == (1.0, 2.0, 3.0) and all(type(v) is float for v in box.size)
    assert (box.x, box.y, box.yaw) == (1.0, -2.0, 0.0)
    sphere = afford.Sphere(radius=0.2, x=0.5, y=0.0)
    assert sphere.radius == 0.2
    cylinder = afford.Cylinder(radius=0.1, length=0.5, x=0.0, y=1.0, yaw=0.3, lying=True)
    assert cylinder.lying and cylinder.length == 0.5


def test_primitives_rest_on_the_ground() -> None:
    assert afford.Box(size=(0.2, 0.3, 0.4), x=1.0, y=2.0)._native.center == (1.0, 2.0, 0.2)
    assert afford.Sphere(radius=0.25, x=0.0, y=0.0)._native.center[2] == 0.25
    assert afford.Cylinder(radius=0.1, length=0.6, x=0, y=0)._native.center[2] == pytest.approx(0.3)
    assert afford.Cylinder(radius=0.1, length=0.6, x=0, y=0, lying=True)._native.center[2] == pytest.approx(0.1)


def test_primitives_are_frozen_and_keyword_only() -> None:
    sphere = afford.Sphere(radius=0.2, x=0.5, y=0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sphere.radius = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        afford.Sphere(0.2, 0.5, 0.0)  # type: ignore[misc]
    assert sphere == afford.Sphere(radius=0.2, x=0.5, y=0.0)
    assert hash(sphere) == hash(afford.Sphere(radius=0.2, x=0.5, y=0.0))


def test_scene_objects_become_a_tuple() -> None:
    objects = [afford.Sphere(radius=0.2, x=1.0, y=0.0), afford.Box(size=(0.2, 0.2, 0.2), x=2.0, y=0.0)]
    scene = afford.Scene(objects=objects)
    assert scene.objects == tuple(objects)
    assert afford.Scene().objects == ()


def test_touching_objects_are_allowed() -> None:
    afford.Scene(objects=[afford.Sphere(radius=0.5, x=0.0, y=0.0), afford.Sphere(radius=0.5, x=1.0, y=0.0)])


def test_standard_scene_matches_the_shipped_file(standard_scene: afford.Scene) -> None:
    assert len(standard_scene.objects) == len(STANDARD_JSON["objects"]) == 10
    for obj, record in zip(standard_scene.objects, STANDARD_JSON["objects"]):
        assert afford.sim.object_kind(obj) == record["kind"]
        assert (obj.x, obj.y) == (record["x"], record["y"])
        for key in ("radius", "length", "yaw", "lying"):
            if key in record:
                assert getattr(obj, key) == record[key]
        if "size" in record:
            assert obj.size == tuple(record["size"])
    assert standard_scene.description == STANDARD_JSON["description"]


def test_json_round_trip(standard_scene: afford.Scene, tmp_path: Path) -> None:
    path = tmp_path / "scene.json"
    standard_scene.save(path)
    again = afford.Scene.load(path)
    assert again == standard_scene
    saved = json.loads(path.read_text())
    assert saved["description"] == STANDARD_JSON["description"]
    for out, record in zip(saved["objects"], STANDARD_JSON["objects"]):
        expected = dict(record)
        if record["kind"] == "cylinder" and not record.get("lying", False):
            expected.setdefault("lying", False)
        assert {k: v for k, v in out.items()} == {k: v for k, v in expected.items() if not (k == "yaw" and v == 0.0)}


def test_from_json_to_json_round_trip_random_scene() -> None:
    from conftest import random_scene

    scene = random_scene(7)
    assert afford.Scene.from_json(scene.to_json()) == scene


def test_yaw_is_an_angle_not_a_range() -> None:
    # any finite yaw is fine; it is not wrapped
    assert afford.Box(size=(1, 1, 1), x=0, y=0, yaw=10 * math.pi).yaw == 10 * math.pi
