"""The afford command: --version, reproduce scan, the benches, and issue 18's CLI cases (every
user error one line on stderr with its class's exit code, nothing created before validation)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import afford
import afford.bench  # read by the bench tests; the CLI imports it only inside a command
from afford.cli import EXIT_CODES, main

USAGE, INPUT, FILESYSTEM, DATASET = 2, 3, 4, 5


def _afford(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "afford", *args], capture_output=True, text=True, check=False)


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str], code: int) -> str:
    """Runs ``afford argv`` in-process; checks the exit code, an empty stdout and one stderr line."""
    assert main(argv) == code
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("afford: error: ") and "Traceback" not in captured.err
    assert captured.out == ""
    return lines[0]


def test_exit_codes_are_one_per_class() -> None:
    codes = list(EXIT_CODES.values())
    assert codes == [0, 1, 2, 3, 4, 5, 130] and len(set(codes)) == len(codes)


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
    assert report["n_objects"] == 1 and report["object_pixels"][0]["kind"] == "sphere"


# --- issue 18 item 4: each case of the issue --------------------------------------------------


def test_a_missing_scene_file_is_a_filesystem_error_and_creates_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = _one_line_error(capsys, ["reproduce", "scan", "--out", str(tmp_path / "out"), "--scene", str(tmp_path / "nope.json")], FILESYSTEM)
    assert line == f"afford: error: scene file {tmp_path / 'nope.json'} does not exist"
    assert not (tmp_path / "out").exists()


def test_a_bad_scene_file_is_invalid_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"objects": [{"kind": "sphere", "radius": -1, "x": 0, "y": 0}]}')
    line = _one_line_error(capsys, ["reproduce", "scan", "--out", str(tmp_path / "out"), "--scene", str(bad)], INPUT)
    assert line == "afford: error: invalid objects[0].radius = -1: must be in (0, 100]"
    bad.write_text('{"objects": [{"kind": "box", "size": [0.2, 0.2, 0.2], "x": 1, "y": 0, "yaww": 1.0}]}')
    line = _one_line_error(capsys, ["reproduce", "scan", "--out", str(tmp_path / "out"), "--scene", str(bad)], INPUT)
    assert 'objects[0] (a box): unknown key "yaww"' in line
    assert not (tmp_path / "out").exists()


def test_a_bad_scene_through_a_subprocess_has_no_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("[]")
    result = _afford("reproduce", "scan", "--out", str(tmp_path / "out"), "--scene", str(bad))
    assert result.returncode == INPUT
    assert result.stderr == 'afford: error: could not parse scene JSON: a scene is a JSON object {"schema": 3, "objects": [...]}, got a list\n'
    debug = _afford("--debug", "reproduce", "scan", "--out", str(tmp_path / "out"), "--scene", str(bad))
    assert debug.returncode != 0 and "Traceback" in debug.stderr and "afford.exceptions.ParseError" in debug.stderr


def test_collect_into_a_file_is_a_filesystem_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    afile = tmp_path / "afile"
    afile.write_text("not a directory")
    line = _one_line_error(capsys, ["collect", "traversability", "--episodes", "2", "--out", str(afile)], FILESYSTEM)
    assert line == f"afford: error: --out {afile}: {afile} exists and is not a directory"
    line = _one_line_error(capsys, ["collect", "traversability", "--episodes", "2", "--out", str(afile / "sub")], FILESYSTEM)
    assert "exists and is not a directory" in line
    assert afile.read_text() == "not a directory"


@pytest.mark.parametrize("objects", ["100", "-1", "65", "x"])
def test_collect_objects_out_of_range_fails_before_anything_exists(tmp_path: Path, capsys: pytest.CaptureFixture[str], objects: str) -> None:
    out = tmp_path / "data"
    line = _one_line_error(capsys, ["collect", "traversability", "--episodes", "2", "--objects", objects, "--out", str(out)], USAGE)
    assert line.startswith("afford: error: argument --objects: ")
    assert f"(valid: [0, {afford.sim.TRAVERSABILITY_MAX_OBJECTS}])" in line
    # No directory, config.toml or progress bar: the corrected rerun starts clean.
    assert not out.exists()


def test_collect_objects_zero_and_the_corrected_rerun_work(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "data"
    assert main(["collect", "traversability", "--episodes", "2", "--objects", "100", "--out", str(out)]) == USAGE
    assert main(["collect", "traversability", "--episodes", "2", "--objects", "0", "--out", str(out)]) == 0
    dataset = afford.data.open(out)
    assert dataset.features.shape == (2, 35100) and dataset.labels.all()  # nothing in the way: every action succeeds
    assert all(len(s.objects) == 0 for s in dataset.scenes())


def test_collect_kinds_lists_the_kinds(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = _one_line_error(capsys, ["collect", "traversability", "--kinds", "cylinder", "--out", str(tmp_path / "d")], USAGE)
    assert line.startswith("afford: error: argument --kinds: invalid choice: 'cylinder'")
    for kind in afford.sim.OBJECT_KINDS:
        assert kind in line
    assert main(["collect", "traversability", "--help"]) == 0
    help_text = " ".join(capsys.readouterr().out.split())
    assert "one or more of: " + ", ".join(afford.sim.OBJECT_KINDS) in help_text
    assert "exit codes:" in help_text


def test_collect_into_another_config_is_a_dataset_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "data"
    assert main(["collect", "traversability", "--episodes", "1", "--objects", "0", "--out", str(out)]) == 0
    capsys.readouterr()
    line = _one_line_error(capsys, ["collect", "traversability", "--episodes", "1", "--objects", "1", "--out", str(out)], DATASET)
    assert "another config" in line


def test_too_many_objects_to_place_fails_before_anything_exists(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "data"
    line = _one_line_error(capsys, ["collect", "traversability", "--episodes", "2", "--objects", "64", "--out", str(out)], INPUT)
    assert line == "afford: error: invalid n_objects = 64: could not place that many objects without overlaps; widen the distance range"
    assert not out.exists()


def test_a_failed_collection_into_a_new_directory_leaves_nothing(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import afford.collect

    real = afford.collect._collect_batch
    calls = []

    def failing(*args: object, **kwargs: object) -> object:
        calls.append(1)
        if len(calls) == 2:
            raise afford.InvalidParameterError("invalid n_objects = 9: could not place that many objects without overlaps")
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(afford.collect, "_collect_batch", failing)
    out = tmp_path / "fresh"
    # The first shard commits, so the directory stays (a rerun resumes it) ...
    assert main(["collect", "traversability", "--episodes", "2", "--shard-size", "1", "--objects", "0", "--out", str(out)]) == INPUT
    assert (out / "manifest.jsonl").read_text().count("\n") == 1
    # ... while a run that commits nothing leaves no directory and no config.toml behind.
    calls.clear()
    calls.append(1)
    out2 = tmp_path / "fresh2"
    assert main(["collect", "traversability", "--episodes", "2", "--objects", "0", "--out", str(out2)]) == INPUT
    assert not out2.exists()
    capsys.readouterr()
    assert main(["collect", "traversability", "--episodes", "2", "--objects", "0", "--out", str(out2)]) == 0


def test_usage_errors_are_one_line_with_code_2(capsys: pytest.CaptureFixture[str]) -> None:
    line = _one_line_error(capsys, ["reproduce", "nope"], USAGE)
    assert "invalid choice: 'nope'" in line
    line = _one_line_error(capsys, ["bench", "scan", "--repeats", "0"], USAGE)
    assert line.startswith("afford: error: argument --repeats: 0 is out of range (valid: >= 1)")
    line = _one_line_error(capsys, ["reproduce", "online-traversability", "--out", "x", "--max-sim-time", "nan"], USAGE)
    assert "--max-sim-time" in line


def test_online_traversability_needs_two_seeds_before_it_starts(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = _one_line_error(capsys, ["reproduce", "online-traversability", "--out", str(tmp_path / "o"), "--seeds", "1"], INPUT)
    assert line == "afford: error: invalid seeds = 1: the ROC needs at least two seeds (train on some, test on held-out ones)"
    assert not (tmp_path / "o").exists()


def test_traversability_too_small_to_split_fails_before_collecting(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = _one_line_error(capsys, ["reproduce", "traversability", "--out", str(tmp_path / "t"), "--episodes", "5"], INPUT)
    assert line == "afford: error: invalid dataset size = 5: need at least 6 episodes to split in thirds"
    assert not (tmp_path / "t").exists()


def test_apertures_and_wander_with_a_directory_that_is_no_model_create_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "empty").mkdir()
    for command in ("apertures", "wander"):
        out = tmp_path / command
        line = _one_line_error(capsys, ["reproduce", command, "--model", str(tmp_path / "empty"), "--out", str(out)], INPUT)
        assert "holds no model.json" in line
        assert not out.exists()


def test_wander_without_a_model_is_a_filesystem_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = _one_line_error(capsys, ["reproduce", "wander", "--model", str(tmp_path / "none"), "--out", str(tmp_path / "w")], FILESYSTEM)
    assert "--model" in line and "does not exist" in line
    assert not (tmp_path / "w").exists()


def test_interrupt_exits_130_with_one_line(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import afford.experiments.scan

    def interrupted(*_args: object, **_kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(afford.experiments.scan, "run_scan", interrupted)
    line = _one_line_error(capsys, ["reproduce", "scan", "--out", str(tmp_path / "o")], 130)
    assert line.startswith("afford: error: interrupted")


def test_a_bug_is_exit_1_and_says_how_to_see_the_traceback(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import afford.experiments.scan

    def broken(*_args: object, **_kwargs: object) -> None:
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(afford.experiments.scan, "run_scan", broken)
    line = _one_line_error(capsys, ["reproduce", "scan", "--out", str(tmp_path / "o")], 1)
    assert line == "afford: error: internal error: ZeroDivisionError: division by zero (rerun with --debug for the traceback)"
    with pytest.raises(ZeroDivisionError):
        main(["--debug", "reproduce", "scan", "--out", str(tmp_path / "o")])


# --- benches ---------------------------------------------------------------------------------


def _check_frame(result: dict[str, object], bench: str) -> None:
    machine = result["machine"]
    assert isinstance(machine, dict)
    assert machine["cores"] >= 1 and len(machine["load_before"]) == 3 and len(machine["load_after"]) == 3
    assert isinstance(machine["loaded"], bool)
    targets = [t for t in afford.bench.TARGETS if t.bench == bench]
    assert [t["target"] for t in result["targets"]] == [t.describe() for t in targets]  # type: ignore[index, union-attr]


def test_bench_scan_runs(tmp_path: Path) -> None:
    path = tmp_path / "bench.json"
    result = _afford("bench", "scan", "--repeats", "1", "--json", str(path), "--peers")
    assert result.returncode == 0, result.stderr
    assert "| fast_scan | 1 |" in result.stdout
    results = json.loads(path.read_text())
    assert results["afford"]["fast_scan_threads_1"]["repeats"] == 1
    assert results["afford"]["fast_scan_threads_1"]["median_ms"] > 0
    _check_frame(results, "scan")
    fast = results["targets"][0]
    assert fast["measured"] == results["afford"]["fast_scan_threads_1"]["median_ms"]
    assert fast["met"] == (fast["measured"] <= 3.0)
    assert f"target: {fast['target']}: {'met' if fast['met'] else 'MISSED'}" in result.stdout
    assert f"machine: {results['machine']['cores']} cores" in result.stdout
    peers = results["peers"]
    if peers["open3d"] is None:  # not installed: the note says how to get it, once
        assert afford.bench.PEERS_HINT in peers["note"] and peers["note"] in result.stdout
    else:
        assert peers["rays"] == 518400 and peers["pixels_within_1cm_of_afford"] > 0.99
        assert peers["ratio_open3d_over_afford_fast_threads_1"] > 0


def test_bench_episode_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "episode.json"
    assert main(["bench", "episode", "--episodes", "4", "--repeats", "1", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    result = json.loads(path.read_text())
    _check_frame(result, "episode")
    assert result["episodes"] == 4 and result["repeats"] == 1
    assert [c["threads"] for c in result["cases"]] == sorted({1, result["cores"]})
    for case in result["cases"]:
        assert len(case["rates"]) == 1 and case["rates"][0] > 0
        assert case["projected_3000_s"] == pytest.approx(3000 / case["episodes_per_s_median"])
        assert f"{case['threads']} thread(s): {case['episodes_per_s_median']:.1f} episodes/s" in out
    target = result["targets"][0]
    assert target["measured"] == result["cases"][-1]["projected_3000_s"]
    assert target["met"] == (target["measured"] <= 45.0)


def test_bench_relief_runs_side_by_side_with_skrebate(tmp_path: Path) -> None:
    path = tmp_path / "relief.json"
    result = _afford("bench", "relief", "--samples", "60", "--features", "300", "--repeats", "1", "--peers", "--peer-features", "40", "--json", str(path))
    assert result.returncode == 0, result.stderr
    report = json.loads(path.read_text())
    _check_frame(report, "relief")
    assert report["features"] == 300 and [c["threads"] for c in report["cases"]][0] == 1
    peers = report["peers"]
    if peers.get("skrebate", True) is None:  # skrebate not installed: the note says so
        assert afford.bench.PEERS_HINT in peers["note"]
        assert report["targets"][0]["met"] is None
    else:
        assert peers["slice_features"] == 40 and peers["max_abs_weight_difference"] < 1e-6
        assert peers["speedup_1_thread"] > 0
        assert report["targets"][0]["measured"] == peers["speedup_1_thread"]


def test_bench_json_into_a_directory_fails_before_measuring(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = _one_line_error(capsys, ["bench", "episode", "--episodes", "1", "--repeats", "1", "--json", str(tmp_path)], FILESYSTEM)
    assert line == f"afford: error: --json {tmp_path} is a directory, not a file"


@pytest.mark.slow
def test_bench_navigation_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "nav.json"
    assert main(["bench", "navigation", "--seeds", "1", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    result = json.loads(path.read_text())
    _check_frame(result, "navigation")
    runs = result["runs"]
    assert [(r["scenario"], r["mode"]) for r in runs] == [(s, m) for s in ("tall_grass", "obstacles") for m in ("conventional", "learning")]
    for r in runs:
        assert r["speedup"] == pytest.approx(r["sim_time_s"] / r["wall_s"])
    assert result["speedup_min_tall_grass"] == min(r["speedup"] for r in runs if r["scenario"] == "tall_grass")
    median, grass = result["targets"]
    assert median["measured"] == result["speedup_median"] and median["met"] == (result["speedup_median"] >= 30.0)
    assert grass["measured"] == result["speedup_min_tall_grass"] and grass["met"] == (grass["measured"] >= 22.0)
    assert f"median {result['speedup_median']:.1f}x faster than simulated time" in out
