"""The stereo-like range + grey camera of seed 003 (Kim et al., sections III-F and IV-A) and
the outdoor :class:`Terrain` it looks at.

Geometry (radians and metres; z up):

* the terrain is a height field of ``(ny, nx)`` nodes ``cell_m`` apart from ``origin_m``
  (``heights_m[iy, ix]``), triangulated like parry's / Rapier's ``HeightField``; each of the
  ``(ny - 1, nx - 1)`` cells has a surface code (:data:`SURFACE_CLASSES`: 0 ground,
  1 tall grass, 2 dense grass); grass is a volume of world-fixed blades up to 0.8 m (tall) or
  0.75 m (dense) that returns ranges like tall structure; logs lie on the ground along
  ``yaw_rad``, trees stand upright;
* the camera is a 256 x 192 pinhole (70 deg horizontal field of view) ``mount_forward_m = 0.3``
  ahead of and ``mount_height_m = 1.0`` above the robot base pose, pitched
  ``mount_pitch_down_rad = 20 deg`` down; ``robot_pose = (x, y, z, yaw, pitch, roll)`` with
  rotation ``Rz(yaw) Ry(pitch) Rx(roll)``, positive pitch nose down; row 0 is the top.
* stereo error model: depth noise ``sigma_z = k z^2`` with ``k = disparity_noise_px /
  (focal_px * baseline_m)`` (0.0046 / m at the defaults: 5 mm at 1 m, 11 cm at 5 m), and
  dropouts (a base rate, more at long range, more on untextured pixels). The grey image has no
  noise and no dropouts; its texture depends on the world point only.

Noise depends on ``(seed, frame_index)``: frames differ, and a frame repeats bit-identically at
any thread count. ``CameraFrame.truth_class`` is the simulator's ground truth for evaluation
and figures only; never feed it to a learner.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping, NamedTuple, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford import exceptions as afford_exceptions
from afford import features as afford_features
from afford.scanner import _readonly

if TYPE_CHECKING:
    from afford.sim import OutdoorWorld

# A world's terrain never changes (reset moves only the robot): build it once per world.
_WORLD_TERRAINS: weakref.WeakKeyDictionary[Any, Terrain] = weakref.WeakKeyDictionary()

__all__ = [
    "PIXEL_CLASSES",
    "SURFACE_CLASSES",
    "CameraFrame",
    "FramePatches",
    "StereoCamera",
    "Terrain",
    "patch_features_of",
]

SURFACE_CLASSES: tuple[str, ...] = tuple(_core.SURFACE_CLASSES)
"""Surface codes of terrain cells, in code order: ``ground, tall_grass, dense_grass``."""

PIXEL_CLASSES: tuple[str, ...] = tuple(_core.PIXEL_CLASSES)
"""Codes of :attr:`CameraFrame.truth_class`: ``ground, tall_grass, dense_grass, log, tree, sky``."""


class Terrain:
    """An outdoor height field with a surface class per cell and logs and trees on it.

    Parameters
    ----------
    origin_m : (float, float)
        World ``(x, y)`` of node ``(0, 0)`` (m).
    cell_m : float
        Node spacing (m), positive.
    heights_m : array_like of float, shape (ny, nx)
        Ground height of each node (m), ``heights_m[iy, ix]`` at
        ``(origin_m[0] + ix cell_m, origin_m[1] + iy cell_m)``.
    surface : array_like of int, shape (ny - 1, nx - 1)
        Surface code of each cell (:data:`SURFACE_CLASSES`).
    obstacles : sequence of dict
        Each ``{"kind": "log" | "tree", "x_m", "y_m", "yaw_rad" (default 0), "radius_m",
        "length_m"}``: a log's length or a tree's height.
    texture_seed : int, default 0
        Seed of the procedural grey-level texture and of the grass blades.

    Raises
    ------
    afford.InvalidParameterError, afford.ShapeError
        Bad values or shapes, naming the parameter (e.g. ``surface[3, 4]``, ``obstacles[2].kind``).
    """

    __slots__ = ("_native",)

    def __init__(
        self,
        origin_m: tuple[float, float],
        cell_m: float,
        heights_m: ArrayLike,
        surface: ArrayLike,
        obstacles: Sequence[Mapping[str, Any]] = (),
        texture_seed: int = 0,
    ) -> None:
        origin = _validate.real_array("origin_m", origin_m)
        if origin.shape != (2,):
            raise afford_exceptions.ShapeError(f"origin_m has shape {origin.shape}, expected (2,)")
        heights = _validate.real_array("heights_m", heights_m)
        if heights.ndim != 2:
            raise afford_exceptions.ShapeError(f"heights_m has shape {heights.shape}, expected (ny, nx)")
        codes = np.asarray(surface)
        if codes.dtype.kind not in "iu":
            raise afford_exceptions.DTypeError(f"surface must hold integer codes, got dtype {codes.dtype}")
        if codes.size and (codes.min() < 0 or codes.max() > 255):
            raise afford_exceptions.InvalidParameterError(
                f"invalid surface: codes must be in 0..{len(SURFACE_CLASSES) - 1}"
            )
        self._native = _core.Terrain(
            (float(origin[0]), float(origin[1])),
            _validate.real("cell_m", cell_m),
            np.ascontiguousarray(heights, dtype=np.float32),
            np.ascontiguousarray(codes, dtype=np.uint8),
            [dict(o) for o in obstacles],
            _validate.integer("texture_seed", texture_seed, maximum=2**64 - 1),
        )

    origin_m = property(lambda self: self._native.origin_m, doc="World (x, y) of node (0, 0) (m).")
    cell_m = property(lambda self: self._native.cell_m, doc="Node spacing (m).")
    texture_seed = property(lambda self: self._native.texture_seed, doc="Seed of the texture and grass.")
    bounds_m = property(lambda self: self._native.bounds_m, doc="(x_min, y_min, x_max, y_max) (m).")

    @property
    def heights_m(self) -> NDArray[np.float32]:
        """Node heights, ``(ny, nx)`` float32 (a read-only copy)."""
        return _readonly(self._native.heights_m)

    @property
    def surface(self) -> NDArray[np.uint8]:
        """Surface codes, ``(ny - 1, nx - 1)`` uint8 (a read-only copy)."""
        return _readonly(self._native.surface)

    @property
    def obstacles(self) -> list[dict[str, Any]]:
        """The obstacles as dicts (a copy)."""
        return self._native.obstacles

    def surface_height_at(self, x_m: float, y_m: float) -> float:
        """Ground height (m) at world ``(x, y)`` on the triangulated surface, clamped at the edge."""
        return self._native.surface_height_at(_validate.real("x_m", x_m), _validate.real("y_m", y_m))

    def __repr__(self) -> str:
        ny, nx = self._native.heights_m.shape
        return f"<afford.camera.Terrain {nx}x{ny} nodes, cell {self.cell_m:g} m, {len(self.obstacles)} obstacles>"

    @classmethod
    def of(cls, world: OutdoorWorld) -> Terrain:
        """The terrain of an :class:`afford.sim.OutdoorWorld` (built once per world, then reused)."""
        from afford.sim import OutdoorWorld

        if not isinstance(world, OutdoorWorld):
            raise _validate.type_error("world", world, "an afford.sim.OutdoorWorld")
        cached = _WORLD_TERRAINS.get(world)
        if cached is None:
            cached = _WORLD_TERRAINS[world] = cls(**world.terrain_arrays())
        return cached


@dataclass(frozen=True, repr=False)
class CameraFrame:
    """One rendered frame: read-only ``(H, W)`` arrays, row 0 at the top."""

    points_m: NDArray[np.float32]
    """``(H, W, 3)``: measured world-frame point of each pixel (m); NaN where not valid."""
    valid: NDArray[np.bool_]
    """``(H, W)``: True where the stereo-like sensor returned a point."""
    range_m: NDArray[np.float32]
    """``(H, W)``: measured range along the pixel's ray (m); NaN where not valid."""
    grey: NDArray[np.float32]
    """``(H, W)``: grey level in ``[0, 1]`` of every pixel (no noise, no dropouts)."""
    height_above_ground_m: NDArray[np.float32]
    """``(H, W)``: measured point's z minus the terrain's ground height at its (x, y) (m); NaN
    where not valid. Sensing plus the simulator's exact ground model (standing in for a robot's
    ground estimate); the input of the patch features' height histogram."""
    truth_class: NDArray[np.uint8]
    """``(H, W)``: :data:`PIXEL_CLASSES` code of what each ray really hit. Ground truth for
    evaluation and figures ONLY; never an input to a learner."""
    origin_m: NDArray[np.float64]
    """``(3,)``: optical centre in the world frame (m)."""
    rotation: NDArray[np.float64]
    """``(3, 3)``: camera-to-world rotation (columns: optical axis, image left, image up)."""
    robot_pose: tuple[float, float, float, float, float, float]
    """``(x, y, z, yaw, pitch, roll)`` of the robot base."""
    frame_index: int
    """The index that keyed the noise."""

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``."""
        h, w = self.grey.shape
        return (h, w)

    def __repr__(self) -> str:
        h, w = self.shape
        pose = ", ".join(f"{v:.3g}" for v in self.robot_pose)
        return f"<afford.camera.CameraFrame {h}x{w} frame_index={self.frame_index} valid={self.valid.mean():.1%} robot_pose=({pose})>"


class FramePatches(NamedTuple):
    """The patch features of one frame (:func:`patch_features_of`); unpacks as a 3-tuple."""

    features: NDArray[np.float32]
    """``(K, 13)`` float32: the 5-bin height histogram, then the 8-bin Laws-texture histogram, per kept patch."""
    centres_xy: NDArray[np.float32]
    """``(K, 2)`` float32: mean world ``(x, y)`` of each kept patch's valid points (m)."""
    patch_index: NDArray[np.int64]
    """``(K,)`` int64: row-major index ``row * grid_cols + col`` of each kept patch in the patch grid."""

    def __repr__(self) -> str:
        return f"FramePatches({len(self.features)} patches x {self.features.shape[1]} features)"


