"""The standard tabletop scene (issue 11's perception benchmarks and rendered PCL fixtures)."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest

import afford
from afford.scene import STANDARD_TABLETOP_KINECT

TABLE_PARTS = 5  # the top and four legs come first; the household objects follow
TOP_Z_M = 0.75


def test_the_file_records_the_kinect_pose_of_the_constant() -> None:
    doc = json.loads((resources.files("afford") / "data" / "standard_tabletop.json").read_text(encoding="utf-8"))
    assert tuple(doc["scanner"]["eye"]) == STANDARD_TABLETOP_KINECT["eye"]
    assert tuple(doc["scanner"]["target"]) == STANDARD_TABLETOP_KINECT["target"]
    assert len(afford.Scene.standard_tabletop().objects) == len(doc["objects"]) == TABLE_PARTS + 6
    assert all(o.get("fixed") for o in doc["objects"][:TABLE_PARTS])
    assert all(o.get("z") == TOP_Z_M for o in doc["objects"][TABLE_PARTS:])


@pytest.fixture(scope="module")
def exact_frame() -> afford.RgbdFrame:
    position, rotation = afford.look_at(STANDARD_TABLETOP_KINECT["eye"], STANDARD_TABLETOP_KINECT["target"])
    return afford.KinectCamera(noise=False).render(afford.Scene.standard_tabletop(), position=position, rotation=rotation)


def test_the_kinect_sees_the_table_top_and_every_object(exact_frame: afford.RgbdFrame) -> None:
    seen = set(np.unique(exact_frame.object_index).tolist())
    assert {0, *range(TABLE_PARTS, TABLE_PARTS + 6)} <= seen
    counts = np.bincount(exact_frame.object_index[exact_frame.object_index >= 0].ravel())
    assert counts[TABLE_PARTS:].min() > 300, "every object covers a few hundred pixels at least"
    depth = exact_frame.depth[exact_frame.object_index >= 0]
    assert depth.min() > 0.45, "nothing inside the Kinect's blind zone"


def test_table_top_pixels_lie_on_the_top_plane(exact_frame: afford.RgbdFrame) -> None:
    world = exact_frame.points_world().reshape(*exact_frame.shape, 3)
    top = world[exact_frame.object_index == 0]
    # Seen from above: mostly the top face (z = 0.75 m exactly, no noise), some of the 4 cm
    # front edge, nothing outside the slab.
    on_face = np.abs(top[:, 2] - TOP_Z_M) <= 1e-4
    assert on_face.mean() > 0.9
    assert np.all((top[:, 2] >= TOP_Z_M - 0.04 - 1e-4) & (top[:, 2] <= TOP_Z_M + 1e-4))
    assert np.all(np.abs(top[:, 0] - 0.9) <= 0.4 + 1e-6) and np.all(np.abs(top[:, 1]) <= 0.6 + 1e-6)
