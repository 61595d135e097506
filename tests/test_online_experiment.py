"""afford.experiments.online_traversability on the fakes: report fields, figures, CLI wiring."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import afford
from afford.cli import build_parser
from afford.experiments.online_traversability import filter_label_noise, roc_evaluation, run_online_traversability
from online_fakes import FakeCamera, fake_patch_features, fake_world

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("online")
    run_online_traversability(
        out, seeds=2, max_sim_time_s=40.0, give_up_after_s=12.0, snapshot_times_s=(0.0, 8.0),
        world_factory=fake_world, camera_factory=lambda seed: FakeCamera(seed=seed),
        terrain_factory=lambda arrays: arrays["fake_world"], patch_features=fake_patch_features, progress=False,
    )
    return out


def test_report_fields(report_dir: Path) -> None:
    report = json.loads((report_dir / "report.json").read_text())
    assert set(report) >= {"roc", "navigation", "clusters", "timings_s", "config", "seeds", "versions"}
    roc = report["roc"]
    assert {"tpr_at_fpr_0.10", "auc", "curves"} <= set(roc)
    assert 0.0 <= roc["auc"] <= 1.0 and 0.0 <= roc["tpr_at_fpr_0.10"] <= 1.0
    assert [c["n_train"] for c in roc["curves"]] == sorted(c["n_train"] for c in roc["curves"])
    assert "held-out seeds [1]" in roc["split"]
    assert set(report["navigation"]) == {"tall_grass", "obstacles"}
    for scenario in ("tall_grass", "obstacles"):
        assert set(report["navigation"][scenario]) == {"conventional", "learning"}
        for runs in report["navigation"][scenario].values():
            assert [r["seed"] for r in runs] == [0, 1]
            for r in runs:
                assert {"reached", "path_length_m", "sim_time_s", "stalls", "interactions"} <= set(r)
    nav = report["navigation"]
    assert all(r["reached"] for r in nav["tall_grass"]["learning"])
    assert not any(r["reached"] for r in nav["tall_grass"]["conventional"])
    assert all(r["reached"] for r in nav["obstacles"]["conventional"])
    assert [e["seed"] for e in report["clusters"]["tall_grass"]] == [0, 1]
    assert report["seeds"] == [0, 1] and "afford" in report["versions"]
    for png in ("roc.png", "trajectories.png", "patches.png"):
        assert (report_dir / png).read_bytes()[:8] == PNG
    md = (report_dir / "report.md").read_text()
    # The measured headline and the reach counts, as the report gives them (not the paper's constant).
    assert f"Ours: {roc['tpr_at_fpr_0.10']:.3f} filtered" in md
    for scenario, modes in nav.items():
        for mode, runs in modes.items():
            assert f"| {scenario} | {mode} | {sum(r['reached'] for r in runs)}/{len(runs)} |" in md
    # Conventional never reaches the grass-ring goal: the renderer names that missed target with the runs.
    assert "tall_grass learning: reached" not in md
    assert "- only 2 seed(s)" in md
    # The summary counts what the runs say.
    for scenario, modes in report["summary"].items():
        for mode, entry in modes.items():
            assert entry["reached"] == sum(r["reached"] for r in nav[scenario][mode]) and entry["runs"] == 2
    assert report["config"]["queue_size"] == 50


def test_seed_offsets_the_seeds(tmp_path: Path) -> None:
    report = run_online_traversability(
        tmp_path, seeds=2, seed=7, scenarios=("obstacles",), max_sim_time_s=8.0, give_up_after_s=5.0, snapshot_times_s=(),
        world_factory=fake_world, camera_factory=lambda seed: FakeCamera(seed=seed),
        terrain_factory=lambda arrays: arrays["fake_world"], patch_features=fake_patch_features, progress=False,
    )
    assert report["seeds"] == [7, 8]
    assert report["roc"]["split"] == "train on seeds [7], test on held-out seeds [8]"
    assert [r["seed"] for r in report["navigation"]["obstacles"]["learning"]] == [7, 8]
    with pytest.raises(afford.InvalidParameterError, match="seed"):
        run_online_traversability(tmp_path, seeds=[1, 2], seed=3, progress=False)
    with pytest.raises(afford.InvalidParameterError, match="seed"):
        run_online_traversability(tmp_path, seeds=2, seed=-1, progress=False)


def test_the_renderer_reads_its_reach_targets_from_targets() -> None:
    from afford.experiments import online_traversability_report as rep

    runs = [{"seed": 0, "reached": True, "reason": "reached", "sim_time_s": 10.0, "final_goal_distance_m": 0.1, "path_length_m": 5.0,
             "stalls": 0, "interactions": 0}]
    report = {"roc": {"split": "s", "n_train": 1, "n_test": 1, "tpr_at_fpr_0.10": 0.99, "auc": 0.99, "curves": [],
                      "unfiltered": {"n_train": 1, "n_test": 1, "curves": [], "tpr_at_fpr_0.10": 0.9}, "by_scenario": {}},
              "seeds": list(range(10)), "label_agreement": {"n": 0}, "clusters": {},
              "navigation": {"tall_grass": {"conventional": runs}}, "timings_s": {"navigation": 1.0, "roc": 1.0, "total": 2.0}}
    # One conventional run through the grass: more than the 10 % the target allows.
    assert "- tall_grass conventional: reached in 100% of runs, target <= 10%." in rep.render_markdown(report)
    old = rep.TARGETS["tall_grass"]["conventional_max_reached_fraction"]
    try:
        rep.TARGETS["tall_grass"]["conventional_max_reached_fraction"] = 1.0
        assert "All targets met." in rep.render_markdown(report)
    finally:
        rep.TARGETS["tall_grass"]["conventional_max_reached_fraction"] = old


def test_roc_evaluation_separable_data() -> None:
    rng = np.random.default_rng(0)

    def sample(n: int, trav: bool) -> np.ndarray:
        f = np.zeros((n, 13), np.float32)
        f[:, 0 if trav else 4] = 1
        f[:, 5 if trav else 12] = 1
        return f + rng.random((n, 13)).astype(np.float32) * 0.01

    x = np.concatenate([sample(50, True), sample(50, False)])
    y = np.r_[np.ones(50, bool), np.zeros(50, bool)]
    order = rng.permutation(100)
    roc = roc_evaluation((x[order], y[order]), (x, y, np.where(y, 0, 3)), fractions=(0.5, 1.0))
    assert roc["auc"] == pytest.approx(1.0) and roc["tpr_at_fpr_0.10"] == pytest.approx(1.0)
    assert len(roc["curves"]) == 2 and roc["curves_truth"][-1]["auc"] == pytest.approx(1.0)


def test_cli_has_the_subcommand() -> None:
    args = build_parser().parse_args(["reproduce", "online-traversability", "--out", "x", "--seeds", "3"])
    assert args.seeds == 3 and args.seed == 0 and args.run.__name__ == "_reproduce_online_traversability"
    assert build_parser().parse_args(["reproduce", "online-traversability", "--out", "x", "--seed", "20"]).seed == 20


def test_one_seed_is_refused_before_any_run(tmp_path: Path) -> None:
    # The ROC tests on held-out seeds; with one seed there are none.
    with pytest.raises(afford.InvalidParameterError, match="seeds"):
        run_online_traversability(
            tmp_path, seeds=[4], scenarios=("obstacles",), max_sim_time_s=30.0, give_up_after_s=10.0, snapshot_times_s=(),
            world_factory=fake_world, camera_factory=lambda seed: FakeCamera(seed=seed),
            terrain_factory=lambda arrays: arrays["fake_world"], patch_features=fake_patch_features, progress=False,
        )


def test_label_noise_filter_drops_disagreeing_rows_and_sets_no_label() -> None:
    x = np.arange(12, dtype=np.float32).reshape(6, 2)
    y = np.array([True, True, False, False, True, False])
    truth = np.array([0, 3, 3, 1, 5, 4])  # ground, log, log, tall grass, sky, tree
    fx, fy, ft = filter_label_noise(x, y, truth)
    assert fy.tolist() == [True, False, False] and ft.tolist() == [0, 3, 4]
    assert fx.tolist() == [x[0].tolist(), x[2].tolist(), x[5].tolist()]
