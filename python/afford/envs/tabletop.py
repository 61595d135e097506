"""``afford/Tabletop-v0``: seed 001's tabletop (Chavez-Garcia et al.) as a Gymnasium environment.

An episode is a :class:`afford.sim.TabletopWorld` whose placements come from a seed drawn from
the environment's generator at each :meth:`TabletopEnv.reset`. The observation is the robot's
head Kinect frame (:class:`afford.hypotheses.HeadCamera`: 320 x 240, every depth effect on, the
hand in view) as ``(240, 320, 4)`` float32: red, green and blue in [0, 1], then depth (m; 0
where the Kinect returned nothing). An action is ``(a, row, col)``: one of
:data:`afford.sim.TABLETOP_ACTIONS` and the pixel of the last frame whose measured 3D point is
the point of interest (``lean_t`` and ``poke`` act on it; ``open_g`` and ``close_g`` ignore it).
A pixel without depth or a point out of the hand's reach executes nothing (``info["executed"]``
is False). The reward is 1.0 when the action moved some object by more than
:data:`EFFECT_MOVED_M` (physics: the objects' poses before and after), the effect seed 001's
robot explores for, and 0.0 otherwise; ``truncated`` after ``max_steps`` actions.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from afford import _validate
from afford.envs._common import check_render_mode, draw_seed, rgbd_observation, rgbd_space
from afford.exceptions import InvalidParameterError
from afford.hypotheses import PERCEPTION, HeadCamera
from afford.rgbd import RgbdFrame
from afford.sim import TABLETOP_ACTIONS, TabletopWorld

__all__ = ["EFFECT_MOVED_M", "TabletopEnv"]

EFFECT_MOVED_M = 0.02
"""An object moved by more than this (m) is an effect: the poi-moved threshold of
:mod:`afford.data.affordances`' effect detectors."""


class TabletopEnv(gymnasium.Env[NDArray[np.float32], NDArray[np.int64]]):
    """Seed 001's tabletop: ``(action, row, col)`` on the head Kinect's frame, reward an effect.

    Parameters
    ----------
    max_steps : int, default 20
        Actions per episode.
    render_mode : {"rgb_array"} or None
        ``render()`` returns the last Kinect colour image.

    Raises
    ------
    afford.InvalidParameterError
        An option out of range, naming it and its value.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 1}

    def __init__(self, *, max_steps: int = 20, render_mode: str | None = None) -> None:
        self.max_steps = _validate.integer("max_steps", max_steps, minimum=1)
        self.render_mode = check_render_mode(render_mode, self.metadata)
        self.head = HeadCamera()
        h, w = int(PERCEPTION["height"]), int(PERCEPTION["width"])
        self.action_space = spaces.MultiDiscrete([len(TABLETOP_ACTIONS), h, w])  # type: ignore[assignment]
        self.observation_space = rgbd_space(h, w)  # type: ignore[assignment]
        self.world: TabletopWorld | None = None
        self._frame: RgbdFrame | None = None
        self._steps = 0

    def _observe(self) -> NDArray[np.float32]:
        assert self.world is not None
        # The frame's noise is keyed by the step, so a replay sees the same frames.
        self._frame = self.head.look(self.world, seed=self._steps)
        return rgbd_observation(self._frame)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """A new world from the environment's generator (reseeded by ``seed``);
        ``info["world_seed"]`` names it: ``afford.sim.TabletopWorld(world_seed)``."""
        super().reset(seed=seed)
        world_seed = draw_seed(self.np_random)
        self.world = TabletopWorld(world_seed)
        self._steps = 0
        return self._observe(), {"world_seed": world_seed}

    def step(self, action: Any) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        """Runs ``TABLETOP_ACTIONS[a]`` on the poi seen at pixel ``(row, col)``; observes the result."""
        if self.world is None or self._frame is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        command = np.asarray(action)
        if command.shape != (3,) or not self.action_space.contains(command.astype(np.int64)):
            raise InvalidParameterError(
                f"invalid action = {action!r}: must be (a, row, col) within {tuple(int(n) for n in self.action_space.nvec)}"  # type: ignore[attr-defined]
            )
        a, row, col = (int(v) for v in command)
        name = TABLETOP_ACTIONS[a]
        poi = None
        executed = True
        if name in ("lean_t", "poke"):
            point = self._frame.points_world()[row * self._frame.shape[1] + col]
            if not (self._frame.valid[row, col] and np.isfinite(point).all()):
                executed = False
            else:
                poi = point.astype(np.float64)
        reward = 0.0
        info: dict[str, Any] = {"action": name, "executed": False, "poi": None}
        if executed:
            try:
                outcome = self.world.act(name, poi)
            except InvalidParameterError:  # a seen point the hand cannot reach
                pass
            else:
                moved = outcome.object_moved_m()
                reward = float(bool((moved > EFFECT_MOVED_M).any()))
                info = {"action": name, "executed": True, "poi": None if poi is None else tuple(poi),
                        "end_effector_force_max_n": outcome.end_effector_force_max_n, "object_moved_m": moved}
        self._steps += 1
        return self._observe(), reward, False, self._steps >= self.max_steps, info

    def render(self) -> NDArray[np.uint8] | None:
        """The last head Kinect colour image, in ``rgb_array`` mode."""
        if self.render_mode != "rgb_array" or self._frame is None:
            return None
        return np.array(self._frame.rgb, dtype=np.uint8)


def __dir__() -> list[str]:
    return sorted(__all__)
