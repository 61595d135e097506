"""Dataset collection: ``afford collect traversability`` and ``afford collect objects``.

Episodes are simulated in Rust (rayon over episodes, GIL released) a shard at a time and
written through the generic store, :class:`afford.data.store.DatasetWriter` (locking,
verify-before-resume, repair, atomic commits). Every episode is a pure function of (root seed, episode id),
and shard boundaries are fixed by ``shard_size`` alone, so the shards are byte-identical
whatever ``workers`` is, and a run killed at any point resumes where it stopped.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from afford import _core, _validate
from afford.data import store, traversability
from afford.exceptions import InvalidParameterError
from afford.scanner import Scanner
from afford.sim import ACTIONS, OBJECT_KINDS, WHEEL_SPEEDS_M_S

__all__ = [
    "LAYOUTS",
    "ObjectsCollectConfig",
    "TraversabilityCollectConfig",
    "collect_objects",
    "collect_traversability",
    "episode_table",
    "observe_view",
]

SHARD_SIZE = 100
"""Episodes per shard: small enough that a kill loses little, large enough for good Parquet."""

_EPISODE_DEFAULTS: dict[str, Any] = dict(_core.TRAVERSABILITY_EPISODE_DEFAULTS)

PAPER_LAYOUT_MAX_DISTANCE_M = 3.5
"""Farthest object centre of the paper's scatter (m). The paper scatters its 10 objects "in
[-90, +90] degrees of the robot's frontal area ... within a certain distance" and gives neither
the distance nor the base rates; 3.5 m is about the reach of the seven actions' 1.3 m (0.8 m
of travel plus the robot's half-length and an object's) times the balanced layout's 2.0 / 0.75,
so most objects lie beyond anything an action touches, as in a room seen from the middle."""

LAYOUTS: dict[str, dict[str, float]] = {
    "balanced": {"min_distance_m": float(_EPISODE_DEFAULTS["min_distance_m"]), "max_distance_m": float(_EPISODE_DEFAULTS["max_distance_m"])},
    "paper": {"min_distance_m": float(_EPISODE_DEFAULTS["min_distance_m"]), "max_distance_m": PAPER_LAYOUT_MAX_DISTANCE_M},
}
"""Where random episodes put their objects (centre distances in the frontal half-plane).
``balanced`` (the default): 0.5-2.0 m, dense enough that every action succeeds in 30-70 % of
the episodes (forward and the 30-degree turns) so that accuracy is not a base rate;
``paper``: the same 10 objects out to :data:`PAPER_LAYOUT_MAX_DISTANCE_M`, no band on the
rates, everything else equal."""


@dataclass(frozen=True, kw_only=True)
class TraversabilityCollectConfig:
    """What ``afford collect traversability`` collects (CLI flags override these)."""

    episodes: int = 3000
    seed: int = 0
    # Episode defaults come from afford-sim's EpisodeConfig, their one home.
    n_objects: int = int(_EPISODE_DEFAULTS["n_objects"])
    kinds: Sequence[str] = field(default_factory=lambda: list(OBJECT_KINDS))
    min_distance_m: float = float(_EPISODE_DEFAULTS["min_distance_m"])
    max_distance_m: float = float(_EPISODE_DEFAULTS["max_distance_m"])
    shard_size: int = SHARD_SIZE

    @classmethod
    def for_layout(cls, layout: str, **kwargs: Any) -> TraversabilityCollectConfig:
        """The config with the object distances of ``layout`` (one of :data:`LAYOUTS`).

        Raises
        ------
        afford.InvalidParameterError
            An unknown layout.
        """
        if layout not in LAYOUTS:
            raise InvalidParameterError(f"invalid layout = {layout!r}: expected one of {', '.join(LAYOUTS)}")
        distances = LAYOUTS[layout]
        return cls(min_distance_m=distances["min_distance_m"], max_distance_m=distances["max_distance_m"], **kwargs)

    def validate(self) -> None:
        for name in ("episodes", "n_objects", "shard_size"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < (1 if name != "n_objects" else 0):
                raise InvalidParameterError(f"invalid {name} = {value!r}: must be a positive integer")
        if not isinstance(self.seed, (int, np.integer)) or not 0 <= self.seed < 2**64:
            raise InvalidParameterError(f"invalid seed = {self.seed!r}: must be an integer in [0, 2**64)")
        unknown = [k for k in self.kinds if k not in OBJECT_KINDS]
        if unknown or not self.kinds:
            raise InvalidParameterError(f"invalid kinds = {list(self.kinds)!r}: choose from {', '.join(OBJECT_KINDS)}")

    def to_toml(self) -> dict[str, dict[str, Any]]:
        """The resolved config as written to ``config.toml``."""
        return {
            "dataset": {
                "kind": "traversability",
                "format_version": store.FORMAT_VERSION,
                "episodes": int(self.episodes),
                "seed": int(self.seed),
                "shard_size": int(self.shard_size),
            },
            "episode": {
                "n_objects": int(self.n_objects),
                "kinds": list(self.kinds),
                "min_distance_m": float(self.min_distance_m),
                "max_distance_m": float(self.max_distance_m),
            },
            # The collection scans with the default scanner; record its geometry.
            "scanner": Scanner().config,
            # And the actions the labels come from: a dataset of other actions is another config.
            "actions": {a: list(WHEEL_SPEEDS_M_S[a]) for a in ACTIONS},
        }


def episode_table(batch: dict[str, Any], root_seed: int) -> pa.Table:
    """The Arrow table of one batch returned by ``_core.collect_traversability`` (schema:
    :data:`afford.data.traversability.COLUMNS`)."""
    return traversability.episode_table(batch, root_seed, ACTIONS)


def _collect_batch(config: TraversabilityCollectConfig, episode_ids: list[int], threads: int | None) -> dict[str, Any]:
    """Episodes ``episode_ids`` of ``config``, simulated in Rust with the GIL released."""
    return _core.collect_traversability(
        episode_ids,
        root_seed=int(config.seed),
        n_objects=int(config.n_objects),
        kinds=list(config.kinds),
        min_distance_m=float(config.min_distance_m),
        max_distance_m=float(config.max_distance_m),
        threads=threads,
    )


def _collect_shard(args: tuple[TraversabilityCollectConfig, int, int]) -> dict[str, Any]:
    """One shard's episodes on one thread: a Ray task of :func:`collect_traversability`."""
    config, start, stop = args
    return _collect_batch(config, list(range(start, stop)), 1)


