"""afford/Outdoor-v0 (issue 16): Gymnasium's checker, seeding, the reward against the robot's
own localized progress, the goal, and bad commands."""

from __future__ import annotations

import math

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the 'rl' extra (gymnasium) is not installed")

import afford  # noqa: E402
import afford.envs  # noqa: E402
from afford.envs import OutdoorEnv  # noqa: E402
from afford.envs.outdoor import MAX_SPEED_M_S, MAX_YAW_RATE_RAD_S  # noqa: E402
from afford.sim import OutdoorWorld  # noqa: E402


def test_check_env_passes_for_both_observations() -> None:
    from gymnasium.utils.env_checker import check_env

    for observation in ("state", "camera"):
        env = gymnasium.make("afford/Outdoor-v0", observation=observation, max_steps=3, render_mode="rgb_array")
        check_env(env.unwrapped, skip_render_check=False)


def test_reward_is_the_localized_progress_of_the_world_driven_directly() -> None:
    env = OutdoorEnv(max_steps=4)
    obs, info = env.reset(seed=2)
    world = OutdoorWorld("tall_grass", info["world_seed"])
    gx, gy = world.goal
    x, y, yaw = world.start
    distance = math.hypot(gx - x, gy - y)
    assert info["distance_to_goal_m"] == pytest.approx(distance)
    assert obs[0] == pytest.approx(math.cos(yaw) * (gx - x) + math.sin(yaw) * (gy - y), abs=1e-5)
    total = 0.0
    for command in ([0.25, 0.0], [0.25, 0.15], [0.0, -0.25]):  # normalised: 0.5 m/s, 0.3 rad/s, ...
        action = np.array(command, np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        report = world.step(float(action[0]) * MAX_SPEED_M_S, float(action[1]) * MAX_YAW_RATE_RAD_S, 0.5)
        x, y, _ = report.localized_pose
        new_distance = math.hypot(gx - x, gy - y)
        assert reward == pytest.approx(distance - new_distance, abs=1e-9)
        assert obs[2] == pytest.approx(report.wheel_odometry_m, abs=1e-6)
        assert not terminated and not truncated
        total += float(reward)
        distance = new_distance
    assert total > 0.0  # driving forward from the start makes progress toward the goal


def test_same_seed_replays_bit_for_bit() -> None:
    def run(seed: int) -> list[np.ndarray]:
        env = OutdoorEnv(max_steps=5)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(3):
            out.append(env.step(np.array([0.5, 0.1], np.float32))[0])
        return out

    a, b, c = run(7), run(7), run(8)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))


def test_truncation_and_goal_termination() -> None:
    env = OutdoorEnv(max_steps=2)
    env.reset(seed=0)
    assert env.step(np.zeros(2, np.float32))[3] is False
    assert env.step(np.zeros(2, np.float32))[3] is True
    # A tolerance wider than the field: the first step reaches the goal and ends the episode.
    env = OutdoorEnv(goal_tolerance_m=100.0, goal_reward=5.0)
    env.reset(seed=0)
    _, reward, terminated, truncated, _ = env.step(np.zeros(2, np.float32))
    assert terminated and not truncated and reward == pytest.approx(5.0, abs=0.5)


def test_bad_options_and_commands_name_the_parameter() -> None:
    with pytest.raises(afford.InvalidParameterError, match="scenario"):
        OutdoorEnv(scenario="moon")
    with pytest.raises(afford.InvalidParameterError, match="step_s"):
        OutdoorEnv(step_s=0.0)
    env = OutdoorEnv()
    env.reset(seed=0)
    with pytest.raises(afford.InvalidParameterError, match="action"):
        env.step(np.array([1.5, 0.0], np.float32))
    with pytest.raises(afford.InvalidParameterError, match="action"):
        env.step(np.array([np.nan, 0.0], np.float32))
