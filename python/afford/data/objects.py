"""The object-views dataset (seed 002, ``afford collect objects``): one row per turntable view
of an object of :mod:`afford.objects`, with what the robot's perception made of it.

Item ``i`` is view ``i`` of :func:`plan_views`: instances in :func:`afford.objects.object_set`
order, then elevations, then turntable angles. Each view is rendered by the rig's Kinect with
its noise on (seeded per view), localised by :func:`afford.tabletop.localise` (planes,
clusters, boxes; the candidate nearest the turntable axis is the object) and described by
:func:`afford.tabletop.describe` (2D + VFH, D = 564) on the HD camera's window around the
object's box (:func:`afford.tabletop.render_hd_window`: the same pixels the whole HD image
would have there; the whole image is rendered only when nothing is found or the true box
reaches the window's edge). The ground-truth columns
(``truth_hd_box``, ``iou_hd``) only check the localisation; no learner reads them.
:data:`COLUMNS` is the schema's one home (the README's "Dataset format" is checked against it).
"""

from __future__ import annotations

import json
import os
import shlex
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa

from afford.data import store
from afford.data.traversability import Column
from afford.tabletop import DESCRIPTOR_DIMS

__all__ = [
    "COLUMNS", "DESCRIPTOR_WIDTH", "KIND", "ObjectViews", "View", "open", "plan_views", "repair_command", "shard_metadata",
    "view_table",
]

KIND = "objects"
"""``[dataset] kind`` of an object-views dataset."""

DESCRIPTOR_WIDTH = DESCRIPTOR_DIMS["2d"] + DESCRIPTOR_DIMS["vfh"]
"""564: the 2D descriptor's 256 values, then the VFH's 308."""

COLUMNS: tuple[Column, ...] = (
    Column("view_id", "uint64", "", "view number: instances in afford.objects.object_set order, then elevations, then turntable angles"),
    Column("object", "string", "", "the instance's name (e.g. soda_can_1): the label of instance-level recognition"),
    Column("category", "string", "", "its category (afford.objects.CATEGORIES): the label of category-level recognition"),
    Column("instance", "int64", "", "0-based instance number within the category"),
    Column("elevation_deg", "float64", "deg", "camera elevation above the table plane"),
    Column("turn_deg", "float64", "deg", "turntable angle (the object's yaw)"),
    Column("render_seed", "uint64", "", "seed of the view's Kinect noise (a function of the dataset seed and view_id)"),
    Column("candidates", "int64", "", "object candidates the localisation found in the Kinect frame"),
    Column("found", "bool", "", "a candidate was taken as the object (the one whose centroid is nearest the turntable axis)"),
    Column("kinect_box", "fixed_size_list<int32>[4]", "px", "its box (u0, v0, u1, v1) in the Kinect image, eq. 3.7; null if not found"),
    Column("depth_m", "float64", "m", "its median depth, at which the box is carried into the HD image; null if not found"),
    Column("hd_box", "fixed_size_list<float64>[4]", "px", "its box (x0, y0, x1, y1) in the HD image, eqs. 3.8-3.12; null if not found"),
    Column("n_points", "int64", "", "its points in the 5 mm voxel cloud; null if not found"),
    Column("truth_hd_box", "fixed_size_list<float64>[4]", "px", "ground truth: the object's pixel box in the HD image (evaluation only); null if unseen"),
    Column("iou_hd", "float64", "1", "ground truth: IoU of hd_box with truth_hd_box (evaluation only); null if not found or unseen"),
    Column("descriptor", f"fixed_size_list<float64>[{DESCRIPTOR_WIDTH}]", "1", "the joint descriptor: 2D (256) then VFH (308); null if not found"),
)


@dataclass(frozen=True)
class View:
    """One planned view: which instance, from which elevation, at which turntable angle."""

    view_id: int
    instance_index: int
    elevation_deg: float
    turn_deg: float


def plan_views(n_instances: int, elevations_deg: Sequence[float], turn_step_deg: float) -> list[View]:
    """Every view of a collection, in ``view_id`` order (see the module docstring)."""
    turns = [i * turn_step_deg for i in range(int(round(360.0 / turn_step_deg)))]
    views: list[View] = []
    for k in range(n_instances):
        for elevation in elevations_deg:
            for turn in turns:
                views.append(View(len(views), k, float(elevation), float(turn)))
    return views


def shard_metadata() -> dict[str, str]:
    """The kind-specific key-value metadata of every shard: the schema."""
    return {"afford.columns": json.dumps([c.__dict__ for c in COLUMNS], sort_keys=True)}


