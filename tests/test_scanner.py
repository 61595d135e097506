"""The laser scanner: shapes, dtypes, conventions, both ray casters, noise, batches, cells."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

import afford
from conftest import random_scene


def test_shapes_and_dtypes(standard_image: afford.RangeImage) -> None:
    image = standard_image
    assert (image.height, image.width) == (720, 720)
    assert image.ranges.shape == (720, 720) and image.ranges.dtype == np.float32
    assert image.hit.dtype == np.bool_ and image.hit.shape == (720, 720)
    assert image.object_index.dtype == np.int32 and image.object_index.shape == (720, 720)
    assert image.scanned.all()
    assert image.origin.shape == (3,) and image.origin.dtype == np.float64
    assert image.directions().shape == (720, 720, 3)
    assert image.points().shape == (720, 720, 3)
    assert image.robot_pose == (0.0, 0.0, 0.0)
    assert not image.ranges.flags.writeable


def test_origin_is_the_mount(scanner: afford.Scanner, standard_scene: afford.Scene) -> None:
    image = scanner.scan(standard_scene, (1.0, 2.0, math.pi / 2))
    np.testing.assert_allclose(image.origin, [1.0, 2.18, 0.40], atol=1e-12)


def test_row_zero_is_the_top_and_sees_sky(scanner: afford.Scanner) -> None:
    image = scanner.scan(afford.Scene(), (0.0, 0.0, 0.0))
    rows_above_horizon = int(10.0 / 82.8 * 720)  # pitch > 0
    top = image.object_index[:rows_above_horizon]
    assert (top == afford.RangeImage.OBJECT_INDEX_NOTHING).all()
    assert not image.hit[:rows_above_horizon].any()
    assert (image.ranges[:rows_above_horizon] == scanner.max_range_m).all()
    bottom = image.object_index[rows_above_horizon + 40 :]
    assert (bottom == afford.RangeImage.OBJECT_INDEX_GROUND).all()
    # lower rows look more steeply down, so the ground comes closer
    assert image.ranges[-1, 360] < image.ranges[400, 360]
    assert image.ranges[-1, 360] == pytest.approx(0.40 / math.sin(math.radians(72.8 - 82.8 / 720 / 2)), rel=1e-5)


def test_column_zero_is_the_far_left(scanner: afford.Scanner) -> None:
    left = afford.Scene(objects=[afford.Sphere(radius=0.3, x=1.0, y=1.0)])
    index = scanner.scan(left, (0.0, 0.0, 0.0)).object_index
    cols = np.nonzero((index == 0).any(axis=0))[0]
    assert cols.size > 0 and cols.max() < 360
    right = afford.Scene(objects=[afford.Sphere(radius=0.3, x=1.0, y=-1.0)])
    cols = np.nonzero((scanner.scan(right, (0.0, 0.0, 0.0)).object_index == 0).any(axis=0))[0]
    assert cols.min() >= 360


def test_directions_and_points(standard_image: afford.RangeImage) -> None:
    d = standard_image.directions()
    np.testing.assert_allclose(np.linalg.norm(d, axis=-1), 1.0, atol=1e-12)
    # row 0 col 0: pitch +10 deg, yaw +90 deg (far left, +y)
    np.testing.assert_allclose(d[0, 0], [0.0, 1.0, 0.17], atol=0.02)
    points = standard_image.points()
    expected = standard_image.origin + standard_image.ranges[..., None].astype(np.float64) * d
    np.testing.assert_allclose(points, expected)
    ground = standard_image.object_index == -1
    np.testing.assert_allclose(points[ground][:, 2], 0.0, atol=1e-5)


def test_object_index_codes(standard_image: afford.RangeImage, standard_scene: afford.Scene) -> None:
    index = standard_image.object_index
    assert set(np.unique(index)) <= set(range(-2, len(standard_scene.objects)))
    assert set(np.unique(index)) >= {-2, -1}
    np.testing.assert_array_equal(standard_image.hit, index >= -1)
    for i, obj in enumerate(standard_scene.objects):
        assert (index == i).any(), f"object {i} ({obj}) not seen"


@pytest.mark.parametrize("seed", [None, 1, 2, 3, 4])
def test_fast_equals_reference(scanner: afford.Scanner, standard_scene: afford.Scene, seed: int | None) -> None:
    scene = standard_scene if seed is None else random_scene(seed)
    pose = (0.0, 0.0, 0.0) if seed is None else (0.1 * seed, -0.05 * seed, 0.2 * seed)
    fast = scanner.scan(scene, pose, path="fast")
    reference = scanner.scan(scene, pose, path="reference")
    np.testing.assert_array_equal(fast.hit, reference.hit)
    assert np.max(np.abs(fast.ranges - reference.ranges)) <= 1e-4


def test_noise_is_deterministic_by_seed(small_scanner: afford.Scanner, standard_scene: afford.Scene) -> None:
    clean = small_scanner.scan(standard_scene)
    a = small_scanner.scan(standard_scene, noise_std_m=0.01, noise_seed=5)
    b = small_scanner.scan(standard_scene, noise_std_m=0.01, noise_seed=5)
    c = small_scanner.scan(standard_scene, noise_std_m=0.01, noise_seed=6)
    np.testing.assert_array_equal(a.ranges, b.ranges)
    assert not np.array_equal(a.ranges, c.ranges)
    np.testing.assert_array_equal(a.ranges[~clean.hit], clean.ranges[~clean.hit])
    diff = (a.ranges - clean.ranges)[clean.hit]
    assert 0.005 < float(np.std(diff)) < 0.02
    np.testing.assert_array_equal(small_scanner.scan(standard_scene, noise_std_m=0.0).ranges, clean.ranges)


def test_scan_batch_equals_individual_scans(small_scanner: afford.Scanner, standard_scene: afford.Scene) -> None:
    poses = np.array([[0.0, 0.0, 0.0], [0.2, -0.1, 0.3], [-0.5, 0.4, -1.0]])
    batch = small_scanner.scan_batch(standard_scene, poses, noise_std_m=0.005, noise_seed=3)
    assert len(batch) == 3
    for image, pose in zip(batch, poses):
        single = small_scanner.scan(standard_scene, tuple(pose), noise_std_m=0.005, noise_seed=3)
        assert image.robot_pose == tuple(pose)
        np.testing.assert_array_equal(image.ranges, single.ranges)
        np.testing.assert_array_equal(image.object_index, single.object_index)
    assert small_scanner.scan_batch(standard_scene, np.zeros((0, 3))) == []
    # integer poses are converted
    assert len(small_scanner.scan_batch(standard_scene, [[0, 0, 0]])) == 1


def test_cell_restricted_scan_casts_only_those_cells(scanner: afford.Scanner, standard_scene: afford.Scene) -> None:
    cells = [(29, 0), (12, 15), (12, 15)]
    image = scanner.scan(standard_scene, cells=cells)
    full = scanner.scan(standard_scene)
    expected = np.zeros((720, 720), dtype=bool)
    expected[29 * 24 : 30 * 24, 0:24] = True
    expected[12 * 24 : 13 * 24, 15 * 24 : 16 * 24] = True
    np.testing.assert_array_equal(image.scanned, expected)
    np.testing.assert_array_equal(image.ranges[expected], full.ranges[expected])
    assert np.isnan(image.ranges[~expected]).all()
    assert (image.object_index[~expected] == afford.RangeImage.OBJECT_INDEX_UNSCANNED).all()
    assert not image.hit[~expected].any()
    reference = scanner.scan(standard_scene, cells=cells, path="reference")
    np.testing.assert_array_equal(reference.scanned, expected)


def test_thread_count_does_not_change_the_image(scanner: afford.Scanner, standard_scene: afford.Scene) -> None:
    one = scanner.scan(standard_scene, (0.1, 0.0, 0.1), threads=1, noise_std_m=0.01, noise_seed=1)
    two = scanner.scan(standard_scene, (0.1, 0.0, 0.1), threads=2, noise_std_m=0.01, noise_seed=1)
    default = scanner.scan(standard_scene, (0.1, 0.0, 0.1), noise_std_m=0.01, noise_seed=1)
    np.testing.assert_array_equal(one.ranges, two.ranges)
    np.testing.assert_array_equal(one.ranges, default.ranges)


def test_robot_pose_moves_and_turns_the_view(scanner: afford.Scanner) -> None:
    scene = afford.Scene(objects=[afford.Sphere(radius=0.3, x=0.0, y=2.0)])
    # facing +y, the sphere is straight ahead: in the middle columns
    index = scanner.scan(scene, (0.0, 0.0, math.pi / 2)).object_index
    cols = np.nonzero((index == 0).any(axis=0))[0]
    assert abs((cols.min() + cols.max()) / 2 - 359.5) < 2


def test_scanner_properties_and_defaults(scanner: afford.Scanner) -> None:
    assert scanner.config == afford.scanner.SCANNER_DEFAULTS
    assert scanner.config == {
        "width": 720,
        "height": 720,
        "h_fov_rad": math.pi,
        "v_fov_rad": math.radians(82.8),
        "pitch_top_rad": math.radians(10.0),
        "max_range_m": 10.0,
        "mount_forward_m": 0.18,
        "mount_height_m": 0.40,
    }
    assert "Scanner(" in repr(scanner)


def test_scan_releases_the_gil(scanner: afford.Scanner, standard_scene: afford.Scene) -> None:
    done = threading.Event()

    def work() -> None:
        scanner.scan(standard_scene, path="reference", threads=1)
        done.set()

    worker = threading.Thread(target=work)
    ticks = 0
    worker.start()
    while not done.is_set():  # runs only if the scan let go of the GIL
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert ticks > 10


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(100, 150))
def test_fast_equals_reference_many_scenes(small_scanner: afford.Scanner, seed: int) -> None:
    scene = random_scene(seed, n=10)
    rng = np.random.default_rng(seed)
    pose = (float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.5, 0.5)))
    fast = small_scanner.scan(scene, pose)
    reference = small_scanner.scan(scene, pose, path="reference")
    np.testing.assert_array_equal(fast.hit, reference.hit)
    assert np.max(np.abs(fast.ranges - reference.ranges)) <= 1e-4


def test_a_scan_into_recycled_buffers_equals_a_scan_into_fresh_ones(standard_scene: afford.Scene) -> None:
    import gc

    pooled = afford.Scanner(width=120, height=120)
    poses = [(0.3, 0.2, 0.5), (0.0, 0.0, 0.0), (-0.4, 0.1, -1.0)]
    image = pooled.scan(standard_scene, poses[0], noise_std_m=0.01, noise_seed=3)
    image.ranges  # a copy: it survives the native buffers' reuse
    for pose, kwargs in [(poses[1], {}), (poses[2], {"cells": [(3, 7)]}), (poses[0], {"noise_std_m": 0.01})]:
        kept = image.ranges
        del image
        gc.collect()
        assert pooled._native.spare_images == 1, "the dropped image's buffers went back to the scanner"
        image = pooled.scan(standard_scene, pose, **kwargs)
        assert pooled._native.spare_images == 0
        fresh = afford.Scanner(width=120, height=120).scan(standard_scene, pose, **kwargs)
        for name in ("ranges", "hit", "object_index", "scanned"):
            np.testing.assert_array_equal(getattr(image, name), getattr(fresh, name), err_msg=name)
        assert image.ranges.tobytes() == fresh.ranges.tobytes()
        assert not np.shares_memory(kept, image.ranges)
    images = [pooled.scan(standard_scene, poses[1]) for _ in range(5)]
    del images
    gc.collect()
    assert pooled._native.spare_images == afford.scanner.MAX_SPARE_IMAGES


def test_scan_into_out(small_scanner: afford.Scanner, standard_scene: afford.Scene) -> None:
    shape = (small_scanner.height, small_scanner.width)
    out = np.full(shape, -1.0, np.float32)
    image = small_scanner.scan(standard_scene, (0.1, 0.0, 0.2), out=out)
    assert image.ranges is out
    expected = small_scanner.scan(standard_scene, (0.1, 0.0, 0.2)).ranges
    assert out.tobytes() == expected.tobytes()
    again = small_scanner.scan(standard_scene, (0.0, 0.0, 0.0), out=out)
    assert again.ranges is out and not np.array_equal(out, expected)
    with pytest.raises(afford.ShapeError, match="out"):
        small_scanner.scan(standard_scene, out=np.zeros((shape[0], shape[1] + 1), np.float32))
    with pytest.raises(afford.DTypeError, match="out"):
        small_scanner.scan(standard_scene, out=np.zeros(shape, np.float64))
    readonly = np.zeros(shape, np.float32)
    readonly.setflags(write=False)
    with pytest.raises(afford.InvalidParameterError, match="out.*read-only"):
        small_scanner.scan(standard_scene, out=readonly)
    with pytest.raises(afford.InvalidParameterError, match="out.*contiguous"):
        small_scanner.scan(standard_scene, out=np.zeros((shape[1], shape[0]), np.float32).T)
    with pytest.raises(TypeError, match="out"):
        small_scanner.scan(standard_scene, out=[[0.0]])  # type: ignore[arg-type]


@pytest.mark.parametrize(("old", "new"), [("h_fov", "h_fov_rad"), ("v_fov", "v_fov_rad"), ("pitch_top", "pitch_top_rad")])
def test_old_keywords_are_refused_naming_the_new_one(old: str, new: str) -> None:
    with pytest.raises(afford.exceptions.InvalidTypeError, match=f"'{old}'.*'{new}'"):
        afford.Scanner(**{old: 1.0})
    assert getattr(afford.Scanner(**{new: 1.0}), new) == 1.0
    with pytest.raises(afford.exceptions.InvalidTypeError, match="unexpected keyword argument 'fov'"):
        afford.Scanner(fov=1.0)
