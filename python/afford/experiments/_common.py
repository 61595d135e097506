"""What the experiments share: versions, JSON writing and how reports print a percentage."""

from __future__ import annotations

import json
import platform
from pathlib import Path
from typing import Any

import numpy as np

import afford
from afford._fs import atomic_write_text


def versions() -> dict[str, str]:
    """Versions of afford, Python and the libraries a report's numbers depend on."""
    out = {"afford": afford.__version__, "python": platform.python_version(), "numpy": np.__version__}
    for module in ("sklearn", "skops", "matplotlib", "pyarrow"):
        try:
            out[module] = __import__(module).__version__
        except ImportError:  # pragma: no cover - runtime dependencies
            pass
    out["platform"] = platform.platform()
    return out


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
    atomic_write_text(path, json.dumps(document, indent=2, default=_default) + "\n")


def pct(fraction: float) -> str:
    """A fraction as a report prints it: ``0.8612`` -> ``"86.1 %"``."""
    return f"{100 * fraction:.1f} %"
