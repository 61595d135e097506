"""Egocentric local maps and their queue (seed 003, Kim et al. section III-C, Figs. 1-2).

Each camera frame becomes one :class:`LocalMap`: a 6 m x 6 m square directly in front of the
robot, at the *localized* pose the robot had when the frame was taken, cut into 10 cm cells
(60 x 60 = 3,600). Every patch feature goes to the cell holding its centre; patches whose
centre falls outside the square are dropped from the map (they still serve prediction).

:class:`LocalMapQueue` keeps the last ``size`` (N = 50) maps. When the robot's experience
labels some world points, every stored feature of every queued map whose cell holds one of
those points gets that label, once; a map that leaves the queue takes its unlabelled features
with it. That finite window is the paper's defence against accumulated localization error:
features are only ever registered against poses at most N frames old.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from afford import _core
from afford.exceptions import InvalidParameterError, ShapeError
from afford.online._geometry import as_pose3, to_robot

__all__ = ["LOCAL_MAP_SIDE_M", "QUEUE_SIZE", "LocalMap", "LocalMapQueue"]

LOCAL_MAP_SIDE_M: float = float(_core.PERCEPTION_DEFAULTS["local_side_m"])
"""Side of the square local map ahead of the robot (Kim et al.: 6 m x 6 m), from its one home:
afford-core's ``PerceptionConfig::default()``."""
QUEUE_SIZE: int = int(_core.PERCEPTION_DEFAULTS["queue_size"])
"""N, the local maps kept for labelling (Kim et al.: 50)."""


@dataclass
class LocalMap:
    """One frame's features in the robot-centred square ahead of the frame's localized pose.

    Cell ``i * n_side + j`` has its forward coordinate in ``[i, i + 1) * cell_m`` and its
    lateral coordinate (y left) in ``[j, j + 1) * cell_m - side_m / 2`` of the robot frame.
    ``tags`` is an opaque per-feature integer carried along for evaluation (e.g. a truth
    class for a label-noise figure); nothing here reads it.
    """

    pose: NDArray[np.float64]
    features: NDArray[np.float32]
    cells: NDArray[np.int64]
    tags: NDArray[np.int64]
    used: NDArray[np.bool_]
    frame_index: int
    side_m: float = LOCAL_MAP_SIDE_M
    cell_m: float = 0.1
    n_side: int = field(init=False)

    def __post_init__(self) -> None:
        self.n_side = int(round(self.side_m / self.cell_m))

    @classmethod
    def build(
        cls,
        features: ArrayLike,
        centres_xy_m: ArrayLike,
        pose: ArrayLike,
        *,
        frame_index: int = 0,
        side_m: float = LOCAL_MAP_SIDE_M,
        cell_m: float = 0.1,
        tags: ArrayLike | None = None,
    ) -> LocalMap:
        """The local map of one frame: ``features`` (n, d) with world-frame patch centres
        ``centres_xy_m`` (n, 2), at the localized ``pose`` ``(x, y, yaw)``."""
        x = np.asarray(features, dtype=np.float32)
        c = np.asarray(centres_xy_m, dtype=np.float64)
        if x.ndim != 2:
            raise ShapeError(f"features has shape {x.shape}, expected (n, d)")
        if c.shape != (x.shape[0], 2):
            raise ShapeError(f"centres_xy_m has shape {c.shape}, expected ({x.shape[0]}, 2) to match features")
        t = np.full(x.shape[0], -1, dtype=np.int64) if tags is None else np.asarray(tags, dtype=np.int64)
        if t.shape != (x.shape[0],):
            raise ShapeError(f"tags has shape {t.shape}, expected ({x.shape[0]},)")
        p = as_pose3(pose)
        cells = cls._cells_of(c, p, side_m, cell_m)
        keep = cells >= 0
        return cls(
            pose=p,
            features=np.ascontiguousarray(x[keep]),
            cells=cells[keep],
            tags=t[keep],
            used=np.zeros(int(keep.sum()), dtype=np.bool_),
            frame_index=frame_index,
            side_m=side_m,
            cell_m=cell_m,
        )

    @staticmethod
    def _cells_of(points_xy_m: NDArray[np.float64], pose: NDArray[np.float64], side_m: float, cell_m: float) -> NDArray[np.int64]:
        n_side = int(round(side_m / cell_m))
        local = to_robot(points_xy_m, pose)
        i = np.floor(local[:, 0] / cell_m).astype(np.int64)
        j = np.floor((local[:, 1] + side_m / 2) / cell_m).astype(np.int64)
        inside = (i >= 0) & (i < n_side) & (j >= 0) & (j < n_side)
        return np.where(inside, i * n_side + j, -1)

    def cells_of(self, points_xy_m: ArrayLike) -> NDArray[np.int64]:
        """This map's cell of each world point ``(k, 2)``; -1 outside the square."""
        return self._cells_of(np.asarray(points_xy_m, dtype=np.float64).reshape(-1, 2), self.pose, self.side_m, self.cell_m)

    @property
    def n_cells(self) -> int:
        return self.n_side * self.n_side

    def __len__(self) -> int:
        return int(self.features.shape[0])


