"""Seed 003 end to end on the real world and camera, kept short: determinism and the report."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from afford.camera import StereoCamera
from afford.experiments.online_traversability import run_online_traversability
from afford.learn import OnlineTraversability
from afford.online import run_navigation
from afford.sim import OutdoorWorld


class Threads:
    """The camera with a fixed rayon thread count."""

    def __init__(self, camera: StereoCamera, threads: int) -> None:
        self.camera, self.threads = camera, threads

    def render(self, terrain: Any, pose: Any, frame_index: int) -> Any:
        return self.camera.render(terrain, pose, frame_index, threads=self.threads)


def _run(threads: int) -> Any:
    world = OutdoorWorld(scenario="obstacles", seed=3)
    return run_navigation(world, Threads(StereoCamera(seed=3), threads), "learning", OnlineTraversability(), max_sim_time_s=15.0)


def test_a_learning_run_is_bit_identical_whatever_the_thread_count() -> None:
    one, two = _run(1), _run(2)
    assert one.frames == two.frames > 0
    assert np.array_equal(one.trajectory_xy_m, two.trajectory_xy_m)
    assert np.array_equal(one.labelled_features, two.labelled_features)
    assert np.array_equal(one.labelled_traversable, two.labelled_traversable)
    assert one.events == two.events
    assert one.n_labelled > 0


def test_a_short_experiment_writes_the_report(tmp_path: Path) -> None:
    run_online_traversability(tmp_path, seeds=2, scenarios=("obstacles",), max_sim_time_s=20.0, progress=False)
    report = json.loads((tmp_path / "report.json").read_text())
    for mode in ("conventional", "learning"):
        runs = report["navigation"]["obstacles"][mode]
        assert [r["seed"] for r in runs] == [0, 1]
        assert {"reached", "path_length_m", "sim_time_s", "stalls", "interactions"} <= set(runs[0])
    assert {"tpr_at_fpr_0.10", "auc", "curves", "unfiltered", "by_scenario"} <= set(report["roc"])
    for name in ("report.md", "roc.png", "trajectories.png", "patches.png"):
        assert (tmp_path / name).stat().st_size > 0
