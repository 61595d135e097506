"""``afford/Outdoor-v0``: seed 003's outdoor world (Kim et al.) as a Gymnasium environment.

An episode is one :class:`afford.sim.OutdoorWorld` (a scenario's terrain generated from a seed
drawn from the environment's generator at each :meth:`OutdoorEnv.reset`): the robot starts at
the scenario's start and must reach its goal. An action is a continuous ``(v, omega)`` command
(m/s, rad/s; within afford-sim's limits) held for ``step_s`` seconds of Rapier physics (the 0.5 s
frame period of seed 003's navigation by default). The reward is the progress toward the goal
over the step, measured as the robot measures it (its localized pose: GPS + IMU noise, never
the true pose), plus ``goal_reward`` on reaching the goal within ``goal_tolerance_m`` (then
``terminated``); ``truncated`` after ``max_steps`` steps.

Observations (``observation=``):

- ``"state"`` (default): 6 float32 values, what the robot senses: the goal's position in the
  robot's frame from its localized pose (forward, left; m), the wheel odometry and the localized
  progress along the heading over the last step (m), the fraction of the step the drive was at
  its traction cap (the motor-current cue) and the bumper (0 or 1).
- ``"camera"``: the stereo camera's ``(192, 256, 2)`` float32 frame after the step: grey level in
  [0, 1] and measured range (m; 0 where the sensor returned nothing).
"""

from __future__ import annotations

import math
from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from afford import _core, _validate
from afford.camera import StereoCamera
from afford.envs._common import check_render_mode, draw_seed
from afford.exceptions import InvalidParameterError
from afford.sim import OUTDOOR_SCENARIOS, OutdoorStepReport, OutdoorWorld

__all__ = ["OBSERVATIONS", "OutdoorEnv"]

OBSERVATIONS: tuple[str, ...] = ("state", "camera")
"""The values of the ``observation`` option."""

MAX_SPEED_M_S: float = float(_core.OUTDOOR_MAX_SPEED_M_S)
MAX_YAW_RATE_RAD_S: float = float(_core.OUTDOOR_MAX_YAW_RATE_RAD_S)

#: Distances in the state observation are bounded by the terrain's 24 m x 16 m extent.
_FIELD_DIAGONAL_M = math.hypot(24.0, 16.0)


