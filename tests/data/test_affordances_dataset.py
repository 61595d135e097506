"""The affordances dataset (`afford collect affordances`): schema and states, worker-count
identity, resume after SIGKILL, parameter errors."""

from __future__ import annotations

import hashlib
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

import afford
from afford.data import affordances as aff
from afford.exceptions import InvalidParameterError

# Three shards of one two-interaction episode each; the first three interactions explore.
TINY = aff.AffordancesCollectConfig(
    interactions=6, seed=3, interactions_per_episode=2, explore_interactions=3, frames_after=1, shard_size=2
)
README = Path(__file__).resolve().parents[2] / "README.md"


def digests(root: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((root / "shards").glob("*.parquet"))}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("affordances") / "one"
    aff.collect_affordances(root, TINY, workers=1, progress=False)
    return root


def test_rows_hold_the_contracts_variables_and_states(dataset: Path) -> None:
    data = afford.data.open(dataset)
    assert isinstance(data, aff.AffordancesDataset) and len(data) == 6
    table = data.table
    assert table.column_names == aff.column_names()
    assert table.column("interaction").to_pylist() == list(range(6))
    assert table.column("episode").to_pylist() == [0, 0, 1, 1, 2, 2]
    frame = data.variables()
    assert list(frame.columns) == list(aff.VARIABLES)
    for name in aff.VARIABLES:
        assert str(table.schema.field(name).type) == "string", name
        assert set(frame[name]) <= set(aff.STATES[name]), (name, set(frame[name]))
    assert (frame[list(aff.ACTIONS)] == "1").sum(axis=1).tolist() == [1] * 6
    assert set(aff.VARIABLE_KIND) == set(aff.VARIABLES)
    assert table.column("meta_explore").to_pylist() == [True, True, True, False, False, False]
    # Every perceived target is an object of the set here (truth check of perception).
    assert all(table.column("truth_target_object").to_pylist())


def test_the_schema_is_documented_in_the_readme(dataset: Path) -> None:
    schema = pq.read_schema(dataset / "shards" / "000000.parquet")
    assert schema.metadata[b"afford.dataset_kind"] == b"affordances"
    text = README.read_text()
    section = text[text.index("**affordances**"):text.index("#### Reliability")]
    for column in aff.COLUMNS:
        row = re.search(rf"^\| `{re.escape(column.name)}` \| `([^|`]+)` \| ([^|]*?) ?\|", section, re.M)
        assert row, f"README does not document {column.name}"
        assert row.group(1) == column.dtype and row.group(2) == column.unit, column.name


def test_two_workers_write_the_same_bytes(dataset: Path, tmp_path: Path) -> None:
    aff.collect_affordances(tmp_path / "two", TINY, workers=2, progress=False)
    assert digests(tmp_path / "two") == digests(dataset)


def test_a_killed_run_resumes_byte_identically(dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "killed"
    code = (
        "from afford.data import affordances as a; import sys; "
        "c = a.AffordancesCollectConfig(interactions=6, seed=3, interactions_per_episode=2, explore_interactions=3, "
        "frames_after=1, shard_size=2); a.collect_affordances(sys.argv[1], c, workers=1, progress=False)"
    )
    process = subprocess.Popen([sys.executable, "-c", code, str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    manifest = out / "manifest.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if manifest.exists() and manifest.read_text().count("\n") >= 1:
            break
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    committed = manifest.read_text().count("\n")
    assert 1 <= committed < 3, f"the kill came too late to test resuming ({committed} shards)"
    (out / "shards" / "000002.parquet.tmp").write_bytes(b"partial")  # a kill mid-write leaves one
    notes: list[str] = []
    aff.collect_affordances(out, TINY, workers=1, progress=False, note=notes.append)
    assert digests(out) == digests(dataset)
    assert any("temporary" in n for n in notes)
    assert len(afford.data.open(out)) == 6


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"interactions": 0}, "interactions"),
        ({"seed": -1}, "seed"),
        ({"interactions_per_episode": 0}, "interactions_per_episode"),
        ({"shard_size": 3}, "shard_size"),
        ({"explore_interactions": -2}, "explore_interactions"),
        ({"frames_after": 0}, "frames_after"),
    ],
)
def test_bad_parameters_raise_naming_them(changes: dict[str, int], name: str, tmp_path: Path) -> None:
    config = aff.AffordancesCollectConfig(**{**TINY.__dict__, **changes})
    with pytest.raises(InvalidParameterError, match=name):
        aff.collect_affordances(tmp_path / "x", config, progress=False)
    assert not (tmp_path / "x").exists()


def test_bad_workers_and_cli_options_are_refused(tmp_path: Path) -> None:
    with pytest.raises(InvalidParameterError, match="workers"):
        aff.collect_affordances(tmp_path / "x", TINY, workers=0, progress=False)
    from afford import cli

    assert cli.main(["collect", "affordances", "--interactions", "0", "--out", str(tmp_path / "y")]) == 2
    assert not (tmp_path / "y").exists()
