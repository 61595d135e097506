"""Scene description: primitives resting on flat ground (z = 0) or on supports.

Conventions (frames right-handed, z up; SI units and radians):

* a sphere's centre is at ``z = radius``;
* a box's centre is at ``z = lz / 2``; ``size = (lx, ly, lz)`` are full extents along its local
  axes, turned about z by ``yaw``;
* an upright cylinder's centre is at ``z = length / 2`` (axis vertical);
* a lying cylinder's centre is at ``z = radius`` with its axis horizontal along ``yaw``
  (``yaw = 0``: axis along x, so a robot facing +x pushes it end-on; ``yaw = pi/2``: the axis
  is across the path and it can roll).

* an ellipsoid rests on its c pole (centre at ``z = c``); a capsule is placed like a cylinder
  (``length`` tip to tip); a hollow cylinder (open at the top) and a frustum stand upright with
  their centre at ``z = height / 2``;
* every object's base rests at its ``z`` (default 0, the ground; ``z=0.75``: on a table top
  0.75 m high): the centre heights above are added to it;
* a :class:`Compound` is rigid parts with one identity (one object index): each part is one of
  the shape classes placed in the compound's frame (origin at the compound's ``(x, y, z)``,
  turned by its ``yaw``), which may also be tilted (``pitch``, positive nose down, then
  ``roll``); only parts may be tilted;
* ``fixed=True`` objects never move in physics (static scenery: tables, shelves, walls);
* ``color=(r, g, b)`` in [0, 1] and ``texture`` (:class:`Uniform`, :class:`Stripes`,
  :class:`Checker`, :class:`Noise`, :class:`LabelBand`) with a ``seed`` are what a camera sees;
  texture coordinates are the part's own frame (centred, axis along local z).

Every class is a frozen, keyword-only dataclass validated at construction by the Rust core
(:mod:`afford._core`), the one place where the rules live: sizes must be finite and in
``(0, 100]`` m, centres finite and within 10 km, and no two objects of a :class:`Scene` may
interpenetrate (touching is allowed).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from importlib import resources
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, Union

from afford import _core, _validate
from afford.exceptions import ShapeError

__all__ = [
    "STANDARD_TABLETOP_KINECT",
    "Box",
    "Capsule",
    "Checker",
    "Compound",
    "Cylinder",
    "Ellipsoid",
    "Frustum",
    "HollowCylinder",
    "LabelBand",
    "Noise",
    "Scene",
    "SceneObject",
    "Sphere",
    "Stripes",
    "Texture",
    "Uniform",
]

STANDARD_TABLETOP_KINECT: dict[str, tuple[float, float, float]] = {"eye": (0.0, 0.0, 1.4), "target": (0.85, 0.0, 0.75)}
"""The Kinect's view of :meth:`Scene.standard_tabletop`, as ``afford.look_at(eye, target)``
arguments (world metres): 1.4 m up, 0.5 m behind the table's near edge, looking down at the
table top (0.75 m) about 35 degrees below the horizontal. Seed 002 gives no head height; its
robot grasps from 1.5 m down to the floor with the head above the gripper, so 1.4 m stands for
it. The scene file records the same pose under ``"scanner"``."""

DEFAULT_COLOR = (0.5, 0.5, 0.5)
"""The default colour: a neutral mid grey."""


def _color(name: str, value: Any) -> tuple[float, float, float]:
    if value is None or isinstance(value, (str, bytes, int, float)):
        raise _validate.type_error(name, value, "three numbers (r, g, b) in [0, 1]")
    array = _validate.real_array(name, value)
    if array.shape != (3,):
        raise ShapeError(f"{name} has shape {array.shape}, expected (3,) = (r, g, b)")
    r, g, b = (float(v) for v in array)
    return (r, g, b)


@dataclass(frozen=True, kw_only=True)
class Uniform:
    """The base colour everywhere (the default texture)."""

    def _record(self) -> dict[str, Any]:
        return {"kind": "uniform"}


@dataclass(frozen=True, kw_only=True)
class Stripes:
    """Bands of the base colour and ``color``, each ``period_m / 2`` wide along a local
    ``axis`` (``"x"``, ``"y"`` or ``"z"``: horizontal bands on an upright can); the seed shifts
    their phase."""

    period_m: float
    color: tuple[float, float, float]
    axis: str = "z"

    def __post_init__(self) -> None:
        object.__setattr__(self, "period_m", _validate.real("period_m", self.period_m))
        object.__setattr__(self, "color", _color("texture.color", self.color))
        object.__setattr__(self, "axis", _validate.text("axis", self.axis))

    def _record(self) -> dict[str, Any]:
        return {"kind": "stripes", "period_m": self.period_m, "color": list(self.color), "axis": self.axis}


@dataclass(frozen=True, kw_only=True)
class Checker:
    """A 3-D checkerboard of cubes ``cell_m`` wide in the base colour and ``color``; the seed
    offsets the lattice."""

    cell_m: float
    color: tuple[float, float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "cell_m", _validate.real("cell_m", self.cell_m))
        object.__setattr__(self, "color", _color("texture.color", self.color))

    def _record(self) -> dict[str, Any]:
        return {"kind": "checker", "cell_m": self.cell_m, "color": list(self.color)}


@dataclass(frozen=True, kw_only=True)
class Noise:
    """The base colour times ``1 + amplitude * n``, ``n`` a seeded smooth value noise in
    [-1, 1] with feature size ``scale_m``; ``amplitude`` in [0, 1]."""

    scale_m: float
    amplitude: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "scale_m", _validate.real("scale_m", self.scale_m))
        object.__setattr__(self, "amplitude", _validate.real("amplitude", self.amplitude))

    def _record(self) -> dict[str, Any]:
        return {"kind": "noise", "scale_m": self.scale_m, "amplitude": self.amplitude}


@dataclass(frozen=True, kw_only=True)
class LabelBand:
    """A printed band of ``color`` between local heights ``z_min_m`` and ``z_max_m`` (along the
    part's axis, from its centre: a 12 cm can spans -0.06 to 0.06)."""

    z_min_m: float
    z_max_m: float
    color: tuple[float, float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "z_min_m", _validate.real("z_min_m", self.z_min_m))
        object.__setattr__(self, "z_max_m", _validate.real("z_max_m", self.z_max_m))
        object.__setattr__(self, "color", _color("texture.color", self.color))

    def _record(self) -> dict[str, Any]:
        return {"kind": "label_band", "z_min_m": self.z_min_m, "z_max_m": self.z_max_m, "color": list(self.color)}


Texture = Union[Uniform, Stripes, Checker, Noise, LabelBand]
"""Any procedural texture."""

_TEXTURES = (Uniform, Stripes, Checker, Noise, LabelBand)


def _texture_from_json(text: str) -> Texture:
    record = json.loads(text)
    kind = record.pop("kind")
    if "color" in record:
        record["color"] = tuple(record["color"])
    cls = {"uniform": Uniform, "stripes": Stripes, "checker": Checker, "noise": Noise, "label_band": LabelBand}[kind]
    return cls(**record)  # type: ignore[no-any-return]


def _settle(instance: Any, native: _core.SceneObject, **values: Any) -> None:
    """Places the native shape (base height, tilt, fixed, appearance: validated by the core),
    then stores it and the normalised field values."""
    if not isinstance(instance.texture, _TEXTURES):
        raise _validate.type_error("texture", instance.texture, "an afford Uniform, Stripes, Checker, Noise or LabelBand")
    texture = instance.texture
    native = native.placed(
        z=_validate.real("z", instance.z),
        pitch=_validate.real("pitch", getattr(instance, "pitch", 0.0)),
        roll=_validate.real("roll", getattr(instance, "roll", 0.0)),
        fixed=_validate.boolean("fixed", instance.fixed),
        color=_color("color", instance.color),
        texture_json=None if isinstance(texture, Uniform) else json.dumps(texture._record()),
        seed=_validate.integer("seed", instance.seed),
    )
    object.__setattr__(instance, "_native", native)
    values.update(z=native.z, fixed=native.fixed, color=native.color, seed=native.seed)
    if hasattr(instance, "pitch"):
        values.update(pitch=native.pitch, roll=native.roll)
    for name, value in values.items():
        object.__setattr__(instance, name, value)


_PLACEMENT_DOC = """
    z : float, default 0.0
        Height its base rests at (m): 0 on the ground, a table top's height on a table.
    pitch, roll : float, default 0.0
        Tilt after the yaw (rad; pitch positive nose down, then roll); only for a
        :class:`Compound`'s parts.
    fixed : bool, default False
        Never moves in physics.
    color : tuple of 3 float, default (0.5, 0.5, 0.5)
        Base albedo ``(r, g, b)``, each in [0, 1].
    texture : Uniform, Stripes, Checker, Noise or LabelBand, default Uniform()
        The procedural pattern over ``color``.
    seed : int, default 0
        Shifts the texture so two instances differ.
"""


class _Shape:
    """What the shape classes share: ``__post_init__`` hands the shape's own fields, each
    through its check, to ``_core.SceneObject.<_NATIVE>`` (where the rules live), then places it
    and stores the normalised values (``_SETTLED``: the fields read back from the core)."""

    _NATIVE: ClassVar[str]
    _CHECKS: ClassVar[tuple[tuple[str, Callable[[str, Any], Any]], ...]]
    _SETTLED: ClassVar[tuple[str, ...]]

    def __post_init__(self) -> None:
        make = getattr(_core.SceneObject, self._NATIVE)
        native = make(**{name: check(name, getattr(self, name)) for name, check in self._CHECKS})
        _settle(self, native, **{name: getattr(native, name) for name in self._SETTLED})


_REAL, _SIZE3, _BOOL = _validate.real, _validate.size3, _validate.boolean


@dataclass(frozen=True, kw_only=True)
class Box(_Shape):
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
    z: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    fixed: bool = False
    color: tuple[float, float, float] = DEFAULT_COLOR
    texture: Texture = field(default_factory=Uniform)
    seed: int = 0
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    _NATIVE = "box"
    _CHECKS = (("size", _SIZE3), ("x", _REAL), ("y", _REAL), ("yaw", _REAL))
    _SETTLED = ("size", "x", "y", "yaw")


@dataclass(frozen=True, kw_only=True)
class Sphere(_Shape):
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
    z: float = 0.0
    fixed: bool = False
    color: tuple[float, float, float] = DEFAULT_COLOR
    texture: Texture = field(default_factory=Uniform)
    seed: int = 0
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    _NATIVE = "sphere"
    _CHECKS = (("radius", _REAL), ("x", _REAL), ("y", _REAL))
    _SETTLED = ("radius", "x", "y")


@dataclass(frozen=True, kw_only=True)
class Cylinder(_Shape):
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
    z: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    fixed: bool = False
    color: tuple[float, float, float] = DEFAULT_COLOR
    texture: Texture = field(default_factory=Uniform)
    seed: int = 0
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    _NATIVE = "cylinder"
    _CHECKS = (("radius", _REAL), ("length", _REAL), ("x", _REAL), ("y", _REAL), ("yaw", _REAL), ("lying", _BOOL))
    _SETTLED = ("radius", "length", "x", "y", "yaw")


@dataclass(frozen=True, kw_only=True)
class Ellipsoid(_Shape):
    """An ellipsoid (apples, balls) resting on its c pole (centre at ``z + c``).

    Parameters
    ----------
    semi_axes : tuple of 3 float
        Semi-axes ``(a, b, c)`` along its local x, y, z (m), each in ``(0, 100]``.
    x, y : float
        Centre in the world frame (or its compound's frame) (m).
    yaw : float, default 0.0
        Heading about z (rad).
    """

    semi_axes: tuple[float, float, float]
    x: float
    y: float
    yaw: float = 0.0
    z: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    fixed: bool = False
    color: tuple[float, float, float] = DEFAULT_COLOR
    texture: Texture = field(default_factory=Uniform)
    seed: int = 0
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    _NATIVE = "ellipsoid"
    _CHECKS = (("semi_axes", _SIZE3), ("x", _REAL), ("y", _REAL), ("yaw", _REAL))
    _SETTLED = ("semi_axes", "x", "y", "yaw")


@dataclass(frozen=True, kw_only=True)
class Capsule(_Shape):
    """A capsule (a cylinder with hemispherical ends), upright or lying like a :class:`Cylinder`.

    Parameters
    ----------
    radius : float
        Radius (m), in ``(0, 100]``.
    length : float
        Length tip to tip (m), at least ``2 * radius``.
    x, y : float
        Centre (m).
    yaw : float, default 0.0
        Heading (rad); for a lying capsule the direction of its axis.
    lying : bool, default False
        Lying on its side (centre at ``z + radius``) instead of upright (``z + length / 2``).
    """

    radius: float
    length: float
    x: float
    y: float
    yaw: float = 0.0
    lying: bool = False
    z: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    fixed: bool = False
    color: tuple[float, float, float] = DEFAULT_COLOR
    texture: Texture = field(default_factory=Uniform)
    seed: int = 0
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    _NATIVE = "capsule"
    _CHECKS = (("radius", _REAL), ("length", _REAL), ("x", _REAL), ("y", _REAL), ("yaw", _REAL), ("lying", _BOOL))
    _SETTLED = ("radius", "length", "x", "y", "yaw")


@dataclass(frozen=True, kw_only=True)
class HollowCylinder(_Shape):
    """An open-topped hollow cylinder standing upright (cups, bowls, cans seen from above).

    Parameters
    ----------
    outer_radius : float
        Outer radius (m), in ``(0, 100]``.
    height : float
        Full height (m), in ``(0, 100]``; the centre is at ``z + height / 2``.
    wall_thickness : float
        Wall thickness (m), in ``(0, outer_radius)``.
    bottom_thickness : float
        Bottom thickness (m), in ``(0, height)``.
    x, y : float
        Axis position (m).
    yaw : float, default 0.0
        Heading (rad): turns its texture.
    """

    outer_radius: float
    height: float
    wall_thickness: float
    bottom_thickness: float
    x: float
    y: float
    yaw: float = 0.0
    z: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    fixed: bool = False
    color: tuple[float, float, float] = DEFAULT_COLOR
    texture: Texture = field(default_factory=Uniform)
    seed: int = 0
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    _NATIVE = "hollow_cylinder"
    _CHECKS = (
        ("outer_radius", _REAL), ("height", _REAL), ("wall_thickness", _REAL), ("bottom_thickness", _REAL),
        ("x", _REAL), ("y", _REAL), ("yaw", _REAL),
    )
    _SETTLED = ("outer_radius", "height", "wall_thickness", "bottom_thickness", "x", "y", "yaw")


@dataclass(frozen=True, kw_only=True)
class Frustum(_Shape):
    """A cone frustum standing upright (centre at ``z + height / 2``); a radius of 0 makes a cone.

    Parameters
    ----------
    bottom_radius, top_radius : float
        Radii at the base and the top (m), each in ``[0, 100]``, not both 0.
    height : float
        Height (m), in ``(0, 100]``.
    x, y : float
        Axis position (m).
    yaw : float, default 0.0
        Heading (rad).
    """

    bottom_radius: float
    top_radius: float
    height: float
    x: float
    y: float
    yaw: float = 0.0
    z: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    fixed: bool = False
    color: tuple[float, float, float] = DEFAULT_COLOR
    texture: Texture = field(default_factory=Uniform)
    seed: int = 0
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    _NATIVE = "frustum"
    _CHECKS = (
        ("bottom_radius", _REAL), ("top_radius", _REAL), ("height", _REAL), ("x", _REAL), ("y", _REAL), ("yaw", _REAL),
    )
    _SETTLED = ("bottom_radius", "top_radius", "height", "x", "y", "yaw")


_PART_KINDS: tuple[type, ...] = (Box, Sphere, Cylinder, Ellipsoid, Capsule, HollowCylinder, Frustum)


@dataclass(frozen=True, kw_only=True)
class Compound:
    """Rigid parts with one identity: a mug (a :class:`HollowCylinder` and a handle), a table
    (a top and four legs, ``fixed=True``).

    Parameters
    ----------
    parts : sequence of shapes
        At least one :class:`Box`, :class:`Sphere`, :class:`Cylinder`, :class:`Ellipsoid`,
        :class:`Capsule`, :class:`HollowCylinder` or :class:`Frustum`, placed in the compound's
        frame (their ``x, y, z, yaw`` relative to the compound's origin and heading; they may be
        tilted with ``pitch`` / ``roll``) with their own colours and textures; not fixed.
    x, y : float
        Origin of the compound's frame in the world (m).
    z : float, default 0.0
        Height of that origin (m): the parts' ``z = 0`` rests there.
    yaw : float, default 0.0
        Heading of the frame (rad).
    fixed : bool, default False
        Never moves in physics.

    Examples
    --------
    >>> import math, afford
    >>> cup = afford.HollowCylinder(outer_radius=0.04, height=0.1, wall_thickness=0.005,
    ...                             bottom_thickness=0.008, x=0, y=0, color=(0.9, 0.9, 0.9))
    >>> handle = afford.Capsule(radius=0.006, length=0.06, lying=True, x=0.05, y=0,
    ...                         z=0.044, pitch=math.pi / 2)
    >>> mug = afford.Compound(parts=[cup, handle], x=1.0, y=0.0, z=0.75)
    >>> len(mug.parts)
    2
    """

    parts: Sequence[Any]
    x: float
    y: float
    z: float = 0.0
    yaw: float = 0.0
    fixed: bool = False
    _native: _core.SceneObject = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.parts, (str, bytes)) or not hasattr(self.parts, "__iter__"):
            raise _validate.type_error("parts", self.parts, "a sequence of afford shapes")
        parts = tuple(self.parts)
        for j, part in enumerate(parts):
            if not isinstance(part, _PART_KINDS):
                raise _validate.type_error(f"parts[{j}]", part, "an afford shape (Box, Sphere, Cylinder, Ellipsoid, Capsule, HollowCylinder or Frustum)")
        native = _core.SceneObject.compound(
            parts=[p._native for p in parts],
            x=_validate.real("x", self.x),
            y=_validate.real("y", self.y),
            yaw=_validate.real("yaw", self.yaw),
        ).placed(z=_validate.real("z", self.z), fixed=_validate.boolean("fixed", self.fixed))
        object.__setattr__(self, "_native", native)
        for name, value in dict(parts=parts, x=native.x, y=native.y, z=native.z, yaw=native.yaw, fixed=native.fixed).items():
            object.__setattr__(self, name, value)


