"""The generic dataset store: every dataset afford writes is a directory of Parquet shards.

Layout::

    DIR/config.toml        the resolved configuration (tables of scalars and lists)
    DIR/manifest.jsonl     one line per committed shard (id, item range, rows, bytes, sha256,
                           afford version, config hash)
    DIR/shards/NNNNNN.parquet
    DIR/writer.lock        the writer's advisory lock (flock); holds the writer's pid

What the store promises, for every dataset kind:

* **Whole shards only.** A shard is encoded in memory, written to ``NNNNNN.parquet.tmp``,
  fsynced and renamed into place, and only then is its manifest line appended and fsynced: the
  line is the commit. ``config.toml`` and a rewritten manifest go through the same temp file +
  rename (:mod:`afford._fs`).
* **Verified.** Readers check each shard against its manifest sha256 (and byte count) and
  raise :class:`afford.CorruptShardError` naming the shard, both hashes and the command that
  repairs it; :func:`verify` checks a whole directory (``afford data verify DIR``).
* **Repaired on resume.** A writer first deletes stray temporary files, drops a torn last
  manifest line (a power cut mid-append), verifies every committed shard, and regenerates what
  is missing, truncated or corrupt, byte-identically, because a shard is a pure function of
  the config and its item range. The manifest is then rewritten atomically. Its
  :class:`WriteReport` says what was repaired.
* **One writer.** The writer holds ``flock(writer.lock)`` for the whole run; a second writer
  fails at once with :class:`afford.DatasetLockedError` naming the directory and the running
  pid. Readers never take the lock. The kernel drops the lock of a killed process.
* **Named filesystem errors.** A parent that cannot be created, a read-only directory, a full
  disk, a file where the directory should be: :class:`afford.StorageError` naming the path and
  the cause; nothing half-written is committed.
* **Self-describing files.** Each shard's Parquet key-value metadata carries
  ``afford.dataset_kind``, ``afford.format_version``, ``afford.version``,
  ``afford.config_hash`` and whatever the kind adds (e.g. its feature layout).

A new dataset kind uses it like ``afford.collect.collect_traversability`` does::

    from afford.data import store

    store.register_kind(store.DatasetKind(name="my_kind", repair_command=my_command))
    config = {"dataset": {"kind": "my_kind", "format_version": store.FORMAT_VERSION,
                          "episodes": n, "seed": s, "shard_size": k}, ...}
    with store.DatasetWriter(out, config, metadata={"my_kind.layout": "..."}) as writer:
        for shard in writer.missing(store.plan_shards(n, k)):
            writer.write(shard, make_table(shard.start, shard.stop))   # a pyarrow.Table
    print("\\n".join(writer.report.notes()))

and reads with ``config, table = store.read(DIR)`` (verified). ``[dataset] episodes`` is the
item count: a larger count extends the same dataset (it is left out of the config hash), and a
short last shard of a smaller run is regenerated whole.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import tomllib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

import afford
from afford import _fs
from afford.exceptions import CorruptShardError, DatasetError, DatasetLockedError

__all__ = [
    "FORMAT_VERSION",
    "DatasetKind",
    "DatasetWriter",
    "ShardPlan",
    "ShardProblem",
    "ShardRecord",
    "WriteReport",
    "committed_shards",
    "config_hash",
    "dump_toml",
    "plan_shards",
    "read",
    "register_kind",
    "repair_hint",
    "verify",
]

FORMAT_VERSION = 2
"""Version of the on-disk layout; bumped when a reader could misread older files.
2: shards carry key-value metadata, manifest lines their byte count."""

CONFIG = "config.toml"
MANIFEST = "manifest.jsonl"
SHARDS = "shards"
LOCK = "writer.lock"

_PARQUET_OPTIONS: dict[str, Any] = dict(compression="zstd", compression_level=3, use_dictionary=False, write_statistics=False)
"""Fixed writer settings: the same table always gives the same bytes."""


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


def _episodes(config: Mapping[str, Mapping[str, Any]]) -> int:
    return int(config.get("dataset", {}).get("episodes", 0))


# ---------------------------------------------------------------------------------------------
# dataset kinds: what a reader says to do about a bad shard


@dataclass(frozen=True, kw_only=True)
class DatasetKind:
    """A kind of dataset (``[dataset] kind`` in ``config.toml``).

    Attributes
    ----------
    name : str
    repair_command : callable (directory, config) -> str
        The command a user runs to regenerate the dataset's bad shards.
    """

    name: str
    repair_command: Callable[[Path, Mapping[str, Any]], str]


_KINDS: dict[str, DatasetKind] = {}


def register_kind(kind: DatasetKind) -> None:
    """Makes ``kind`` known to readers (for the repair command in their error messages)."""
    _KINDS[kind.name] = kind


def _repair_command(root: Path, config: Mapping[str, Any]) -> str:
    kind = _KINDS.get(str(config.get("dataset", {}).get("kind", "")))
    if kind is None:
        return f"the command that wrote {str(root)!r}, with the same options"
    return kind.repair_command(root, config)


# ---------------------------------------------------------------------------------------------
# manifest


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
    bytes: int | None = None
    """Size of the shard file; ``None`` in manifests of format 1."""

    def to_json(self) -> str:
        entry: dict[str, Any] = {
            "shard_id": self.shard_id,
            "episodes": [self.first_episode, self.first_episode + self.rows],
            "rows": self.rows,
            "file": self.file,
            "sha256": self.sha256,
            "afford_version": self.afford_version,
            "config_hash": self.config_hash,
        }
        if self.bytes is not None:
            entry["bytes"] = self.bytes
        return json.dumps(entry, sort_keys=True)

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
            bytes=None if entry.get("bytes") is None else int(entry["bytes"]),
        )


def _read_text(path: Path, doing: str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except OSError as e:
        raise _fs.storage_error(e, path, doing) from None


def _parse_manifest(root: Path) -> tuple[dict[int, ShardRecord], str | None]:
    """The committed records by shard id (a later line for a shard supersedes an earlier one)
    and the torn last line, if the last append was cut short."""
    path = root / MANIFEST
    if not path.exists():
        return {}, None
    text = _read_text(path, "read manifest")
    torn = None
    if text and not text.endswith("\n"):
        cut = text.rfind("\n") + 1
        text, torn = text[:cut], text[cut:]
    records: dict[int, ShardRecord] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        try:
            record = ShardRecord.from_json(line)
        except (ValueError, KeyError, TypeError, IndexError) as e:
            raise DatasetError(f"{path}: line {number} is not a shard record ({e}); rerun the collection to repair it") from e
        records[record.shard_id] = record
    return records, torn


def committed_shards(directory: str | os.PathLike[str]) -> dict[int, ShardRecord]:
    """The shards whose manifest line was committed, by shard id. A final line without its
    newline (an append cut short, or one a running writer is making) is not a commit."""
    return _parse_manifest(Path(directory))[0]


def _manifest_text(records: Mapping[int, ShardRecord]) -> str:
    return "".join(records[k].to_json() + "\n" for k in sorted(records))


# ---------------------------------------------------------------------------------------------
# verification


@dataclass(frozen=True, kw_only=True)
class ShardProblem:
    """A committed shard (or manifest line) that is not what the manifest says.

    ``reason`` is ``"missing"``, ``"truncated"``, ``"hash mismatch"``, ``"unreadable"`` or
    ``"torn manifest line"``.
    """

    path: Path
    reason: str
    shard_id: int | None = None
    expected_sha256: str | None = None
    found_sha256: str | None = None
    detail: str = ""

    def line(self) -> str:
        """One line for ``afford data verify``: path, reason, hashes."""
        parts = [f"{self.path}: {self.reason}"]
        if self.detail:
            parts.append(self.detail)
        if self.expected_sha256 is not None and self.found_sha256 is not None:
            parts.append(f"expected sha256 {self.expected_sha256}, found {self.found_sha256}")
        return "; ".join(parts)


def _check_shard(root: Path, record: ShardRecord) -> tuple[bytes | None, ShardProblem | None]:
    """The shard's bytes if they match the record, else the problem."""
    path = root / record.file
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None, ShardProblem(path=path, reason="missing", shard_id=record.shard_id, expected_sha256=record.sha256)
    except IsADirectoryError as e:
        return None, ShardProblem(path=path, reason="unreadable", shard_id=record.shard_id, detail=str(e))
    except OSError as e:
        raise _fs.storage_error(e, path, "read shard") from None
    found = hashlib.sha256(data).hexdigest()
    if found == record.sha256:
        return data, None
    if (record.bytes is not None and len(data) < record.bytes) or not data.endswith(b"PAR1"):
        size = f"{len(data)} of {record.bytes} bytes" if record.bytes is not None else f"{len(data)} bytes, no Parquet footer"
        reason, detail = "truncated", size
    else:
        reason, detail = "hash mismatch", ""
    return None, ShardProblem(
        path=path, reason=reason, shard_id=record.shard_id, expected_sha256=record.sha256, found_sha256=found, detail=detail
    )


