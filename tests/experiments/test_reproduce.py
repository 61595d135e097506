"""Small, fast versions of the seed-000 experiments: report fields and files."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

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
    met = w["actual_success_rate"] >= w["target"]["actual_success_rate"] and w["longest_failure_streak"] <= 10
    assert f"{'Met' if met else 'Missed'}: {pct(w['actual_success_rate'])}" in wander_md and "{" not in wander_md
    # The evaluation's copy-of-the-world outcome is the executed one (the world is deterministic).
    assert all(e["success"] == e["afforded"][e["action"]] for e in w["events"])
    # The paper's set-up by default: no relocation, the paper's controller.
    assert w["dead_end_policy"] == "stay" and w["relocations"] == 0 and w["controller"] == "paper"
    assert w["target"] == {"actual_success_rate": 0.90, "longest_failure_streak": 10}
    assert set(w["classifier_accuracy"]) == set(ACTIONS)
    # Streak and instances recomputed from the events.
    streak = run = 0
    for e in events:
        run = 0 if e["success"] else run + 1
        streak = max(streak, run)
    assert w["longest_failure_streak"] == streak
    assert sum(w["instances"].values()) == sum(e["instance"] is not None for e in events)
    assert w["instances"]["none_afforded"] == w["random_actions"]


def test_instance_kinds_and_failure_streaks() -> None:
    from afford.experiments.wander import instance_kind, longest_failure_streak

    none = {a: False for a in ACTIONS}
    base = {"random": False, "contacts": [], "predicted_full_scan": none}
    assert instance_kind({**base, "action": "left_30", "random": True}) == "none_afforded"
    assert instance_kind({**base, "action": "left_60"}) == "turn_afforded"
    assert instance_kind({**base, "action": "forward", "contacts": ["box"]}) == "forward_despite_contact"
    assert instance_kind({**base, "action": "forward"}) is None
    only_left_90 = {**none, "left_90": True}
    assert instance_kind({**base, "action": "left_90", "predicted_full_scan": only_left_90}) == "sharpest_only"
    # The sharpest turn chosen while the other sharp turn is also predicted afforded: not "only".
    both = {**only_left_90, "right_90": True}
    assert instance_kind({**base, "action": "left_90", "predicted_full_scan": both}) == "turn_afforded"
    assert longest_failure_streak([]) == 0
    assert longest_failure_streak([True, False, False, True, False, False, False]) == 3
    assert longest_failure_streak([False] * 4) == 4


def test_wander_remember_failures(traversability: Path, tmp_path: Path) -> None:
    """A failed action is not proposed again until the robot has moved (a success, or a failed
    action that still moved it 0.05 m or turned it 10 degrees); random draws avoid failed ones."""
    import math

    from afford.experiments.wander import run_wander

    w = run_wander(traversability, tmp_path / "rf", objects=6, steps=12, seed=2, room_half_m=1.6, remember_failures=True, progress=False)
    assert w["controller"] == "remember_failures" and w["target"]["actual_success_rate"] == 0.95
    failed: set[str] = set()
    for e in w["events"]:
        queried = [a for a in ACTIONS if a in e["predictions"]]
        assert not failed & set(queried), e
        assert queried == [a for a in ACTIONS if a not in failed][: len(queried)], e
        if e["random"]:
            assert e["action"] not in failed or failed == set(ACTIONS), e
        after = next((n["pose"] for n in w["events"] if n["step"] == e["step"] + 1), None)
        if after is None:
            break
        turn = abs(math.remainder(after[2] - e["pose"][2], 2 * math.pi))
        moved = math.dist(after[:2], e["pose"][:2]) >= 0.05 or turn >= math.radians(10.0)
        failed = set() if e["success"] or moved else failed | {e["action"]}
    with pytest.raises(afford.InvalidParameterError, match="remember_failures"):
        run_wander(traversability, tmp_path / "bad", steps=1, remember_failures="yes", progress=False)  # type: ignore[arg-type]


def test_wander_seeds_side_by_side(traversability: Path, tmp_path: Path) -> None:
    out = tmp_path / "seeds"
    assert main(["reproduce", "wander", "--model", str(traversability), "--objects", "4", "--steps", "2", "--seeds", "2",
                 "--seed", "4", "--out", str(out)]) == 0
    s = json.loads((out / "wander.json").read_text())
    assert s["seeds"] == [4, 5] and set(s["controllers"]) == {"paper", "remember_failures"}
    for controller, v in s["controllers"].items():
        runs = [json.loads((out / controller / f"seed_{k}" / "wander.json").read_text()) for k in (4, 5)]
        rates = [r["actual_success_rate"] for r in runs]
        assert v["success_rate_mean"] == pytest.approx(float(np.mean(rates)))
        assert v["success_rate_std"] == pytest.approx(float(np.std(rates, ddof=1)))
        assert v["longest_failure_streak"] == max(r["longest_failure_streak"] for r in runs)
        assert all(r["controller"] == controller and r["steps"] == 2 for r in runs)
    md = (out / "report.md").read_text()
    assert "paper's controller alone" in md and "remembered failures" in md and "{" not in md
    # Run again: the finished runs of the same set-up are reused, not re-run.
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("*/seed_*/wander.json")}
    assert len(stamps) == 4
    assert main(["reproduce", "wander", "--model", str(traversability), "--objects", "4", "--steps", "2", "--seeds", "2",
                 "--seed", "4", "--out", str(out)]) == 0
    assert {p: p.stat().st_mtime_ns for p in out.glob("*/seed_*/wander.json")} == stamps
    assert json.loads((out / "wander.json").read_text())["controllers"] == s["controllers"]


def test_wander_seeds_on_ray_are_the_local_runs(traversability: Path, tmp_path: Path) -> None:
    ray = pytest.importorskip("ray", reason="the 'ray' extra is not installed")
    from afford.experiments.wander import run_wander_seeds

    def run(out: Path, backend: str) -> dict[str, Any]:
        s = run_wander_seeds(traversability, out, seeds=2, first_seed=4, objects=4, steps=2, backend=backend, workers=2)
        return {c: [{k: v for k, v in r.items() if k != "seconds"} for r in s["controllers"][c]["runs"]] for c in s["controllers"]}

    started = not ray.is_initialized()
    try:
        on_ray = run(tmp_path / "ray", "ray")
    finally:
        if started and ray.is_initialized():
            ray.shutdown()
    assert on_ray == run(tmp_path / "local", "local")
    assert sorted(on_ray) == ["paper", "remember_failures"] and all(len(v) == 2 for v in on_ray.values())


def test_wander_dead_end_policies(traversability: Path, tmp_path: Path) -> None:
    """A tight room leads the robot into dead ends: staying leaves it to get out (or not) by
    itself, relocating lifts it out after each failure there."""
    from afford.experiments.wander import run_wander

    common = dict(objects=6, steps=25, seed=2, room_half_m=1.6, progress=False)
    stay = run_wander(traversability, tmp_path / "stay", dead_end="stay", **common)
    moved = run_wander(traversability, tmp_path / "moved", dead_end="relocate", **common)
    assert stay["dead_end_steps"] > 0 and stay["relocations"] == 0 and stay["dead_end_entries"] >= 1
    # No action succeeds from a dead end (the evaluation tried them all on a copy of the world).
    for run in (stay, moved):
        assert not any(e["success"] for e in run["events"] if not any(e["afforded"].values()))
    # The same room and draws up to the first dead end; from there every dead-end step is
    # followed by a relocation to a state some action can leave.
    assert moved["first_dead_end_step"] == stay["first_dead_end_step"]
    assert moved["relocations"] == moved["dead_end_steps"] > 0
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


def test_layouts_side_by_side_render_each_layouts_own_figures(traversability: Path) -> None:
    from afford.experiments.traversability import render_layouts_markdown

    report = json.loads((traversability / "report.json").read_text())
    assert report["layout"] == "balanced"
    other = json.loads(json.dumps(report))
    for a in other["actions"].values():
        a["accuracy"], a["positive_rate"] = 0.9375, 0.8125
    md = render_layouts_markdown({"balanced": report, "paper": other})
    first = report["actions"]["forward"]
    row = next(line for line in md.splitlines() if line.startswith("| forward |"))
    assert row.startswith(f"| forward | {pct(first['accuracy'])} | {first['balanced_accuracy']:.3f} | {pct(first['positive_rate'])} |")
    assert row.count("|") == 2 + 8 and f"| {pct(0.9375)} |" in row and f"| {pct(0.8125)} |" in row
    assert "0.5-3.5 m" in md and "0.5-2.0 m" in md and "{" not in md


def test_remembering_forgets_once_the_robot_has_moved() -> None:
    """A failed action is remembered only where it failed: a pose change of ``MOVED_M`` or
    ``MOVED_RAD`` (wrapped across +-pi) is somewhere new."""
    import math

    from afford.experiments.wander import MOVED_M, MOVED_RAD, _moved

    start = (1.0, 2.0, math.pi - 0.05)
    assert not _moved(start, start)
    assert not _moved(start, (1.0 + 0.9 * MOVED_M, 2.0, start[2]))
    assert _moved(start, (1.0, 2.0 + 1.01 * MOVED_M, start[2]))
    # 0.05 rad to the far side of +-pi is a small turn, not a 2 pi - 0.1 one.
    assert not _moved(start, (1.0, 2.0, -math.pi + 0.05))
    assert _moved(start, (1.0, 2.0, start[2] - 1.01 * MOVED_RAD))
