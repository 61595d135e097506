"""Seed 001's sensory perception (Chavez-Garcia et al., section III) on the tabletop world:
Kinect frames -> object hypotheses -> tracks -> confirmed objects with a poi and features.

One frame (:func:`perceive`):

1. **Camera.** The robot's Kinect on its head (:data:`HEAD_KINECT`, the standard tabletop's
   view: 1.4 m up, looking down at the table at about 35 degrees) at 320 x 240, the Kinect's
   QVGA depth mode (a quarter of the pixels of 640 x 480, the same field of view; the objects
   still get 150-1200 points each), every depth effect on, noise seeded per frame. Points are
   taken to the robot's base frame with the head pose it knows (its own kinematics).
2. **Table removed** (the robot's innate segmentation, section III-D: "minimal innate
   perceptual capabilities ... related to segmentation"): RANSAC planes
   (:func:`afford.cloud.segment_planes`, 2 cm inlier distance) on every 4th pixel of every
   4th row; the work surface is the highest horizontal plane (normal within 5 degrees of up),
   taken level at its inliers' median height. Kept: points between :data:`PERCEPTION`
   ``above_table_m`` (1.2 cm: the depth noise plus the Kinect's disparity step at 1.3 m, about
   9 mm at this resolution, keep table points below it) and 0.4 m above it, inside the plane
   inliers' x-y bounding box. The robot's own hand is removed by
   self-filtering: a box around the palm and fingers computed from the hand's known tool
   centre point and finger gap (``afford-sim``'s ``tabletop/calibration.rs`` geometry) plus a
   1 cm margin.
3. **Supervoxels** (section III-A): normals from the 10 nearest neighbours, VCCS supervoxels
   (:func:`afford.cloud.supervoxels`, 8 mm voxels, 3 cm seeds, PCL's importances) with the
   39-D feature ``F = [x, y, z, L, a, b, FPFH_1..33]`` (FPFH radius 2 cm).
4. **Mean shift** (section III-B) over the supervoxel features, each block scaled so that one
   bandwidth of 1 means: 6 cm in space (about an object's half size: one mode per object),
   20 units of CIE L*a*b* (the steel block's and the blue cube's colours differ by more, one
   colour's shading by less) and 400 FPFH units (each FPFH sub-histogram sums to 100: faces
   and edges of one object stay within the window). A cluster is then split into the
   connected parts of the supervoxel adjacency graph (section III-D's "continuity of
   segments": VCCS supervoxels never flow across disjoint surfaces), so two same-coloured
   objects apart on the table are two hypotheses. Hypotheses with fewer than 50 points are
   dropped: slivers of depth noise, and the edges of an object the hand hides, too small to
   say where it is (the smallest object, the ball, shows 150 or more).
5. **Features** (section III-D) of each hypothesis: the dominant hue (histogram mode of the
   points' HSV hue, saturated points only) -> ``color`` in 60-degree sectors centred on red,
   yellow, green, cyan, blue and magenta; ``size_m``, the hypothesis' largest extent (the
   longest segment between two of its voxels) -> ``size``; the shape class by templates
   (:func:`shape_of`) -> ``shape``.

Across frames (:class:`Tracker`, section III-C): tracking by detection. Each frame's
hypotheses are associated with the live tracks greedily by ascending centroid distance within
a gate (4 cm between frames of a still scene, :data:`TRACKING` ``gate_m``; 25 cm for the first
frame after an action, which may have moved things), a hue difference below 30 degrees and
a largest extent at most 1.6 times and at least a third of the track's (a partly hidden
object shrinks; the blue cube never grows into the steel block of the same blue, 1.8 times
its size) (:func:`similar`); an unmatched hypothesis opens a track; a track unmatched for more than ``max_missed`` frames
ends. A track is **confirmed** once it has been matched in ``tau`` = 3 frames (a noise
fragment rarely appears at the same place in three independently seeded frames); its latest
centroid is the point of interest (poi) of the actions, and its largest hypothesis so far
(:attr:`Track.best`) the view its features are read from.

Effects (section IV-B) use :func:`displacement_m` (an object's movement between two views,
robust to the hand hiding part of it) and :func:`vacated_fraction` (whether a lost object's old
place is now empty); :mod:`afford.data.affordances` applies them.

Ground truth is read only for evaluation: :attr:`Hypothesis.truth_counts` counts, from the
renderer's per-pixel ``object_index``, which simulator object each point hit. No feature,
poi or track uses it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree
from scipy.spatial.distance import pdist

from afford import cloud, image
from afford.rgbd import KinectCamera, RgbdFrame, look_at
from afford.scene import STANDARD_TABLETOP_KINECT

__all__ = [
    "COLORS",
    "HEAD_KINECT",
    "PERCEPTION",
    "SHAPES",
    "SIZES",
    "TRACKING",
    "HeadCamera",
    "Hypothesis",
    "Track",
    "Tracker",
    "color_of",
    "context_voxels",
    "displacement_m",
    "vacated_fraction",
    "perceive",
    "shape_of",
    "similar",
    "size_of",
]

HEAD_KINECT: dict[str, tuple[float, float, float]] = dict(STANDARD_TABLETOP_KINECT)
"""The head Kinect's pose as ``afford.look_at(eye, target)`` arguments (robot base frame, m):
the standard tabletop's view, 1.4 m up above the robot's base, looking at (0.85, 0, 0.75)."""

COLORS: tuple[str, ...] = ("red", "yellow", "green", "cyan", "blue", "magenta")
"""``color`` states: 60-degree hue sectors centred on 0, 60, 120, 180, 240 and 300 degrees."""
SIZES: tuple[str, ...] = ("small", "medium", "large")
"""``size`` states (thresholds in :data:`PERCEPTION`)."""
SHAPES: tuple[str, ...] = ("cube", "cuboid", "sphere", "irregular")
"""``shape`` states (templates in :func:`shape_of`)."""

PERCEPTION: dict[str, Any] = {
    "width": 320,
    "height": 240,
    "plane_stride_px": 4,
    "plane_distance_m": 0.02,
    "above_table_m": 0.012,
    "max_above_table_m": 0.4,
    "hand_margin_m": 0.01,
    "normals_k": 10,
    "voxel_m": 0.008,
    "seed_m": 0.03,
    "fpfh_radius_m": 0.02,
    "scale_xyz_m": 0.06,
    "scale_lab": 20.0,
    "scale_fpfh": 400.0,
    "bandwidth": 1.0,
    "min_points": 50,
    "min_saturation": 0.25,
    "size_small_below_m": 0.1,
    "size_large_above_m": 0.14,
    "sphere_rms_fraction": 0.1,
    "box_top_fill": 0.85,
    "cube_extent_ratio": 0.75,
}
"""Every perception parameter (module docstring for the reasons). Sizes, measured on 30
resets: the longest segment of a hypothesis is under 10 cm for the 6 cm cube (8.6-9.6 cm: its
seen faces' diagonal) and the 7 cm ball (``small``), 10 to 14 cm for the 10 x 6 x 5 cm block
and the toy (11-12.6 cm, ``medium``), above 14 cm for the 10 cm steel cube, whose seen faces
span its 17 cm diagonal (``large``). Colour: saturation below 0.25 (greys, the hand) does not
vote. Shape templates: :func:`shape_of`."""

TRACKING: dict[str, Any] = {
    "tau": 3,
    "gate_m": 0.04,
    "gate_after_action_m": 0.25,
    "max_hue_diff_deg": 30.0,
    "max_growth": 1.6,
    "max_shrink": 3.0,
    "max_missed": 1,
}
"""Tracking by detection (section III-C): a track is confirmed after ``tau`` matched frames;
the gates are the largest centroid jump followed between frames (4 cm: segmentation jitter of
a still object is below 1 cm; 25 cm after an action: a pushed cube slides 5-20 cm), and a track
ends after ``max_missed`` unmatched frames in a row."""

# The hand's geometry about its tool centre point (afford-sim tabletop/calibration.rs: palm half
# extents 2 x 7 x 1.5 cm, its centre 6.5 cm above the tcp; fingers 2 x 0.5 x 3 cm halves, their
# centres 2 cm above the tcp, their inner faces the finger gap apart).
_PALM_HALF_X_M = 0.02
_PALM_HALF_Y_M = 0.07
_HAND_BOTTOM_BELOW_TCP_M = 0.01
_HAND_TOP_ABOVE_TCP_M = 0.08
_FINGER_THICKNESS_M = 0.01


@dataclass(eq=False)
class Hypothesis:
    """One object hypothesis of one frame (section III-B), with its features (III-D).

    Attributes
    ----------
    points : ndarray of float64, shape (n, 3)
        Its points (robot base frame, m).
    rgb : ndarray of uint8, shape (n, 3)
    voxels : ndarray of float64, shape (v, 3)
        Its voxel centroids (m).
    centroid : ndarray of float64, shape (3,)
        The mean of its points: the poi.
    hue_deg, size_m : float
        Dominant hue (degrees) and largest extent (m).
    color, size, shape : str
        The discrete features.
    shape_raw : dict
        The template measurements (:func:`shape_of`).
    truth_counts : dict of int to int
        Truth, for evaluation only: scene object index -> points of it in this hypothesis.
    """

    points: NDArray[np.float64]
    rgb: NDArray[np.uint8]
    voxels: NDArray[np.float64]
    centroid: NDArray[np.float64]
    hue_deg: float
    color: str
    size_m: float
    size: str
    shape: str
    shape_raw: dict[str, float]
    truth_counts: dict[int, int] = field(default_factory=dict)

    def truth_object(self, min_share: float = 0.5) -> int | None:
        """Truth: the scene object index most of its points hit (``None``: the majority is not
        an object, or below ``min_share``)."""
        if not self.truth_counts:
            return None
        index, count = max(self.truth_counts.items(), key=lambda kv: (kv[1], -kv[0]))
        total = sum(self.truth_counts.values())
        return index if count >= min_share * total else None

    def __repr__(self) -> str:
        c = ", ".join(f"{v:.3f}" for v in self.centroid)
        return f"Hypothesis(({c}), {len(self.points)} points, {self.color}/{self.size}/{self.shape})"


def color_of(rgb: NDArray[np.uint8], min_saturation: float = PERCEPTION["min_saturation"]) -> tuple[float, str]:
    """The dominant hue (degrees) of some pixels and its colour sector (:data:`COLORS`): the mode
    of a 36-bin hue histogram (10 degrees each) over the pixels whose HSV saturation is at least
    ``min_saturation`` (all pixels if none is), the mode's bin centre refined to the mean hue
    of its pixels."""
    hsv = image.rgb2hsv(np.ascontiguousarray(rgb, dtype=np.uint8))
    hue = hsv[:, 0] * 360.0
    saturated = hsv[:, 1] >= min_saturation
    if saturated.any():
        hue = hue[saturated]
    bins = np.minimum((hue // 10).astype(np.int64), 35)
    mode = int(np.argmax(np.bincount(bins, minlength=36)))
    # Circular mean within the mode bin's neighbours, so a hue at the wrap (red) stays red.
    near = np.abs(((hue - (mode * 10 + 5)) + 180.0) % 360.0 - 180.0) <= 15.0
    angles = np.radians(hue[near])
    deg = float(np.degrees(np.arctan2(np.sin(angles).mean(), np.cos(angles).mean())) % 360.0)
    return deg, COLORS[int(((deg + 30.0) % 360.0) // 60.0)]


def size_of(voxels: NDArray[np.float64]) -> tuple[float, str]:
    """The largest extent of a hypothesis (section III-D: "the distance between the start and
    end of the largest segment"): the longest distance between two of its voxel centroids (m),
    and its class (:data:`SIZES`, thresholds in :data:`PERCEPTION`)."""
    v = np.asarray(voxels, dtype=np.float64)
    if len(v) < 2:
        return 0.0, SIZES[0]
    size = float(pdist(v).max())
    if size < PERCEPTION["size_small_below_m"]:
        return size, "small"
    return size, ("medium" if size <= PERCEPTION["size_large_above_m"] else "large")


_YAWS_RAD = np.radians(np.arange(0.0, 90.0, 2.0))
# Each yaw's two axes side by side: x-y rows times this give (a, b) coordinates per yaw.
_YAW_AXES = np.stack([np.cos(_YAWS_RAD), np.sin(_YAWS_RAD), -np.sin(_YAWS_RAD), np.cos(_YAWS_RAD)], axis=1).reshape(-1, 2, 2)
_YAW_AXES = np.concatenate([a.reshape(2, 2).T for a in _YAW_AXES.reshape(-1, 2, 2)], axis=1)


def shape_of(points: NDArray[np.float64], table_z_m: float) -> tuple[str, dict[str, float]]:
    """The shape class of a hypothesis resting on the table, by templates (section III-D).

    The measurement is four-dimensional, like the paper's templates: the three extents of the
    object's box (the footprint's principal axes from a 2-D PCA of the points' x-y, and the
    height of its top above the table plane), each over the largest, and how well a primitive
    fits (the sphere's residual, the box's top flatness). The templates, tried in order:

    * ``sphere``: a least-squares sphere fits the points with an RMS residual under 10 % of its
      radius, and the radius is consistent with the object's height (diameter within 35 % of
      it);
    * ``cube``: a box: its top is flat over its footprint (of the 1 cm footprint cells that hold
      points, at least 85 % have their highest point within a quarter of the height of the
      top), and every extent is at least 75 % of the largest;
    * ``cuboid``: a box, extents less even;
    * ``irregular``: neither primitive fits (e.g. a bar with a post: the bar's top lies far
      below the post's).

    Returns the class and the measurements (``extent_a_m``, ``extent_b_m``,
    ``extent_height_m``, ``sphere_radius_m``, ``sphere_rms_fraction``, ``top_fill``).
    """
    p = np.asarray(points, dtype=np.float64)
    xy = p[:, :2] - p[:, :2].mean(axis=0)
    # The footprint's box: the smallest-area rectangle over yaws in 2-degree steps (a PCA's
    # axes are arbitrary for a square footprint).
    rotated = xy @ _YAW_AXES  # (n, 2 * yaws): columns (a, b) per yaw
    spans = rotated.max(axis=0) - rotated.min(axis=0)
    best = int(np.argmin(spans[0::2] * spans[1::2]))
    local = rotated[:, 2 * best : 2 * best + 2]
    lo, hi = local.min(axis=0), local.max(axis=0)
    top = float(p[:, 2].max())
    height = max(top - table_z_m, 1e-6)
    extents = np.array([hi[0] - lo[0], hi[1] - lo[1], height])
    largest = float(extents.max())
    # How flat the top is: of the 1 cm footprint cells holding points, the fraction whose highest
    # point is within a quarter of the height of the top (a box's top face covers its whole
    # footprint; a bar with a post has its bar's top far below the post's).
    z = p[:, 2] - table_z_m
    cells = np.floor((local - lo) / 0.01).astype(np.int64)
    keys = cells[:, 0] * 1_000_003 + cells[:, 1]
    order = np.lexsort((z, keys))
    last = np.r_[keys[order][1:] != keys[order][:-1], True]
    cell_top = z[order][last]
    top_fill = float(np.mean(cell_top >= 0.75 * height))
    # Sphere: |p|^2 = 2 c.p + (r^2 - |c|^2), linear in (c, k).
    a = np.hstack([2.0 * p, np.ones((len(p), 1))])
    b = (p**2).sum(axis=1)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    centre, k = sol[:3], sol[3]
    radius = float(np.sqrt(max(k + centre @ centre, 0.0)))
    sphere_rms = float(np.sqrt(np.mean((np.linalg.norm(p - centre, axis=1) - radius) ** 2))) / max(radius, 1e-6)
    raw = {
        "extent_a_m": float(extents[0]),
        "extent_b_m": float(extents[1]),
        "extent_height_m": float(extents[2]),
        "sphere_radius_m": radius,
        "sphere_rms_fraction": sphere_rms,
        "top_fill": top_fill,
    }
    if sphere_rms < PERCEPTION["sphere_rms_fraction"] and abs(2.0 * radius - height) <= 0.35 * height:
        return "sphere", raw
    if top_fill >= PERCEPTION["box_top_fill"]:
        even = float(extents.min()) >= PERCEPTION["cube_extent_ratio"] * largest
        return ("cube" if even else "cuboid"), raw
    return "irregular", raw


def _table_plane(points: NDArray[np.float32], seed: int) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None:
    """The work surface: the highest horizontal RANSAC plane; ``(coefficients with the normal
    up, inliers' x-y minimum, maximum)``, or ``None`` if no horizontal plane is seen."""
    coarse = points
    planes = cloud.segment_planes(
        coarse, distance_m=PERCEPTION["plane_distance_m"], min_inliers=50, remaining_fraction=0.1, seed=seed, threads=1
    )
    best: tuple[float, NDArray[np.float64], NDArray[np.int64]] | None = None
    for coefficients, inliers in planes:
        c = coefficients if coefficients[2] > 0 else -coefficients
        if c[2] < 0.996:  # within 5 degrees of horizontal
            continue
        height = -c[3] / c[2]
        if best is None or height > best[0]:
            best = (height, c, inliers)
    if best is None:
        return None
    on = coarse[best[2]]
    # The robot knows which way is up (its base stands level): the surface is taken level at
    # its inliers' median height (a least-squares refit on a sparse cloud tilts by up to 0.5
    # degrees, 7 mm across the table, most of the margin above it).
    level = np.array([0.0, 0.0, 1.0, -float(np.median(on[:, 2]))])
    return level, on[:, :2].min(axis=0), on[:, :2].max(axis=0)


def _hand_mask(points: NDArray[np.float64], tcp_m: Sequence[float], finger_gap_m: float) -> NDArray[np.bool_]:
    """Self-filter: the points within the hand's box (known from its own state) plus a margin."""
    m = PERCEPTION["hand_margin_m"]
    tx, ty, tz = (float(v) for v in tcp_m)
    half_y = max(_PALM_HALF_Y_M, 0.5 * float(finger_gap_m) + _FINGER_THICKNESS_M) + m
    return (  # type: ignore[no-any-return]
        (np.abs(points[:, 0] - tx) < _PALM_HALF_X_M + m)
        & (np.abs(points[:, 1] - ty) < half_y)
        & (points[:, 2] > tz - _HAND_BOTTOM_BELOW_TCP_M - m)
        & (points[:, 2] < tz + _HAND_TOP_ABOVE_TCP_M + m)
    )


def perceive(
    frame: RgbdFrame,
    tcp_m: Sequence[float],
    finger_gap_m: float,
    *,
    seed: int = 0,
    timings: dict[str, float] | None = None,
) -> list[Hypothesis]:
    """The object hypotheses of one Kinect frame (steps 2-5 of the module docstring).

    Parameters
    ----------
    frame : afford.RgbdFrame
        A Kinect frame (its pose in the robot's base frame).
    tcp_m, finger_gap_m
        The hand's tool centre point and finger gap, for self-filtering (proprioception).
    seed : int
        Seed of the table plane's RANSAC.
    timings : dict, optional
        Adds each step's CPU time (s, this process: on an idle core, its wall time) under ``"table"``, ``"normals"``, ``"supervoxels"``,
        ``"mean_shift"`` and ``"features"``.

    Returns
    -------
    list of Hypothesis
        Largest first; empty if no table or nothing on it is seen.
    """
    clock = _Clock(timings)
    h, w = frame.shape
    organised = np.asarray(frame.points_world()).reshape(h, w, 3)
    # The plane is searched on every 4th pixel of every 4th row (4,800 of 76,800 points: ample
    # for a plane that fills a third of the view).
    sparse = organised[:: PERCEPTION["plane_stride_px"], :: PERCEPTION["plane_stride_px"]].reshape(-1, 3)
    sparse = sparse[np.isfinite(sparse).all(axis=1)]
    if len(sparse) < 100:
        return []
    table = _table_plane(sparse, seed)
    pts = organised.reshape(-1, 3).astype(np.float64)
    rgb = np.asarray(frame.rgb).reshape(-1, 3)
    truth = np.asarray(frame.object_index).reshape(-1)
    finite = np.isfinite(pts).all(axis=1)
    pts, rgb, truth = pts[finite], rgb[finite], truth[finite]
    if table is None:
        return []
    coefficients, lo, hi = table
    table_z = float(-coefficients[3] / coefficients[2])
    above = pts @ coefficients[:3] + coefficients[3]
    keep = (
        (above > PERCEPTION["above_table_m"])
        & (above < PERCEPTION["max_above_table_m"])
        & (pts[:, 0] > lo[0]) & (pts[:, 0] < hi[0]) & (pts[:, 1] > lo[1]) & (pts[:, 1] < hi[1])
    )
    keep &= ~_hand_mask(pts, tcp_m, finger_gap_m)
    pts, rgb, truth = pts[keep], rgb[keep], truth[keep]
    clock.lap("table")
    if len(pts) < PERCEPTION["normals_k"] + 1:
        return []
    normals, _ = cloud.normals(pts, k=PERCEPTION["normals_k"], viewpoint=frame.position, threads=1)
    good = np.isfinite(normals).all(axis=1)
    pts, rgb, truth, normals = pts[good], rgb[good], truth[good], normals[good]
    clock.lap("normals")
    sv = cloud.supervoxels(
        pts, rgb.astype(np.float64), normals, PERCEPTION["voxel_m"], PERCEPTION["seed_m"],
        fpfh_radius_m=PERCEPTION["fpfh_radius_m"], threads=1,
    )
    clock.lap("supervoxels")
    features = sv.features
    assert features is not None
    scaled = np.hstack([
        features[:, :3] / PERCEPTION["scale_xyz_m"],
        features[:, 3:6] / PERCEPTION["scale_lab"],
        features[:, 6:] / PERCEPTION["scale_fpfh"],
    ])
    labels, _ = cloud.mean_shift(scaled, PERCEPTION["bandwidth"], threads=1)
    components = _split_by_adjacency(sv, labels)
    clock.lap("mean_shift")
    # Per point: its supervoxel's row, then its component.
    row_of_label = np.full(int(sv.labels.max()) + 1, -1, dtype=np.int64)
    row_of_label[sv.labels.astype(np.int64)] = np.arange(len(sv.labels))
    point_rows = np.where(sv.point_labels > 0, row_of_label[sv.point_labels.astype(np.int64)], -1)
    point_component = np.where(point_rows >= 0, components[np.maximum(point_rows, 0)], -1)
    voxel_rows = row_of_label[sv.voxel_labels.astype(np.int64)]
    voxel_component = np.where(voxel_rows >= 0, components[np.maximum(voxel_rows, 0)], -1)
    out: list[Hypothesis] = []
    for c in range(int(components.max()) + 1 if len(components) else 0):
        mask = point_component == c
        n = int(mask.sum())
        if n < PERCEPTION["min_points"]:
            continue
        p, colours = pts[mask], rgb[mask]
        voxels = sv.voxel_centroids[voxel_component == c]
        hue, colour = color_of(colours)
        size_m, size = size_of(voxels)
        shape, shape_raw = shape_of(p, table_z)
        values, counts = np.unique(truth[mask], return_counts=True)
        out.append(Hypothesis(
            points=p, rgb=colours, voxels=voxels, centroid=p.mean(axis=0), hue_deg=hue, color=colour,
            size_m=size_m, size=size, shape=shape, shape_raw=shape_raw,
            truth_counts={int(v): int(k) for v, k in zip(values, counts)},
        ))
    out.sort(key=lambda h: (-len(h.points), tuple(h.centroid)))
    clock.lap("features")
    return out


class _Clock:
    """Adds the CPU time since the last lap to ``timings[name]`` (nothing without a dict)."""

    def __init__(self, timings: dict[str, float] | None) -> None:
        self.timings = timings
        self.last = time.process_time()

    def lap(self, name: str) -> None:
        if self.timings is not None:
            now = time.process_time()
            self.timings[name] = self.timings.get(name, 0.0) + now - self.last
            self.last = now


def _split_by_adjacency(sv: cloud.Supervoxels, labels: NDArray[np.int64]) -> NDArray[np.int64]:
    """Each supervoxel's component: connected parts (supervoxel adjacency) of each mean-shift
    cluster, numbered in order of their first supervoxel."""
    row = {int(label): i for i, label in enumerate(sv.labels)}
    component = np.full(len(labels), -1, dtype=np.int64)
    count = 0
    for start in range(len(labels)):
        if component[start] >= 0:
            continue
        component[start] = count
        stack = [start]
        while stack:
            a = stack.pop()
            for neighbour in sv.adjacency[int(sv.labels[a])]:
                b = row.get(int(neighbour))
                if b is not None and component[b] < 0 and labels[b] == labels[a]:
                    component[b] = count
                    stack.append(b)
        count += 1
    return component


@dataclass(eq=False)
class Track:
    """One track of the tracking by detection (section III-C).

    Attributes
    ----------
    track_id : int
        Opening order within the :class:`Tracker`.
    hypothesis : Hypothesis
        The last hypothesis matched.
    matched : int
        Frames matched so far; confirmed at ``tau``.
    missed : int
        Unmatched frames in a row.
    last_frame : int
        The tracker's frame number of the last match.
    slot : int or None
        The poi slot (1-based) it holds once confirmed.
    best : Hypothesis
        Its largest hypothesis so far (most points): the most complete view of the object,
        whose features describe it (a hand parked against it later cuts what is seen).
    """

    track_id: int
    hypothesis: Hypothesis
    best: Hypothesis
    matched: int = 1
    missed: int = 0
    last_frame: int = 0
    slot: int | None = None

    @property
    def poi(self) -> NDArray[np.float64]:
        """The point of interest: the last matched hypothesis' centroid (m)."""
        return self.hypothesis.centroid

    @property
    def confirmed(self) -> bool:
        return self.matched >= TRACKING["tau"]

    @property
    def active(self) -> bool:
        """Matched in the latest frame."""
        return self.missed == 0


class Tracker:
    """Tracking by detection over the hypotheses of successive frames (module docstring).

    Parameters
    ----------
    slots : int, default 5
        Poi slots: a confirmed track takes the lowest free slot and keeps it until it ends.
    """

    def __init__(self, slots: int = 5) -> None:
        self.slots = slots
        self.tracks: list[Track] = []
        self.frame = -1
        self._next_id = 0

    def update(self, hypotheses: Sequence[Hypothesis], *, after_action: bool = False) -> list[Track]:
        """Associates one frame's hypotheses with the tracks; returns the live tracks."""
        self.frame += 1
        gate = TRACKING["gate_after_action_m"] if after_action else TRACKING["gate_m"]
        pairs = []
        for i, track in enumerate(self.tracks):
            for j, h in enumerate(hypotheses):
                d = float(np.linalg.norm(track.poi - h.centroid))
                hue = abs((track.hypothesis.hue_deg - h.hue_deg + 180.0) % 360.0 - 180.0)
                if d < gate and similar(track.hypothesis, h):
                    pairs.append((d, i, j))
        pairs.sort()
        used_t: set[int] = set()
        used_h: set[int] = set()
        for _, i, j in pairs:
            if i in used_t or j in used_h:
                continue
            used_t.add(i)
            used_h.add(j)
            track = self.tracks[i]
            track.hypothesis, track.matched, track.missed, track.last_frame = hypotheses[j], track.matched + 1, 0, self.frame
            if len(hypotheses[j].points) > len(track.best.points):
                track.best = hypotheses[j]
        for i, track in enumerate(self.tracks):
            if i not in used_t:
                track.missed += 1
        self.tracks = [t for t in self.tracks if t.missed <= TRACKING["max_missed"]]
        for j, h in enumerate(hypotheses):
            if j not in used_h:
                self.tracks.append(Track(self._next_id, h, h, last_frame=self.frame))
                self._next_id += 1
        taken = {t.slot for t in self.tracks if t.slot is not None}
        for track in self.tracks:
            if track.confirmed and track.active and track.slot is None:
                free = [s for s in range(1, self.slots + 1) if s not in taken]
                if free:
                    track.slot = free[0]
                    taken.add(free[0])
        return list(self.tracks)

    def confirmed(self) -> list[Track]:
        """The confirmed tracks matched in the latest frame: the robot's objects."""
        return [t for t in self.tracks if t.confirmed and t.active]


def _register(moving: NDArray[np.float64], tree: cKDTree, start: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    """Translation-only ICP of ``moving`` onto the points of ``tree`` from ``start``: each step
    moves by the mean residual of the pairs closer than ``_ICP_PAIR_M``; returns the translation
    and the fraction of ``moving`` then within ``_ICP_INLIER_M`` of the fixed points."""
    fixed = tree.data
    t = np.asarray(start, dtype=np.float64).copy()
    for _ in range(_ICP_ITERATIONS):
        distances, nearest = tree.query(moving - t)
        pairs = distances < _ICP_PAIR_M
        if not pairs.any():
            break
        step = (moving - t - fixed[nearest])[pairs].mean(axis=0)
        t += step
        if float(np.linalg.norm(step)) < 1e-4:
            break
    distances, _ = tree.query(moving - t)
    return t, float(np.mean(distances < _ICP_INLIER_M))


_ICP_ITERATIONS = 20
# Pairs within 2.5 cm steer a step (the voxel grid is 8 mm); a point counts as explained within
# 1 cm (a voxel plus depth noise).
_ICP_PAIR_M = 0.025
_ICP_INLIER_M = 0.01
# Explained this well where it was, in either direction, the object has not moved (the
# registrations that follow could only find the same).
_ICP_STILL_EXPLAINED = 0.9
# A registration explaining less than half of the points says nothing (e.g. two disjoint parts
# of one object, each seen beside the hand in one frame).
_ICP_MIN_EXPLAINED = 0.5


def displacement_m(
    before: Hypothesis,
    after: Hypothesis,
    *,
    before_context: NDArray[np.float64] | None = None,
    after_context: NDArray[np.float64] | None = None,
) -> float:
    """How far a tracked object moved between two of its hypotheses (m): the translation that
    registers its voxels after onto its voxels before (translation-only ICP), started from no
    motion and from the centroids' difference, in both directions (after onto before and
    before onto after); the fit explaining the largest fraction of its points is kept (ties
    within 5 %: the smaller translation); NaN if no fit explains half of the points (the two
    views share too little to tell, e.g. two disjoint parts of an object the hand hides).

    It has not moved (0) when at least 90 % of its voxels before lie within 1 cm of
    ``after_context`` as they are, or 90 % of those after within 1 cm of ``before_context``: the
    voxels of every similar hypothesis near it in the frames after and before (default: its
    own), so that a fragment the hand cut differently in each frame still finds its surface.

    This is the poi's movement made robust to what the centroid alone is not: the hand parked
    against an object after a push hides part of it, which moves the centroid of what is seen
    by a centimetre or more while the object stays; the points still seen stay where they were.
    """
    a, b = after.voxels, before.voxels
    if len(a) < 3 or len(b) < 3:
        return float(np.linalg.norm(after.centroid - before.centroid))
    trees = (cKDTree(b), cKDTree(a))
    for moving, context in ((a, before_context), (b, after_context)):
        tree = cKDTree(context) if context is not None and len(context) else trees[0] if moving is a else trees[1]
        distances, _ = tree.query(moving)
        if float(np.mean(distances < _ICP_INLIER_M)) >= _ICP_STILL_EXPLAINED:
            return 0.0
    shift = after.centroid - before.centroid
    fits = []
    for moving, tree, sign in ((a, trees[0], 1.0), (b, trees[1], -1.0)):
        for start in (np.zeros(3), sign * shift):
            t, explained = _register(moving, tree, start)
            fits.append((explained, float(np.linalg.norm(t))))
    top = max(f[0] for f in fits)
    if top < _ICP_MIN_EXPLAINED:
        return float("nan")
    return min(f[1] for f in fits if f[0] >= top - 0.05)


def vacated_fraction(before: Hypothesis, frame: RgbdFrame, *, tolerance_m: float = 0.02) -> float:
    """Of the voxels of a hypothesis seen before that a later frame can still see, the fraction
    it sees through. Where a voxel projects, the measured depth lies more than ``tolerance_m``
    beyond it (the place is empty now: seen through), within ``tolerance_m`` of it (it is still
    there), or in front of it (something, e.g. the hand, hides it: not counted). Pixels without
    depth and voxels outside the image do not count either; NaN if none counts. The evidence a
    lost track leaves of its object having moved."""
    i = frame.intrinsics
    camera = (before.voxels - frame.position) @ frame.rotation  # rows: R^T (p - position)
    z = camera[:, 2]
    ahead = z > 1e-6
    u = np.rint(i.fx * camera[:, 0] / np.where(ahead, z, 1.0) + i.cx).astype(np.int64)
    v = np.rint(i.fy * camera[:, 1] / np.where(ahead, z, 1.0) + i.cy).astype(np.int64)
    inside = ahead & (u >= 0) & (u < i.width) & (v >= 0) & (v < i.height)
    depth = np.asarray(frame.depth)[v[inside], u[inside]] - z[inside]
    through = int(np.sum(depth > tolerance_m))
    there = int(np.sum(np.abs(depth) <= tolerance_m))
    if through + there == 0:
        return float("nan")
    return through / (through + there)


def context_voxels(of: Hypothesis, hypotheses: Sequence[Hypothesis], radius_m: float = 0.15) -> NDArray[np.float64]:
    """The voxels of every hypothesis :func:`similar` to ``of`` (by hue only: a fragment is
    smaller than its object) whose centroid lies within ``radius_m`` of ``of``'s (15 cm: the
    largest object's seen extent), ``of``'s own included."""
    parts = [of.voxels]
    for h in hypotheses:
        hue = abs((of.hue_deg - h.hue_deg + 180.0) % 360.0 - 180.0)
        if h is not of and hue < TRACKING["max_hue_diff_deg"] and float(np.linalg.norm(h.centroid - of.centroid)) < radius_m:
            parts.append(h.voxels)
    return np.vstack(parts)


def similar(before: Hypothesis, after: Hypothesis) -> bool:
    """Whether ``after`` may be ``before`` seen again (:data:`TRACKING`): hues within
    ``max_hue_diff_deg``, largest extent grown at most ``max_growth`` times and shrunk at most
    ``max_shrink`` times (occlusion shrinks)."""
    hue = abs((before.hue_deg - after.hue_deg + 180.0) % 360.0 - 180.0)
    ratio = max(after.size_m, 1e-3) / max(before.size_m, 1e-3)
    return bool(hue < TRACKING["max_hue_diff_deg"] and 1.0 / TRACKING["max_shrink"] <= ratio <= TRACKING["max_growth"])


class HeadCamera:
    """The robot's head Kinect (:data:`HEAD_KINECT`, :data:`PERCEPTION` size, every depth
    effect on) over a :class:`afford.sim.TabletopWorld`."""

    def __init__(self) -> None:
        self.camera = KinectCamera(width=PERCEPTION["width"], height=PERCEPTION["height"])
        self.position, self.rotation = look_at(HEAD_KINECT["eye"], HEAD_KINECT["target"])

    def look(self, world: Any, seed: int) -> RgbdFrame:
        """A frame of the world now, the hand included, noise seeded by ``seed``."""
        return self.camera.render(world.scene(include_hand=True), position=self.position, rotation=self.rotation, seed=seed, threads=1)


def __dir__() -> list[str]:
    return sorted(__all__)
