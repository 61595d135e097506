"""Dataset collection: ``afford collect traversability``.

Episodes are simulated in Rust (rayon over episodes, GIL released) a shard at a time and
written through the generic store, :class:`afford.data.store.DatasetWriter` (locking,
verify-before-resume, repair, atomic commits). Every episode is a pure function of (root seed, episode id),
and shard boundaries are fixed by ``shard_size`` alone, so the shards are byte-identical
whatever ``workers`` is, and a run killed at any point resumes where it stopped.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from afford import _core
from afford.data import store, traversability
from afford.exceptions import InvalidParameterError
from afford.scanner import Scanner
from afford.sim import ACTIONS, OBJECT_KINDS

__all__ = ["TraversabilityCollectConfig", "collect_traversability", "episode_table"]

SHARD_SIZE = 100
"""Episodes per shard: small enough that a kill loses little, large enough for good Parquet."""

_EPISODE_DEFAULTS: dict[str, Any] = dict(_core.TRAVERSABILITY_EPISODE_DEFAULTS)


@dataclass(frozen=True, kw_only=True)
class TraversabilityCollectConfig:
    """What ``afford collect traversability`` collects (CLI flags override these)."""

    episodes: int = 3000
    seed: int = 0
    # Episode defaults come from afford-sim's EpisodeConfig, their one home.
    n_objects: int = int(_EPISODE_DEFAULTS["n_objects"])
    kinds: Sequence[str] = field(default_factory=lambda: list(OBJECT_KINDS))
    min_distance_m: float = float(_EPISODE_DEFAULTS["min_distance_m"])
    max_distance_m: float = float(_EPISODE_DEFAULTS["max_distance_m"])
    shard_size: int = SHARD_SIZE

    def validate(self) -> None:
        for name in ("episodes", "n_objects", "shard_size"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < (1 if name != "n_objects" else 0):
                raise InvalidParameterError(f"invalid {name} = {value!r}: must be a positive integer")
        if not isinstance(self.seed, (int, np.integer)) or not 0 <= self.seed < 2**64:
            raise InvalidParameterError(f"invalid seed = {self.seed!r}: must be an integer in [0, 2**64)")
        unknown = [k for k in self.kinds if k not in OBJECT_KINDS]
        if unknown or not self.kinds:
            raise InvalidParameterError(f"invalid kinds = {list(self.kinds)!r}: choose from {', '.join(OBJECT_KINDS)}")

    def to_toml(self) -> dict[str, dict[str, Any]]:
        """The resolved config as written to ``config.toml``."""
        return {
            "dataset": {
                "kind": "traversability",
                "format_version": store.FORMAT_VERSION,
                "episodes": int(self.episodes),
                "seed": int(self.seed),
                "shard_size": int(self.shard_size),
            },
            "episode": {
                "n_objects": int(self.n_objects),
                "kinds": list(self.kinds),
                "min_distance_m": float(self.min_distance_m),
                "max_distance_m": float(self.max_distance_m),
            },
            # The collection scans with the default scanner; record its geometry.
            "scanner": Scanner().config,
        }


def episode_table(batch: dict[str, Any], root_seed: int) -> pa.Table:
    """The Arrow table of one batch returned by ``_core.collect_traversability`` (schema:
    :data:`afford.data.traversability.COLUMNS`)."""
    return traversability.episode_table(batch, root_seed, ACTIONS)


def _collect_batch(config: TraversabilityCollectConfig, episode_ids: list[int], threads: int | None) -> dict[str, Any]:
    """Episodes ``episode_ids`` of ``config``, simulated in Rust with the GIL released."""
    return _core.collect_traversability(
        episode_ids,
        root_seed=int(config.seed),
        n_objects=int(config.n_objects),
        kinds=list(config.kinds),
        min_distance_m=float(config.min_distance_m),
        max_distance_m=float(config.max_distance_m),
        threads=threads,
    )


def collect_traversability(
    out: str | os.PathLike[str],
    config: TraversabilityCollectConfig = TraversabilityCollectConfig(),
    *,
    workers: int | None = None,
    progress: bool = True,
    note: Callable[[str], object] | None = None,
) -> Path:
    """Collects (or completes) the traversability dataset in ``out``.

    Parameters
    ----------
    out : path
        The dataset directory; created if needed. If it already holds shards of the same
        config, they are verified and only the missing or bad ones are (re)collected.
    config : TraversabilityCollectConfig
    workers : int, optional
        Threads to simulate on (default: all cores). The result does not depend on it.
    progress : bool, default True
        Show a tqdm progress bar (in episodes).
    note : callable, optional
        Receives one line per repair (a corrupt, truncated or missing shard regenerated, a
        torn manifest line dropped, temporary files removed); default: print to stdout.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    afford.DatasetError
        ``out`` holds a dataset of another config.
    afford.DatasetLockedError
        Another process is writing ``out``.
    afford.StorageError
        ``out`` cannot be created or written (a file in the way, read-only, disk full).
    afford.InvalidParameterError
        Invalid counts, seed or kinds.
    KeyboardInterrupt
        Ctrl-C (checked between small batches of episodes); the shards committed so far stay,
        and the same command resumes.
    """
    from tqdm import tqdm

    config.validate()
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 1):
        raise InvalidParameterError(f"invalid workers = {workers!r}: must be a positive integer")
    say = note if note is not None else print
    with store.DatasetWriter(out, config.to_toml(), metadata=traversability.shard_metadata()) as writer:
        for line in writer.report.notes():
            say(line)
        todo = writer.missing(store.plan_shards(config.episodes, config.shard_size))
        done_episodes = config.episodes - sum(shard.rows for shard in todo)
        with tqdm(total=config.episodes, initial=done_episodes, unit="episode", disable=not progress, desc="collect") as bar:
            for shard in todo:
                batch = _collect_batch(config, list(range(shard.start, shard.stop)), workers)
                writer.write(shard, episode_table(batch, int(config.seed)))
                bar.update(shard.rows)
    return Path(out)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
