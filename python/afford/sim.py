"""Simulated worlds. :class:`TraversabilityWorld` is the world of seed 000 (Ugur & Sahin).

A Kurt3D-like differential-drive robot (0.45 x 0.33 x 0.47 m, 20 kg) stands at the origin
facing +x among boxes, spheres and cylinders resting on flat ground, simulated by Rapier. It
has seven hand-coded actions (:data:`ACTIONS`), each a fixed wheel-speed pair held for 2 s.
What an action affords is decided by physics alone: the robot's drive force is capped (80 N),
so it stalls against what it cannot move and pushes through what rolls away. An action
succeeds when the robot achieves at least 80 % of the displacement the same action achieves in
free space. The calibration is documented in ``crates/afford-sim/src/traversability/calibration.rs``.

Examples
--------
>>> import afford
>>> from afford.sim import TraversabilityWorld
>>> world = TraversabilityWorld(objects=[afford.Sphere(radius=0.15, x=0.65, y=0.0)])
>>> world.try_action("forward").success    # the sphere rolls away
True
>>> world = TraversabilityWorld(objects=[afford.Box(size=(0.4, 0.4, 0.4), x=0.65, y=0.0)])
>>> world.try_action("forward").success    # the box is too heavy to push
False
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from afford import _core
from afford.scanner import RangeImage, Scanner
from afford.scene import Scene, SceneObject, _from_native

__all__ = ["ACTIONS", "OBJECT_KINDS", "ActionOutcome", "TraversabilityWorld"]

ACTIONS: tuple[str, ...] = tuple(_core.TRAVERSABILITY_ACTIONS)
"""The seven actions in wandering priority order: ``forward``, then turns to either side by a
heading change of 30, 60 and 90 degrees over the action (``left_30``, ``right_30``, ...)."""

OBJECT_KINDS: tuple[str, ...] = tuple(_core.TRAVERSABILITY_OBJECT_KINDS)
"""The object kinds random episodes are drawn from (used to generate scenes and to break
results down, never to decide an outcome)."""


@dataclass(frozen=True, kw_only=True)
class ActionOutcome:
    """What one action did.

    Attributes
    ----------
    action : str
        The action's name.
    success : bool
        ``displacement_m >= 0.8 * expected_displacement_m``.
    displacement_m : float
        Planar distance between the robot's start and end positions (m).
    expected_displacement_m : float
        The same action's displacement in free space (m).
    contacts : tuple of int
        Indices (into the world's objects) of the objects the robot touched, ascending.
    final_pose : tuple of float
        ``(x, y, yaw)`` of the robot at the end (m, m, rad).
    """

    action: str
    success: bool
    displacement_m: float
    expected_displacement_m: float
    contacts: tuple[int, ...]
    final_pose: tuple[float, float, float]

    @classmethod
    def _from_native(cls, native: dict[str, Any]) -> ActionOutcome:
        return cls(
            action=str(native["action"]),
            success=bool(native["success"]),
            displacement_m=float(native["displacement_m"]),
            expected_displacement_m=float(native["expected_displacement_m"]),
            contacts=tuple(int(i) for i in native["contacts"]),
            final_pose=tuple(float(v) for v in native["final_pose"]),  # type: ignore[arg-type]
        )


def _kinds(kinds: Iterable[str] | None) -> list[str]:
    if kinds is None:
        return list(OBJECT_KINDS)
    if isinstance(kinds, str):
        raise TypeError(f"kinds must be a sequence of kind names, not the string {kinds!r}")
    return [str(k) for k in kinds]


class TraversabilityWorld:
    """A flat world with the robot at the origin facing +x among ``objects``.

    Parameters
    ----------
    objects : sequence of afford.Box, afford.Sphere or afford.Cylinder
        Resting on the ground; none may overlap another or the robot's body.
    seed : int, default 0
        Seed of what is random in the world's use (the scanner's range noise).
    scanner : afford.Scanner, optional
        The scanner :meth:`scan` uses (default: the 720 x 720 scanner of seed 000).

    Raises
    ------
    afford.SceneError
        Objects overlap each other or the robot.
    afford.InvalidParameterError
        An object is out of range (NaN, negative size, ...).
    """

    def __init__(self, objects: Sequence[SceneObject] = (), *, seed: int = 0, scanner: Scanner | None = None) -> None:
        scene = objects if isinstance(objects, Scene) else Scene(objects=objects)
        self._native = _core.TraversabilityWorld(scene._native)
        self._scene = scene
        self.seed = int(seed)
        self.scanner = scanner if scanner is not None else Scanner()

    @classmethod
    def random(
        cls,
        seed: int,
        n_objects: int = 10,
        kinds: Iterable[str] | None = None,
        *,
        episode_id: int = 0,
        scanner: Scanner | None = None,
    ) -> TraversabilityWorld:
        """The random episode generator of seed 000, section 5.1.

        ``n_objects`` objects of kinds drawn uniformly from ``kinds`` (default: all four of
        :data:`OBJECT_KINDS`), of random size and heading, scattered in the robot's frontal
        [-90, +90] deg area. Episode ``episode_id`` under root seed ``seed`` is exactly episode
        ``episode_id`` of a dataset collected with ``--seed seed``.
        """
        natives = _core.random_traversability_objects(
            root_seed=int(seed), episode_id=int(episode_id), n_objects=int(n_objects), kinds=_kinds(kinds)
        )
        return cls([_from_native(o) for o in natives], seed=seed, scanner=scanner)

    @property
    def objects(self) -> tuple[SceneObject, ...]:
        """The objects as placed when the world was made."""
        return tuple(self._scene.objects)

    @property
    def robot_pose(self) -> tuple[float, float, float]:
        """The robot's current ``(x, y, yaw)`` (m, m, rad)."""
        return self._native.robot_pose

    def current_objects(self) -> tuple[SceneObject, ...]:
        """The objects where they are now (after :meth:`step_action` moved some)."""
        return tuple(_from_native(o) for o in self._native.current_scene().objects)

    def scan(self, **scan_options: Any) -> RangeImage:
        """Scans the world's current objects from the robot (the robot itself is never seen).

        Keyword arguments are those of :meth:`afford.Scanner.scan` (``cells``, ``path``,
        ``noise_std_m``...); ``noise_seed`` defaults to the world's seed.
        """
        scan_options.setdefault("noise_seed", self.seed)
        return self.scanner.scan(Scene._wrap(self._native.current_scene()), self.robot_pose, **scan_options)

    def try_action(self, name: str) -> ActionOutcome:
        """Tries action ``name`` on a copy of the whole physics state; the world is unchanged.

        Raises
        ------
        afford.InvalidParameterError
            ``name`` is not one of :data:`ACTIONS`.
        """
        return ActionOutcome._from_native(self._native.try_action(str(name)))

    def try_all_actions(self) -> dict[str, ActionOutcome]:
        """All seven actions from the current state, by name, in :data:`ACTIONS` order."""
        outcomes = [ActionOutcome._from_native(o) for o in self._native.try_all_actions()]
        return {o.action: o for o in outcomes}

    def step_action(self, name: str) -> ActionOutcome:
        """Executes action ``name`` and moves the world on (for controllers)."""
        return ActionOutcome._from_native(self._native.step_action(str(name)))

    def __repr__(self) -> str:
        return f"TraversabilityWorld(<{len(self._scene.objects)} objects>, robot_pose={self.robot_pose})"
