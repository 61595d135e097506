"""The dataset store: a directory of Parquet shards that any Arrow reader can open.

Layout (DESIGN.md, "Datasets")::

    DIR/config.toml        the resolved configuration the dataset was collected with
    DIR/manifest.jsonl     one line per committed shard
    DIR/shards/NNNNNN.parquet

A shard is written to a temporary file, flushed, fsynced and renamed into place, and only
then is its manifest line appended (and fsynced): the manifest line is the commit. A run that
is killed loses at most the shard in flight; running the same command again deletes stray
temporary files and regenerates exactly the missing shards, byte for byte, because every
episode is a pure function of (root seed, episode id) and the shard boundaries do not depend on
the worker count.

Each row is one episode. Columns of a traversability shard:

``episode_id`` (uint64), ``root_seed`` (uint64), ``scene_json`` (string, the scene in the
format of ``standard_scene.json``), ``features`` (fixed-size list of 35,100 float32), and
per action ``a`` of :data:`afford.sim.ACTIONS`: ``success_<a>`` (bool),
``displacement_m_<a>`` (float64), ``final_pose_<a>`` (fixed-size list of 3 float64:
x, y, yaw) and ``contacts_<a>`` (list of int32 object indices).

The files need nothing of afford to read: ``pyarrow.parquet.read_table(DIR + "/shards")``,
``pandas.read_parquet``, ``polars.read_parquet(DIR + "/shards/*.parquet")`` or duckdb's
``read_parquet`` all work.
"""

from __future__ import annotations

import hashlib
import json
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.parquet as pq

from afford.exceptions import DatasetError

__all__ = [
    "FORMAT_VERSION",
    "ShardRecord",
    "TraversabilityDataset",
    "committed_shards",
    "config_hash",
    "dump_toml",
    "open",
    "prepare_directory",
    "write_shard",
]

FORMAT_VERSION = 1
"""Version of the on-disk layout; bumped when a reader could misread older files."""

_MANIFEST = "manifest.jsonl"
_CONFIG = "config.toml"
_SHARDS = "shards"
_TMP_SUFFIX = ".tmp"


# ---------------------------------------------------------------------------------------------
# config


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} ({type(value).__name__}) to TOML")


def dump_toml(config: Mapping[str, Mapping[str, Any]]) -> str:
    """Writes a two-level mapping (tables of scalars and lists) as TOML, keys in given order."""
    lines: list[str] = []
    for table, entries in config.items():
        lines.append(f"[{table}]")
        lines.extend(f"{key} = {_toml_value(value)}" for key, value in entries.items())
        lines.append("")
    return "\n".join(lines)


def config_hash(config: Mapping[str, Mapping[str, Any]]) -> str:
    """sha256 of the config's canonical TOML text, ignoring ``dataset.episodes`` (a larger
    count extends the same dataset)."""
    canonical = {table: dict(entries) for table, entries in config.items()}
    canonical.get("dataset", {}).pop("episodes", None)
    return hashlib.sha256(dump_toml(canonical).encode()).hexdigest()


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


# ---------------------------------------------------------------------------------------------
# manifest and shards


@dataclass(frozen=True, kw_only=True)
class ShardRecord:
    """One manifest line: a committed shard."""

    shard_id: int
    first_episode: int
    rows: int
    file: str
    sha256: str
    afford_version: str
    config_hash: str

    def to_json(self) -> str:
        return json.dumps(
            {
                "shard_id": self.shard_id,
                "episodes": [self.first_episode, self.first_episode + self.rows],
                "rows": self.rows,
                "file": self.file,
                "sha256": self.sha256,
                "afford_version": self.afford_version,
                "config_hash": self.config_hash,
            },
            sort_keys=True,
        )

    @classmethod
    def from_json(cls, line: str) -> ShardRecord:
        entry = json.loads(line)
        return cls(
            shard_id=int(entry["shard_id"]),
            first_episode=int(entry["episodes"][0]),
            rows=int(entry["rows"]),
            file=str(entry["file"]),
            sha256=str(entry["sha256"]),
            afford_version=str(entry["afford_version"]),
            config_hash=str(entry["config_hash"]),
        )


