"""Seed 002's household object set: the stand-in for the Washington RGB-D Object Dataset.

The thesis evaluates recognition on a subset of the Washington RGB-D Object Dataset (section
4.2: 300 household objects in 51 categories, each on a turntable seen from three elevations).
That dataset cannot be had here, so afford builds a set the way the dataset was made, from
:mod:`afford.scene`'s shapes, compounds and seeded textures: :data:`CATEGORIES` (eleven of the
dataset's categories) times ``instances`` (default 5) instances, each an
:class:`ObjectInstance` that :meth:`ObjectInstance.place` puts on a support.

Design rules (fixed, with the set's seed :data:`OBJECT_SET_SEED`, before any recognition figure
was measured; a figure is never moved by changing them):

* instances of a category differ as real ones do: sizes within +-20 % of the category's
  nominal size (drawn per instance; soda cans keep the one standard can size, as real ones),
  colours from the category's palette, and their own label prints and texture seeds;
* the confusions that section 4.1 names are kept on purpose: **a can and a cup with the same
  print** (``coffee_mug`` instance 0 carries ``soda_can`` instance 0's colour and label band:
  alike in 2D, unlike in 3D) and **cans of the same shape in different colours** (every
  ``soda_can`` has the same cylinder: alike in 3D, told apart by colour only);
* no surface's albedo luminance (noise included) falls below the Kinect's black-surface dropout
  threshold (``KinectCamera(black_albedo=0.1)``), so that no instance vanishes from the depth
  image (colours are kept in [0.12, 1] per channel).

An instance's parts are given in its own frame: the base rests at ``z = 0``, the vertical axis
through its footprint centre is the turntable's, and ``yaw`` turns it (the turntable angle).

Examples
--------
>>> import afford
>>> objects = afford.objects.object_set()
>>> len(objects), objects[0].name
(55, 'soda_can_1')
>>> mug = next(o for o in objects if o.name == "coffee_mug_1")
>>> scene = afford.objects.turntable_scene(mug, yaw=0.5)
>>> scene.objects[-1].z
0.75
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from afford import _validate
from afford.exceptions import InvalidParameterError
from afford.scene import (
    Box,
    Capsule,
    Compound,
    Cylinder,
    Ellipsoid,
    Frustum,
    HollowCylinder,
    LabelBand,
    Noise,
    Scene,
    Stripes,
    Texture,
    Uniform,
    Checker,
)

__all__ = [
    "CATEGORIES",
    "OBJECT_SET_SEED",
    "TURNTABLE_XY",
    "VIEW_DISTANCE_M",
    "VIEW_ELEVATIONS_DEG",
    "ObjectInstance",
    "object_set",
    "turntable_scene",
    "view_pose",
    "view_target",
]

OBJECT_SET_SEED = 0
"""The seed the recognition figures are measured on (fixed before the first measurement)."""

CATEGORIES: tuple[str, ...] = (
    "soda_can",
    "food_can",
    "coffee_mug",
    "bowl",
    "cereal_box",
    "food_box",
    "ball",
    "apple",
    "banana",
    "water_bottle",
    "flashlight",
)
"""The Washington RGB-D categories the set has, in the order of :func:`object_set`."""

TURNTABLE_XY: tuple[float, float] = (0.9, 0.0)
"""Where :func:`turntable_scene` stands an object (m): the centre of the standard tabletop's
table top."""

VIEW_ELEVATIONS_DEG: tuple[float, ...] = (30.0, 45.0, 60.0)
"""The three camera elevations above the table plane (degrees), as the Washington set's."""

VIEW_DISTANCE_M = 0.8
"""Distance from the Kinect to the object's mid-height point (m): past the 0.45 m blind zone,
near enough that a soda can spans about 60 x 100 Kinect pixels."""

SIZE_SPREAD = 0.2
"""Instances' sizes are the category's nominal size times a factor in ``[1 - s, 1 + s]``."""

_SODA_CAN = (0.033, 0.122)
"""A 330 ml can's radius and height (m): every soda can has them."""

_PRINTS: tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...] = (
    ((0.80, 0.06, 0.06), (0.95, 0.95, 0.95)),  # red can, white print
    ((0.95, 0.50, 0.08), (0.15, 0.25, 0.75)),  # orange, blue print
    ((0.20, 0.62, 0.25), (0.95, 0.92, 0.30)),  # green, yellow print
    ((0.12, 0.25, 0.70), (0.85, 0.85, 0.88)),  # blue, silver print
    ((0.75, 0.75, 0.78), (0.70, 0.12, 0.45)),  # silver, magenta print
    ((0.95, 0.85, 0.20), (0.25, 0.20, 0.18)),  # yellow, brown print
)
"""Base colour and print colour of the soda cans (and of the mug that copies can 0)."""


