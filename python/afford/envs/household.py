"""``afford/Household-v0``: seed 002's household world and mobile manipulator as a Gymnasium
environment (the world of :class:`afford.sim.HouseholdWorld`; the thesis's grasping task).

An episode is one :class:`afford.sim.HouseholdWorld` (seed drawn from the environment's
generator at each :meth:`HouseholdEnv.reset`; the location and the target object given or drawn
too). An action is four numbers in [-1, 1]: the forward speed, the turn rate and the hip's rate,
each scaled by afford-sim's limits (``HOUSEHOLD_CALIBRATION``), and the gripper (close when
positive, open otherwise), held for one 0.1 s control step. The observation is what the robot
senses: the Kinect's 320 x 240 RGB-D frame (``"rgbd"``: red, green, blue in [0, 1], depth in m, 0
where the Kinect returned nothing, the 0.45 m blind zone included) and its body's sensors
(``"sensors"``: wheel odometry x, y, yaw; hip angle; finger gap; the two finger forces; the palm
proximity reading, its 0.3 m range where nothing is seen). The task is the thesis's grasp: once
the gripper has been closed for :data:`GRASP_SETTLE_STEPS` steps the episode ends
(``terminated``) with reward 1.0 if the target is held off its support for 2 s (the thesis's
success, ``HouseholdWorld.held(2.0)``, physics alone) and 0.0 otherwise; ``truncated`` after
``max_steps`` steps.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from afford import _core, _validate
from afford.envs._common import check_render_mode, draw_seed, rgbd_observation, rgbd_space
from afford.exceptions import InvalidParameterError
from afford.sim import HouseholdObservation, HouseholdWorld

__all__ = ["GRASP_SETTLE_STEPS", "HouseholdEnv"]

_CALIBRATION: dict[str, Any] = dict(_core.HOUSEHOLD_CALIBRATION)
_OBJECTS: tuple[str, ...] = tuple(_core.HOUSEHOLD_OBJECTS)
_LOCATIONS: tuple[str, ...] = tuple(_core.HOUSEHOLD_LOCATIONS)
_PROXIMITY_RANGE_M = 0.3  # the palm sensor's range (HouseholdObservation.proximity_m)

GRASP_SETTLE_STEPS = 10
"""Control steps (1 s) the gripper stays closed before the grasp is judged: the fingers close
at their fixed force in well under that."""


class HouseholdEnv(gymnasium.Env[dict[str, NDArray[np.float32]], NDArray[np.float32]]):
    """Seed 002's mobile manipulator: base, hip and gripper commands, reward a held grasp.

    Parameters
    ----------
    location : {"table", "fridge", "floor"} or None, default None
        Where the target stands; None draws one per episode.
    target : str or None, default None
        One of the ten objects (``afford._core.HOUSEHOLD_OBJECTS``); None draws one.
    clutter : int, default 0
        Objects beside the target (0-2).
    max_steps : int, default 600
        Control steps (60 s) per episode.
    render_mode : {"rgb_array"} or None
        ``render()`` returns the last Kinect colour image.

    Raises
    ------
    afford.InvalidParameterError
        An option out of range, naming it and its value.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        *,
        location: str | None = None,
        target: str | None = None,
        clutter: int = 0,
        max_steps: int = 600,
        render_mode: str | None = None,
    ) -> None:
        if location is not None and location not in _LOCATIONS:
            raise InvalidParameterError(f"invalid location = {location!r}: must be one of {', '.join(_LOCATIONS)} or None")
        if target is not None and target not in _OBJECTS:
            raise InvalidParameterError(f"invalid target = {target!r}: must be one of {', '.join(_OBJECTS)} or None")
        self.location, self.target = location, target
        self.clutter = _validate.integer("clutter", clutter, maximum=int(_CALIBRATION["max_clutter"]))
        self.max_steps = _validate.integer("max_steps", max_steps, minimum=1)
        self.render_mode = check_render_mode(render_mode, self.metadata)
        from afford.rgbd import CameraRig, KinectCamera

        # The grasping machine's Kinect size (afford.grasping.machine): 320 x 240.
        self.rig = CameraRig(kinect=KinectCamera(width=320, height=240))
        self.action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)  # type: ignore[assignment]
        big = np.float32(100.0)  # odometry stays within the room; forces below the fingers' stall
        sensors_high = np.array([big, big, np.pi, np.pi, 1.0, big, big, _PROXIMITY_RANGE_M], np.float32)
        sensors_low = np.array([-big, -big, -np.pi, -np.pi, 0.0, 0.0, 0.0, 0.0], np.float32)
        self.observation_space = spaces.Dict({  # type: ignore[assignment]
            "rgbd": rgbd_space(240, 320),
            "sensors": spaces.Box(sensors_low, sensors_high, (8,), np.float32),
        })
        self.world: HouseholdWorld | None = None
        self._rgb: NDArray[np.uint8] | None = None
        self._steps = 0
        self._closed_steps = 0

    def _observe(self, sensed: HouseholdObservation) -> dict[str, NDArray[np.float32]]:
        assert self.world is not None
        kinect = self.world.render_rgbd(self.rig, seed=self._steps, threads=1).kinect
        self._rgb = np.array(kinect.rgb, dtype=np.uint8)
        rgbd = rgbd_observation(kinect)
        x, y, yaw = sensed.odometry
        proximity = _PROXIMITY_RANGE_M if sensed.proximity_m is None else sensed.proximity_m
        yaw_wrapped = (yaw + np.pi) % (2 * np.pi) - np.pi
        sensors = np.array([x, y, yaw_wrapped, sensed.hip_rad, sensed.finger_gap_m, *sensed.finger_force_n, proximity], np.float32)
        return {"rgbd": rgbd, "sensors": np.clip(sensors, self.observation_space["sensors"].low, self.observation_space["sensors"].high)}  # type: ignore[index]

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, NDArray[np.float32]], dict[str, Any]]:
        """A new world from the environment's generator (reseeded by ``seed``); ``info`` names it
        (``world_seed``, ``location``, ``target``): ``HouseholdWorld(world_seed, location, target, clutter)``."""
        super().reset(seed=seed)
        world_seed = draw_seed(self.np_random)
        location = self.location or _LOCATIONS[int(self.np_random.integers(len(_LOCATIONS)))]
        target = self.target or _OBJECTS[int(self.np_random.integers(len(_OBJECTS)))]
        self.world = HouseholdWorld(seed=world_seed, location=location, target=target, clutter=self.clutter)
        self._steps = 0
        self._closed_steps = 0
        info = {"world_seed": world_seed, "location": location, "target": target}
        return self._observe(self.world.observe()), info

    def step(self, action: Any) -> tuple[dict[str, NDArray[np.float32]], SupportsFloat, bool, bool, dict[str, Any]]:
        """One 0.1 s control step of ``action = (forward, turn, hip, gripper)`` in [-1, 1]."""
        if self.world is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        command = np.asarray(action, dtype=np.float64)
        if command.shape != (4,) or not np.isfinite(command).all() or np.abs(command).max() > 1.0:
            raise InvalidParameterError(f"invalid action = {action!r}: must be four numbers in [-1, 1] (forward, turn, hip, gripper)")
        gripper = "close" if command[3] > 0.0 else "open"
        sensed = self.world.step(
            command[0] * _CALIBRATION["max_forward_m_s"], command[1] * _CALIBRATION["max_turn_rad_s"],
            command[2] * _CALIBRATION["max_hip_rad_s"], gripper,
        )
        self._steps += 1
        self._closed_steps = self._closed_steps + 1 if gripper == "close" else 0
        reward, terminated, info = 0.0, False, {"gripper": gripper, "proximity_m": sensed.proximity_m}
        if self._closed_steps >= GRASP_SETTLE_STEPS:
            terminated = True
            held = self.world.held(2.0)  # the thesis's success: 2 s off the support, in the hand
            reward = float(held == 0)  # placed object 0 is the target
            info["held"] = held
            sensed = self.world.observe()
        return self._observe(sensed), reward, terminated, self._steps >= self.max_steps and not terminated, info

    def render(self) -> NDArray[np.uint8] | None:
        """The last Kinect colour image, in ``rgb_array`` mode."""
        if self.render_mode != "rgb_array" or self._rgb is None:
            return None
        return self._rgb


def __dir__() -> list[str]:
    return sorted(__all__)