def _dataset_root(directory: str | os.PathLike[str], parameter: str = "directory") -> Path:
    root = Path(directory)
    if not root.exists():
        raise DatasetError(f"{parameter} = {str(root)!r} does not exist")
    if not root.is_dir():
        raise DatasetError(f"{parameter} = {str(root)!r} is not a directory")
    if not (root / CONFIG).exists():
        raise DatasetError(f"{parameter} = {str(root)!r} is not an afford dataset (no {CONFIG})")
    return root


def verify(directory: str | os.PathLike[str]) -> list[ShardProblem]:
    """Checks every committed shard of a dataset against its manifest line.

    Parameters
    ----------
    directory : path
        A dataset directory.

    Returns
    -------
    list of ShardProblem
        One per bad shard (and one for a torn last manifest line), in shard order; empty if
        the dataset is whole. ``afford data verify DIR`` prints their :meth:`ShardProblem.line`.

    Raises
    ------
    afford.DatasetError
        ``directory`` does not exist or is not a dataset.
    """
    root = _dataset_root(directory)
    records, torn = _parse_manifest(root)
    problems = [p for r in sorted(records.values(), key=lambda r: r.shard_id) if (p := _check_shard(root, r)[1])]
    if torn is not None:
        problems.append(ShardProblem(path=root / MANIFEST, reason="torn manifest line", detail=f"last line cut short: {torn[:40]!r}"))
    return problems


