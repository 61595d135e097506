"""The documented dataset format: columns, dtypes, metadata, kind names, and the generic store
used by a dataset kind other than traversability."""

from __future__ import annotations

import errno
import json
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import afford
import afford._fs
import afford.data
import afford.exceptions
from afford.collect import TraversabilityCollectConfig, collect_traversability
from afford.data import store
from afford.data.traversability import COLUMNS, FEATURE_LAYOUT, column_names
from afford.sim import ACTIONS, OBJECT_KINDS, SUCCESS_FRACTION, TraversabilityWorld

CONFIG = TraversabilityCollectConfig(episodes=8, seed=21, n_objects=6, shard_size=4)
README = Path(__file__).resolve().parent.parent / "README.md"

ARROW_TYPES = {
    "uint64": pa.uint64(),
    "string": pa.string(),
    "bool": pa.bool_(),
    "float64": pa.float64(),
    "fixed_size_list<float32>[35100]": pa.list_(pa.float32(), 35100),
    "fixed_size_list<float64>[3]": pa.list_(pa.float64(), 3),
    "list<int32>": pa.list_(pa.int32()),
}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("format") / "dataset"
    collect_traversability(root, CONFIG, progress=False)
    return root


def test_columns_and_dtypes_are_the_documented_ones(dataset: Path) -> None:
    schema = pq.read_schema(dataset / "shards" / "000000.parquet")
    assert schema.names == column_names(ACTIONS)
    for column in COLUMNS:
        for action in ACTIONS if "<a>" in column.name else ("",):
            name = column.name.replace("<a>", action)
            assert schema.field(name).type == ARROW_TYPES[column.dtype], name


def test_a_shard_explains_itself(dataset: Path) -> None:
    config = tomllib.loads((dataset / "config.toml").read_text())
    for record in store.committed_shards(dataset).values():
        meta = pq.read_schema(dataset / record.file).metadata
        assert meta[b"afford.dataset_kind"] == b"traversability"
        assert meta[b"afford.format_version"] == str(store.FORMAT_VERSION).encode()
        assert meta[b"afford.version"] == afford.__version__.encode()
        assert meta[b"afford.config_hash"].decode() == record.config_hash == store.config_hash(config)
        assert meta[b"afford.feature_layout"].decode() == FEATURE_LAYOUT
        described = json.loads(meta[b"afford.columns"])
        assert [c["name"] for c in described] == [c.name for c in COLUMNS]
        assert [c["unit"] for c in described] == [c.unit for c in COLUMNS]
        assert record.bytes == (dataset / record.file).stat().st_size


def test_values_are_what_the_columns_say(tmp_path: Path) -> None:
    # No spheres: afford.Sphere has no yaw, so a Python world rebuilt from a scene with spheres
    # rolls them from another initial rotation than the collection did (see the store report).
    kinds = ["box", "upright_cylinder", "lying_cylinder"]
    config = TraversabilityCollectConfig(episodes=4, seed=21, n_objects=6, kinds=kinds, shard_size=4)
    collect_traversability(tmp_path, config, progress=False)
    table = pq.read_table(tmp_path / "shards")
    for episode in (1, 3):
        world = TraversabilityWorld.random(config.seed, episode_id=episode, n_objects=config.n_objects, kinds=kinds)
        outcomes = world.try_all_actions()
        row = table.slice(episode, 1).to_pylist()[0]
        assert row["episode_id"] == episode and row["root_seed"] == config.seed
        n_objects = len(json.loads(row["scene_json"])["objects"])
        for a in ACTIONS:
            outcome = outcomes[a]
            assert row[f"expected_displacement_m_{a}"] == outcome.expected_displacement_m
            assert row[f"displacement_m_{a}"] == outcome.displacement_m
            # The robot starts at yaw 0, so the end pose's yaw is the heading change. Only the
            # sharp turns (60 and 90 degrees) are judged by their heading too.
            moved = outcome.displacement_m >= SUCCESS_FRACTION * outcome.expected_displacement_m
            turned = not a.endswith(("_60", "_90")) or row[f"final_pose_{a}"][2] * math.copysign(1.0, outcome.expected_heading_change_rad) >= (
                SUCCESS_FRACTION * abs(outcome.expected_heading_change_rad)
            )
            assert row[f"success_{a}"] == (moved and turned) == outcome.success
            assert tuple(row[f"final_pose_{a}"]) == outcome.final_pose
            assert tuple(row[f"contacts_{a}"]) == outcome.contacts
            assert all(0 <= i < n_objects for i in row[f"contacts_{a}"])
    # The turns end rotated and the free-space displacement differs between moves.
    expected = {a: table.column(f"expected_displacement_m_{a}")[0].as_py() for a in ACTIONS}
    assert len(set(expected.values())) > 1 and min(expected.values()) > 0.1


