"""``afford reproduce online-traversability``: seed 003 (Kim et al.), sections IV-B to IV-D.

For each seed, both scenarios (``tall_grass``: a goal enclosed by passable tall grass, with a
dense-grass patch on the way; ``obstacles``: logs and small trees round the goal) are driven
in both planner modes by :func:`afford.online.run_navigation`, each learning run with a fresh
:class:`~afford.learn.OnlineTraversability`. Then the off-line ROC experiment of Fig. 4: the
patches the robot labelled from its own experience in the *training* seeds train fresh
classifiers on growing amounts of data, and each is scored (``decision_function``) on the
experience-labelled patches of the *held-out* seeds. Labels everywhere come from experience;
the camera's truth classes only give an extra ROC "against truth" and the label-agreement
figures, never a training label.

Writes ``DIR/report.json``, ``DIR/report.md``, ``DIR/roc.png`` (Fig. 4), ``DIR/trajectories.png``
(Figs. 5 and 7) and ``DIR/patches.png`` (Figs. 6 and 8).

The world and camera default to ``afford.sim.OutdoorWorld`` and ``afford.camera``; the
factories let tests (and other worlds) substitute their own.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from afford.exceptions import InvalidParameterError
from afford.bench import versions
from afford.experiments._common import write_json
from afford.learn import OnlineTraversability
from afford.online._geometry import as_pose3, as_xy
from afford.online.maps import CostConfig, WorldGrid
from afford.online.navigation import MODES, NavigationResult, PatchFeatures, run_navigation

__all__ = [
    "PAPER",
    "SCENARIOS",
    "TARGETS",
    "filter_label_noise",
    "render_markdown",
    "roc_evaluation",
    "run_online_traversability",
]

SCENARIOS = ("tall_grass", "obstacles")
PAPER: dict[str, Any] = {
    "tpr_at_fpr_0.10": 0.92,
    "tall_grass": {"learning": "reaches the goal", "conventional": "does not reach the goal"},
    "obstacles": {"learning": "reaches; interacts with logs and trees at first, then no more", "conventional": "reaches"},
}
"""The paper's results (Fig. 4 and section IV-D)."""
TARGETS: dict[str, Any] = {
    "tpr_at_fpr_0.10": 0.95,
    "tall_grass": {"learning_min_reached_fraction": 0.9, "conventional_max_reached_fraction": 0.1},
    "obstacles": {"learning_min_reached_fraction": 0.9, "conventional_min_reached_fraction": 0.9},
}
TRAVERSABLE_TRUTH = (0, 1)
"""Camera truth classes that are traversable (ground, tall grass); 2 dense grass, 3 log and
4 tree are not; 5 (sky) and -1 (none) are left out. Evaluation only."""


def truth_traversable(truth: NDArray[np.int64]) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """``(known, traversable)`` of patch truth tags: ``known`` for ground, grass, log and tree
    (not sky, not untagged), ``traversable`` for ground and tall grass. Evaluation only."""
    t = np.asarray(truth)
    return np.isin(t, (0, 1, 2, 3, 4)), np.isin(t, TRAVERSABLE_TRUTH)

WorldFactory = Callable[[str, int], Any]
CameraFactory = Callable[[int], Any]
TerrainFactory = Callable[[dict[str, Any]], Any]


def _default_world(scenario: str, seed: int) -> Any:
    from afford.sim import OutdoorWorld

    return OutdoorWorld(scenario=scenario, seed=seed)


def _default_camera(seed: int) -> Any:
    from afford.camera import StereoCamera

    return StereoCamera(seed=seed)


def _tpr_at(fpr: NDArray[np.float64], tpr: NDArray[np.float64], at: float) -> float:
    # The ROC of a scored classifier is a staircase: take the best TPR reachable at FPR <= at.
    ok = fpr <= at + 1e-12
    return float(tpr[ok].max()) if ok.any() else 0.0


