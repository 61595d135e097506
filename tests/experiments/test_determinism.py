"""Seed-000 experiments give the same numbers on one thread and on two (subprocesses, since
rayon's global pool is sized once per process)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

VOLATILE = {"timings_s", "versions", "model", "perceptual_economy"}
"""Wall times, paths and the timed economy (its predictions are checked elsewhere) differ by run."""


def _run(out: Path, threads: int) -> tuple[dict[str, Any], dict[str, Any]]:
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    afford = [sys.executable, "-m", "afford"]
    subprocess.run([*afford, "reproduce", "traversability", "--out", str(out / "trav"), "--episodes", "45", "--seed", "5"],
                   check=True, env=env, capture_output=True)
    subprocess.run([*afford, "reproduce", "wander", "--model", str(out / "trav"), "--out", str(out / "wander"),
                    "--objects", "10", "--steps", "12", "--seed", "5"], check=True, env=env, capture_output=True)
    report = json.loads((out / "trav" / "report.json").read_text())
    wander = json.loads((out / "wander" / "wander.json").read_text())
    return ({k: v for k, v in report.items() if k not in VOLATILE}, {k: v for k, v in wander.items() if k not in VOLATILE})


def test_traversability_and_wander_are_bit_identical_on_one_and_two_threads(tmp_path: Path) -> None:
    one = _run(tmp_path / "one", 1)
    two = _run(tmp_path / "two", 2)
    # What is compared is a real result, not an empty shell that would match anything.
    assert len(one[0]["actions"]) == 7 and any(a["n_selected"] > 0 for a in one[0]["actions"].values())
    assert len(one[1]["events"]) == 12
    assert one[0] == two[0]
    assert one[1] == two[1]
    weights = [(tmp_path / d / "trav" / "model" / "weights.npy").read_bytes() for d in ("one", "two")]
    assert weights[0] == weights[1]
    assert np.load(tmp_path / "one" / "trav" / "model" / "weights.npy").any()
    # The dataset's shards, byte for byte.
    shards = [sorted((tmp_path / d / "trav" / "dataset").rglob("*.parquet")) for d in ("one", "two")]
    assert shards[0] and [p.name for p in shards[0]] == [p.name for p in shards[1]]
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(*shards))
