"""The examples in the docstrings and in README.md run and print what they say."""

from __future__ import annotations

import contextlib
import doctest
import io
import re
from pathlib import Path

import pytest

import afford.features
import afford.scanner
import afford.scene

README = Path(__file__).resolve().parent.parent / "README.md"


@pytest.mark.parametrize("module", [afford.scene, afford.scanner, afford.features], ids=lambda m: m.__name__)
def test_docstring_examples(module: object) -> None:
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)  # type: ignore[arg-type]
    assert result.attempted > 0 and result.failed == 0


def test_readme_python_example() -> None:
    text = README.read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S)
    printed = re.search(r"prints\n\n```text\n(.*?)```", text, re.S)
    assert code and printed
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code.group(1), str(README), "exec"), {})
    assert out.getvalue() == printed.group(1)


def test_readme_outdoor_example_prints_its_comment() -> None:
    text = README.read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "run_navigation" in b)
    expected = re.search(r"print\(.*\)\s+# (.*)\n", block)
    assert expected
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block, str(README), "exec"), {})
    assert out.getvalue().strip() == expected.group(1).strip()
