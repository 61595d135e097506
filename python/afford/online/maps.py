"""World-frame grids of seed 003's planner: elevation, predictions, experience, cost maps.

All grids share one :class:`WorldGrid`: 10 cm cells over the terrain's extent, row ``iy``
(y) then column ``ix`` (x), cell ``(ix, iy)`` covering ``origin + [ix, ix + 1) * cell_m``.
They are filled from what the robot senses (range points registered with its localized
pose), what its classifier predicts, and what it experienced -- never from surface classes.

Cost maps (Kim et al. IV-C):

* **conventional** -- cells whose observed height above the ground exceeds
  ``max_height_m`` are obstacles (stereo's "slope threshold": on a 10 cm cell a height step
  is a slope, and ``height_above_ground_m`` has the terrain's own slope removed), plus the
  cells the robot got stuck in; obstacles are inflated by ``inflation_m``.
* **learning** -- the classifier's per-cell vote overrides range obstacles: traversable ->
  free even if tall; non-traversable -> blocked; *unknown* (the classifier abstains: the
  features are far from every cluster) -> passable at ``unknown_cost`` per metre instead of 1.
  That is our reading of "the planner is designed to only explore unknown regions if they
  happen to lie along the shortest path to goal": unknown cells are available, but the
  planner pays ``unknown_cost`` times more for them, so it crosses them only when every
  known-free way round is longer by that factor. A range obstacle the classifier has not
  seen is unknown too. Stuck cells are blocked in both modes (the robot remembers where it
  got stuck). Blocked cells are inflated by ``inflation_m``.

Both modes use the same inflation (default: the robot's half-width, 0.35 m) so that the
comparison differs only in the classifier's override. Cells within ``margin_m`` of inflated
obstacles cost up to ``margin_cost`` extra, which keeps paths off obstacle edges.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from afford.exceptions import InvalidParameterError, ShapeError
from afford.learn.online import NON_TRAVERSABLE, UNKNOWN
from afford.online._geometry import ROBOT_WIDTH_M

__all__ = [
    "CostConfig",
    "ElevationMap",
    "ExperienceMap",
    "PredictionMap",
    "WorldGrid",
    "conventional_cost",
    "learning_cost",
]

NOT_PREDICTED = -2
"""PredictionMap code of a cell no frame has given a vote for."""


@dataclass(frozen=True)
class WorldGrid:
    """A world-frame grid: ``origin_m`` (x, y) of cell (0, 0)'s corner, ``cell_m``, ``shape``
    (ny, nx)."""

    origin_m: tuple[float, float]
    cell_m: float
    shape: tuple[int, int]

    def __post_init__(self) -> None:
        if not (np.isfinite(self.cell_m) and self.cell_m > 0):
            raise InvalidParameterError(f"invalid cell_m = {self.cell_m!r}: must be finite and > 0")
        if len(self.shape) != 2 or min(self.shape) < 1:
            raise InvalidParameterError(f"invalid shape = {self.shape!r}: must be (ny, nx) with both >= 1")

    @classmethod
    def of_terrain(cls, arrays: dict[str, Any]) -> WorldGrid:
        """The cells of ``world.terrain_arrays()``: its height field has a vertex per corner,
        so (ny - 1) x (nx - 1) cells. Only the extent is read."""
        heights = np.asarray(arrays["heights_m"])
        origin = np.asarray(arrays["origin_m"], dtype=np.float64).reshape(-1)[:2]
        return cls((float(origin[0]), float(origin[1])), float(arrays["cell_m"]), (heights.shape[0] - 1, heights.shape[1] - 1))

    @property
    def n_cells(self) -> int:
        return self.shape[0] * self.shape[1]

    def cell_of(self, xy_m: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]]:
        """``(ix, iy, inside)`` of world points ``(..., 2)``; ix, iy are clipped where outside."""
        p = np.asarray(xy_m, dtype=np.float64)
        fx = np.floor((p[..., 0] - self.origin_m[0]) / self.cell_m)
        fy = np.floor((p[..., 1] - self.origin_m[1]) / self.cell_m)
        # NaN points (a camera's invalid pixels) are outside; cast them only after masking.
        finite = np.isfinite(fx) & np.isfinite(fy)
        ix = np.where(finite, fx, -1).astype(np.int64)
        iy = np.where(finite, fy, -1).astype(np.int64)
        inside = finite & (ix >= 0) & (ix < self.shape[1]) & (iy >= 0) & (iy < self.shape[0])
        return np.clip(ix, 0, self.shape[1] - 1), np.clip(iy, 0, self.shape[0] - 1), inside

    def flat_of(self, xy_m: ArrayLike) -> NDArray[np.int64]:
        """Flat cell index ``iy * nx + ix`` of each point, -1 outside."""
        ix, iy, inside = self.cell_of(xy_m)
        return np.where(inside, iy * self.shape[1] + ix, -1)

    def centre_of(self, ix: ArrayLike, iy: ArrayLike) -> NDArray[np.float64]:
        """World ``(k, 2)`` centres of cells."""
        x = self.origin_m[0] + (np.asarray(ix, dtype=np.float64) + 0.5) * self.cell_m
        y = self.origin_m[1] + (np.asarray(iy, dtype=np.float64) + 0.5) * self.cell_m
        return np.column_stack([np.ravel(x), np.ravel(y)])


def _frame_cells(
    grid: WorldGrid, points_m: NDArray[Any], valid: NDArray[np.bool_], flat: NDArray[np.int64] | None = None
) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    # ``flat``: the points' cells when the caller has them already (one frame feeds two maps).
    if flat is None:
        flat = grid.flat_of(np.asarray(points_m)[..., :2])
    ok = np.asarray(valid, dtype=bool) & (flat >= 0)
    return flat, ok


class ElevationMap:
    """Per cell, the largest height above the ground of all the range points that ever fell in
    it (NaN: never observed).

    The maximum, not the latest frame's: through sparse vegetation a frame often sees the
    ground between the stems of a cell, and a map that let such a frame clear the cell would
    open corridors through grass that range sensing, taken over time, sees as a wall."""

    def __init__(self, grid: WorldGrid) -> None:
        self.grid = grid
        self.height_m = np.full(grid.shape, np.nan, dtype=np.float32)

    def update(
        self, points_m: ArrayLike, valid: ArrayLike, height_above_ground_m: ArrayLike, *, flat: NDArray[np.int64] | None = None
    ) -> int:
        """Adds one frame (``points_m`` (H, W, 3) world frame, ``valid`` and
        ``height_above_ground_m`` (H, W)); returns the number of cells it observed. ``flat``:
        ``grid.flat_of(points_m[..., :2])`` if already computed."""
        p = np.asarray(points_m)
        h = np.asarray(height_above_ground_m, dtype=np.float32)
        v = np.asarray(valid, dtype=bool)
        if p.shape[:-1] != v.shape or h.shape != v.shape or p.shape[-1] < 2:
            raise ShapeError(f"points_m {p.shape}, valid {v.shape}, height_above_ground_m {h.shape} do not match")
        flat, ok = _frame_cells(self.grid, p, v & np.isfinite(h), flat)
        cells, heights = flat[ok], h[ok]
        latest = np.full(self.grid.n_cells, -np.inf, dtype=np.float32)
        np.maximum.at(latest, cells, heights)
        seen = np.isfinite(latest)
        heights_flat = self.height_m.reshape(-1)
        heights_flat[seen] = np.fmax(heights_flat[seen], latest[seen])
        return int(seen.sum())

    def obstacles(self, max_height_m: float) -> NDArray[np.bool_]:
        """Cells observed above ``max_height_m``."""
        with np.errstate(invalid="ignore"):
            return np.asarray(self.height_m > max_height_m)


class PredictionMap:
    """Per cell, the latest vote ``H(g)`` of the classifier: 1 traversable, 0 non-traversable,
    -1 unknown, -2 never predicted. Cells a frame sees get that frame's vote."""

    def __init__(self, grid: WorldGrid) -> None:
        self.grid = grid
        self.label = np.full(grid.shape, NOT_PREDICTED, dtype=np.int8)

    def update(
        self,
        classifier: Any,
        features: ArrayLike,
        pixel_patch: ArrayLike,
        points_m: ArrayLike,
        valid: ArrayLike,
        *,
        flat: NDArray[np.int64] | None = None,
    ) -> int:
        """Votes of one frame. ``pixel_patch`` (H, W) gives each pixel's row in ``features``
        (-1: its patch has no feature); every valid pixel puts its patch's feature into the
        world cell its range point hits, and ``classifier.predict_cells`` takes the majority
        over the distinct patches seen in each cell (equation 1). Returns the cells voted."""
        x = np.asarray(features, dtype=np.float32)
        patch = np.asarray(pixel_patch, dtype=np.int64)
        flat, ok = _frame_cells(self.grid, np.asarray(points_m), np.asarray(valid, dtype=bool) & (patch >= 0), flat)
        if not ok.any() or x.shape[0] == 0:
            return 0
        n = x.shape[0]
        pairs = np.unique(flat[ok] * n + patch[ok])  # one row per distinct (cell, patch), sorted
        # Sorted pairs have sorted cells: their runs give the distinct cells and each pair's
        # index among them without a second sort.
        pair_cells = pairs // n
        starts = np.flatnonzero(np.r_[True, pair_cells[1:] != pair_cells[:-1]])
        cells = pair_cells[starts]
        inverse = np.cumsum(np.r_[False, pair_cells[1:] != pair_cells[:-1]])
        votes = np.asarray(classifier.predict_cells(x[pairs % n], cells=inverse.ravel(), n_cells=cells.size), dtype=np.int8)
        self.label.reshape(-1)[cells] = votes
        return int(cells.size)