def collect_traversability(
    out: str | os.PathLike[str],
    config: TraversabilityCollectConfig = TraversabilityCollectConfig(),
    *,
    workers: int | None = None,
    progress: bool = True,
    note: Callable[[str], object] | None = None,
    backend: str = "local",
    address: str | None = None,
) -> Path:
    """Collects (or completes) the traversability dataset in ``out``.

    Parameters
    ----------
    out : path
        The dataset directory; created if needed. If it already holds shards of the same
        config, they are verified and only the missing or bad ones are (re)collected.
    config : TraversabilityCollectConfig
    workers : int, optional
        Threads to simulate on (default: all cores); with ``backend="ray"`` and no
        ``address``, the CPUs of the local cluster started. The result does not depend on it.
    progress : bool, default True
        Show a tqdm progress bar (in episodes).
    note : callable, optional
        Receives one line per repair (a corrupt, truncated or missing shard regenerated, a
        torn manifest line dropped, temporary files removed); default: print to stdout.
    backend : {"local", "ray"}, default "local"
        ``"ray"`` computes each shard as a single-threaded Ray task (:mod:`afford.backends`);
        this process still writes every shard, so the bytes are the local backend's.
    address : str, optional
        The Ray cluster to use (``ray.init(address=...)``); default: a local cluster started
        and shut down by the call.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    afford.DatasetError
        ``out`` holds a dataset of another config.
    afford.DatasetLockedError
        Another process is writing ``out``.
    afford.StorageError
        ``out`` cannot be created or written (a file in the way, read-only, disk full).
    afford.InvalidParameterError
        Invalid counts, seed or kinds.
    KeyboardInterrupt
        Ctrl-C (checked between small batches of episodes); the shards committed so far stay,
        and the same command resumes.
    """
    from tqdm import tqdm

    from afford import backends

    config.validate()
    _validate.workers(workers)
    backends.check_backend(backend, address)
    say = note if note is not None else print
    with store.DatasetWriter(out, config.to_toml(), metadata=traversability.shard_metadata()) as writer:
        for line in writer.report.notes():
            say(line)
        todo = writer.missing(store.plan_shards(config.episodes, config.shard_size))
        done_episodes = config.episodes - sum(shard.rows for shard in todo)
        with tqdm(total=config.episodes, initial=done_episodes, unit="episode", disable=not progress, desc="collect") as bar:
            if backend == "local":
                batches: Iterable[dict[str, Any]] = (
                    _collect_batch(config, list(range(shard.start, shard.stop)), workers) for shard in todo
                )
            else:
                batches = backends.map_in_order(
                    _collect_shard, [(config, s.start, s.stop) for s in todo], backend=backend, address=address, cpus=workers
                )
            for shard, batch in zip(todo, batches):
                writer.write(shard, episode_table(batch, int(config.seed)))
                bar.update(shard.rows)
    return Path(out)


