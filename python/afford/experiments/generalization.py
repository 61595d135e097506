"""``afford reproduce generalization``: seed 000, section 5.3 and Table 1 (novel objects).

One object in front of the robot, the forward action only. For each kind (box, sphere, upright
cylinder, lying cylinder) ``per_kind`` episodes are simulated: the object's kind, size and
heading come from the section-5.1 generator; it is then put in the robot's path (its near side
0.05-0.45 m ahead of the robot's front, well within the 0.62 m the robot must cover to
succeed; lateral offset within +-0.12 m), since the paper's Table 1 has every box and upright
cylinder non-traversable, i.e. in the way. The label is what the physics does.

The episodes of each kind are split in half once: the first half may be used for training, the
second half only for testing, so no episode is ever in both. For each of the 16 subsets of
the kinds (itertools order: the empty set, the four singles, the six pairs, the four triples,
all four) the protocol of :mod:`afford.learn.protocol` runs on the union of the training halves
of the subset's kinds (relief / tuning split in halves by episode, final SVM on both), and the
model is tested on the test half of every kind.

The empty set (case 1): nothing was learned, so no action is known to be afforded and
everything is predicted non-traversable, as in the paper. A training set of one class only
(e.g. boxes only) gives a model that predicts that class.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import afford
from afford import _fs
from afford.bench import versions
from afford.experiments._common import write_json
from afford.learn.protocol import ProtocolConfig, Splits, fit_action

__all__ = ["PAPER_TABLE1", "front_episodes", "run_generalization"]

KINDS: tuple[str, ...] = ("box", "sphere", "upright_cylinder", "lying_cylinder")

PAPER_TABLE1: list[dict[str, Any]] = [
    {"training_kinds": list(kinds), "accuracy": dict(zip(KINDS, acc))}
    for kinds, acc in [
        ((), (1.0, 0.0, 1.0, 0.534)),
        (("box",), (1.0, 0.0, 1.0, 0.534)),
        (("sphere",), (0.0, 1.0, 0.0, 0.466)),
        (("upright_cylinder",), (1.0, 0.0, 1.0, 0.533)),
        (("lying_cylinder",), (1.0, 0.838, 1.0, 0.947)),
        (("box", "sphere"), (1.0, 1.0, 1.0, 0.864)),
        (("box", "upright_cylinder"), (1.0, 0.0, 1.0, 0.534)),
        (("box", "lying_cylinder"), (1.0, 0.838, 1.0, 0.956)),
        (("sphere", "upright_cylinder"), (0.992, 1.0, 1.0, 0.859)),
        (("sphere", "lying_cylinder"), (1.0, 1.0, 1.0, 0.938)),
        (("upright_cylinder", "lying_cylinder"), (1.0, 0.838, 1.0, 0.947)),
        (("box", "sphere", "upright_cylinder"), (1.0, 1.0, 1.0, 0.864)),
        (("box", "sphere", "lying_cylinder"), (1.0, 1.0, 1.0, 0.956)),
        (("box", "upright_cylinder", "lying_cylinder"), (1.0, 0.834, 1.0, 0.956)),
        (("sphere", "upright_cylinder", "lying_cylinder"), (1.0, 1.0, 1.0, 0.947)),
        (("box", "sphere", "upright_cylinder", "lying_cylinder"), (1.0, 1.0, 1.0, 0.947)),
    ]
]
"""Table 1 of the paper, read from the text extraction of the PDF (rows in case order; the row
labels are garbled there and were restored from the text of section 5.3)."""


ROBOT_FRONT_M = 0.225
"""The robot's front face, ahead of its centre (it is 0.45 m long)."""


def _extent_x(obj: afford.SceneObject) -> float:
    """How far the object reaches toward the robot from its centre (along x)."""
    if isinstance(obj, afford.Sphere):
        return obj.radius
    c, s = abs(math.cos(obj.yaw)), abs(math.sin(obj.yaw))
    if isinstance(obj, afford.Box):
        return c * obj.size[0] / 2 + s * obj.size[1] / 2
    if obj.lying:  # type: ignore[union-attr]
        return c * obj.length / 2 + s * obj.radius  # type: ignore[union-attr]
    return obj.radius  # type: ignore[union-attr]


