"""The on-line experiment's runs as a dataset (OUT/runs, kind online_runs): a run read from its
shard equals the run in memory, an interrupted experiment resumes to the same shards and the
same report, another config in the same directory is refused naming the option."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import afford
import afford.experiments.online_traversability as experiment
from afford.data import online_runs, store
from afford.learn import OnlineTraversability
from afford.online import run_navigation
from afford.online.navigation import NavigationResult
from online_fakes import FakeCamera, fake_patch_features, fake_world

TESTS = Path(__file__).resolve().parent
README = TESTS.parent / "README.md"


def _camera(seed: int) -> FakeCamera:
    return FakeCamera(seed=seed)


def _terrain(arrays: dict[str, Any]) -> Any:
    return arrays["fake_world"]


OPTIONS: dict[str, Any] = dict(
    seeds=2, max_sim_time_s=40.0, give_up_after_s=12.0, snapshot_times_s=(0.0, 8.0), world_factory=fake_world,
    camera_factory=_camera, terrain_factory=_terrain, patch_features=fake_patch_features, progress=False,
)


def _shards(root: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((root / "runs" / "shards").iterdir())}


def _report(root: Path) -> dict[str, Any]:
    report = json.loads((root / "report.json").read_text())
    report.pop("timings_s")
    return report


@pytest.fixture(scope="module")
def clean(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("clean")
    experiment.run_online_traversability(out, **OPTIONS)
    return out


def assert_same_result(a: NavigationResult, b: NavigationResult) -> None:
    for name in ("mode", "reached", "reason", "sim_time_s", "path_length_m", "stalls", "bumps", "frames", "final_goal_distance_m", "events"):
        assert getattr(a, name) == getattr(b, name), name
        assert type(getattr(a, name)) is type(getattr(b, name)), name
    for name in ("trajectory_xy_m", "localized_xy_m", "labelled_features", "labelled_traversable", "labelled_truth"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name
    assert len(a.snapshots) == len(b.snapshots)
    for s, t in zip(a.snapshots, b.snapshots):
        assert s.sim_time_s == t.sim_time_s
        for name in ("pose_xy_yaw", "grey", "patch_labels"):
            x, y = getattr(s, name), getattr(t, name)
            assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name


def test_a_stored_run_equals_the_run_in_memory(clean: Path) -> None:
    config, runs = online_runs.open(clean / "runs")
    assert [(r.seed, r.scenario, r.result.mode) for r in runs] == [
        (s, sc, m) for s in (0, 1) for sc in ("tall_grass", "obstacles") for m in ("conventional", "learning")
    ]
    assert config["runs"]["seeds"] == [0, 1] and config["dataset"]["kind"] == "online_runs"
    # Seed 0's learning runs, again in memory: snapshots, events, labels and all.
    fresh = []
    for stored in (runs[1], runs[3]):
        world = fake_world(stored.scenario, 0)
        model = OnlineTraversability()
        result = run_navigation(
            world, _camera(0), "learning", model, max_sim_time_s=40.0, give_up_after_s=12.0, terrain=_terrain(world.terrain_arrays()),
            patch_features=fake_patch_features, snapshot_times_s=(0.0, 8.0),
        )
        assert_same_result(stored.result, result)
        assert stored.clusters == {"n_clusters": model.n_clusters_, "n_traversable": int(model.cluster_traversable_.sum()),
                                   "n_seen": model.n_seen_, "radius": model.radius_}
        fresh.append(result)
    # What was compared is not trivial: snapshots, events and both labels occur.
    assert all(r.snapshots for r in fresh) and any(r.events for r in fresh)
    labels = np.concatenate([r.labelled_traversable for r in fresh])
    assert labels.any() and not labels.all()
    assert runs[0].clusters is None and runs[0].result.snapshots == []
    # Events with at least one stall or bump somewhere, so the struct column is exercised.
    assert any(r.result.events for r in runs)


def test_an_interrupted_experiment_resumes_to_the_same_shards_and_report(
    clean: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[str] = []
    interrupt_at = [4]

    def interrupted(*args: Any, **kwargs: Any) -> NavigationResult:
        calls.append(args[2])
        if len(calls) == interrupt_at[0]:
            raise KeyboardInterrupt  # Ctrl-C during the 4th run
        return run_navigation(*args, **kwargs)

    monkeypatch.setattr(experiment, "run_navigation", interrupted)
    with pytest.raises(KeyboardInterrupt):
        experiment.run_online_traversability(tmp_path, **OPTIONS)
    assert sorted(store.committed_shards(tmp_path / "runs")) == [0, 1, 2]
    assert not (tmp_path / "report.json").exists()
    # A kill mid-commit on top: a stray temp file and a torn manifest line.
    (tmp_path / "runs" / "shards" / "000003.parquet.tmp").write_bytes(b"half a shard")
    with open(tmp_path / "runs" / "manifest.jsonl", "a") as manifest:
        manifest.write('{"shard_id": 3, "epis')
    calls.clear()
    interrupt_at[0] = 0
    experiment.run_online_traversability(tmp_path, **OPTIONS)
    assert len(calls) == 5  # runs 3..7 only
    assert _shards(tmp_path) == _shards(clean)
    assert (tmp_path / "runs" / "manifest.jsonl").read_text() == (clean / "runs" / "manifest.jsonl").read_text()
    assert _report(tmp_path) == _report(clean)
    # A third time: nothing to run, the same report.
    calls.clear()
    experiment.run_online_traversability(tmp_path, **OPTIONS)
    assert calls == [] and _report(tmp_path) == _report(clean)


def test_a_corrupt_run_shard_is_regenerated_byte_identically(clean: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    experiment.run_online_traversability(out, **OPTIONS)
    shard = out / "runs" / "shards" / "000005.parquet"
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0xFF
    shard.write_bytes(bytes(data))
    with pytest.raises(afford.CorruptShardError, match=r"000005.parquet.*run_online_traversability"):
        online_runs.open(out / "runs")
    experiment.run_online_traversability(out, **OPTIONS)
    assert _shards(out) == _shards(clean) and _report(out) == _report(clean)


def test_a_killed_experiment_resumes(clean: Path, tmp_path: Path) -> None:
    # SIGKILL once the first run is committed; the same call then completes the same dataset.
    script = (
        "import sys; sys.path.insert(0, sys.argv[2]); import test_online_runs as t; "
        "import afford.experiments.online_traversability as e; e.run_online_traversability(sys.argv[1], **t.OPTIONS)"
    )
    env = {**os.environ, "PYTHONPATH": str(TESTS) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    child = subprocess.Popen([sys.executable, "-c", script, str(tmp_path), str(TESTS)], env=env)
    deadline = time.monotonic() + 120
    try:
        while not store.committed_shards(tmp_path / "runs") if (tmp_path / "runs").exists() else True:
            assert child.poll() is None, "the child ended before its first commit"
            assert time.monotonic() < deadline
            time.sleep(0.05)
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait()
    assert not (tmp_path / "report.json").exists()
    experiment.run_online_traversability(tmp_path, **OPTIONS)
    assert _shards(tmp_path) == _shards(clean) and _report(tmp_path) == _report(clean)


@pytest.mark.parametrize(
    ("change", "option"),
    [({"max_sim_time_s": 30.0}, "--max-sim-time"), ({"seeds": 3}, "--seeds / --seed"), ({"seed": 1}, "--seeds / --seed")],
)
def test_another_config_in_the_same_directory_is_refused(clean: Path, change: dict[str, Any], option: str) -> None:
    before = _shards(clean)
    report = (clean / "report.json").read_bytes()
    with pytest.raises(afford.DatasetError, match=rf"another config .*{option}") as refused:
        experiment.run_online_traversability(clean, **{**OPTIONS, **change})
    (key, value), = change.items()
    if key == "max_sim_time_s":
        assert "40.0 there, 30.0 here" in str(refused.value)
    assert _shards(clean) == before and (clean / "report.json").read_bytes() == report


def test_the_report_options_reuse_the_runs(clean: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The ROC's amounts only change the report: the stored runs are used as they are.
    calls: list[str] = []
    navigation = _report(clean)["navigation"]
    assert [c["fraction"] for c in _report(clean)["roc"]["curves"]] != [0.5, 1.0]
    monkeypatch.setattr(experiment, "run_navigation", lambda *a, **k: calls.append(a[2]))
    report = experiment.run_online_traversability(clean, **{**OPTIONS, "fractions": (0.5, 1.0)})
    assert calls == [] and [c["fraction"] for c in report["roc"]["curves"]] == [0.5, 1.0]
    assert _report(clean)["navigation"] == navigation
    monkeypatch.undo()
    experiment.run_online_traversability(clean, **OPTIONS)  # restore the fixture's report


def test_readme_documents_every_run_column() -> None:
    import re

    text = README.read_text()
    section = text[text.index("#### Dataset format") : text.index("#### Reliability")]
    for column in online_runs.COLUMNS:
        row = re.search(rf"^\| `{re.escape(column.name)}` \| `([^|`]+)` \| ([^|]*?) ?\|", section, re.M)
        assert row, f"README's Dataset format does not document {column.name}"
        assert row.group(1) == column.dtype and row.group(2) == column.unit, column.name


def test_shards_carry_the_schema(clean: Path) -> None:
    import pyarrow.parquet as pq

    meta = pq.read_schema(clean / "runs" / "shards" / "000000.parquet").metadata
    assert meta[b"afford.dataset_kind"] == b"online_runs"
    assert [c["name"] for c in json.loads(meta[b"afford.columns"])] == [c.name for c in online_runs.COLUMNS]
    assert pq.read_schema(clean / "runs" / "shards" / "000000.parquet").names == [c.name for c in online_runs.COLUMNS]
    assert np.all([r.rows == 1 for r in store.committed_shards(clean / "runs").values()])
    import pyarrow as pa

    f64, i32 = pa.float64(), pa.int32()
    documented = {
        "uint64": pa.uint64(), "string": pa.string(), "bool": pa.bool_(), "float64": f64, "int64": pa.int64(),
        "list<struct<sim_time_s: float64, kind: string, x_m: float64, y_m: float64, yaw_rad: float64>>": pa.list_(
            pa.struct([("sim_time_s", f64), ("kind", pa.string()), ("x_m", f64), ("y_m", f64), ("yaw_rad", f64)])),
        "list<fixed_size_list<float64>[2]>": pa.list_(pa.list_(f64, 2)),
        "list<fixed_size_list<float64>[3]>": pa.list_(pa.list_(f64, 3)),
        "list<fixed_size_list<float32>[13]>": pa.list_(pa.list_(pa.float32(), 13)),
        "list<fixed_size_list<int32>[4]>": pa.list_(pa.list_(i32, 4)),
        "list<bool>": pa.list_(pa.bool_()), "list<int64>": pa.list_(pa.int64()), "list<float64>": pa.list_(f64),
        "list<list<float32>>": pa.list_(pa.list_(pa.float32())), "list<list<int8>>": pa.list_(pa.list_(pa.int8())),
    }
    schema = pq.read_schema(clean / "runs" / "shards" / "000001.parquet")
    for column in online_runs.COLUMNS:
        assert schema.field(column.name).type == documented[column.dtype], column.name
