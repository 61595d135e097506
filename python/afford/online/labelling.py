"""Traversability labels from the robot's own experience (seed 003, Kim et al. III-C, IV-A).

:class:`ExperienceLabeller` reads consecutive step reports of the world and turns them into
world points to label, using **only the robot's own sensing**: the localized pose (GPS/IMU),
the wheel odometry, the bumper and the drive saturation (the motor-current cue), plus the
command it gave. It never reads surface classes, truth classes or ``true_progress_m``: those
exist for evaluation only.

Rules (per step, while driving forward):

* **progress** -- the localized displacement along the heading over the last ``window_steps``
  steps is at least ``progress_fraction`` (0.5) of the wheel odometry over them: the cells
  under the robot's footprint rectangle (sampled at ``cell_m``) are *traversable*. Half, not
  all: tall grass drags and the wheels slip a little, yet the robot gets through; GPS noise
  of a few cm on a 0.25 m step also needs the slack.
* **stall / slip** -- over the window the localized progress is below ``stall_fraction``
  (0.25) of the wheel odometry (the wheels turn, the robot does not move), or the drive was
  at its force cap for at least ``saturation_threshold`` (0.5) of the last step while
  progress stayed below ``progress_fraction`` (it pushes and does not get through), or the
  bumper closed: a 3 x 5 block of cells just ahead of the robot's front is *non-traversable*.
  The paper does not say which way the block lies; afford reads it as 5 across and 3 deep
  (0.5 m of the 0.7 m front, 0.3 m ahead): what stops a robot touches its front across its
  width, and a block 5 deep would reach past a log into ground the robot never tried (in our
  runs 26 % of the non-traversable labels fell on traversable patches with 3 across x 5 deep,
  24 % with 5 across x 3 deep).
* In between, and when backing up or turning on the spot (odometry below
  ``min_odometry_m``), nothing is labelled: an ambiguous step teaches nothing.

``wheel_odometry_m`` is read as the distance the wheels turned during that step; with
``cumulative_odometry=True`` as a running total, differenced here. Its sign is ignored: the
command's sign says which way the robot drove.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from afford.exceptions import InvalidParameterError
from afford.online._geometry import ROBOT_LENGTH_M, ROBOT_WIDTH_M, as_pose3, to_world

__all__ = ["Experience", "ExperienceLabeller", "blocked_block_points", "footprint_points"]

Event = Literal["progress", "stall", "bumper", "none"]


def footprint_points(pose: Any, *, length_m: float = ROBOT_LENGTH_M, width_m: float = ROBOT_WIDTH_M, cell_m: float = 0.1) -> NDArray[np.float64]:
    """World points ``(k, 2)`` sampling the robot's footprint rectangle at ``cell_m``
    (the pose is the rectangle's centre)."""
    along = np.arange(-length_m / 2 + cell_m / 2, length_m / 2, cell_m)
    across = np.arange(-width_m / 2 + cell_m / 2, width_m / 2, cell_m)
    a, c = np.meshgrid(along, across, indexing="ij")
    return to_world(np.column_stack([a.ravel(), c.ravel()]), as_pose3(pose))


def blocked_block_points(
    pose: Any, *, length_m: float = ROBOT_LENGTH_M, cell_m: float = 0.1, across: int = 5, ahead: int = 3
) -> NDArray[np.float64]:
    """World points ``(across * ahead, 2)``: the block of cells just ahead of the front."""
    forward = length_m / 2 + cell_m / 2 + cell_m * np.arange(ahead)
    lateral = cell_m * (np.arange(across) - (across - 1) / 2)
    f, l = np.meshgrid(forward, lateral, indexing="ij")
    return to_world(np.column_stack([f.ravel(), l.ravel()]), as_pose3(pose))


def _field(report: Mapping[str, Any], name: str) -> Any:
    # Every field is required: a default here would hide a world that does not sense it.
    try:
        return report[name]
    except KeyError:
        raise InvalidParameterError(f"invalid report: no {name!r} field (a step report has localized_pose, wheel_odometry_m, bumper, drive_saturation)") from None


@dataclass
class Experience:
    """What one step taught: world points found traversable and non-traversable, and why."""

    event: Event
    traversable_xy_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    non_traversable_xy_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    progress_m: float = 0.0
    odometry_m: float = 0.0


class ExperienceLabeller:
    """Turns consecutive step reports into experience labels (see the module documentation).

    Call :meth:`reset` with the start pose, then :meth:`update` after every ``world.step``
    with the report and the forward speed that was commanded.
    """

    def __init__(
        self,
        *,
        progress_fraction: float = 0.5,
        stall_fraction: float = 0.25,
        saturation_threshold: float = 0.5,
        window_steps: int = 2,
        min_odometry_m: float = 0.05,
        length_m: float = ROBOT_LENGTH_M,
        width_m: float = ROBOT_WIDTH_M,
        cell_m: float = 0.1,
        cumulative_odometry: bool = False,
    ) -> None:
        for name, value, lo, hi in (
            ("progress_fraction", progress_fraction, 0.0, 1.0),
            ("stall_fraction", stall_fraction, 0.0, progress_fraction),
            ("saturation_threshold", saturation_threshold, 0.0, 1.0),
        ):
            if not (np.isfinite(value) and lo < value <= hi):
                raise InvalidParameterError(f"invalid {name} = {value!r}: must be in ({lo}, {hi}]")
        if isinstance(window_steps, bool) or not isinstance(window_steps, int) or window_steps < 1:
            raise InvalidParameterError(f"invalid window_steps = {window_steps!r}: must be an int >= 1")
        for name, value in (("min_odometry_m", min_odometry_m), ("length_m", length_m), ("width_m", width_m), ("cell_m", cell_m)):
            if not (np.isfinite(value) and value > 0):
                raise InvalidParameterError(f"invalid {name} = {value!r}: must be finite and > 0")
        self.progress_fraction = progress_fraction
        self.stall_fraction = stall_fraction
        self.saturation_threshold = saturation_threshold
        self.window_steps = window_steps
        self.min_odometry_m = min_odometry_m
        self.length_m = length_m
        self.width_m = width_m
        self.cell_m = cell_m
        self.cumulative_odometry = cumulative_odometry
        self._odometry_total: float | None = None
        self._pose: NDArray[np.float64] | None = None
        self._window: deque[tuple[float, float]] = deque(maxlen=window_steps)

    def reset(self, pose: Any) -> None:
        """Starts over at the localized ``pose`` ``(x, y, yaw)`` (e.g. ``world.start``)."""
        self._pose = as_pose3(pose)
        self._window.clear()
        self._odometry_total = None

    def clear_window(self) -> None:
        """Forgets the recent steps (after a recovery manoeuvre, so a stall is not re-counted)."""
        self._window.clear()

    def update(self, report: Mapping[str, Any], commanded_v_m_s: float) -> Experience:
        """The experience of one step.

        Parameters
        ----------
        report : mapping
            The step report; ``localized_pose``, ``wheel_odometry_m``, ``bumper`` and
            ``drive_saturation`` are read (all required) and nothing else.
        commanded_v_m_s : float
            The forward speed that was commanded (<= 0: backing up or turning, nothing learnt).

        Returns
        -------
        Experience
            The event and the world points it labels.

        Raises
        ------
        afford.InvalidParameterError
            A report without one of the four fields (naming it), a non-finite pose.
        afford.ShapeError
            A ``localized_pose`` that is not 3 numbers.
        """
        pose = as_pose3(_field(report, "localized_pose"), "report['localized_pose']")
        previous = pose if self._pose is None else self._pose
        self._pose = pose
        odometry = float(_field(report, "wheel_odometry_m"))
        if self.cumulative_odometry:
            total = odometry
            odometry = 0.0 if self._odometry_total is None else total - self._odometry_total
            self._odometry_total = total
        odometry = abs(odometry)
        heading = np.array([np.cos(previous[2]), np.sin(previous[2])])
        progress = float(np.dot(pose[:2] - previous[:2], heading))
        bumper = bool(_field(report, "bumper"))
        saturation = float(_field(report, "drive_saturation"))
        if commanded_v_m_s <= 0.0:
            self._window.clear()  # backing up or turning: the window restarts
            return Experience("none", progress_m=progress, odometry_m=odometry)
        self._window.append((progress, odometry))
        window_progress = sum(p for p, _ in self._window)
        window_odometry = sum(o for _, o in self._window)
        block = lambda: blocked_block_points(pose, length_m=self.length_m, cell_m=self.cell_m)  # noqa: E731
        if bumper:
            return Experience("bumper", non_traversable_xy_m=block(), progress_m=progress, odometry_m=odometry)
        if window_odometry < self.min_odometry_m:
            return Experience("none", progress_m=progress, odometry_m=odometry)
        stalled = window_progress < self.stall_fraction * window_odometry
        pushing = saturation >= self.saturation_threshold and progress < self.progress_fraction * odometry
        if (stalled and len(self._window) == self.window_steps) or pushing:
            return Experience("stall", non_traversable_xy_m=block(), progress_m=progress, odometry_m=odometry)
        if window_progress >= self.progress_fraction * window_odometry and progress >= self.progress_fraction * odometry:
            points = footprint_points(pose, length_m=self.length_m, width_m=self.width_m, cell_m=self.cell_m)
            return Experience("progress", traversable_xy_m=points, progress_m=progress, odometry_m=odometry)
        return Experience("none", progress_m=progress, odometry_m=odometry)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