@dataclass(frozen=True)
class ObjectInstance:
    """One object of the set: its category, instance number and parts in its own frame.

    Attributes
    ----------
    category : str
        One of :data:`CATEGORIES`.
    instance : int
        0-based within the category.
    name : str
        ``f"{category}_{instance + 1}"``, as the Washington set names instances.
    parts : tuple
        Shapes of :mod:`afford.scene` in the object's frame (base at ``z = 0``).
    height_m : float
        Top of the object above its base (m): where a camera aims (half of it).
    footprint_radius_m : float
        Radius of a vertical cylinder about the turntable axis that holds the object (m).
    """

    category: str
    instance: int
    name: str
    parts: tuple[Any, ...]
    height_m: float
    footprint_radius_m: float

    def place(self, *, x: float, y: float, z: float = 0.0, yaw: float = 0.0) -> Compound:
        """The object as one :class:`afford.Compound` with its base at ``(x, y, z)``, turned by
        ``yaw`` (rad) about its vertical axis."""
        return Compound(parts=list(self.parts), x=x, y=y, z=z, yaw=yaw)


@functools.lru_cache(maxsize=8)
def object_set(seed: int = OBJECT_SET_SEED, instances: int = 5) -> tuple[ObjectInstance, ...]:
    """The household object set: every category of :data:`CATEGORIES` times ``instances``.

    Parameters
    ----------
    seed : int, default OBJECT_SET_SEED
        Draws the instances' sizes, colours and texture seeds; the same seed gives the same set.
    instances : int, default 5
        Instances per category, in ``[1, len(palette)]`` (at most 6).

    Returns
    -------
    tuple of ObjectInstance
        Category-major: ``soda_can_1 .. soda_can_N``, then ``food_can_1``, ...

    Raises
    ------
    afford.InvalidParameterError
        ``instances`` outside ``[1, 6]``, or a negative ``seed``.
    """
    seed = _validate.integer("seed", seed, minimum=0)
    instances = _validate.integer("instances", instances, minimum=1, maximum=len(_PRINTS))
    out = []
    for c, category in enumerate(CATEGORIES):
        for i in range(instances):
            rng = np.random.default_rng([seed, c, i])
            parts, height, radius = _BUILDERS[category](i, rng)
            out.append(ObjectInstance(category, i, f"{category}_{i + 1}", tuple(parts), height, radius))
    return tuple(out)


def turntable_scene(obj: ObjectInstance, *, yaw: float = 0.0) -> Scene:
    """``obj`` on the standard tabletop's table (its fixed scenery: the top and the legs) at
    :data:`TURNTABLE_XY`, turned by ``yaw`` (rad): one turntable view's scene."""
    if not isinstance(obj, ObjectInstance):
        raise _validate.type_error("obj", obj, "an afford.objects.ObjectInstance")
    x, y = TURNTABLE_XY
    placed = obj.place(x=x, y=y, z=_table_top_m(), yaw=_validate.real("yaw", yaw))
    return Scene(objects=[*_table(), placed], description=f"{obj.name} on the turntable, yaw {yaw:.4f} rad")


def view_pose(
    obj: ObjectInstance, elevation_deg: float, *, distance_m: float = VIEW_DISTANCE_M
) -> tuple[Any, Any]:
    """The Kinect's ``(position, rotation)`` (as :func:`afford.look_at` gives them) looking at
    ``obj``'s mid-height on the turntable from ``elevation_deg`` above the table plane, from the
    table's near side (the -x side; the turntable's yaw turns the object instead of the camera).
    """
    from afford.rgbd import look_at

    if not isinstance(obj, ObjectInstance):
        raise _validate.type_error("obj", obj, "an afford.objects.ObjectInstance")
    elevation = math.radians(_validate.real("elevation_deg", elevation_deg))
    if not 0.0 < elevation < math.pi / 2:
        raise InvalidParameterError(f"invalid elevation_deg = {elevation_deg}: must be in (0, 90)")
    distance = _validate.real("distance_m", distance_m)
    if not distance > 0.0:
        raise InvalidParameterError(f"invalid distance_m = {distance_m}: must be > 0")
    x, y, z = view_target(obj)
    eye = (x - distance * math.cos(elevation), y, z + distance * math.sin(elevation))
    return look_at(eye, (x, y, z))


