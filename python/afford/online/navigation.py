"""The seed-003 navigation loop (Kim et al. IV-C, IV-D): perceive, learn, plan, drive.

:func:`run_navigation` drives a world to its goal in one of two modes:

* ``"conventional"`` -- the cost map comes from range sensing alone (tall things are
  obstacles) plus the cells the robot got stuck in; the classifier is not used;
* ``"learning"`` -- the on-line classifier's per-cell votes override range obstacles, and the
  classifier is trained on-line from the robot's own experience.

One iteration per camera frame (``frame_period_s`` of simulated time):

1. render a frame at the robot's pose and re-register its range points with the *localized*
   pose (the camera physically sits at the true pose, but the robot only knows the localized
   one, so its map inherits the GPS/IMU error, as on the real robot);
2. patch features -> a new local map in the queue; range points -> the elevation map;
   (learning) classifier votes -> the prediction map. Steps 1-2 (after the render) are one
   afford-core call, ``afford_core::perception`` behind ``afford._core.Perception``, which owns
   the queue and the three grids; Python plans, acts and labels only;
3. cost map -> A* from the localized pose to the goal (or to the reachable cell nearest to it);
4. pure pursuit along the path (or the backing-up recovery after a stall) for one period;
5. the step report -> :class:`~afford.online.labelling.ExperienceLabeller` -> labels for the
   queued features whose cells the robot drove over or got stuck in -> (learning)
   ``classifier.partial_fit``; stuck cells go into the experience map in both modes.

What the learner may see: frames (range, grey), the localized pose, wheel odometry, bumper,
drive saturation. ``truth_class`` of a frame and the report's true ``pose`` /
``true_progress_m`` are used **only** for evaluation (the true trajectory, a per-feature truth
tag for label-noise statistics) and to place the camera.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from afford import _core, _validate
from afford.exceptions import InvalidParameterError
from afford.features import patch_grid
from afford.learn.online import N_FEATURES, UNKNOWN
from afford.online._geometry import as_pose3, as_pose6, as_xy
from afford.online.follower import PurePursuit, StuckRecovery
from afford.online.labelling import ExperienceLabeller
from afford.online.local_map import LOCAL_MAP_SIDE_M, QUEUE_SIZE
from afford.online.maps import CostConfig, ElevationMap, ExperienceMap, PredictionMap, WorldGrid, conventional_cost, learning_cost
from afford.online.planning import plan_to_goal

__all__ = ["MODES", "PATCH_PX", "NavigationResult", "Snapshot", "pixel_patch_rows", "run_navigation"]

MODES = ("conventional", "learning")
_PATCH: dict[str, Any] = dict(_core.PATCH_DEFAULTS)
PATCH_PX: int = int(_PATCH["patch_size"])
_e0, _e1, _e2, _e3 = (float(e) for e in _PATCH["height_edges_m"])
_HEIGHT_EDGES_M = (_e0, _e1, _e2, _e3)
"""Side of an image patch in pixels (the camera's 336 patches of 192 x 256 pixels), from its one
home, afford-core's ``PatchConfig::default()``."""
VOTE_STRIDE: int = int(_core.PERCEPTION_DEFAULTS["vote_stride"])
"""The vote reads every other pixel each way: a 2 x 2 block of pixels spans a few centimetres on
the ground, well inside one 10 cm cell, so the cells a patch votes for are the same and the
vote costs a quarter."""
NO_FEATURE = -2
"""Patch-label code of a patch without a feature (too few valid range pixels)."""

PatchFeatures = Callable[[Any], tuple[NDArray[Any], NDArray[Any], NDArray[Any]]]
"""A frame (an :class:`afford.camera.CameraFrame` or a mapping of its fields) -> (features,
centres_xy_m, patch_index)."""


@dataclass
class Snapshot:
    """A frame as the robot saw and classified it, for figures (Figs. 6 and 8 of the paper).

    ``patch_labels`` (rows, cols) int8: 1 traversable, 0 non-traversable, -1 unknown,
    -2 no feature; all -1 while the classifier is unfitted or unused (conventional mode)."""

    sim_time_s: float
    pose_xy_yaw: NDArray[np.float64]
    grey: NDArray[np.float32]
    patch_labels: NDArray[np.int8]

    def __repr__(self) -> str:
        rows, cols = self.patch_labels.shape
        return f"Snapshot(sim_time_s={self.sim_time_s:.1f}, {rows}x{cols} patch labels)"


@dataclass
class NavigationResult:
    """What one run did. Evaluation fields (true trajectory, true goal distance, feature
    truth tags) come from the simulator, never from the robot's estimate."""

    mode: str
    reached: bool
    reason: Literal["reached", "timeout", "no_path"]
    sim_time_s: float
    path_length_m: float
    stalls: int
    bumps: int
    frames: int
    events: list[dict[str, Any]]
    trajectory_xy_m: NDArray[np.float64]
    localized_xy_m: NDArray[np.float64]
    final_goal_distance_m: float
    labelled_features: NDArray[np.float32]
    labelled_traversable: NDArray[np.bool_]
    labelled_truth: NDArray[np.int64]
    snapshots: list[Snapshot] = field(default_factory=list)

    def __repr__(self) -> str:
        return (
            f"NavigationResult({self.mode!r}, {self.reason} after {self.sim_time_s:.1f} s, {self.path_length_m:.1f} m, "
            f"{self.stalls} stalls, {self.bumps} bumps, {self.frames} frames, {self.n_labelled} labelled features)"
        )

    @property
    def interactions(self) -> int:
        """Stall and bumper events (each one starts a recovery)."""
        return self.stalls + self.bumps

    @property
    def n_labelled(self) -> int:
        return int(self.labelled_features.shape[0])

    def summary(self) -> dict[str, Any]:
        """The per-seed entry of the report."""
        return {
            "reached": self.reached,
            "reason": self.reason,
            "path_length_m": self.path_length_m,
            "sim_time_s": self.sim_time_s,
            "stalls": self.stalls,
            "bumps": self.bumps,
            "interactions": self.interactions,
            "frames": self.frames,
            "labelled_features": self.n_labelled,
            "labelled_traversable": int(self.labelled_traversable.sum()),
            "final_goal_distance_m": self.final_goal_distance_m,
            "events": self.events,
        }


def pixel_patch_rows(shape: tuple[int, int], patch_index: NDArray[Any], patch_px: int = PATCH_PX) -> NDArray[np.int64]:
    """Per pixel of an (H, W) frame, the row of its patch in the features (-1: none). Patches
    are numbered row-major over the centred grid of :func:`afford.features.patch_grid` (at
    192 x 256 the two columns at either side belong to no patch). The navigation loop's own
    map is made by the perception kernel; this is the same map for figures and tests.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of the frame.
    patch_index : ndarray of int, shape (K,)
        Row-major grid index of each feature row's patch.
    patch_px : int
        Side of a patch in pixels.

    Returns
    -------
    ndarray of int64, shape (H, W)
    """
    h, w = shape
    rows, cols, row_offset, col_offset = patch_grid(h, w, patch_px)
    row_of_patch = np.full(rows * cols, -1, dtype=np.int64)
    row_of_patch[np.asarray(patch_index, dtype=np.int64)] = np.arange(len(patch_index))
    r = np.arange(h) - row_offset
    c = np.arange(w) - col_offset
    r = np.where((r >= 0) & (r < rows * patch_px), r // patch_px, -1)
    c = np.where((c >= 0) & (c < cols * patch_px), c // patch_px, -1)
    inside = (r[:, None] >= 0) & (c[None, :] >= 0)
    pid = np.where(inside, r[:, None] * cols + c[None, :], 0)
    return np.where(inside, row_of_patch[pid], -1)


def _fields(record: Any) -> dict[str, Any]:
    """A record's fields by name, for a dataclass (:class:`afford.camera.CameraFrame`,
    :class:`afford.sim.OutdoorStepReport`) or a mapping (the test fakes)."""
    if dataclasses.is_dataclass(record) and not isinstance(record, type):
        return {f.name: getattr(record, f.name) for f in dataclasses.fields(record)}
    return dict(record)


def _with_points(frame: Any, points_m: NDArray[np.float32]) -> Any:
    """The same frame with its range points replaced (the re-registered ones)."""
    if dataclasses.is_dataclass(frame) and not isinstance(frame, type):
        return dataclasses.replace(frame, points_m=points_m)  # type: ignore[type-var]
    out = dict(frame)
    out["points_m"] = points_m
    return out


def _native_model(classifier: Any) -> Any:
    """The afford-core clusterer inside a fitted :class:`afford.learn.OnlineTraversability`,
    which the perception kernel predicts with directly (no per-frame Python round trip)."""
    return classifier._model


def _default_terrain(arrays: dict[str, Any]) -> Any:
    from afford.camera import Terrain

    keys = ("origin_m", "cell_m", "heights_m", "surface", "obstacles", "texture_seed")
    return Terrain(**{k: arrays[k] for k in keys})


def run_navigation(
    world: Any,
    camera: Any,
    mode: str,
    classifier: Any = None,
    *,
    max_sim_time_s: float = 240.0,
    frame_period_s: float = 0.5,
    goal_tolerance_m: float = 0.5,
    queue_size: int = QUEUE_SIZE,
    give_up_after_s: float = 60.0,
    cost: CostConfig = CostConfig(),
    follower: PurePursuit | None = None,
    recovery: StuckRecovery | None = None,
    labeller: ExperienceLabeller | None = None,
    snapshot_times_s: Sequence[float] = (),
    terrain: Any = None,
    patch_features: PatchFeatures | None = None,
    reset: bool = True,
    progress: bool = False,
) -> NavigationResult:
    """Runs one navigation episode (see the module documentation) and returns its result.

    Parameters
    ----------
    world : afford.sim.OutdoorWorld or alike
        ``step``, ``pose``, ``reset``, ``start``, ``goal``, ``terrain_arrays``.
    camera : afford.camera.StereoCamera or alike
        ``render(terrain, robot_pose6, frame_index) -> frame dict``.
    mode : "conventional" or "learning"
    classifier : afford.learn.OnlineTraversability, optional
        Required in learning mode, where it is trained in place (pass a fresh one per run,
        or a trained one to carry experience over); ignored in conventional mode.
    max_sim_time_s, frame_period_s, goal_tolerance_m
        Time budget, one frame and one command per period, arrival radius (localized pose).
    queue_size : int
        N, the local maps kept for labelling.
    give_up_after_s : float
        Stop (``reason="no_path"``) after this long without any path to the goal.
    snapshot_times_s : sequence of float
        Keep a :class:`Snapshot` of the first frame at or after each of these times.
    terrain : afford.camera.Terrain or alike, optional
        The camera's terrain (default ``afford.camera.Terrain(**world.terrain_arrays())``).
    patch_features : callable, optional
        A feature extractor to use instead of the kernel's own patch features (test fakes):
        ``frame with re-registered points -> (features (K, 13), centres_xy_m (K, 2),
        patch_index (K,))``, indices into the ``patch_grid`` of the frame.
    reset : bool
        Call ``world.reset()`` first.
    progress : bool
        Print the simulated time and the events on stderr every 20 frames.

    Returns
    -------
    NavigationResult
        Whether and why the run ended, its true and localized trajectories, events, and the
        experience-labelled features with their truth tags (evaluation only).

    Raises
    ------
    afford.InvalidParameterError
        An unknown ``mode``, no classifier in learning mode, non-positive or non-finite times,
        a ``queue_size`` below 1, a malformed pose or step report (naming the field).
    afford.ShapeError
        Frames or features of mismatched shapes (from the perception kernel).
    """
    if mode not in MODES:
        raise InvalidParameterError(f"invalid mode = {mode!r}: must be one of {MODES}")
    learning = mode == "learning"
    if learning and classifier is None:
        raise InvalidParameterError("invalid classifier = None: the learning mode needs one (e.g. OnlineTraversability())")
    for name, value in (("max_sim_time_s", max_sim_time_s), ("frame_period_s", frame_period_s), ("goal_tolerance_m", goal_tolerance_m)):
        if not (np.isfinite(value) and value > 0):
            raise InvalidParameterError(f"invalid {name} = {value!r}: must be finite and > 0")
    follower = follower or PurePursuit()
    recovery = recovery or StuckRecovery()
    labeller = labeller or ExperienceLabeller()

    if reset:
        world.reset()
    arrays = world.terrain_arrays()
    grid = WorldGrid.of_terrain(arrays)
    scene = terrain if terrain is not None else _default_terrain(arrays)
    goal = as_xy(world.goal, "world.goal")
    localized = as_pose3(world.start, "world.start")
    labeller.reset(localized)
    # The perception half of every frame (re-registration, patch features, local maps,
    # elevation / prediction / experience grids, the vote) is one afford-core kernel.
    perception = _core.Perception(
        grid.origin_m, grid.cell_m, grid.shape, queue_size=_validate.integer("queue_size", queue_size, minimum=1),
        local_side_m=LOCAL_MAP_SIDE_M, vote_stride=VOTE_STRIDE, patch_size=PATCH_PX,
        min_valid_fraction=float(_PATCH["min_valid_fraction"]), height_edges_m=_HEIGHT_EDGES_M,
    )
    elevation, prediction, experience = ElevationMap(grid), PredictionMap(grid), ExperienceMap(grid)

    true_pose = as_pose6(world.pose, "world.pose")
    trajectory = [true_pose[:2].copy()]
    localized_track = [localized[:2].copy()]
    events: list[dict[str, Any]] = []
    labelled_x: list[NDArray[np.float32]] = []
    labelled_y: list[NDArray[np.bool_]] = []
    labelled_t: list[NDArray[np.int64]] = []
    snapshots: list[Snapshot] = []
    pending_snapshots = sorted(float(t) for t in snapshot_times_s)
    sim_time = 0.0
    stalls = bumps = frames = 0
    last_goal_path_s = 0.0
    reason: Literal["reached", "timeout", "no_path"] = "timeout"

    while True:
        if np.hypot(*(localized[:2] - goal)) <= goal_tolerance_m:
            reason = "reached"
            break
        if sim_time >= max_sim_time_s:
            break
        if sim_time - last_goal_path_s >= give_up_after_s:
            reason = "no_path"
            break

        # 1-2. Perceive: the frame, its features, the maps (one Rust call).
        rendered = camera.render(scene, true_pose, frames)
        frame = _fields(rendered)
        points = np.ascontiguousarray(frame["points_m"], dtype=np.float32)
        given = None
        if patch_features is not None:
            x, centres, patch_index = patch_features(_with_points(rendered, _core.reregister(points, tuple(true_pose), tuple(localized))))
            given = (np.ascontiguousarray(x, dtype=np.float32).reshape(-1, N_FEATURES),
                     np.ascontiguousarray(centres, dtype=np.float64).reshape(-1, 2), np.ascontiguousarray(patch_index, dtype=np.int64))
        truth = frame.get("truth_class")
        out = perception.frame(
            points, np.ascontiguousarray(frame["valid"], dtype=np.bool_), np.ascontiguousarray(frame["grey"], dtype=np.float32),
            np.ascontiguousarray(frame["height_above_ground_m"], dtype=np.float32),
            None if truth is None else np.ascontiguousarray(truth, dtype=np.uint8), tuple(true_pose), tuple(localized),
            classifier=_native_model(classifier) if learning and classifier.__sklearn_is_fitted__() else None, given=given,
        )
        if pending_snapshots and sim_time >= pending_snapshots[0]:
            while pending_snapshots and sim_time >= pending_snapshots[0]:
                pending_snapshots.pop(0)
            grid_rows, grid_cols, _, _ = out["grid"]
            labels = np.full(grid_rows * grid_cols, NO_FEATURE, dtype=np.int8)
            labels[out["patch_index"]] = out["predictions"] if out["predictions"] is not None else UNKNOWN
            grey = np.array(frame["grey"], dtype=np.float32)
            snapshots.append(Snapshot(sim_time, localized.copy(), grey, labels.reshape(grid_rows, grid_cols)))

        # 3-4. Plan and act.
        command = recovery.command(localized, frame_period_s) if recovery.active else None
        if command is None:
            elevation.height_m, prediction.label, experience.blocked = perception.elevation_m, perception.prediction, perception.blocked
            costs = learning_cost(elevation, prediction, experience, cost) if learning else conventional_cost(elevation, experience, cost)
            plan = plan_to_goal(costs, grid, localized[:2], goal)
            if plan.reaches_goal:
                last_goal_path_s = sim_time
            if not plan.reaches_goal and plan.waypoints_xy_m.shape[0] <= 2:
                command = (0.0, 0.5)  # at the nearest reachable cell: turn to look for a way
            else:
                command = follower.command(plan.waypoints_xy_m, localized)
        v, omega = command
        report = _fields(world.step(float(v), float(omega), float(frame_period_s)))  # an OutdoorStepReport
        frames += 1
        sim_time = float(report["sim_time_s"])
        localized = as_pose3(report["localized_pose"], "report['localized_pose']")
        true_pose = as_pose6(report["pose"], "report['pose']")
        trajectory.append(true_pose[:2].copy())
        localized_track.append(localized[:2].copy())

        # 5. Experience -> labels -> learning.
        exp = labeller.update(report, float(v))
        for points_xy, value in ((exp.traversable_xy_m, True), (exp.non_traversable_xy_m, False)):
            if points_xy.shape[0]:
                fx, tags = perception.label(np.ascontiguousarray(points_xy, dtype=np.float64).reshape(-1, 2))
                if fx.shape[0]:
                    labelled_x.append(fx)
                    labelled_y.append(np.full(fx.shape[0], value))
                    labelled_t.append(tags)
                    if learning:
                        classifier.partial_fit(fx, np.full(fx.shape[0], int(value)))
        if exp.event in ("stall", "bumper") and not recovery.active:
            perception.mark_blocked(np.ascontiguousarray(exp.non_traversable_xy_m, dtype=np.float64).reshape(-1, 2))
            stalls += exp.event == "stall"
            bumps += exp.event == "bumper"
            events.append({"sim_time_s": sim_time, "kind": exp.event, "x_m": float(localized[0]), "y_m": float(localized[1]),
                           "yaw_rad": float(localized[2])})
            recovery.start(localized)
            labeller.clear_window()
        if progress and frames % 20 == 0:
            print(f"\r  {mode}: t = {sim_time:6.1f} s, {len(events)} events", end="", file=sys.stderr, flush=True)
    if progress:
        print(file=sys.stderr)

    track = np.asarray(trajectory)
    dims = N_FEATURES
    return NavigationResult(
        mode=mode,
        reached=reason == "reached",
        reason=reason,
        sim_time_s=sim_time,
        path_length_m=float(np.hypot(*np.diff(track, axis=0).T).sum()) if len(track) > 1 else 0.0,
        stalls=stalls,
        bumps=bumps,
        frames=frames,
        events=events,
        trajectory_xy_m=track,
        localized_xy_m=np.asarray(localized_track),
        final_goal_distance_m=float(np.hypot(*(track[-1] - goal))),
        labelled_features=np.concatenate(labelled_x) if labelled_x else np.zeros((0, dims), dtype=np.float32),
        labelled_traversable=np.concatenate(labelled_y) if labelled_y else np.zeros(0, dtype=bool),
        labelled_truth=np.concatenate(labelled_t) if labelled_t else np.zeros(0, dtype=np.int64),
        snapshots=snapshots,
    )


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
