"""The outdoor world of seed 003 through Python: construction, driving, errors, determinism."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

import afford
import afford.sim
from afford.sim import OUTDOOR_SCENARIOS, SURFACE_CLASSES, OutdoorWorld


def test_scenarios_and_classes() -> None:
    assert OUTDOOR_SCENARIOS == ("tall_grass", "obstacles")
    assert SURFACE_CLASSES == ("ground", "tall_grass", "dense_grass")


@pytest.mark.parametrize("name", OUTDOOR_SCENARIOS)
def test_construction(name: str) -> None:
    world = OutdoorWorld(name, seed=3)
    assert world.scenario_name == name and world.seed == 3 and world.sim_time_s == 0.0
    assert world.start == (0.0, 0.0, 0.0)
    gx, gy = world.goal
    assert 14.0 <= gx <= 16.0 and abs(gy) <= 1.0
    x, y, z, yaw, pitch, roll = world.pose
    assert (x, y, yaw) == (0.0, 0.0, 0.0) and 0.1 < z < 0.5
    t = world.terrain_arrays()
    ny, nx = t["heights_m"].shape
    assert (nx, ny) == (241, 161) and t["heights_m"].dtype == np.float32
    assert t["surface"].shape == (ny - 1, nx - 1) and t["surface"].dtype == np.uint8
    assert t["cell_m"] == pytest.approx(0.1) and t["origin_m"] == (-2.0, -8.0)
    assert not t["heights_m"].flags.writeable
    assert float(np.abs(t["heights_m"]).max()) <= 0.15
    if name == "tall_grass":
        assert set(np.unique(t["surface"])) == {0, 1, 2} and t["obstacles"] == []
    else:
        assert set(np.unique(t["surface"])) == {0}
        kinds = {o["kind"] for o in t["obstacles"]}
        assert kinds == {"log", "tree"}
        assert set(t["obstacles"][0]) == {"kind", "x_m", "y_m", "yaw_rad", "radius_m", "length_m"}
    assert isinstance(t["texture_seed"], int)


def test_a_short_drive() -> None:
    world = OutdoorWorld("tall_grass", seed=1)
    report = world.step(0.8, 0.0, 3.0)
    assert report.steps == 180 and report.sim_time_s == pytest.approx(3.0, abs=1e-5)
    assert report.wheel_odometry_m == pytest.approx(2.4, abs=1e-5)
    assert 2.0 < report.true_progress_m < 2.4
    assert not report.bumper and report.drive_saturation < 0.2
    x, y, *_ = report.pose
    lx, ly, _ = report.localized_pose
    assert math.hypot(lx - x, ly - y) < 0.2
    turned = world.step(0.0, 0.5, 2.0)
    assert turned.pose[3] == pytest.approx(1.0, abs=0.1)
    world.reset()
    assert world.sim_time_s == 0.0 and world.pose[:2] == (0.0, 0.0)


@pytest.mark.parametrize(
    ("args", "name"),
    [((math.nan, 0.0, 1.0), "v_m_s"), ((0.5, math.inf, 1.0), "omega_rad_s"), ((0.5, 0.0, -1.0), "duration_s")],
)
def test_bad_step_names_the_parameter(args: tuple[float, float, float], name: str) -> None:
    world = OutdoorWorld()
    with pytest.raises(afford.InvalidParameterError, match=name):
        world.step(*args)
    assert world.sim_time_s == 0.0


def test_bad_construction_names_the_parameter() -> None:
    with pytest.raises(afford.InvalidParameterError, match="scenario.*swamp"):
        OutdoorWorld("swamp")
    with pytest.raises(afford.InvalidParameterError, match="seed"):
        OutdoorWorld(seed=-1)
    with pytest.raises(TypeError, match="seed"):
        OutdoorWorld(seed=1.5)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="scenario"):
        OutdoorWorld(3)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="duration_s"):
        OutdoorWorld().step(0.5, 0.0, "1")  # type: ignore[arg-type]


def test_determinism() -> None:
    def run(seed: int) -> list[afford.sim.OutdoorStepReport]:
        world = OutdoorWorld("obstacles", seed=seed)
        return [world.step(v, w, 1.0) for v, w in [(0.8, 0.0), (0.6, 0.3), (1.0, -0.2)]]

    assert run(4) == run(4)
    assert run(4) != run(5)


def test_docstring_examples() -> None:
    result = doctest.testmod(afford.sim, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
