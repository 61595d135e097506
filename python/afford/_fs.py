"""Whole-or-nothing file writes and filesystem errors in afford's words.

Every file afford writes for a user (dataset shards, manifests and ``config.toml``,
``report.json`` / ``report.md``, figures, model files) goes through :func:`atomic_write`: the
bytes go to a temporary file next to the target, are fsynced, and the temporary file is
renamed over the target (then the directory is fsynced). A reader therefore sees the old file
or the new one, never a torn one, and a kill or a full disk leaves at most a ``*.tmp`` file
that the next writer deletes.

Every ``OSError`` on the way (a parent that cannot be created, a read-only directory, a full
disk, a file where a directory should be) becomes :class:`afford.StorageError` naming the path
and the cause, with the original ``errno``.
"""

from __future__ import annotations

import contextlib
import errno as errno_codes
import io
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from afford.exceptions import StorageError

__all__ = [
    "TMP_SUFFIX",
    "atomic_write",
    "atomic_write_text",
    "atomic_write_with",
    "ensure_directory",
    "fsync_directory",
    "save_figure",
    "storage_error",
]

TMP_SUFFIX = ".tmp"
"""Suffix of every temporary file; a writer that finds ``*.tmp`` files deletes them."""

_CAUSES = {
    errno_codes.ENOSPC: "the disk is full (ENOSPC)",
    errno_codes.EDQUOT: "the disk quota is exhausted (EDQUOT)",
    errno_codes.EROFS: "the file system is read-only (EROFS)",
    errno_codes.EACCES: "permission denied (EACCES)",
    errno_codes.EPERM: "operation not permitted (EPERM; read-only or immutable?)",
    errno_codes.ENOTDIR: "a component of the path is a file, not a directory (ENOTDIR)",
    errno_codes.EEXIST: "it exists and is not a directory (EEXIST)",
    errno_codes.EISDIR: "it is a directory (EISDIR)",
    errno_codes.ENOENT: "a parent directory does not exist (ENOENT)",
    errno_codes.ENAMETOOLONG: "the name is too long (ENAMETOOLONG)",
    errno_codes.EIO: "an I/O error (EIO)",
}


def storage_error(error: OSError, path: str | os.PathLike[str], doing: str) -> StorageError:
    """``error`` as a :class:`StorageError`: ``cannot <doing> '<path>': <cause>``."""
    code = error.errno
    cause = _CAUSES.get(code, error.strerror or str(error)) if code is not None else str(error)
    out = StorageError(f"cannot {doing} {str(path)!r}: {cause}")
    # errno only: with strerror or filename set, OSError.__str__ would replace the message.
    out.errno = code
    return out


def ensure_directory(path: str | os.PathLike[str], *, parameter: str = "out") -> Path:
    """Creates directory ``path`` and its parents if needed; returns it as a Path.

    Raises
    ------
    StorageError
        A parent cannot be created, a file stands where a directory should be, or the
        filesystem refuses (read-only, permissions, full). The message names ``parameter``.
    """
    root = Path(path)
    try:
        root.mkdir(parents=True, exist_ok=True)
    except FileExistsError as e:  # a file (or a link to one) is in the way
        raise storage_error(e, root, f"create directory {parameter} =") from None
    except OSError as e:
        raise storage_error(e, root, f"create directory {parameter} =") from None
    if not root.is_dir():
        raise storage_error(OSError(errno_codes.ENOTDIR, "not a directory"), root, f"use directory {parameter} =")
    return root


def fsync_directory(path: str | os.PathLike[str]) -> None:
    """fsyncs a directory, so that a rename in it survives a power cut."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _write_chunk(fd: int, data: memoryview) -> int:
    # One seam for every byte afford writes to a user's file (fault-injection tests replace it).
    return os.write(fd, data)


def _temporary(target: Path) -> Path:
    return target.with_name(f"{target.name}.{os.getpid()}{TMP_SUFFIX}")


def atomic_write(path: str | os.PathLike[str], data: bytes | bytearray | memoryview, *, temporary: Path | None = None) -> Path:
    """Writes ``data`` to ``path`` whole or not at all (temp file, fsync, rename, fsync dir).

    Parameters
    ----------
    path : path
        The target file; its directory must exist.
    data : bytes-like
    temporary : Path, optional
        The temporary file to write first (default ``<name>.<pid>.tmp`` next to ``path``).

    Raises
    ------
    StorageError
        The filesystem refused (read-only, full, permissions, not a directory); nothing is
        left at ``path`` that was not there before, and the temporary file is removed.
    """
    target = Path(path)
    tmp = temporary if temporary is not None else _temporary(target)
    view = memoryview(data).cast("B")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    except OSError as e:
        raise storage_error(e, target, "write") from None
    try:
        try:
            written = 0
            while written < len(view):
                written += _write_chunk(fd, view[written:])
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
        fsync_directory(target.parent)
    except OSError as e:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise storage_error(e, target, "write") from None
    return target


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """:func:`atomic_write` of ``text`` encoded as UTF-8."""
    return atomic_write(path, text.encode("utf-8"))


def atomic_write_with(path: str | os.PathLike[str], write: Callable[[Any], object]) -> Path:
    """Calls ``write(file_object)`` on an in-memory buffer, then :func:`atomic_write` s it to
    ``path`` (for writers that want a file object: ``np.save``, ``skops.io.dump``)."""
    with io.BytesIO() as buffer:
        write(buffer)
        return atomic_write(path, buffer.getbuffer())


def save_figure(fig: Any, path: str | os.PathLike[str], **kwargs: Any) -> Path:
    """Saves a matplotlib figure to ``path`` atomically; the format is the file's suffix."""
    target = Path(path)
    fmt = target.suffix.lstrip(".") or "png"
    return atomic_write_with(target, lambda f: fig.savefig(f, format=fmt, **kwargs))
