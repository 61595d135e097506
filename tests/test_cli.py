"""The afford command: --version, reproduce scan, bench scan."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import afford
from afford.cli import main


def _afford(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "afford", *args], capture_output=True, text=True, check=False)


def test_version() -> None:
    result = _afford("--version")
    assert result.returncode == 0
    assert result.stdout.strip() == f"afford {afford.__version__}"


def test_reproduce_scan_writes_its_files(tmp_path: Path) -> None:
    out = tmp_path / "scan"
    result = _afford("reproduce", "scan", "--out", str(out))
    assert result.returncode == 0, result.stderr
    png = (out / "range_image.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    report = json.loads((out / "report.json").read_text())
    assert report["scanner"]["width"] == 720 and report["pixels"] == 518400
    assert 0.5 < report["hit_fraction"] < 1.0
    assert len(report["object_pixels"]) == 10 and all(o["pixels"] > 0 for o in report["object_pixels"])
    assert report["fast_vs_reference_max_abs_diff_m"] <= 1e-4
    assert set(report["timing_s"]) == {"fast_scan", "reference_scan", "features"}
    assert report["versions"]["afford"] == afford.__version__


def test_reproduce_scan_of_another_scene(tmp_path: Path) -> None:
    scene_path = tmp_path / "one.json"
    afford.Scene(objects=[afford.Sphere(radius=0.3, x=1.0, y=0.0)]).save(scene_path)
    assert main(["reproduce", "scan", "--out", str(tmp_path / "out"), "--scene", str(scene_path)]) == 0
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["n_objects"] == 1


def test_bad_scene_file_is_a_clean_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"objects": [{"kind": "sphere", "radius": -1, "x": 0, "y": 0}]}')
    result = _afford("reproduce", "scan", "--out", str(tmp_path / "out"), "--scene", str(bad))
    assert result.returncode == 2
    assert "objects[0].radius" in result.stderr and "Traceback" not in result.stderr


def test_bench_scan_runs(tmp_path: Path) -> None:
    path = tmp_path / "bench.json"
    result = _afford("bench", "scan", "--repeats", "1", "--json", str(path), "--peers")
    assert result.returncode == 0, result.stderr
    assert "| fast_scan | 1 |" in result.stdout
    results = json.loads(path.read_text())
    assert results["afford"]["fast_scan_threads_1"]["repeats"] == 1
    assert "peers" in results


def test_bench_relief_runs_side_by_side_with_skrebate(tmp_path: Path) -> None:
    path = tmp_path / "relief.json"
    result = _afford("bench", "relief", "--samples", "60", "--features", "300", "--repeats", "1", "--peers", "--peer-features", "40", "--json", str(path))
    assert result.returncode == 0, result.stderr
    report = json.loads(path.read_text())
    assert report["features"] == 300 and [c["threads"] for c in report["cases"]][0] == 1
    peers = report["peers"]
    if peers.get("skrebate", True) is None:  # skrebate not installed: the note says so
        assert "not importable" in peers["note"]
    else:
        assert peers["slice_features"] == 40 and peers["max_abs_weight_difference"] < 1e-6
        assert peers["speedup_1_thread"] > 0
