"""Fakes of afford.sim.OutdoorWorld and afford.camera for the seed-003 navigation tests.

FakeWorld is a kinematic unicycle on a 10 cm class grid: 0 ground, 1 tall grass (passable,
slows the robot to 70 % with the wheels slipping, looks 0.6 m tall), 2 dense grass (stops the
robot, drive saturated, no bumper), 3 log (stops the robot, bumper). FakeCamera renders a fan
of range points in front of the robot, and fake_patch_features gives each 12 x 12 patch a
13-D feature from the class mixture of its pixels (a stand-in for appearance).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

CELL_M = 0.1
HEIGHT_M = np.array([0.0, 0.6, 0.6, 0.4], dtype=np.float32)
SPEED_FACTOR = np.array([1.0, 0.7, 0.0, 0.0])
PROTOTYPES = np.array(
    [
        [1, 0, 0, 0, 0] + [0.8, 0.2, 0, 0, 0, 0, 0, 0],
        [0, 0, 0.2, 0.3, 0.5] + [0, 0, 0.1, 0.5, 0.4, 0, 0, 0],
        [0, 0, 0.2, 0.3, 0.5] + [0, 0, 0, 0, 0.1, 0.5, 0.4, 0],
        [0, 0.2, 0.5, 0.3, 0] + [0, 0, 0, 0, 0, 0, 0.2, 0.8],
    ],
    dtype=np.float64,
)


class FakeWorld:
    def __init__(self, classes: np.ndarray, start: tuple[float, float, float], goal: tuple[float, float], *,
                 origin_m: tuple[float, float] = (0.0, 0.0), gps_noise_m: float = 0.02, seed: int = 0) -> None:
        self.classes = np.asarray(classes, dtype=np.uint8)
        self.origin_m = origin_m
        self.start = start
        self.goal = goal
        self.gps_noise_m = gps_noise_m
        self.seed = seed
        self.reset()

    def reset(self) -> None:
        self._pose = np.array(self.start, dtype=np.float64)
        self._t = 0.0
        self._rng = np.random.default_rng(self.seed)

    def class_at(self, xy: np.ndarray) -> np.ndarray:
        ix = np.floor((xy[..., 0] - self.origin_m[0]) / CELL_M).astype(int)
        iy = np.floor((xy[..., 1] - self.origin_m[1]) / CELL_M).astype(int)
        inside = (ix >= 0) & (ix < self.classes.shape[1]) & (iy >= 0) & (iy < self.classes.shape[0])
        out = np.full(ix.shape, 3, dtype=np.uint8)  # the edge of the world is a wall
        out[inside] = self.classes[iy[inside], ix[inside]]
        return out

    def _outline(self, pose: np.ndarray) -> np.ndarray:
        a, c = np.meshgrid(np.linspace(-0.45, 0.45, 10), np.linspace(-0.35, 0.35, 8), indexing="ij")
        cy, sy = math.cos(pose[2]), math.sin(pose[2])
        return np.stack([pose[0] + cy * a - sy * c, pose[1] + sy * a + cy * c], axis=-1)

    @property
    def pose(self) -> tuple[float, ...]:
        x, y, yaw = self._pose
        return (x, y, 0.0, yaw, 0.0, 0.0)

    def step(self, v_m_s: float, omega_rad_s: float, duration_s: float) -> dict[str, Any]:
        dt, n = 0.05, max(1, int(round(duration_s / 0.05)))
        odometry = 0.0
        saturated = 0
        bumper = False
        start = self._pose.copy()
        for _ in range(n):
            here = self.class_at(self._pose[None, :2])[0]
            new = self._pose.copy()
            new[2] += omega_rad_s * dt
            step = v_m_s * SPEED_FACTOR[here] * dt if SPEED_FACTOR[here] > 0 else v_m_s * dt
            new[0] += step * math.cos(new[2])
            new[1] += step * math.sin(new[2])
            odometry += abs(v_m_s) * dt
            hit = self.class_at(self._outline(new))
            if np.any(SPEED_FACTOR[hit] == 0):
                saturated += 1
                bumper = bumper or bool(np.any(hit == 3))
            else:
                self._pose = new
        self._t += n * dt
        noise = self._rng.normal(0.0, [self.gps_noise_m, self.gps_noise_m, 0.01])
        x, y, yaw = self._pose
        return {
            "sim_time_s": self._t,
            "pose": (x, y, 0.0, yaw, 0.0, 0.0),
            "localized_pose": tuple(self._pose + noise),
            "wheel_odometry_m": odometry,
            "true_progress_m": float(np.hypot(*(self._pose[:2] - start[:2]))),
            "bumper": bumper,
            "drive_saturation": saturated / n,
        }

    def terrain_arrays(self) -> dict[str, Any]:
        ny, nx = self.classes.shape
        return {
            "origin_m": np.array(self.origin_m),
            "cell_m": CELL_M,
            "heights_m": np.zeros((ny + 1, nx + 1), dtype=np.float32),
            "surface": np.minimum(self.classes, 2),
            "obstacles": [],
            "texture_seed": 0,
            "fake_world": self,  # lets a terrain factory hand the fake camera its world
        }


class FakeCamera:
    """A fan of rays: rows from 6.5 m (top) to 0.8 m (bottom), columns over +-0.6 rad."""

    def __init__(self, world: FakeWorld | None = None, width: int = 192, height: int = 96, seed: int = 0) -> None:
        self.world = world
        self.width, self.height = width, height
        self.rng = np.random.default_rng(seed)
        self.distance = np.linspace(6.5, 0.8, height)[:, None] * np.ones((1, width))
        self.angle = np.ones((height, 1)) * np.linspace(0.6, -0.6, width)[None, :]

    def render(self, terrain: Any, robot_pose6: Any, frame_index: int) -> dict[str, Any]:
        world = self.world if self.world is not None else terrain
        x, y, _, yaw = (float(v) for v in np.asarray(robot_pose6)[:4])
        px = x + self.distance * np.cos(yaw + self.angle)
        py = y + self.distance * np.sin(yaw + self.angle)
        xy = np.stack([px, py], axis=-1)
        ix = np.floor((px - world.origin_m[0]) / CELL_M)
        iy = np.floor((py - world.origin_m[1]) / CELL_M)
        valid = (ix >= 0) & (ix < world.classes.shape[1]) & (iy >= 0) & (iy < world.classes.shape[0])
        cls = world.class_at(xy)
        height = np.where(valid, HEIGHT_M[cls], 0.0).astype(np.float32)
        points = np.concatenate([xy, height[..., None]], axis=-1).astype(np.float32)
        return {
            "points_m": points,
            "valid": valid,
            "range_m": self.distance.astype(np.float32),
            "grey": self.rng.random((self.height, self.width)).astype(np.float32),
            "height_above_ground_m": height,
            "truth_class": np.where(valid, cls, 5).astype(np.uint8),
        }


def fake_patch_features(frame: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per 12 x 12 patch with > 50 % valid pixels: the mean class prototype of its pixels (the
    fake's stand-in for appearance) plus a little noise, its mean point, its index."""
    valid = frame["valid"]
    cls = frame["truth_class"]
    points = frame["points_m"]
    h, w = valid.shape
    rows, cols = h // 12, w // 12
    rng = np.random.default_rng(int(points[0, 0, 0] * 1000) % 2**31)
    feats, centres, index = [], [], []
    for r in range(rows):
        for c in range(cols):
            v = valid[r * 12 : (r + 1) * 12, c * 12 : (c + 1) * 12]
            if v.mean() <= 0.5:
                continue
            k = cls[r * 12 : (r + 1) * 12, c * 12 : (c + 1) * 12][v]
            f = PROTOTYPES[k].mean(axis=0) + rng.normal(0, 0.005, 13).clip(0)
            f[:5] /= f[:5].sum()
            f[5:] /= f[5:].sum()
            feats.append(f)
            centres.append(points[r * 12 : (r + 1) * 12, c * 12 : (c + 1) * 12, :2][v].mean(axis=0))
            index.append(r * cols + c)
    return (np.asarray(feats, dtype=np.float32).reshape(-1, 13), np.asarray(centres).reshape(-1, 2), np.asarray(index, dtype=np.int64))