# --- seed 002's object views ---------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class ObjectsCollectConfig:
    """What ``afford collect objects`` collects (CLI flags override these).

    The object set's design and seed (:data:`afford.objects.OBJECT_SET_SEED`) are fixed;
    ``seed`` seeds the views' Kinect noise and the localisation's RANSAC.
    """

    seed: int = 0
    instances: int = 5
    turn_step_deg: float = 15.0
    elevations_deg: Sequence[float] = (30.0, 45.0, 60.0)
    distance_m: float = 0.8

    def validate(self) -> None:
        from afford import objects

        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool) or not 0 <= self.seed < 2**64:
            raise InvalidParameterError(f"invalid seed = {self.seed!r}: must be an integer in [0, 2**64)")
        objects.object_set(instances=self.instances)  # names a bad instance count
        step = self.turn_step_deg
        if not isinstance(step, (int, float)) or isinstance(step, bool) or not 0 < step <= 360 or abs(360 / step - round(360 / step)) > 1e-9:
            raise InvalidParameterError(f"invalid turn_step_deg = {step!r}: must divide 360 (e.g. 10, 15, 30)")
        for e in self.elevations_deg:
            if not 0 < float(e) < 90:
                raise InvalidParameterError(f"invalid elevations_deg = {list(self.elevations_deg)!r}: each must be in (0, 90)")
        if not self.distance_m > 0:
            raise InvalidParameterError(f"invalid distance_m = {self.distance_m!r}: must be > 0")

    def views(self) -> list[Any]:
        """Every view of this collection, in ``view_id`` order."""
        from afford import objects
        from afford.data.objects import plan_views

        return plan_views(self.instances * len(objects.CATEGORIES), self.elevations_deg, self.turn_step_deg)

    def views_per_instance(self) -> int:
        return len(self.elevations_deg) * int(round(360.0 / self.turn_step_deg))

    def to_toml(self) -> dict[str, dict[str, Any]]:
        """The resolved config as written to ``config.toml``."""
        from afford import objects, tabletop

        return {
            "dataset": {
                "kind": "objects",
                "format_version": store.FORMAT_VERSION,
                "episodes": len(self.views()),
                "seed": int(self.seed),
                "shard_size": self.views_per_instance(),
            },
            "views": {
                "object_set_seed": objects.OBJECT_SET_SEED,
                "instances": int(self.instances),
                "categories": list(objects.CATEGORIES),
                "turn_step_deg": float(self.turn_step_deg),
                "elevations_deg": [float(e) for e in self.elevations_deg],
                "distance_m": float(self.distance_m),
            },
            "localise": dict(tabletop.LOCALISE_DEFAULTS),
            "describe": dict(tabletop.DESCRIBE_DEFAULTS),
        }


