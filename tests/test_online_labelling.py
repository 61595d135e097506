"""afford.online.labelling: progress, stall, slip and bumper on hand-made report sequences."""

from __future__ import annotations

import numpy as np
import pytest

from afford.exceptions import InvalidParameterError
from afford.online import ExperienceLabeller, blocked_block_points, footprint_points


def report(x: float, odometry: float, *, bumper: bool = False, saturation: float = 0.0, y: float = 0.0) -> dict:
    # true_progress_m and pose are deliberately wrong: the labeller must not read them.
    return {"localized_pose": (x, y, 0.0), "wheel_odometry_m": odometry, "bumper": bumper, "drive_saturation": saturation,
            "true_progress_m": -99.0, "pose": (float("nan"),) * 6}


def test_footprint_and_block_geometry() -> None:
    fp = footprint_points((1.0, 2.0, 0.0))
    assert fp.shape == (9 * 7, 2)
    assert fp[:, 0].min() == pytest.approx(0.6) and fp[:, 0].max() == pytest.approx(1.4)
    assert fp[:, 1].min() == pytest.approx(1.7) and fp[:, 1].max() == pytest.approx(2.3)
    block = blocked_block_points((0.0, 0.0, np.pi / 2))  # facing +y: 3 deep at y 0.5 .. 0.7, 5 across
    assert block.shape == (15, 2)
    assert sorted(set(np.round(block[:, 1], 6))) == pytest.approx([0.5, 0.6, 0.7])
    assert sorted(set(np.round(block[:, 0], 6))) == pytest.approx([-0.2, -0.1, 0.0, 0.1, 0.2])


def test_progress_labels_the_footprint_traversable() -> None:
    lab = ExperienceLabeller()
    lab.reset((0.0, 0.0, 0.0))
    e = lab.update(report(0.25, 0.25), 0.5)
    assert e.event == "progress" and e.traversable_xy_m.shape == (63, 2) and e.non_traversable_xy_m.shape == (0, 2)
    assert e.traversable_xy_m[:, 0].mean() == pytest.approx(0.25)
    # Grass drag: 70 % of the odometry is still progress.
    assert lab.update(report(0.425, 0.25), 0.5).event == "progress"


def test_stall_needs_a_full_window_then_blocks_ahead() -> None:
    lab = ExperienceLabeller(window_steps=2)
    lab.reset((0.0, 0.0, 0.0))
    assert lab.update(report(0.25, 0.25), 0.5).event == "progress"
    # The robot stops: one slow step after a good one is not yet a stall (window 0.26 of 0.5).
    assert lab.update(report(0.26, 0.25), 0.5).event == "none"
    e = lab.update(report(0.265, 0.25), 0.5)
    assert e.event == "stall" and e.non_traversable_xy_m.shape == (15, 2)
    assert e.non_traversable_xy_m[:, 0].min() == pytest.approx(0.265 + 0.5)


def test_saturated_drive_without_progress_is_a_stall_at_once() -> None:
    lab = ExperienceLabeller()
    lab.reset((0.0, 0.0, 0.0))
    assert lab.update(report(0.02, 0.25, saturation=0.8), 0.5).event == "stall"
    lab.reset((0.0, 0.0, 0.0))
    # Saturated but moving well (climbing): progress, not a stall.
    assert lab.update(report(0.24, 0.25, saturation=0.8), 0.5).event == "progress"


def test_bumper_and_backing_up() -> None:
    lab = ExperienceLabeller()
    lab.reset((0.0, 0.0, 0.0))
    e = lab.update(report(0.1, 0.25, bumper=True), 0.5)
    assert e.event == "bumper" and e.non_traversable_xy_m.shape == (15, 2)
    # Backing up or turning on the spot teaches nothing.
    assert lab.update(report(-0.05, 0.15), -0.3).event == "none"
    assert lab.update(report(-0.05, 0.0), 0.5).event == "none"


def test_sideways_gps_jump_is_not_progress() -> None:
    lab = ExperienceLabeller(window_steps=1)
    lab.reset((0.0, 0.0, 0.0))
    assert lab.update(report(0.0, 0.25, y=0.3), 0.5).event == "stall"


def test_cumulative_odometry_is_differenced() -> None:
    lab = ExperienceLabeller(cumulative_odometry=True)
    lab.reset((0.0, 0.0, 0.0))
    lab.update(report(0.0, 10.0), 0.5)  # the first total only sets the reference
    assert lab.update(report(0.25, 10.25), 0.5).event == "progress"
    assert lab.update(report(0.26, 10.5), 0.5).event == "none"
    assert lab.update(report(0.265, 10.75), 0.5).event == "stall"


def test_invalid_parameters() -> None:
    with pytest.raises(InvalidParameterError, match="progress_fraction"):
        ExperienceLabeller(progress_fraction=1.5)
    with pytest.raises(InvalidParameterError, match="stall_fraction"):
        ExperienceLabeller(stall_fraction=0.8)
    with pytest.raises(InvalidParameterError, match="window_steps"):
        ExperienceLabeller(window_steps=0)


def test_every_report_field_is_required() -> None:
    # No default stands in for a world that does not sense a field (the fakes provide them all).
    lab = ExperienceLabeller()
    lab.reset((0.0, 0.0, 0.0))
    for missing in ("localized_pose", "wheel_odometry_m", "bumper", "drive_saturation"):
        r = report(0.1, 0.25)
        del r[missing]
        with pytest.raises(InvalidParameterError, match=missing):
            lab.update(r, 0.5)
