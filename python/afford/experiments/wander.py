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

Dead ends: every one of the seven actions drives forward, so a robot standing close in front of
a wall or box can leave by none of them, and the controller's random fallback fails there
forever. For the evaluation (never for the controller) every step also tries all seven actions
on a copy of the world; when an executed action has failed from a state where none would have
succeeded, ``dead_end="relocate"`` (the default) puts the robot down at a random free pose
from which some action succeeds, as an experimenter lifts a stuck robot, and counts it;
``dead_end="stay"`` leaves it there.
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

import afford
from afford import _fs
from afford.bench import versions
from afford.experiments._common import pct, write_json

__all__ = ["room_objects", "run_wander"]

ROBOT_CLEARANCE_M = 0.8
"""No object's bounding circle comes closer than this to the robot's start (the origin)."""
WALL_THICKNESS_M = 0.2
WALL_HEIGHT_M = 0.5


def _radius(obj: afford.SceneObject) -> float:
    return float(obj._native.bounding_radius)


def room_objects(n_objects: int, seed: int, *, room_half_m: float = 5.0) -> tuple[list[afford.SceneObject], list[str]]:
    """``n_objects`` random objects scattered in the room, then the four walls; with their kinds.

    Parameters
    ----------
    n_objects : int
        Objects to scatter (kinds uniform, sizes and headings from the section-5.1 generator).
    seed : int
        Seed of the placement.
    room_half_m : float, default 5.0
        Half the side of the square room (m), at least 1.5.

    Returns
    -------
    (list of afford.SceneObject, list of str)
        The objects then the walls, and each one's kind (``"wall"`` for the walls).

    Raises
    ------
    afford.InvalidParameterError
        A negative or non-integer ``n_objects``, a bad ``room_half_m``, or a room too small
        for the objects.
    """
    if isinstance(n_objects, bool) or not isinstance(n_objects, int) or n_objects < 0:
        raise afford.InvalidParameterError(f"invalid objects = {n_objects!r}: must be a non-negative integer")
    if not (isinstance(room_half_m, (int, float)) and math.isfinite(room_half_m) and room_half_m >= 1.5):
        raise afford.InvalidParameterError(f"invalid room_half_m = {room_half_m!r}: must be a finite number >= 1.5 (m)")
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
    kinds = [afford.sim.object_kind(o) for o in placed]
    span = 2 * room_half_m + WALL_THICKNESS_M
    side = span - 2 * WALL_THICKNESS_M
    walls = [
        afford.Box(size=(span, WALL_THICKNESS_M, WALL_HEIGHT_M), x=0.0, y=room_half_m),
        afford.Box(size=(span, WALL_THICKNESS_M, WALL_HEIGHT_M), x=0.0, y=-room_half_m),
        afford.Box(size=(WALL_THICKNESS_M, side, WALL_HEIGHT_M), x=room_half_m, y=0.0),
        afford.Box(size=(WALL_THICKNESS_M, side, WALL_HEIGHT_M), x=-room_half_m, y=0.0),
    ]
    return placed + walls, kinds + ["wall"] * 4


DEAD_END_POLICIES: tuple[str, ...] = ("relocate", "stay")
"""What the experimenter does once the robot has failed from a dead end (a state no action can
leave): put it down at a random free spot (``relocate``), or leave it (``stay``)."""
RELOCATION_ATTEMPTS = 500


def _relocate(world: afford.sim.TraversabilityWorld, rng: np.random.Generator, room_half_m: float) -> tuple[float, float, float]:
    """Puts the robot down at a random pose in the room that overlaps nothing and from which some
    action succeeds, the objects staying where they are (the experimenter lifting a stuck robot;
    the controller is not told). Returns the pose."""
    margin = WALL_THICKNESS_M / 2 + 0.4
    for _ in range(RELOCATION_ATTEMPTS):
        x, y = (float(v) for v in rng.uniform(-room_half_m + margin, room_half_m - margin, size=2))
        pose = (x, y, float(rng.uniform(-math.pi, math.pi)))
        try:
            world.place_robot(*pose)
        except afford.SceneError:
            continue
        if any(o.success for o in world.try_all_actions().values()):
            return pose
    raise afford.AffordError(f"could not relocate the robot in {RELOCATION_ATTEMPTS} attempts: the room is too full")