def _fixed(values: list[Any], width: int, dtype: pa.DataType, np_dtype: Any) -> pa.Array:
    """A fixed-size-list column with nulls where a value is None."""
    mask = np.array([v is None for v in values], dtype=bool)
    flat = np.array([np.zeros(width) if v is None else v for v in values], dtype=np_dtype).reshape(-1)
    return pa.FixedSizeListArray.from_arrays(pa.array(flat, type=dtype), width, mask=pa.array(mask))


def view_table(rows: Sequence[Mapping[str, Any]]) -> pa.Table:
    """The Arrow table of observed views (each a dict with the keys of :data:`COLUMNS`)."""
    plain = {
        "view_id": pa.uint64(), "object": pa.string(), "category": pa.string(), "instance": pa.int64(),
        "elevation_deg": pa.float64(), "turn_deg": pa.float64(), "render_seed": pa.uint64(), "candidates": pa.int64(),
        "found": pa.bool_(),
    }
    columns: dict[str, pa.Array] = {name: pa.array([r[name] for r in rows], type=t) for name, t in plain.items()}
    columns["kinect_box"] = _fixed([r["kinect_box"] for r in rows], 4, pa.int32(), np.int32)
    columns["depth_m"] = pa.array([r["depth_m"] for r in rows], type=pa.float64())
    columns["hd_box"] = _fixed([r["hd_box"] for r in rows], 4, pa.float64(), np.float64)
    columns["n_points"] = pa.array([r["n_points"] for r in rows], type=pa.int64())
    columns["truth_hd_box"] = _fixed([r["truth_hd_box"] for r in rows], 4, pa.float64(), np.float64)
    columns["iou_hd"] = pa.array([r["iou_hd"] for r in rows], type=pa.float64())
    columns["descriptor"] = _fixed([r["descriptor"] for r in rows], DESCRIPTOR_WIDTH, pa.float64(), np.float64)
    table = pa.table(columns)
    assert table.column_names == [c.name for c in COLUMNS], "view_table and COLUMNS disagree"
    return table


def repair_command(directory: Path, config: Mapping[str, Any]) -> str:
    """The ``afford collect objects`` command that completes and repairs ``directory``."""
    dataset, views = config.get("dataset", {}), config.get("views", {})
    words = ["afford", "collect", "objects", "--out", str(directory), "--seed", str(dataset.get("seed", 0))]
    if views.get("turn_step_deg") is not None:
        words += ["--turn-step", str(views["turn_step_deg"])]
    if views.get("instances") is not None:
        words += ["--instances", str(views["instances"])]
    return shlex.join(words)


store.register_kind(
    store.DatasetKind(
        name=KIND,
        repair_command=repair_command,
        options={"dataset.seed": "--seed", "views.turn_step_deg": "--turn-step", "views.instances": "--instances"},
    )
)


class ObjectViews:
    """An object-views dataset read from its shards (see :func:`open`).

    Attributes
    ----------
    descriptors : ndarray of float64, shape (n_found, 564)
        The joint descriptors of the views where the object was found.
    objects, categories : ndarray of str, shape (n_found,)
        Their instance and category labels.
    table : pyarrow.Table
        Every view, found or not, every column.
    config : dict
        The resolved ``config.toml``.
    """

    def __init__(self, directory: Path, table: pa.Table, config: dict[str, Any]) -> None:
        self.directory, self.table, self.config = directory, table, config
        found = table.filter(table.column("found"))
        n = found.num_rows
        self.view_ids: npt.NDArray[np.uint64] = found.column("view_id").to_numpy()
        self.descriptors: npt.NDArray[np.float64] = (
            found.column("descriptor").combine_chunks().flatten().to_numpy().reshape(n, DESCRIPTOR_WIDTH)
        )
        self.objects: npt.NDArray[np.str_] = np.asarray(found.column("object").to_pylist(), dtype=str)
        self.categories: npt.NDArray[np.str_] = np.asarray(found.column("category").to_pylist(), dtype=str)

    def __len__(self) -> int:
        return int(self.table.num_rows)

    def __repr__(self) -> str:
        return f"ObjectViews({str(self.directory)!r}, views={len(self)}, found={len(self.descriptors)})"


def open(directory: str | os.PathLike[str], *, verify: bool = True) -> ObjectViews:  # noqa: A001 - the documented name
    """Opens a dataset directory written by ``afford collect objects``.

    Raises
    ------
    afford.DatasetError
        Not a dataset, or no committed shard.
    afford.CorruptShardError
        A shard is missing or corrupt (the message gives the command that repairs it).
    """
    config, table, _ = store.read(directory, verify=verify)
    return ObjectViews(Path(directory), table, config)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