_DEFAULTS: dict[str, Any] = dict(_core.CAMERA_DEFAULTS)
"""The camera's defaults, from their one home: afford-core's ``CameraConfig::default()``."""


class StereoCamera:
    """The stereo-like range + grey camera of seed 003 (see the module docs for the model).

    Parameters
    ----------
    width, height : int, default 256, 192
        Image size (pixels), each in ``[2, 8192]``.
    h_fov_rad : float, default radians(70)
        Horizontal field of view, in ``(0, radians(170)]``.
    mount_forward_m, mount_height_m : float, default 0.3, 1.0
        Optical centre ahead of and above the robot base pose (m).
    mount_pitch_down_rad : float, default radians(20)
        Optical axis below the robot's heading, in ``(-pi/2, pi/2)``.
    max_range_m : float, default 12.0
        Stereo returns beyond this range are invalid (m).
    render_range_m : float, default 40.0
        Grey levels are rendered to this range, sky beyond (m); at least ``max_range_m``.
    baseline_m, disparity_noise_px : float, default 0.12, 0.1
        Stereo baseline and disparity noise: depth noise ``disparity_noise_px / (focal_px
        baseline_m) z^2`` (0 disables it).
    dropout_base, dropout_far, dropout_untextured : float, default 0.02, 0.3, 0.5
        Dropout probabilities: everywhere, extra at ``max_range_m`` (growing with the squared
        range), and on perfectly uniform pixels.
    texture_contrast_ref : float, default 0.01
        Grey contrast (mean absolute difference to the 4 neighbours) at which the untextured
        dropout falls to 1/e of its value.
    seed : int, default 0
        Root seed of the noise and dropouts.

    Raises
    ------
    afford.InvalidParameterError
        A ValueError naming the parameter, e.g. ``invalid dropout_base = 1.5: must be a
        probability in [0, 1]``.

    Examples
    --------
    >>> import numpy as np, afford.camera as cam
    >>> terrain = cam.Terrain((-5.0, -5.0), 0.25, np.zeros((41, 81)), np.zeros((40, 80), np.uint8))
    >>> frame = cam.StereoCamera(seed=1).render(terrain, (0.0, 0.0, 0.2, 0.0, 0.0, 0.0))
    >>> frame.grey.shape, frame.points_m.shape
    ((192, 256), (192, 256, 3))
    """

    __slots__ = ("_native",)

    def __init__(
        self,
        *,
        width: int = _DEFAULTS["width"],
        height: int = _DEFAULTS["height"],
        h_fov_rad: float = _DEFAULTS["h_fov_rad"],
        mount_forward_m: float = _DEFAULTS["mount_forward_m"],
        mount_height_m: float = _DEFAULTS["mount_height_m"],
        mount_pitch_down_rad: float = _DEFAULTS["mount_pitch_down_rad"],
        max_range_m: float = _DEFAULTS["max_range_m"],
        render_range_m: float = _DEFAULTS["render_range_m"],
        baseline_m: float = _DEFAULTS["baseline_m"],
        disparity_noise_px: float = _DEFAULTS["disparity_noise_px"],
        dropout_base: float = _DEFAULTS["dropout_base"],
        dropout_far: float = _DEFAULTS["dropout_far"],
        dropout_untextured: float = _DEFAULTS["dropout_untextured"],
        texture_contrast_ref: float = _DEFAULTS["texture_contrast_ref"],
        seed: int = _DEFAULTS["seed"],
    ) -> None:
        self._native = _core.StereoCamera(
            width=_validate.integer("width", width),
            height=_validate.integer("height", height),
            h_fov_rad=_validate.real("h_fov_rad", h_fov_rad),
            mount_forward_m=_validate.real("mount_forward_m", mount_forward_m),
            mount_height_m=_validate.real("mount_height_m", mount_height_m),
            mount_pitch_down_rad=_validate.real("mount_pitch_down_rad", mount_pitch_down_rad),
            max_range_m=_validate.real("max_range_m", max_range_m),
            render_range_m=_validate.real("render_range_m", render_range_m),
            baseline_m=_validate.real("baseline_m", baseline_m),
            disparity_noise_px=_validate.real("disparity_noise_px", disparity_noise_px),
            dropout_base=_validate.real("dropout_base", dropout_base),
            dropout_far=_validate.real("dropout_far", dropout_far),
            dropout_untextured=_validate.real("dropout_untextured", dropout_untextured),
            texture_contrast_ref=_validate.real("texture_contrast_ref", texture_contrast_ref),
            seed=_validate.integer("seed", seed),
        )

    @property
    def config(self) -> dict[str, Any]:
        """Every parameter, as passed to the constructor."""
        return self._native.config

    @property
    def focal_px(self) -> float:
        """Focal length (pixels)."""
        return self._native.focal_px

    def render(
        self,
        terrain: Terrain | OutdoorWorld,
        robot_pose: Sequence[float] | None = None,
        frame_index: int = 0,
        *,
        threads: int | None = None,
    ) -> CameraFrame:
        """Renders ``terrain`` from ``robot_pose = (x, y, z, yaw, pitch, roll)`` (m, rad).

        ``terrain`` may be an :class:`afford.sim.OutdoorWorld`: its terrain (built once and
        kept with the world) is rendered, by default from the world's true :attr:`pose`. The GIL
        is released; ``threads=n`` runs on a dedicated pool of ``n`` threads (the result does
        not depend on it).

        Examples
        --------
        >>> from afford.sim import OutdoorWorld
        >>> world = OutdoorWorld("tall_grass", seed=0)
        >>> StereoCamera(seed=0).render(world).shape
        (192, 256)
        """
        from afford.sim import OutdoorWorld

        if isinstance(terrain, OutdoorWorld):
            if robot_pose is None:
                robot_pose = terrain.pose
            terrain = Terrain.of(terrain)
        if not isinstance(terrain, Terrain):
            raise _validate.type_error("terrain", terrain, "an afford.camera.Terrain or an afford.sim.OutdoorWorld")
        if robot_pose is None:
            raise afford_exceptions.InvalidParameterError("invalid robot_pose = None: a Terrain needs the robot's (x, y, z, yaw, pitch, roll)")
        pose = _validate.real_array("robot_pose", robot_pose)
        if pose.shape != (6,):
            raise afford_exceptions.ShapeError(
                f"robot_pose has shape {pose.shape}, expected (6,) = (x, y, z, yaw, pitch, roll)"
            )
        x, y, z, yaw, pitch, roll = (float(v) for v in pose)
        index = _validate.integer("frame_index", frame_index, maximum=2**64 - 1)
        out = self._native.render(
            terrain._native, (x, y, z, yaw, pitch, roll), index, threads=_validate.threads(threads)
        )
        arrays = {key: _readonly(value) for key, value in out.items()}
        return CameraFrame(**arrays, robot_pose=(x, y, z, yaw, pitch, roll), frame_index=index)

    def __repr__(self) -> str:
        c = self.config
        return f"<afford.camera.StereoCamera {c['width']}x{c['height']} seed={c['seed']}>"