def _roc(y: NDArray[np.bool_], score: NDArray[np.float64]) -> dict[str, Any] | None:
    from sklearn.metrics import auc, roc_curve

    if y.size == 0 or y.all() or not y.any():
        return None
    fpr, tpr, _ = roc_curve(y, score)
    # The curve on a fixed grid of 101 false-positive rates (the best TPR at each), so the
    # report stays small whatever the number of test patches.
    grid = np.linspace(0.0, 1.0, 101)
    staircase = [_tpr_at(fpr, tpr, float(g)) for g in grid]
    return {"auc": float(auc(fpr, tpr)), "tpr_at_fpr_0.10": _tpr_at(fpr, tpr, 0.10), "fpr": grid.tolist(), "tpr": staircase}


def roc_evaluation(
    train: tuple[NDArray[np.float32], NDArray[np.bool_]],
    test: tuple[NDArray[np.float32], NDArray[np.bool_], NDArray[np.int64]],
    *,
    fractions: Sequence[float] = (0.05, 0.1, 0.25, 0.5, 1.0),
    classifier: Callable[[], OnlineTraversability] = OnlineTraversability,
    seed: int = 0,
) -> dict[str, Any]:
    """Fig. 4: fresh classifiers on nested random subsets (``fraction`` of the training pool,
    one seeded permutation) scored on the test patches against their experience labels
    (``curves``) and, beside, against their truth tags (``curves_truth``, evaluation only).
    The headline ``tpr_at_fpr_0.10`` and ``auc`` are those of the largest amount, against
    experience. Random subsets, not prefixes of the experience stream: a prefix of one run
    holds only traversable labels (the robot meets obstacles later), so its ROC says nothing
    about the amount of data. Within a subset the rows keep their experienced order."""
    order = np.random.default_rng(seed).permutation(train[0].shape[0])
    x_train, y_train = train
    x_test, y_test, truth_test = test
    keep, traversable = truth_traversable(truth_test)
    truth_y = traversable[keep]
    curves: list[dict[str, Any]] = []
    curves_truth: list[dict[str, Any]] = []
    clusters: list[dict[str, Any]] = []
    for fraction in fractions:
        n = max(1, int(round(fraction * x_train.shape[0]))) if x_train.shape[0] else 0
        if n == 0 or x_test.shape[0] == 0:
            continue
        rows = np.sort(order[:n])
        model = classifier().partial_fit(x_train[rows], y_train[rows].astype(int))
        score = model.decision_function(x_test)
        for target, labels, s in ((curves, y_test, score), (curves_truth, truth_y, score[keep])):
            entry: dict[str, Any] = {"n_train": n, "fraction": fraction}
            r = _roc(labels, s)
            entry.update(r if r is not None else {"auc": None, "tpr_at_fpr_0.10": None, "fpr": None, "tpr": None})
            target.append(entry)
        clusters.append({"n_train": n, "n_clusters": model.n_clusters_, "n_traversable": int(model.cluster_traversable_.sum()),
                         "radius": model.radius_})
    final = curves[-1] if curves else {"auc": None, "tpr_at_fpr_0.10": None}
    return {
        "tpr_at_fpr_0.10": final["tpr_at_fpr_0.10"],
        "auc": final["auc"],
        "curves": curves,
        "curves_truth": curves_truth,
        "n_train": int(x_train.shape[0]),
        "n_test": int(x_test.shape[0]),
        "test_traversable_fraction": float(np.mean(y_test)) if y_test.size else None,
        "clusters": clusters,
    }


def _split_seeds(seeds: Sequence[int], test_fraction: float) -> tuple[list[int], list[int]]:
    if len(seeds) < 2:
        return list(seeds), []
    n_test = min(len(seeds) - 1, max(1, int(round(test_fraction * len(seeds)))))
    return list(seeds[:-n_test]), list(seeds[-n_test:])


def _stack(results: Sequence[NavigationResult]) -> tuple[NDArray[np.float32], NDArray[np.bool_], NDArray[np.int64]]:
    if not results:
        return np.zeros((0, 13), np.float32), np.zeros(0, bool), np.zeros(0, np.int64)
    return (
        np.concatenate([r.labelled_features for r in results]),
        np.concatenate([r.labelled_traversable for r in results]),
        np.concatenate([r.labelled_truth for r in results]),
    )


