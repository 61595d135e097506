"""Small, fast versions of the seed-000 experiments: report fields and files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from afford.cli import main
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
    for a in report["actions"].values():
        for key in ("accuracy", "balanced_accuracy", "majority_baseline", "positive_rate", "n_selected", "selected_fraction"):
            assert key in a
        assert set(a["group_fractions"]) == {"distance", "phi", "theta"}
        assert {"phi_deg", "theta_deg"} <= set(a["relevant_intervals"])
        assert 0.0 <= a["accuracy"] <= 1.0 and a["selected_fraction"] == a["n_selected"] / 35100
    assert set(report["timings_s"]) >= {"collect", "relief", "svm", "total"}
    assert report["seed"] == 3 and "afford" in report["versions"] and "protocol" in report["config"]
    econ = report["perceptual_economy"]["actions"]
    assert set(econ) == set(ACTIONS) and all(e["same_prediction_as_full_scan"] == 1.0 for e in econ.values())
    for png in ("relevant_grids.png", "range_image.png"):
        assert (traversability / png).read_bytes()[:8] == PNG
    md = (traversability / "report.md").read_text()
    assert "93.0-95.1 %" in md and "## Targets" in md


def test_traversability_reuses_its_dataset(traversability: Path) -> None:
    manifest = (traversability / "dataset" / "manifest.jsonl").read_text()
    assert main(["reproduce", "traversability", "--out", str(traversability), "--episodes", "120", "--seed", "3"]) == 0
    assert (traversability / "dataset" / "manifest.jsonl").read_text() == manifest
    assert json.loads((traversability / "report.json").read_text())["timings_s"]["collect"] < 5.0


def test_wander(traversability: Path, tmp_path: Path) -> None:
    out = tmp_path / "wander"
    assert main(["reproduce", "wander", "--model", str(traversability), "--objects", "12", "--steps", "8", "--seed", "1", "--out", str(out)]) == 0
    w = json.loads((out / "wander.json").read_text())
    assert w["steps"] == 8
    for key in ("predicted_afforded_rate", "actual_success_rate"):
        assert 0.0 <= w[key] <= 1.0
    assert set(w["contacts"]) >= {"box", "sphere", "upright_cylinder", "lying_cylinder"}
    assert 0 <= w["stalls"] <= 8 and 0 <= w["random_actions"] <= 8
    assert (out / "trajectory.png").read_bytes()[:8] == PNG


def test_apertures(traversability: Path, tmp_path: Path) -> None:
    out = tmp_path / "ap"
    assert main(["reproduce", "apertures", "--model", str(traversability), "--out", str(out)]) == 0
    r = json.loads((out / "report.json").read_text())
    assert r["robot_width_m"] == 0.33 and len(r["sweeps"]) == 3
    s = r["sweeps"][0]
    assert len(s["widths_m"]) == len(s["predicted"]) == len(s["actual"])
    assert s["actual"][0] is False and s["actual"][-1] is True  # 0.1 m blocks, 1.0 m passes
    assert (out / "apertures.png").read_bytes()[:8] == PNG


def test_generalization(tmp_path: Path) -> None:
    out = tmp_path / "gen"
    assert main(["reproduce", "generalization", "--out", str(out), "--per-kind", "16"]) == 0
    r = json.loads((out / "report.json").read_text())
    assert len(r["cases"]) == 16 and r["cases"][0]["training_kinds"] == []
    kinds = {"box", "sphere", "upright_cylinder", "lying_cylinder"}
    assert all(set(c["accuracy"]) == kinds for c in r["cases"])
    assert r["cases"][0]["accuracy"]["box"] == 1.0 and r["cases"][0]["accuracy"]["sphere"] == 0.0
    assert "Table 1" in (out / "report.md").read_text()