def committed_shards(directory: str | os.PathLike[str], *, repair: bool = False) -> dict[int, ShardRecord]:
    """The shards whose manifest line was committed, by shard id (a later line for the same
    shard supersedes an earlier one).

    A final line without its newline is an append cut short by a kill, or one a running
    collection is writing right now: it is ignored, and with ``repair=True`` (what a resuming
    writer does) cut from the file so that its shard is regenerated.
    """
    path = Path(directory) / _MANIFEST
    if not path.exists():
        return {}
    text = path.read_text()
    if text and not text.endswith("\n"):
        cut = text.rfind("\n") + 1
        if repair:
            with path.open("r+") as f:
                f.truncate(cut)
        text = text[:cut]
    records: dict[int, ShardRecord] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        try:
            record = ShardRecord.from_json(line)
        except (ValueError, KeyError, TypeError, IndexError) as e:
            raise DatasetError(f"{path}: line {number} is not a shard record: {e}") from e
        records[record.shard_id] = record
    return records


def prepare_directory(directory: str | os.PathLike[str], config: Mapping[str, Mapping[str, Any]]) -> dict[int, ShardRecord]:
    """Creates ``directory`` for ``config`` or checks that the dataset there was collected with
    the same config; deletes temporary files left by a killed run; returns the committed shards.

    Raises
    ------
    DatasetError
        If the directory holds a dataset of another config.
    """
    root = Path(directory)
    (root / _SHARDS).mkdir(parents=True, exist_ok=True)
    config_path = root / _CONFIG
    wanted = config_hash(config)
    if config_path.exists():
        existing = tomllib.loads(config_path.read_text())
        if config_hash(existing) != wanted:
            raise DatasetError(
                f"out = {str(root)!r} holds a dataset collected with another config "
                f"({config_path}); use a new directory or the same options"
            )
    else:
        tmp = config_path.with_suffix(_TMP_SUFFIX)
        tmp.write_text(dump_toml(config))
        os.replace(tmp, config_path)
    # The resolved config records the largest episode count asked for.
    if _episodes(config) > _episodes(tomllib.loads(config_path.read_text())):
        config_path.write_text(dump_toml(config))
    for stray in (root / _SHARDS).glob(f"*{_TMP_SUFFIX}"):
        stray.unlink()
    records = committed_shards(root, repair=True)
    for record in records.values():
        if record.config_hash != wanted:
            raise DatasetError(f"{root / _MANIFEST}: shard {record.shard_id} has config hash {record.config_hash}, expected {wanted}")
    return records


def _episodes(config: Mapping[str, Mapping[str, Any]]) -> int:
    return int(config.get("dataset", {}).get("episodes", 0))


def write_shard(
    directory: str | os.PathLike[str],
    shard_id: int,
    first_episode: int,
    table: pa.Table,
    *,
    afford_version: str,
    config_digest: str,
) -> ShardRecord:
    """Writes ``table`` as shard ``shard_id`` atomically and commits its manifest line."""
    root = Path(directory)
    name = f"{shard_id:06d}.parquet"
    final = root / _SHARDS / name
    tmp = final.with_name(name + _TMP_SUFFIX)
    # Fixed writer settings: the same table always gives the same bytes.
    pq.write_table(table, tmp, compression="zstd", compression_level=3, use_dictionary=False, write_statistics=False)
    with tmp.open("rb+") as f:
        os.fsync(f.fileno())
    digest = hashlib.sha256(tmp.read_bytes()).hexdigest()
    os.replace(tmp, final)
    _fsync_dir(final.parent)
    record = ShardRecord(
        shard_id=shard_id,
        first_episode=first_episode,
        rows=table.num_rows,
        file=f"{_SHARDS}/{name}",
        sha256=digest,
        afford_version=afford_version,
        config_hash=config_digest,
    )
    with (root / _MANIFEST).open("a") as f:
        f.write(record.to_json() + "\n")
        f.flush()
        os.fsync(f.fileno())
    return record


