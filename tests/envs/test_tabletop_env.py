"""afford/Tabletop-v0 (issue 16): Gymnasium's checker, replays, the poi read from the frame,
the effect reward against the world driven directly, unreachable pixels and bad actions."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the 'rl' extra (gymnasium) is not installed")

import afford  # noqa: E402
import afford.envs  # noqa: E402
from afford.envs import TabletopEnv  # noqa: E402
from afford.envs.tabletop import EFFECT_MOVED_M  # noqa: E402
from afford.hypotheses import HeadCamera  # noqa: E402
from afford.sim import TABLETOP_ACTIONS, TabletopWorld  # noqa: E402

LEAN = TABLETOP_ACTIONS.index("lean_t")


def test_check_env_passes() -> None:
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("afford/Tabletop-v0", max_steps=2, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)


def _object_pixel(obs: np.ndarray, world: TabletopWorld, name: str) -> tuple[int, int]:
    """A pixel of the named object in the frame (found by the renderer's object index: test only)."""
    frame = HeadCamera().look(world, seed=0)
    index = world.object_names.index(name)
    rows, cols = np.nonzero((frame.object_index == index) & frame.valid)
    assert rows.size > 0, f"{name} not in view"
    k = rows.size // 2
    return int(rows[k]), int(cols[k])


def test_a_lean_on_the_cube_is_the_world_driven_directly() -> None:
    env = TabletopEnv(max_steps=3)
    obs, info = env.reset(seed=1)
    world = TabletopWorld(info["world_seed"])
    frame = HeadCamera().look(world, seed=0)
    np.testing.assert_array_equal(obs[:, :, :3], frame.rgb.astype(np.float32) / 255.0)
    row, col = _object_pixel(obs, world, "blue_cube")
    poi = frame.points_world()[row * frame.shape[1] + col].astype(np.float64)
    _, reward, terminated, truncated, info = env.step(np.array([LEAN, row, col]))
    outcome = world.act("lean_t", poi)
    assert info["executed"] and info["poi"] == pytest.approx(tuple(poi))
    assert reward == float((outcome.object_moved_m() > EFFECT_MOVED_M).any())
    assert not terminated and not truncated


def test_a_pixel_without_depth_executes_nothing() -> None:
    env = TabletopEnv()
    obs, _ = env.reset(seed=0)
    rows, cols = np.nonzero(obs[:, :, 3] == 0.0)
    if rows.size == 0:
        pytest.skip("every pixel of this frame has depth")
    _, reward, _, _, info = env.step(np.array([LEAN, rows[0], cols[0]]))
    assert info["executed"] is False and reward == 0.0


def test_same_seed_replays_bit_for_bit() -> None:
    def run() -> list[np.ndarray]:
        env = TabletopEnv(max_steps=3)
        obs, _ = env.reset(seed=4)
        out = [obs]
        for a in ([1, 120, 160], [LEAN, 130, 150]):
            out.append(env.step(np.array(a))[0])
        return out

    assert all(np.array_equal(x, y) for x, y in zip(run(), run()))


def test_bad_actions_name_the_parameter() -> None:
    env = TabletopEnv()
    env.reset(seed=0)
    with pytest.raises(afford.InvalidParameterError, match="action"):
        env.step(np.array([len(TABLETOP_ACTIONS), 0, 0]))
    with pytest.raises(afford.InvalidParameterError, match="action"):
        env.step(np.array([0, 240, 0]))
    with pytest.raises(afford.InvalidParameterError, match="max_steps"):
        TabletopEnv(max_steps=0)
