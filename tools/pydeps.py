"""Prints the Python requirements of pyproject.toml, one per line, for `make`.

Usage: python tools/pydeps.py [EXTRA ...]
Prints the build-system requirements, the runtime dependencies and those of each EXTRA.
"""

from __future__ import annotations

import sys
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]


def main(extras: list[str]) -> None:
    pyproject = tomllib.loads((Path(__file__).resolve().parent.parent / "pyproject.toml").read_text())
    requirements = list(pyproject["build-system"]["requires"])
    requirements += pyproject["project"]["dependencies"]
    for extra in extras:
        requirements += pyproject["project"]["optional-dependencies"][extra]
    print("\n".join(requirements))


if __name__ == "__main__":
    main(sys.argv[1:])
