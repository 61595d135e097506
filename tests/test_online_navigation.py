"""afford.online.run_navigation end to end on the fake world and camera (tests/online_fakes)."""

from __future__ import annotations

import numpy as np
import pytest

from afford.exceptions import InvalidParameterError
from afford.learn import OnlineTraversability
from afford.online import run_navigation
from afford.online.navigation import pixel_patch_rows
from online_fakes import FakeCamera, fake_patch_features, grass_ring_world, log_world

RUN = {"max_sim_time_s": 90.0, "give_up_after_s": 25.0, "terrain": object(), "patch_features": fake_patch_features}


def test_learning_reaches_a_goal_in_tall_grass_that_conventional_cannot() -> None:
    world = grass_ring_world()
    conventional = run_navigation(world, FakeCamera(world), "conventional", **RUN)
    assert not conventional.reached and conventional.reason == "no_path"
    assert conventional.final_goal_distance_m > 3.0  # it never entered the ring
    model = OnlineTraversability()
    learning = run_navigation(world, FakeCamera(world), "learning", model, snapshot_times_s=(0.0, 10.0), **RUN)
    assert learning.reached and learning.reason == "reached" and learning.final_goal_distance_m < 0.7
    assert learning.interactions == 0
    # It learned grass from driving through it: labelled features include tall grass (truth 1).
    assert set(np.unique(learning.labelled_truth[learning.labelled_traversable]).tolist()) >= {0, 1}
    assert model.n_seen_ == learning.n_labelled > 0
    assert len(learning.snapshots) == 2 and (learning.snapshots[0].patch_labels == -1).all()
    assert (learning.snapshots[1].patch_labels == 1).any()
    assert learning.trajectory_xy_m.shape == (learning.frames + 1, 2)
    assert learning.summary()["interactions"] == 0


def test_learning_bumps_a_log_once_then_goes_round() -> None:
    world = log_world()
    conventional = run_navigation(world, FakeCamera(world), "conventional", **RUN)
    assert conventional.reached and conventional.interactions == 0
    model = OnlineTraversability()
    learning = run_navigation(world, FakeCamera(world), "learning", model, **RUN)
    assert learning.reached and 1 <= learning.interactions <= 3
    assert learning.events[0]["kind"] == "bumper"
    # The bump gave non-traversable labels (the fake's coarse patches mix log and ground, so
    # their truth tags need not be "log") and a non-traversable cluster.
    assert not learning.labelled_traversable.all() and not model.cluster_traversable_.all()


def test_pixel_patch_rows() -> None:
    # 2 x 2 patches of 12 on 24 x 30, centred as the features cut them: columns 3..27.
    rows = pixel_patch_rows((24, 30), np.array([3, 0]))
    assert rows[0, 3] == 1 and rows[12, 15] == 0 and rows[0, 15] == -1
    assert (rows[:, :3] == -1).all() and (rows[:, 27:] == -1).all()


def test_pixel_patch_rows_agree_with_the_feature_kernel() -> None:
    # A frame whose every patch is kept: each pixel's patch has the centre the kernel reports.
    from afford import features

    h, w = 36, 40
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    points = np.stack([xx, yy, np.zeros_like(xx)], axis=-1)
    out = features.patches(points, np.ones((h, w), bool), np.zeros((h, w), np.float32))
    index = out.rows.astype(np.int64) * out.grid_shape[1] + out.cols
    rows = pixel_patch_rows((h, w), index)
    assert features.patch_grid(h, w) == (*out.grid_shape, *out.grid_offset)
    for k in range(len(index)):
        mine = rows == k
        assert np.allclose([xx[mine].mean(), yy[mine].mean()], out.centers_xy[k])


def test_mode_errors() -> None:
    world = log_world()
    with pytest.raises(InvalidParameterError, match="mode"):
        run_navigation(world, FakeCamera(world), "greedy", **RUN)
    with pytest.raises(InvalidParameterError, match="classifier"):
        run_navigation(world, FakeCamera(world), "learning", None, **RUN)


def test_poses_given_as_mappings() -> None:
    """The world may report poses as dicts with named fields."""
    from online_fakes import FakeWorld

    class DictWorld(FakeWorld):
        def step(self, v_m_s: float, omega_rad_s: float, duration_s: float) -> dict:
            r = super().step(v_m_s, omega_rad_s, duration_s)
            r["pose"] = dict(zip(("x", "y", "z", "yaw", "pitch", "roll"), r["pose"]))
            r["localized_pose"] = dict(zip(("x", "y", "yaw"), r["localized_pose"]))
            return r

    base = log_world()
    world = DictWorld(base.classes, start=base.start, goal=base.goal, origin_m=base.origin_m)
    world.goal = {"x": 9.0, "y": 0.0}  # type: ignore[assignment]
    result = run_navigation(world, FakeCamera(world), "conventional", max_sim_time_s=3.0, terrain=object(),
                            patch_features=fake_patch_features)
    assert result.frames == 6 and result.trajectory_xy_m[-1, 0] > 1.5
