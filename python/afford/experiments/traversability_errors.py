"""Why the seed-000 classifiers err: the part of ``afford reproduce traversability``'s report
that explains a missed accuracy target with measurements rather than guesses.

Three measurements, all on the held-out test episodes (the learner never saw them) and none of
them feeding back into the model:

* **Errors by what the action touched.** The dataset stores, per action, the indices of the
  objects the robot touched; their kinds (from the scene, for the breakdown only) group the test
  errors, and the displacement fraction says how many errors sit near the success threshold.
* **A kernel SVM on the same features.** An RBF SVM (C = 1, ``gamma="scale"``) trained on the
  same training rows and the same selected features as the linear one, to tell a limit of the
  linear model from a limit of the features.
* **Label sensitivity.** The test scenes again with every object moved by a few centimetres and
  turned by a few degrees: the fraction of outcomes that change is the error an observer who
  knew every pose to that precision could not avoid.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

import afford
from afford.learn.protocol import Splits, TraversabilityModel

__all__ = ["CONTACT_GROUPS", "errors_by_contact", "kernel_svm_accuracy", "label_sensitivity"]

CONTACT_GROUPS: tuple[str, ...] = ("none", *afford.sim.OBJECT_KINDS, "several_kinds")
"""How an episode is grouped: it touched nothing, objects of one kind, or of several kinds."""

NEAR_THRESHOLD_BAND = 0.1
"""An episode is near the success threshold when its displacement fraction is within this of it."""

NUDGE_ATTEMPTS = 20
"""Draws of a scene's nudge before :func:`label_sensitivity` gives up on the scene."""


def _contact_group(kinds: set[str]) -> str:
    if not kinds:
        return "none"
    return next(iter(kinds)) if len(kinds) == 1 else "several_kinds"


def errors_by_contact(
    dataset: afford.data.TraversabilityDataset,
    rows: NDArray[np.intp],
    model: TraversabilityModel,
    features: NDArray[np.float32],
    labels: NDArray[np.bool_],
) -> dict[str, Any]:
    """Test errors of each action grouped by the kinds of object the action touched, and split
    by whether the displacement fraction was near :data:`afford.sim.SUCCESS_FRACTION`.

    Parameters
    ----------
    dataset : afford.data.TraversabilityDataset
        The dataset the rows come from (its contacts, displacements and scenes).
    rows : numpy.ndarray of intp, shape (n,)
        The test rows, indices into ``dataset``.
    model : TraversabilityModel
        The learned models.
    features : numpy.ndarray of float32, shape (n, 35100)
        Those rows' features (``features[i]`` belongs to ``rows[i]``).
    labels : numpy.ndarray of bool, shape (n, 7)
        Those rows' outcomes, columns in :data:`afford.sim.ACTIONS` order.

    Returns
    -------
    dict
        Per action: errors, and episodes / successes / errors per contact group and near the
        success threshold.
    """
    from afford.scene import Scene
    from afford.sim import ACTIONS, SUCCESS_FRACTION

    meta = dataset.metadata.take(rows)
    scenes = [Scene.from_json(text) for text in meta.column("scene_json").to_pylist()]
    kinds = [[afford.sim.object_kind(o) for o in scene.objects] for scene in scenes]
    free = afford.sim.TraversabilityWorld().try_all_actions()
    out: dict[str, Any] = {}
    for a, name in enumerate(ACTIONS):
        wrong = model[name].predict(features) != labels[:, a]
        contacts = meta.column(f"contacts_{name}").to_pylist()
        groups = {g: {"episodes": 0, "errors": 0, "successes": 0} for g in CONTACT_GROUPS}
        for i, touched in enumerate(contacts):
            g = groups[_contact_group({kinds[i][j] for j in touched})]
            g["episodes"] += 1
            g["errors"] += int(wrong[i])
            g["successes"] += int(labels[i, a])
        fraction = np.asarray(meta.column(f"displacement_m_{name}").to_numpy()) / free[name].expected_displacement_m
        near = np.abs(fraction - SUCCESS_FRACTION) < NEAR_THRESHOLD_BAND
        out[name] = {
            "by_contact": groups,
            "near_threshold": {"episodes": int(near.sum()), "errors": int(wrong[near].sum())},
            "errors": int(wrong.sum()),
        }
    return {
        "actions": out,
        "near_threshold_band": NEAR_THRESHOLD_BAND,
        "success_fraction": SUCCESS_FRACTION,
        "note": "kinds come from the scene and only group the results; the labels are the physics outcomes",
    }


