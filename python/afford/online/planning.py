"""A* on a cost grid (the Rust kernel ``afford_core::planning``) and the planner's fallbacks.

:func:`plan_grid_path` is the thin wrapper of the kernel: 8-connected, a step costs the mean
of its two cells' costs times its length in cells, ``inf`` is blocked, cells are ``(x, y)`` =
(column, row). :func:`plan_to_goal` adds what a robot needs around it: the start cells
under the robot are never blocked (it must be able to drive out of an inflated margin it is
already in), and when the goal cannot be reached it plans to the reachable free cell nearest
to the goal instead, so the robot keeps looking for a way in (the paper's conventional run).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from afford import _core
from afford.exceptions import ShapeError
from afford.online.maps import WorldGrid

__all__ = ["Plan", "plan_grid_path", "plan_to_goal"]


def plan_grid_path(cost: ArrayLike, start_cell: tuple[int, int], goal_cell: tuple[int, int]) -> NDArray[np.int64] | None:
    """The cheapest path over ``cost`` ((ny, nx), ``inf`` blocked, other costs > 0) from
    ``start_cell`` to ``goal_cell`` (each ``(x, y)``), as ``(k, 2)`` int64 ``(x, y)`` rows with
    both ends; ``None`` if unreachable (also when the start or goal is blocked).

    Raises
    ------
    afford.InvalidParameterError
        NaN, zero or negative costs (naming ``cost[row, column]``), cells outside the grid.
    afford.ShapeError
        ``cost`` not 2-D.
    """
    grid = np.ascontiguousarray(cost, dtype=np.float32)
    if grid.ndim != 2:
        raise ShapeError(f"cost has shape {grid.shape}, expected (ny, nx)")
    start = (int(start_cell[0]), int(start_cell[1]))
    goal = (int(goal_cell[0]), int(goal_cell[1]))
    return _core.plan_grid_path(grid, start, goal)


@dataclass
class Plan:
    """A planned path: world ``(k, 2)`` waypoints (cell centres), and whether it ends at the
    goal (``False``: at the reachable cell nearest to it, or nowhere)."""

    waypoints_xy_m: NDArray[np.float64]
    reaches_goal: bool


def plan_to_goal(
    cost: NDArray[np.float32], grid: WorldGrid, start_xy_m: ArrayLike, goal_xy_m: ArrayLike, *, clear_radius_m: float = 0.45
) -> Plan:
    """Plans from the robot's position to the goal over ``cost`` (not modified); see the
    module documentation for the two fallbacks.

    Parameters
    ----------
    cost : ndarray of float32, shape (ny, nx)
        The cost map over ``grid`` (``inf`` blocked, other costs > 0), e.g. from
        :func:`afford.online.learning_cost`.
    grid : afford.online.WorldGrid
        The cells of ``cost``.
    start_xy_m, goal_xy_m : array_like of float, shape (2,)
        World positions of the robot and of the goal (m); outside the grid they are clipped to
        its nearest edge cell.
    clear_radius_m : float, default 0.45
        Cells this close to the start are made passable (at the highest finite cost of the map),
        so the robot can always drive out of an inflated margin it is in.

    Returns
    -------
    Plan
        World waypoints (cell centres, start and end included) and whether they end at the
        goal; ``reaches_goal=False`` when they end at the reachable cell nearest to it.

    Raises
    ------
    afford.InvalidParameterError
        NaN, zero or negative costs (naming ``cost[row, column]``).
    afford.ShapeError
        ``cost`` not 2-D.
    """
    work = np.array(cost, dtype=np.float32, copy=True)
    sx, sy, _ = grid.cell_of(np.asarray(start_xy_m, dtype=np.float64))
    gx, gy, _ = grid.cell_of(np.asarray(goal_xy_m, dtype=np.float64))
    start, goal = (int(sx), int(sy)), (int(gx), int(gy))
    finite = np.isfinite(work)
    high = float(work[finite].max()) if finite.any() else 1.0
    r = int(np.ceil(clear_radius_m / grid.cell_m))
    ys, xs = np.ogrid[max(0, start[1] - r) : start[1] + r + 1, max(0, start[0] - r) : start[0] + r + 1]
    disc = (xs - start[0]) ** 2 + (ys - start[1]) ** 2 <= r * r
    window = work[ys, xs]
    window[disc & ~np.isfinite(window)] = high
    work[ys, xs] = window
    # A* takes every diagonal step, so it reaches exactly the start's 8-connected component of
    # passable cells: label it once, and search only when the goal is in it (a failed search
    # would explore the whole component first).
    components, _ = ndimage.label(np.isfinite(work), structure=np.ones((3, 3), dtype=bool))
    own = components[start[1], start[0]]
    path = plan_grid_path(work, start, goal) if own and components[goal[1], goal[0]] == own else None
    reaches = path is not None
    if path is None:
        # The reachable cell nearest to the goal, among the cells that are free in their own
        # right: a target inside the disc cleared round the robot would let it creep through
        # an obstacle one disc at a time.
        mine = (components == own) & finite
        if not mine.any():
            mine[start[1], start[0]] = True
        iy, ix = np.nonzero(mine)
        nearest = int(np.argmin((ix - goal[0]) ** 2 + (iy - goal[1]) ** 2))
        path = plan_grid_path(work, start, (int(ix[nearest]), int(iy[nearest])))
    if path is None:  # pragma: no cover - the start is passable and in its own component
        return Plan(np.zeros((0, 2)), False)
    return Plan(grid.centre_of(path[:, 0], path[:, 1]), reaches)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