# ---------------------------------------------------------------------------------------------
# reading


class TraversabilityDataset:
    """A traversability dataset read straight from its shards (see :func:`open`).

    Attributes
    ----------
    features : ndarray of float32, shape (n_episodes, 35100)
        The features of each episode's initial scan (layout: :func:`afford.features.traversability_layout`).
    labels : ndarray of bool, shape (n_episodes, 7)
        Success of each action, columns in :data:`afford.sim.ACTIONS` order.
    displacements_m : ndarray of float64, shape (n_episodes, 7)
        How far each action moved the robot (m).
    episode_ids : ndarray of uint64, shape (n_episodes,)
    metadata : pyarrow.Table
        Every column but ``features``, one row per episode (scenes, seeds, contacts, poses).
    config : dict
        The resolved ``config.toml``.
    """

    def __init__(self, directory: Path, table: pa.Table, config: dict[str, Any], actions: tuple[str, ...]) -> None:
        self.directory = directory
        self.config = config
        self.actions = actions
        n = table.num_rows
        features = table.column("features").combine_chunks()
        width = features.type.list_size
        self.features: npt.NDArray[np.float32] = features.flatten().to_numpy().reshape(n, width)
        self.labels: npt.NDArray[np.bool_] = np.column_stack(
            [table.column(f"success_{a}").to_numpy(zero_copy_only=False) for a in actions]
        ).reshape(n, len(actions))
        self.displacements_m: npt.NDArray[np.float64] = np.column_stack(
            [table.column(f"displacement_m_{a}").to_numpy() for a in actions]
        ).reshape(n, len(actions))
        self.episode_ids: npt.NDArray[np.uint64] = table.column("episode_id").to_numpy()
        self.metadata: pa.Table = table.drop_columns(["features"])

    def __len__(self) -> int:
        return int(self.features.shape[0])

    def scenes(self) -> list[Any]:
        """The episode scenes as :class:`afford.Scene` objects."""
        from afford.scene import Scene

        return [Scene.from_json(text) for text in self.metadata.column("scene_json").to_pylist()]

    def __repr__(self) -> str:
        return f"TraversabilityDataset({str(self.directory)!r}, episodes={len(self)})"


def open(directory: str | os.PathLike[str], *, verify: bool = False) -> TraversabilityDataset:  # noqa: A001 - the documented name
    """Opens a dataset directory written by ``afford collect``.

    Parameters
    ----------
    directory : path
        The dataset directory.
    verify : bool, default False
        Check every shard's sha256 against its manifest line.

    Raises
    ------
    DatasetError
        If the directory holds no committed shard, or a shard is missing or corrupt.
    """
    from afford.sim import ACTIONS

    root = Path(directory)
    if not (root / _CONFIG).exists():
        raise DatasetError(f"directory = {str(root)!r} is not a dataset (no {_CONFIG})")
    config = tomllib.loads((root / _CONFIG).read_text())
    records = sorted(committed_shards(root).values(), key=lambda r: r.first_episode)
    if not records:
        raise DatasetError(f"directory = {str(root)!r} holds no committed shard")
    tables = []
    for record in records:
        path = root / record.file
        if not path.exists():
            raise DatasetError(f"{path} is in the manifest but missing")
        if verify and hashlib.sha256(path.read_bytes()).hexdigest() != record.sha256:
            raise DatasetError(f"{path} does not match its manifest sha256")
        tables.append(pq.read_table(path))
    return TraversabilityDataset(root, pa.concat_tables(tables), config, ACTIONS)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
