"""Seed 002's household world (afford.sim.HouseholdWorld): resting objects, a physical grasp
driven by truth (test only: the tracker's job later), the gripper on nothing, the proximity ray
against an analytic ray-box oracle, odometry against the wheel model, determinism, bad inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import afford
from afford.sim import HOUSEHOLD_CALIBRATION, HOUSEHOLD_LOCATIONS, HOUSEHOLD_OBJECTS, HouseholdWorld

CAL = HOUSEHOLD_CALIBRATION


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _quat_dot(a: np.ndarray, b: np.ndarray) -> float:
    return abs(float(np.dot(a, b)))


def _grasp_height_m(name: str) -> float:
    # Test only: where on the object the fingers close, above its support (m).
    return {"tea_box": 0.06, "mug": 0.045}[name]


def _drive_to_grasp(world: HouseholdWorld, above_m: float) -> afford.sim.HouseholdObservation:
    """Test only: lines the tool centre point up with the target using TRUTH, closes, lifts."""
    hip_x, _, hip_z = CAL["hip_m"]
    arm = CAL["arm_length_m"]
    support = float(world.truth_object_poses()[0][2])
    hip_goal = math.asin((support + above_m - hip_z) / arm)
    obs = world.observe()
    for _ in range(300):
        ox, oy = world.truth_object_poses()[0][:2]
        bx, by, yaw = world.truth_base_pose()
        bearing = _wrap(math.atan2(oy - by, ox - bx) - yaw)
        tx, ty, _ = world.truth_tcp_m()
        ahead = (ox - tx) * math.cos(yaw) + (oy - ty) * math.sin(yaw)
        hip_error = hip_goal - obs.hip_rad
        aligned = abs(bearing) < 0.05 and abs(hip_error) < 0.02
        forward = float(np.clip(0.8 * ahead, -0.2, 0.25)) if aligned else 0.0
        if aligned and abs(ahead) < 0.008 and abs(bearing) < 0.01:
            break
        obs = world.step(forward, float(np.clip(1.5 * bearing, -0.5, 0.5)), float(np.clip(2.0 * hip_error, -0.5, 0.5)), "open")
    for _ in range(10):
        obs = world.step(0.0, 0.0, 0.0, "close")
    for _ in range(5):
        obs = world.step(0.0, 0.0, 0.3, "close")
    return obs


def test_every_object_rests_stably_at_every_location() -> None:
    for k, name in enumerate(HOUSEHOLD_OBJECTS):
        for location in HOUSEHOLD_LOCATIONS:
            world = HouseholdWorld(seed=k, location=location, target=name)
            before = world.truth_object_poses()[0]
            for _ in range(10):
                world.step(0.0, 0.0, 0.0, "open")
            after = world.truth_object_poses()[0]
            moved = float(np.linalg.norm(after[:3] - before[:3]))
            assert moved < 0.003, f"{name} at the {location} moved {moved} m"
            assert _quat_dot(after[3:], before[3:]) > 0.9999, f"{name} at the {location} turned"
            support = {"table": CAL["table_top_z_m"], "fridge": CAL["fridge_shelf_z_m"], "floor": 0.0}[location]
            assert abs(after[2] - support) < 0.003, f"{name} at the {location}: base at {after[2]}"


@pytest.mark.parametrize("target", ["tea_box", "mug"])
def test_a_grasp_lifts_and_holds_the_object_for_2_s(target: str) -> None:
    world = HouseholdWorld(seed=3, location="table", target=target)
    obs = _drive_to_grasp(world, _grasp_height_m(target))
    assert not obs.closed_on_nothing
    assert min(obs.finger_force_n) > 1.0, obs
    lifted = world.truth_object_poses()[0][2] - CAL["table_top_z_m"]
    assert lifted > 0.01, f"lifted by {lifted} m"
    assert world.held(2.0) == 0
    assert world.truth_object_poses()[0][2] - CAL["table_top_z_m"] > 0.01


def test_the_gripper_closing_on_nothing_reports_it() -> None:
    world = HouseholdWorld(seed=0, location="floor", target="soda_can")
    obs = world.observe()
    assert obs.gripper == "open" and abs(obs.finger_gap_m - CAL["max_finger_gap_m"]) < 0.003
    for _ in range(10):
        obs = world.step(0.0, 0.0, 0.0, "close")
    assert obs.closed_on_nothing
    assert obs.finger_gap_m < CAL["min_finger_gap_m"] + 0.002
    assert obs.finger_force_n == (0.0, 0.0)
    assert world.held(0.5) is None


def _ray_box_distance(origin: np.ndarray, direction: np.ndarray, center: np.ndarray, yaw: float, size: np.ndarray) -> float:
    """Independent oracle: the slab method in the box's frame."""
    c, s = math.cos(yaw), math.sin(yaw)
    to_box = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    o, d = to_box @ (origin - center), to_box @ direction
    half = size / 2
    with np.errstate(divide="ignore"):
        t1, t2 = (-half - o) / d, (half - o) / d
    near, far = float(np.max(np.minimum(t1, t2))), float(np.min(np.maximum(t1, t2)))
    assert near <= far and near > 0
    return near


