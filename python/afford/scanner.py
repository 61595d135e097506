"""The ray-cast laser scanner of seed 000 and the range images it takes.

Geometry (all angles in radians, lengths in metres; DESIGN.md conventions):

* pixel ``(row, col)`` looks along pitch ``pitch_top_rad - (row + 0.5) * v_fov_rad / height`` and
  yaw ``h_fov_rad / 2 - (col + 0.5) * h_fov_rad / width`` in the robot frame (x forward, y left, z up), so
  row 0 is the top of the image and column 0 its far left;
* the scanner sits on a Kurt3D-like robot (0.45 x 0.33 x 0.47 m) at its front top:
  ``mount_forward_m = 0.18`` ahead of the body centre and ``mount_height_m = 0.40`` above the
  ground; the robot's own body is never seen;
* a ray that hits nothing within ``max_range_m`` reads ``max_range_m`` with ``hit = False``.

Two ray casters give the same image within 1e-4 m on every pixel: ``path="fast"`` (analytic
intersection of each primitive with only the pixels in its angular footprint, z-buffered over the
ground plane) and ``path="reference"`` (one parry ray per pixel through a BVH).

Threads: scans run in Rust with the GIL released, on rayon's global pool (sized once per process
by ``RAYON_NUM_THREADS`` or the core count) unless ``threads=n`` asks for a dedicated pool of
``n`` threads (built on first use, then reused).

Memory: a 720 x 720 image is 5.2 MB. A scanner keeps the buffers of up to ``MAX_SPARE_IMAGES``
dropped images and scans into them again (a fresh block's first-touch page faults cost about as
much as the scan); ``scan(..., out=array)`` also writes the ranges into an array the caller
reuses across a loop.

Defaults: every keyword of :class:`Scanner` defaults to afford-core's ``ScannerConfig::default()``
(``SCANNER_DEFAULTS``); the old keywords ``h_fov``, ``v_fov`` and ``pitch_top`` are refused with
a message naming ``h_fov_rad``, ``v_fov_rad`` and ``pitch_top_rad``.
"""

from __future__ import annotations

from functools import cached_property
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core, _validate
from afford.scene import Scene

__all__ = ["MAX_SPARE_IMAGES", "SCANNER_DEFAULTS", "RangeImage", "Scanner"]

#: afford-core's ``ScannerConfig::default()``: the one home of the scanner's defaults.
SCANNER_DEFAULTS: dict[str, Any] = dict(_core.SCANNER_DEFAULTS)
#: Dropped images whose buffers a scanner keeps for its next scans.
MAX_SPARE_IMAGES: int = _core.MAX_SPARE_IMAGES
_RENAMED = {"h_fov": "h_fov_rad", "v_fov": "v_fov_rad", "pitch_top": "pitch_top_rad"}

ScanPath = Literal["fast", "reference"]


def _readonly(array: NDArray[Any]) -> NDArray[Any]:
    array.setflags(write=False)
    return array


class RangeImage:
    """One scan: ``(H, W)`` arrays, row 0 at the top, column 0 at the far left.

    Not constructed directly: returned by :meth:`Scanner.scan` and :meth:`Scanner.scan_batch`.
    The array attributes are read-only and computed once.

    Attributes
    ----------
    ranges : ndarray of float32, shape (H, W)
        Range along each ray (m). Misses read ``max_range_m``; pixels a cell-restricted scan did
        not cast read NaN.
    hit : ndarray of bool, shape (H, W)
        Whether the ray hit a surface within ``max_range_m``.
    object_index : ndarray of int32, shape (H, W)
        Index into ``scene.objects`` of the object hit, or -1 ground, -2 nothing, -3 not cast.
    scanned : ndarray of bool, shape (H, W)
        Whether each pixel was cast (all True for a full scan).
    origin : ndarray of float64, shape (3,)
        Scanner origin in the world frame (m).
    width, height : int
        Image size (pixels).
    robot_pose : tuple of 3 float
        ``(x, y, yaw)`` of the robot (m, m, rad).
    max_range_m : float
        Range read by misses (m).
    """

    OBJECT_INDEX_GROUND = -1
    OBJECT_INDEX_NOTHING = -2
    OBJECT_INDEX_UNSCANNED = -3

    __slots__ = ("__dict__", "_native")

    def __init__(self, native: _core.RangeImage) -> None:
        if not isinstance(native, _core.RangeImage):
            raise _validate.type_error("native", native, "an afford._core.RangeImage (RangeImage is returned by Scanner.scan; it is not built directly)")
        self._native = native

    @property
    def width(self) -> int:
        return self._native.width

    @property
    def height(self) -> int:
        return self._native.height

    @property
    def robot_pose(self) -> tuple[float, float, float]:
        return self._native.robot_pose

    @property
    def max_range_m(self) -> float:
        return self._native.max_range_m

    @cached_property
    def ranges(self) -> NDArray[np.float32]:
        return _readonly(self._native.ranges)

    @cached_property
    def hit(self) -> NDArray[np.bool_]:
        return _readonly(self._native.hit)

    @cached_property
    def object_index(self) -> NDArray[np.int32]:
        return _readonly(self._native.object_index)

    @cached_property
    def scanned(self) -> NDArray[np.bool_]:
        return _readonly(self._native.scanned)

    @cached_property
    def origin(self) -> NDArray[np.float64]:
        return _readonly(self._native.origin)

    def directions(self) -> NDArray[np.float64]:
        """Unit ray directions in the world frame, shape ``(H, W, 3)`` float64 (a new array)."""
        return self._native.directions()

    def points(self) -> NDArray[np.float64]:
        """Ray end points ``origin + ranges * directions`` in the world frame (m).

        Returns
        -------
        ndarray of float64, shape (H, W, 3)
            Misses give points at ``max_range_m``; pixels not cast give NaN.
        """
        return self.origin + self.ranges.astype(np.float64)[..., None] * self.directions()

    def __repr__(self) -> str:
        x, y, yaw = self.robot_pose
        return f"<afford.RangeImage {self.height}x{self.width} robot_pose=({x:g}, {y:g}, {yaw:g})>"


