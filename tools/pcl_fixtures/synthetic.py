"""A synthetic tabletop frame made with numpy alone (no afford needed): the first PCL fixture cases.

A pinhole camera with the Kinect's intrinsics (seed 002 eq. 3.3) scaled down casts one ray per
pixel into analytic shapes: a floor, a table (top + four legs), boxes (yawed) and upright
cylinders with caps. Depth gets Kinect-like axial noise growing with z squared (Nguyen, Izadi &
Lovell 2012: sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 m), a few pixels drop out (NaN rows), rays that
miss every shape are NaN too, as a Kinect reports holes. Points are returned in the camera's
OpenCV frame (x right, y down, z forward), so PCL's default viewpoint (0, 0, 0) is the sensor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Kinect intrinsics of seed 002 eq. 3.3 (640 x 480).
KINECT_FX, KINECT_FY, KINECT_CX, KINECT_CY = 521.1204, 520.5478, 313.4031, 256.1400

FLOOR, TABLE = 0, 1  # part ids; objects on the table are 2, 3, ...


@dataclass(frozen=True)
class Box:
    """An axis-aligned box in its own frame: centre (x, y, z) in the world, size, yaw about z."""

    centre: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw_rad: float
    part: int
    rgb: tuple[int, int, int]


@dataclass(frozen=True)
class Cylinder:
    """An upright closed cylinder: base centre (x, y, z), radius, height."""

    base: tuple[float, float, float]
    radius_m: float
    height_m: float
    part: int
    rgb: tuple[int, int, int]


def tabletop_shapes() -> list[Box | Cylinder]:
    """Floor, a table (0.75 m top, legs) and four objects on it: two boxes, two cylinders."""
    top_z = 0.75
    shapes: list[Box | Cylinder] = [
        Box((1.5, 0.0, -0.005), (4.0, 4.0, 0.01), 0.0, FLOOR, (120, 120, 110)),
        Box((1.1, 0.0, top_z - 0.015), (0.8, 1.2, 0.03), 0.0, TABLE, (150, 100, 60)),
    ]
    for lx in (0.75, 1.45):
        for ly in (-0.55, 0.55):
            shapes.append(Box((lx, ly, (top_z - 0.03) / 2), (0.05, 0.05, top_z - 0.03), 0.0, TABLE, (90, 60, 40)))
    shapes += [
        Box((1.05, -0.28, top_z + 0.125), (0.18, 0.12, 0.25), 0.35, 2, (200, 40, 40)),
        Box((1.25, 0.22, top_z + 0.04), (0.12, 0.30, 0.08), -0.5, 3, (40, 80, 200)),
        Cylinder((0.92, 0.12, top_z), 0.04, 0.12, 4, (230, 220, 60)),
        Cylinder((1.3, -0.05, top_z), 0.035, 0.21, 5, (40, 170, 70)),
    ]
    return shapes


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """World-from-camera rotation (columns: camera x right, y down, z forward) looking at target."""
    z = target - eye
    z = z / np.linalg.norm(z)
    x = np.cross(z, np.array([0.0, 0.0, 1.0]))
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=1)


def _hit_box(o: np.ndarray, d: np.ndarray, box: Box) -> np.ndarray:
    c, s = np.cos(box.yaw_rad), np.sin(box.yaw_rad)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # world-from-box
    ol = (o - np.asarray(box.centre)) @ rot
    dl = d @ rot
    half = np.asarray(box.size) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - ol) / dl
        t2 = (half - ol) / dl
    tmin = np.nanmax(np.minimum(t1, t2), axis=1)
    tmax = np.nanmin(np.maximum(t1, t2), axis=1)
    hit = (tmax >= tmin) & (tmin > 1e-6)
    return np.where(hit, tmin, np.inf)


def _hit_cylinder(o: np.ndarray, d: np.ndarray, cyl: Cylinder) -> np.ndarray:
    base = np.asarray(cyl.base)
    ox, oy = o[0] - base[0], o[1] - base[1]
    a = d[:, 0] ** 2 + d[:, 1] ** 2
    b = 2 * (ox * d[:, 0] + oy * d[:, 1])
    cc = ox**2 + oy**2 - cyl.radius_m**2
    disc = b * b - 4 * a * cc
    t = np.full(len(d), np.inf)
    ok = disc >= 0
    with np.errstate(invalid="ignore", divide="ignore"):
        t_side = (-b - np.sqrt(np.where(ok, disc, 0.0))) / (2 * a)
    z_side = o[2] + t_side * d[:, 2]
    side = ok & (t_side > 1e-6) & (z_side >= base[2]) & (z_side <= base[2] + cyl.height_m)
    t = np.where(side, t_side, t)
    top = base[2] + cyl.height_m
    with np.errstate(divide="ignore", invalid="ignore"):
        t_cap = (top - o[2]) / d[:, 2]
    px, py = ox + t_cap * d[:, 0], oy + t_cap * d[:, 1]
    cap = (t_cap > 1e-6) & (px**2 + py**2 <= cyl.radius_m**2)
    return np.where(cap & (t_cap < t), t_cap, t)


def render(
    width: int,
    height: int,
    eye: tuple[float, float, float],
    target: tuple[float, float, float],
    *,
    seed: int,
    dropout: float = 0.01,
    max_range_m: float = 3.5,
) -> tuple[np.ndarray, np.ndarray]:
    """One frame: (width * height, 6) float32 rows x, y, z, r, g, b (camera frame) and the part id
    of each row (-1 for NaN rows). Intrinsics are the Kinect's scaled to ``width``."""
    rng = np.random.default_rng(seed)
    scale = width / 640.0
    fx, fy, cx, cy = KINECT_FX * scale, KINECT_FY * scale, KINECT_CX * scale, KINECT_CY * scale
    u, v = np.meshgrid(np.arange(width), np.arange(height))
    rays_cam = np.stack([(u.ravel() - cx) / fx, (v.ravel() - cy) / fy, np.ones(u.size)], axis=1)
    eye_w = np.asarray(eye, dtype=float)
    rot = look_at(eye_w, np.asarray(target, dtype=float))
    d = rays_cam @ rot.T
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    shapes = tabletop_shapes()
    best = np.full(len(d), np.inf)
    part = np.full(len(d), -1)
    colour = np.zeros((len(d), 3))
    for shape in shapes:
        t = _hit_box(eye_w, d, shape) if isinstance(shape, Box) else _hit_cylinder(eye_w, d, shape)
        closer = t < best
        best = np.where(closer, t, best)
        part = np.where(closer, shape.part, part)
        colour[closer] = shape.rgb
    # Depth along the optical axis (what a Kinect reports), then noise along it.
    z = best * (d @ rot[:, 2])
    ok = np.isfinite(z) & (z >= 0.45) & (z <= max_range_m) & (rng.random(len(z)) >= dropout)
    sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2
    z_noisy = z + rng.normal(size=len(z)) * np.where(ok, sigma, 0.0)
    pts = rays_cam * z_noisy[:, None]
    rgb = np.clip(np.round(colour + rng.normal(scale=6.0, size=colour.shape)), 0, 255)
    cloud = np.concatenate([pts, rgb], axis=1).astype(np.float32)
    cloud[~ok, :3] = np.nan
    cloud[~ok, 3:] = 0.0
    part = np.where(ok, part, -1)
    return cloud, part
