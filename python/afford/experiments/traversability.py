"""``afford reproduce traversability``: seed 000, section 5.1 (learning to predict traversability).

Collects (or reuses) the 3,000-episode dataset in ``DIR/dataset``, runs the protocol of
:mod:`afford.learn.protocol` for each of the seven actions, measures the perceptual economy of
section 6 and writes ``DIR/report.json``, ``DIR/report.md``, ``DIR/relevant_grids.png``
(Figure 4), ``DIR/range_image.png`` (Figure 1, right) and the model in ``DIR/model``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import afford
from afford import _fs
from afford.bench import time_calls, versions
from afford.experiments._common import pct, write_json
from afford.experiments.traversability_errors import CONTACT_GROUPS, errors_by_contact, kernel_svm_accuracy, label_sensitivity
from afford.learn.protocol import ActionModel, ProtocolConfig, TraversabilityModel, fit_traversability, split_episodes

__all__ = ["PAPER", "group_fractions", "relevance_grid", "relevant_intervals", "render_layouts_markdown", "run_traversability", "run_traversability_layouts"]

PAPER = {
    "accuracy_range": [0.930, 0.951],
    "max_selected_fraction": 0.011,
    "selected_features": [100, 400],
    "forward_group_fractions": {"distance": 0.12, "phi": 0.66, "theta": 0.22},
    "forward_intervals_deg": {"phi": [80, 180], "theta": [-20, 20]},
    "economy": {"scanning_saved": 0.766, "feature_processing_saved": 0.81},
}
"""The paper's numbers (sections 5.1 and 6)."""

TARGETS = {"accuracy": 0.95, "max_selected_fraction": 0.011, "balanced_accuracy": 0.93, "total_s": 180.0}


def _layout() -> NDArray[Any]:
    return afford.features.traversability_layout()


def group_fractions(selected: NDArray[np.intp]) -> dict[str, float]:
    """Fractions of the selected features that are distances, phi bins and theta bins.

    Parameters
    ----------
    selected : numpy.ndarray of intp
        Indices into the 35,100 traversability features.

    Returns
    -------
    dict of str to float
        ``{"distance", "phi", "theta"}`` fractions (0 each for an empty selection).
    """
    groups = _layout()["group"][selected]
    n = max(1, selected.size)
    distance = int(np.count_nonzero(np.char.startswith(groups.astype(str), "dist")))
    return {
        "distance": distance / n,
        "phi": int(np.count_nonzero(groups == "phi")) / n,
        "theta": int(np.count_nonzero(groups == "theta")) / n,
    }


def _merge(bins: Sequence[int], width: float, origin: float) -> list[list[float]]:
    intervals: list[list[float]] = []
    for b in sorted(set(int(b) for b in bins)):
        lo, hi = origin + b * width, origin + (b + 1) * width
        if intervals and abs(intervals[-1][1] - lo) < 1e-9:
            intervals[-1][1] = hi
        else:
            intervals.append([lo, hi])
    return intervals


def relevant_intervals(selected: NDArray[np.intp]) -> dict[str, Any]:
    """The angle intervals (deg) covered by the selected histogram bins, merged where adjacent,
    with the number of selected features per bin. afford's convention: phi in [-90, 90]
    (0 = a vertical surface, 90 = flat ground), theta in [-180, 180] (+-180 = facing the robot).

    Parameters
    ----------
    selected : numpy.ndarray of intp
        Indices into the 35,100 traversability features.

    Returns
    -------
    dict
        ``phi_deg`` and ``theta_deg``: lists of ``[lo, hi]`` intervals; ``phi_bin_counts`` and
        ``theta_bin_counts``: 18 counts each.
    """
    layout = _layout()[selected]
    phi_bins = layout["bin"][layout["group"] == "phi"]
    theta_bins = layout["bin"][layout["group"] == "theta"]
    return {
        "phi_deg": _merge(phi_bins, 10.0, -90.0),
        "theta_deg": _merge(theta_bins, 20.0, -180.0),
        "phi_bin_counts": np.bincount(phi_bins.astype(int), minlength=18).tolist(),
        "theta_bin_counts": np.bincount(theta_bins.astype(int), minlength=18).tolist(),
    }