def kernel_svm_accuracy(
    model: TraversabilityModel,
    features: NDArray[np.float32],
    labels: NDArray[np.bool_],
    splits: Splits,
    actions: Sequence[str],
) -> dict[str, float | None]:
    """Test accuracy of an RBF SVM (standardised, C = 1, gamma "scale") on each action's selected
    features, trained on the same rows as the linear SVM.

    Parameters
    ----------
    model : TraversabilityModel
        The learned models (their selected features).
    features : numpy.ndarray of float32, shape (n_rows, 35100)
        Every row's features.
    labels : numpy.ndarray of bool, shape (n_rows, len(actions))
        Every row's outcomes.
    splits : Splits
        The rows the linear SVM trained on and was tested on.
    actions : sequence of str
        The action names, in ``labels``' column order.

    Returns
    -------
    dict of str to float or None
        Test accuracy per action; None where the model is constant.
    """
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    out: dict[str, float | None] = {}
    for a, name in enumerate(actions):
        m = model[name]
        if m.constant is not None:
            out[name] = None
            continue
        # np.ix_ copies only the selected columns, not 2,000 full 35,100-feature rows.
        train = features[np.ix_(splits.train, m.selected)]
        svm = make_pipeline(StandardScaler(), SVC(kernel="rbf", C=1.0)).fit(train, labels[splits.train, a])
        predicted = svm.predict(features[np.ix_(splits.test, m.selected)])
        out[name] = float(np.mean(predicted == labels[splits.test, a]))
    return out


def _nudged(obj: afford.SceneObject, rng: np.random.Generator, position_sd_m: float, yaw_sd_rad: float) -> afford.SceneObject:
    dx, dy = rng.normal(0.0, position_sd_m, size=2)
    changes: dict[str, float] = {"x": obj.x + float(dx), "y": obj.y + float(dy)}
    if hasattr(obj, "yaw"):
        changes["yaw"] = obj.yaw + float(rng.normal(0.0, yaw_sd_rad))  # type: ignore[union-attr]
    return dataclasses.replace(obj, **changes)  # type: ignore[type-var, arg-type]


def label_sensitivity(
    scenes: Sequence[afford.Scene],
    labels: NDArray[np.bool_],
    episode_ids: Sequence[int],
    *,
    seed: int,
    position_sd_m: float = 0.02,
    yaw_sd_rad: float = float(np.radians(3.0)),
) -> dict[str, Any]:
    """Re-runs every action on ``scenes`` with each object moved by N(0, ``position_sd_m``) in x
    and y and turned by N(0, ``yaw_sd_rad``); returns the fraction of outcomes that differ from
    ``labels`` (the unperturbed outcomes), per action. A nudge that makes objects overlap is
    drawn again, up to :data:`NUDGE_ATTEMPTS` times; a scene where all of them do is skipped
    and counted.

    Parameters
    ----------
    scenes : sequence of afford.Scene
        The episodes' scenes.
    labels : numpy.ndarray of bool, shape (len(scenes), 7)
        Their unperturbed outcomes, columns in :data:`afford.sim.ACTIONS` order.
    episode_ids : sequence of int
        Their episode ids (each nudge is drawn from ``(seed, episode id)``).
    seed : int
        Root seed of the nudges.
    position_sd_m : float, default 0.02
        Standard deviation of the x and y shifts (m).
    yaw_sd_rad : float, default 3 deg
        Standard deviation of the turns (rad).

    Returns
    -------
    dict
        ``episodes`` used, ``skipped_overlapping``, the nudge sizes and ``flip_rate`` per action.
    """
    from afford.sim import ACTIONS, TraversabilityWorld

    flips = np.zeros(len(ACTIONS), dtype=np.int64)
    used = skipped = 0
    for scene, row, episode_id in zip(scenes, labels, episode_ids):
        rng = np.random.default_rng([seed, 5_1, int(episode_id)])
        world = None
        for _ in range(NUDGE_ATTEMPTS):
            try:
                world = TraversabilityWorld([_nudged(o, rng, position_sd_m, yaw_sd_rad) for o in scene.objects], seed=seed)
                break
            except afford.SceneError:
                continue
        if world is None:
            skipped += 1
            continue
        outcomes = world.try_all_actions()
        flips += np.array([outcomes[a].success != bool(row[i]) for i, a in enumerate(ACTIONS)])
        used += 1
    return {
        "episodes": used,
        "skipped_overlapping": skipped,
        "position_sd_m": position_sd_m,
        "yaw_sd_deg": float(np.degrees(yaw_sd_rad)),
        "flip_rate": {a: float(flips[i] / max(1, used)) for i, a in enumerate(ACTIONS)},
    }


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
