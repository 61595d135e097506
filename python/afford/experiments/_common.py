"""What the experiments share: JSON writing and how reports print a percentage (versions: :func:`afford.bench.versions`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from afford import _fs


def _default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


def write_json(path: str | Path, document: Any) -> None:
    """Writes ``document`` as indented JSON, atomically (temp file + fsync + rename)."""
    _fs.atomic_write_text(path, json.dumps(document, indent=2, default=_default) + "\n")


def pct(fraction: float) -> str:
    """A fraction as a report prints it: ``0.8612`` -> ``"86.1 %"``."""
    return f"{100 * fraction:.1f} %"