class ExperienceMap:
    """Cells the robot itself found non-traversable (stall, slip, bumper): blocked in both
    planner modes for the rest of the run."""

    def __init__(self, grid: WorldGrid) -> None:
        self.grid = grid
        self.blocked = np.zeros(grid.shape, dtype=bool)

    def mark_blocked(self, points_xy_m: ArrayLike) -> int:
        """Blocks the cells holding the world points; returns how many were new."""
        flat = self.grid.flat_of(np.asarray(points_xy_m, dtype=np.float64).reshape(-1, 2))
        flat = flat[flat >= 0]
        before = int(self.blocked.sum())
        self.blocked.reshape(-1)[flat] = True
        return int(self.blocked.sum()) - before


@dataclass(frozen=True)
class CostConfig:
    """Cost-map parameters (see the module documentation)."""

    max_height_m: float = 0.2
    inflation_m: float = ROBOT_WIDTH_M / 2
    margin_m: float = 0.3
    margin_cost: float = 2.0
    unknown_cost: float = 4.0

    def __post_init__(self) -> None:
        for name in ("max_height_m", "inflation_m", "margin_m", "margin_cost"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise InvalidParameterError(f"invalid {name} = {value!r}: must be finite and >= 0")
        if not (np.isfinite(self.unknown_cost) and self.unknown_cost >= 1):
            raise InvalidParameterError(f"invalid unknown_cost = {self.unknown_cost!r}: must be finite and >= 1")


def _blocked_cost(blocked: NDArray[np.bool_], base: NDArray[np.float32], cell_m: float, config: CostConfig) -> NDArray[np.float32]:
    cost = base.copy()
    if blocked.any():
        distance_m = ndimage.distance_transform_edt(~blocked) * cell_m
        # A cell is blocked when the robot's centre there would bring its side within the
        # obstacle (distance measured centre to centre, hence <=).
        cost += (config.margin_cost * np.clip(1.0 - (distance_m - config.inflation_m) / max(config.margin_m, 1e-9), 0.0, 1.0)).astype(np.float32)
        cost[distance_m <= config.inflation_m] = np.inf
    return cost


def conventional_cost(elevation: ElevationMap, experience: ExperienceMap, config: CostConfig = CostConfig()) -> NDArray[np.float32]:
    """The conventional planner's ``(ny, nx)`` cost: range obstacles and stuck cells, inflated.

    Parameters
    ----------
    elevation, experience : ElevationMap, ExperienceMap
        The observed heights and the cells the robot got stuck in, over one grid.
    config : CostConfig
        Obstacle height, inflation and margin.

    Returns
    -------
    ndarray of float32, shape (ny, nx)
        1 on free cells, up to ``1 + margin_cost`` near obstacles, ``inf`` blocked.
    """
    blocked = elevation.obstacles(config.max_height_m) | experience.blocked
    return _blocked_cost(blocked, np.ones(elevation.grid.shape, dtype=np.float32), elevation.grid.cell_m, config)


def learning_cost(
    elevation: ElevationMap, prediction: PredictionMap, experience: ExperienceMap, config: CostConfig = CostConfig()
) -> NDArray[np.float32]:
    """The learning-based planner's ``(ny, nx)`` cost: predictions override range obstacles.

    Parameters
    ----------
    elevation, prediction, experience : ElevationMap, PredictionMap, ExperienceMap
        Observed heights, the classifier's latest cell votes and the stuck cells, over one grid.
    config : CostConfig
        Obstacle height, inflation, margin and the cost of unknown cells.

    Returns
    -------
    ndarray of float32, shape (ny, nx)
        1 on known-free cells, ``unknown_cost`` on unknown ones, plus the margin cost near
        blocked cells, ``inf`` blocked.
    """
    label = prediction.label
    blocked = (label == NON_TRAVERSABLE) | experience.blocked
    range_obstacle = elevation.obstacles(config.max_height_m)
    unknown = (label == UNKNOWN) | ((label == NOT_PREDICTED) & range_obstacle)
    # Cells predicted traversable are never unknown, so they cost 1.
    base = np.where(unknown, np.float32(config.unknown_cost), np.float32(1.0))
    return _blocked_cost(blocked, base, elevation.grid.cell_m, config)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