def what_stopped_the_robot(event: dict[str, Any], terrain: dict[str, Any], *, reach_m: float = 0.6) -> str:
    """Evaluation only: what the robot met at an interaction -- the surface class just ahead of
    its front if that is grass, else the kind of the nearest log or tree within ``reach_m`` of
    that point, else ``"unknown"``."""
    ahead = 0.55  # half the 0.9 m body plus a cell
    x = event["x_m"] + ahead * np.cos(event.get("yaw_rad", 0.0))
    y = event["y_m"] + ahead * np.sin(event.get("yaw_rad", 0.0))
    from afford.sim import SURFACE_CLASSES

    ix, iy, inside = WorldGrid.of_terrain(terrain).cell_of((x, y))
    code = int(np.asarray(terrain["surface"])[iy, ix]) if inside else 0
    if code != 0:
        return str(SURFACE_CLASSES[code])
    best, kind = reach_m, "unknown"
    for o in terrain["obstacles"]:
        if o["kind"] == "log":  # distance to the axis segment
            u = np.array([np.cos(o["yaw_rad"]), np.sin(o["yaw_rad"])])
            d = np.array([x - o["x_m"], y - o["y_m"]])
            t = float(np.clip(d @ u, -o["length_m"] / 2, o["length_m"] / 2))
            gap = float(np.hypot(*(d - t * u))) - o["radius_m"]
        else:
            gap = float(np.hypot(x - o["x_m"], y - o["y_m"])) - o["radius_m"]
        if gap < best:
            best, kind = gap, o["kind"]
    return str(kind)


def _label_agreement(y: NDArray[np.bool_], truth: NDArray[np.int64]) -> dict[str, Any]:
    keep, traversable = truth_traversable(truth)
    t = traversable[keep]
    e = y[keep]
    return {
        "n": int(keep.sum()),
        "agreement": float(np.mean(e == t)) if keep.any() else None,
        "traversable_labels_truly_traversable": float(np.mean(t[e])) if e.any() else None,
        "non_traversable_labels_truly_non_traversable": float(np.mean(~t[~e])) if (~e).any() else None,
    }


def filter_label_noise(
    x: NDArray[np.float32], y: NDArray[np.bool_], truth: NDArray[np.int64]
) -> tuple[NDArray[np.float32], NDArray[np.bool_], NDArray[np.int64]]:
    """The patches whose experience label agrees with what they show: the paper's "manually
    filtered" example set (section IV-B), with the camera's truth class standing in for the
    person who looked at each patch. Labels stay the robot's own; filtering only drops rows."""
    known, traversable = truth_traversable(truth)
    keep = known & (y == traversable)
    return x[keep], y[keep], truth[keep]


def _headline(evaluation: dict[str, Any]) -> dict[str, Any]:
    return {"tpr_at_fpr_0.10": evaluation["tpr_at_fpr_0.10"], "auc": evaluation["auc"], "n_train": evaluation["n_train"], "n_test": evaluation["n_test"]}


