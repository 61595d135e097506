"""The traversability world through Python: physics decides, the world is not changed by trying."""

from __future__ import annotations

import math

import numpy as np
import pytest

import afford
from afford.sim import ACTIONS, OBJECT_KINDS, TraversabilityWorld


def forward(*objects: afford.SceneObject) -> afford.sim.ActionOutcome:
    return TraversabilityWorld(objects=list(objects)).try_action("forward")


def test_actions_are_seven_with_forward_first() -> None:
    assert len(ACTIONS) == 7 and ACTIONS[0] == "forward"
    assert set(ACTIONS[1:]) == {f"{side}_{deg}" for side in ("left", "right") for deg in (30, 60, 90)}


def test_canonical_scenes() -> None:
    assert forward(afford.Sphere(radius=0.15, x=0.65, y=0.0)).success
    assert not forward(afford.Box(size=(0.4, 0.4, 0.4), x=0.65, y=0.0)).success
    assert not forward(afford.Cylinder(radius=0.15, length=0.5, x=0.6, y=0.0)).success
    across = afford.Cylinder(radius=0.12, length=0.6, x=0.5, y=0.0, yaw=math.pi / 2, lying=True)
    assert forward(across).success
    end_on = afford.Cylinder(radius=0.12, length=0.6, x=0.65, y=0.0, yaw=0.0, lying=True)
    assert not forward(end_on).success


def test_outcome_fields() -> None:
    outcome = forward(afford.Box(size=(0.4, 0.4, 0.4), x=0.65, y=0.0))
    assert outcome.action == "forward"
    assert outcome.contacts == (0,)
    assert 0.7 < outcome.expected_displacement_m < 0.85
    assert outcome.displacement_m < 0.8 * outcome.expected_displacement_m
    # It drove straight at the box from the origin: the final pose is the displacement along x.
    x, y, yaw = outcome.final_pose
    assert x == pytest.approx(outcome.displacement_m, abs=0.01) and abs(y) < 0.01 and abs(yaw) < 0.05


def test_trying_leaves_the_world_unchanged_and_stepping_moves_it() -> None:
    world = TraversabilityWorld.random(3)
    first = world.try_all_actions()
    assert list(first) == list(ACTIONS)
    assert world.try_all_actions() == first
    assert world.robot_pose == (0.0, 0.0, 0.0)
    stepped = world.step_action("forward")
    assert stepped == first["forward"]
    assert world.robot_pose == pytest.approx(stepped.final_pose)


def test_scan_sees_the_world_not_the_robot() -> None:
    world = TraversabilityWorld(objects=[afford.Box(size=(0.4, 0.4, 0.4), x=1.0, y=0.0)])
    image = world.scan()
    assert image.ranges.shape == (720, 720)
    assert set(np.unique(image.object_index)) <= {-2, -1, 0}
    assert (image.object_index == 0).any()
    # The bottom rows look just ahead of the robot's front: ground, never the robot's body.
    assert (image.object_index[-1] == -1).all()


def test_random_worlds_are_reproducible_and_respect_kinds() -> None:
    a = TraversabilityWorld.random(5, n_objects=6, kinds=["sphere"], episode_id=2)
    b = TraversabilityWorld.random(5, n_objects=6, kinds=["sphere"], episode_id=2)
    assert a.objects == b.objects and len(a.objects) == 6
    assert all(isinstance(o, afford.Sphere) for o in a.objects)
    assert all(o.x >= 0 for o in a.objects)  # the frontal half-plane
    assert TraversabilityWorld.random(5, n_objects=6, episode_id=3).objects != a.objects
    assert set(OBJECT_KINDS) == {"box", "sphere", "upright_cylinder", "lying_cylinder"}


def test_bad_input_names_the_culprit() -> None:
    world = TraversabilityWorld()
    with pytest.raises(afford.InvalidParameterError, match="backward"):
        world.try_action("backward")
    with pytest.raises(afford.SceneError, match="robot"):
        TraversabilityWorld(objects=[afford.Sphere(radius=0.2, x=0.1, y=0.0)])
    with pytest.raises(afford.SceneError, match="overlap"):
        TraversabilityWorld(objects=[afford.Sphere(radius=0.2, x=1.0, y=0.0), afford.Sphere(radius=0.2, x=1.1, y=0.0)])
    with pytest.raises(afford.InvalidParameterError, match="kinds"):
        TraversabilityWorld.random(0, kinds=["cone"])
    with pytest.raises(afford.InvalidParameterError, match="x"):
        TraversabilityWorld(objects=[afford.Sphere(radius=0.2, x=float("nan"), y=0.0)])


def test_place_robot_moves_only_the_robot_and_refuses_overlaps() -> None:
    world = TraversabilityWorld(objects=[afford.Box(size=(0.4, 0.4, 0.4), x=0.0, y=2.0)])
    world.place_robot(0.0, 1.35, math.pi / 2)  # facing the box, 0.225 m from it
    assert world.robot_pose == pytest.approx((0.0, 1.35, math.pi / 2), abs=1e-6)
    blocked = world.try_action("forward")
    assert not blocked.success and blocked.contacts == (0,)
    world.place_robot(0.0, 1.35, -math.pi / 2)
    assert world.try_action("forward").success
    assert world.current_objects()[0].y == pytest.approx(2.0, abs=1e-3)
    with pytest.raises(afford.SceneError, match="objects\\[0\\]"):
        world.place_robot(0.0, 1.9, 0.0)
    with pytest.raises(afford.InvalidParameterError, match="yaw"):
        world.place_robot(0.0, 0.0, float("inf"))
    with pytest.raises(TypeError, match="x"):
        world.place_robot("0", 0.0, 0.0)  # type: ignore[arg-type]
    assert world.robot_pose == pytest.approx((0.0, 1.35, -math.pi / 2), abs=1e-6)


def test_every_action_succeeds_within_its_band_of_random_episodes() -> None:
    """The episode mix of seed 000 (issue 15): forward and the 30-degree arcs succeed in 30-70 %
    of the episodes, the pivoting 60- and 90-degree turns in 20-90 %, so that no classifier is
    a majority vote of an action that almost always or almost never succeeds.

    Margin: over n = 300 episodes a rate's binomial standard error is at most
    sqrt(0.25 / 300) = 2.9 points, and the exact (Clopper-Pearson) 99.9 % interval about
    +-9.5 points; asserting that whole interval inside each action's band for each of the seven
    actions (99.3 % jointly, Bonferroni) says the true rate is in the band, not only the
    sample's. Episodes 0..299 of root seed 0 are the first episodes of
    ``afford reproduce traversability``'s default dataset.
    """
    from scipy.stats import binomtest

    n = 300
    successes = np.zeros(len(ACTIONS), dtype=int)
    for episode in range(n):
        outcomes = TraversabilityWorld.random(0, episode_id=episode).try_all_actions()
        successes += [outcomes[a].success for a in ACTIONS]
    for action, k in zip(ACTIONS, successes):
        low, high = (0.2, 0.9) if action.endswith(("_60", "_90")) else (0.3, 0.7)
        interval = binomtest(int(k), n).proportion_ci(confidence_level=0.999)
        assert low <= interval.low and interval.high <= high, (
            f"{action}: {k}/{n} = {k / n:.3f} succeeded, 99.9 % interval [{interval.low:.3f}, {interval.high:.3f}], band [{low}, {high}]"
        )