def repair_hint(directory: str | os.PathLike[str]) -> str:
    """The command that repairs the dataset in ``directory`` (from its ``config.toml``)."""
    root = Path(directory)
    try:
        config = tomllib.loads((root / CONFIG).read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError):
        config = {}
    return _repair_command(root, config)


# ---------------------------------------------------------------------------------------------
# reading


def read(directory: str | os.PathLike[str], *, verify: bool = True) -> tuple[dict[str, Any], pa.Table, list[ShardRecord]]:
    """Reads a whole dataset: its config, its committed shards as one table (item order) and
    their records.

    Parameters
    ----------
    directory : path
    verify : bool, default True
        Check each shard against its manifest sha256 (costs one sha256 pass over the bytes
        read, about 1 GB/s; see the README's "Reliability").

    Raises
    ------
    afford.DatasetError
        ``directory`` does not exist, is not a dataset, or holds no committed shard.
    afford.CorruptShardError
        A shard is missing, truncated, differs from its manifest sha256, or is not Parquet;
        the message names the shard, the hashes and the command that repairs it.
    afford.StorageError
        The filesystem refused a read.
    """
    root = _dataset_root(directory)
    config = tomllib.loads(_read_text(root / CONFIG, "read config"))
    records = sorted(committed_shards(root).values(), key=lambda r: r.first_episode)
    if not records:
        raise DatasetError(f"directory = {str(root)!r} holds no committed shard")
    tables = []
    for record in records:
        if verify:
            data, problem = _check_shard(root, record)
            if problem is not None:
                raise _corrupt(root, config, problem)
        else:
            path = root / record.file
            try:
                data = path.read_bytes()
            except FileNotFoundError:
                raise _corrupt(root, config, ShardProblem(path=path, reason="missing", shard_id=record.shard_id)) from None
            except OSError as e:
                raise _fs.storage_error(e, path, "read shard") from None
        assert data is not None
        try:
            table = pq.read_table(pa.BufferReader(data))
        except (pa.ArrowException, OSError) as e:
            problem = ShardProblem(path=root / record.file, reason="unreadable", shard_id=record.shard_id, detail=f"not Parquet: {e}")
            raise _corrupt(root, config, problem) from None
        if table.num_rows != record.rows:
            problem = ShardProblem(
                path=root / record.file, reason="unreadable", shard_id=record.shard_id, detail=f"{table.num_rows} rows, manifest says {record.rows}"
            )
            raise _corrupt(root, config, problem)
        tables.append(table)
    return config, pa.concat_tables(tables), records