def test_the_proximity_sensor_reads_the_distance_to_a_box_within_5_mm() -> None:
    world = HouseholdWorld(seed=5, location="table", target="tea_box")
    hip_x, _, hip_z = CAL["hip_m"]
    readings = 0
    obs = world.observe()
    for _ in range(200):
        ox, oy = world.truth_object_poses()[0][:2]
        bx, by, yaw = world.truth_base_pose()
        bearing = _wrap(math.atan2(oy - by, ox - bx) - yaw)
        goal = math.asin((CAL["table_top_z_m"] + 0.06 - hip_z) / CAL["arm_length_m"])
        aligned = abs(bearing) < 0.05 and abs(goal - obs.hip_rad) < 0.02
        obs = world.step(0.1 if aligned else 0.0, float(np.clip(1.5 * bearing, -0.5, 0.5)), float(np.clip(2.0 * (goal - obs.hip_rad), -0.5, 0.5)), "open")
        if obs.proximity_m is not None and obs.proximity_m < 0.2:
            break
    # Stand still, then compare the reading with the ray cast by hand against the true box.
    for _ in range(3):
        obs = world.step(0.0, 0.0, 0.0, "open")
    assert obs.proximity_m is not None
    pose = world.truth_object_poses()[0]
    qz, qw = pose[5], pose[6]
    box_yaw = 2 * math.atan2(qz, qw)
    center = pose[:3] + np.array([0.0, 0.0, 0.065])
    tcp = np.array(world.truth_tcp_m())
    _, _, yaw = world.truth_base_pose()
    heading = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    # The ray starts at the palm's face, 0.07 m ahead of the wrist, 0.13 m ahead of which is the tcp.
    origin = tcp - (CAL["tcp_x_m"] - 0.07) * heading
    expected = _ray_box_distance(origin, heading, center, box_yaw, np.array([0.065, 0.065, 0.13]))
    assert abs(obs.proximity_m - expected) < 0.005, (obs.proximity_m, expected)
    readings += 1
    assert readings == 1


def test_odometry_drifts_only_by_the_wheel_model() -> None:
    world = HouseholdWorld(seed=2, location="floor", target="tea_box")
    sx, sy, syaw = world.truth_start_pose()
    for _ in range(20):
        obs = world.step(0.3, 0.0, 0.0, "open")
    for _ in range(10):
        obs = world.step(0.0, 0.0, 0.0, "open")
    x, y, yaw = world.truth_base_pose()
    true_m = math.hypot(x - sx, y - sy)
    ratio = CAL["wheel_radius_true_m"] / CAL["wheel_radius_nominal_m"]
    # The encoders count the true wheel turns; odometry reads them with the nominal radius.
    assert abs(obs.odometry_forward_m * ratio - true_m) < 0.002, (obs.odometry_forward_m, true_m)
    assert obs.odometry_forward_m < true_m
    assert abs(_wrap(yaw - syaw)) < 0.01 and abs(obs.odometry[2]) < 0.01
    for _ in range(15):
        obs = world.step(0.0, 0.5, 0.0, "open")
    for _ in range(10):
        obs = world.step(0.0, 0.0, 0.0, "open")
    _, _, yaw = world.truth_base_pose()
    turned = _wrap(yaw - syaw)
    assert turned > 0.5
    assert abs(obs.odometry[2] * ratio - turned) < 0.01, (obs.odometry[2], turned)