def test_one_spelling_of_object_kinds(dataset: Path) -> None:
    config = tomllib.loads((dataset / "config.toml").read_text())
    assert config["episode"]["kinds"] == list(OBJECT_KINDS)
    kinds = {o["kind"] for text in pq.read_table(dataset / "shards").column("scene_json").to_pylist() for o in json.loads(text)["objects"]}
    assert kinds <= set(OBJECT_KINDS) and len(kinds) >= 3
    scene = afford.Scene(objects=[afford.Cylinder(radius=0.1, length=0.5, x=1, y=0, lying=True), afford.Cylinder(radius=0.1, length=0.5, x=2, y=1)])
    assert [o["kind"] for o in json.loads(scene.to_json())["objects"]] == ["lying_cylinder", "upright_cylinder"]
    assert [afford.sim.object_kind(o) for o in scene.objects] == ["lying_cylinder", "upright_cylinder"]


def test_old_scene_files_still_load() -> None:
    old = '{"objects": [{"kind": "cylinder", "radius": 0.1, "length": 0.5, "x": 1, "y": 0, "lying": true},' ' {"kind": "cylinder", "radius": 0.1, "length": 0.5, "x": 2, "y": 1}]}'
    scene = afford.Scene.from_json(old)
    assert [o.lying for o in scene.objects] == [True, False]
    assert [o["kind"] for o in json.loads(scene.to_json())["objects"]] == ["lying_cylinder", "upright_cylinder"]


def test_readme_documents_every_column() -> None:
    text = README.read_text()
    section = text[text.index("#### Dataset format") : text.index("#### Reliability")]
    for column in COLUMNS:
        row = re.search(rf"^\| `{re.escape(column.name)}` \| `([^|`]+)` \| ([^|]*?) ?\|", section, re.M)
        assert row, f"README's Dataset format does not document {column.name}"
        assert row.group(1) == column.dtype and row.group(2) == column.unit, column.name


def test_open_names_what_is_wrong_with_the_directory(tmp_path: Path) -> None:
    with pytest.raises(afford.exceptions.DatasetError, match=r"directory = '.*nope' does not exist"):
        afford.data.open(tmp_path / "nope")
    (tmp_path / "afile").write_text("x")
    with pytest.raises(afford.exceptions.DatasetError, match="is not a directory"):
        afford.data.open(tmp_path / "afile")
    with pytest.raises(afford.exceptions.DatasetError, match=r"is not an afford dataset \(no config.toml\)"):
        afford.data.open(tmp_path)
    with pytest.raises(afford.exceptions.DatasetError, match="does not exist"):
        afford.data.verify(tmp_path / "nope")


