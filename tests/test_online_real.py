"""Seed 003 end to end on the real world and camera, kept short: determinism and the report."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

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
        for r in runs:
            # A run stops at the first frame at or past 20 s (earlier only when it ends otherwise),
            # one frame per 0.5 s, driving at 0.5 m/s at most.
            assert 0.0 < r["sim_time_s"] < 20.5 and (r["reason"] != "timeout" or r["sim_time_s"] >= 20.0)
            assert r["frames"] == round(r["sim_time_s"] / 0.5)
            assert 0.0 < r["path_length_m"] <= 0.5 * r["sim_time_s"] + 0.2
            assert r["interactions"] == r["stalls"] + r["bumps"] == len(r["events"])
            assert r["reached"] == (r["reason"] == "reached")
            assert r["labelled_traversable"] <= r["labelled_features"]
        assert sum(r["labelled_features"] for r in runs) > 0
    roc = report["roc"]
    assert roc["split"] == "train on seeds [0], test on held-out seeds [1]"
    assert roc["n_train"] > 0 and roc["n_test"] > 0 and 0.5 < roc["auc"] <= 1.0
    assert roc["tpr_at_fpr_0.10"] == roc["curves"][-1]["tpr_at_fpr_0.10"]
    assert roc["unfiltered"]["n_train"] >= roc["n_train"]
    assert set(roc["by_scenario"]) == {"obstacles"}
    for name in ("report.md", "roc.png", "trajectories.png", "patches.png"):
        assert (tmp_path / name).stat().st_size > 0


@pytest.mark.slow
def test_seed_003_headline_conventional_stuck_in_tall_grass_learning_through() -> None:
    # The paper's Fig. 5 outcome on the real world and camera (seed 0, as in the report).
    results = {}
    for mode in ("conventional", "learning"):
        world = OutdoorWorld(scenario="tall_grass", seed=0)
        model = OnlineTraversability() if mode == "learning" else None
        results[mode] = run_navigation(world, StereoCamera(seed=0), mode, model)
    conventional, learning = results["conventional"], results["learning"]
    assert not conventional.reached and conventional.final_goal_distance_m > 1.0
    assert learning.reached and learning.final_goal_distance_m < 1.0
    assert learning.n_labelled > conventional.n_labelled > 0