def test_the_same_seed_and_commands_give_the_same_bits() -> None:
    def run() -> tuple[bytes, list[afford.sim.HouseholdObservation]]:
        world = HouseholdWorld(seed=11, location="fridge", target="mug", clutter=2)
        observations = [world.step(0.2, 0.1 * (k % 3 - 1), 0.2, "close" if k > 10 else "open") for k in range(20)]
        state = np.concatenate([world.truth_object_poses().ravel(), world.truth_base_pose()])
        return state.tobytes(), observations

    a, b = run(), run()
    assert a[0] == b[0]
    assert a[1] == b[1]
    other = HouseholdWorld(seed=12, location="fridge", target="mug", clutter=2)
    assert not np.array_equal(other.truth_object_poses(), HouseholdWorld(seed=11, location="fridge", target="mug", clutter=2).truth_object_poses())


def test_clutter_stands_beside_the_target() -> None:
    world = HouseholdWorld(seed=4, location="table", target="soda_can", clutter=2)
    names = world.object_names
    assert len(names) == 3 and names[0] == "soda_can" and len(set(names)) == 3
    poses = world.truth_object_poses()
    assert all(abs(p[2] - CAL["table_top_z_m"]) < 0.003 for p in poses)
    assert world.object_classes[0] == "simple"


def test_render_rgbd_sees_the_target() -> None:
    world = HouseholdWorld(seed=0, location="table", target="cracker_box")
    rig = afford.CameraRig(afford.KinectCamera(noise=False))
    frames = world.render_rgbd(rig, threads=1)
    assert frames.kinect.shape == (480, 640)
    target_index = len(world.scene().objects) - 6 - len(world.object_names) + 0
    assert np.count_nonzero(frames.kinect.object_index == target_index) > 100
    position, rotation = world.kinect_pose()
    tcp = np.array(world.truth_tcp_m())
    np.testing.assert_allclose(position - tcp, [-0.05 * math.cos(world.truth_base_pose()[2]), -0.05 * math.sin(world.truth_base_pose()[2]), 0.15], atol=0.01)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)


@pytest.mark.parametrize(
    ("call", "name", "value"),
    [
        (lambda: HouseholdWorld(location="kitchen"), "location", "kitchen"),
        (lambda: HouseholdWorld(target="banana"), "target", "banana"),
        (lambda: HouseholdWorld(clutter=3), "clutter", "3"),
        (lambda: HouseholdWorld().step(0.9, 0.0, 0.0, "open"), "forward_m_s", "0.9"),
        (lambda: HouseholdWorld().step(0.0, float("nan"), 0.0, "open"), "turn_rad_s", "nan"),
        (lambda: HouseholdWorld().step(0.0, 0.0, 2.0, "open"), "hip_rad_s", "2"),
        (lambda: HouseholdWorld().step(0.0, 0.0, 0.0, "squeeze"), "gripper", "squeeze"),
        (lambda: HouseholdWorld().set_neck_tilt(2.0), "neck_tilt_rad", "2"),
        (lambda: HouseholdWorld().held(-1.0), "duration_s", "-1"),
    ],
)
def test_bad_inputs_raise_naming_parameter_and_value(call, name: str, value: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(afford.InvalidParameterError) as info:
        call()
    text = str(info.value).lower()
    assert name in text and value in text, text