def roc_report(
    experience: dict[tuple[int, str], list[NavigationResult]],
    train_seeds: Sequence[int],
    test_seeds: Sequence[int],
    scenarios: Sequence[str],
    *,
    fractions: Sequence[float],
) -> dict[str, Any]:
    """Fig. 4 in the paper's protocol and beside it: ``curves`` / the headline on the
    noise-filtered examples (:func:`filter_label_noise`, train and test alike), ``unfiltered``
    on the raw experience labels, ``by_scenario`` both ways for each scenario alone. Training
    patches come from ``train_seeds``' runs (both modes: all of it is experience), test patches
    from ``test_seeds``' runs only."""

    def pool(seeds: Sequence[int], only: Sequence[str]) -> tuple[NDArray[np.float32], NDArray[np.bool_], NDArray[np.int64]]:
        return _stack([r for seed in seeds for sc in only for r in experience.get((seed, sc), [])])

    def evaluate(only: Sequence[str], filtered: bool, amounts: Sequence[float]) -> dict[str, Any]:
        train, test = pool(train_seeds, only), pool(test_seeds, only)
        if filtered:
            train, test = filter_label_noise(*train), filter_label_noise(*test)
        return roc_evaluation((train[0], train[1]), test, fractions=amounts)

    filtered = evaluate(scenarios, True, fractions)
    unfiltered = evaluate(scenarios, False, fractions)
    report: dict[str, Any] = {
        "protocol": "filtered: experience labels that disagree with the patch's truth class dropped from training and test (the paper's manual filtering); unfiltered: raw experience labels",
        "tpr_at_fpr_0.10": filtered["tpr_at_fpr_0.10"],
        "auc": filtered["auc"],
        "curves": filtered["curves"],
        "clusters": filtered["clusters"],
        "n_train": filtered["n_train"],
        "n_test": filtered["n_test"],
        "test_traversable_fraction": filtered["test_traversable_fraction"],
        "unfiltered": {**_headline(unfiltered), "curves": unfiltered["curves"], "curves_truth": unfiltered["curves_truth"],
                       "test_traversable_fraction": unfiltered["test_traversable_fraction"]},
        "by_scenario": {
            sc: {"filtered": _headline(evaluate([sc], True, fractions[-1:])), "unfiltered": _headline(evaluate([sc], False, fractions[-1:]))}
            for sc in scenarios
        },
    }
    return report