class OutdoorEnv(gymnasium.Env[NDArray[np.float32], NDArray[np.float32]]):
    """Seed 003's outdoor world: continuous ``(v, omega)`` commands (normalised), reward the
    progress to the goal.

    Parameters
    ----------
    scenario : str, default "tall_grass"
        One of :data:`afford.sim.OUTDOOR_SCENARIOS`.
    observation : {"state", "camera"}, default "state"
    step_s : float, default 0.5
        Simulated seconds each command is held, in ``(0, 10]``.
    max_steps : int, default 480
        Steps per episode (240 s of simulated time at the default ``step_s``, seed 003's
        navigation budget).
    goal_tolerance_m : float, default 0.5
        The goal is reached within this distance of the localized position (m), as in
        :func:`afford.online.run_navigation`.
    goal_reward : float, default 10.0
        Added to the step's reward when the goal is reached.
    render_mode : {"rgb_array"} or None
        ``render()`` returns the stereo camera's grey image as an RGB array.

    Raises
    ------
    afford.InvalidParameterError
        An option out of range, naming it and its value.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        *,
        scenario: str = "tall_grass",
        observation: str = "state",
        step_s: float = 0.5,
        max_steps: int = 480,
        goal_tolerance_m: float = 0.5,
        goal_reward: float = 10.0,
        render_mode: str | None = None,
    ) -> None:
        self.scenario = _validate.text("scenario", scenario)
        if self.scenario not in OUTDOOR_SCENARIOS:
            raise InvalidParameterError(f"invalid scenario = {scenario!r}: must be one of {', '.join(OUTDOOR_SCENARIOS)}")
        self.observation = _validate.text("observation", observation)
        if self.observation not in OBSERVATIONS:
            raise InvalidParameterError(f"invalid observation = {observation!r}: must be one of {', '.join(OBSERVATIONS)}")
        self.step_s = _validate.real("step_s", step_s)
        if not 0.0 < self.step_s <= 10.0:
            raise InvalidParameterError(f"invalid step_s = {step_s!r}: must be in (0, 10] (s)")
        self.max_steps = _validate.integer("max_steps", max_steps, minimum=1)
        self.goal_tolerance_m = _validate.real("goal_tolerance_m", goal_tolerance_m)
        if self.goal_tolerance_m <= 0.0:
            raise InvalidParameterError(f"invalid goal_tolerance_m = {goal_tolerance_m!r}: must be > 0 (m)")
        self.goal_reward = _validate.real("goal_reward", goal_reward)
        self.render_mode = check_render_mode(render_mode, self.metadata)
        self.camera = StereoCamera()
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)  # type: ignore[assignment]
        if self.observation == "state":
            step_m = MAX_SPEED_M_S * self.step_s + 1.0  # the localized progress adds the GPS noise
            high = np.array([_FIELD_DIAGONAL_M, _FIELD_DIAGONAL_M, step_m, step_m, 1.0, 1.0], np.float32)
            low = np.array([-_FIELD_DIAGONAL_M, -_FIELD_DIAGONAL_M, -step_m, -step_m, 0.0, 0.0], np.float32)
            self.observation_space = spaces.Box(low, high, (6,), np.float32)  # type: ignore[assignment]
        else:
            h, w = int(self.camera.config["height"]), int(self.camera.config["width"])
            high = np.array([1.0, self.camera.config["max_range_m"]], np.float32)
            self.observation_space = spaces.Box(  # type: ignore[assignment]
                np.zeros((h, w, 2), np.float32), np.broadcast_to(high, (h, w, 2)).astype(np.float32), (h, w, 2), np.float32
            )
        self.world: OutdoorWorld | None = None
        self._steps = 0
        self._frame_index = 0
        self._distance_m = 0.0
        self._pose = (0.0, 0.0, 0.0)  # the localized (x, y, yaw) after the last step

    def _goal_in_robot_frame(self, pose: tuple[float, float, float]) -> tuple[float, float]:
        assert self.world is not None
        gx, gy = self.world.goal
        x, y, yaw = pose
        dx, dy = gx - x, gy - y
        return (math.cos(yaw) * dx + math.sin(yaw) * dy, -math.sin(yaw) * dx + math.cos(yaw) * dy)

    def _observe(self, report: OutdoorStepReport | None, pose: tuple[float, float, float], progress_m: float) -> NDArray[np.float32]:
        if self.observation == "camera":
            assert self.world is not None
            frame = self.camera.render(self.world, frame_index=self._frame_index)
            ranges = np.where(frame.valid, np.nan_to_num(frame.range_m, nan=0.0), 0.0)
            max_range_m = float(self.camera.config["max_range_m"])
            return np.stack([frame.grey, np.clip(ranges, 0.0, max_range_m)], -1).astype(np.float32)
        forward, left = self._goal_in_robot_frame(pose)
        odometry = 0.0 if report is None else report.wheel_odometry_m
        saturation = 0.0 if report is None else report.drive_saturation
        bumper = 0.0 if report is None else float(report.bumper)
        return np.array([forward, left, odometry, progress_m, saturation, bumper], np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """A new terrain of the scenario from the environment's generator (reseeded by ``seed``).

        ``info["world_seed"]`` names it: ``afford.sim.OutdoorWorld(scenario, world_seed)``.
        """
        super().reset(seed=seed)
        world_seed = draw_seed(self.np_random)
        self.world = OutdoorWorld(self.scenario, world_seed)
        self._steps = 0
        self._frame_index = 0
        pose = self.world.start  # where the robot is put down: known to it, as to seed 003's planner
        self._pose = pose
        self._distance_m = math.hypot(*self._goal_in_robot_frame(pose))
        return self._observe(None, pose, 0.0), {"world_seed": world_seed, "distance_to_goal_m": self._distance_m}

    def step(self, action: Any) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        """Holds ``(v, omega) = action * (MAX_SPEED_M_S, MAX_YAW_RATE_RAD_S)`` for ``step_s``
        seconds and observes the result."""
        if self.world is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        command = np.asarray(action, dtype=np.float64)
        if command.shape != (2,) or not np.isfinite(command).all() or not self.action_space.contains(command.astype(np.float32)):
            raise InvalidParameterError(
                f"invalid action = {action!r}: must be two numbers in [-1, 1] (v / {MAX_SPEED_M_S} m/s, "
                f"omega / {MAX_YAW_RATE_RAD_S} rad/s)"
            )
        before = self._pose
        report = self.world.step(float(command[0]) * MAX_SPEED_M_S, float(command[1]) * MAX_YAW_RATE_RAD_S, self.step_s)
        self._steps += 1
        self._frame_index += 1
        pose = report.localized_pose
        self._pose = pose
        heading = before[2]
        progress_m = math.cos(heading) * (pose[0] - before[0]) + math.sin(heading) * (pose[1] - before[1])
        distance_m = math.hypot(*self._goal_in_robot_frame(pose))
        reward = self._distance_m - distance_m
        self._distance_m = distance_m
        reached = distance_m <= self.goal_tolerance_m
        if reached:
            reward += self.goal_reward
        info = {"distance_to_goal_m": distance_m, "sim_time_s": report.sim_time_s, "bumper": report.bumper}
        return self._observe(report, pose, progress_m), float(reward), reached, self._steps >= self.max_steps and not reached, info

    def render(self) -> NDArray[np.uint8] | None:
        """The stereo camera's grey image from the robot's pose as RGB, in ``rgb_array`` mode."""
        if self.render_mode != "rgb_array" or self.world is None:
            return None
        grey = self.camera.render(self.world, frame_index=self._frame_index).grey
        return np.repeat((np.clip(grey, 0.0, 1.0) * 255.0).astype(np.uint8)[:, :, None], 3, axis=2)


def __dir__() -> list[str]:
    return sorted(__all__)
