"""afford/Traversability-v0 and its vectorised form (issue 16): Gymnasium's checker, seeding,
replays, the vectorised env against single envs, and the rooms against the world driven
directly."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the 'rl' extra (gymnasium) is not installed")

import afford  # noqa: E402
import afford.envs  # noqa: E402
from afford.envs import TraversabilityEnv, TraversabilityVectorEnv  # noqa: E402
from afford.experiments.wander import room_objects  # noqa: E402
from afford.features import traversability  # noqa: E402
from afford.sim import ACTIONS, TraversabilityWorld  # noqa: E402

# A few objects and steps keep every test to seconds; the physics and scans are the real ones.
SMALL = {"n_objects": 6, "max_steps": 3}


def rollout(env: gymnasium.Env, seed: int, actions: list[int]) -> tuple[list[np.ndarray], list[float], list[bool]]:
    obs, _ = env.reset(seed=seed)
    observations, rewards, truncations = [obs], [], []
    for a in actions:
        obs, reward, terminated, truncated, _info = env.step(a)
        assert terminated is False
        observations.append(obs)
        rewards.append(float(reward))
        truncations.append(bool(truncated))
        if truncated:
            obs, _ = env.reset()
            observations.append(obs)
    return observations, rewards, truncations


def test_check_env_passes_for_both_observations() -> None:
    from gymnasium.utils.env_checker import check_env

    for observation in ("features", "ranges"):
        env = gymnasium.make("afford/Traversability-v0", observation=observation, render_mode="rgb_array", **SMALL)
        check_env(env.unwrapped, skip_render_check=False)


def test_make_finds_the_registered_ids() -> None:
    env = gymnasium.make("afford/Traversability-v0", **SMALL)
    assert isinstance(env.unwrapped, TraversabilityEnv)
    vec = gymnasium.make_vec("afford/Traversability-v0", num_envs=2, vectorization_mode="vector_entry_point", **SMALL)
    assert isinstance(vec, TraversabilityVectorEnv) and vec.num_envs == 2


def test_the_room_and_rewards_are_the_world_driven_directly() -> None:
    env = TraversabilityEnv(**SMALL)
    obs, info = env.reset(seed=11)
    objects, _ = room_objects(SMALL["n_objects"], info["room_seed"])
    world = TraversabilityWorld(objects)
    np.testing.assert_array_equal(obs, traversability(world.scan()))
    for a in (0, 6, 3):
        obs, reward, _, _, info = env.step(a)
        outcome = world.step_action(ACTIONS[a])
        assert reward == float(outcome.success) and info["success"] is outcome.success
        assert info["displacement_m"] == outcome.displacement_m
        np.testing.assert_array_equal(obs, traversability(world.scan()))


def test_same_seed_replays_bit_for_bit_and_another_seed_differs() -> None:
    actions = [0, 1, 6, 2, 5]
    a = rollout(TraversabilityEnv(**SMALL), 3, actions)
    b = rollout(TraversabilityEnv(**SMALL), 3, actions)
    assert a[1] == b[1] and a[2] == b[2] == [False, False, True, False, False]
    assert all(np.array_equal(x, y) for x, y in zip(a[0], b[0]))
    c = rollout(TraversabilityEnv(**SMALL), 4, actions)
    assert not np.array_equal(a[0][0], c[0][0])


@pytest.mark.parametrize("threads", [1, 2])
def test_vector_env_equals_single_envs_through_an_autoreset(threads: int) -> None:
    n, seed = 2, 20
    rng = np.random.default_rng(0)
    actions = rng.integers(len(ACTIONS), size=(5, n))
    vec = TraversabilityVectorEnv(n, threads=threads, **SMALL)
    singles = [TraversabilityEnv(**SMALL) for _ in range(n)]
    vobs, vinfo = vec.reset(seed=seed)
    for i, env in enumerate(singles):
        obs, info = env.reset(seed=seed + i)
        np.testing.assert_array_equal(vobs[i], obs)
        assert vinfo["room_seed"][i] == info["room_seed"]
    pending = [False] * n
    for row in actions:
        vobs, rewards, terminations, truncations, _ = vec.step(row)
        assert not terminations.any()
        for i, env in enumerate(singles):
            if pending[i]:  # NEXT_STEP autoreset: this step is the reset, its action ignored
                obs, _ = env.reset()
                reward, truncated = 0.0, False
            else:
                obs, reward, _, truncated, _ = env.step(int(row[i]))
            np.testing.assert_array_equal(vobs[i], obs)
            assert rewards[i] == reward and truncations[i] == truncated
            pending[i] = truncated


def test_render_is_the_range_image_as_rgb() -> None:
    env = TraversabilityEnv(observation="ranges", render_mode="rgb_array", **SMALL)
    ranges, _ = env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (*ranges.shape, 3) and frame.dtype == np.uint8
    near = ranges < 2.0  # the ground ahead of the robot at least
    assert near.any() and (frame[near, 0] > frame[~near, 0].max(initial=0) - 1).all()


def test_bad_options_and_actions_name_the_parameter() -> None:
    with pytest.raises(afford.InvalidParameterError, match="observation"):
        TraversabilityEnv(observation="pixels")
    with pytest.raises(afford.InvalidParameterError, match="max_steps"):
        TraversabilityEnv(max_steps=0)
    with pytest.raises(afford.InvalidParameterError, match="num_envs"):
        TraversabilityVectorEnv(0)
    env = TraversabilityEnv(**SMALL)
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(afford.InvalidParameterError, match="action = 7"):
        env.step(7)
    vec = TraversabilityVectorEnv(2, **SMALL)
    vec.reset(seed=0)
    with pytest.raises(afford.InvalidParameterError, match="actions"):
        vec.step([0, 9])