def _kind_counts(objects: Sequence[Any]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for obj in objects:
        kind = obj._native.kind  # the JSON "kind": box, sphere, upright_cylinder, lying_cylinder
        counts[kind] = counts.get(kind, 0) + 1
    return counts


SceneObject = Union[Box, Sphere, Cylinder, Ellipsoid, Capsule, HollowCylinder, Frustum, Compound]
"""Any scene object."""

_KINDS = (*_PART_KINDS, Compound)


def _from_native(native: _core.SceneObject) -> SceneObject:
    kind = native.kind
    if kind == "compound":
        parts = tuple(_from_native(p) for p in native.parts)
        return Compound(parts=parts, x=native.x, y=native.y, z=native.z, yaw=native.yaw, fixed=native.fixed)
    look: dict[str, Any] = dict(
        z=native.z, fixed=native.fixed, color=native.color, texture=_texture_from_json(native.texture_json), seed=native.seed
    )
    if kind == "sphere":
        assert native.radius is not None
        return Sphere(radius=native.radius, x=native.x, y=native.y, **look)
    look.update(x=native.x, y=native.y, yaw=native.yaw, pitch=native.pitch, roll=native.roll)
    if kind == "box":
        assert native.size is not None
        return Box(size=native.size, **look)
    if kind == "ellipsoid":
        assert native.semi_axes is not None
        return Ellipsoid(semi_axes=native.semi_axes, **look)
    if kind == "hollow_cylinder":
        assert native.outer_radius is not None and native.height is not None
        assert native.wall_thickness is not None and native.bottom_thickness is not None
        return HollowCylinder(
            outer_radius=native.outer_radius,
            height=native.height,
            wall_thickness=native.wall_thickness,
            bottom_thickness=native.bottom_thickness,
            **look,
        )
    if kind == "frustum":
        assert native.bottom_radius is not None and native.top_radius is not None and native.height is not None
        return Frustum(bottom_radius=native.bottom_radius, top_radius=native.top_radius, height=native.height, **look)
    assert native.radius is not None and native.length is not None
    cls = Capsule if kind.endswith("capsule") else Cylinder
    return cls(radius=native.radius, length=native.length, lying=native.lying, **look)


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
            raise _validate.type_error("objects", self.objects, "a sequence of afford scene objects (afford.Box, afford.Sphere, ...)")
        objects = tuple(self.objects)
        for i, obj in enumerate(objects):
            if not isinstance(obj, _KINDS):
                raise _validate.type_error(f"objects[{i}]", obj, "an afford scene object (afford.Box, afford.Sphere, afford.Cylinder, afford.Ellipsoid, afford.Capsule, afford.HollowCylinder, afford.Frustum or afford.Compound)")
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
        ``"lying_cylinder"``; schema 3 adds ``z``, ``fixed``, ``color``, ``texture``, ``seed``, the
        kinds ``ellipsoid``, ``upright_capsule``, ``lying_capsule``, ``hollow_cylinder``,
        ``frustum`` and ``compound`` (with ``parts``, which may have ``pitch`` and ``roll``); all read.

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
        """The scene as a scene file (``{"schema": 2, "description": ..., "objects": [...]}``; schema 3
        when it uses base heights, fixed objects, appearances or the shapes schema 3 added)."""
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
