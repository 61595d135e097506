"""Shared fixtures: the standard scene and scanners."""

from __future__ import annotations

import math

import numpy as np
import pytest

import afford


@pytest.fixture(scope="session")
def standard_scene() -> afford.Scene:
    return afford.Scene.standard()


@pytest.fixture(scope="session")
def scanner() -> afford.Scanner:
    return afford.Scanner()


@pytest.fixture(scope="session")
def small_scanner() -> afford.Scanner:
    return afford.Scanner(width=120, height=120)


@pytest.fixture(scope="session")
def standard_image(scanner: afford.Scanner, standard_scene: afford.Scene) -> afford.RangeImage:
    return scanner.scan(standard_scene, (0.0, 0.0, 0.0))


def random_scene(seed: int, n: int = 8) -> afford.Scene:
    """A random scene of non-overlapping primitives ahead of the origin (one per grid slot)."""
    rng = np.random.default_rng(seed)
    slots = [(x, y) for x in np.arange(0.8, 4.0, 0.8) for y in np.arange(-2.0, 2.01, 0.8)]
    chosen = rng.choice(len(slots), size=n, replace=False)
    objects: list[afford.SceneObject] = []
    for k in chosen:
        x, y = slots[k]
        x, y = float(x + rng.uniform(-0.05, 0.05)), float(y + rng.uniform(-0.05, 0.05))
        kind = rng.integers(4)
        yaw = float(rng.uniform(-math.pi, math.pi))
        if kind == 0:
            objects.append(afford.Box(size=tuple(rng.uniform(0.1, 0.4, 3)), x=x, y=y, yaw=yaw))
        elif kind == 1:
            objects.append(afford.Sphere(radius=float(rng.uniform(0.05, 0.3)), x=x, y=y))
        else:
            lying = bool(kind == 3)
            objects.append(
                afford.Cylinder(
                    radius=float(rng.uniform(0.05, 0.15)),
                    length=float(rng.uniform(0.2, 0.55)),
                    x=x,
                    y=y,
                    yaw=yaw,
                    lying=lying,
                )
            )
    return afford.Scene(objects=objects)
