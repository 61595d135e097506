"""Figures (matplotlib, Agg backend): range images, relevance grids, trajectories, sweeps."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from afford import _fs
from afford.features import patch_grid
from afford.scanner import RangeImage

__all__ = [
    "KIND_COLORS",
    "PATCH_COLORS",
    "SURFACE_COLORS",
    "save_online_trajectories_png",
    "save_patch_predictions_png",
    "save_range_image_png",
    "save_relevance_grids_png",
    "save_roc_png",
    "save_trajectory_png",
]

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
    _fs.save_figure(fig, path)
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
    _fs.save_figure(fig, path)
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
    paths_xy: Sequence[ArrayLike],
    events: Sequence[Mapping[str, Any]],
    path: str | os.PathLike[str],
    *,
    room_half_m: float | None = None,
    title: str = "",
    instances: Mapping[str, str] | None = None,
) -> None:
    """Figure 5 of seed 000: the room from above, objects by kind (start: filled, end: outline),
    the robot's path, and markers where an executed action touched an object (drove over or
    pushed: circle) or failed (stalled: cross) and where no action was predicted afforded
    (random action: square). ``paths_xy`` holds one path per stretch the robot drove; a
    stretch after the first begins where the robot was put down after a dead end (triangle).
    ``instances`` (kind -> label, in order (a), (b), ...) marks every step whose
    ``event["instance"]`` is that kind with a small coloured dot and the first with its letter."""
    plt = _pyplot()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    fig, ax = plt.subplots(figsize=(10.5, 8), dpi=100)
    for obj, kind in zip(objects_start, kinds):
        _draw_object(ax, obj, kind, alpha=0.55, lw=0)
    for obj, kind in zip(objects_end, kinds):
        _draw_object(ax, obj, kind, fill=False, lw=0.8)
    for i, stretch in enumerate(paths_xy):
        xy = np.asarray(stretch, dtype=np.float64).reshape(-1, 2)
        ax.plot(xy[:, 0], xy[:, 1], "-", color="tab:blue", lw=1.2)
        ax.plot(xy[:1, 0], xy[:1, 1], "o" if i == 0 else "^", color="tab:blue", ms=8 if i == 0 else 6)
    for e in events:
        x, y = e["pose"][0], e["pose"][1]
        if e.get("random"):
            ax.plot(x, y, "s", mfc="none", mec="black", ms=7)
        if not e["success"]:
            ax.plot(x, y, "x", color="black", ms=8, mew=2)
        elif e.get("contacts"):
            ax.plot(x, y, "o", mfc="none", mec="tab:cyan", ms=7, mew=1.5)
    instance_colors = ("tab:green", "tab:orange", "tab:purple", "tab:red")
    instance_handles = []
    for (kind, label), color in zip((instances or {}).items(), instance_colors):
        steps = [e for e in events if e.get("instance") == kind]
        for e in steps:
            ax.plot(e["pose"][0], e["pose"][1], ".", color=color, ms=6)
        if steps:
            x, y = steps[0]["pose"][0], steps[0]["pose"][1]
            ax.annotate(label[:3], (x, y), xytext=(6, 6), textcoords="offset points", color=color, fontsize=9, weight="bold")
        instance_handles.append(Line2D([], [], marker=".", ls="", color=color, label=f"{label} ({len(steps)})"))
    handles = [Line2D([], [], marker="s", ls="", color=c, label=k.replace("_", " ")) for k, c in KIND_COLORS.items()]
    handles += [
        Line2D([], [], color="tab:blue", label="path"),
        Line2D([], [], marker="o", ls="", color="tab:blue", label="start"),
        Line2D([], [], marker="^", ls="", color="tab:blue", label="put down after a dead end"),
        Line2D([], [], marker="o", ls="", mfc="none", mec="tab:cyan", label="succeeded with contact (over / pushed)"),
        Line2D([], [], marker="x", ls="", color="black", label="failed (stalled)"),
        Line2D([], [], marker="s", ls="", mfc="none", mec="black", label="random action (none predicted)"),
        *instance_handles,
    ]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    if room_half_m is not None:
        ax.add_patch(Rectangle((-room_half_m, -room_half_m), 2 * room_half_m, 2 * room_half_m, fill=False, lw=1.5, color="black"))
        ax.set_xlim(-room_half_m - 0.5, room_half_m + 0.5)
        ax.set_ylim(-room_half_m - 0.5, room_half_m + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or "wandering")
    fig.tight_layout()
    _fs.save_figure(fig, path)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# Seed 003: on-line traversability (afford.experiments.online_traversability)

SURFACE_COLORS = ("#d9c9a3", "#9acd32", "#2e6b1f")
"""Colour of the surface codes 0 ground, 1 tall grass, 2 dense grass."""
PATCH_COLORS = {1: (0.0, 0.8, 0.0), 0: (0.9, 0.0, 0.0), -1: (0.1, 0.3, 1.0)}
"""Patch overlay colours of Figs. 6 and 8: traversable green, non-traversable red, unknown blue."""


def save_roc_png(curves: Sequence[Mapping[str, Any]], path: str | os.PathLike[str], *, title: str = "") -> None:
    """Fig. 4 of seed 003: one ROC curve per training amount (``fpr``, ``tpr``, ``n_train``,
    ``auc``), with the 10 % false-positive line."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 5), dpi=100)
    drawn = [c for c in curves if c.get("fpr") is not None]
    colors = plt.cm.viridis(np.linspace(0.1, 0.9, max(1, len(drawn))))
    for curve, color in zip(drawn, colors):
        ax.plot(curve["fpr"], curve["tpr"], color=color, lw=1.4, label=f"{curve['n_train']} train (AUC {curve['auc']:.3f})")
    ax.axvline(0.10, color="grey", ls=":", lw=1)
    ax.plot([0, 1], [0, 1], color="lightgrey", lw=0.8)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.01)
    ax.set_xlabel("false positive rate")
    ax.set_ylabel("true positive rate (traversable)")
    ax.set_title(title or "held-out patches, labels from experience")
    if drawn:
        ax.legend(loc="lower right", fontsize=7)
    else:  # e.g. test patches of one label only: no ROC is defined
        ax.text(0.5, 0.5, "no ROC: the test labels have one class", ha="center", va="center")
    fig.tight_layout()
    _fs.save_figure(fig, path)
    plt.close(fig)


