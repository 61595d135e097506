"""Scene description: primitives resting on flat ground (z = 0).

Conventions (frames right-handed, z up; SI units and radians):

* a sphere's centre is at ``z = radius``;
* a box's centre is at ``z = lz / 2``; ``size = (lx, ly, lz)`` are full extents along its local
  axes, turned about z by ``yaw``;
* an upright cylinder's centre is at ``z = length / 2`` (axis vertical);
* a lying cylinder's centre is at ``z = radius`` with its axis horizontal along ``yaw``
  (``yaw = 0``: axis along x, so a robot facing +x pushes it end-on; ``yaw = pi/2``: the axis
  is across the path and it can roll).

Every class is a frozen, keyword-only dataclass validated at construction by the Rust core
(:mod:`afford._core`), the one place where the rules live: sizes must be finite and in
``(0, 100]`` m, centres finite and within 10 km, and no two objects of a :class:`Scene` may
interpenetrate (touching is allowed).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from importlib import resources
from collections.abc import Sequence
from typing import Any, Union

from afford import _core, _validate

__all__ = ["STANDARD_TABLETOP_KINECT", "Box", "Cylinder", "Scene", "SceneObject", "Sphere"]

STANDARD_TABLETOP_KINECT: dict[str, tuple[float, float, float]] = {"eye": (0.0, 0.0, 1.4), "target": (0.85, 0.0, 0.75)}
"""The Kinect's view of :meth:`Scene.standard_tabletop`, as ``afford.look_at(eye, target)``
arguments (world metres): 1.4 m up, 0.5 m behind the table's near edge, looking down at the
table top (0.75 m) about 35 degrees below the horizontal. Seed 002 gives no head height; its
robot grasps from 1.5 m down to the floor with the head above the gripper, so 1.4 m stands for
it. The scene file records the same pose under ``"scanner"``."""


def _settle(instance: object, native: _core.SceneObject, **values: Any) -> None:
    """Stores the validated native object and the normalised field values."""
    object.__setattr__(instance, "_native", native)
    for name, value in values.items():
        object.__setattr__(instance, name, value)


@dataclass(frozen=True, kw_only=True)
class Box:
    """A box resting on the ground.

    Parameters
    ----------
    size : tuple of 3 float
        Full extents ``(lx, ly, lz)`` in metres, each in ``(0, 100]``.
    x, y : float
        Centre in the world frame (m).
    yaw : float, default 0.0
        Heading about z (rad).

    Raises
    ------
    afford.InvalidParameterError
        A ValueError naming the field, e.g. ``invalid size.lx = -1: must be in (0, 100]``.
    afford.ShapeError
        ``size`` is not three numbers.
    TypeError
        A field of the wrong type.

    Examples
    --------
    >>> import afford
    >>> afford.Box(size=(0.3, 0.4, 0.25), x=1.0, y=0.0).size
    (0.3, 0.4, 0.25)
    """

    size: tuple[float, float, float]
    x: float
    y: float
    yaw: float = 0.0
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        native = _core.SceneObject.box(
            size=_validate.size3("size", self.size),
            x=_validate.real("x", self.x),
            y=_validate.real("y", self.y),
            yaw=_validate.real("yaw", self.yaw),
        )
        _settle(self, native, size=native.size, x=native.x, y=native.y, yaw=native.yaw)


@dataclass(frozen=True, kw_only=True)
class Sphere:
    """A sphere resting on the ground (centre at ``z = radius``).

    Parameters
    ----------
    radius : float
        Radius (m), in ``(0, 100]``.
    x, y : float
        Centre in the world frame (m).

    Raises
    ------
    afford.InvalidParameterError
        A ValueError naming the field.
    TypeError
        A field of the wrong type.
    """

    radius: float
    x: float
    y: float
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        native = _core.SceneObject.sphere(
            radius=_validate.real("radius", self.radius), x=_validate.real("x", self.x), y=_validate.real("y", self.y)
        )
        _settle(self, native, radius=native.radius, x=native.x, y=native.y)


@dataclass(frozen=True, kw_only=True)
class Cylinder:
    """A cylinder resting on the ground, upright or lying on its side.

    Parameters
    ----------
    radius : float
        Radius (m), in ``(0, 100]``.
    length : float
        Length along the axis (m), in ``(0, 100]``.
    x, y : float
        Centre in the world frame (m).
    yaw : float, default 0.0
        Heading about z (rad); for a lying cylinder the direction of its axis.
    lying : bool, default False
        Lying on its side (centre at ``z = radius``) instead of upright (``z = length / 2``).

    Raises
    ------
    afford.InvalidParameterError
        A ValueError naming the field.
    TypeError
        A field of the wrong type.
    """

    radius: float
    length: float
    x: float
    y: float
    yaw: float = 0.0
    lying: bool = False
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        native = _core.SceneObject.cylinder(
            radius=_validate.real("radius", self.radius),
            length=_validate.real("length", self.length),
            x=_validate.real("x", self.x),
            y=_validate.real("y", self.y),
            yaw=_validate.real("yaw", self.yaw),
            lying=_validate.boolean("lying", self.lying),
        )
        _settle(
            self, native, radius=native.radius, length=native.length, x=native.x, y=native.y, yaw=native.yaw
        )


def _kind_counts(objects: Sequence[Any]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for obj in objects:
        kind = obj._native.kind  # the JSON "kind": box, sphere, upright_cylinder, lying_cylinder
        counts[kind] = counts.get(kind, 0) + 1
    return counts


SceneObject = Union[Box, Sphere, Cylinder]
"""Any scene primitive."""

_KINDS = (Box, Sphere, Cylinder)


def _from_native(native: _core.SceneObject) -> SceneObject:
    if native.kind == "box":
        assert native.size is not None
        return Box(size=native.size, x=native.x, y=native.y, yaw=native.yaw)
    if native.kind == "sphere":
        assert native.radius is not None
        return Sphere(radius=native.radius, x=native.x, y=native.y)
    assert native.radius is not None and native.length is not None
    return Cylinder(
        radius=native.radius, length=native.length, x=native.x, y=native.y, yaw=native.yaw, lying=native.lying
    )


@dataclass(frozen=True, kw_only=True)
class Scene:
    """Objects on flat ground (the plane z = 0 is implied).

    Parameters
    ----------
    objects : sequence of Box, Sphere or Cylinder
        The primitives; stored as a tuple. No two may interpenetrate.
    description : str, default ""
        Free text, kept in the JSON file.

    Raises
    ------
    afford.SceneError
        Two objects overlap (a ValueError naming both indices).
    afford.InvalidParameterError
        An object is out of range (``objects[i].x`` etc.).
    TypeError
        An element is not a Box, Sphere or Cylinder.

    Examples
    --------
    >>> import afford
    >>> scene = afford.Scene(objects=[afford.Sphere(radius=0.2, x=1.0, y=0.0)])
    >>> len(scene.objects), len(afford.Scene.standard().objects)
    (1, 10)
    """

    objects: Sequence[SceneObject] = ()
    description: str = ""
    _native: _core.Scene = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.objects, (str, bytes)) or not hasattr(self.objects, "__iter__"):
            raise _validate.type_error("objects", self.objects, "a sequence of afford.Box, afford.Sphere or afford.Cylinder")
        objects = tuple(self.objects)
        for i, obj in enumerate(objects):
            if not isinstance(obj, _KINDS):
                raise _validate.type_error(f"objects[{i}]", obj, "an afford.Box, afford.Sphere or afford.Cylinder")
        _validate.text("description", self.description)
        native = _core.Scene([obj._native for obj in objects])
        object.__setattr__(self, "objects", objects)
        object.__setattr__(self, "_native", native)

    @classmethod
    def _wrap(cls, native: _core.Scene, description: str = "") -> Scene:
        """A Scene around a native scene that is valid already (e.g. read back from physics,
        whose resting contacts interpenetrate by millimetres); no second overlap check."""
        scene = object.__new__(cls)
        object.__setattr__(scene, "objects", tuple(_from_native(o) for o in native.objects))
        object.__setattr__(scene, "description", description)
        object.__setattr__(scene, "_native", native)
        return scene

    def __repr__(self) -> str:
        kinds = ", ".join(f"{n} {k}" for k, n in _kind_counts(self.objects).items())
        return f"Scene({len(self.objects)} objects: {kinds})" if self.objects else "Scene(no objects)"

    @classmethod
    def from_json(cls, text: str) -> Scene:
        """Parses a scene from JSON text in the scene-file format (README, "Scene files").

        Files without a ``"schema"`` field (written before it existed) read as schema 1; schema 1
        spells cylinders ``"cylinder"`` + ``"lying"``, schema 2 ``"upright_cylinder"`` /
        ``"lying_cylinder"``; both read.

        Raises
        ------
        afford.ParseError
            The text is not a scene file: not JSON, a NaN literal, not an object with
            ``"objects"``, an unknown key or a wrong type; the message names the object index
            and the field, e.g. ``objects[1] (a box): unknown key "yaww"``.
        afford.InvalidParameterError, afford.SceneError
            A value is out of range, or two objects overlap.
        """
        native, description = _core.Scene.read_document(_validate.text("text", text))
        return cls._wrap(native, description)

    def to_json(self) -> str:
        """The scene as a schema-2 scene file (``{"schema": 2, "description": ..., "objects": [...]}``)."""
        return self._native.to_document(self.description) + "\n"

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Scene:
        """Reads a scene from a JSON file (see :meth:`from_json`)."""
        with open(path, encoding="utf-8") as f:
            return cls.from_json(f.read())

    def save(self, path: str | os.PathLike[str]) -> None:
        """Writes the scene to a JSON file that :meth:`load` reads back equal (temp file +
        rename: never half a file; :class:`afford.StorageError` if it cannot be written)."""
        from afford import _fs

        _fs.atomic_write_text(path, self.to_json())

    @classmethod
    def standard(cls) -> Scene:
        """The standard benchmark scene (10 primitives ahead of a robot at the origin facing +x).

        It is shipped in the package as ``afford/data/standard_scene.json``.
        """
        text = (resources.files("afford") / "data" / "standard_scene.json").read_text(encoding="utf-8")
        return cls.from_json(text)

    @classmethod
    def standard_tabletop(cls) -> Scene:
        """The standard tabletop of seeds 001 and 002 (issue 11's perception benchmarks): a fixed
        table (top at 0.75 m, four legs) with six household objects resting on it, each with its
        own colour and seeded texture; the Kinect views it from :data:`STANDARD_TABLETOP_KINECT`.

        It is shipped in the package as ``afford/data/standard_tabletop.json``.
        """
        text = (resources.files("afford") / "data" / "standard_tabletop.json").read_text(encoding="utf-8")
        return cls.from_json(text)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
