"""``afford reproduce wander``: seed 000, sections 4.3 and 5.2 (wandering with learned affordances).

The robot starts at the origin facing +x in a square room (four heavy walls, boxes to the
physics) with ``objects`` objects scattered in it: kinds drawn uniformly, sizes and headings
from the section-5.1 episode generator, positions uniform in the room away from the robot and
from each other.

The paper's controller (section 4.3, Figure 3), at every step: the motivation module proposes
the actions in priority order (:data:`afford.sim.ACTIONS`: forward, then turns of increasing
angle, left before right); for each, perception scans only the grid cells the action's relevant
features lie in and computes only those features, and the action's SVM predicts; the first
action predicted afforded is executed; if none is, a random action. Nothing but the scans and
the learned models decides the action; the physics decides what happens.

Beyond the paper, ``remember_failures=True``: the robot knows when an executed action failed
(it did not get its expected displacement); such an action is not proposed again until the
robot has moved (an executed action succeeded, or a failed one still moved it ``MOVED_M`` or
turned it ``MOVED_RAD``), and a random action is drawn among those
not yet failed there (among all seven once all have).

Dead ends: for the evaluation (never for the controller) every step also tries all seven
actions on a copy of the world. ``dead_end="stay"`` (the default, the paper's set-up) leaves the
robot wherever it gets to; ``dead_end="relocate"``, once an executed action has failed from a
state where none would have succeeded, puts the robot down at a random free pose from which
some action succeeds, as an experimenter lifts a stuck robot, and counts it.

:func:`run_wander_seeds` runs both controllers over several seeds and reports them side by side.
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

__all__ = ["CONTROLLERS", "INSTANCE_KINDS", "instance_kind", "longest_failure_streak", "room_objects", "run_wander", "render_seeds_markdown", "run_wander_seeds"]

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


DEAD_END_POLICIES: tuple[str, ...] = ("stay", "relocate")
"""What the experimenter does once the robot has failed from a dead end (a state no action can
leave): put it down at a random free spot (``relocate``), or leave it (``stay``)."""
RELOCATION_ATTEMPTS = 500

CONTROLLERS: tuple[str, ...] = ("paper", "remember_failures")
"""The two controllers: the paper's alone, and the paper's with ``remember_failures``."""

INSTANCE_KINDS: dict[str, str] = {
    "turn_afforded": "(a) a turn afforded (forward not)",
    "forward_despite_contact": "(b) forward despite a contact",
    "sharpest_only": "(c) only the sharpest turn afforded",
    "none_afforded": "(d) none afforded: a random action",
}
"""Figure 5's four kinds of perception instance, keyed as :func:`instance_kind` names them."""

SHARPEST = ("left_90", "right_90")


def instance_kind(event: dict[str, Any]) -> str | None:
    """Which of Figure 5's instances (:data:`INSTANCE_KINDS`) a wander step is, or ``None`` for a
    plain forward without contact.

    A random action is (d); a 90-degree turn chosen by prediction (every higher-priority action
    predicted not afforded, and on the full scan no action but that turn) is (c); any other turn
    chosen by prediction is (a); forward chosen and executed with a contact is (b).
    """
    action = event["action"]
    if event["random"]:
        return "none_afforded"
    if action in SHARPEST and [a for a, v in event["predicted_full_scan"].items() if v] == [action]:
        return "sharpest_only"
    if action != "forward":
        return "turn_afforded"
    if event["contacts"]:
        return "forward_despite_contact"
    return None


MOVED_M = 0.05
"""A failed action that moves the robot's centre this far (m) leaves it somewhere new."""
MOVED_RAD = math.radians(10.0)
"""... or that turns it this far (rad)."""


def _moved(before: tuple[float, float, float], after: tuple[float, float, float]) -> bool:
    """Whether the robot is somewhere new: its centre moved ``MOVED_M`` or it turned ``MOVED_RAD``."""
    turn = (after[2] - before[2] + math.pi) % (2 * math.pi) - math.pi
    return math.hypot(after[0] - before[0], after[1] - before[1]) >= MOVED_M or abs(turn) >= MOVED_RAD


