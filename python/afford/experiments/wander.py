"""``afford reproduce wander``: seed 000, sections 4.3 and 5.2 (wandering with learned affordances).

The robot starts at the origin facing +x in a square room (four heavy walls, boxes to the
physics) with ``objects`` objects scattered in it: kinds drawn uniformly, sizes and headings
from the section-5.1 episode generator, positions uniform in the room away from the robot and
from each other.

The motivation controller of Figure 3, at every step: for each action in priority order
(:data:`afford.sim.ACTIONS`: forward, then turns of increasing angle, left before right) scan
only the grid cells the action's relevant features lie in, compute only their features, ask the
action's SVM; execute the first action predicted afforded; if none is, execute a random action.
Nothing but the scans and the learned models decides the action; the physics decides what
happens.
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

import afford
from afford.experiments._common import versions, write_json

__all__ = ["room_objects", "run_wander"]

ROBOT_CLEARANCE_M = 0.8
"""No object's bounding circle comes closer than this to the robot's start (the origin)."""
WALL_THICKNESS_M = 0.2
WALL_HEIGHT_M = 0.5


def _kind(obj: afford.SceneObject) -> str:
    if isinstance(obj, afford.Box):
        return "box"
    if isinstance(obj, afford.Sphere):
        return "sphere"
    return "lying_cylinder" if obj.lying else "upright_cylinder"  # type: ignore[union-attr]


def _radius(obj: afford.SceneObject) -> float:
    return float(obj._native.bounding_radius)


def room_objects(n_objects: int, seed: int, *, room_half_m: float = 5.0) -> tuple[list[afford.SceneObject], list[str]]:
    """``n_objects`` random objects scattered in the room, then the four walls; with their kinds."""
    from afford.sim import TraversabilityWorld

    rng = np.random.default_rng([seed, 5_2])
    placed: list[afford.SceneObject] = []
    inner = room_half_m - WALL_THICKNESS_M / 2
    for i in range(n_objects):
        # Size, heading and kind from the episode generator (episode ids far from a dataset's).
        template = TraversabilityWorld.random(seed, n_objects=1, episode_id=1_000_000 + i).objects[0]
        r = _radius(template)
        for _ in range(1000):
            x, y = (float(v) for v in rng.uniform(-inner + r, inner - r, size=2))
            if math.hypot(x, y) < ROBOT_CLEARANCE_M + r:
                continue
            if all(math.hypot(x - o.x, y - o.y) > r + _radius(o) + 0.05 for o in placed):
                placed.append(dataclasses.replace(template, x=x, y=y))  # type: ignore[type-var]
                break
        else:
            raise afford.InvalidParameterError(f"invalid objects = {n_objects}: could not place object {i} in the room")
    kinds = [_kind(o) for o in placed]
    span = 2 * room_half_m + WALL_THICKNESS_M
    walls = [
        afford.Box(size=(span, WALL_THICKNESS_M, WALL_HEIGHT_M), x=0.0, y=room_half_m),
        afford.Box(size=(span, WALL_THICKNESS_M, WALL_HEIGHT_M), x=0.0, y=-room_half_m),
        afford.Box(size=(WALL_THICKNESS_M, span - 2 * WALL_THICKNESS_M, WALL_HEIGHT_M), x=room_half_m, y=0.0),
        afford.Box(size=(WALL_THICKNESS_M, span - 2 * WALL_THICKNESS_M, WALL_HEIGHT_M), x=-room_half_m, y=0.0),
    ]
    return placed + walls, kinds + ["wall"] * 4


def run_wander(
    model_dir: str | Path,
    out: str | Path,
    *,
    objects: int = 40,
    steps: int = 300,
    seed: int = 0,
    room_half_m: float = 5.0,
    progress: bool = True,
) -> dict[str, Any]:
    """Wanders ``steps`` steps; writes ``out/wander.json`` and ``out/trajectory.png``."""
    from tqdm import tqdm

    from afford.learn import load
    from afford.sim import ACTIONS, TraversabilityWorld
    from afford.viz import save_trajectory_png

    t0 = time.perf_counter()
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    model = load(model_dir)
    scene_objects, kinds = room_objects(objects, seed, room_half_m=room_half_m)
    world = TraversabilityWorld(scene_objects, seed=seed)
    rng = np.random.default_rng([seed, 4_3])
    path = [world.robot_pose[:2]]
    events: list[dict[str, Any]] = []
    contacts: dict[str, int] = {k: 0 for k in (*afford.sim.OBJECT_KINDS, "wall")}
    chosen_counts = {a: 0 for a in ACTIONS}
    queries = positives = 0
    t_perceive = t_act = 0.0
    cells_scanned = 0
    for step in tqdm(range(steps), desc="wander", unit="step", disable=not progress):
        pose = world.robot_pose
        start = time.perf_counter()
        chosen = None
        predictions = {}
        for action in ACTIONS:
            m = model[action]
            queries += 1
            if m.constant is not None:
                afforded = bool(m.constant)
            else:
                cells = m.cells
                image = world.scan(cells=cells)
                cells_scanned += len(cells)
                afforded = m.predict_cells(afford.features.traversability(image, cells=cells))
            predictions[action] = afforded
            positives += int(afforded)
            if afforded:
                chosen = action
                break
        random_action = chosen is None
        if chosen is None:
            chosen = str(ACTIONS[int(rng.integers(len(ACTIONS)))])
        t_perceive += time.perf_counter() - start
        start = time.perf_counter()
        outcome = world.step_action(chosen)
        t_act += time.perf_counter() - start
        touched = sorted({kinds[i] for i in outcome.contacts})
        for kind in touched:
            contacts[kind] += 1
        chosen_counts[chosen] += 1
        events.append(
            {
                "step": step,
                "pose": list(pose),
                "action": chosen,
                "random": random_action,
                "predictions": predictions,
                "success": outcome.success,
                "displacement_m": outcome.displacement_m,
                "contacts": touched,
            }
        )
        path.append(world.robot_pose[:2])

    executed = len(events)
    predicted = [e for e in events if not e["random"]]
    report: dict[str, Any] = {
        "experiment": "wander",
        "model": str(model_dir),
        "steps": executed,
        "objects": objects,
        "object_kinds": {k: kinds.count(k) for k in afford.sim.OBJECT_KINDS},
        "room_half_m": room_half_m,
        "predicted_afforded_rate": len(predicted) / max(1, executed),
        "predicted_afforded_rate_note": "fraction of steps at which some action was predicted afforded (the rest were random actions)",
        "query_positive_rate": positives / max(1, queries),
        "actual_success_rate": sum(e["success"] for e in events) / max(1, executed),
        "actual_success_rate_predicted": sum(e["success"] for e in predicted) / max(1, len(predicted)),
        "stalls": sum(not e["success"] for e in events),
        "contacts": contacts,
        "contacts_note": "steps whose executed action touched an object of that kind",
        "random_actions": executed - len(predicted),
        "actions": chosen_counts,
        "distance_travelled_m": float(np.sum(np.linalg.norm(np.diff(np.asarray(path), axis=0), axis=1))),
        "mean_cells_scanned_per_step": cells_scanned / max(1, executed),
        "timings_s": {"perceive": t_perceive, "act": t_act, "total": 0.0},
        "seed": seed,
        "target": {"actual_success_rate": 0.95},
        "versions": versions(),
        "events": events,
    }
    save_trajectory_png(
        scene_objects,
        world.current_objects(),
        kinds,
        path,
        events,
        root / "trajectory.png",
        room_half_m=room_half_m + WALL_THICKNESS_M / 2,
        title=f"wandering: {objects} objects, {executed} steps, seed {seed}; "
        f"{report['actual_success_rate']:.1%} of executed actions succeeded",
    )
    report["timings_s"]["total"] = time.perf_counter() - t0
    write_json(root / "wander.json", report)
    return report