def relevance_grid(selected: NDArray[np.intp]) -> NDArray[np.int64]:
    """Counts of selected features per grid cell.

    Parameters
    ----------
    selected : numpy.ndarray of intp
        Indices into the 35,100 traversability features.

    Returns
    -------
    numpy.ndarray of int64, shape (30, 30)
        Selected features per cell, row 0 at the top.
    """
    layout = _layout()[selected]
    grid = np.zeros((afford.features.GRID_ROWS, afford.features.GRID_COLS), dtype=np.int64)
    np.add.at(grid, (layout["row"].astype(int), layout["col"].astype(int)), 1)
    return grid


def _evaluate(model: ActionModel, x: NDArray[np.float32], y: NDArray[np.bool_], y_train: NDArray[np.bool_]) -> dict[str, float]:
    from sklearn.metrics import balanced_accuracy_score

    predicted = model.predict(x)
    majority = bool(np.mean(y_train) >= 0.5)
    return {
        "accuracy": float(np.mean(predicted == y)),
        "balanced_accuracy": float(balanced_accuracy_score(y, predicted)) if np.unique(y).size > 1 else float(np.mean(predicted == y)),
        "majority_baseline": float(np.mean(y == majority)),
        "positive_rate": float(np.mean(y)),
        "train_positive_rate": float(np.mean(y_train)),
        "predicted_positive_rate": float(np.mean(predicted)),
    }


def _median_time(fn: Any, repeats: int) -> float:
    return float(np.median(time_calls(fn, repeats)))


def perceptual_economy(model: TraversabilityModel, scenes: Sequence[afford.Scene], *, repeats: int = 3) -> dict[str, Any]:
    """Section 6: wall time of scanning and computing features for every cell vs only the
    cells an action's relevant features lie in, median over ``repeats`` calls per scene, summed
    over ``scenes``; and a check that the cell-restricted features give the same predictions.

    Parameters
    ----------
    model : TraversabilityModel
        The learned models; each action's :attr:`~afford.learn.ActionModel.cells` are scanned.
    scenes : sequence of afford.Scene
        Scenes scanned from the origin.
    repeats : int, default 3
        Timed calls per scene (the median counts).

    Returns
    -------
    dict
        Full-scan times and, per action, the restricted times, the fraction of cells scanned
        and ``same_prediction_as_full_scan`` (the fraction of scenes where both agree).
    """
    scanner = afford.Scanner()
    pose = (0.0, 0.0, 0.0)
    full_scan = full_features = 0.0
    images = []
    for scene in scenes:
        full_scan += _median_time(lambda: scanner.scan(scene, pose), repeats)
        image = scanner.scan(scene, pose)
        images.append(image)
        full_features += _median_time(lambda: afford.features.traversability(image), repeats)
    result: dict[str, Any] = {
        "scenes": len(scenes),
        "repeats": repeats,
        "full": {"scan_s": full_scan, "features_s": full_features, "cells": afford.features.GRID_ROWS * afford.features.GRID_COLS},
        "actions": {},
    }
    for name, action in model.actions.items():
        cells = action.cells
        scan_s = features_s = 0.0
        agree = 0
        for scene, full_image in zip(scenes, images):
            if not cells:
                agree += 1
                continue
            scan_s += _median_time(lambda: scanner.scan(scene, pose, cells=cells), repeats)
            part = scanner.scan(scene, pose, cells=cells)
            features_s += _median_time(lambda: afford.features.traversability(part, cells=cells), repeats)
            compact = afford.features.traversability(part, cells=cells)
            agree += int(action.predict_cells(compact) == bool(action.predict(afford.features.traversability(full_image))))
        result["actions"][name] = {
            "cells": len(cells),
            "cell_fraction": len(cells) / result["full"]["cells"],
            "scan_s": scan_s,
            "features_s": features_s,
            "scanning_saved": 1.0 - scan_s / full_scan if full_scan > 0 else 0.0,
            "feature_processing_saved": 1.0 - features_s / full_features if full_features > 0 else 0.0,
            "same_prediction_as_full_scan": agree / max(1, len(scenes)),
        }
    return result