def test_config_toml_is_written_whole_or_not_at_all(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def full(fd: int, data: memoryview) -> int:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(afford._fs, "_write_chunk", full)
    with pytest.raises(afford.exceptions.StorageError, match=r"config.toml.*disk is full"):
        collect_traversability(tmp_path / "d", CONFIG, progress=False)
    assert not (tmp_path / "d" / "config.toml").exists()
    assert not list((tmp_path / "d").glob("*.tmp"))


# ---------------------------------------------------------------------------------------------
# the store is generic: a toy dataset kind through the same writer


def _toy_table(shard: store.ShardPlan) -> pa.Table:
    ids = np.arange(shard.start, shard.stop, dtype=np.uint64)
    return pa.table({"item": ids, "square": (ids * ids).astype(np.float64)})


def _toy_config(items: int) -> dict[str, dict[str, object]]:
    return {"dataset": {"kind": "toy", "format_version": store.FORMAT_VERSION, "episodes": items, "seed": 0, "shard_size": 3}}


def test_the_store_serves_any_dataset_kind(tmp_path: Path) -> None:
    store.register_kind(store.DatasetKind(name="toy", repair_command=lambda root, config: f"toy --out {root}"))
    root = tmp_path / "toy"
    calls: list[int] = []

    def write(items: int) -> store.WriteReport:
        with store.DatasetWriter(root, _toy_config(items), metadata={"toy.about": "squares"}) as writer:
            for shard in writer.missing(store.plan_shards(items, 3)):
                calls.append(shard.shard_id)
                writer.write(shard, _toy_table(shard))
        return writer.report

    write(7)
    assert calls == [0, 1, 2]
    config, table, records = store.read(root)
    assert config["dataset"]["kind"] == "toy" and table.column("square").to_pylist() == [float(i * i) for i in range(7)]
    assert pq.read_schema(root / records[0].file).metadata[b"toy.about"] == b"squares"
    first = {r.file: r.sha256 for r in records}
    # Corrupt one, extend to 9 items: the bad shard and the short last one are regenerated.
    (root / records[1].file).write_bytes(b"garbage")
    with pytest.raises(afford.exceptions.CorruptShardError, match=r"Repair it with: toy --out"):
        store.read(root)
    calls.clear()
    report = write(9)
    assert calls == [1, 2] and [p.shard_id for p in report.repaired] == [1]
    assert store.read(root)[1].column("item").to_pylist() == list(range(9))
    assert {r.file: r.sha256 for r in store.read(root)[2]}[records[1].file] == first[records[1].file]
    # Shards and manifest (in shard order, one line per shard) are those of a clean run.
    clean = tmp_path / "clean"
    with store.DatasetWriter(clean, _toy_config(9), metadata={"toy.about": "squares"}) as writer:
        for shard in writer.missing(store.plan_shards(9, 3)):
            writer.write(shard, _toy_table(shard))
    assert (root / "manifest.jsonl").read_text() == (clean / "manifest.jsonl").read_text()
    assert [json.loads(l)["shard_id"] for l in (root / "manifest.jsonl").read_text().splitlines()] == [0, 1, 2]
    for name in ("000000.parquet", "000001.parquet", "000002.parquet"):
        assert (root / "shards" / name).read_bytes() == (clean / "shards" / name).read_bytes()


def test_writing_outside_the_with_block_is_refused(tmp_path: Path) -> None:
    writer = store.DatasetWriter(tmp_path / "toy", _toy_config(3))
    with pytest.raises(afford.exceptions.DatasetError, match="outside its `with` block"):
        writer.write(store.ShardPlan(0, 0, 3), _toy_table(store.ShardPlan(0, 0, 3)))


def test_a_dataset_of_an_older_format_is_refused_by_name(tmp_path: Path) -> None:
    root = tmp_path / "toy"
    with store.DatasetWriter(root, _toy_config(3)) as writer:
        writer.write(store.ShardPlan(0, 0, 3), _toy_table(store.ShardPlan(0, 0, 3)))
    old = _toy_config(3)
    old["dataset"]["format_version"] = 1
    (root / "config.toml").write_text(store.dump_toml(old))
    with pytest.raises(afford.exceptions.DatasetError, match=r"holds a dataset of format 1; this afford writes format 2"):
        store.DatasetWriter(root, _toy_config(3)).__enter__()