def view_target(obj: ObjectInstance) -> tuple[float, float, float]:
    """The point the camera of :func:`view_pose` looks at (world, m): the turntable axis at the
    object's mid-height. The robot knows it (it knows its turntable), not what stands there."""
    if not isinstance(obj, ObjectInstance):
        raise _validate.type_error("obj", obj, "an afford.objects.ObjectInstance")
    x, y = TURNTABLE_XY
    return (x, y, _table_top_m() + obj.height_m / 2)


@functools.cache
def _table() -> tuple[Any, ...]:
    """The standard tabletop's fixed scenery (read once: a collection renders thousands of views)."""
    return tuple(o for o in Scene.standard_tabletop().objects if o.fixed)


def _table_top_m() -> float:
    return round(max(o.z + o.size[2] for o in _table() if isinstance(o, Box)), 9)


# --- the categories -------------------------------------------------------------------------


def _scale(rng: np.random.Generator) -> float:
    return float(rng.uniform(1.0 - SIZE_SPREAD, 1.0 + SIZE_SPREAD))


def _jitter(color: tuple[float, float, float], rng: np.random.Generator, amount: float = 0.06) -> tuple[float, float, float]:
    """``color`` shifted per channel by up to ``amount``, kept in [0.12, 1] (never black)."""
    r, g, b = (float(np.clip(v + rng.uniform(-amount, amount), 0.12, 1.0)) for v in color)
    return (r, g, b)


def _texture_seed(rng: np.random.Generator) -> int:
    return int(rng.integers(0, 2**31))


Built = tuple[list[Any], float, float]


def _soda_can(i: int, rng: np.random.Generator) -> Built:
    radius, height = _SODA_CAN
    base, print_color = _PRINTS[i]
    band = LabelBand(z_min_m=-0.035, z_max_m=0.025, color=print_color)
    can = Cylinder(radius=radius, length=height, x=0.0, y=0.0, color=base, texture=band, seed=_texture_seed(rng))
    return [can], height, radius


def _food_can(i: int, rng: np.random.Generator) -> Built:
    s = _scale(rng)
    radius, height = 0.042 * s, 0.11 * _scale(rng)
    paper = _jitter(((0.9, 0.85, 0.7), (0.85, 0.3, 0.2), (0.3, 0.55, 0.3), (0.95, 0.75, 0.2), (0.6, 0.2, 0.5), (0.3, 0.45, 0.8))[i], rng)
    band = LabelBand(z_min_m=-0.4 * height, z_max_m=0.4 * height, color=paper)
    can = Cylinder(radius=radius, length=height, x=0.0, y=0.0, color=(0.72, 0.72, 0.74), texture=band, seed=_texture_seed(rng))
    return [can], height, radius


def _mug(i: int, rng: np.random.Generator) -> Built:
    s = _scale(rng)
    radius, height = 0.04 * s, 0.095 * s
    texture: Texture
    if i == 0:  # the print of soda can 0 on a cup (section 4.1: alike in 2D, unlike in 3D)
        color, texture = _PRINTS[0][0], LabelBand(z_min_m=-0.035, z_max_m=0.025, color=_PRINTS[0][1])
    else:
        color = _jitter(((0.9, 0.9, 0.88), (0.2, 0.35, 0.75), (0.85, 0.2, 0.2), (0.3, 0.6, 0.35), (0.95, 0.8, 0.3), (0.5, 0.3, 0.6))[i], rng)
        texture = (Uniform(), Stripes(period_m=0.02, color=(0.95, 0.95, 0.95)), Checker(cell_m=0.015, color=(0.9, 0.9, 0.9)),
                   Noise(scale_m=0.02, amplitude=0.2), Uniform(), Stripes(period_m=0.03, color=(0.2, 0.2, 0.25)))[i]
    cup = HollowCylinder(outer_radius=radius, height=height, wall_thickness=0.005, bottom_thickness=0.008,
                         x=0.0, y=0.0, color=color, texture=texture, seed=_texture_seed(rng))
    handle_length = 0.55 * height
    handle = Capsule(radius=0.006 * s, length=handle_length, lying=True, x=radius + 0.006 * s, y=0.0,
                     z=height / 2 - 0.006 * s, pitch=math.pi / 2, color=color, seed=_texture_seed(rng))
    return [cup, handle], height, radius + 0.012 * s