class _ConfigDict(dict):  # type: ignore[type-arg]
    """A config dict that can still be called like the old ``Scanner.config()`` method."""

    def __call__(self) -> dict[str, float | int]:
        import warnings

        warnings.warn("Scanner.config is a property now: write scanner.config, not scanner.config()", DeprecationWarning, stacklevel=2)
        return dict(self)


class Scanner:
    """A 2D-sweeping laser range scanner mounted on the robot.

    Parameters
    ----------
    width, height : int, default 720
        Columns and rows (pixels), each in ``[1, 8192]``.
    h_fov_rad : float, default pi
        Horizontal field of view (rad), in ``(0, 2 pi]``.
    v_fov_rad : float, default radians(82.8)
        Vertical field of view (rad), in ``(0, pi]``.
    pitch_top_rad : float, default radians(10)
        Pitch of the image's top edge (rad); the sweep ``[pitch_top_rad - v_fov_rad,
        pitch_top_rad]`` must lie within ``[-pi/2, pi/2]``.
    max_range_m : float, default 10.0
        Range read by rays that hit nothing (m).
    mount_forward_m : float, default 0.18
        Scanner origin ahead of the robot's centre along its heading (m).
    mount_height_m : float, default 0.40
        Scanner origin above the ground (m).

    Raises
    ------
    afford.InvalidParameterError
        A ValueError naming the parameter and value, e.g. ``invalid h_fov_rad = 7: must be in (0, 6.283185307179586]``.
    afford.InvalidTypeError
        A TypeError: a parameter of the wrong type, an unknown keyword, or an old keyword
        (``h_fov``, ``v_fov``, ``pitch_top``; the message names the new one).

    Examples
    --------
    >>> import afford
    >>> scanner = afford.Scanner(width=120, height=120)
    >>> image = scanner.scan(afford.Scene.standard(), robot_pose=(0.0, 0.0, 0.0))
    >>> image.ranges.shape, image.ranges.dtype.name
    ((120, 120), 'float32')
    """

    __slots__ = ("_native",)

    @_validate.native_types
    def __init__(
        self,
        *,
        width: int = SCANNER_DEFAULTS["width"],
        height: int = SCANNER_DEFAULTS["height"],
        h_fov_rad: float = SCANNER_DEFAULTS["h_fov_rad"],
        v_fov_rad: float = SCANNER_DEFAULTS["v_fov_rad"],
        pitch_top_rad: float = SCANNER_DEFAULTS["pitch_top_rad"],
        max_range_m: float = SCANNER_DEFAULTS["max_range_m"],
        mount_forward_m: float = SCANNER_DEFAULTS["mount_forward_m"],
        mount_height_m: float = SCANNER_DEFAULTS["mount_height_m"],
        **unknown: Any,
    ) -> None:
        _validate.renamed_keywords("Scanner", unknown, _RENAMED)
        self._native = _core.Scanner(
            width=_validate.integer("width", width),
            height=_validate.integer("height", height),
            h_fov_rad=h_fov_rad,
            v_fov_rad=v_fov_rad,
            pitch_top_rad=pitch_top_rad,
            max_range_m=max_range_m,
            mount_forward_m=mount_forward_m,
            mount_height_m=mount_height_m,
        )

    width = property(lambda self: self._native.width, doc="Columns (pixels).")
    height = property(lambda self: self._native.height, doc="Rows (pixels).")
    h_fov_rad = property(lambda self: self._native.h_fov_rad, doc="Horizontal field of view (rad).")
    v_fov_rad = property(lambda self: self._native.v_fov_rad, doc="Vertical field of view (rad).")
    pitch_top_rad = property(lambda self: self._native.pitch_top_rad, doc="Pitch of the top edge (rad).")
    max_range_m = property(lambda self: self._native.max_range_m, doc="Range read by misses (m).")
    mount_forward_m = property(lambda self: self._native.mount_forward_m, doc="Mount ahead of centre (m).")
    mount_height_m = property(lambda self: self._native.mount_height_m, doc="Mount above ground (m).")

    @property
    def config(self) -> dict[str, float | int]:
        """The configuration as a plain dict (angles in rad), a property like
        :attr:`afford.camera.StereoCamera.config` (calling it, the old method form, still works
        with a DeprecationWarning)."""
        return _ConfigDict({
            name: getattr(self, name)
            for name in (
                "width",
                "height",
                "h_fov_rad",
                "v_fov_rad",
                "pitch_top_rad",
                "max_range_m",
                "mount_forward_m",
                "mount_height_m",
            )
        })

    @_validate.native_types
    def scan(
        self,
        scene: Scene,
        robot_pose: ArrayLike = (0.0, 0.0, 0.0),
        *,
        path: ScanPath = "fast",
        cells: ArrayLike | None = None,
        noise_std_m: float = 0.0,
        noise_seed: int = 0,
        threads: int | None = None,
        out: NDArray[np.float32] | None = None,
    ) -> RangeImage:
        """Scans ``scene`` from a robot at ``robot_pose``.

        Parameters
        ----------
        scene : afford.Scene
            What to scan; the ground plane z = 0 is always there.
        robot_pose : array_like, shape (3,)
            ``(x, y, yaw)`` of the robot in the world frame (m, m, rad).
        path : {"fast", "reference"}
            The ray caster; both agree within 1e-4 m.
        cells : array_like of int, shape (K, 2), optional
            Cast only these ``(row, col)`` cells of the 30 x 30 traversability grid (needs width
            and height divisible by 60); other pixels read NaN with ``scanned = False``.
        noise_std_m : float, default 0.0
            Standard deviation of Gaussian range noise on hit pixels (m), clamped to
            ``[0, max_range_m]``. The noise of a pixel depends only on ``noise_seed`` and its
            position, so it is reproducible and equal in full and cell-restricted scans.
        noise_seed : int, default 0
            Seed of the noise, in ``[0, 2**64)``.
        threads : int, optional
            Run on a pool of exactly this many threads instead of the global pool.
        out : ndarray of float32, shape (height, width), optional
            A writeable C-contiguous array that receives the ranges; the returned image's
            ``ranges`` is then this array itself (for loops that reuse one buffer).

        Returns
        -------
        RangeImage

        Raises
        ------
        afford.InvalidParameterError
            Non-finite pose, negative noise, unknown path, cells outside the grid, ``out``
            read-only or not C-contiguous.
        afford.ShapeError
            ``robot_pose`` is not 3 numbers, ``cells`` not ``(K, 2)``, ``out`` not
            ``(height, width)``.
        afford.DTypeError
            ``out`` is not float32.
        TypeError
            Wrong types (e.g. ``scene`` is not an afford.Scene, ``out`` not an ndarray).
        """
        if out is not None:
            out = _validate.out_array("out", out, (self.height, self.width), np.float32)
        native = self._native.scan(
            _scene(scene),
            _validate.robot_pose(robot_pose),
            path=path,
            cells=_validate.cells(cells),
            noise_std_m=noise_std_m,
            noise_seed=_validate.integer("noise_seed", noise_seed, maximum=2**64 - 1),
            threads=_validate.threads(threads),
            out=out,
        )
        image = RangeImage(native)
        if out is not None:
            image.__dict__["ranges"] = out
        return image

    @_validate.native_types
    def scan_batch(
        self,
        scene: Scene,
        robot_poses: ArrayLike,
        *,
        path: ScanPath = "fast",
        cells: ArrayLike | None = None,
        noise_std_m: float = 0.0,
        noise_seed: int = 0,
        threads: int | None = None,
    ) -> list[RangeImage]:
        """Scans ``scene`` from many robot poses at once, in parallel over poses.

        Parameters
        ----------
        robot_poses : array_like, shape (N, 3)
            Rows of ``(x, y, yaw)`` (m, m, rad); converted to float64.

        Other parameters are those of :meth:`scan`, applied to every pose (the same noise seed
        for each).

        Returns
        -------
        list of RangeImage
            N images, in the order of the poses, each equal to ``scan`` of its pose.

        Raises
        ------
        afford.ShapeError
            ``robot_poses`` is not ``(N, 3)``.
        afford.DTypeError
            ``robot_poses`` does not hold real numbers (a TypeError).
        afford.InvalidParameterError
            A non-finite pose, named as ``robot_poses[i].x``.
        """
        natives = self._native.scan_batch(
            _scene(scene),
            _validate.robot_poses(robot_poses),
            path=path,
            cells=_validate.cells(cells),
            noise_std_m=noise_std_m,
            noise_seed=_validate.integer("noise_seed", noise_seed, maximum=2**64 - 1),
            threads=_validate.threads(threads),
        )
        return [RangeImage(n) for n in natives]

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.config.items())
        return f"afford.Scanner({args})"


def _scene(scene: Any) -> _core.Scene:
    if not isinstance(scene, Scene):
        raise _validate.type_error("scene", scene, "an afford.Scene")
    return scene._native


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