def longest_failure_streak(successes: list[bool]) -> int:
    """The longest run of consecutive failed actions (0 when none failed)."""
    longest = run = 0
    for ok in successes:
        run = 0 if ok else run + 1
        longest = max(longest, run)
    return longest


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
    dead_end: str = "stay",
    remember_failures: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Wanders ``steps`` steps; writes ``out/wander.json``, ``out/report.md`` and ``out/trajectory.png``.

    ``dead_end`` (one of :data:`DEAD_END_POLICIES`): ``stay`` (the paper's set-up) leaves the
    robot wherever it gets to; ``relocate``, once an executed action has failed from a state
    from which no action succeeds, puts the robot down at a random free spot (counted in
    ``relocations``; the controller is not told).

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
    dead_end : str, default "stay"
        ``"stay"`` or ``"relocate"``.
    remember_failures : bool, default False
        Beyond the paper: an action that failed is not proposed again until an executed action
        has succeeded, and random actions prefer those not yet failed there.
    progress : bool, default True
        Show a progress bar.

    Returns
    -------
    dict
        The report written to ``wander.json``: predicted-afforded and actual success rates,
        contacts by kind, stalls, dead ends, the longest failure streak, relocations, Figure 5's
        instance counts, per-step events.

    Raises
    ------
    afford.InvalidParameterError
        An unknown ``dead_end``, bad counts or room size, or a model directory that holds no
        model.
    """
    if dead_end not in DEAD_END_POLICIES:
        raise afford.InvalidParameterError(f"invalid dead_end = {dead_end!r}: expected one of {', '.join(DEAD_END_POLICIES)}")
    if not isinstance(remember_failures, bool):
        raise afford.InvalidParameterError(f"invalid remember_failures = {remember_failures!r}: must be True or False")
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
    failed_here: set[str] = set()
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
            if action in failed_here:
                continue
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
            # The paper's draw is among all seven; remembering, among those not failed here.
            pool = [a for a in ACTIONS if a not in failed_here] or list(ACTIONS)
            chosen = str(pool[int(rng.integers(len(pool)))]) if remember_failures else str(ACTIONS[int(rng.integers(len(ACTIONS)))])
        t_perceive += time.perf_counter() - start
        start = time.perf_counter()
        outcome = world.step_action(chosen)
        t_act += time.perf_counter() - start
        if remember_failures:
            # The robot knows its expected displacement: a failure is remembered until it has
            # moved (a success, or a failed action that still changed its pose).
            failed_here = set() if outcome.success or _moved(pose, world.robot_pose) else failed_here | {chosen}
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
        events[-1]["instance"] = instance_kind(events[-1])
        path.append(world.robot_pose[:2])
        if dead_end == "relocate" and not outcome.success and not any(truth.values()):
            _relocate(world, relocation_rng, room_half_m)
            failed_here = set()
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
        "controller": "remember_failures" if remember_failures else "paper",
        "longest_failure_streak": longest_failure_streak([e["success"] for e in events]),
        "longest_failure_streak_note": "the most consecutive executed actions that failed (the robot stuck)",
        "dead_end_entries": sum(1 for i, e in enumerate(events) if not any(e["afforded"].values()) and (i == 0 or any(events[i - 1]["afforded"].values()))),
        "dead_end_entries_note": "times the robot came into a dead end (a run of dead-end steps counts once)",
        "instances": {k: sum(e["instance"] == k for e in events) for k in INSTANCE_KINDS},
        "instances_note": "steps of each of Figure 5's four kinds of perception instance",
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
        "target": {"actual_success_rate": 0.95 if remember_failures else 0.90, "longest_failure_streak": 10},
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
        title=f"wandering ({report['controller'].replace('_', ' ')}), {objects} objects, seed {seed}: "
        f"{report['actual_success_rate']:.1%} of {executed} actions succeeded; {len(dead_ends)} dead-end steps",
        instances=INSTANCE_KINDS,
    )
    report["timings_s"]["total"] = time.perf_counter() - t0
    write_json(root / "wander.json", report)
    _fs.atomic_write_text(root / "report.md", render_markdown(report))
    return report


def render_markdown(report: dict[str, Any]) -> str:
    """One wandering run as Markdown: the figures against the targets, and what kept them there.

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
    streak_target = report["target"]["longest_failure_streak"]
    controller = "the paper's controller" + (" + remembered failures" if report["controller"] == "remember_failures" else " alone")
    lines = [
        "# Seed 000, section 5.2: wandering with the learned affordances",
        "",
        f"{report['objects']} objects in a {2 * report['room_half_m']:.0f} x {2 * report['room_half_m']:.0f} m room with walls, "
        f"{n} controller steps, seed {report['seed']}, {controller}, dead ends: `{report['dead_end_policy']}`, models from "
        f"`{report['model']}`. The paper shows one trajectory (Figure 5) and gives no rate.",
        "",
        "| figure | value |",
        "|---|---|",
        f"| executed actions that succeeded | {pct(report['actual_success_rate'])} (target >= {pct(target)}) |",
        f"| longest failure streak | {report['longest_failure_streak']} steps (target <= {streak_target}) |",
        f"| steps with some action predicted afforded | {pct(report['predicted_afforded_rate'])} |",
        f"| random actions (none predicted) | {report['random_actions']} |",
        f"| stalls (failed actions) | {report['stalls']} |",
        f"| dead ends entered / dead-end steps (no action could succeed) | {report['dead_end_entries']} / "
        f"{report['dead_end_steps']} (first at step {report['first_dead_end_step']}) |",
        f"| relocations | {report['relocations']} |",
        f"| success outside dead ends | {pct(report['actual_success_rate_outside_dead_ends'])} of {n - report['dead_end_steps']} steps |",
        f"| distance travelled | {report['distance_travelled_m']:.1f} m |",
        f"| contacts per kind | {', '.join(f'{k} {v}' for k, v in report['contacts'].items())} |",
        f"| Figure 5's instances | {', '.join(f'{INSTANCE_KINDS[k]}: {v}' for k, v in report['instances'].items())} |",
        f"| actions executed | {', '.join(f'{k} {v}' for k, v in report['actions'].items())} |",
        "",
        "Classifiers on the room's states (the full scan of every step, against what each action would have done):",
        "",
        "| action | accuracy in the room | afforded in the room |",
        "|---|---|---|",
    ]
    for a, acc in report["classifier_accuracy"].items():
        lines.append(f"| {a} | {pct(acc)} | {pct(report['afforded_rate'][a])} |")
    met = report["actual_success_rate"] >= target and report["longest_failure_streak"] <= streak_target
    lines += ["", "## Target", "", ("Met" if met else "Missed") + f": {pct(report['actual_success_rate'])} of the executed actions "
              f"succeeded (target {pct(target)}), longest failure streak {report['longest_failure_streak']} (target <= {streak_target}).", ""]
    lines += [
        f"{report['dead_end_steps']} of the {n} steps began in a dead end (a state from which none of the seven actions succeeds). "
        f"Outside dead ends, {pct(report['actual_success_rate_outside_dead_ends'])} of the executed actions succeeded; of the "
        f"failures there, {report['failures_outside_dead_ends']['predicted']} were actions predicted afforded (false positives; "
        f"the classifiers' accuracy on the room's states is in the table above) and {report['failures_outside_dead_ends']['random']} "
        "random actions taken when none was predicted.",
        "",
    ]
    return "\n".join(lines)


def _run_one(job: tuple[str, str, int, str, int, int, float, str]) -> dict[str, Any]:
    import json

    model_dir, out, seed, controller, objects, steps, room_half_m, dead_end = job
    done = Path(out) / "wander.json"
    report: dict[str, Any] | None = None
    if done.is_file():
        # A finished run of the same set-up is kept: a study stopped part-way resumes.
        old = json.loads(done.read_text())
        same = (old.get("model"), old.get("seed"), old.get("steps"), old.get("objects"), old.get("room_half_m"),
                old.get("dead_end_policy"), old.get("controller"), old.get("versions", {}).get("afford"))
        if same == (str(model_dir), seed, steps, objects, room_half_m, dead_end, controller, afford.__version__):
            report = old
    if report is None:
        report = run_wander(model_dir, out, objects=objects, steps=steps, seed=seed, room_half_m=room_half_m, dead_end=dead_end,
                            remember_failures=controller == "remember_failures", progress=False)
    keep = ("actual_success_rate", "longest_failure_streak", "dead_end_entries", "dead_end_steps", "stalls", "random_actions",
            "relocations", "distance_travelled_m", "instances", "actual_success_rate_outside_dead_ends")
    return {"seed": seed, "controller": controller, **{k: report[k] for k in keep}, "seconds": report["timings_s"]["total"]}


def run_wander_seeds(
    model_dir: str | Path,
    out: str | Path,
    *,
    seeds: int = 10,
    first_seed: int = 0,
    objects: int = 40,
    steps: int = 300,
    room_half_m: float = 5.0,
    dead_end: str = "stay",
    controllers: tuple[str, ...] = CONTROLLERS,
    workers: int = 1,
    backend: str = "local",
    address: str | None = None,
) -> dict[str, Any]:
    """Both controllers over ``seeds`` rooms; writes ``out/<controller>/seed_<k>/`` (each a
    :func:`run_wander` output), ``out/wander.json`` and ``out/report.md`` side by side.

    Parameters
    ----------
    model_dir : str or pathlib.Path
        A ``reproduce traversability`` output (or model) directory.
    out : str or pathlib.Path
        Output directory, created if missing.
    seeds : int, default 10
        Rooms ``first_seed, ..., first_seed + seeds - 1``.
    first_seed : int, default 0
        The first room's seed.
    objects, steps, room_half_m, dead_end
        As for :func:`run_wander`.
    controllers : tuple of str, default CONTROLLERS
        Which of :data:`CONTROLLERS` to run.
    workers : int, default 1
        Runs in parallel (processes); with ``backend="ray"`` and no ``address``, the CPUs of
        the local cluster started.
    backend : {"local", "ray"}, default "local"
        ``"ray"``: each run a Ray task (:mod:`afford.backends`); the figures are the local
        backend's apart from timings. Each task writes its run's directory under ``out``, so
        with ``address`` ``out`` must be on a filesystem every node shares.
    address : str, optional
        The Ray cluster to use; default: a local one started and stopped here.

    Returns
    -------
    dict
        Per controller: each seed's figures and the mean, standard deviation, minimum and
        maximum of the executed success rate, the longest failure streak over all seeds, and the
        targets met or missed.

    Raises
    ------
    afford.InvalidParameterError
        Bad counts, an unknown controller or dead-end policy.
    """
    for name, value, low in (("seeds", seeds, 1), ("workers", workers, 1), ("first_seed", first_seed, 0)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise afford.InvalidParameterError(f"invalid {name} = {value!r}: must be an integer >= {low}")
    unknown = [c for c in controllers if c not in CONTROLLERS]
    if unknown or not controllers:
        raise afford.InvalidParameterError(f"invalid controllers = {controllers!r}: expected some of {', '.join(CONTROLLERS)}")
    if dead_end not in DEAD_END_POLICIES:
        raise afford.InvalidParameterError(f"invalid dead_end = {dead_end!r}: expected one of {', '.join(DEAD_END_POLICIES)}")
    from afford import backends

    backends.check_backend(backend, address)
    t0 = time.perf_counter()
    root = Path(out)
    # Seed by seed, so a study stopped part-way has both controllers on its first rooms; a
    # finished run already in place (same set-up) is reused.
    jobs = [
        (str(model_dir), str(root / c / f"seed_{s}"), s, c, objects, steps, float(room_half_m), dead_end)
        for s in range(first_seed, first_seed + seeds)
        for c in controllers
    ]
    if backend == "ray":
        runs = list(backends.map_in_order(_run_one, jobs, backend=backend, address=address, cpus=workers))
    elif workers == 1:
        runs = [_run_one(j) for j in jobs]
    else:
        import concurrent.futures
        import multiprocessing

        with concurrent.futures.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            runs = list(pool.map(_run_one, jobs))
    summary: dict[str, Any] = {}
    for c in controllers:
        mine = [r for r in runs if r["controller"] == c]
        rates = np.asarray([r["actual_success_rate"] for r in mine])
        target = 0.95 if c == "remember_failures" else 0.90
        streak = max(r["longest_failure_streak"] for r in mine)
        summary[c] = {
            "runs": mine,
            "success_rate_mean": float(rates.mean()),
            "success_rate_std": float(rates.std(ddof=1)) if len(rates) > 1 else 0.0,
            "success_rate_min": float(rates.min()),
            "success_rate_max": float(rates.max()),
            "longest_failure_streak": streak,
            "dead_end_entries": int(sum(r["dead_end_entries"] for r in mine)),
            "target": {"success_rate_mean": target, "longest_failure_streak": 10},
            "met": bool(rates.mean() >= target and streak <= 10),
        }
    report = {
        "experiment": "wander_seeds",
        "model": str(model_dir),
        "seeds": list(range(first_seed, first_seed + seeds)),
        "objects": objects,
        "steps": steps,
        "room_half_m": room_half_m,
        "dead_end_policy": dead_end,
        "controllers": summary,
        "seconds": time.perf_counter() - t0,
        "workers": workers,
        "versions": versions(),
    }
    _fs.ensure_directory(root)
    write_json(root / "wander.json", report)
    _fs.atomic_write_text(root / "report.md", render_seeds_markdown(report))
    return report


def render_seeds_markdown(report: dict[str, Any]) -> str:
    """The controllers over several seeds, side by side, as Markdown (``out/report.md`` of
    :func:`run_wander_seeds`)."""
    ctl = report["controllers"]
    names = {"paper": "paper's controller alone", "remember_failures": "paper's + remembered failures (beyond the paper)"}
    lines = [
        "# Seed 000, section 5.2: wandering, both controllers over several rooms",
        "",
        f"{report['objects']} objects, {report['steps']} steps, rooms (seeds) {report['seeds'][0]}-{report['seeds'][-1]}, "
        f"dead ends: `{report['dead_end_policy']}`, models from `{report['model']}`; each run's report and route (Figure 5) "
        "in `<controller>/seed_<k>/`. Wall time " + f"{report['seconds']:.0f} s with {report['workers']} worker(s).",
        "",
        "| controller | executed success, mean | spread (sd; min-max) | longest failure streak | dead ends entered | target | |",
        "|---|---|---|---|---|---|---|",
    ]
    for c, v in ctl.items():
        lines.append(
            f"| {names[c]} | {pct(v['success_rate_mean'])} | {100 * v['success_rate_std']:.1f} pts; "
            f"{pct(v['success_rate_min'])}-{pct(v['success_rate_max'])} | {v['longest_failure_streak']} | {v['dead_end_entries']} | "
            f">= {pct(v['target']['success_rate_mean'])}, streak <= {v['target']['longest_failure_streak']} | "
            f"{'met' if v['met'] else 'missed'} |"
        )
    lines += ["", "Per room:", "", "| seed | " + " | ".join(f"{c}: success, streak, dead ends" for c in ctl) + " |",
              "|---|" + "---|" * len(ctl)]
    for i, seed in enumerate(report["seeds"]):
        cells = [f"{pct(v['runs'][i]['actual_success_rate'])}, {v['runs'][i]['longest_failure_streak']}, "
                 f"{v['runs'][i]['dead_end_entries']}" for v in ctl.values()]
        lines.append(f"| {seed} | " + " | ".join(cells) + " |")
    lines.append("")
    return "\n".join(lines)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