def run_wander(
    model_dir: str | Path,
    out: str | Path,
    *,
    objects: int = 40,
    steps: int = 300,
    seed: int = 0,
    room_half_m: float = 5.0,
    dead_end: str = "relocate",
    progress: bool = True,
) -> dict[str, Any]:
    """Wanders ``steps`` steps; writes ``out/wander.json``, ``out/report.md`` and ``out/trajectory.png``.

    ``dead_end`` (one of :data:`DEAD_END_POLICIES`): once an executed action has failed from a
    state from which no action succeeds, ``relocate`` puts the robot down at a random free spot
    (counted in ``relocations``; the controller is not told), ``stay`` leaves it there, where
    every later action fails too.

    Parameters
    ----------
    model_dir : str or pathlib.Path
        A ``reproduce traversability`` output (or model) directory.
    out : str or pathlib.Path
        Output directory, created if missing.
    objects : int, default 40
        Objects in the room.
    steps : int, default 300
        Steps (one action each).
    seed : int, default 0
        Seed of the room and of the random actions.
    room_half_m : float, default 5.0
        Half the side of the square room (m).
    dead_end : str, default "relocate"
        ``"relocate"`` or ``"stay"``.
    progress : bool, default True
        Show a progress bar.

    Returns
    -------
    dict
        The report written to ``wander.json``: predicted-afforded and actual success rates,
        contacts by kind, stalls, dead ends, relocations, per-step events.

    Raises
    ------
    afford.InvalidParameterError
        An unknown ``dead_end``, bad counts or room size, or a model directory that holds no
        model.
    """
    if dead_end not in DEAD_END_POLICIES:
        raise afford.InvalidParameterError(f"invalid dead_end = {dead_end!r}: expected one of {', '.join(DEAD_END_POLICIES)}")
    from tqdm import tqdm

    from afford.learn import load
    from afford.sim import ACTIONS, TraversabilityWorld
    from afford.viz import save_trajectory_png

    t0 = time.perf_counter()
    root = Path(out)
    # Model and room first: bad arguments leave no output directory behind.
    model = load(model_dir)
    scene_objects, kinds = room_objects(objects, seed, room_half_m=room_half_m)
    world = TraversabilityWorld(scene_objects, seed=seed)
    _fs.ensure_directory(root)
    rng = np.random.default_rng([seed, 4_3])
    relocation_rng = np.random.default_rng([seed, 5_2, 1])
    relocations: list[int] = []
    path: list[tuple[float, float]] = [world.robot_pose[:2]]
    segments: list[list[tuple[float, float]]] = [path]
    events: list[dict[str, Any]] = []
    contacts: dict[str, int] = {k: 0 for k in (*afford.sim.OBJECT_KINDS, "wall")}
    chosen_counts = {a: 0 for a in ACTIONS}
    queries = positives = 0
    t_perceive = t_act = 0.0
    cells_scanned = 0
    truth_s = 0.0
    for step in tqdm(range(steps), desc="wander", unit="step", disable=not progress):
        pose = world.robot_pose
        # For the evaluation only (the controller never sees it): what every action would do
        # from here, and what every classifier says on the full scan.
        start = time.perf_counter()
        truth = {a: o.success for a, o in world.try_all_actions().items()}
        full = model.predict(afford.features.traversability(world.scan()))
        truth_s += time.perf_counter() - start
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
                "afforded": truth,
                "predicted_full_scan": {a: bool(v) for a, v in full.items()},
                "success": outcome.success,
                "displacement_m": outcome.displacement_m,
                "contacts": touched,
            }
        )
        path.append(world.robot_pose[:2])
        if dead_end == "relocate" and not outcome.success and not any(truth.values()):
            _relocate(world, relocation_rng, room_half_m)
            relocations.append(step)
            path = [world.robot_pose[:2]]
            segments.append(path)

    executed = len(events)
    predicted = [e for e in events if not e["random"]]
    dead_ends = [e["step"] for e in events if not any(e["afforded"].values())]
    open_steps = [e for e in events if any(e["afforded"].values())]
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
        "dead_end_steps": len(dead_ends),
        "dead_end_note": "steps from whose state no action would have succeeded (every action tried on a copy of the world, for the evaluation only)",
        "first_dead_end_step": dead_ends[0] if dead_ends else None,
        "actual_success_rate_outside_dead_ends": sum(e["success"] for e in open_steps) / max(1, len(open_steps)),
        "failures_outside_dead_ends": {
            "predicted": sum(not e["success"] and not e["random"] for e in open_steps),
            "random": sum(not e["success"] and e["random"] for e in open_steps),
        },
        "classifier_accuracy": {
            a: sum(e["predicted_full_scan"][a] == e["afforded"][a] for e in events) / max(1, executed) for a in ACTIONS
        },
        "classifier_accuracy_note": "each action's classifier on the full scan of every step's state, against what the action would have done",
        "afforded_rate": {a: sum(e["afforded"][a] for e in events) / max(1, executed) for a in ACTIONS},
        "contacts": contacts,
        "contacts_note": "steps whose executed action touched an object of that kind",
        "random_actions": executed - len(predicted),
        "actions": chosen_counts,
        "dead_end_policy": dead_end,
        "relocations": len(relocations),
        "relocation_steps": relocations,
        "relocations_note": "after each listed step (a failed action from a dead end) the robot was put down at a random free spot from which some action succeeds",
        "distance_travelled_m": float(sum(np.sum(np.linalg.norm(np.diff(np.asarray(p), axis=0), axis=1)) for p in segments if len(p) > 1)),
        "mean_cells_scanned_per_step": cells_scanned / max(1, executed),
        "timings_s": {"perceive": t_perceive, "act": t_act, "evaluation": truth_s, "total": 0.0},
        "seed": seed,
        "target": {"actual_success_rate": 0.95},
        "versions": versions(),
        "events": events,
    }
    save_trajectory_png(
        scene_objects,
        world.current_objects(),
        kinds,
        segments,
        events,
        root / "trajectory.png",
        room_half_m=room_half_m + WALL_THICKNESS_M / 2,
        title=f"wandering, {objects} objects, seed {seed}: {report['actual_success_rate']:.1%} of {executed} actions "
        f"succeeded; {len(dead_ends)} dead-end steps",
    )
    report["timings_s"]["total"] = time.perf_counter() - t0
    write_json(root / "wander.json", report)
    _fs.atomic_write_text(root / "report.md", render_markdown(report))
    return report


