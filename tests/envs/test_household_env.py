"""afford/Household-v0 (issue 16): Gymnasium's checker, replays, the commands reaching the
world as the world driven directly sees them, the grasp judged by physics, and bad actions."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the 'rl' extra (gymnasium) is not installed")

import afford  # noqa: E402
import afford.envs  # noqa: E402
from afford import _core  # noqa: E402
from afford.envs import HouseholdEnv  # noqa: E402
from afford.envs.household import GRASP_SETTLE_STEPS  # noqa: E402
from afford.sim import HouseholdWorld  # noqa: E402

LIMITS = dict(_core.HOUSEHOLD_CALIBRATION)


def test_check_env_passes() -> None:
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("afford/Household-v0", location="table", target="soda_can", max_steps=3, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)


def test_commands_are_the_world_driven_directly() -> None:
    env = HouseholdEnv(location="table", target="soda_can")
    obs, info = env.reset(seed=3)
    world = HouseholdWorld(seed=info["world_seed"], location="table", target="soda_can")
    for action in ([0.4, 0.0, 0.2, -1.0], [0.0, -0.5, 0.0, -1.0]):
        obs, reward, terminated, truncated, _ = env.step(np.array(action, np.float32))
        a = np.array(action, np.float32).astype(np.float64)
        sensed = world.step(a[0] * LIMITS["max_forward_m_s"], a[1] * LIMITS["max_turn_rad_s"], a[2] * LIMITS["max_hip_rad_s"], "open")
        assert obs["sensors"][:2] == pytest.approx(sensed.odometry[:2], abs=1e-6)
        assert obs["sensors"][3] == pytest.approx(sensed.hip_rad, abs=1e-6)
        assert reward == 0.0 and not terminated and not truncated
    assert obs["sensors"][0] > 0.0  # it drove forward


def test_closing_on_nothing_ends_the_episode_unrewarded() -> None:
    env = HouseholdEnv(location="floor", target="tea_box")
    env.reset(seed=0)
    # Back off first so the fingers close on air.
    for _ in range(5):
        env.step(np.array([-1.0, 0.0, 0.0, -1.0], np.float32))
    for step in range(GRASP_SETTLE_STEPS):
        _, reward, terminated, _, info = env.step(np.array([0.0, 0.0, 0.0, 1.0], np.float32))
        assert terminated is (step == GRASP_SETTLE_STEPS - 1)
    assert reward == 0.0 and info["held"] is None


def test_same_seed_replays_bit_for_bit() -> None:
    def run() -> list[np.ndarray]:
        env = HouseholdEnv(max_steps=5)
        obs, _ = env.reset(seed=9)
        out = [obs["rgbd"], obs["sensors"]]
        for _ in range(2):
            obs = env.step(np.array([0.3, 0.2, 0.1, -1.0], np.float32))[0]
            out += [obs["rgbd"], obs["sensors"]]
        return out

    assert all(np.array_equal(x, y) for x, y in zip(run(), run()))


def test_bad_options_and_actions_name_the_parameter() -> None:
    with pytest.raises(afford.InvalidParameterError, match="location"):
        HouseholdEnv(location="garage")
    with pytest.raises(afford.InvalidParameterError, match="target"):
        HouseholdEnv(target="piano")
    env = HouseholdEnv(location="table", target="mug")
    env.reset(seed=0)
    with pytest.raises(afford.InvalidParameterError, match="action"):
        env.step(np.array([2.0, 0.0, 0.0, 0.0], np.float32))