def _bowl(i: int, rng: np.random.Generator) -> Built:
    s = _scale(rng)
    radius, height = 0.075 * s, 0.06 * _scale(rng)
    color = _jitter(((0.92, 0.92, 0.9), (0.8, 0.35, 0.2), (0.25, 0.45, 0.7), (0.4, 0.65, 0.4), (0.9, 0.75, 0.35), (0.6, 0.5, 0.45))[i], rng)
    texture = (Uniform(), Noise(scale_m=0.03, amplitude=0.15), Stripes(period_m=0.025, color=(0.95, 0.95, 0.9)),
               Uniform(), Checker(cell_m=0.02, color=(0.95, 0.9, 0.8)), Noise(scale_m=0.01, amplitude=0.3))[i]
    bowl = HollowCylinder(outer_radius=radius, height=height, wall_thickness=0.005, bottom_thickness=0.006,
                          x=0.0, y=0.0, color=color, texture=texture, seed=_texture_seed(rng))
    return [bowl], height, radius


def _box(i: int, rng: np.random.Generator, nominal: tuple[float, float, float], palette: tuple[tuple[float, float, float], ...]) -> Built:
    lx, ly, lz = (v * _scale(rng) for v in nominal)
    base = _jitter(palette[i], rng)
    print_color = _jitter(palette[(i + 3) % len(palette)], rng)
    texture = (LabelBand(z_min_m=-0.2 * lz, z_max_m=0.3 * lz, color=print_color) if i % 2 == 0
               else Stripes(period_m=0.3 * lz, color=print_color))
    box = Box(size=(lx, ly, lz), x=0.0, y=0.0, color=base, texture=texture, seed=_texture_seed(rng))
    return [box], lz, 0.5 * math.hypot(lx, ly)


_BOX_PALETTE = ((0.85, 0.75, 0.2), (0.8, 0.15, 0.15), (0.2, 0.45, 0.8), (0.3, 0.65, 0.3), (0.95, 0.55, 0.15), (0.55, 0.3, 0.6))


def _cereal_box(i: int, rng: np.random.Generator) -> Built:
    return _box(i, rng, (0.07, 0.19, 0.28), _BOX_PALETTE)


def _food_box(i: int, rng: np.random.Generator) -> Built:
    return _box(i, rng, (0.06, 0.13, 0.08), _BOX_PALETTE[::-1])


def _ball(i: int, rng: np.random.Generator) -> Built:
    r = 0.045 * _scale(rng)
    color = _jitter(((0.95, 0.95, 0.95), (0.85, 0.2, 0.15), (0.95, 0.8, 0.15), (0.2, 0.4, 0.85), (0.3, 0.7, 0.3), (0.95, 0.5, 0.1))[i], rng)
    texture = (Checker(cell_m=0.03, color=(0.15, 0.15, 0.15)), Stripes(period_m=0.03, color=(0.95, 0.95, 0.95), axis="x"),
               Uniform(), Noise(scale_m=0.02, amplitude=0.25), Stripes(period_m=0.04, color=(0.9, 0.9, 0.2), axis="y"),
               Checker(cell_m=0.02, color=(0.95, 0.95, 0.95)))[i]
    # An ellipsoid of equal semi-axes rather than a Sphere: it has a yaw, so the turntable turns its texture.
    ball = Ellipsoid(semi_axes=(r, r, r), x=0.0, y=0.0, color=color, texture=texture, seed=_texture_seed(rng))
    return [ball], 2 * r, r


def _apple(i: int, rng: np.random.Generator) -> Built:
    s = _scale(rng)
    a, c = 0.04 * s, 0.036 * s
    color = _jitter(((0.75, 0.1, 0.1), (0.55, 0.75, 0.2), (0.9, 0.75, 0.2), (0.8, 0.3, 0.15), (0.6, 0.12, 0.2), (0.7, 0.8, 0.3))[i], rng)
    body = Ellipsoid(semi_axes=(a, a * float(rng.uniform(0.93, 1.0)), c), x=0.0, y=0.0, color=color,
                     texture=Noise(scale_m=0.015, amplitude=0.25), seed=_texture_seed(rng))
    stem = Cylinder(radius=0.003, length=0.012, x=0.0, y=0.0, z=2 * c - 0.004, color=(0.4, 0.28, 0.15), seed=_texture_seed(rng))
    return [body, stem], 2 * c + 0.008, a