class LocalMapQueue:
    """The last ``size`` local maps and the labelling of their features by experience.

    Parameters
    ----------
    size : int, default 50
        N, the number of frames a feature waits for a label before it is forgotten.
    side_m, cell_m : float, default 6.0 and 0.1
        The square local map and its cells.
    """

    def __init__(self, size: int = QUEUE_SIZE, *, side_m: float = LOCAL_MAP_SIDE_M, cell_m: float = 0.1) -> None:
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
            raise InvalidParameterError(f"invalid size = {size!r}: must be an int >= 1")
        for name, value in (("side_m", side_m), ("cell_m", cell_m)):
            if not np.isfinite(value) or value <= 0:
                raise InvalidParameterError(f"invalid {name} = {value!r}: must be finite and > 0")
        if abs(side_m / cell_m - round(side_m / cell_m)) > 1e-6:
            raise InvalidParameterError(f"invalid side_m = {side_m}: must be a whole number of cell_m = {cell_m}")
        self.size = int(size)
        self.side_m = float(side_m)
        self.cell_m = float(cell_m)
        self._maps: deque[LocalMap] = deque(maxlen=self.size)
        self._frames = 0

    def push(self, features: ArrayLike, centres_xy_m: ArrayLike, pose: ArrayLike, *, tags: ArrayLike | None = None) -> LocalMap:
        """Builds the local map of a new frame and queues it; the oldest map drops out when
        the queue is full. Returns the new map."""
        local = LocalMap.build(
            features, centres_xy_m, pose, frame_index=self._frames, side_m=self.side_m, cell_m=self.cell_m, tags=tags
        )
        self._frames += 1
        self._maps.append(local)
        return local

    def label(self, cells_world_xy_m: ArrayLike, traversable: bool) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
        """Labels every unused feature of any queued map whose cell holds one of the world
        points ``(k, 2)``; returns ``(features (m, d), labels (m,) bool)`` and marks them used,
        so a feature is returned at most once."""
        features, _ = self.label_with_tags(cells_world_xy_m, traversable)
        return features, np.full(features.shape[0], bool(traversable))

    def label_with_tags(self, cells_world_xy_m: ArrayLike, traversable: bool) -> tuple[NDArray[np.float32], NDArray[np.int64]]:
        """As :meth:`label`, returning the features' ``tags`` instead of the labels."""
        points = np.asarray(cells_world_xy_m, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 2:
            raise ShapeError(f"cells_world_xy_m has shape {points.shape}, expected (k, 2)")
        dims = self._maps[0].features.shape[1] if self._maps else 0
        out_x: list[NDArray[np.float32]] = []
        out_t: list[NDArray[np.int64]] = []
        if points.shape[0]:
            for local in self._maps:
                if not len(local):
                    continue
                hit_cells = local.cells_of(points)
                # A table over the map's cells: a lookup per feature instead of np.isin's sort.
                in_block = np.zeros(local.n_cells, dtype=np.bool_)
                in_block[hit_cells[hit_cells >= 0]] = True
                hit = in_block[local.cells] & ~local.used
                if hit.any():
                    local.used |= hit
                    out_x.append(local.features[hit])
                    out_t.append(local.tags[hit])
        if not out_x:
            return np.zeros((0, dims), dtype=np.float32), np.zeros(0, dtype=np.int64)
        return np.concatenate(out_x), np.concatenate(out_t)

    @property
    def frames_pushed(self) -> int:
        """Frames pushed since the queue was made."""
        return self._frames

    @property
    def n_unlabelled(self) -> int:
        """Features still waiting for a label."""
        return int(sum(int((~m.used).sum()) for m in self._maps))

    def __len__(self) -> int:
        return len(self._maps)

    def __iter__(self) -> Iterator[LocalMap]:
        return iter(self._maps)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
