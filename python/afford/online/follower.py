"""Path following for the seed-003 navigation loop: pure pursuit and a stuck recovery.

:class:`PurePursuit` steers towards the point of the path one look-ahead distance ahead of the
robot (the classic pure-pursuit law, curvature ``2 sin(alpha) / L``), turning on the spot when
that point is far off the heading. :class:`StuckRecovery` is the manoeuvre after a stall or a
bump: back up about ``distance_m`` (0.5 m) straight, then hand back to the planner, whose
experience map now blocks the cells the robot got stuck in. The world takes a negative speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford.exceptions import InvalidParameterError
from afford.online._geometry import as_pose3, to_robot

__all__ = ["PurePursuit", "StuckRecovery"]


def _positive(name: str, value: float) -> None:
    if not (np.isfinite(value) and value > 0):
        raise InvalidParameterError(f"invalid {name} = {value!r}: must be finite and > 0")


@dataclass
class PurePursuit:
    """``(v_m_s, omega_rad_s)`` that follows a world-frame path.

    ``lookahead_m`` is the pursuit distance; beyond ``turn_in_place_rad`` off the heading the
    robot turns on the spot (a skid-steer robot can, and it avoids swinging its front into an
    obstacle the path goes round); the speed drops as the heading error grows.
    """

    lookahead_m: float = 0.8
    max_speed_m_s: float = 0.5
    max_omega_rad_s: float = 1.0
    turn_in_place_rad: float = 1.0

    def __post_init__(self) -> None:
        for name in ("lookahead_m", "max_speed_m_s", "max_omega_rad_s", "turn_in_place_rad"):
            _positive(name, getattr(self, name))

    def target(self, path_xy_m: NDArray[np.float64], pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """The pursuit point: the first waypoint after the nearest one that is at least
        ``lookahead_m`` away, or the path's end."""
        d = np.hypot(path_xy_m[:, 0] - pose[0], path_xy_m[:, 1] - pose[1])
        nearest = int(np.argmin(d))
        ahead = np.flatnonzero(d[nearest:] >= self.lookahead_m)
        return path_xy_m[nearest + int(ahead[0])] if ahead.size else path_xy_m[-1]

    def command(self, path_xy_m: ArrayLike, pose: ArrayLike) -> tuple[float, float]:
        """The command towards ``path_xy_m`` ((k, 2), k >= 1) from the planar ``pose``."""
        path = np.asarray(path_xy_m, dtype=np.float64).reshape(-1, 2)
        p = as_pose3(pose)
        if path.shape[0] == 0:
            return 0.0, 0.0
        local = to_robot(self.target(path, p)[None, :], p)[0]
        distance = float(np.hypot(*local))
        if distance < 1e-6:
            return 0.0, 0.0
        alpha = float(np.arctan2(local[1], local[0]))
        if abs(alpha) > self.turn_in_place_rad:
            return 0.0, float(np.sign(alpha) * self.max_omega_rad_s)
        v = self.max_speed_m_s * max(0.2, np.cos(alpha)) * min(1.0, distance / self.lookahead_m + 0.3)
        omega = v * 2.0 * np.sin(alpha) / max(distance, 1e-6)
        return float(v), float(np.clip(omega, -self.max_omega_rad_s, self.max_omega_rad_s))


@dataclass
class StuckRecovery:
    """Back up ``distance_m`` after a stall (at ``speed_m_s``), giving up after ``max_time_s``
    (the robot may be wedged behind too)."""

    distance_m: float = 0.5
    speed_m_s: float = 0.3
    max_time_s: float = 4.0
    _start: NDArray[np.float64] | None = field(default=None, repr=False)
    _elapsed_s: float = field(default=0.0, repr=False)

    def __post_init__(self) -> None:
        for name in ("distance_m", "speed_m_s", "max_time_s"):
            _positive(name, getattr(self, name))

    @property
    def active(self) -> bool:
        return self._start is not None

    def start(self, pose: ArrayLike) -> None:
        """Begins backing up from the planar ``pose``."""
        self._start = as_pose3(pose)
        self._elapsed_s = 0.0

    def command(self, pose: ArrayLike, dt_s: float) -> tuple[float, float] | None:
        """The next command, or ``None`` once the robot is ``distance_m`` back (or time is up);
        ``dt_s`` is how long the command will run."""
        if self._start is None:
            return None
        p = as_pose3(pose)
        if np.hypot(*(p[:2] - self._start[:2])) >= self.distance_m or self._elapsed_s >= self.max_time_s:
            self._start = None
            return None
        self._elapsed_s += dt_s
        return -self.speed_m_s, 0.0


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