def _banana(i: int, rng: np.random.Generator) -> Built:
    s = _scale(rng)
    r, piece = 0.017 * s, 0.08 * s
    color = _jitter(((0.95, 0.85, 0.2), (0.85, 0.85, 0.25), (0.9, 0.75, 0.2), (0.75, 0.8, 0.3), (0.95, 0.8, 0.3), (0.8, 0.7, 0.25))[i], rng)
    texture = Noise(scale_m=0.01, amplitude=0.2)
    bend = 0.35  # rad between neighbouring pieces: a gentle arc lying on the table
    arc_radius = 0.75 * piece / bend  # neighbouring centres 0.75 piece apart: the pieces overlap
    parts = []
    for k in (-1, 0, 1):
        # Lying capsules tangent to a circle about (0, arc_radius): the middle one at the origin.
        angle = k * bend
        parts.append(Capsule(radius=r, length=piece, lying=True, x=arc_radius * math.sin(angle),
                             y=arc_radius * (1.0 - math.cos(angle)), yaw=angle, color=color, texture=texture,
                             seed=_texture_seed(rng)))
    # The outer pieces' far tips bound the footprint (a capsule's radius beyond its tip point).
    tip = (arc_radius * math.sin(bend) + piece / 2 * math.cos(bend), arc_radius * (1 - math.cos(bend)) + piece / 2 * math.sin(bend))
    return parts, 2 * r, math.hypot(*tip) + r


def _water_bottle(i: int, rng: np.random.Generator) -> Built:
    s = _scale(rng)
    radius, body = 0.033 * s, 0.15 * s
    shoulder, neck = 0.04 * s, 0.02 * s
    color = _jitter(((0.7, 0.85, 0.95), (0.55, 0.75, 0.9), (0.8, 0.9, 0.8), (0.85, 0.85, 0.9), (0.6, 0.8, 0.85), (0.75, 0.8, 0.95))[i], rng)
    label = _jitter(((0.15, 0.35, 0.8), (0.9, 0.9, 0.95), (0.2, 0.6, 0.3), (0.85, 0.2, 0.2), (0.95, 0.6, 0.15), (0.5, 0.3, 0.7))[i], rng)
    cap_color = _jitter(((0.15, 0.3, 0.75), (0.95, 0.95, 0.95), (0.2, 0.55, 0.25), (0.8, 0.15, 0.15), (0.9, 0.55, 0.15), (0.45, 0.25, 0.65))[i], rng)
    parts = [
        Cylinder(radius=radius, length=body, x=0.0, y=0.0, color=color,
                 texture=LabelBand(z_min_m=-0.15 * body, z_max_m=0.2 * body, color=label), seed=_texture_seed(rng)),
        Frustum(bottom_radius=radius, top_radius=0.012 * s, height=shoulder, x=0.0, y=0.0, z=body, color=color,
                seed=_texture_seed(rng)),
        Cylinder(radius=0.013 * s, length=neck, x=0.0, y=0.0, z=body + shoulder, color=cap_color, seed=_texture_seed(rng)),
    ]
    return parts, body + shoulder + neck, radius


def _flashlight(i: int, rng: np.random.Generator) -> Built:
    s = _scale(rng)
    r, body = 0.016 * s, 0.14 * s
    head_r, head = 0.024 * s, 0.04 * s
    color = _jitter(((0.2, 0.2, 0.22), (0.85, 0.75, 0.15), (0.75, 0.15, 0.15), (0.2, 0.35, 0.75), (0.7, 0.7, 0.72), (0.25, 0.5, 0.3))[i], rng)
    texture = (Stripes(period_m=0.02, color=(0.5, 0.5, 0.5), axis="z"), Uniform(), Noise(scale_m=0.01, amplitude=0.2),
               Uniform(), Stripes(period_m=0.015, color=(0.3, 0.3, 0.3)), Uniform())[i]
    parts = [
        # Lying along x, axis at the head's radius; the head, a frustum tilted onto its side
        # (pitch pi/2 turns its top to +x; its centre is z + height / 2), widens at +x.
        Cylinder(radius=r, length=body, lying=True, x=0.0, y=0.0, z=head_r - r, color=color, texture=texture,
                 seed=_texture_seed(rng)),
        Frustum(bottom_radius=r, top_radius=head_r, height=head, x=body / 2 + head / 2, y=0.0, z=head_r - head / 2,
                pitch=math.pi / 2, color=color, seed=_texture_seed(rng)),
    ]
    return parts, 2 * head_r, math.hypot(body / 2 + head, head_r)


_BUILDERS = {
    "soda_can": _soda_can,
    "food_can": _food_can,
    "coffee_mug": _mug,
    "bowl": _bowl,
    "cereal_box": _cereal_box,
    "food_box": _food_box,
    "ball": _ball,
    "apple": _apple,
    "banana": _banana,
    "water_bottle": _water_bottle,
    "flashlight": _flashlight,
}


def __dir__() -> list[str]:
    return sorted(__all__)