def object_height_m(obj: afford.SceneObject) -> float:
    """How tall the object stands on the ground.

    Parameters
    ----------
    obj : afford.Box, afford.Sphere or afford.Cylinder
        The object, resting on the ground.

    Returns
    -------
    float
        Its top's height (m): a sphere's or a lying cylinder's diameter, a box's z size, an
        upright cylinder's length.
    """
    if isinstance(obj, afford.Sphere):
        return 2 * obj.radius
    if isinstance(obj, afford.Box):
        return float(obj.size[2])
    return 2 * obj.radius if obj.lying else obj.length  # type: ignore[union-attr]


def front_episodes(
    kind: str, n: int, seed: int, *, progress: bool = False
) -> tuple[NDArray[np.float32], NDArray[np.bool_], NDArray[np.float64]]:
    """Features, forward outcomes and object heights of ``n`` single-object episodes of
    ``kind`` in the robot's path.

    Parameters
    ----------
    kind : str
        One of :data:`afford.sim.OBJECT_KINDS`.
    n : int
        Episodes to simulate.
    seed : int
        Root seed; episode ``i`` is drawn from ``(seed, kind, i)``.
    progress : bool, default False
        Show a progress bar.

    Returns
    -------
    (numpy.ndarray of float32, numpy.ndarray of bool, numpy.ndarray of float64)
        Features, shape (n, 35100); forward's outcome, shape (n,); object heights (m), shape (n,).
    """
    from tqdm import tqdm

    from afford.sim import TraversabilityWorld

    rng = np.random.default_rng([seed, 5_3, KINDS.index(kind)])
    features = np.empty((n, afford.features.N_FEATURES), dtype=np.float32)
    labels = np.empty(n, dtype=bool)
    heights = np.empty(n, dtype=np.float64)
    for i in tqdm(range(n), desc=f"episodes {kind}", unit="episode", disable=not progress):
        template = TraversabilityWorld.random(seed, n_objects=1, kinds=[kind], episode_id=i).objects[0]
        gap = float(rng.uniform(0.05, 0.45))
        x = ROBOT_FRONT_M + gap + _extent_x(template)
        y = float(rng.uniform(-0.12, 0.12))
        world = TraversabilityWorld([dataclasses.replace(template, x=x, y=y)], seed=seed)  # type: ignore[type-var]
        features[i] = afford.features.traversability(world.scan())
        labels[i] = world.try_action("forward").success
        heights[i] = object_height_m(template)
    return features, labels, heights


def errors_by_height(wrong: NDArray[np.bool_], heights: NDArray[np.float64]) -> list[dict[str, Any]]:
    """Error rate in each third of the objects by height (the thirds of this test set).

    Parameters
    ----------
    wrong : numpy.ndarray of bool, shape (n,)
        Whether each test episode was misclassified.
    heights : numpy.ndarray of float64, shape (n,)
        Each test episode's object height (m).

    Returns
    -------
    list of dict
        Per non-empty third, lowest first: ``{"height_m": [min, max], "episodes", "error"}``.
    """
    edges = np.quantile(heights, [1 / 3, 2 / 3])
    third = np.digitize(heights, edges)
    out = []
    for t in range(3):
        rows = third == t
        if rows.any():
            out.append({"height_m": [float(heights[rows].min()), float(heights[rows].max())], "episodes": int(rows.sum()),
                        "error": float(np.mean(wrong[rows]))})
    return out


