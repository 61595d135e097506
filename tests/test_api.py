"""Issue 18 item 5: neighbouring APIs agree. State reads as properties, results print as one
line, tuples have names, the camera renders a world, trained models give scores."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.svm import LinearSVC

import afford
from afford.camera import FramePatches, StereoCamera, Terrain, patch_features_of
from afford.learn import ActionModel, TraversabilityModel
from afford.sim import OutdoorWorld, TraversabilityWorld


@pytest.fixture(scope="module")
def world() -> OutdoorWorld:
    return OutdoorWorld("tall_grass", seed=0)


def test_world_pose_is_a_property_like_start_and_goal(world: OutdoorWorld) -> None:
    fresh = OutdoorWorld("tall_grass", seed=0)
    x, y, z, yaw, pitch, roll = fresh.pose
    assert (x, y, yaw) == pytest.approx(fresh.start)
    report = fresh.step(0.8, 0.0, 1.0)
    assert fresh.pose == report.pose and fresh.pose[0] > x + 0.5
    # The old call form still answers, with a warning that names the new one.
    with pytest.warns(DeprecationWarning, match=r"write world.pose, not world.pose\(\)"):
        assert fresh.pose() == report.pose  # type: ignore[operator]


def test_scanner_config_is_a_property_like_the_cameras() -> None:
    scanner = afford.Scanner(width=60, height=40)
    assert scanner.config["width"] == 60 and scanner.config["height"] == 40
    assert isinstance(StereoCamera().config, dict)
    with pytest.warns(DeprecationWarning, match=r"write scanner.config, not scanner.config\(\)"):
        assert scanner.config() == dict(scanner.config)  # type: ignore[operator]


def test_camera_renders_a_world_from_its_pose(world: OutdoorWorld) -> None:
    camera = StereoCamera(seed=0)
    direct = camera.render(world)
    by_hand = camera.render(Terrain(**world.terrain_arrays()), world.pose)
    assert direct.robot_pose == world.pose
    for name in ("range_m", "grey", "valid", "truth_class"):
        assert np.array_equal(getattr(direct, name), getattr(by_hand, name), equal_nan=name == "range_m")
    # The terrain is built once per world and reused.
    assert Terrain.of(world) is Terrain.of(world)
    with pytest.raises(afford.InvalidParameterError, match="robot_pose"):
        camera.render(Terrain.of(world))


def test_patch_features_of_returns_a_named_result(world: OutdoorWorld) -> None:
    frame = StereoCamera(seed=0).render(world)
    out = patch_features_of(frame)
    assert isinstance(out, FramePatches)
    features, centres, index = out  # still unpacks as before
    assert out.features is features and out.centres_xy is centres and out.patch_index is index
    assert features.shape == (len(index), 13) and centres.shape == (len(index), 2) and index.dtype == np.int64
    assert repr(out) == f"FramePatches({len(index)} patches x 13 features)"


def test_result_objects_print_as_one_line(world: OutdoorWorld) -> None:
    frame = StereoCamera(seed=0).render(world)
    text = repr(frame)
    assert "\n" not in text and text.startswith("<afford.camera.CameraFrame 192x256 frame_index=0 valid=")
    assert len(text) < 160
    step = OutdoorWorld("obstacles", seed=1).step(0.5, 0.0, 0.5)
    assert "\n" not in repr(step) and repr(step).startswith("OutdoorStepReport(sim_time_s=0.500, ")
    outcome = TraversabilityWorld(objects=[]).try_action("forward")
    assert repr(outcome).startswith("ActionOutcome('forward', success=True, displacement_m=")
    assert "\n" not in repr(outcome)
    patches = afford.features.patches(frame.points_m, frame.valid, frame.grey, heights=frame.height_above_ground_m)
    assert repr(patches) == f"PatchFeatures({len(patches.features)} of 336 patches kept, 13 features each, grid 16x21)"
    assert repr(afford.Scene.standard()).startswith("Scene(10 objects: ")


def _model() -> tuple[TraversabilityModel, np.ndarray]:
    rng = np.random.default_rng(0)
    x = rng.random((80, 35100), dtype=np.float32)
    selected = np.array([3, 1000, 20000])
    y = x[:, 1000] > 0.5
    svm = LinearSVC(C=1.0).fit(x[:, selected], y)
    models = {
        "forward": ActionModel(action="forward", selected=selected, threshold=0.01, estimator=svm),
        "left_30": ActionModel(action="left_30", selected=selected[:1], threshold=0.02, estimator=None, constant=False),
    }
    return TraversabilityModel(models, np.zeros((2, 35100))), x


def test_trained_model_gives_margins_and_prints_one_line() -> None:
    model, x = _model()
    scores = model.decision_function(x)
    predicted = model.predict(x)
    # The margin's sign is the prediction; it is the SVM's margin on the selected columns.
    assert np.array_equal(scores["forward"] > 0, predicted["forward"])
    assert np.allclose(scores["forward"], model["forward"].estimator.decision_function(x[:, [3, 1000, 20000]]))
    assert np.all(scores["left_30"] == -np.inf) and not predicted["left_30"].any()
    assert model["forward"].decision_function(x[0]).shape == ()
    assert repr(model) == "TraversabilityModel(2 actions, 1-3 features each)"
    assert repr(model["forward"]) == "ActionModel('forward', 3 features in 3 cells, threshold 0.01, LinearSVC)"
    with pytest.raises(afford.InvalidParameterError, match="35100"):
        model.decision_function(x[:, :10])