def run_traversability(
    out: str | Path,
    *,
    episodes: int = 3000,
    seed: int = 0,
    workers: int | None = None,
    config: ProtocolConfig = ProtocolConfig(),
    economy_scenes: int = 10,
    sensitivity_episodes: int = 300,
    progress: bool = True,
    layout: str = "balanced",
) -> dict[str, Any]:
    """Runs the experiment and writes its files into ``out``.

    Parameters
    ----------
    out : str or pathlib.Path
        Output directory; its ``dataset/`` is collected, or reused and completed.
    episodes : int, default 3000
        Episodes, split in thirds by id (relief, tuning, test).
    seed : int, default 0
        Root seed of the episodes.
    workers : int, optional
        Collection worker processes (default: one per core).
    config : ProtocolConfig, optional
        The learning protocol (:mod:`afford.learn.protocol`).
    economy_scenes : int, default 10
        Test scenes timed for the perceptual economy.
    sensitivity_episodes : int, default 300
        Test episodes re-run with nudged objects for the label sensitivity.
    progress : bool, default True
        Show progress bars.
    layout : str, default "balanced"
        Where the episodes put their objects, one of :data:`afford.collect.LAYOUTS`.

    Returns
    -------
    dict
        The report written to ``report.json``: per action accuracy, baselines, selected
        features and where they are, the error analysis, the perceptual economy, timings.

    Raises
    ------
    afford.InvalidParameterError
        ``episodes`` below 6, a bad seed, worker count or layout.
    afford.DatasetError
        ``out/dataset`` holds a dataset of another config.
    """
    from afford.collect import TraversabilityCollectConfig, collect_traversability
    from afford.sim import ACTIONS, TraversabilityWorld
    from afford.viz import save_range_image_png, save_relevance_grids_png

    t0 = time.perf_counter()
    root = Path(out)
    collect_config = TraversabilityCollectConfig.for_layout(layout, episodes=episodes, seed=seed)
    # Refuse what cannot run before collecting anything: the config and the split's minimum size.
    collect_config.validate()
    split_episodes(np.arange(episodes))
    _fs.ensure_directory(root)
    collect_traversability(root / "dataset", collect_config, workers=workers, progress=progress)
    dataset = afford.data.open(root / "dataset")
    keep = np.flatnonzero(dataset.episode_ids < episodes)
    features = dataset.features[keep]
    labels = dataset.labels[keep]
    episode_ids = dataset.episode_ids[keep]
    t_collect = time.perf_counter() - t0

    splits = split_episodes(episode_ids)
    timings: dict[str, float] = {"relief": 0.0, "svm": 0.0}
    model = fit_traversability(features, labels, splits, ACTIONS, config, progress=progress, timings=timings)
    model.meta.update({"seed": seed, "episodes": episodes, "episode_ranges": splits.episode_ranges(episode_ids)})
    model.save(root / "model")

    n_features = int(features.shape[1])
    actions: dict[str, Any] = {}
    grids = {}
    for a, name in enumerate(ACTIONS):
        m = model[name]
        y = labels[:, a]
        entry: dict[str, Any] = dict(_evaluate(m, features[splits.test], y[splits.test], y[splits.train]))
        entry.update(
            {
                "n_selected": int(m.selected.size),
                "selected_fraction": m.selected.size / n_features,
                "n_cells": len(m.cells),
                "threshold": m.threshold,
                "group_fractions": group_fractions(m.selected),
                "relevant_intervals": relevant_intervals(m.selected),
                "tuning_curve": m.tuning,
                "constant_model": m.constant,
            }
        )
        actions[name] = entry
        grids[name] = relevance_grid(m.selected)

    t_econ = time.perf_counter()
    # The test episodes' scenes as collected (whatever the layout).
    test_rows = keep[splits.test]
    scene_json = dataset.metadata.take(test_rows[: max(economy_scenes, 1)]).column("scene_json").to_pylist()
    scenes = [afford.Scene.from_json(t) for t in scene_json[:economy_scenes]]
    economy = perceptual_economy(model, scenes)
    t_econ = time.perf_counter() - t_econ

    t_errors = time.perf_counter()
    n_sensitivity = min(sensitivity_episodes, test_rows.size)
    errors = {
        "by_contact": errors_by_contact(dataset, test_rows, model, features[splits.test], labels[splits.test]),
        "kernel_svm_accuracy": kernel_svm_accuracy(model, features, labels, splits, ACTIONS),
        "label_sensitivity": label_sensitivity(
            [afford.Scene.from_json(t) for t in dataset.metadata.take(test_rows[:n_sensitivity]).column("scene_json").to_pylist()],
            labels[splits.test][:n_sensitivity],
            episode_ids[splits.test][:n_sensitivity].tolist(),
            seed=seed,
        ),
    }
    t_errors = time.perf_counter() - t_errors

    first_test = int(episode_ids[splits.test][0])
    world = TraversabilityWorld(afford.Scene.from_json(scene_json[0]).objects, seed=seed)
    save_range_image_png(world.scan(), root / "range_image.png", title=f"range image, episode {first_test} (seed {seed})")
    save_relevance_grids_png(grids, root / "relevant_grids.png")
    _fs.atomic_write_with(root / "relevant_grids.npy", lambda f: np.save(f, np.stack([grids[a] for a in ACTIONS]), allow_pickle=False))

    t_total = time.perf_counter() - t0
    report: dict[str, Any] = {
        "experiment": "traversability",
        "layout": layout,
        "n_features": n_features,
        "episodes": {"relief": int(splits.relief.size), "tuning": int(splits.tuning.size), "test": int(splits.test.size)},
        "episode_ranges": splits.episode_ranges(episode_ids),
        "actions": actions,
        "perceptual_economy": economy,
        "error_analysis": errors,
        "timings_s": {
            "collect": t_collect,
            "relief": timings["relief"],
            "svm": timings["svm"],
            "economy": t_econ,
            "error_analysis": t_errors,
            "total": t_total,
        },
        "config": {"protocol": config.to_dict(), "dataset": collect_config.to_toml(), "svm": "StandardScaler + sklearn.svm.SVC(kernel='linear', C=1)"},
        "seed": seed,
        "paper": PAPER,
        "targets": TARGETS,
        "versions": versions(),
        "files": ["report.json", "report.md", "relevant_grids.png", "range_image.png", "relevant_grids.npy", "model/", "dataset/"],
    }
    write_json(root / "report.json", report)
    _fs.atomic_write_text(root / "report.md", render_markdown(report))
    return report


