"""The traversability dataset (seed 000): its schema, its shard tables and its reader.

One row per episode. :data:`COLUMNS` is the schema's one home: the shard writer builds the
table from it, every shard carries it as JSON in its key-value metadata
(``afford.columns``), and the README's "Dataset format" table is checked against it.
"""

from __future__ import annotations

import json
import os
import shlex
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa

from afford.data import store

__all__ = [
    "COLUMNS",
    "FEATURE_LAYOUT",
    "KIND",
    "Column",
    "TraversabilityDataset",
    "column_names",
    "episode_table",
    "open",
    "repair_command",
    "shard_metadata",
]

KIND = "traversability"
"""``[dataset] kind`` of a traversability dataset."""

FEATURE_LAYOUT = (
    "traversability-v1: 35100 float32 = 30 x 30 grid cells in row-major order (row 0 at the top, "
    "column 0 at the far left of the 720 x 720 scan downscaled to 360 x 360, cells of 12 x 12 "
    "pixels), 39 per cell: dist_min, dist_max, dist_mean (m), 18 phi bins, 18 theta bins "
    "(frequencies of the surface-normal latitude and longitude); feature index = "
    "(row * 30 + col) * 39 + offset; names: afford.features.traversability_layout()"
)
"""The feature vector's layout, as stored in each shard's metadata (``afford.feature_layout``)."""


@dataclass(frozen=True)
class Column:
    """One column of the schema; ``<a>`` in a name stands for each action of ``ACTIONS``."""

    name: str
    dtype: str
    unit: str
    description: str


COLUMNS: tuple[Column, ...] = (
    Column("episode_id", "uint64", "", "episode number; the episode is a pure function of (root_seed, episode_id)"),
    Column("root_seed", "uint64", "", "the dataset's root seed (config.toml [dataset] seed)"),
    Column(
        "scene_json",
        "string",
        "m, rad",
        "the episode's objects in the scene JSON format (afford.Scene.from_json); world frame = the robot's start "
        "frame (origin at the robot's centre, x forward, y left, z up); kinds box, sphere, upright_cylinder, lying_cylinder",
    ),
    Column("features", "fixed_size_list<float32>[35100]", "m (distances), 1 (bin frequencies)", "the initial scan's features; layout in afford.feature_layout"),
    Column("success_<a>", "bool", "", "action <a> succeeded: displacement_m_<a> >= 0.8 * expected_displacement_m_<a> and, for a turn, a heading change >= 0.8 of its free-space one"),
    Column("displacement_m_<a>", "float64", "m", "straight-line distance the robot's centre moved in the plane during action <a>"),
    Column(
        "expected_displacement_m_<a>",
        "float64",
        "m",
        "the displacement action <a> achieves in free space (what success is measured against)",
    ),
    Column(
        "final_pose_<a>",
        "fixed_size_list<float64>[3]",
        "m, m, rad",
        "the robot's pose after action <a>: (x, y, yaw) in the start frame (the robot starts at (0, 0, 0) facing +x)",
    ),
    Column("contacts_<a>", "list<int32>", "", "indices into scene_json[\"objects\"] of the objects the robot touched during <a>, ascending"),
)


def column_names(actions: tuple[str, ...]) -> list[str]:
    """Every column name, in table order, for these actions."""
    fixed = [c.name for c in COLUMNS if "<a>" not in c.name]
    per_action = [c.name.replace("<a>", a) for a in actions for c in COLUMNS if "<a>" in c.name]
    return fixed + per_action


def shard_metadata() -> dict[str, str]:
    """The kind-specific key-value metadata of every shard: the feature layout and the schema."""
    return {
        "afford.feature_layout": FEATURE_LAYOUT,
        "afford.columns": json.dumps([c.__dict__ for c in COLUMNS], sort_keys=True),
    }


def episode_table(batch: Mapping[str, Any], root_seed: int, actions: tuple[str, ...]) -> pa.Table:
    """The Arrow table of one batch returned by ``_core.collect_traversability``."""
    n = len(batch["episode_id"])
    features = np.ascontiguousarray(batch["features"], dtype=np.float32)
    width = features.shape[1]
    columns: dict[str, pa.Array] = {
        "episode_id": pa.array(batch["episode_id"], type=pa.uint64()),
        "root_seed": pa.array(np.full(n, root_seed, dtype=np.uint64), type=pa.uint64()),
        "scene_json": pa.array(batch["scene_json"], type=pa.string()),
        "features": pa.FixedSizeListArray.from_arrays(pa.array(features.reshape(-1), type=pa.float32()), width),
    }
    poses = np.asarray(batch["final_pose"], dtype=np.float64)
    success = np.asarray(batch["success"])
    displacement = np.asarray(batch["displacement_m"], dtype=np.float64)
    expected = np.asarray(batch["expected_displacement_m"], dtype=np.float64)
    for a, action in enumerate(actions):
        columns[f"success_{action}"] = pa.array(success[:, a], type=pa.bool_())
        columns[f"displacement_m_{action}"] = pa.array(displacement[:, a], type=pa.float64())
        columns[f"expected_displacement_m_{action}"] = pa.array(expected[:, a], type=pa.float64())
        columns[f"final_pose_{action}"] = pa.FixedSizeListArray.from_arrays(pa.array(poses[:, a, :].reshape(-1), type=pa.float64()), 3)
        columns[f"contacts_{action}"] = pa.array([c[a] for c in batch["contacts"]], type=pa.list_(pa.int32()))
    table = pa.table(columns)
    assert table.column_names == column_names(actions), "episode_table and COLUMNS disagree"
    return table


def repair_command(directory: Path, config: Mapping[str, Any]) -> str:
    """The ``afford collect traversability`` command that completes and repairs ``directory``."""
    dataset, episode = config.get("dataset", {}), config.get("episode", {})
    words = ["afford", "collect", "traversability", "--out", str(directory)]
    for flag, value in (
        ("--episodes", dataset.get("episodes")),
        ("--seed", dataset.get("seed")),
        ("--objects", episode.get("n_objects")),
        ("--shard-size", dataset.get("shard_size")),
    ):
        if value is not None:
            words += [flag, str(value)]
    if episode.get("kinds"):
        words += ["--kinds", *map(str, episode["kinds"])]
    return shlex.join(words)


store.register_kind(
    store.DatasetKind(
        name=KIND,
        repair_command=repair_command,
        options={"dataset.seed": "--seed", "dataset.shard_size": "--shard-size", "episode.n_objects": "--objects", "episode.kinds": "--kinds"},
    )
)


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


def open(directory: str | os.PathLike[str], *, verify: bool = True) -> TraversabilityDataset:  # noqa: A001 - the documented name
    """Opens a dataset directory written by ``afford collect traversability``.

    Parameters
    ----------
    directory : path
        The dataset directory.
    verify : bool, default True
        Check every shard against its manifest sha256 before using it (one sha256 pass over
        the bytes read; measured in the README's "Reliability"). ``False`` skips the hash but
        still names a missing or unreadable shard.

    Raises
    ------
    afford.DatasetError
        The directory does not exist, is not a dataset, or holds no committed shard.
    afford.CorruptShardError
        A shard is missing, truncated or corrupt; the message names it, the expected and found
        sha256 and the ``afford collect`` command that repairs it.
    """
    from afford.sim import ACTIONS

    config, table, _ = store.read(directory, verify=verify)
    return TraversabilityDataset(Path(directory), table, config, ACTIONS)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