def _draw_terrain(ax: Any, terrain: Mapping[str, Any]) -> None:
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Circle, Polygon

    surface = np.asarray(terrain["surface"])
    ox, oy = (float(v) for v in np.asarray(terrain["origin_m"]).reshape(-1)[:2])
    cell = float(terrain["cell_m"])
    extent = (ox, ox + surface.shape[1] * cell, oy, oy + surface.shape[0] * cell)
    ax.imshow(surface, origin="lower", extent=extent, cmap=ListedColormap(SURFACE_COLORS), vmin=0, vmax=2, interpolation="nearest")
    for obj in terrain.get("obstacles", []):
        x, y, r = float(obj["x_m"]), float(obj["y_m"]), float(obj.get("radius_m", 0.1))
        if obj.get("kind") == "tree":
            ax.add_patch(Circle((x, y), r, color="saddlebrown"))
        else:  # a log lying along its yaw
            half, yaw = float(obj.get("length_m", 1.0)) / 2, float(obj.get("yaw_rad", 0.0))
            c, s = math.cos(yaw), math.sin(yaw)
            corners = [(x + c * a - s * b, y + s * a + c * b) for a, b in ((half, r), (-half, r), (-half, -r), (half, -r))]
            ax.add_patch(Polygon(corners, closed=True, color="sienna"))