def run_online_traversability(
    out: str | Path,
    *,
    seeds: int | Sequence[int] = 10,
    scenarios: Sequence[str] = SCENARIOS,
    max_sim_time_s: float = 240.0,
    frame_period_s: float = 0.5,
    give_up_after_s: float = 60.0,
    cost: CostConfig = CostConfig(),
    test_fraction: float = 0.3,
    fractions: Sequence[float] = (0.05, 0.1, 0.25, 0.5, 1.0),
    snapshot_times_s: Sequence[float] = (1.0, 15.0, 40.0),
    world_factory: WorldFactory | None = None,
    camera_factory: CameraFactory | None = None,
    terrain_factory: TerrainFactory | None = None,
    patch_features: PatchFeatures | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Runs the experiment (see the module documentation), writes its files into ``out`` and
    returns the report."""
    from afford.viz import save_online_trajectories_png, save_patch_predictions_png, save_roc_png

    t0 = time.perf_counter()
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    seed_list = list(range(seeds)) if isinstance(seeds, int) else [int(s) for s in seeds]
    train_seeds, test_seeds = _split_seeds(seed_list, test_fraction)
    if not test_seeds:
        raise InvalidParameterError(f"invalid seeds = {seeds!r}: the ROC needs at least two seeds (train on some, test on held-out ones)")
    make_world = world_factory or _default_world
    make_camera = camera_factory or _default_camera

    navigation: dict[str, dict[str, list[dict[str, Any]]]] = {s: {m: [] for m in MODES} for s in scenarios}
    clusters: dict[str, list[dict[str, Any]]] = {s: [] for s in scenarios}
    experience: dict[tuple[int, str], list[NavigationResult]] = {}
    panels: list[dict[str, Any]] = []
    patch_rows: list[list[dict[str, Any]]] = []
    jobs = [(seed, scenario, mode) for seed in seed_list for scenario in scenarios for mode in MODES]
    bar = _progress(len(jobs), "online-traversability runs", progress)
    t_nav = time.perf_counter()
    for seed, scenario, mode in jobs:
        world = make_world(scenario, seed)
        camera = make_camera(seed)
        arrays = world.terrain_arrays()
        terrain = terrain_factory(arrays) if terrain_factory is not None else None
        model = OnlineTraversability() if mode == "learning" else None
        result = run_navigation(
            world, camera, mode, model, max_sim_time_s=max_sim_time_s, frame_period_s=frame_period_s,
            give_up_after_s=give_up_after_s, cost=cost, terrain=terrain, patch_features=patch_features,
            snapshot_times_s=snapshot_times_s if (mode == "learning" and seed == seed_list[0]) else (),
        )
        entry = {"seed": seed, **result.summary()}
        # Evaluation only: what each interaction was with, and how many repeated a kind the
        # robot had already met ("its stalls stop after its first encounters").
        met: set[str] = set()
        repeats = 0
        for event in entry["events"]:
            event["met"] = what_stopped_the_robot(event, arrays)
            repeats += event["met"] in met
            met.add(event["met"])
        entry["repeat_interactions"] = repeats
        navigation[scenario][mode].append(entry)
        experience.setdefault((seed, scenario), []).append(result)
        if model is not None:
            fitted = model.__sklearn_is_fitted__()
            clusters[scenario].append({
                "seed": seed,
                "n_clusters": model.n_clusters_ if fitted else 0,
                "n_traversable": int(model.cluster_traversable_.sum()) if fitted else 0,
                "n_seen": model.n_seen_ if fitted else 0,
                "radius": model.radius_ if fitted else model.radius,
            })
        if seed == seed_list[0]:
            if mode == MODES[0]:
                panels.append({"title": f"{scenario} (seed {seed})", "terrain": arrays, "start": as_pose3(world.start).tolist(), "goal": as_xy(world.goal).tolist(),
                               "runs": {}, "events": {}})
            panels[-1]["runs"][mode] = result.trajectory_xy_m
            panels[-1]["events"][mode] = result.events
            if mode == "learning":
                patch_rows.append([{"grey": s.grey, "patch_labels": s.patch_labels, "title": f"{scenario}, t = {s.sim_time_s:.1f} s"}
                                   for s in result.snapshots])
        bar(f"seed {seed} {scenario} {mode}: {'reached' if result.reached else result.reason}")
    t_nav = time.perf_counter() - t_nav

    t_roc = time.perf_counter()
    roc = roc_report(experience, train_seeds, test_seeds, scenarios, fractions=fractions)
    roc["split"] = f"train on seeds {train_seeds}, test on held-out seeds {test_seeds}"
    all_x, all_y, all_truth = _stack([r for rs in experience.values() for r in rs])
    t_roc = time.perf_counter() - t_roc

    save_roc_png(roc["curves"], root / "roc.png", title="held-out seeds, experience labels (label noise filtered)")
    save_online_trajectories_png(panels, root / "trajectories.png")
    save_patch_predictions_png(patch_rows, root / "patches.png")

    summary = {
        s: {m: {"reached": sum(e["reached"] for e in navigation[s][m]), "runs": len(navigation[s][m]),
                "interactions": [e["interactions"] for e in navigation[s][m]]} for m in MODES}
        for s in scenarios
    }
    report: dict[str, Any] = {
        "experiment": "online-traversability",
        "roc": roc,
        "navigation": navigation,
        "summary": summary,
        "clusters": clusters,
        "label_agreement": _label_agreement(all_y, all_truth),
        "timings_s": {"navigation": t_nav, "roc": t_roc, "total": time.perf_counter() - t0},
        "config": {
            "scenarios": list(scenarios),
            "modes": list(MODES),
            "max_sim_time_s": max_sim_time_s,
            "frame_period_s": frame_period_s,
            "give_up_after_s": give_up_after_s,
            "cost": cost.__dict__,
            "test_fraction": test_fraction,
            "fractions": list(fractions),
            "classifier": OnlineTraversability().get_params(),
            "queue_size": 50,
            "local_map": "6 m x 6 m, 10 cm cells",
        },
        "seeds": seed_list,
        "paper": PAPER,
        "targets": TARGETS,
        "versions": versions(),
        "files": ["report.json", "report.md", "roc.png", "trajectories.png", "patches.png"],
    }
    write_json(root / "report.json", report)
    (root / "report.md").write_text(render_markdown(report), encoding="utf-8")
    return report


def _progress(total: int, desc: str, enabled: bool) -> Callable[[str], None]:
    if not enabled:
        return lambda _note: None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="run", file=sys.stderr)

    def advance(note: str) -> None:
        bar.set_postfix_str(note, refresh=False)
        bar.update(1)
        if bar.n >= total:
            bar.close()

    return advance


def _fmt(value: Any, spec: str = ".3f") -> str:
    return "-" if value is None else format(value, spec)


def render_markdown(report: dict[str, Any]) -> str:
    """The report as Markdown: results beside the paper's and the targets."""
    roc = report["roc"]
    seeds = report["seeds"]
    lines = [
        "# Seed 003: on-line self-supervised traversability (Kim et al.)",
        "",
        f"{len(seeds)} seed(s) {seeds}; per seed both scenarios in both planner modes, each learning run with a fresh classifier. "
        "Every training label comes from the robot's own experience (progress, stall / slip, bumper); truth classes are "
        "used only for the columns marked *truth*.",
        "",
        "## Off-line classification (Fig. 4)",
        "",
        f"{roc['split']}. Labels from the robot's experience. As in the paper's off-line experiment, which "
        "\"manually filtered the example patches to limit the amount of label noise\", the headline uses the examples "
        "whose experience label agrees with the patch's truth class (train and test alike; the truth class only drops "
        f"rows, it never sets a label): {roc['n_train']} training and {roc['n_test']} test patches. "
        f"Unfiltered: {roc['unfiltered']['n_train']} and {roc['unfiltered']['n_test']}.",
        "",
        "| training patches (filtered) | AUC | TPR at 10 % FPR | unfiltered AUC | unfiltered TPR at 10 % FPR |",
        "|---|---|---|---|---|",
    ]
    raw = roc["unfiltered"]["curves"]
    for i, c in enumerate(roc["curves"]):
        u = raw[i] if i < len(raw) else {}
        lines.append(f"| {c['n_train']} | {_fmt(c['auc'])} | {_fmt(c['tpr_at_fpr_0.10'])} | {_fmt(u.get('auc'))} | {_fmt(u.get('tpr_at_fpr_0.10'))} |")
    lines += ["", "By scenario (all training data):", "", "| scenario | filtered TPR at 10 % FPR | filtered AUC | unfiltered TPR | unfiltered AUC |", "|---|---|---|---|---|"]
    for scenario, entry in roc["by_scenario"].items():
        f, u = entry["filtered"], entry["unfiltered"]
        lines.append(f"| {scenario} | {_fmt(f['tpr_at_fpr_0.10'])} | {_fmt(f['auc'])} | {_fmt(u['tpr_at_fpr_0.10'])} | {_fmt(u['auc'])} |")
    lines += [
        "",
        f"Paper: TPR {PAPER['tpr_at_fpr_0.10']} at 10 % FPR (hand-filtered labels, 61,601 held-out patches); "
        f"target here: >= {TARGETS['tpr_at_fpr_0.10']}. Ours: {_fmt(roc['tpr_at_fpr_0.10'])} filtered, "
        f"{_fmt(roc['unfiltered']['tpr_at_fpr_0.10'])} unfiltered. The non-traversable examples of the tall-grass "
        "scenario are dense grass, which looks almost like the traversable tall grass (the paper's own hard case, "
        "which its classifier did not learn either); those of the obstacles scenario are logs and trunks.",
        "",
    ]
    agree = report["label_agreement"]
    if agree["n"]:
        lines += [f"Experience labels agree with the truth classes on {_fmt(agree['agreement'])} of {agree['n']} patches "
                  f"(traversable labels truly traversable: {_fmt(agree['traversable_labels_truly_traversable'])}; "
                  f"non-traversable truly non-traversable: {_fmt(agree['non_traversable_labels_truly_non_traversable'])}).", ""]
    lines += ["## On-line navigation (Figs. 5 and 7)", "",
              "| scenario | mode | reached | mean path m | mean time s | stalls | interactions per run | repeats per run | paper |",
              "|---|---|---|---|---|---|---|---|---|"]
    for scenario, modes in report["navigation"].items():
        for mode, runs in modes.items():
            n = len(runs)
            reached = sum(r["reached"] for r in runs)
            mean = lambda k: float(np.mean([r[k] for r in runs])) if runs else float("nan")  # noqa: E731
            lines.append(
                f"| {scenario} | {mode} | {reached}/{n} | {mean('path_length_m'):.1f} | {mean('sim_time_s'):.1f} | "
                f"{sum(r['stalls'] for r in runs)} | {[r['interactions'] for r in runs]} | "
                f"{[r.get('repeat_interactions', 0) for r in runs]} | {PAPER.get(scenario, {}).get(mode, '-')} |"
            )
    lines += ["", "*Repeats*: interactions with a kind of thing (log, tree, dense grass; found afterwards from the "
              "world's truth, for evaluation only) the robot had already run into in that run.", "",
              "Figures: `roc.png`, `trajectories.png` (true trajectories over the surface classes, evaluation only), "
              "`patches.png` (patch predictions of the first seed's learning runs: green traversable, red non-traversable, "
              "blue unknown).", "", "## Clusters", ""]
    for scenario, entries in report["clusters"].items():
        counts = ", ".join(f"seed {e['seed']}: {e['n_clusters']} ({e['n_traversable']} traversable)" for e in entries)
        lines.append(f"- {scenario}: {counts or '-'}")
    t = report["timings_s"]
    lines += ["", "## Timings", "", f"navigation {t['navigation']:.1f} s, ROC {t['roc']:.1f} s, total {t['total']:.1f} s.", "", "## Targets", ""]
    notes = []
    if roc["tpr_at_fpr_0.10"] is None or roc["tpr_at_fpr_0.10"] < TARGETS["tpr_at_fpr_0.10"]:
        notes.append(
            f"- TPR at 10 % FPR {_fmt(roc['tpr_at_fpr_0.10'])} is below the {TARGETS['tpr_at_fpr_0.10']} target. Why: the "
            "held-out negatives are logs and trunks (separated perfectly: see the obstacles row) and dense grass, which "
            "looks almost like tall grass. Algorithm 1's label-aware update lets each dense-grass example only "
            "decrement a nearby tall-grass cluster, so in a tall-grass model hardly any non-traversable cluster "
            "survives (see Clusters) and dense grass scores as traversable; holding 10 % FPR then means rejecting "
            "most tall grass too. The paper reports the same failure for its dense grass (section IV-D); its 0.92 "
            "comes from a hand-filtered set whose make-up it does not give."
        )
    nav = report["navigation"]
    checks = [
        ("tall_grass", "learning", ">=", 0.9), ("tall_grass", "conventional", "<=", 0.1),
        ("obstacles", "learning", ">=", 0.9), ("obstacles", "conventional", ">=", 0.9),
    ]
    for scenario, mode, op, bound in checks:
        runs = nav.get(scenario, {}).get(mode, [])
        if not runs:
            continue
        frac = sum(r["reached"] for r in runs) / len(runs)
        if (op == ">=" and frac < bound) or (op == "<=" and frac > bound):
            missed = "; ".join(
                f"seed {r['seed']}: {r['reason']} at {r['sim_time_s']:.0f} s, {r['final_goal_distance_m']:.1f} m from the goal"
                for r in runs if not r["reached"]
            )
            notes.append(f"- {scenario} {mode}: reached in {frac:.0%} of runs, target {op} {bound:.0%}" + (f" ({missed})." if missed else "."))
    learning_obstacles = nav.get("obstacles", {}).get("learning", [])
    repeated = [r.get("repeat_interactions", 0) for r in learning_obstacles]
    if any(repeated):
        notes.append(
            f"- obstacles, learning: interactions do not always stop after the first encounter with each kind: "
            f"{sum(1 for k in repeated if k)} of {len(repeated)} runs met a kind again (repeats per run {repeated}). "
            "A bump labels the 5 x 3 cells ahead, which hold only a few patches of a thin trunk or a log seen from one "
            "side, so a log or tree met from another angle can still look unknown."
        )
    if len(seeds) < 10:
        notes.append(f"- only {len(seeds)} seed(s) (the targets are stated for 10).")
    lines += notes or ["All targets met."]
    lines.append("")
    return "\n".join(lines)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