def grass_ring_world(seed: int = 0) -> FakeWorld:
    """14 m x 10 m; the goal (10, 0) is enclosed by a ring of tall grass (1.5 to 3 m round it)."""
    nx, ny = 140, 100
    xs = (np.arange(nx) + 0.5) * CELL_M
    ys = (np.arange(ny) + 0.5) * CELL_M - 5.0
    d = np.hypot(xs[None, :] - 10.0, ys[:, None])
    classes = np.where((d >= 1.5) & (d <= 3.0), 1, 0).astype(np.uint8)
    return FakeWorld(classes, start=(1.0, 0.0, 0.0), goal=(10.0, 0.0), origin_m=(0.0, -5.0), seed=seed)


def fake_world(scenario: str, seed: int) -> FakeWorld:
    """The experiment driver's world factory: tall_grass -> the grass ring, obstacles -> the log."""
    return grass_ring_world(seed) if scenario == "tall_grass" else log_world(seed)


def log_world(seed: int = 0) -> FakeWorld:
    """12 m x 8 m; a log across the way (x = 5.0 to 5.5 m, y from -1.5 to 1.5 m), free round its ends."""
    nx, ny = 120, 80
    classes = np.zeros((ny, nx), dtype=np.uint8)
    classes[25:55, 50:55] = 3
    return FakeWorld(classes, start=(1.0, 0.0, 0.0), goal=(9.0, 0.0), origin_m=(0.0, -4.0), seed=seed)
