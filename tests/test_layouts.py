"""The two episode layouts of seed 000's traversability data (`--layout balanced|paper`)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

import afford
from afford.cli import main
from afford.collect import LAYOUTS, TraversabilityCollectConfig


def test_layouts_differ_only_in_the_farthest_distance() -> None:
    balanced = TraversabilityCollectConfig.for_layout("balanced", episodes=5)
    paper = TraversabilityCollectConfig.for_layout("paper", episodes=5)
    assert balanced == TraversabilityCollectConfig(episodes=5)
    assert (paper.min_distance_m, paper.max_distance_m) == (0.5, 3.5) == (LAYOUTS["paper"]["min_distance_m"], 3.5)
    assert {k: v for k, v in vars(paper).items() if k != "max_distance_m"} == {k: v for k, v in vars(balanced).items() if k != "max_distance_m"}
    with pytest.raises(afford.InvalidParameterError, match="layout = 'sparse'"):
        TraversabilityCollectConfig.for_layout("sparse")


def test_collect_with_the_paper_layout_scatters_in_the_frontal_half_disc(tmp_path: Path) -> None:
    out = tmp_path / "paper"
    assert main(["collect", "traversability", "--episodes", "4", "--layout", "paper", "--out", str(out)]) == 0
    config = tomllib.loads((out / "config.toml").read_text())
    assert config["episode"]["max_distance_m"] == 3.5 and config["episode"]["min_distance_m"] == 0.5
    # The labels' actions are part of the config: a dataset of other actions is refused, not reused.
    assert config["actions"] == {a: list(v) for a, v in afford.sim.WHEEL_SPEEDS_M_S.items()}
    distances = [math.hypot(o.x, o.y) for scene in afford.data.open(out).scenes() for o in scene.objects]
    assert len(distances) == 40 and all(0.5 <= d <= 3.5 for d in distances)
    # 40 uniform draws out to 3.5 m: some beyond the balanced layout's 2.0 m (P(none) < 1e-6).
    assert max(distances) > 2.0
    assert all(o.x >= 0.0 for scene in afford.data.open(out).scenes() for o in scene.objects)
