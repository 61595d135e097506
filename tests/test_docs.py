"""The examples in the docstrings and in README.md run and print what they say; the README's
tables (scene-file keys, exit codes) and BENCHMARKS.md's targets match the code; every public
module's dir() is its __all__."""

from __future__ import annotations

import contextlib
import doctest
import importlib
import importlib.util
import io
import json
import pkgutil
import re
from pathlib import Path
from types import ModuleType

import pytest

import afford
import afford.bench
import afford.camera
import afford.cli
import afford.features
import afford.scanner
import afford.scene

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
BENCHMARKS = ROOT / "BENCHMARKS.md"


def _section(text: str, title: str) -> str:
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end != -1 else len(text)]


@pytest.mark.parametrize("module", [afford.scene, afford.scanner, afford.features, afford.camera], ids=lambda m: m.__name__)
def test_docstring_examples(module: object) -> None:
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)  # type: ignore[arg-type]
    assert result.attempted > 0 and result.failed == 0


def _run(code: str) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, str(README), "exec"), {})
    return out.getvalue()


def test_readme_python_examples_print_what_the_readme_says() -> None:
    # A block's code never spans a fence: python blocks without a "prints" stay out.
    pairs = re.findall(r"```python\n((?:(?!```).)*?)```\n\nprints\n\n```text\n(.*?)```", README.read_text(), re.S)
    # The "Python" section's scan example and the "Scene files" example at least.
    assert len(pairs) >= 2
    for code, printed in pairs:
        if "afford.envs" in code and importlib.util.find_spec("gymnasium") is None:
            continue  # the Gymnasium example needs the 'rl' extra (tests/envs skip without it too)
        assert _run(code) == printed


def test_readme_outdoor_example_prints_its_comment() -> None:
    text = README.read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "run_navigation" in b)
    expected = re.search(r"print\(.*\)\s+# (.*)\n", block)
    assert expected
    assert _run(block).strip() == expected.group(1).strip()


def test_readme_scene_file_example_loads_as_documented() -> None:
    section = _section(README.read_text(), "Scene files")
    text = re.search(r"```json\n(.*?)```", section, re.S)
    assert text
    scene = afford.Scene.from_json(text.group(1))
    box, cylinder = scene.objects
    assert isinstance(box, afford.Box) and box.size == (0.3, 0.4, 0.25) and box.yaw == 0.5
    assert isinstance(cylinder, afford.Cylinder) and cylinder.lying and cylinder.length == 0.6
    assert scene.description == "two objects ahead of the robot"
    # What save writes is the documented format: schema 2 first, and it reads back equal.
    written = json.loads(scene.to_json())
    assert list(written) == ["schema", "description", "objects"] and written["schema"] == 2
    assert [o["kind"] for o in written["objects"]] == ["box", "lying_cylinder"]
    assert afford.Scene.from_json(scene.to_json()) == scene


def test_readme_scene_key_table_is_what_the_parser_accepts() -> None:
    section = _section(README.read_text(), "Scene files")
    keys = {k for row in re.findall(r"^\| (`[^|]+`) \|", section, re.M) for k in re.findall(r"`(\w+)`", row)}
    assert keys == {
        "schema", "description", "scanner", "objects", "kind", "size", "radius", "length", "x", "y", "yaw", "lying",
        # schema 3
        "semi_axes", "outer_radius", "height", "wall_thickness", "bottom_thickness", "bottom_radius", "top_radius",
        "parts", "z", "fixed", "color", "texture", "seed", "pitch", "roll",
    }
    # Each key the table lists is accepted where it says, and one it does not list is refused.
    afford.Scene.from_json('{"schema": 1, "description": "", "scanner": {}, "objects": []}')
    with pytest.raises(afford.ParseError, match='unknown key "colour"'):
        afford.Scene.from_json('{"objects": [{"kind": "sphere", "radius": 0.1, "x": 1, "y": 0, "colour": 1}]}')