def render_markdown(report: dict[str, Any]) -> str:
    """The wandering run as Markdown: the figures against the target, and what kept them there.

    Parameters
    ----------
    report : dict
        What :func:`run_wander` returns.

    Returns
    -------
    str
        The Markdown of ``report.md``.
    """
    n = report["steps"]
    target = report["target"]["actual_success_rate"]
    lines = [
        "# Seed 000, section 5.2: wandering with the learned affordances",
        "",
        f"{report['objects']} objects in a {2 * report['room_half_m']:.0f} x {2 * report['room_half_m']:.0f} m room with walls, "
        f"{n} controller steps, seed {report['seed']}, models from `{report['model']}`. The paper shows one trajectory "
        "(Figure 5) and gives no rate.",
        "",
        "| figure | value |",
        "|---|---|",
        f"| executed actions that succeeded | {pct(report['actual_success_rate'])} (target >= {pct(target)}) |",
        f"| steps with some action predicted afforded | {pct(report['predicted_afforded_rate'])} |",
        f"| random actions (none predicted) | {report['random_actions']} |",
        f"| stalls (failed actions) | {report['stalls']} |",
        f"| dead-end steps (no action could succeed) | {report['dead_end_steps']} (first at step {report['first_dead_end_step']}) |",
        f"| success outside dead ends | {pct(report['actual_success_rate_outside_dead_ends'])} of {n - report['dead_end_steps']} steps |",
        f"| distance travelled | {report['distance_travelled_m']:.1f} m |",
        f"| contacts per kind | {', '.join(f'{k} {v}' for k, v in report['contacts'].items())} |",
        "",
        "Classifiers on the room's states (the full scan of every step, against what each action would have done):",
        "",
        "| action | accuracy in the room | afforded in the room |",
        "|---|---|---|",
    ]
    for a, acc in report["classifier_accuracy"].items():
        lines.append(f"| {a} | {pct(acc)} | {pct(report['afforded_rate'][a])} |")
    lines += ["", "## Target", ""]
    if report["actual_success_rate"] >= target:
        lines.append(f"Met: {pct(report['actual_success_rate'])} of the executed actions succeeded.")
    else:
        lines.append(f"Missed: {pct(report['actual_success_rate'])} of the executed actions succeeded, against {pct(target)}.")
        if report["dead_end_steps"]:
            lines += [
                "",
                f"{report['dead_end_steps']} of the {n} steps began in a dead end: a state from which none of the seven actions "
                "succeeds. Every action drives forward at 0.4 m/s (the turns on arcs of 0.5-1.5 m radius), so once the robot "
                "stands close in front of a wall or a box, each one pushes into it; none reverses. The forward-first "
                "controller walks into such states on its own: forward succeeds as long as the robot covers 80 % of its "
                "0.8 m, so the last successful forward can end at the obstacle. "
                + (
                    f"Each such step's failed action is counted; then the robot was put down elsewhere "
                    f"({report['relocations']} relocations, `--dead-end relocate`)."
                    if report["dead_end_policy"] == "relocate"
                    else "Once there, the random actions the controller falls back on fail too and the state never "
                    "changes (`--dead-end stay`)."
                ),
            ]
        lines += [
            "",
            f"Outside dead ends, {pct(report['actual_success_rate_outside_dead_ends'])} of the executed actions succeeded. "
            f"Of the failures there, {report['failures_outside_dead_ends']['predicted']} were actions predicted afforded "
            f"(false positives; the classifiers' accuracy on the room's states is in the table above) and "
            f"{report['failures_outside_dead_ends']['random']} random actions taken when none was predicted.",
        ]
    lines.append("")
    return "\n".join(lines)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