def patch_features_of(frame: CameraFrame, **options: Any) -> FramePatches:
    """The 13-D patch features (Kim et al., section III-F) of a frame's kept patches.

    Uses the frame's points, validity and grey image, and its ``height_above_ground_m`` as the
    heights of the height histogram (never ``truth_class``). ``options`` go to
    :func:`afford.features.patches` (``patch_size``, ``min_valid_fraction``, ``height_edges_m``).

    Returns
    -------
    FramePatches
        A named tuple ``(features, centres_xy, patch_index)``:

        features : ndarray of float32, shape (K, 13)
            5-bin height histogram, then the 8-bin Laws-texture histogram, per kept patch.
        centres_xy : ndarray of float32, shape (K, 2)
            Mean world ``(x, y)`` of each kept patch's valid points (m).
        patch_index : ndarray of int64, shape (K,)
            Row-major index ``row * grid_cols + col`` of each kept patch in the patch grid.
    """
    if not isinstance(frame, CameraFrame):
        raise _validate.type_error("frame", frame, "an afford.camera.CameraFrame")
    out = afford_features.patches(
        frame.points_m, frame.valid, frame.grey, heights=frame.height_above_ground_m, **options
    )
    index = out.rows.astype(np.int64) * out.grid_shape[1] + out.cols.astype(np.int64)
    return FramePatches(out.features, out.centers_xy, index)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
