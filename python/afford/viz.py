"""Figures (matplotlib, Agg backend): range images, relevance grids, trajectories, sweeps."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from afford.scanner import RangeImage

__all__ = ["KIND_COLORS", "save_range_image_png", "save_relevance_grids_png", "save_trajectory_png"]

KIND_COLORS: dict[str, str] = {
    "box": "tab:red",
    "sphere": "tab:green",
    "upright_cylinder": "tab:purple",
    "lying_cylinder": "tab:orange",
    "wall": "dimgray",
}
"""Colour of each object kind in the figures."""


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_range_image_png(image: RangeImage, path: str | os.PathLike[str], *, title: str = "") -> None:
    """Writes the range image as grey levels, closer darker, far hits and misses white."""
    plt = _pyplot()
    ranges = image.ranges.astype(np.float64)
    # Grey scale from 0 to the 95th percentile of hit ranges, so the near objects keep their
    # contrast against the far ground; farther hits and misses are white, uncast pixels NaN.
    hits = ranges[image.hit]
    vmax = float(np.percentile(hits, 95)) if hits.size else image.max_range_m
    shown = np.where(image.hit, ranges, vmax)
    shown[~image.scanned] = np.nan
    fig, ax = plt.subplots(figsize=(7.2, 6.4), dpi=100)
    im = ax.imshow(shown, cmap="gray", vmin=0.0, vmax=vmax, interpolation="nearest")
    ax.set_xlabel("column (0 = far left)")
    ax.set_ylabel("row (0 = top)")
    if title:
        ax.set_title(title)
    fig.colorbar(im, ax=ax, label="range (m); farther and misses white")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def save_relevance_grids_png(grids: Mapping[str, ArrayLike], path: str | os.PathLike[str], *, title: str = "") -> None:
    """Figure 4 of seed 000: one 30 x 30 map per action, darker = more relevant features in the cell."""
    plt = _pyplot()
    names = list(grids)
    cols = min(4, len(names))
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.4 * rows), dpi=100, squeeze=False)
    vmax = max(1.0, max(float(np.max(np.asarray(g))) for g in grids.values()))
    for ax, name in zip(axes.flat, names):
        grid = np.asarray(grids[name], dtype=np.float64)
        ax.imshow(grid, cmap="Greys", vmin=0.0, vmax=vmax, interpolation="nearest")
        ax.set_title(f"{name} ({int(np.count_nonzero(grid))} cells)")
        ax.set_xticks([0, 14.5, 29], ["left", "ahead", "right"])
        ax.set_yticks([0, 29], ["top", "bottom"])
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    fig.suptitle(title or "relevant grid cells per action (darker: more relevant features)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _draw_object(ax: Any, obj: Any, kind: str, **style: Any) -> None:
    from matplotlib.patches import Circle, Polygon

    color = KIND_COLORS.get(kind, "grey")
    if kind in ("sphere", "upright_cylinder"):
        ax.add_patch(Circle((obj.x, obj.y), obj.radius, color=color, **style))
        return
    if kind in ("box", "wall"):
        lx, ly = obj.size[0], obj.size[1]
    else:  # lying cylinder: axis along yaw
        lx, ly = obj.length, 2 * obj.radius
    c, s = math.cos(obj.yaw), math.sin(obj.yaw)
    corners = [(obj.x + c * dx - s * dy, obj.y + s * dx + c * dy) for dx, dy in
               ((lx / 2, ly / 2), (-lx / 2, ly / 2), (-lx / 2, -ly / 2), (lx / 2, -ly / 2))]
    ax.add_patch(Polygon(corners, closed=True, color=color, **style))


def save_trajectory_png(
    objects_start: Sequence[Any],
    objects_end: Sequence[Any],
    kinds: Sequence[str],
    path_xy: ArrayLike,
    events: Sequence[Mapping[str, Any]],
    path: str | os.PathLike[str],
    *,
    room_half_m: float | None = None,
    title: str = "",
) -> None:
    """Figure 5 of seed 000: the room from above, objects by kind (start: filled, end: outline),
    the robot's path, and markers where an executed action touched an object (drove over or
    pushed: circle) or failed (stalled: cross) and where no action was predicted afforded
    (random action: square)."""
    plt = _pyplot()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    fig, ax = plt.subplots(figsize=(8, 8), dpi=100)
    for obj, kind in zip(objects_start, kinds):
        _draw_object(ax, obj, kind, alpha=0.55, lw=0)
    for obj, kind in zip(objects_end, kinds):
        _draw_object(ax, obj, kind, fill=False, lw=0.8)
    xy = np.asarray(path_xy, dtype=np.float64).reshape(-1, 2)
    ax.plot(xy[:, 0], xy[:, 1], "-", color="tab:blue", lw=1.2, label="path")
    ax.plot(xy[:1, 0], xy[:1, 1], "o", color="tab:blue", ms=8, label="start")
    for e in events:
        x, y = e["pose"][0], e["pose"][1]
        if e.get("random"):
            ax.plot(x, y, "s", mfc="none", mec="black", ms=7)
        if not e["success"]:
            ax.plot(x, y, "x", color="black", ms=8, mew=2)
        elif e.get("contacts"):
            ax.plot(x, y, "o", mfc="none", mec="tab:cyan", ms=7, mew=1.5)
    handles = [Line2D([], [], marker="s", ls="", color=c, label=k.replace("_", " ")) for k, c in KIND_COLORS.items()]
    handles += [
        Line2D([], [], color="tab:blue", label="path"),
        Line2D([], [], marker="o", ls="", mfc="none", mec="tab:cyan", label="succeeded with contact (over / pushed)"),
        Line2D([], [], marker="x", ls="", color="black", label="failed (stalled)"),
        Line2D([], [], marker="s", ls="", mfc="none", mec="black", label="random action (none predicted)"),
    ]
    ax.legend(handles=handles, loc="upper right", fontsize=7)
    if room_half_m is not None:
        ax.add_patch(Rectangle((-room_half_m, -room_half_m), 2 * room_half_m, 2 * room_half_m, fill=False, lw=1.5, color="black"))
        ax.set_xlim(-room_half_m - 0.5, room_half_m + 0.5)
        ax.set_ylim(-room_half_m - 0.5, room_half_m + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or "wandering")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