def _view_seed(root_seed: int, view_id: int) -> int:
    """The view's noise seed: independent streams per (dataset seed, view)."""
    return int(np.random.SeedSequence([root_seed, view_id]).generate_state(1, dtype=np.uint64)[0])


def observe_view(view: Any, config: ObjectsCollectConfig, *, rig: Any = None, threads: int | None = None,
                 frames: bool = False) -> dict[str, Any]:
    """Renders, localises and describes one planned view (a row of the objects dataset).

    The object is the candidate nearest the turntable axis among those whose HD box keeps a
    pixel of the HD image; a view whose candidates all fall off it is recorded as not found.

    With ``frames=True`` the row also holds the rendered ``"kinect"`` and ``"hd"`` frames and the
    chosen ``"candidate"`` (for figures); they are not stored.
    """
    from afford import objects, tabletop
    from afford.rgbd import CameraRig

    rig = CameraRig() if rig is None else rig
    instance = objects.object_set(instances=config.instances)[view.instance_index]
    scene = objects.turntable_scene(instance, yaw=float(np.radians(view.turn_deg)))
    position, rotation = objects.view_pose(instance, view.elevation_deg, distance_m=config.distance_m)
    seed = _view_seed(int(config.seed), view.view_id)
    kinect = rig.kinect.render(scene, position=position, rotation=rotation, seed=seed, threads=threads)
    candidates = tabletop.localise(kinect, rig, seed=int(config.seed))
    row: dict[str, Any] = {
        "view_id": view.view_id, "object": instance.name, "category": instance.category, "instance": instance.instance,
        "elevation_deg": view.elevation_deg, "turn_deg": view.turn_deg, "render_seed": seed, "candidates": len(candidates),
        "found": False, "kinect_box": None, "depth_m": None, "hd_box": None, "n_points": None, "iou_hd": None,
        "descriptor": None,
    }
    # The robot knows where its turntable is, not what is on it: the object is the candidate
    # whose centroid is nearest the turntable axis point it looks at (in the Kinect's frame),
    # among those the HD camera sees: a candidate whose HD box is wholly off the HD image (the
    # two cameras' fields of view differ) has no crop to describe, so the next nearest is taken,
    # and a view with none left is "not found".
    axis_point = np.asarray(rotation).T @ (np.asarray(objects.view_target(instance)) - np.asarray(position))
    full = rig.color.intrinsics
    seen = [c for c in candidates if _on_image(c.hd_box, int(full.width), int(full.height))]
    chosen = min(seen, key=lambda c: float(np.linalg.norm(c.centroid - axis_point)), default=None)
    index = len(scene.objects) - 1
    whole = (0, 0, full.width - 1, full.height - 1)
    # The HD camera renders only a window around the object's box (the crop the descriptor
    # reads, with a margin that also holds the true box for the check); the whole image only
    # when nothing was found or the truth reaches the window's edge.
    window = tabletop.hd_window(full, chosen.hd_box) if chosen is not None else whole
    hd = tabletop.render_hd_window(rig, scene, window, position=position, rotation=rotation, threads=threads)
    truth = _truth_box(hd.object_index, index, window, whole)
    if truth is None and window != whole:
        window = whole
        hd = tabletop.render_hd_window(rig, scene, window, position=position, rotation=rotation, threads=threads)
        truth = _truth_box(hd.object_index, index, window, whole)
    row["truth_hd_box"] = truth
    if chosen is not None:
        row.update(found=True, kinect_box=chosen.kinect_box, depth_m=chosen.depth_m, hd_box=chosen.hd_box,
                   n_points=len(chosen.points), descriptor=tabletop.describe(chosen, hd.rgb, hd_origin=window[:2]))
        row["iou_hd"] = None if truth is None else tabletop.box_iou(chosen.hd_box, truth)
    if frames:
        row.update(kinect=kinect, hd=hd, hd_origin=window[:2], candidate=chosen)
    return row


