"""afford.online planning and cost maps: A* through the binding, fallbacks, overrides."""

from __future__ import annotations

import numpy as np
import pytest

from afford.exceptions import InvalidParameterError, ShapeError
from afford.learn import OnlineTraversability
from afford.online import (
    CostConfig,
    ElevationMap,
    ExperienceMap,
    PredictionMap,
    PurePursuit,
    StuckRecovery,
    WorldGrid,
    conventional_cost,
    learning_cost,
    plan_grid_path,
    plan_to_goal,
)
from afford.online.maps import NOT_PREDICTED

INF = np.float32(np.inf)


def test_plan_grid_path_goes_through_the_gap() -> None:
    cost = np.ones((9, 9), dtype=np.float32)
    cost[:, 4] = INF
    cost[6, 4] = 1.0
    path = plan_grid_path(cost, (0, 0), (8, 0))
    assert path is not None and path.dtype == np.int64 and path.shape[1] == 2
    assert [4, 6] in path.tolist() and path[0].tolist() == [0, 0] and path[-1].tolist() == [8, 0]
    cost[6, 4] = INF
    assert plan_grid_path(cost, (0, 0), (8, 0)) is None


def test_plan_grid_path_errors() -> None:
    cost = np.ones((3, 3), dtype=np.float32)
    with pytest.raises(InvalidParameterError, match="start_cell"):
        plan_grid_path(cost, (-1, 0), (2, 2))
    with pytest.raises(InvalidParameterError, match="goal"):
        plan_grid_path(cost, (0, 0), (3, 0))
    cost[1, 2] = np.nan
    with pytest.raises(InvalidParameterError, match=r"cost\[1, 2\]"):
        plan_grid_path(cost, (0, 0), (2, 2))
    with pytest.raises(ShapeError):
        plan_grid_path(np.ones(4), (0, 0), (1, 0))


GRID = WorldGrid((0.0, 0.0), 0.1, (40, 60))


def wall_elevation(height_m: float = 0.6) -> ElevationMap:
    """A tall structure (e.g. grass) across the grid at x = 3.0 .. 3.3 m."""
    e = ElevationMap(GRID)
    xs = np.arange(30, 33)
    ys = np.arange(40)
    xx, yy = np.meshgrid(xs, ys)
    centres = GRID.centre_of(xx.ravel(), yy.ravel())
    points = np.column_stack([centres, np.zeros(len(centres))])[None]
    assert e.update(points, np.ones(points.shape[:2], bool), np.full(points.shape[:2], height_m)) == 120
    return e


def test_conventional_cost_blocks_tall_cells_with_inflation() -> None:
    cost = conventional_cost(wall_elevation(), ExperienceMap(GRID))
    assert np.isinf(cost[:, 30:33]).all()
    # Inflation by the half-width 0.35 m: 3 cells either side, not 4.
    assert np.isinf(cost[:, 27]).all() and np.isfinite(cost[:, 26]).all()
    assert plan_to_goal(cost, GRID, (1.0, 2.0), (5.0, 2.0)).reaches_goal is False
    low = conventional_cost(wall_elevation(0.1), ExperienceMap(GRID))
    assert np.isfinite(low).all()


def test_plan_to_goal_falls_back_to_the_nearest_reachable_cell() -> None:
    cost = conventional_cost(wall_elevation(), ExperienceMap(GRID))
    plan = plan_to_goal(cost, GRID, (1.0, 2.0), (5.0, 2.0))
    assert not plan.reaches_goal
    assert plan.waypoints_xy_m[-1, 0] == pytest.approx(2.65) and plan.waypoints_xy_m[-1, 1] == pytest.approx(2.05)


def test_a_robot_at_a_wall_does_not_creep_into_it() -> None:
    # The robot stands at the wall's inflated edge: the disc cleared round it reaches into
    # the wall, but the fallback target stays the free cell nearest the goal, where it is.
    cost = conventional_cost(wall_elevation(), ExperienceMap(GRID))
    for x in (2.65, 2.75):
        plan = plan_to_goal(cost, GRID, (x, 2.05), (5.0, 2.0))
        assert not plan.reaches_goal
        assert plan.waypoints_xy_m[-1, 0] <= 2.65 + 1e-9, plan.waypoints_xy_m


def test_plan_to_goal_clears_the_cells_under_the_robot() -> None:
    cost = np.ones(GRID.shape, dtype=np.float32)
    cost[18:23, 8:13] = INF  # the robot sits in an inflated margin
    plan = plan_to_goal(cost, GRID, (1.05, 2.05), (5.0, 2.0))
    assert plan.reaches_goal and plan.waypoints_xy_m[-1].tolist() == pytest.approx([5.05, 2.05])


class Votes:
    """A classifier stand-in with fixed cell votes."""

    def __init__(self, vote: int) -> None:
        self.vote = vote

    def predict_cells(self, x: np.ndarray, cells: np.ndarray, n_cells: int) -> np.ndarray:
        return np.full(n_cells, self.vote, dtype=np.int8)


def predicted(vote: int, elevation: ElevationMap) -> PredictionMap:
    p = PredictionMap(GRID)
    h, w = 40, 3
    centres = GRID.centre_of(*np.meshgrid(np.arange(30, 33), np.arange(40)))
    points = np.column_stack([centres, np.zeros(len(centres))]).reshape(h, w, 3)
    p.update(Votes(vote), np.zeros((1, 13)), np.zeros((h, w), dtype=np.int64), points, np.ones((h, w), bool))
    return p


