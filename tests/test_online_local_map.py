"""afford.online.local_map: cell assignment in the egocentric square and queue expiry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afford.exceptions import InvalidParameterError, ShapeError
from afford.online import LocalMap, LocalMapQueue


def f(value: float, n: int = 1) -> np.ndarray:
    return np.full((n, 13), value, dtype=np.float32)


def test_cells_ahead_of_the_robot_and_dropped_outside() -> None:
    pose = (0.0, 0.0, 0.0)
    centres = np.array([[0.05, -2.95], [0.05, 0.05], [5.95, 2.95], [-0.05, 0.0], [6.05, 0.0], [1.0, 3.05]])
    m = LocalMap.build(f(0.1, 6), centres, pose)
    # forward index 0, lateral index 0 / 30; forward 59, lateral 59; the rest outside.
    assert m.cells.tolist() == [0, 30, 59 * 60 + 59]
    assert m.n_cells == 3600 and len(m) == 3


def test_cells_follow_the_pose() -> None:
    # Robot at (2, 1) facing +y: a point 1.05 m ahead and 0.25 m to its left is (1.75, 2.05).
    m = LocalMap.build(f(0.1), [[1.75, 2.05]], (2.0, 1.0, math.pi / 2))
    assert m.cells.tolist() == [10 * 60 + 32]
    assert m.cells_of([[1.75, 2.05], [2.0, 0.5]]).tolist() == [10 * 60 + 32, -1]


def test_label_returns_each_feature_once_across_maps() -> None:
    q = LocalMapQueue(3)
    q.push(f(0.1, 2), [[1.05, 0.05], [2.05, 0.05]], (0.0, 0.0, 0.0))
    q.push(f(0.2), [[1.06, 0.04]], (0.5, 0.0, 0.0))  # the same world cell from another pose
    x, y = q.label(np.array([[1.05, 0.05]]), True)
    assert sorted(x[:, 0].tolist()) == pytest.approx([0.1, 0.2]) and y.tolist() == [True, True]
    x, y = q.label(np.array([[1.05, 0.05]]), False)  # already used
    assert x.shape == (0, 13) and y.shape == (0,)
    x, y = q.label(np.array([[2.05, 0.05], [9.0, 9.0]]), False)
    assert x[:, 0].tolist() == pytest.approx([0.1]) and y.tolist() == [False]
    assert q.n_unlabelled == 0


def test_queue_expiry_step_by_step() -> None:
    q = LocalMapQueue(2)
    q.push(f(0.1), [[1.05, 0.05]], (0.0, 0.0, 0.0))  # frame 0
    q.push(f(0.2), [[3.05, 0.05]], (0.0, 0.0, 0.0))  # frame 1
    assert len(q) == 2 and q.n_unlabelled == 2
    q.push(f(0.3), [[4.05, 0.05]], (0.0, 0.0, 0.0))  # frame 2: frame 0 drops out unlabelled
    assert len(q) == 2 and q.n_unlabelled == 2 and q.frames_pushed == 3
    assert q.label(np.array([[1.05, 0.05]]), True)[0].shape[0] == 0
    assert q.label(np.array([[3.05, 0.05]]), True)[0][:, 0].tolist() == pytest.approx([0.2])
    q.push(f(0.4), [[5.05, 0.05]], (0.0, 0.0, 0.0))  # frame 1 (labelled) drops out
    assert [m.frame_index for m in q] == [2, 3]


def test_tags_travel_with_features() -> None:
    q = LocalMapQueue()
    q.push(f(0.1, 2), [[1.05, 0.05], [1.15, 0.05]], (0.0, 0.0, 0.0), tags=[4, 7])
    _, tags = q.label_with_tags(np.array([[1.15, 0.05]]), True)
    assert tags.tolist() == [7]


def test_errors_name_the_parameter() -> None:
    with pytest.raises(InvalidParameterError, match="size"):
        LocalMapQueue(0)
    with pytest.raises(InvalidParameterError, match="side_m"):
        LocalMapQueue(side_m=6.05)
    with pytest.raises(ShapeError, match="centres_xy_m"):
        LocalMap.build(f(0.1, 2), [[0.0, 0.0]], (0.0, 0.0, 0.0))
    with pytest.raises(ShapeError, match="cells_world_xy_m"):
        LocalMapQueue().label(np.zeros(3), True)
    with pytest.raises(InvalidParameterError, match="pose"):
        LocalMap.build(f(0.1), [[0.0, 0.0]], (0.0, float("nan"), 0.0))
