"""``afford/Traversability-v0``: seed 000's room as a Gymnasium environment, and its
vectorised form.

An episode is a room of :func:`afford.experiments.wander.room_objects` (``n_objects`` objects
of the section-5.1 generator scattered in a walled square, the robot at the origin facing +x),
drawn from the environment's seeded generator at each :meth:`TraversabilityEnv.reset`. A step
executes one of the seven actions of :data:`afford.sim.ACTIONS` (2 s of Rapier physics); the
reward is 1.0 when the action physically succeeded (the robot covered at least
:data:`afford.sim.SUCCESS_FRACTION` of its free-space displacement) and 0.0 otherwise, so the
return is the number of successful actions, the quantity seed 000's wandering maximises.
Nothing ends an episode but its length: ``truncated`` after ``max_steps`` steps, ``terminated``
never. The observation is what the robot sees after the step: the 35,100 traversability features
of a full scan (``observation="features"``) or the range image itself (``"ranges"``).
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from numpy.typing import NDArray

from afford import _core, _validate
from afford.envs._common import check_render_mode, draw_seed
from afford.exceptions import InvalidParameterError
from afford.features import N_FEATURES, traversability, traversability_layout
from afford.scanner import Scanner
from afford.sim import ACTIONS, ActionOutcome, TraversabilityWorld

__all__ = ["OBSERVATIONS", "TraversabilityEnv", "TraversabilityVectorEnv"]

OBSERVATIONS: tuple[str, ...] = ("features", "ranges")
"""The values of the ``observation`` option."""


def _options(observation: Any, n_objects: Any, max_steps: Any, room_half_m: Any) -> tuple[str, int, int, float]:
    observation = _validate.text("observation", observation)
    if observation not in OBSERVATIONS:
        raise InvalidParameterError(f"invalid observation = {observation!r}: must be one of {', '.join(OBSERVATIONS)}")
    n_objects = _validate.integer("n_objects", n_objects)
    max_steps = _validate.integer("max_steps", max_steps, minimum=1)
    room_half_m = _validate.real("room_half_m", room_half_m)
    if room_half_m < 1.5:
        raise InvalidParameterError(f"invalid room_half_m = {room_half_m!r}: must be >= 1.5 (m)")
    return observation, n_objects, max_steps, room_half_m


def _observation_space(observation: str, scanner: Scanner) -> spaces.Box:
    max_range_m = np.float32(scanner.max_range_m)
    if observation == "ranges":
        return spaces.Box(0.0, max_range_m, (scanner.height, scanner.width), np.float32)
    # Distances (m) lie in [0, max_range_m]; the angle histograms are frequencies in [0, 1].
    groups = traversability_layout()["group"]
    high = np.where(np.char.startswith(groups, "dist"), max_range_m, np.float32(1.0)).astype(np.float32)
    return spaces.Box(np.zeros(N_FEATURES, np.float32), high, (N_FEATURES,), np.float32)


def _room(rng: np.random.Generator, n_objects: int, room_half_m: float) -> tuple[TraversabilityWorld, int]:
    """A room drawn from ``rng`` and its seed: ``room_objects(n_objects, seed)`` rebuilds it."""
    # Imported here: the experiments package pulls in plotting that the env does not need.
    from afford.experiments.wander import room_objects

    room_seed = draw_seed(rng)
    objects, _kinds = room_objects(n_objects, room_seed, room_half_m=room_half_m)
    return TraversabilityWorld(objects), room_seed


def _render(ranges: NDArray[np.float32], max_range_m: float) -> NDArray[np.uint8]:
    """The range image as RGB: near surfaces bright, misses black."""
    grey = np.clip(255.0 * (1.0 - ranges / max_range_m), 0.0, 255.0).astype(np.uint8)
    return np.repeat(grey[:, :, None], 3, axis=2)


def _info(outcome: ActionOutcome) -> dict[str, Any]:
    return {
        "success": outcome.success,
        "displacement_m": outcome.displacement_m,
        "expected_displacement_m": outcome.expected_displacement_m,
        "contacts": outcome.contacts,
        "robot_pose": outcome.final_pose,
    }


class TraversabilityEnv(gymnasium.Env[NDArray[np.float32], np.int64]):
    """Seed 000's room: ``Discrete(7)`` actions, reward 1 for a physically successful action.

    Parameters
    ----------
    observation : {"features", "ranges"}, default "features"
        The 35,100 traversability features of a full scan (float32, ``(35100,)``) or the range
        image (float32, ``(720, 720)`` m).
    n_objects : int, default 40
        Objects scattered in the room (seed 000's wandering room has 40).
    max_steps : int, default 100
        Steps per episode; the episode is truncated after them.
    room_half_m : float, default 5.0
        Half the side of the square room (m), at least 1.5.
    render_mode : {"rgb_array"} or None
        ``render()`` returns the last range image as an RGB array (near bright, misses black).

    Raises
    ------
    afford.InvalidParameterError
        An option out of range, naming it and its value.

    Examples
    --------
    >>> import gymnasium, afford.envs
    >>> env = gymnasium.make("afford/Traversability-v0", max_steps=5)
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape
    (35100,)
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 0.5}  # one action every 2 s

    def __init__(
        self,
        *,
        observation: str = "features",
        n_objects: int = 40,
        max_steps: int = 100,
        room_half_m: float = 5.0,
        render_mode: str | None = None,
    ) -> None:
        self.observation, self.n_objects, self.max_steps, self.room_half_m = _options(
            observation, n_objects, max_steps, room_half_m
        )
        self.render_mode = check_render_mode(render_mode, self.metadata)
        self.scanner = Scanner()
        self.action_space = spaces.Discrete(len(ACTIONS))  # type: ignore[assignment]
        self.observation_space = _observation_space(self.observation, self.scanner)  # type: ignore[assignment]
        self.world: TraversabilityWorld | None = None
        self._steps = 0
        self._ranges: NDArray[np.float32] | None = None

    def _observe(self) -> NDArray[np.float32]:
        assert self.world is not None
        image = self.world.scan()
        self._ranges = image.ranges
        return image.ranges if self.observation == "ranges" else traversability(image)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Draws a new room from the environment's generator (reseeded by ``seed``).

        ``info["room_seed"]`` names the room: ``afford.experiments.wander.room_objects(n_objects,
        room_seed, room_half_m=room_half_m)`` gives its objects.
        """
        super().reset(seed=seed)
        self.world, room_seed = _room(self.np_random, self.n_objects, self.room_half_m)
        self._steps = 0
        return self._observe(), {"room_seed": room_seed, "robot_pose": self.world.robot_pose}

    def step(self, action: Any) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        """Executes ``ACTIONS[action]`` for its 2 s of physics and observes the result."""
        if self.world is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        if not self.action_space.contains(action):
            raise InvalidParameterError(f"invalid action = {action!r}: must be an integer in [0, {len(ACTIONS)})")
        outcome = self.world.step_action(ACTIONS[int(action)])
        self._steps += 1
        return self._observe(), float(outcome.success), False, self._steps >= self.max_steps, _info(outcome)

    def render(self) -> NDArray[np.uint8] | None:
        """The last range image as RGB, in ``render_mode="rgb_array"``; None otherwise."""
        if self.render_mode != "rgb_array" or self._ranges is None:
            return None
        return _render(self._ranges, float(self.scanner.max_range_m))


class TraversabilityVectorEnv(VectorEnv[NDArray[np.float32], NDArray[np.int64], NDArray[Any]]):
    """``num_envs`` :class:`TraversabilityEnv` rooms stepped by one Rust call per step.

    Each step executes every sub-environment's action, scans its room and computes its
    observation in parallel over the rayon pool (``threads``: all cores by default) with the
    GIL released. Sub-environment ``i`` reset with seed ``s + i`` gives exactly what a
    :class:`TraversabilityEnv` reset with ``s + i`` gives, step for step, whatever ``threads``.
    Finished sub-environments reset on the next step (Gymnasium's ``NEXT_STEP`` autoreset: that
    step ignores their action and returns the new room's first observation with reward 0).

    Parameters
    ----------
    num_envs : int
        Sub-environments, at least 1.
    threads : int, optional
        Threads of the batch call (default: all cores).

    Other parameters are those of :class:`TraversabilityEnv`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 0.5, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        *,
        observation: str = "features",
        n_objects: int = 40,
        max_steps: int = 100,
        room_half_m: float = 5.0,
        render_mode: str | None = None,
        threads: int | None = None,
    ) -> None:
        self.num_envs = _validate.integer("num_envs", num_envs, minimum=1)
        self.observation, self.n_objects, self.max_steps, self.room_half_m = _options(
            observation, n_objects, max_steps, room_half_m
        )
        self.render_mode = check_render_mode(render_mode, self.metadata)
        self.threads = _validate.threads(threads)
        self.scanner = Scanner()
        self.single_action_space = spaces.Discrete(len(ACTIONS))
        self.single_observation_space = _observation_space(self.observation, self.scanner)
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, len(ACTIONS)))
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self._rngs = [seeding.np_random()[0] for _ in range(self.num_envs)]
        self.worlds: list[TraversabilityWorld] = []
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)

    def _batch(self, actions: NDArray[np.int64]) -> tuple[NDArray[np.float32], list[dict[str, Any] | None]]:
        shape = self.single_observation_space.shape
        assert shape is not None
        out = np.empty((self.num_envs, *shape), dtype=np.float32)
        natives = _core.step_traversability_worlds(
            [w._native for w in self.worlds],
            [int(a) for a in actions],
            self.scanner._native,
            out.reshape(self.num_envs, -1),
            observation=self.observation,
            threads=self.threads,
        )
        return out, natives

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """New rooms for every sub-environment; ``seed`` an int ``s`` seeds them ``s, s + 1, ...``."""
        if isinstance(seed, int) and not isinstance(seed, bool):
            seeds: list[int | None] = [seed + i for i in range(self.num_envs)]
        elif seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, list):
            seeds = list(seed)
        else:
            raise InvalidParameterError(f"invalid seed = {seed!r}: must be an int, a list of {self.num_envs} seeds or None")
        if len(seeds) != self.num_envs:
            raise InvalidParameterError(f"invalid seed = {seed!r}: must be an int or {self.num_envs} seeds")
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i] = seeding.np_random(_validate.integer(f"seed[{i}]", s))[0]
        rooms = [_room(rng, self.n_objects, self.room_half_m) for rng in self._rngs]
        self.worlds = [world for world, _ in rooms]
        self._steps[:] = 0
        self._needs_reset[:] = False
        obs, _ = self._batch(np.full(self.num_envs, -1, dtype=np.int64))
        return obs, {"room_seed": np.array([seed for _, seed in rooms], dtype=np.int64)}

    def step(
        self, actions: Any
    ) -> tuple[NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]]:
        """Steps every sub-environment (resetting those that finished on the previous step)."""
        if not self.worlds:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        actions = np.asarray(actions)
        if actions.shape != (self.num_envs,) or not self.action_space.contains(actions.astype(np.int64)):
            raise InvalidParameterError(
                f"invalid actions = {actions!r}: must be {self.num_envs} integers in [0, {len(ACTIONS)})"
            )
        actions = actions.astype(np.int64)
        reset = self._needs_reset.copy()
        room_seeds = np.zeros(self.num_envs, dtype=np.int64)
        for i in np.flatnonzero(reset):
            self.worlds[i], room_seeds[i] = _room(self._rngs[i], self.n_objects, self.room_half_m)
            self._steps[i] = 0
            actions[i] = -1  # a reset step: no action
        obs, natives = self._batch(actions)
        acted = actions >= 0
        self._steps[acted] += 1
        rewards = np.array([float(n["success"]) if n is not None else 0.0 for n in natives])
        truncations = acted & (self._steps >= self.max_steps)
        self._needs_reset = truncations.copy()
        infos = {
            "success": np.array([bool(n["success"]) if n is not None else False for n in natives]),
            "_success": acted,
            "displacement_m": np.array([float(n["displacement_m"]) if n is not None else 0.0 for n in natives]),
            "_displacement_m": acted,
            "room_seed": room_seeds,
            "_room_seed": reset,
        }
        return obs, rewards, np.zeros(self.num_envs, dtype=bool), truncations, infos

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        """Each sub-environment's current range image as RGB (a fresh scan), in ``rgb_array`` mode."""
        if self.render_mode != "rgb_array" or not self.worlds:
            return None
        max_range_m = float(self.scanner.max_range_m)
        return tuple(_render(w.scan().ranges, max_range_m) for w in self.worlds)


def __dir__() -> list[str]:
    return sorted(__all__)