def test_learning_cost_overrides_range_obstacles() -> None:
    e, x = wall_elevation(), ExperienceMap(GRID)
    config = CostConfig(unknown_cost=4.0)
    free = learning_cost(e, predicted(1, e), x, config)
    assert (free[:, 30:33] == 1.0).all() and np.isfinite(free).all()
    blocked = learning_cost(e, predicted(0, e), x, config)
    assert np.isinf(blocked[:, 27:36]).all() and np.isfinite(blocked[:, 26]).all()
    unknown = learning_cost(e, predicted(-1, e), x, config)
    assert (unknown[:, 30:33] == 4.0).all() and (unknown[:, 26] == 1.0).all()
    # Never predicted but tall: unknown, passable at the penalty.
    none = learning_cost(e, PredictionMap(GRID), x, config)
    assert (none[:, 30:33] == 4.0).all()
    assert (PredictionMap(GRID).label == NOT_PREDICTED).all()


def test_experience_blocks_in_both_modes() -> None:
    e, x = ElevationMap(GRID), ExperienceMap(GRID)
    assert x.mark_blocked([[2.05, 2.05], [2.05, 2.05], [99.0, 0.0]]) == 1
    for cost in (conventional_cost(e, x), learning_cost(e, predicted(1, e), x)):
        assert np.isinf(cost[20, 20]) and np.isinf(cost[20, 23]) and np.isfinite(cost[20, 24])


def test_prediction_map_with_the_real_classifier() -> None:
    ground = np.r_[[1, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 0, 0]].astype(np.float32)
    trunk = np.r_[[0, 0, 0, 0, 1], [0, 0, 0, 1, 0, 0, 0, 0]].astype(np.float32)
    model = OnlineTraversability().partial_fit([ground, trunk], [1, 0])
    p = PredictionMap(GRID)
    points = np.array([[[0.05, 0.05, 0], [0.15, 0.05, 0], [1.05, 1.05, 0]]], dtype=np.float32)
    rows = np.array([[0, 0, 1]])
    assert p.update(model, np.stack([ground, trunk]), rows, points, np.ones((1, 3), bool)) == 3
    assert p.label[0, 0] == 1 and p.label[0, 1] == 1 and p.label[10, 10] == 0


def test_pure_pursuit_and_recovery() -> None:
    follower = PurePursuit(max_speed_m_s=0.5)
    path = np.column_stack([np.linspace(0, 5, 51), np.zeros(51)])
    v, omega = follower.command(path, (0.0, 0.0, 0.0))
    assert v > 0.4 and omega == pytest.approx(0.0, abs=1e-9)
    v, omega = follower.command(path, (0.0, 0.3, 0.0))  # left of the path: turn right
    assert v > 0 and omega < 0
    v, omega = follower.command(path, (0.0, 0.0, np.pi))  # facing away: turn on the spot
    assert v == 0 and abs(omega) == 1.0
    r = StuckRecovery(distance_m=0.5)
    r.start((1.0, 0.0, 0.0))
    assert r.active and r.command((1.0, 0.0, 0.0), 0.5) == (-0.3, 0.0)
    assert r.command((0.45, 0.0, 0.0), 0.5) is None and not r.active


def test_elevation_keeps_the_highest_observation() -> None:
    e = ElevationMap(GRID)
    points = np.array([[[1.05, 1.05, 0.0], [1.06, 1.04, 0.0], [2.05, 2.05, 0.0]]])
    assert e.update(points, np.ones((1, 3), bool), np.array([[0.5, 0.7, 0.1]])) == 2
    assert e.height_m[10, 10] == pytest.approx(0.7) and e.height_m[20, 20] == pytest.approx(0.1)
    # A later frame sees the first cell lower (between the stems): the highest stays; a higher
    # one raises it.
    assert e.update(points[:, :1], np.ones((1, 1), bool), np.array([[0.05]])) == 1
    assert e.height_m[10, 10] == pytest.approx(0.7) and e.height_m[20, 20] == pytest.approx(0.1)
    assert e.update(points[:, :1], np.ones((1, 1), bool), np.array([[0.9]])) == 1
    assert e.height_m[10, 10] == pytest.approx(0.9)
    assert np.isnan(e.height_m[0, 0])
    # Invalid pixels and points off the grid are ignored.
    assert e.update(np.array([[[1.05, 1.05, 0], [99.0, 0, 0]]]), np.array([[False, True]]), np.ones((1, 2))) == 0


def test_points_are_registered_with_the_localized_pose() -> None:
    from afford import _core

    true6 = (1.0, 2.0, 0.0, 0.0, 0.0, 0.0)
    points = np.array([[[3.0, 2.0, 0.4]]], dtype=np.float32)  # 2 m ahead of the true pose
    # The robot believes it is at (1, 2.5) facing +y: the point is 2 m ahead of that belief.
    out = _core.reregister(points, true6, (1.0, 2.5, np.pi / 2))
    assert out[0, 0].tolist() == pytest.approx([1.0, 4.5, 0.4], abs=1e-6)
