"""Fig. 4 of seed 003 (Kim et al.): the off-line ROC of classifiers trained on the robot's own
experience labels, scored on held-out seeds' patches.

Labels everywhere come from experience; the camera's truth classes (``afford.camera.PIXEL_CLASSES``)
only give an extra ROC "against truth", the label-agreement figures and the paper's manual
label-noise filter (:func:`filter_label_noise`), never a training label.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from afford.camera import PIXEL_CLASSES
from afford.learn import OnlineTraversability
from afford.learn.online import N_FEATURES
from afford.online.navigation import NavigationResult

__all__ = [
    "KNOWN_TRUTH",
    "TRAVERSABLE_TRUTH",
    "filter_label_noise",
    "label_agreement",
    "roc_evaluation",
    "roc_report",
    "split_seeds",
    "stack_experience",
    "truth_traversable",
]

TRAVERSABLE_TRUTH: tuple[int, ...] = (PIXEL_CLASSES.index("ground"), PIXEL_CLASSES.index("tall_grass"))
"""Camera truth classes that are traversable (ground, tall grass). Evaluation only."""
KNOWN_TRUTH: tuple[int, ...] = tuple(PIXEL_CLASSES.index(c) for c in ("ground", "tall_grass", "dense_grass", "log", "tree"))
"""Camera truth classes with a traversability (not sky; -1 is an untagged patch). Evaluation only."""


def truth_traversable(truth: NDArray[np.int64]) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """``(known, traversable)`` of patch truth tags: ``known`` for ground, grass, log and tree
    (not sky, not untagged), ``traversable`` for ground and tall grass. Evaluation only.

    Parameters
    ----------
    truth : ndarray of int
        Per-patch camera truth class (:data:`afford.camera.PIXEL_CLASSES` codes, -1 untagged).

    Returns
    -------
    known, traversable : ndarray of bool
        Both of the shape of ``truth``.
    """
    t = np.asarray(truth)
    return np.isin(t, KNOWN_TRUTH), np.isin(t, TRAVERSABLE_TRUTH)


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

    Random subsets, not prefixes of the experience stream: a prefix of one run holds only
    traversable labels (the robot meets obstacles later), so its ROC says nothing about the
    amount of data. Within a subset the rows keep their experienced order.

    Parameters
    ----------
    train : (ndarray of float32 (n, 13), ndarray of bool (n,))
        Training patches and their experience labels (True: traversable).
    test : (ndarray of float32 (m, 13), ndarray of bool (m,), ndarray of int (m,))
        Test patches, their experience labels and their truth tags
        (:data:`afford.camera.PIXEL_CLASSES` codes, -1 untagged).
    fractions : sequence of float
        Shares of the training pool, in increasing order; the last gives the headline.
    classifier : callable
        Makes a fresh classifier with ``partial_fit`` and ``decision_function``.
    seed : int
        Seed of the permutation that draws the subsets.

    Returns
    -------
    dict
        ``tpr_at_fpr_0.10`` and ``auc`` of the largest amount against experience (``None``
        when the test labels hold one class only), ``curves`` and ``curves_truth`` (per amount:
        ``n_train``, ``fraction``, ``auc``, ``tpr_at_fpr_0.10``, ``fpr`` / ``tpr`` on 101
        false-positive rates), ``n_train``, ``n_test``, ``test_traversable_fraction`` and
        ``clusters`` (per amount: the trained model's cluster counts and radius).
    """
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


def split_seeds(seeds: Sequence[int], test_fraction: float) -> tuple[list[int], list[int]]:
    if len(seeds) < 2:
        return list(seeds), []
    n_test = min(len(seeds) - 1, max(1, int(round(test_fraction * len(seeds)))))
    return list(seeds[:-n_test]), list(seeds[-n_test:])


def stack_experience(results: Sequence[NavigationResult]) -> tuple[NDArray[np.float32], NDArray[np.bool_], NDArray[np.int64]]:
    if not results:
        return np.zeros((0, N_FEATURES), np.float32), np.zeros(0, bool), np.zeros(0, np.int64)
    return (
        np.concatenate([r.labelled_features for r in results]),
        np.concatenate([r.labelled_traversable for r in results]),
        np.concatenate([r.labelled_truth for r in results]),
    )


def label_agreement(y: NDArray[np.bool_], truth: NDArray[np.int64]) -> dict[str, Any]:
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
        return stack_experience([r for seed in seeds for sc in only for r in experience.get((seed, sc), [])])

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


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