def _corrupt(root: Path, config: Mapping[str, Any], problem: ShardProblem) -> CorruptShardError:
    return CorruptShardError(f"shard {problem.line()}. Repair it with: {_repair_command(root, config)}")


# ---------------------------------------------------------------------------------------------
# writing


@dataclass(frozen=True)
class ShardPlan:
    """Shard ``shard_id`` holds items ``start`` (inclusive) to ``stop`` (exclusive)."""

    shard_id: int
    start: int
    stop: int

    @property
    def rows(self) -> int:
        return self.stop - self.start


def plan_shards(n_items: int, shard_size: int) -> list[ShardPlan]:
    """Items ``0 .. n_items`` in shards of ``shard_size`` (the last one may be short). The
    boundaries depend on nothing else, so the bytes do not depend on workers or resumes."""
    return [ShardPlan(i, i * shard_size, min((i + 1) * shard_size, n_items)) for i in range((n_items + shard_size - 1) // shard_size)]


@dataclass
class WriteReport:
    """What a :class:`DatasetWriter` run did."""

    directory: Path
    written: list[int] = field(default_factory=list)
    """Shard ids written this run, repaired ones included."""
    repaired: list[ShardProblem] = field(default_factory=list)
    """Committed shards found bad (and the torn manifest line) that this run regenerates."""
    stray_temporaries: list[str] = field(default_factory=list)
    """Temporary files of a killed run, deleted."""

    def notes(self) -> list[str]:
        """One line per repair, for the user: what was found and what was done."""
        out = []
        for p in self.repaired:
            what = f"shard {p.shard_id:06d}" if p.shard_id is not None else "manifest"
            detail = f" ({p.detail})" if p.detail and p.reason != "torn manifest line" else ""
            out.append(f"repaired: {what} was {p.reason}{detail} at {p.path}; regenerated")
        if self.stray_temporaries:
            out.append(f"removed {len(self.stray_temporaries)} temporary file(s) of an interrupted run: {', '.join(self.stray_temporaries)}")
        return out


def _holder(lock_path: Path) -> str:
    """The pid (and command line, where readable) of the process holding the lock."""
    try:
        pid = lock_path.read_text(encoding="utf-8").strip()
    except OSError:
        return "another process"
    if not pid.isdigit():
        return "another process"
    try:
        command = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        command = ""
    return f"pid {pid}" + (f" ({command})" if command else "")


class DatasetWriter:
    """Writes (creates, completes or repairs) one dataset directory; a context manager.

    Entering it creates the directory, takes the writer lock, checks or writes
    ``config.toml``, deletes temporary files of a killed run, drops a torn last manifest line
    and verifies every committed shard. :meth:`missing` then says which shards of a plan
    to (re)generate, :meth:`write` commits one, and :attr:`report` says what was repaired.

    Parameters
    ----------
    directory : path
        The dataset directory (created with its parents if needed).
    config : mapping of table name to mapping
        The resolved config; ``[dataset] kind`` names the dataset kind.
    metadata : mapping of str to str, optional
        Extra Parquet key-value metadata for every shard (e.g. the feature layout).
    parameter : str, default "out"
        The name errors give the directory.

    Raises
    ------
    afford.DatasetLockedError
        Another process is writing the directory.
    afford.DatasetError
        The directory holds a dataset of another config.
    afford.StorageError
        The directory cannot be created or written.
    """

    def __init__(
        self,
        directory: str | os.PathLike[str],
        config: Mapping[str, Mapping[str, Any]],
        *,
        metadata: Mapping[str, str] | None = None,
        parameter: str = "out",
    ) -> None:
        self.root = Path(directory)
        self.config = {table: dict(entries) for table, entries in config.items()}
        self.digest = config_hash(self.config)
        self.parameter = parameter
        kind = str(self.config.get("dataset", {}).get("kind", "dataset"))
        self.metadata: dict[bytes, bytes] = {
            b"afford.dataset_kind": kind.encode(),
            b"afford.format_version": str(self.config.get("dataset", {}).get("format_version", FORMAT_VERSION)).encode(),
            b"afford.version": afford.__version__.encode(),
            b"afford.config_hash": self.digest.encode(),
        }
        self.metadata.update({k.encode(): v.encode() for k, v in (metadata or {}).items()})
        self.report = WriteReport(self.root)
        self.records: dict[int, ShardRecord] = {}
        self._lock_fd: int | None = None

    # -- entering: lock, config, clean-up, verification ------------------------------------

    def __enter__(self) -> DatasetWriter:
        _fs.ensure_directory(self.root, parameter=self.parameter)
        self._lock()
        try:
            self._prepare()
        except BaseException:
            self._unlock()
            raise
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None, tb: TracebackType | None) -> None:
        self._unlock()

    def _lock(self) -> None:
        path = self.root / LOCK
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as e:
            raise _fs.storage_error(e, path, "create lock file") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            os.close(fd)
            if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise DatasetLockedError(
                    f"{self.parameter} = {str(self.root)!r} is being written by {_holder(path)}; "
                    "wait for it to finish or write to another directory"
                ) from None
            raise _fs.storage_error(e, path, "lock") from None
        try:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError as e:
            os.close(fd)
            raise _fs.storage_error(e, path, "write lock file") from None
        self._lock_fd = fd

    def _unlock(self) -> None:
        if self._lock_fd is not None:
            # Closing the descriptor releases the flock; the file stays (a reader never needs it).
            os.close(self._lock_fd)
            self._lock_fd = None

    def _prepare(self) -> None:
        root = self.root
        _fs.ensure_directory(root / SHARDS, parameter=self.parameter)
        self._remove_temporaries()
        config_path = root / CONFIG
        if config_path.exists():
            try:
                existing = tomllib.loads(_read_text(config_path, "read config"))
            except tomllib.TOMLDecodeError as e:
                raise DatasetError(f"{config_path} is not valid TOML ({e}); it is not an afford dataset") from None
            old_format = existing.get("dataset", {}).get("format_version")
            new_format = self.config.get("dataset", {}).get("format_version")
            if old_format != new_format:
                raise DatasetError(
                    f"{self.parameter} = {str(root)!r} holds a dataset of format {old_format}; this afford writes "
                    f"format {new_format}: collect into a new directory (afford.data.open still reads it if it can)"
                )
            if config_hash(existing) != self.digest:
                raise DatasetError(
                    f"{self.parameter} = {str(root)!r} holds a dataset collected with another config "
                    f"({config_path}); use a new directory or the same options"
                )
            # The resolved config records the largest item count asked for.
            if _episodes(self.config) > _episodes(existing):
                _fs.atomic_write_text(config_path, dump_toml(self.config))
        else:
            _fs.atomic_write_text(config_path, dump_toml(self.config))
        records, torn = _parse_manifest(root)
        for record in records.values():
            if record.config_hash != self.digest:
                raise DatasetError(f"{root / MANIFEST}: shard {record.shard_id} has config hash {record.config_hash}, expected {self.digest}")
        if torn is not None:
            self.report.repaired.append(ShardProblem(path=root / MANIFEST, reason="torn manifest line", detail=torn[:40]))
        bad = [p for r in records.values() if (p := _check_shard(root, r)[1])]
        self.report.repaired.extend(sorted(bad, key=lambda p: p.shard_id or 0))
        for problem in bad:
            assert problem.shard_id is not None
            del records[problem.shard_id]
        self.records = records
        if torn is not None or bad:
            # Committed state without the bad lines; their shards are regenerated by missing().
            self._rewrite_manifest()

    def _remove_temporaries(self) -> None:
        for directory in (self.root, self.root / SHARDS):
            for stray in sorted(directory.glob(f"*{_fs.TMP_SUFFIX}")):
                try:
                    stray.unlink()
                except OSError as e:
                    raise _fs.storage_error(e, stray, "remove temporary file") from None
                self.report.stray_temporaries.append(str(stray.relative_to(self.root)))

    # -- writing ---------------------------------------------------------------------------

    def missing(self, plan: Iterable[ShardPlan]) -> list[ShardPlan]:
        """The shards of ``plan`` not committed whole and good (missing, repaired, or a short
        shard of a smaller earlier run, which is regenerated whole)."""
        out = []
        for shard in plan:
            record = self.records.get(shard.shard_id)
            if record is None or record.rows != shard.rows or record.first_episode != shard.start:
                out.append(shard)
        return out

    def write(self, shard: ShardPlan, table: pa.Table) -> ShardRecord:
        """Commits ``table`` as shard ``shard``: encode, temp file, fsync, rename, manifest line.

        Raises
        ------
        afford.StorageError
            The filesystem refused (e.g. full); the shard is not committed.
        """
        if self._lock_fd is None:
            raise DatasetError("DatasetWriter.write outside its `with` block (the writer lock is not held)")
        if table.num_rows != shard.rows:
            raise DatasetError(f"shard {shard.shard_id}: table has {table.num_rows} rows, the plan says {shard.rows}")
        merged = dict(table.schema.metadata or {})
        merged.update(self.metadata)
        sink = pa.BufferOutputStream()
        pq.write_table(table.replace_schema_metadata(merged), sink, **_PARQUET_OPTIONS)
        data = sink.getvalue()
        name = f"{shard.shard_id:06d}.parquet"
        final = self.root / SHARDS / name
        _fs.atomic_write(final, data, temporary=final.with_name(name + _fs.TMP_SUFFIX))
        record = ShardRecord(
            shard_id=shard.shard_id,
            first_episode=shard.start,
            rows=shard.rows,
            file=f"{SHARDS}/{name}",
            sha256=hashlib.sha256(data).hexdigest(),
            afford_version=afford.__version__,
            config_hash=self.digest,
            bytes=data.size,
        )
        # Appending keeps the manifest in shard order, as a clean run writes it; a shard that
        # replaces or precedes a committed one rewrites the whole manifest instead.
        in_order = all(k < shard.shard_id for k in self.records)
        self.records[shard.shard_id] = record
        if not in_order:
            self._rewrite_manifest()
        else:
            self._append_manifest(record)
        self.report.written.append(shard.shard_id)
        return record

    def _append_manifest(self, record: ShardRecord) -> None:
        path = self.root / MANIFEST
        line = (record.to_json() + "\n").encode()
        try:
            fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        except OSError as e:
            raise _fs.storage_error(e, path, "append to manifest") from None
        try:
            written = 0
            while written < len(line):
                written += _fs._write_chunk(fd, memoryview(line)[written:])
            os.fsync(fd)
        except OSError as e:
            # A partial line is a torn line: no commit; the next writer drops it.
            raise _fs.storage_error(e, path, "append to manifest") from None
        finally:
            os.close(fd)

    def _rewrite_manifest(self) -> None:
        _fs.atomic_write_text(self.root / MANIFEST, _manifest_text(self.records))


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