def _on_image(box: tuple[float, float, float, float], width: int, height: int) -> bool:
    """Whether the HD box ``(x0, y0, x1, y1)`` keeps a pixel of a ``width`` x ``height`` image
    (the test of ``tabletop.hd_window``'s clip, which raises where this is False)."""
    x0, y0 = max(int(np.floor(box[0])), 0), max(int(np.floor(box[1])), 0)
    x1, y1 = min(int(np.ceil(box[2])), width - 1), min(int(np.ceil(box[3])), height - 1)
    return x1 >= x0 and y1 >= y0


def _truth_box(object_index: Any, index: int, window: tuple[int, int, int, int],
               whole: tuple[int, int, int, int]) -> tuple[float, float, float, float] | None:
    """The object's true HD box (whole-image pixels) from a window's ``object_index``; None if
    it is not seen there, or if it touches a window edge that is not the image's (it may go on)."""
    from afford import tabletop

    box = tabletop.hd_box_of(object_index, index)
    if box is None:
        return None
    x0, y0 = window[0], window[1]
    box = (box[0] + x0, box[1] + y0, box[2] + x0, box[3] + y0)
    for k in range(4):
        if box[k] == window[k] and window[k] != whole[k]:
            return None
    return box


def _objects_shard(args: tuple[ObjectsCollectConfig, int, int]) -> list[dict[str, Any]]:
    """One shard's views on one thread: a Ray task of :func:`collect_objects`."""
    from afford.rgbd import CameraRig

    config, start, stop = args
    rig = CameraRig()
    return [observe_view(view, config, rig=rig, threads=1) for view in config.views()[start:stop]]


def collect_objects(
    out: str | os.PathLike[str],
    config: ObjectsCollectConfig = ObjectsCollectConfig(),
    *,
    workers: int | None = None,
    progress: bool = True,
    note: Callable[[str], object] | None = None,
    backend: str = "local",
    address: str | None = None,
) -> Path:
    """Collects (or completes) the object-views dataset in ``out``, a shard per instance.

    Every view is a pure function of the config and its ``view_id`` (renders are bit-identical
    for any thread count), so shards are byte-identical whatever ``workers`` is and a run
    killed at any point resumes where it stopped, losing at most the shard in flight.

    ``backend`` and ``address`` are :func:`collect_traversability`'s: with ``"ray"`` each shard
    (an instance's views) is a single-threaded Ray task and this process writes the shards.

    Raises
    ------
    afford.DatasetError, afford.DatasetLockedError, afford.StorageError, afford.InvalidParameterError
        As :func:`collect_traversability`.
    """
    from tqdm import tqdm

    from afford import backends
    from afford.data import objects as objects_data
    from afford.rgbd import CameraRig

    config.validate()
    _validate.workers(workers)
    backends.check_backend(backend, address)
    say = note if note is not None else print
    views = config.views()
    rig = CameraRig()
    toml = config.to_toml()
    with store.DatasetWriter(out, toml, metadata=objects_data.shard_metadata()) as writer:
        for line in writer.report.notes():
            say(line)
        todo = writer.missing(store.plan_shards(len(views), toml["dataset"]["shard_size"]))
        done = len(views) - sum(shard.rows for shard in todo)
        with tqdm(total=len(views), initial=done, unit="view", disable=not progress, desc="collect objects") as bar:
            if backend == "ray":
                tasks = [(config, s.start, s.stop) for s in todo]
                for shard, rows in zip(todo, backends.map_in_order(_objects_shard, tasks, backend=backend, address=address, cpus=workers)):
                    writer.write(shard, objects_data.view_table(rows))
                    bar.update(shard.rows)
            else:
                for shard in todo:
                    rows = []
                    for view in views[shard.start:shard.stop]:
                        rows.append(observe_view(view, config, rig=rig, threads=workers))
                        bar.update(1)
                    writer.write(shard, objects_data.view_table(rows))
    return Path(out)


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
