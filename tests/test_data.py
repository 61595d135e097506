"""Datasets: deterministic across worker counts, resumable after SIGKILL, readable without afford."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import afford
import afford.data
from afford.collect import TraversabilityCollectConfig, collect_traversability
from afford.sim import ACTIONS, TraversabilityWorld

SMALL = TraversabilityCollectConfig(episodes=12, seed=4, shard_size=5)


def shard_bytes(directory: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((directory / "shards").glob("*.parquet"))}


def test_same_bytes_with_one_and_two_workers(tmp_path: Path) -> None:
    collect_traversability(tmp_path / "one", SMALL, workers=1, progress=False)
    collect_traversability(tmp_path / "two", SMALL, workers=2, progress=False)
    one, two = shard_bytes(tmp_path / "one"), shard_bytes(tmp_path / "two")
    assert list(one) == ["000000.parquet", "000001.parquet", "000002.parquet"]
    assert one == two
    assert (tmp_path / "one" / "manifest.jsonl").read_text() == (tmp_path / "two" / "manifest.jsonl").read_text()


def test_open_reads_features_labels_and_metadata(tmp_path: Path) -> None:
    collect_traversability(tmp_path, SMALL, progress=False)
    ds = afford.data.open(tmp_path, verify=True)
    assert len(ds) == 12
    assert ds.features.shape == (12, 35100) and ds.features.dtype == np.float32
    assert ds.labels.shape == (12, 7) and ds.labels.dtype == np.bool_
    assert ds.episode_ids.tolist() == list(range(12))
    # Episode 7 of the dataset is exactly the random world 7 under the same seed.
    world = TraversabilityWorld.random(4, episode_id=7)
    outcomes = world.try_all_actions()
    assert ds.labels[7].tolist() == [outcomes[a].success for a in ACTIONS]
    assert ds.scenes()[7].objects == world.objects
    features = afford.features.traversability(world.scan())
    assert np.array_equal(ds.features[7], features)
    # Plain pyarrow reads it too.
    table = pq.read_table(tmp_path / "shards")
    assert table.num_rows == 12 and "success_forward" in table.column_names


def test_another_config_in_the_same_directory_is_refused(tmp_path: Path) -> None:
    collect_traversability(tmp_path, SMALL, progress=False)
    other = TraversabilityCollectConfig(episodes=12, seed=5, shard_size=5)
    with pytest.raises(afford.DatasetError, match="another config"):
        collect_traversability(tmp_path, other, progress=False)


def test_more_episodes_extend_the_dataset(tmp_path: Path) -> None:
    collect_traversability(tmp_path / "a", SMALL, progress=False)
    bigger = TraversabilityCollectConfig(episodes=15, seed=4, shard_size=5)
    collect_traversability(tmp_path / "a", bigger, progress=False)
    collect_traversability(tmp_path / "b", bigger, progress=False)
    # The short last shard of the first run is regenerated whole, not appended to.
    assert shard_bytes(tmp_path / "a") == shard_bytes(tmp_path / "b")
    assert len(afford.data.open(tmp_path / "a")) == 15


def test_sigkill_then_rerun_completes_byte_identically(tmp_path: Path) -> None:
    reference = tmp_path / "reference"
    collect_traversability(reference, TraversabilityCollectConfig(episodes=30, seed=2, shard_size=5), workers=1, progress=False)
    out = tmp_path / "killed"
    command = [
        sys.executable, "-m", "afford", "collect", "traversability",
        "--episodes", "30", "--seed", "2", "--out", str(out), "--shard-size", "5",
    ]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    manifest = out / "manifest.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if manifest.exists() and manifest.read_text().count("\n") >= 2:
            break
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    committed = manifest.read_text().count("\n")
    assert 1 <= committed < 6, f"the kill came too late to test resuming ({committed} shards)"
    # A stray temporary file, as a kill during a write would leave, is cleaned up.
    (out / "shards" / "000005.parquet.tmp").write_bytes(b"partial")
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    assert shard_bytes(out) == shard_bytes(reference)
    assert not list((out / "shards").glob("*.tmp"))
    assert len(afford.data.open(out, verify=True)) == 30
    lines = manifest.read_text().splitlines()
    assert sorted(int(l.split('"shard_id": ')[1].split(",")[0].rstrip("}")) for l in lines) == list(range(6))


def test_a_torn_manifest_line_is_ignored_by_readers_and_cut_by_the_writer(tmp_path: Path) -> None:
    collect_traversability(tmp_path, SMALL, progress=False)
    manifest = tmp_path / "manifest.jsonl"
    lines = manifest.read_text().splitlines(keepends=True)
    torn = "".join(lines[:2]) + lines[2][:25]  # the third append cut short
    manifest.write_text(torn)
    assert sorted(afford.data.committed_shards(tmp_path)) == [0, 1]
    assert manifest.read_text() == torn  # a reader never writes
    collect_traversability(tmp_path, SMALL, progress=False)
    assert manifest.read_text().count("\n") == 3 and manifest.read_text().endswith("\n")
    assert len(afford.data.open(tmp_path, verify=True)) == 12
