"""Seed 003 end to end gives the same report (timings aside) in a fresh process on one thread
and on two (subprocesses: rayon's global pool is sized once per process)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

VOLATILE = {"timings_s"}
"""Wall times differ by run; everything else, versions included, is the same."""


def _report(out: Path, threads: int) -> dict[str, Any]:
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    subprocess.run([sys.executable, "-m", "afford", "reproduce", "online-traversability", "--out", str(out), "--seeds", "2",
                    "--seed", "3", "--max-sim-time", "12"], check=True, env=env, capture_output=True)
    report = json.loads((out / "report.json").read_text())
    return {k: v for k, v in report.items() if k not in VOLATILE}


def test_seed_003_is_bit_identical_across_processes_and_thread_counts(tmp_path: Path) -> None:
    one = _report(tmp_path / "one", 1)
    two = _report(tmp_path / "two", 2)
    assert one["seeds"] == [3, 4]
    assert sum(r["labelled_features"] for runs in one["navigation"].values() for r in runs["learning"]) > 0
    assert one == two
    # Through the CLI: the summary lines and the files.
    assert (tmp_path / "one" / "report.md").read_text().split("## Timings")[0] == (tmp_path / "two" / "report.md").read_text().split("## Timings")[0]


def test_bench_navigation_through_the_cli(tmp_path: Path) -> None:
    out = tmp_path / "bench.json"
    run = subprocess.run([sys.executable, "-m", "afford", "bench", "navigation", "--seeds", "1", "--max-sim-time", "4",
                          "--json", str(out)], check=True, capture_output=True, text=True)
    bench = json.loads(out.read_text())
    assert [(r["scenario"], r["mode"]) for r in bench["runs"]] == [
        ("tall_grass", "conventional"), ("tall_grass", "learning"), ("obstacles", "conventional"), ("obstacles", "learning")]
    for r in bench["runs"]:
        assert r["sim_time_s"] >= 4.0 and r["frames"] == round(r["sim_time_s"] / 0.5) and r["speedup"] == r["sim_time_s"] / r["wall_s"]
    assert bench["speedup_min"] <= bench["speedup_median"] <= bench["speedup_max"]
    assert f"median {bench['speedup_median']:.1f}x" in run.stdout
