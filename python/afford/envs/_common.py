"""What every afford environment shares: the render-mode check, the seeds drawn for a new
world, and the Kinect frame as an observation."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from afford.exceptions import InvalidParameterError

#: A new world's seed is drawn from the environment's generator in [0, this).
SEED_BOUND = 2**63


def check_render_mode(render_mode: Any, metadata: dict[str, Any]) -> str | None:
    """``render_mode`` if it is None or one of ``metadata["render_modes"]``; else the error."""
    if render_mode not in (None, *metadata["render_modes"]):
        modes = " or ".join(repr(m) for m in metadata["render_modes"])
        raise InvalidParameterError(f"invalid render_mode = {render_mode!r}: must be {modes} or None")
    return render_mode  # type: ignore[no-any-return]


def draw_seed(rng: np.random.Generator) -> int:
    """The seed of the next world, from the environment's own generator."""
    return int(rng.integers(SEED_BOUND))


def rgbd_space(height: int, width: int) -> spaces.Box:
    """The space of :func:`rgbd_observation`: red, green, blue in [0, 1], then depth in [0, the
    Kinect's maximum depth] (m)."""
    from afford.rgbd import RGBD_DEFAULTS

    max_depth_m = np.float32(RGBD_DEFAULTS["kinect_effects"]["max_depth_m"])
    high = np.broadcast_to(np.array([1.0, 1.0, 1.0, max_depth_m], np.float32), (height, width, 4)).copy()
    return spaces.Box(np.zeros_like(high), high, (height, width, 4), np.float32)


def rgbd_observation(frame: Any) -> NDArray[np.float32]:
    """A Kinect frame as ``(H, W, 4)`` float32: colour / 255, then depth (m; 0 where the Kinect
    returned nothing)."""
    depth = np.where(frame.valid, np.nan_to_num(frame.depth, nan=0.0), 0.0)
    return np.concatenate([frame.rgb.astype(np.float32) / 255.0, depth[:, :, None]], axis=2).astype(np.float32)