def test_readme_error_examples_are_the_messages() -> None:
    section = _section(README.read_text(), "Scene files")
    bad = '{"objects": [{"kind": "sphere", "radius": 0.1, "x": 3, "y": 0},\n {"kind": "box", "size": [0.2, 0.2, 0.2], "x": 1, "y": 0, "yaww": 1}]}'
    with pytest.raises(afford.ParseError) as info:
        afford.Scene.from_json(bad)
    quoted = 'objects[1] (a box): unknown key "yaww" (expected one of: kind,\nsize, x, y, z, yaw, fixed, color, texture, seed)'
    assert " ".join(quoted.split()) in " ".join(section.split())
    assert str(info.value).endswith(" ".join(quoted.split()))
    nan = '{\n "objects": [\n  {"kind": "sphere", "radius": 0.1, "x": 1, "y": NaN}\n ]\n}'
    with pytest.raises(afford.ParseError) as info:
        afford.Scene.from_json(nan)
    message = str(info.value).split(": ", 1)[1]
    assert message == "NaN at line 3 column 50 is not a JSON number: scene values must be finite numbers"
    assert "NaN at line L column C is not a JSON number: scene values must be finite numbers" in " ".join(section.split())


def test_readme_exit_code_table_is_the_cli_table() -> None:
    section = _section(README.read_text(), "The command line")
    rows = dict((m, int(c)) for c, m in re.findall(r"^\| (\d+) \| (.*?) \|$", section, re.M))
    assert rows == afford.cli.EXIT_CODES
    # `afford --help` prints the same table.
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert afford.cli.main(["--help"]) == 0
    for meaning, code in afford.cli.EXIT_CODES.items():
        assert f"{code:>3}  {meaning}" in out.getvalue()


def test_benchmarks_md_lists_every_target_of_afford_bench() -> None:
    section = _section(BENCHMARKS.read_text(), "Targets")
    listed = re.findall(r"^\| `afford bench (\w+)` \| (.*?) \|", section, re.M)
    assert listed == [(t.bench, t.describe()) for t in afford.bench.TARGETS]


def test_readme_and_cli_give_one_install_hint_for_peers() -> None:
    assert afford.bench.PEERS_HINT == "pip install 'afford[bench]'"
    text = README.read_text() + BENCHMARKS.read_text()
    assert afford.bench.PEERS_HINT in text
    assert "pip install open3d" not in text and "pip install afford[bench]" not in text
    pyproject = (ROOT / "pyproject.toml").read_text()
    extra = re.search(r'^bench = \[(.*?)\]', pyproject, re.M)
    assert extra and "open3d" in extra.group(1) and "skrebate" in extra.group(1)


def _public_modules() -> list[ModuleType]:
    names = ["afford"] + [
        m.name for m in pkgutil.walk_packages(afford.__path__, "afford.")
        if not any(part.startswith("_") for part in m.name.split("."))
    ]
    # afford.envs needs the 'rl' extra (gymnasium); without it, its tests skip and so does it here.
    if importlib.util.find_spec("gymnasium") is None:
        names = [n for n in names if n != "afford.envs" and not n.startswith("afford.envs.")]
    return [importlib.import_module(n) for n in names]


@pytest.mark.parametrize("module", _public_modules(), ids=lambda m: m.__name__)
def test_public_namespaces_are_their_all(module: ModuleType) -> None:
    assert hasattr(module, "__all__"), f"{module.__name__} has no __all__"
    assert dir(module) == sorted(module.__all__)
    for name in module.__all__:
        assert hasattr(module, name), f"{module.__name__}.__all__ names {name}, which does not exist"
    assert "annotations" not in dir(module)


def test_readme_cli_examples_exit_and_print_as_documented(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    section = " ".join(_section(README.read_text(), "The command line").split())
    examples = re.findall(r"`afford ([^`]+)` exits with (\d+)(?: and prints|:) `([^`]+)`", section)
    assert len(examples) == 2
    monkeypatch.chdir(tmp_path)
    for command, code, printed in examples:
        assert afford.cli.main(command.split()) == int(code)
        err = capsys.readouterr().err.strip()
        expected = printed.replace("(see ...)", "").strip()
        assert err.startswith(expected), (err, expected)
    assert not (tmp_path / "d").exists() and not (tmp_path / "r").exists()
