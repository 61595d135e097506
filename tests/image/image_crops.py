"""Crops for the scikit-image oracle tests of afford.image: random noise and structured scenes (flat colours,
steps, stripes, checkers, discs, ramps), of many sizes."""

from __future__ import annotations

import numpy as np


def structured_crops(seed: int = 0) -> list[np.ndarray]:
    """uint8 (H, W, 3) crops with flat regions, sharp and soft edges, ties and extremes."""
    rng = np.random.default_rng(seed)
    crops: list[np.ndarray] = []
    for h, w in [(1, 1), (2, 3), (3, 3), (5, 17), (31, 24), (64, 64), (100, 80)]:
        yy, xx = np.mgrid[0:h, 0:w]
        colours = rng.integers(0, 256, (4, 3), dtype=np.uint8)
        flat = np.broadcast_to(colours[0], (h, w, 3)).copy()
        step = np.where((xx >= w // 2)[..., None], colours[1], colours[2]).astype(np.uint8)
        stripes = np.where(((yy // 3) % 2 == 0)[..., None], colours[0], colours[3]).astype(np.uint8)
        checker = np.where((((yy // 4) + (xx // 4)) % 2 == 0)[..., None], colours[1], colours[3]).astype(np.uint8)
        disc = np.where(((yy - h / 2) ** 2 + (xx - w / 3) ** 2 < (min(h, w) / 3) ** 2)[..., None], colours[2], colours[0]).astype(np.uint8)
        ramp = np.stack([(xx * 255 // max(w - 1, 1)), (yy * 255 // max(h - 1, 1)), np.full_like(xx, 128)], axis=-1).astype(np.uint8)
        grey = np.repeat(rng.integers(0, 256, (h, w, 1), dtype=np.uint8), 3, axis=2)
        crops += [flat, step, stripes, checker, disc, ramp, grey]
    # Saturated extremes and channel ties (r == g > b, all equal, black, white).
    crops.append(np.array([[[255, 255, 0], [0, 0, 0], [255, 255, 255], [10, 10, 10], [0, 128, 128], [200, 0, 200]]], dtype=np.uint8))
    return crops


def random_crops(n: int, seed: int = 1, max_side: int = 70) -> list[np.ndarray]:
    """uint8 noise crops of random sizes, some smoothed so edges are not everywhere."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        h, w = rng.integers(1, max_side, 2)
        crop = rng.integers(0, 256, (h, w, 3)).astype(np.float64)
        if k % 2:
            # A box blur: correlated texture with weaker, rarer edges.
            kernel = np.ones(5) / 5
            crop = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), 0, crop)
            crop = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), 1, crop)
        out.append(np.clip(np.rint(crop), 0, 255).astype(np.uint8))
    return out