def render_markdown(report: dict[str, Any]) -> str:
    """The report as Markdown: the table beside the paper's numbers, and notes on missed targets.

    Parameters
    ----------
    report : dict
        What :func:`run_traversability` returns.

    Returns
    -------
    str
        The Markdown of ``report.md``.
    """
    actions = report["actions"]
    e = report["episodes"]
    lines = [
        "# Seed 000, section 5.1: learning to predict traversability",
        "",
        f"{e['relief'] + e['tuning'] + e['test']} episodes (seed {report['seed']}, layout `{report.get('layout', 'balanced')}`: object "
        f"centres {report['config']['dataset']['episode']['min_distance_m']:.1f}-{report['config']['dataset']['episode']['max_distance_m']:.1f} m "
        f"ahead): {e['relief']} for ReliefF, "
        f"{e['tuning']} to choose the threshold, both to train the final linear SVM (C = 1), {e['test']} held out for the "
        "accuracy below (never used for selection or tuning). Labels come from the physics simulation only.",
        "",
        "| action | accuracy | balanced acc. | majority baseline | positive rate | features | % of 35,100 | cells | paper accuracy | paper features |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, a in actions.items():
        lines.append(
            f"| {name} | {pct(a['accuracy'])} | {a['balanced_accuracy']:.3f} | {pct(a['majority_baseline'])} | {pct(a['positive_rate'])} "
            f"| {a['n_selected']} | {100 * a['selected_fraction']:.2f} % | {a['n_cells']} | 93.0-95.1 % | 100-400 (<= 1.1 %) |"
        )
    lines += ["", "## Relevant features", "", "| action | distance | phi | theta | phi intervals (deg) | theta intervals (deg) |", "|---|---|---|---|---|---|"]
    for name, a in actions.items():
        g = a["group_fractions"]
        iv = a["relevant_intervals"]
        fmt = lambda ivs: ", ".join(f"[{lo:.0f}, {hi:.0f}]" for lo, hi in ivs) or "-"  # noqa: E731
        lines.append(f"| {name} | {pct(g['distance'])} | {pct(g['phi'])} | {pct(g['theta'])} | {fmt(iv['phi_deg'])} | {fmt(iv['theta_deg'])} |")
    lines += [
        "",
        "Paper, forward: 12 % distance, 66 % phi, 22 % theta; phi in [80, 180] deg and theta in [-20, 20] deg. Its angle "
        "convention is not stated; in afford's, phi is the latitude in [-90, 90] (0: vertical surface, 90: flat ground) and "
        "theta the longitude (+-180: a surface facing the robot). Reading the paper's phi as afford's + 90 and its theta as "
        "afford's - 180, its intervals are afford's phi [-10, 90] and theta [160, 180] | [-180, -160].",
        "",
        "Figure 4: `relevant_grids.png` (darker cells hold more relevant features); Figure 1 right: `range_image.png`.",
        "",
        "## Perceptual economy (section 6)",
        "",
    ]
    econ = report["perceptual_economy"]
    lines += [
        f"Wall time over {econ['scenes']} test scenes (median of {econ['repeats']} calls each): scanning all 900 cells "
        f"{econ['full']['scan_s'] * 1e3:.1f} ms, features of all cells {econ['full']['features_s'] * 1e3:.1f} ms.",
        "",
        "| action | cells | scan ms | scanning saved | features ms | feature processing saved | same prediction as full scan |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, a in econ["actions"].items():
        lines.append(
            f"| {name} | {a['cells']} | {a['scan_s'] * 1e3:.1f} | {pct(a['scanning_saved'])} | {a['features_s'] * 1e3:.1f} "
            f"| {pct(a['feature_processing_saved'])} | {pct(a['same_prediction_as_full_scan'])} |"
        )
    lines += ["", "Paper: 76.6 % less scanning, 81 % less feature processing.", ""]
    t = report["timings_s"]
    lines += [
        "## Timings",
        "",
        f"collect {t['collect']:.1f} s (0 if the dataset was reused), ReliefF {t['relief']:.1f} s, SVMs {t['svm']:.1f} s, "
        f"economy {t['economy']:.1f} s, error analysis {t.get('error_analysis', 0.0):.1f} s, total {t['total']:.1f} s.",
        "",
        "## Targets",
        "",
    ]
    notes = []
    for name, a in actions.items():
        if a["accuracy"] < TARGETS["accuracy"]:
            notes.append(f"- {name}: accuracy {pct(a['accuracy'])} is below the 95 % target.")
        if a["selected_fraction"] > TARGETS["max_selected_fraction"]:
            notes.append(f"- {name}: {100 * a['selected_fraction']:.2f} % of the features selected, above the 1.1 % target.")
        if a["balanced_accuracy"] < TARGETS["balanced_accuracy"]:
            notes.append(f"- {name}: balanced accuracy {a['balanced_accuracy']:.3f} is below the 0.93 target.")
    if t["total"] > TARGETS["total_s"]:
        notes.append(f"- end to end {t['total']:.0f} s, above the 180 s target.")
    if e["test"] < 1000:
        notes.append(f"- only {e['test']} test episodes (the paper: 1,000); a small run's numbers are noisy.")
    lines += notes or ["All targets met (accuracy >= 95 %, <= 1.1 % of the features, balanced accuracy >= 0.93, <= 180 s)."]
    lines += [""]
    if "error_analysis" in report:
        lines += _render_error_analysis(report)
    return "\n".join(lines)


_GROUP_TITLES = {"none": "nothing", "box": "box", "sphere": "sphere", "upright_cylinder": "upright cyl.",
                 "lying_cylinder": "lying cyl.", "several_kinds": "several kinds"}


def _render_error_analysis(report: dict[str, Any]) -> list[str]:
    errors = report["error_analysis"]
    by_contact = errors["by_contact"]
    sens = errors["label_sensitivity"]
    kernel = errors["kernel_svm_accuracy"]
    actions = report["actions"]
    lines = [
        "## Where the errors are",
        "",
        "All on the test episodes. Columns per kind: test error rate among the episodes in which the action touched "
        "an object of that kind (episodes in brackets); kinds only group the results.",
        "",
        "| action | errors | near threshold | " + " | ".join(_GROUP_TITLES[g] for g in CONTACT_GROUPS) + " |",
        "|---|---|---|" + "---|" * len(CONTACT_GROUPS),
    ]
    for name, e in by_contact["actions"].items():
        cells = []
        for g in CONTACT_GROUPS:
            c = e["by_contact"][g]
            cells.append(f"{pct(c['errors'] / c['episodes'])} ({c['episodes']})" if c["episodes"] else "-")
        near = e["near_threshold"]
        lines.append(f"| {name} | {e['errors']} | {near['errors']} of {near['episodes']} | " + " | ".join(cells) + " |")
    band = by_contact["near_threshold_band"]
    lines += [
        "",
        f"Near threshold: the displacement fraction is within {band:.1f} of the success fraction "
        f"({by_contact['success_fraction']:.1f}); such outcomes turn on how hard a pushed object resists.",
        "",
        "| action | linear SVM (the protocol) | RBF SVM, same features | outcomes changed by a nudge |",
        "|---|---|---|---|",
    ]
    for name, a in actions.items():
        k = kernel.get(name)
        lines.append(f"| {name} | {pct(a['accuracy'])} | {pct(k) if k is not None else '-'} | {pct(sens['flip_rate'][name])} |")
    flips = list(sens["flip_rate"].values())
    linear = [a["accuracy"] for a in actions.values()]
    rbf = [k for k in kernel.values() if k is not None]
    lines += [
        "",
        f"Nudge: {sens['episodes']} test scenes again with every object moved by N(0, {100 * sens['position_sd_m']:.0f} cm) "
        f"in x and y and turned by N(0, {sens['yaw_sd_deg']:.0f} deg) ({sens['skipped_overlapping']} skipped: every nudge "
        f"drawn made objects overlap). The share of outcomes that change, {pct(min(flips))}-{pct(max(flips))}, measures how "
        "sharply the physics turns on the poses: a perfect learner that knew every pose that well would err on about half "
        "to all of that share (half where outcomes near a boundary are a coin toss), so the physics alone leaves room for "
        f"at least {pct(1 - max(flips))}-{pct(1 - min(flips))} accuracy.",
        "",
    ]
    if rbf:
        # Of the gap between the linear SVM and the nudge's limit, how much a kernel closes.
        gap = (1 - float(np.mean(flips))) - float(np.mean(linear))
        closed = float(np.mean(rbf)) - float(np.mean(linear))
        verdict = (
            "mostly what the selected per-cell distance and normal-histogram features keep of a scene, and only partly the linear model"
            if closed < 0.5 * gap
            else "mostly the linear model: a kernel on the same features closes most of it"
        )
        lines += [
            f"The linear SVM reaches {pct(min(linear))}-{pct(max(linear))}; an RBF SVM on the same selected features and "
            f"training rows reaches {pct(min(rbf))}-{pct(max(rbf))} (the paper found no gain from other kernels). "
            f"Of the {100 * gap:.1f} points between the linear SVM's mean and the nudge's limit, the kernel closes "
            f"{100 * closed:.1f}: the shortfall is {verdict}.",
            "",
        ]
    return lines


def run_traversability_layouts(out: str | Path, **kwargs: Any) -> dict[str, Any]:
    """:func:`run_traversability` for both layouts, into ``out/balanced`` and ``out/paper``, and
    ``out/report.md`` / ``out/layouts.json`` with the two side by side.

    Parameters
    ----------
    out : str or pathlib.Path
        Output directory.
    **kwargs
        Passed to :func:`run_traversability` (not ``layout``).

    Returns
    -------
    dict
        ``{"reports": {layout: report}, "seconds": wall time}``.
    """
    from afford.collect import LAYOUTS

    if "layout" in kwargs:
        raise afford.InvalidParameterError(f"invalid layout = {kwargs['layout']!r}: run_traversability_layouts runs both")
    t0 = time.perf_counter()
    root = Path(out)
    reports = {layout: run_traversability(root / layout, layout=layout, **kwargs) for layout in LAYOUTS}
    summary = {
        layout: {
            "max_distance_m": LAYOUTS[layout]["max_distance_m"],
            **{name: {k: a[k] for k in ("accuracy", "balanced_accuracy", "positive_rate", "majority_baseline", "n_selected")}
               for name, a in r["actions"].items()},
        }
        for layout, r in reports.items()
    }
    both = {"reports": reports, "seconds": time.perf_counter() - t0}
    write_json(root / "layouts.json", {"layouts": summary, "seconds": both["seconds"], "versions": versions()})
    _fs.atomic_write_text(root / "report.md", render_layouts_markdown(reports))
    return both


def render_layouts_markdown(reports: dict[str, dict[str, Any]]) -> str:
    """The two layouts' results side by side (``report.md`` of :func:`run_traversability_layouts`).

    Parameters
    ----------
    reports : dict
        Layout name -> what :func:`run_traversability` returned for it.

    Returns
    -------
    str
        Markdown.
    """
    from afford.collect import LAYOUTS

    lines = [
        "# Seed 000, section 5.1: both episode layouts side by side",
        "",
        "Same robot, actions, objects (10 per episode, kinds uniform), protocol and seed; only the object centres differ: "
        + "; ".join(f"`{k}` {v['min_distance_m']:.1f}-{v['max_distance_m']:.1f} m ahead" for k, v in LAYOUTS.items())
        + ". The paper (93.0-95.1 % accuracy) states no base rates. A layout whose actions mostly succeed makes accuracy "
        "close to its majority baseline; balanced accuracy says what the classifier adds.",
        "",
        "| action | " + " | ".join(f"{k}: accuracy | balanced acc. | positive rate | majority baseline" for k in reports) + " |",
        "|---|" + "---|---|---|---|" * len(reports),
    ]
    names = list(next(iter(reports.values()))["actions"])
    for name in names:
        cells = []
        for r in reports.values():
            a = r["actions"][name]
            cells.append(f"{pct(a['accuracy'])} | {a['balanced_accuracy']:.3f} | {pct(a['positive_rate'])} | {pct(a['majority_baseline'])}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "Targets: `paper` accuracy >= 93 % on every action (the paper: 93.0-95.1 %); `balanced` not below 83.1-86.8 %.", ""]
    for layout, r in reports.items():
        accs = [a["accuracy"] for a in r["actions"].values()]
        lines.append(f"- `{layout}`: accuracy {pct(min(accs))}-{pct(max(accs))}; each run's full report in `{layout}/report.md`.")
    lines.append("")
    return "\n".join(lines)


def main_summary(report: dict[str, Any]) -> str:
    """One line per action for the terminal.

    Parameters
    ----------
    report : dict
        What :func:`run_traversability` returns.

    Returns
    -------
    str
        Accuracy, balanced accuracy and feature count per action, then the total time.
    """
    rows = [f"{name}: accuracy {a['accuracy']:.3f}, balanced {a['balanced_accuracy']:.3f}, {a['n_selected']} features"
            for name, a in report["actions"].items()]
    return "\n".join(rows + [f"total {report['timings_s']['total']:.1f} s"])


if __name__ == "__main__":  # pragma: no cover
    print(json.dumps(run_traversability("results/traversability")["timings_s"]))


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
