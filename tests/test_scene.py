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
        assert {k: v for k, v in out.items()} == {k: v for k, v in expected.items() if not (k == "yaw" and v == 0.0)}


def test_from_json_to_json_round_trip_random_scene() -> None:
    from conftest import random_scene

    scene = random_scene(7)
    assert afford.Scene.from_json(scene.to_json()) == scene


def test_yaw_is_an_angle_not_a_range() -> None:
    # any finite yaw is fine; it is not wrapped
    assert afford.Box(size=(1, 1, 1), x=0, y=0, yaw=10 * math.pi).yaw == 10 * math.pi


# --- issue 18 item 2: the scene-file format ---------------------------------------------------


def _parse_error(text: str) -> str:
    with pytest.raises(afford.ParseError) as info:
        afford.Scene.from_json(text)
    message = str(info.value)
    assert message.startswith("could not parse scene JSON: ")
    return message.removeprefix("could not parse scene JSON: ")


def test_saved_files_carry_the_schema_and_the_description(tmp_path: Path) -> None:
    scene = afford.Scene(objects=[afford.Sphere(radius=0.2, x=1.0, y=0.0)], description="one ball")
    scene.save(tmp_path / "s.json")
    record = json.loads((tmp_path / "s.json").read_text())
    assert record == {"schema": 2, "description": "one ball", "objects": [{"kind": "sphere", "radius": 0.2, "x": 1.0, "y": 0.0}]}
    assert afford.Scene.load(tmp_path / "s.json") == scene
    assert afford.Scene.load(tmp_path / "s.json").description == "one ball"


def test_old_files_without_schema_still_load() -> None:
    # The shipped standard scene predates the schema field and has a "scanner" object.
    assert "schema" not in STANDARD_JSON and "scanner" in STANDARD_JSON
    assert len(afford.Scene.standard().objects) == 10
    old = '{"objects": [{"kind": "box", "size": [0.3, 0.3, 0.3], "x": 1.0, "y": 0.0, "yaw": 0.25}]}'
    (box,) = afford.Scene.from_json(old).objects
    assert isinstance(box, afford.Box) and box.yaw == 0.25


def test_a_misspelt_key_is_refused_naming_it_and_the_object() -> None:
    text = json.dumps({"objects": [
        {"kind": "sphere", "radius": 0.1, "x": 3.0, "y": 0.0},
        {"kind": "box", "size": [0.2, 0.2, 0.2], "x": 1.0, "y": 0.0, "yaww": 1.0},
    ]})
    assert _parse_error(text) == 'objects[1] (a box): unknown key "yaww" (expected one of: kind, size, x, y, z, yaw, fixed, color, texture, seed)'
    assert _parse_error('{"objects": [], "object": []}') == (
        'the scene: unknown key "object" (expected one of: schema, description, scanner, objects)'
    )
    assert _parse_error('{"objects": [{"kind": "cylinder", "radius": 0.1, "length": 0.5, "x": 1, "y": 0, "lyng": true}]}').startswith(
        'objects[0] (a cylinder): unknown key "lyng"'
    )


def test_a_top_level_list_says_a_scene_is_an_object_with_objects() -> None:
    assert _parse_error('[{"kind": "sphere", "radius": 0.1, "x": 1, "y": 0}]') == (
        'a scene is a JSON object {"schema": 3, "objects": [...]}, got a list'
    )
    assert _parse_error("{}") == 'the scene has no "objects" list'


def test_nan_and_infinity_are_named_not_a_column_number_alone() -> None:
    message = _parse_error('{"objects": [{"kind": "sphere", "radius": 0.1, "x": NaN, "y": 0}]}')
    assert message == "NaN at line 1 column 53 is not a JSON number: scene values must be finite numbers"
    assert _parse_error('{"objects": [{"kind": "sphere", "radius": Infinity, "x": 0, "y": 0}]}').startswith("Infinity at line 1")
    assert _parse_error('{"objects": [{"kind": "sphere", "radius": -Infinity, "x": 0, "y": 0}]}').startswith("-Infinity at line 1")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('{"objects": [{"kind": "sphere", "radius": 0.1, "x": "1.0", "y": 0}]}', 'objects[0].x must be a number, got the string "1.0"'),
        ('{"objects": [{"kind": "sphere", "radius": 0.1, "y": 0}]}', "objects[0].x is missing (expected a number)"),
        ('{"objects": [{"kind": "box", "size": [1, 2], "x": 0, "y": 0}]}', "objects[0].size must be a list of 3 numbers [lx, ly, lz], got a list of 2"),
        ('{"objects": [{"kind": "box", "size": [1, null, 2], "x": 0, "y": 0}]}', "objects[0].size.ly must be a number, got null"),
        ('{"objects": [{"radius": 0.1, "x": 0, "y": 0}]}', 'objects[0].kind is missing (expected "box", "sphere", "upright_cylinder", "lying_cylinder", "ellipsoid", "upright_capsule", "lying_capsule", "hollow_cylinder", "frustum" or "compound")'),
        ('{"objects": [{"kind": "cylindre", "x": 0, "y": 0}]}', 'objects[0].kind = "cylindre" is not a kind (expected "box", "sphere", "upright_cylinder", "lying_cylinder", "ellipsoid", "upright_capsule", "lying_capsule", "hollow_cylinder", "frustum" or "compound")'),
        ('{"objects": [{"kind": "lying_cylinder", "radius": 0.1, "length": 0.5, "x": 0, "y": 0, "lying": true}]}', 'objects[0] (a cylinder): unknown key "lying" (expected one of: kind, radius, length, x, y, z, yaw, fixed, color, texture, seed)'),
        ('{"objects": [3]}', 'objects[0] must be an object like {"kind": "sphere", ...}, got the number 3'),
        ('{"objects": {"kind": "sphere"}}', "objects must be a list of objects, got an object"),
        ('{"schema": "1", "objects": []}', 'schema must be an integer 1 to 3, got the string "1"'),
        ('{"schema": 4, "objects": []}', "schema = 4 is newer than this afford reads (schema 3); upgrade afford"),
        ('{"description": 5, "objects": []}', "description must be a string, got the number 5"),
        ('{"objects": [', "not valid JSON: EOF while parsing a list at line 1 column 13"),
    ],
)
def test_parse_errors_say_what_was_expected_where(text: str, expected: str) -> None:
    assert _parse_error(text) == expected


def test_scene_repr_is_one_line() -> None:
    assert repr(afford.Scene.standard()).count("\n") == 0
    scene = afford.Scene(objects=[afford.Sphere(radius=0.1, x=1, y=0), afford.Sphere(radius=0.1, x=2, y=0),
                                  afford.Box(size=(0.2, 0.2, 0.2), x=3, y=0)])
    assert repr(scene) == "Scene(3 objects: 2 sphere, 1 box)"
    assert repr(afford.Scene()) == "Scene(no objects)"
