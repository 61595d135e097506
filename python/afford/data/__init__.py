"""Datasets: directories of Parquet shards that any Arrow reader can open.

Every dataset kind afford writes goes through one store, :mod:`afford.data.store` (its module
docs give the layout, the guarantees and the API a new kind copies): shards committed whole
through a manifest, verified on open and on resume, repaired byte-identically, one writer at a
time, and a named error for every filesystem fault. The kinds:

* :mod:`afford.data.traversability` (seed 000, ``afford collect traversability``): one row
  per episode; its columns are in :data:`afford.data.traversability.COLUMNS` and the README's
  "Dataset format".
* :mod:`afford.data.affordances` (seed 001, ``afford collect affordances``): one row per
  tabletop interaction (perceived object, action, detected effects, truth beside); columns in
  :data:`afford.data.affordances.COLUMNS`.
* :mod:`afford.data.online_runs` (seed 003, ``afford reproduce online-traversability``, in
  ``OUT/runs``): one row per navigation run; columns in
  :data:`afford.data.online_runs.COLUMNS` and the README's "Dataset format".

The files need nothing of afford to read: ``pyarrow.parquet.read_table(DIR + "/shards")``,
``pandas.read_parquet``, ``polars.read_parquet(DIR + "/shards/*.parquet")`` or duckdb's
``read_parquet`` all work.
"""

from __future__ import annotations

import os as _os
import sys as _sys
from pathlib import Path as _Path
from typing import Any as _Any
from typing import TextIO as _TextIO

from afford.data import affordances, objects, online_runs, store, traversability
from afford.data.store import (
    FORMAT_VERSION,
    ShardProblem,
    ShardRecord,
    committed_shards,
    config_hash,
    dump_toml,
    repair_hint,
    verify,
)
from afford.data.traversability import TraversabilityDataset

__all__ = [
    "FORMAT_VERSION",
    "ShardProblem",
    "ShardRecord",
    "TraversabilityDataset",
    "affordances",
    "committed_shards",
    "config_hash",
    "dump_toml",
    "objects",
    "online_runs",
    "open",
    "repair_hint",
    "report_verification",
    "store",
    "traversability",
    "verify",
]


def open(directory: str | _os.PathLike[str], *, verify: bool = True) -> _Any:  # noqa: A001 - the documented name
    """Opens a dataset directory of the kinds that have a reader here: ``affordances``
    (:func:`afford.data.affordances.open`) or ``traversability``
    (:func:`afford.data.traversability.open`, also for a config without a kind), chosen by
    ``config.toml``'s ``[dataset] kind``.

    Raises
    ------
    afford.DatasetError, afford.CorruptShardError
        As the kind's reader.
    """
    import tomllib

    from afford.data.store import CONFIG

    path = _Path(directory) / CONFIG
    kind = ""
    if path.is_file():
        try:
            kind = str(tomllib.loads(path.read_text(encoding="utf-8")).get("dataset", {}).get("kind", ""))
        except (OSError, tomllib.TOMLDecodeError):
            kind = ""  # the kind's reader names the problem
    if kind == affordances.KIND:
        return affordances.open(directory, verify=verify)
    return traversability.open(directory, verify=verify)


def report_verification(directory: str | _os.PathLike[str], *, out: _TextIO | None = None, err: _TextIO | None = None) -> int:
    """``afford data verify DIR``: prints one line per bad shard on ``out`` (stdout) and a
    summary on ``err`` (stderr); returns the number of bad shards (the CLI exits with 5, its
    dataset-error code, when it is not 0).

    Raises
    ------
    afford.DatasetError
        ``directory`` does not exist or is not a dataset.
    """
    out = out if out is not None else _sys.stdout
    err = err if err is not None else _sys.stderr
    problems = verify(directory)
    for problem in problems:
        print(problem.line(), file=out)
    records = committed_shards(directory)
    if problems:
        print(f"{len(problems)} bad of {len(records)} committed shard(s); repair with: {repair_hint(directory)}", file=err)
        return len(problems)
    rows = sum(r.rows for r in records.values())
    print(f"{directory}: {len(records)} shard(s), {rows} rows, all match the manifest", file=err)
    return 0


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