def save_online_trajectories_png(
    panels: Sequence[Mapping[str, Any]], path: str | os.PathLike[str], *, title: str = ""
) -> None:
    """Figs. 5 and 7 of seed 003: per panel (``title``, ``terrain`` = ``terrain_arrays()``,
    ``start``, ``goal``, ``runs`` = {mode: (k, 2) true trajectory}, optional ``events`` =
    {mode: [{x_m, y_m, kind}]}), the surface classes and obstacles (evaluation only) with the
    conventional (red) and learning-based (blue) trajectories."""
    plt = _pyplot()
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(1, max(1, len(panels)), figsize=(6 * max(1, len(panels)), 6), dpi=100, squeeze=False)
    colors = {"conventional": "tab:red", "learning": "tab:blue"}
    for ax, panel in zip(axes[0], panels):
        _draw_terrain(ax, panel["terrain"])
        for mode, xy in panel["runs"].items():
            xy = np.asarray(xy).reshape(-1, 2)
            ax.plot(xy[:, 0], xy[:, 1], "-", color=colors.get(mode, "black"), lw=1.6)
            for e in panel.get("events", {}).get(mode, []):
                ax.plot(e["x_m"], e["y_m"], "x", color=colors.get(mode, "black"), ms=7, mew=2)
        sx, sy = panel["start"][0], panel["start"][1]
        ax.plot(sx, sy, "o", color="black", ms=8)
        ax.plot(panel["goal"][0], panel["goal"][1], "*", color="gold", mec="black", ms=16)
        allxy = np.concatenate([np.asarray(v).reshape(-1, 2) for v in panel["runs"].values()] + [np.array([[sx, sy], panel["goal"][:2]])])
        lo, hi = allxy.min(axis=0) - 3.0, allxy.max(axis=0) + 3.0
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_title(panel.get("title", ""))
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    handles = [Line2D([], [], color=c, label=m) for m, c in colors.items()]
    handles += [Line2D([], [], marker="s", ls="", color=c, label=n) for n, c in zip(("ground", "tall grass", "dense grass"), SURFACE_COLORS)]
    handles += [Line2D([], [], marker="x", ls="", color="black", label="stall / bump"), Line2D([], [], marker="*", ls="", color="gold", label="goal")]
    axes[0][-1].legend(handles=handles, loc="upper right", fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    _fs.save_figure(fig, path)
    plt.close(fig)


def save_patch_predictions_png(
    rows: Sequence[Sequence[Mapping[str, Any]]], path: str | os.PathLike[str], *, patch_px: int = 12, title: str = ""
) -> None:
    """Figs. 6 and 8 of seed 003: grey frames with each patch tinted by the classifier's
    prediction (green traversable, red non-traversable, blue unknown; untinted: no feature).
    ``rows`` of cells with ``grey`` (H, W), ``patch_labels`` (H // patch_px, W // patch_px) and
    a ``title``."""
    plt = _pyplot()
    n_rows = max(1, len(rows))
    n_cols = max([len(r) for r in rows] + [1])
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.2 * n_cols, 2.6 * n_rows), dpi=100, squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for i, row in enumerate(rows):
        for j, cell in enumerate(row):
            grey = np.asarray(cell["grey"], dtype=np.float64)
            g = (grey - grey.min()) / max(float(np.ptp(grey)), 1e-9)
            rgb = np.repeat(g[..., None], 3, axis=-1)
            labels = np.asarray(cell["patch_labels"])
            # The patches sit on the centred grid the features were cut on.
            _, _, r0, c0 = patch_grid(g.shape[0], g.shape[1], patch_px)
            full = np.kron(labels, np.ones((patch_px, patch_px), dtype=labels.dtype))
            tint = np.zeros_like(rgb)
            mask = np.zeros(g.shape, dtype=bool)
            h, w = min(full.shape[0], g.shape[0] - r0), min(full.shape[1], g.shape[1] - c0)
            for code, color in PATCH_COLORS.items():
                m = np.zeros(g.shape, dtype=bool)
                m[r0 : r0 + h, c0 : c0 + w] = full[:h, :w] == code
                tint[m] = color
                mask |= m
            rgb[mask] = 0.55 * rgb[mask] + 0.45 * tint[mask]
            axes[i][j].imshow(rgb, interpolation="nearest")
            axes[i][j].set_title(cell.get("title", ""), fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    _fs.save_figure(fig, path)
    plt.close(fig)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