def run_generalization(
    out: str | Path,
    *,
    per_kind: int = 400,
    seed: int = 0,
    config: ProtocolConfig = ProtocolConfig(),
    progress: bool = True,
) -> dict[str, Any]:
    """Runs the 16 cases; writes ``out/report.json`` and ``out/report.md``.

    Parameters
    ----------
    out : str or pathlib.Path
        Output directory, created if missing.
    per_kind : int, default 400
        Episodes per object kind, half for training and half for testing.
    seed : int, default 0
        Root seed of the episodes.
    config : ProtocolConfig, optional
        The learning protocol (:mod:`afford.learn.protocol`).
    progress : bool, default True
        Show progress bars.

    Returns
    -------
    dict
        The report written to ``report.json``: per case its training kinds, accuracy per kind
        and errors by height, beside the paper's Table 1.
    """
    from tqdm import tqdm

    t0 = time.perf_counter()
    root = Path(out)
    _fs.ensure_directory(root)
    data = {kind: front_episodes(kind, per_kind, seed, progress=progress) for kind in KINDS}
    t_collect = time.perf_counter() - t0
    half = per_kind // 2
    subsets = [c for size in range(len(KINDS) + 1) for c in itertools.combinations(KINDS, size)]
    cases = []
    timings: dict[str, float] = {"relief": 0.0, "svm": 0.0}
    for number, subset in enumerate(tqdm(subsets, desc="cases", unit="case", disable=not progress), start=1):
        case: dict[str, Any] = {"case": number, "training_kinds": list(subset)}
        if not subset:
            model = None
            case["model"] = "none (nothing learned): everything predicted non-traversable"
        else:
            # Interleave the kinds so that the relief and tuning halves hold every training kind.
            xs = [data[k][0][:half] for k in subset]
            ys = [data[k][1][:half] for k in subset]
            x = np.stack([row for rows in zip(*xs) for row in rows])
            y = np.concatenate([np.stack(col) for col in zip(*ys)])
            n = y.size
            splits = Splits(relief=np.arange(0, n // 2), tuning=np.arange(n // 2, n), test=np.zeros(0, dtype=np.intp))
            model, _ = fit_action("forward", x, y, splits, config, timings=timings)
            case["n_train"] = int(n)
            case["train_positive_rate"] = float(np.mean(y))
            case["n_selected"] = int(model.selected.size)
            case["model"] = f"constant {model.constant}" if model.constant is not None else "ReliefF + linear SVM"
        accuracy = {}
        by_height = {}
        for kind in KINDS:
            x_test, y_test = data[kind][0][half:], data[kind][1][half:]
            predicted = np.zeros(y_test.size, dtype=bool) if model is None else model.predict(x_test)
            accuracy[kind] = float(np.mean(predicted == y_test))
            by_height[kind] = errors_by_height(predicted != y_test, data[kind][2][half:])
        case["accuracy"] = accuracy
        # The one label a model without a decision predicts (None for a learned SVM).
        case["constant_prediction"] = False if model is None else model.constant
        case["errors_by_height"] = by_height
        cases.append(case)
    report: dict[str, Any] = {
        "experiment": "generalization",
        "episodes_per_kind": per_kind,
        "train_per_kind": half,
        "test_per_kind": per_kind - half,
        "test_positive_rate": {k: float(np.mean(data[k][1][half:])) for k in KINDS},
        "height_range_m": {k: [float(data[k][2].min()), float(data[k][2].max())] for k in KINDS},
        "cases": cases,
        "paper": PAPER_TABLE1,
        "timings_s": {"collect": t_collect, "relief": timings["relief"], "svm": timings["svm"], "total": time.perf_counter() - t0},
        "config": {"protocol": config.to_dict(), "placement": "in the path: near side 0.05-0.45 m ahead of the robot's front, |y| <= 0.12 m"},
        "seed": seed,
        "versions": versions(),
    }
    write_json(root / "report.json", report)
    _fs.atomic_write_text(root / "report.md", render_markdown(report))
    return report


def _short(kind: str) -> str:
    return {"box": "box", "sphere": "sphere", "upright_cylinder": "upright cyl.", "lying_cylinder": "lying cyl."}[kind]


def _why(case: dict[str, Any], paper: dict[str, Any], kind: str, report: dict[str, Any]) -> str:
    """The measured reason a case's accuracy on ``kind`` differs from the paper's."""
    constant = case.get("constant_prediction")
    if constant is not None:
        share = report["test_positive_rate"][kind] if constant else 1 - report["test_positive_rate"][kind]
        outcome = "traversable" if constant else "non-traversable"
        return (
            f"A model that predicts {outcome} everywhere scores the share of {outcome} test episodes, {100 * share:.1f} % "
            f"here; by the same token the paper's {_short(kind)} were {outcome} in {100 * paper['accuracy'][kind]:.1f} % "
            "of its test episodes, a property of its physics, not of the learner."
        )
    thirds = case.get("errors_by_height", {}).get(kind, [])
    seen = "was in" if kind in case["training_kinds"] else "was not in"
    by_height = ", ".join(f"{100 * t['error']:.0f} % at {t['height_m'][0]:.2f}-{t['height_m'][1]:.2f} m" for t in thirds)
    text = f"The {_short(kind)} {seen} the training set. Errors by the object's height: {by_height}"
    errors = [t["error"] for t in thirds]
    if errors and max(errors) - min(errors) > 0.2:
        ranges = "; ".join(
            f"{_short(k)} {report['height_range_m'][k][0]:.2f}-{report['height_range_m'][k][1]:.2f} m" for k in case["training_kinds"]
        )
        trend = "grow" if errors[-1] > errors[0] else "fall"
        return text + f": they {trend} with height, so the model took height for a cue (training heights: {ranges})."
    return text + "."


def render_markdown(report: dict[str, Any]) -> str:
    """Table 1 beside the paper's, with notes on where the pattern differs.

    Parameters
    ----------
    report : dict
        What :func:`run_generalization` returns.

    Returns
    -------
    str
        The Markdown of ``report.md``.
    """
    lines = [
        "# Seed 000, section 5.3: generalization to novel objects (Table 1)",
        "",
        f"One object in the robot's path, forward action; {report['episodes_per_kind']} episodes per kind, "
        f"{report['train_per_kind']} for training and {report['test_per_kind']} for testing (disjoint). "
        "Test non-traversable share per kind: "
        + ", ".join(f"{_short(k)} {1 - v:.1%}" for k, v in report["test_positive_rate"].items())
        + ". Each cell: afford's accuracy (the paper's in brackets).",
        "",
        "| case | training kinds | " + " | ".join(_short(k) for k in KINDS) + " |",
        "|---|---|" + "---|" * len(KINDS),
    ]
    for case, paper in zip(report["cases"], report["paper"]):
        kinds = ", ".join(_short(k) for k in case["training_kinds"]) or "(none)"
        cells = [f"{100 * case['accuracy'][k]:.1f} ({100 * paper['accuracy'][k]:.1f})" for k in KINDS]
        lines.append(f"| {case['case']} | {kinds} | " + " | ".join(cells) + " |")
    lines += ["", "## Pattern", ""]
    notes = []
    for case, paper in zip(report["cases"], report["paper"]):
        worst = max(KINDS, key=lambda k: abs(case["accuracy"][k] - paper["accuracy"][k]))
        gap = case["accuracy"][worst] - paper["accuracy"][worst]
        if abs(gap) > 0.15:
            notes.append(
                f"- case {case['case']} ({', '.join(case['training_kinds']) or 'none'}): {_short(worst)} "
                f"{100 * case['accuracy'][worst]:.1f} % vs the paper's {100 * paper['accuracy'][worst]:.1f} %. "
                + _why(case, paper, worst, report)
            )
    lines += ["Cases more than 15 points from the paper on some kind:", ""] + (notes or ["- none."])
    lines += [
        "",
        "Case 1 (empty training set): nothing learned, everything predicted non-traversable, as the paper describes. "
        "Cases whose training set holds one outcome only predict that outcome everywhere (the paper's cases 2, 3, 4, 7). "
        "The paper's table was read from a garbled text extraction; its row order follows the text of section 5.3.",
        "",
        f"Total {report['timings_s']['total']:.1f} s (episodes {report['timings_s']['collect']:.1f} s).",
        "",
    ]
    return "\n".join(lines)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
