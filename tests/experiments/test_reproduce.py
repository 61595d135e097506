"""Small, fast versions of the seed-000 experiments: report fields and files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import afford

from afford.cli import main
from afford.experiments._common import pct
from afford.learn import ProtocolConfig
from afford.sim import ACTIONS

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def traversability(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("trav")
    assert main(["reproduce", "traversability", "--out", str(out), "--episodes", "120", "--seed", "3"]) == 0
    return out


def test_traversability_report(traversability: Path) -> None:
    report = json.loads((traversability / "report.json").read_text())
    assert report["n_features"] == 35100
    assert report["episodes"] == {"relief": 40, "tuning": 40, "test": 40}
    assert report["episode_ranges"] == {"relief": [0, 40], "tuning": [40, 80], "test": [80, 120]}
    assert list(report["actions"]) == list(ACTIONS)
    # The reported rates are the test episodes' own: recompute them from the dataset.
    dataset = afford.data.open(traversability / "dataset")
    test = dataset.labels[80:120]
    for i, (name, a) in enumerate(report["actions"].items()):
        positive = float(test[:, i].mean())
        assert a["positive_rate"] == pytest.approx(positive)
        # The baseline predicts the training majority for every test episode.
        assert a["majority_baseline"] == pytest.approx(positive if a["train_positive_rate"] >= 0.5 else 1 - positive)
        assert 0.0 <= a["accuracy"] <= 1.0 and 0.0 <= a["balanced_accuracy"] <= 1.0
        # Accuracy is a whole number of the 40 test episodes right.
        assert a["accuracy"] * 40 == pytest.approx(round(a["accuracy"] * 40))
        assert isinstance(a["n_selected"], int) and 1 <= a["n_selected"] <= 35100
        assert a["selected_fraction"] == a["n_selected"] / 35100
        assert sum(a["group_fractions"].values()) == pytest.approx(1.0)
        assert set(a["group_fractions"]) == {"distance", "phi", "theta"}
        assert {"phi_deg", "theta_deg"} <= set(a["relevant_intervals"])
    timings = report["timings_s"]
    assert all(timings[k] > 0 for k in ("collect", "relief", "svm", "total"))
    assert timings["total"] >= timings["collect"] + timings["relief"] + timings["svm"]
    assert report["seed"] == 3 and report["versions"]["afford"] == afford.__version__
    assert report["config"]["protocol"] == ProtocolConfig().to_dict()
    assert report["config"]["dataset"]["dataset"]["episodes"] == 120 and report["config"]["dataset"]["dataset"]["seed"] == 3
    econ = report["perceptual_economy"]["actions"]
    assert set(econ) == set(ACTIONS) and all(e["same_prediction_as_full_scan"] == 1.0 for e in econ.values())
    for png in ("relevant_grids.png", "range_image.png"):
        assert (traversability / png).read_bytes()[:8] == PNG
    md = (traversability / "report.md").read_text()
    # The table carries this run's figures, not only the paper's constants.
    for name, a in report["actions"].items():
        assert f"| {name} | {pct(a['accuracy'])} | {a['balanced_accuracy']:.3f} | {pct(a['majority_baseline'])} |" in md
    assert "## Targets" in md


def test_traversability_error_analysis(traversability: Path) -> None:
    report = json.loads((traversability / "report.json").read_text())
    errors = report["error_analysis"]
    for name, a in report["actions"].items():
        e = errors["by_contact"]["actions"][name]
        groups = e["by_contact"]
        assert sum(g["episodes"] for g in groups.values()) == report["episodes"]["test"]
        assert sum(g["errors"] for g in groups.values()) == e["errors"] == round((1 - a["accuracy"]) * report["episodes"]["test"])
        assert e["near_threshold"]["errors"] <= min(e["errors"], e["near_threshold"]["episodes"])
        assert all(g["successes"] <= g["episodes"] for g in groups.values())
        k = errors["kernel_svm_accuracy"][name]
        assert k is None or 0.0 <= k <= 1.0
    sens = errors["label_sensitivity"]
    assert sens["episodes"] + sens["skipped_overlapping"] == report["episodes"]["test"]
    assert set(sens["flip_rate"]) == set(ACTIONS)
    md = (traversability / "report.md").read_text()
    # The rendered tables carry the measured values, not a template.
    for name, a in report["actions"].items():
        e = errors["by_contact"]["actions"][name]
        near = e["near_threshold"]
        assert f"| {name} | {e['errors']} | {near['errors']} of {near['episodes']} |" in md
        assert f"| {name} | {pct(a['accuracy'])} |" in md
    assert "{" not in md


def test_label_sensitivity_is_zero_without_a_nudge_and_sees_a_large_one() -> None:
    from afford.experiments.traversability_errors import label_sensitivity
    from afford.sim import TraversabilityWorld

    worlds = [TraversabilityWorld.random(4, episode_id=i) for i in range(12)]
    scenes = [afford.Scene(objects=w.objects) for w in worlds]
    labels = np.array([[o.success for o in w.try_all_actions().values()] for w in worlds])
    still = label_sensitivity(scenes, labels, range(12), seed=4, position_sd_m=0.0, yaw_sd_rad=0.0)
    assert still["episodes"] == 12 and all(r == 0.0 for r in still["flip_rate"].values())
    shaken = label_sensitivity(scenes, labels, range(12), seed=4, position_sd_m=0.1, yaw_sd_rad=0.5)
    assert shaken["episodes"] + shaken["skipped_overlapping"] == 12
    assert max(shaken["flip_rate"].values()) > 0.0


def test_traversability_reuses_its_dataset(traversability: Path) -> None:
    manifest = (traversability / "dataset" / "manifest.jsonl").read_text()
    assert main(["reproduce", "traversability", "--out", str(traversability), "--episodes", "120", "--seed", "3"]) == 0
    assert (traversability / "dataset" / "manifest.jsonl").read_text() == manifest
    assert json.loads((traversability / "report.json").read_text())["timings_s"]["collect"] < 5.0


def test_wander(traversability: Path, tmp_path: Path) -> None:
    out = tmp_path / "wander"
    assert main(["reproduce", "wander", "--model", str(traversability), "--objects", "12", "--steps", "8", "--seed", "1", "--out", str(out)]) == 0
    w = json.loads((out / "wander.json").read_text())
    assert w["steps"] == 8 and [e["step"] for e in w["events"]] == list(range(8))
    events = w["events"]
    assert w["actual_success_rate"] == sum(e["success"] for e in events) / 8
    assert w["predicted_afforded_rate"] == sum(not e["random"] for e in events) / 8
    assert set(w["contacts"]) >= {"box", "sphere", "upright_cylinder", "lying_cylinder"}
    assert w["stalls"] == sum(not e["success"] for e in events)
    assert w["random_actions"] == sum(e["random"] for e in events)
    # The controller of Figure 3: the first action in priority order predicted afforded, else a
    # random one when none is.
    for e in events:
        queried = [a for a in ACTIONS if a in e["predictions"]]
        if e["random"]:
            assert queried == list(ACTIONS) and not any(e["predictions"].values()), e
        else:
            assert queried == list(ACTIONS[: len(queried)]) and queried[-1] == e["action"], e
            assert e["predictions"][e["action"]] and not any(e["predictions"][a] for a in queried[:-1]), e
    assert (out / "trajectory.png").read_bytes()[:8] == PNG
    wander_md = (out / "report.md").read_text()
    assert f"| executed actions that succeeded | {pct(w['actual_success_rate'])} " in wander_md
    verdict = "Met:" if w["actual_success_rate"] >= w["target"]["actual_success_rate"] else "Missed:"
    assert f"{verdict} {pct(w['actual_success_rate'])}" in wander_md and "{" not in wander_md
    # The evaluation's copy-of-the-world outcome is the executed one (the world is deterministic).
    assert all(e["success"] == e["afforded"][e["action"]] for e in w["events"])
    assert w["dead_end_policy"] == "relocate" and w["relocations"] == len(w["relocation_steps"]) <= w["dead_end_steps"]
    assert set(w["classifier_accuracy"]) == set(ACTIONS)


def test_wander_dead_end_policies(traversability: Path, tmp_path: Path) -> None:
    """A tight room traps the robot: staying there fails every later step, relocating does not."""
    from afford.experiments.wander import run_wander

    common = dict(objects=6, steps=25, seed=2, room_half_m=1.6, progress=False)
    stay = run_wander(traversability, tmp_path / "stay", dead_end="stay", **common)
    moved = run_wander(traversability, tmp_path / "moved", dead_end="relocate", **common)
    assert stay["dead_end_steps"] > 0 and stay["relocations"] == 0
    first = stay["first_dead_end_step"]
    assert not any(e["success"] for e in stay["events"][first:])
    assert moved["relocations"] > 0
    after = [e for e in moved["events"] if e["step"] - 1 in moved["relocation_steps"]]
    assert after and all(any(e["afforded"].values()) for e in after)
    with pytest.raises(afford.InvalidParameterError, match="dead_end"):
        run_wander(traversability, tmp_path / "bad", dead_end="teleport", **common)
    with pytest.raises(afford.InvalidParameterError, match="objects = -1"):
        run_wander(traversability, tmp_path / "bad", **{**common, "objects": -1})
    with pytest.raises(afford.InvalidParameterError, match="room_half_m"):
        run_wander(traversability, tmp_path / "bad", **{**common, "room_half_m": float("nan")})


def test_apertures(traversability: Path, tmp_path: Path) -> None:
    out = tmp_path / "ap"
    assert main(["reproduce", "apertures", "--model", str(traversability), "--out", str(out)]) == 0
    r = json.loads((out / "report.json").read_text())
    assert len(r["sweeps"]) == 3
    for s in r["sweeps"]:
        widths = np.asarray(s["widths_m"])
        assert len(widths) == len(s["predicted"]) == len(s["actual"])
        assert s["actual"][0] is False and s["actual"][-1] is True  # 0.1 m blocks, 1.0 m passes
        # Physics: no gap narrower than the robot lets it through, so the actual flip is wider.
        assert not any(np.asarray(s["actual"])[widths < r["robot_width_m"]])
        assert s["actual_flip_width_m"] >= r["robot_width_m"]
        assert s["agreement"] == np.mean(np.asarray(s["predicted"]) == np.asarray(s["actual"]))
    assert (out / "apertures.png").read_bytes()[:8] == PNG


def test_generalization(tmp_path: Path) -> None:
    out = tmp_path / "gen"
    assert main(["reproduce", "generalization", "--out", str(out), "--per-kind", "16"]) == 0
    r = json.loads((out / "report.json").read_text())
    assert len(r["cases"]) == 16 and r["cases"][0]["training_kinds"] == []
    kinds = {"box", "sphere", "upright_cylinder", "lying_cylinder"}
    assert all(set(c["accuracy"]) == kinds for c in r["cases"])
    assert r["cases"][0]["accuracy"]["box"] == 1.0 and r["cases"][0]["accuracy"]["sphere"] == 0.0
    md = (out / "report.md").read_text()
    # Each case's row carries its measured accuracies.
    rows = {line.split("|")[1].strip(): line for line in md.splitlines() if line.startswith("| ") and line[2].isdigit()}
    for c in r["cases"]:
        assert all(f"{100 * c['accuracy'][k]:.1f} (" in rows[str(c["case"])] for k in kinds), c["case"]
    assert "{" not in md
    assert r["cases"][0]["constant_prediction"] is False
    for c in r["cases"]:
        for kind, thirds in c["errors_by_height"].items():
            # The thirds partition the test episodes, and their errors add up to the accuracy.
            assert sum(t["episodes"] for t in thirds) == r["test_per_kind"]
            wrong = sum(t["error"] * t["episodes"] for t in thirds)
            assert abs(wrong - (1 - c["accuracy"][kind]) * r["test_per_kind"]) < 1e-6


def test_errors_by_height_splits_in_thirds() -> None:
    from afford.experiments.generalization import errors_by_height

    heights = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    wrong = np.array([True, True, False, False, False, True])
    thirds = errors_by_height(wrong, heights)
    assert [t["episodes"] for t in thirds] == [2, 2, 2]
    assert [t["error"] for t in thirds] == [1.0, 0.0, 0.5]
    assert thirds[0]["height_m"] == [0.1, 0.2]
