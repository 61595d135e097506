"""Seed 002's RGB-D rig: :class:`KinectCamera`, :class:`ColorCamera`, :class:`CameraRig`,
:func:`look_at` and the frames they render (:class:`RgbdFrame`).

Frames and units (OpenCV's conventions; metres, radians):

* camera frame: x right, y down, z forward (the optical axis); pixel ``(u, v)`` is column ``u``,
  row ``v`` (row 0 at the top), its centre at integer ``(u, v)``: a camera-frame point
  ``(x, y, z)`` projects to ``u = fx x / z + cx``, ``v = fy y / z + cy`` (seed 002, eq. 3.7);
* a pose is ``position`` (the optical centre, world frame, z up) and ``rotation``, the 3 x 3
  world-from-camera rotation (``v_world = rotation @ v_camera``; its columns are the camera's
  right, down and forward axes in the world). :func:`look_at` builds one. Rotations within 1e-3
  of orthonormal are accepted and replaced by the nearest rotation (seed 002's printed
  extrinsic R needs that);
* the floor, the plane z = 0, is part of every render: ``object_index`` -1, albedo
  ``floor_color`` (default ``RGBD_DEFAULTS["floor_albedo"]``, a grey-beige); a ray that hits
  nothing reads ``object_index`` -2, black, no depth. Objects come from :class:`afford.Scene`
  (index = position in ``scene.objects``) and show their appearance (colour and procedural
  texture, evaluated at the hit point in the part's own frame).

Calibration (seed 002, eqs. 3.3 and 3.5): the Kinect is 640 x 480, fx 521.1204, fy 520.5478,
cx 313.4031, cy 256.1400; the HD camera fx 990.2451, fy 989.2745, cx 670.8475, cy 418.1278 at
1280 x 960 (the thesis prints no size; that one is 4:3 like the Kinect at twice its size, its
65.8 x 51.8 deg field of view just contains the Kinect's 63.1 x 49.5 deg, and the principal point
lies 31 and 62 px from the image centre); ``X_camera = R X_kinect + T`` with R as printed and T =
(14.7016, 40.8244, 0.6894) read as millimetres (metres or centimetres would put the cameras
43 m or 43 cm apart), i.e. ``translation_m = (0.0147016, 0.0408244, 0.0006894)``.

Shading is Lambertian: ``albedo (ambient + diffuse max(0, n . l))``. The default :class:`Light`
is uniform illumination (seed 002, Table 4.1): ambient 1, diffuse 0, under which a Lambertian
surface shows its albedo whatever its orientation.

The Kinect's depth effects (each switchable; ``KinectCamera(noise=False)`` turns all off, leaving
the exact depth wherever a ray hits):

* ``min_depth_m = 0.45``: the blind zone (seed 002); ``max_depth_m = 5.0``: the far limit (the
  range Khoshelham & Elberink 2012 calibrated);
* ``depth_noise = "khoshelham"``: Gaussian, ``sigma_z = 1.425e-3 z^2`` m (Khoshelham & Elberink
  2012, Sensors 12(2)); ``"nguyen"``: ``0.0012 + 0.0019 (z - 0.4)^2`` plus the surface-angle term
  (Nguyen, Izadi & Lovell 2012, 3DIMPVT); ``"off"``;
* ``disparity_step_px = 1/8`` with ``baseline_m = 0.075``: depth read as ``f b / d`` with the
  disparity ``d`` rounded to 1/8 pixel, ``f = fx`` (Konolige & Mihelich, Kinect calibration, 2011);
* ``edge_dropout = 0.5``: pixels whose 4-neighbour's depth jumps by more than
  ``edge_jump_fraction = 4 %`` (or sees nothing) lose their depth with that probability
  (projector shadow, matching window: Khoshelham & Elberink 2012; Andersen et al. 2012);
* ``black_dropout = 0.95``: pixels on surfaces of albedo luminance below ``black_albedo = 0.1``
  lose their depth with that probability (seed 002, section 3.2.3: black objects are not seen
  in depth).

Noise is seeded (``seed`` of :meth:`KinectCamera.render`): row ``v`` draws from ChaCha8 stream
``v``, so a frame is bit-identical for the same inputs at any thread count. Two ray casters agree
within 1e-4 m on every pixel: ``path="fast"`` (analytic, each object over the pixel rectangle its
bounding sphere projects to) and ``path="reference"`` (parry). ``object_index`` is the
simulator's ground truth: for evaluation only, never an input to a learner.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any, Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford.exceptions import ShapeError
from afford.scanner import _readonly
from afford.scene import Scene

__all__ = [
    "COLOR_INTRINSICS",
    "KINECT_INTRINSICS",
    "OBJECT_INDEX_FLOOR",
    "OBJECT_INDEX_NOTHING",
    "RGBD_DEFAULTS",
    "CameraRig",
    "ColorCamera",
    "Intrinsics",
    "KinectCamera",
    "Light",
    "RgbdFrame",
    "RigFrames",
    "look_at",
]

#: afford-core's defaults (intrinsics, rig extrinsics, effects, light, floor): their one home.
RGBD_DEFAULTS: dict[str, Any] = dict(_core.RGBD_DEFAULTS)
#: ``object_index`` of a pixel that sees the floor (z = 0).
OBJECT_INDEX_FLOOR: int = int(RGBD_DEFAULTS["hit_floor"])
#: ``object_index`` of a pixel whose ray hits nothing.
OBJECT_INDEX_NOTHING: int = int(RGBD_DEFAULTS["hit_nothing"])

RenderPath = Literal["fast", "reference"]


class Intrinsics(NamedTuple):
    """A pinhole camera: image size (pixels) and the matrix ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def resized(self, width: int, height: int) -> Intrinsics:
        """The same camera imaging at ``width x height``: focal lengths scaled by the size
        ratios, the principal point scaled about the pixel centres (``(c + 0.5) s - 0.5``), so
        the field of view is the same (for small, fast test images)."""
        w = _validate.integer("width", width, minimum=1)
        h = _validate.integer("height", height, minimum=1)
        sx, sy = w / self.width, h / self.height
        return Intrinsics(w, h, self.fx * sx, self.fy * sy, (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5)


#: The Kinect's intrinsics (seed 002, eq. 3.3).
KINECT_INTRINSICS = Intrinsics(*RGBD_DEFAULTS["kinect_intrinsics"])
#: The HD camera's intrinsics (seed 002, eq. 3.3), at 1280 x 960 (see the module docstring).
COLOR_INTRINSICS = Intrinsics(*RGBD_DEFAULTS["color_intrinsics"])


def _intrinsics(name: str, value: Any) -> tuple[int, int, float, float, float, float]:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 6:
        raise _validate.type_error(name, value, "an Intrinsics (width, height, fx, fy, cx, cy)")
    w, h, fx, fy, cx, cy = value
    return (
        _validate.integer(f"{name}.width", w),
        _validate.integer(f"{name}.height", h),
        _validate.real(f"{name}.fx", fx),
        _validate.real(f"{name}.fy", fy),
        _validate.real(f"{name}.cx", cx),
        _validate.real(f"{name}.cy", cy),
    )


def _sized(value: Any, width: Any, height: Any) -> tuple[int, int, float, float, float, float]:
    """Validated intrinsics, resized when ``width`` or ``height`` is given (the other keeps its size)."""
    checked = Intrinsics(*_intrinsics("intrinsics", value))
    if width is None and height is None:
        return tuple(checked)  # type: ignore[return-value]
    resized = checked.resized(checked.width if width is None else width, checked.height if height is None else height)
    return tuple(resized)  # type: ignore[return-value]


def _vector3(name: str, value: Any) -> tuple[float, float, float]:
    if value is None or isinstance(value, (str, bytes, int, float)):
        raise _validate.type_error(name, value, "three numbers (x, y, z)")
    array = _validate.real_array(name, value)
    if array.shape != (3,):
        raise ShapeError(f"{name} has shape {array.shape}, expected (3,)")
    x, y, z = (float(v) for v in array)
    return (x, y, z)


def _matrix3(name: str, value: Any) -> list[list[float]]:
    if value is None or isinstance(value, (str, bytes, int, float)):
        raise _validate.type_error(name, value, "a 3 x 3 rotation matrix")
    array = _validate.real_array(name, value)
    if array.shape != (3, 3):
        raise ShapeError(f"{name} has shape {array.shape}, expected (3, 3)")
    return [[float(v) for v in row] for row in array]


def _scene(value: Any) -> Any:
    if not isinstance(value, Scene):
        raise _validate.type_error("scene", value, "an afford.Scene")
    return value._native


def _path(value: Any) -> bool:
    if value not in ("fast", "reference"):
        raise _validate.type_error("path", value, '"fast" or "reference"')
    return bool(value == "reference")


@dataclass(frozen=True, kw_only=True)
class Light:
    """A uniform (ambient) term plus one directional light; Lambertian shading
    ``albedo (ambient + diffuse max(0, n . direction))``, clamped to 1.

    Parameters
    ----------
    direction : (float, float, float), default (0, 0, 1)
        Towards the light (world frame; normalised by the core).
    diffuse : float, default 0.0
        Strength of the directional term, in [0, 100].
    ambient : float, default 1.0
        Strength of the uniform term, in [0, 100].

    The default is uniform illumination (seed 002, Table 4.1): every surface shows its albedo.
    """

    direction: tuple[float, float, float] = tuple(RGBD_DEFAULTS["light"][0])  # type: ignore[assignment]
    diffuse: float = float(RGBD_DEFAULTS["light"][1])
    ambient: float = float(RGBD_DEFAULTS["light"][2])

    def _native(self) -> tuple[tuple[float, float, float], float, float]:
        return (
            _vector3("light.direction", self.direction),
            _validate.real("light.diffuse", self.diffuse),
            _validate.real("light.ambient", self.ambient),
        )


def _light(value: Any) -> tuple[tuple[float, float, float], float, float]:
    if value is None:
        return Light()._native()
    if not isinstance(value, Light):
        raise _validate.type_error("light", value, "an afford.rgbd.Light or None")
    return value._native()


def _floor(value: Any) -> tuple[float, float, float]:
    if value is None:
        x, y, z = RGBD_DEFAULTS["floor_albedo"]
        return (float(x), float(y), float(z))
    return _vector3("floor_color", value)


class RgbdFrame:
    """One rendered frame: read-only arrays, row 0 at the top, column 0 at the left.

    Not constructed directly: returned by :meth:`KinectCamera.render`, :meth:`ColorCamera.render`
    and :meth:`CameraRig.render`.

    Attributes
    ----------
    depth : ndarray of float32, shape (H, W)
        Depth along the optical axis (m), as a Kinect reports it; NaN where not ``valid``.
    rgb : ndarray of uint8, shape (H, W, 3)
        Colour (albedo x shading, 0-255); not affected by depth dropouts.
    object_index : ndarray of int32, shape (H, W)
        What each ray really hit: the object's index in the scene, -1 the floor, -2 nothing.
        Ground truth, for evaluation only; never an input to a learner.
    valid : ndarray of bool, shape (H, W)
        Where ``depth`` holds a reading.
    intrinsics : Intrinsics
    position : ndarray of float64, shape (3,)
        The optical centre (world, m).
    rotation : ndarray of float64, shape (3, 3)
        World-from-camera rotation.
    """

    __slots__ = ("__dict__", "_native")

    def __init__(self, native: Any) -> None:
        self._native = native

    @cached_property
    def depth(self) -> NDArray[np.float32]:
        return _readonly(self._native.depth)

    @cached_property
    def rgb(self) -> NDArray[np.uint8]:
        return _readonly(self._native.rgb)

    @cached_property
    def object_index(self) -> NDArray[np.int32]:
        return _readonly(self._native.object_index)

    @cached_property
    def valid(self) -> NDArray[np.bool_]:
        return _readonly(self._native.valid)

    @cached_property
    def intrinsics(self) -> Intrinsics:
        return Intrinsics(*self._native.intrinsics)

    @cached_property
    def position(self) -> NDArray[np.float64]:
        return _readonly(np.array(self._native.position, dtype=np.float64))

    @cached_property
    def rotation(self) -> NDArray[np.float64]:
        return _readonly(self._native.rotation)

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``."""
        return (self.intrinsics.height, self.intrinsics.width)

    def points(self) -> NDArray[np.float32]:
        """The measured points in the camera frame (m), ``(H * W, 3)`` float32: row
        ``v * W + u`` is pixel ``(u, v)``, ``((u - cx) / fx z, (v - cy) / fy z, z)``, NaN where not
        valid (the form :mod:`afford.cloud` takes; ``.reshape(H, W, 3)`` gives the organised cloud)."""
        return _readonly(self._native.points_camera())

    def points_world(self) -> NDArray[np.float32]:
        """The measured points in the world frame (m), ordered and NaN like :meth:`points`."""
        return _readonly(self._native.points_world())

    def __repr__(self) -> str:
        h, w = self.shape
        p = ", ".join(f"{v:.3g}" for v in self.position)
        return f"<afford.RgbdFrame {w}x{h} valid={self.valid.mean():.1%} position=({p})>"


class KinectCamera:
    """The Kinect of seed 002: a registered 640 x 480 depth + colour camera with the sensor's
    depth effects (see the module docstring for each effect and its source).

    Parameters
    ----------
    noise : bool, default True
        Every effect on (``RGBD_DEFAULTS["kinect_effects"]``) or, with False, every effect off
        (exact depth wherever a ray hits). An effect keyword given explicitly overrides either.
    intrinsics : Intrinsics, optional
        Default :data:`KINECT_INTRINSICS`.
    width, height : int, optional
        Image size: the intrinsics (given or default) :meth:`Intrinsics.resized` to it, the
        same field of view.
    min_depth_m, max_depth_m : float, optional
        The blind zone and far limit (m).
    depth_noise : {"khoshelham", "nguyen", "off"}, optional
    depth_noise_per_m : float, optional
        Khoshelham's ``sigma_z / z^2`` (1/m).
    disparity_step_px, baseline_m : float, optional
        Disparity quantisation step (pixels; 0 = off) and baseline (m).
    edge_jump_fraction, edge_dropout : float, optional
        Depth-edge test and dropout probability (0 = off).
    black_albedo, black_dropout : float, optional
        Black-surface luminance threshold and dropout probability (0 = off).

    Raises
    ------
    afford.InvalidParameterError
        A bad value, naming it (e.g. ``fx``, ``width``, ``edge_dropout``).
    afford.InvalidTypeError
        A wrong type.

    Examples
    --------
    >>> import afford
    >>> scene = afford.Scene(objects=[afford.Box(size=(0.3, 0.3, 0.4), x=1.5, y=0.0)])
    >>> position, rotation = afford.look_at((0.0, 0.0, 1.0), (1.5, 0.0, 0.2))
    >>> frame = afford.KinectCamera().render(scene, position=position, rotation=rotation, seed=1)
    >>> frame.depth.shape, frame.rgb.shape, frame.points().shape
    ((480, 640), (480, 640, 3), (307200, 3))
    """

    __slots__ = ("_native",)

    @_validate.native_types
    def __init__(
        self,
        noise: bool = True,
        *,
        intrinsics: Intrinsics | tuple[int, int, float, float, float, float] | None = None,
        width: int | None = None,
        height: int | None = None,
        min_depth_m: float | None = None,
        max_depth_m: float | None = None,
        depth_noise: str | None = None,
        depth_noise_per_m: float | None = None,
        disparity_step_px: float | None = None,
        baseline_m: float | None = None,
        edge_jump_fraction: float | None = None,
        edge_dropout: float | None = None,
        black_albedo: float | None = None,
        black_dropout: float | None = None,
    ) -> None:
        base = dict(RGBD_DEFAULTS["kinect_effects" if _validate.boolean("noise", noise) else "kinect_effects_off"])
        given = {
            "min_depth_m": min_depth_m,
            "max_depth_m": max_depth_m,
            "depth_noise": depth_noise,
            "depth_noise_per_m": depth_noise_per_m,
            "disparity_step_px": disparity_step_px,
            "baseline_m": baseline_m,
            "edge_jump_fraction": edge_jump_fraction,
            "edge_dropout": edge_dropout,
            "black_albedo": black_albedo,
            "black_dropout": black_dropout,
        }
        for name, value in given.items():
            if value is not None:
                base[name] = _validate.text(name, value) if name == "depth_noise" else _validate.real(name, value)
        chosen = _sized(KINECT_INTRINSICS if intrinsics is None else intrinsics, width, height)
        self._native = _core.KinectCamera(chosen, **base)

    @property
    def intrinsics(self) -> Intrinsics:
        """The intrinsics."""
        return Intrinsics(*self._native.intrinsics)

    @property
    def effects(self) -> dict[str, Any]:
        """The depth effects as a dict (the keywords of the constructor)."""
        return dict(self._native.effects)

    @_validate.native_types
    def render(
        self,
        scene: Scene,
        *,
        position: ArrayLike,
        rotation: ArrayLike,
        seed: int = 0,
        light: Light | None = None,
        floor_color: ArrayLike | None = None,
        path: RenderPath = "fast",
        threads: int | None = None,
    ) -> RgbdFrame:
        """Renders ``scene`` and the floor from the pose ``(position, rotation)``.

        Parameters
        ----------
        scene : afford.Scene
        position : array_like, shape (3,)
            Optical centre (world, m).
        rotation : array_like, shape (3, 3)
            World-from-camera rotation (OpenCV camera axes).
        seed : int, default 0
            Seed of the noise and dropouts, in ``[0, 2**64)``.
        light : Light, optional
            Default: uniform illumination.
        floor_color : (r, g, b) in [0, 1], optional
            The floor's albedo.
        path : {"fast", "reference"}
        threads : int, optional
            Run on a pool of exactly this many threads.

        Raises
        ------
        afford.InvalidParameterError
            NaN position, a rotation that is not one, bad light or floor colour.
        afford.ShapeError, afford.InvalidTypeError
            Wrong shapes or types.
        """
        native = self._native.render(
            _scene(scene),
            _vector3("position", position),
            _matrix3("rotation", rotation),
            seed=_validate.integer("seed", seed, maximum=2**64 - 1),
            light=_light(light),
            floor_albedo=_floor(floor_color),
            reference=_path(path),
            threads=_validate.threads(threads),
        )
        return RgbdFrame(native)

    def __repr__(self) -> str:
        i = self.intrinsics
        return f"<afford.KinectCamera {i.width}x{i.height} fx={i.fx:g} fy={i.fy:g} effects={self.effects}>"


class ColorCamera:
    """The HD colour camera of seed 002 (1280 x 960, :data:`COLOR_INTRINSICS`): the frame of
    :class:`KinectCamera` without any depth effect (depth exact wherever a ray hits).

    Parameters
    ----------
    intrinsics : Intrinsics, optional
        Default :data:`COLOR_INTRINSICS`.
    width, height : int, optional
        Image size, as for :class:`KinectCamera`.
    """

    __slots__ = ("_native",)

    @_validate.native_types
    def __init__(
        self,
        *,
        intrinsics: Intrinsics | tuple[int, int, float, float, float, float] | None = None,
        width: int | None = None,
        height: int | None = None,
    ) -> None:
        self._native = _core.ColorCamera(_sized(COLOR_INTRINSICS if intrinsics is None else intrinsics, width, height))

    @property
    def intrinsics(self) -> Intrinsics:
        """The intrinsics."""
        return Intrinsics(*self._native.intrinsics)

    @_validate.native_types
    def render(
        self,
        scene: Scene,
        *,
        position: ArrayLike,
        rotation: ArrayLike,
        light: Light | None = None,
        floor_color: ArrayLike | None = None,
        path: RenderPath = "fast",
        threads: int | None = None,
    ) -> RgbdFrame:
        """Renders ``scene`` and the floor from ``(position, rotation)``; see
        :meth:`KinectCamera.render` (there is no noise, hence no seed)."""
        native = self._native.render(
            _scene(scene),
            _vector3("position", position),
            _matrix3("rotation", rotation),
            light=_light(light),
            floor_albedo=_floor(floor_color),
            reference=_path(path),
            threads=_validate.threads(threads),
        )
        return RgbdFrame(native)

    def __repr__(self) -> str:
        i = self.intrinsics
        return f"<afford.ColorCamera {i.width}x{i.height} fx={i.fx:g} fy={i.fy:g}>"


class RigFrames(NamedTuple):
    """The two frames of one :meth:`CameraRig.render`."""

    kinect: RgbdFrame
    color: RgbdFrame


class CameraRig:
    """A Kinect and an HD camera on one mount: ``X_camera = R X_kinect + T`` (seed 002, eq. 3.6).

    Parameters
    ----------
    kinect : KinectCamera, optional
        Default ``KinectCamera()``.
    color : ColorCamera, optional
        Default ``ColorCamera()``.
    rotation : array_like, shape (3, 3), optional
        R (eq. 3.5 as printed by default); within 1e-3 of a rotation.
    translation_m : array_like, shape (3,), optional
        T in metres (eq. 3.5's millimetres / 1000 by default).
    """

    __slots__ = ("_native", "color", "kinect")

    @_validate.native_types
    def __init__(
        self,
        kinect: KinectCamera | None = None,
        color: ColorCamera | None = None,
        *,
        rotation: ArrayLike | None = None,
        translation_m: ArrayLike | None = None,
    ) -> None:
        kinect = KinectCamera() if kinect is None else kinect
        color = ColorCamera() if color is None else color
        if not isinstance(kinect, KinectCamera):
            raise _validate.type_error("kinect", kinect, "an afford.KinectCamera")
        if not isinstance(color, ColorCamera):
            raise _validate.type_error("color", color, "an afford.ColorCamera")
        self.kinect: KinectCamera = kinect
        self.color: ColorCamera = color
        self._native = _core.CameraRig(
            kinect._native,
            color._native,
            _matrix3("rotation", RGBD_DEFAULTS["rig_rotation"] if rotation is None else rotation),
            _vector3("translation_m", RGBD_DEFAULTS["rig_translation_m"] if translation_m is None else translation_m),
        )

    @property
    def rotation(self) -> NDArray[np.float64]:
        """R as given, (3, 3)."""
        return _readonly(np.array(self._native.rotation, dtype=np.float64))

    @property
    def translation_m(self) -> NDArray[np.float64]:
        """T (m), (3,)."""
        return _readonly(np.array(self._native.translation_m, dtype=np.float64))

    @_validate.native_types
    def color_pose(
        self, *, position: ArrayLike, rotation: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The HD camera's ``(position, rotation)`` when the Kinect is at ``(position, rotation)``:
        rotation ``R_wk R^T``, centre ``p_k - R_wk R^T T`` (R replaced by its nearest rotation)."""
        p, r = self._native.color_pose(_vector3("position", position), _matrix3("rotation", rotation))
        return np.array(p, dtype=np.float64), np.array(r, dtype=np.float64)

    @_validate.native_types
    def render(
        self,
        scene: Scene,
        *,
        position: ArrayLike,
        rotation: ArrayLike,
        seed: int = 0,
        light: Light | None = None,
        floor_color: ArrayLike | None = None,
        path: RenderPath = "fast",
        threads: int | None = None,
    ) -> RigFrames:
        """Both frames with the Kinect at ``(position, rotation)``; see :meth:`KinectCamera.render`."""
        k, c = self._native.render(
            _scene(scene),
            _vector3("position", position),
            _matrix3("rotation", rotation),
            seed=_validate.integer("seed", seed, maximum=2**64 - 1),
            light=_light(light),
            floor_albedo=_floor(floor_color),
            reference=_path(path),
            threads=_validate.threads(threads),
        )
        return RigFrames(RgbdFrame(k), RgbdFrame(c))

    @_validate.native_types
    def project_pixel(self, u: float, v: float, depth_m: float) -> tuple[float, float]:
        """Kinect pixel ``(u, v)`` at depth ``depth_m`` in the HD image, by seed 002's eqs.
        3.8-3.12 exactly: ``X = (u - c_kx) / f_kx Z``, ``Y = (v - c_ky) / f_ky Z``;
        ``[X_c, Y_c] = [R | T] [X, Y, Z, 1]`` (the first two rows, R as given, T in m);
        ``x = X_c / Z f_cx + c_cx``, ``y = Y_c / Z f_cy + c_cy``, dividing by the Kinect's Z as the
        thesis assumes (both cameras see a point at the same depth)."""
        x, y = self._native.project_pixel(
            _validate.real("u", u), _validate.real("v", v), _validate.real("depth_m", depth_m)
        )
        return (x, y)

    @_validate.native_types
    def project_box(
        self, u0: float, v0: float, u1: float, v1: float, depth_m: float
    ) -> tuple[float, float, float, float]:
        """The HD-image box ``(x0, y0, x1, y1)`` of the Kinect pixel box ``[u0, u1] x [v0, v1]`` at
        depth ``depth_m``: its four corners through :meth:`project_pixel`, then their min and
        max (section 3.2.3: "transforming and projecting only the 4 points corresponding to the
        boundary")."""
        x0, y0, x1, y1 = self._native.project_box(
            _validate.real("u0", u0),
            _validate.real("v0", v0),
            _validate.real("u1", u1),
            _validate.real("v1", v1),
            _validate.real("depth_m", depth_m),
        )
        return (x0, y0, x1, y1)

    def __repr__(self) -> str:
        return f"<afford.CameraRig kinect={self.kinect!r} color={self.color!r}>"


@_validate.native_types
def look_at(
    eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 0.0, 1.0)
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The pose ``(position, rotation)`` of a camera at ``eye`` looking at ``target``, the image's
    up (-y) as close to ``up`` as possible: z = forward, x = right = forward x up, y = down.

    Raises
    ------
    afford.InvalidParameterError
        ``target`` equal to ``eye``, ``up`` zero or parallel to the view, non-finite values.

    Examples
    --------
    >>> import afford
    >>> position, rotation = afford.look_at((0.0, 0.0, 1.0), (2.0, 0.0, 1.0))
    >>> rotation[:, 2].round(6).tolist()  # the optical axis, world +x
    [1.0, 0.0, 0.0]
    """
    p, r = _core.look_at(_vector3("eye", eye), _vector3("target", target), _vector3("up", up))
    return np.array(p, dtype=np.float64), np.array(r, dtype=np.float64)


def __dir__() -> list[str]:
    return sorted(__all__)
