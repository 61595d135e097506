"""The ``afford`` command (also ``python -m afford``).

Commands
--------
``afford --version``
    Print the version.
``afford reproduce scan --out DIR [--scene PATH]``
    Scan the standard benchmark scene (or PATH) from the origin and write ``DIR/range_image.png``
    and ``DIR/report.json``.
``afford reproduce traversability --out DIR [--episodes 3000] [--seed 0]``
    Seed 000, section 5.1: dataset, ReliefF + linear SVM per action, report, Figures 1 and 4.
``afford reproduce wander --model DIR --out DIR2 [--objects 40] [--steps 300] [--seed S] [--dead-end relocate|stay]``
    Seed 000, section 5.2: the motivation controller in a cluttered room.
``afford reproduce generalization --out DIR``
    Seed 000, section 5.3: Table 1 (novel objects).
``afford reproduce apertures --out DIR [--model DIR]``
    Seed 000, section 5.4: Figure 8 (gaps between two boxes).
``afford reproduce online-traversability --out DIR [--seeds 10] [--seed 0]``
    Seed 003, sections IV-B to IV-D: both scenarios in both planner modes per seed, the ROC of
    Fig. 4 on held-out seeds' experience, report, Figs. 4-8.
``afford collect traversability --episodes N --seed S --out DIR [--workers K] [--objects 10] [--kinds ...]``
    Collect (or complete, after an interruption) a seed-000 dataset: Parquet shards, manifest,
    config (see :mod:`afford.data`).
``afford bench episode [--episodes N] [--repeats R] [--json PATH]``
    Episodes per second (scan + features + seven actions) on one thread and on all cores.
``afford bench navigation [--seeds N] [--json PATH]``
    Whole seed-003 navigation runs (both scenarios, both modes) against simulated time.
``afford bench relief [--samples N] [--features M] [--repeats R] [--peers] [--peer-features K] [--json PATH]``
    ReliefF on random mixed data (1,000 x 35,100 by default) on one thread and on all cores;
    with ``--peers`` also skrebate's ReliefF on the first K columns, side by side with afford
    on the same slice.
``afford bench scan [--repeats N] [--peers] [--json PATH]``
    Time the fast scan, the reference scan and the features on the standard scene, on one thread
    and on all cores; with ``--peers`` also Open3D's ray caster on the same rays.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import afford
from afford.scanner import RangeImage, Scanner
from afford.scene import Scene
from afford.viz import save_range_image_png

__all__ = ["main"]


def _versions() -> dict[str, str]:
    versions = {"afford": afford.__version__, "python": platform.python_version(), "numpy": np.__version__}
    try:
        import matplotlib

        versions["matplotlib"] = matplotlib.__version__
    except ImportError:  # pragma: no cover - a runtime dependency
        pass
    versions["platform"] = platform.platform()
    return versions


def _load_scene(path: str | None) -> tuple[Scene, str]:
    if path is None:
        return Scene.standard(), "standard_scene.json (shipped with afford)"
    return Scene.load(path), str(path)


# ---------------------------------------------------------------------------------------------
# reproduce scan


def _reproduce_scan(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    scene, scene_name = _load_scene(args.scene)
    scanner = Scanner()
    pose = (0.0, 0.0, 0.0)

    image = scanner.scan(scene, pose)
    reference = scanner.scan(scene, pose, path="reference")
    features = afford.features.traversability(image)
    # Medians of a few calls after the ones above (the first call also starts rayon's pool).
    fast_s = float(np.median(_time(lambda: scanner.scan(scene, pose), 5, warmup=0)))
    reference_s = float(np.median(_time(lambda: scanner.scan(scene, pose, path="reference"), 3, warmup=0)))
    features_s = float(np.median(_time(lambda: afford.features.traversability(image), 5, warmup=0)))

    index = image.object_index
    per_object = [
        {"index": i, "kind": type(obj).__name__.lower(), "pixels": int(np.count_nonzero(index == i))}
        for i, obj in enumerate(scene.objects)
    ]
    report: dict[str, Any] = {
        "experiment": "scan",
        "scene": scene_name,
        "n_objects": len(scene.objects),
        "robot_pose": list(pose),
        "scanner": scanner.config(),
        "pixels": image.width * image.height,
        "hit_fraction": float(image.hit.mean()),
        "ground_pixels": int(np.count_nonzero(index == RangeImage.OBJECT_INDEX_GROUND)),
        "nothing_pixels": int(np.count_nonzero(index == RangeImage.OBJECT_INDEX_NOTHING)),
        "object_pixels": per_object,
        "fast_vs_reference_max_abs_diff_m": float(np.max(np.abs(image.ranges - reference.ranges))),
        "n_features": int(features.size),
        "timing_s": {"fast_scan": fast_s, "reference_scan": reference_s, "features": features_s},
        "timing_note": "median wall time of 5 (reference: 3) calls on rayon's global pool",
        "threads": os.cpu_count(),
        "versions": _versions(),
    }
    save_range_image_png(image, out / "range_image.png", title=f"range image, {Path(scene_name).name.split()[0]}")
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {out / 'range_image.png'} and {out / 'report.json'}")
    print(
        f"hit fraction {report['hit_fraction']:.3f}, fast scan {fast_s * 1e3:.2f} ms, "
        f"reference scan {reference_s * 1e3:.2f} ms, features {features_s * 1e3:.2f} ms"
    )
    return 0


# ---------------------------------------------------------------------------------------------
# bench scan


def _stats_ms(samples_s: Sequence[float]) -> dict[str, float]:
    ms = np.asarray(samples_s) * 1e3
    q1, median, q3 = np.percentile(ms, [25, 50, 75])
    return {
        "median_ms": float(median),
        "min_ms": float(ms.min()),
        "max_ms": float(ms.max()),
        "iqr_ms": float(q3 - q1),
        "repeats": int(ms.size),
    }


def _time(fn: Callable[[], object], repeats: int, warmup: int = 2) -> list[float]:
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - start)
    return samples


def _open3d_scene(scene: Scene) -> Any:
    """Open3D RaycastingScene of the same objects (finely tessellated) plus a ground plane."""
    import open3d as o3d

    def posed(mesh: Any, rotation: np.ndarray, center: Sequence[float]) -> Any:
        mesh.rotate(rotation, center=(0.0, 0.0, 0.0))
        mesh.translate(center)
        return mesh

    def rot_z(yaw: float) -> np.ndarray:
        c, s = np.cos(yaw), np.sin(yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    rot_y_90 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # z axis -> x axis
    raycasting = o3d.t.geometry.RaycastingScene()
    for obj in scene.objects:
        center = obj._native.center
        if isinstance(obj, afford.Box):
            lx, ly, lz = obj.size
            mesh = o3d.geometry.TriangleMesh.create_box(width=lx, height=ly, depth=lz)
            mesh.translate((-lx / 2, -ly / 2, -lz / 2))
            mesh = posed(mesh, rot_z(obj.yaw), center)
        elif isinstance(obj, afford.Sphere):
            mesh = posed(o3d.geometry.TriangleMesh.create_sphere(radius=obj.radius, resolution=60), np.eye(3), center)
        else:
            mesh = o3d.geometry.TriangleMesh.create_cylinder(radius=obj.radius, height=obj.length, resolution=120, split=1)
            rotation = rot_z(obj.yaw) @ rot_y_90 if obj.lying else rot_z(obj.yaw)
            mesh = posed(mesh, rotation, center)
        raycasting.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
    ground = o3d.geometry.TriangleMesh.create_box(width=60.0, height=60.0, depth=0.01)
    ground.translate((-30.0, -30.0, -0.01))
    raycasting.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(ground))
    return raycasting


def _bench_peers(scene: Scene, image: RangeImage, repeats: int, thread_counts: Sequence[int]) -> dict[str, Any]:
    try:
        import open3d as o3d
    except ImportError as e:  # not installed, or a system library it links to is missing
        return {"open3d": None, "note": f"open3d is not importable ({e}); `pip install afford[bench]` adds it"}
    raycasting = _open3d_scene(scene)
    origins = np.broadcast_to(image.origin, (image.height, image.width, 3))
    rays = o3d.core.Tensor.from_numpy(
        np.ascontiguousarray(np.concatenate([origins, image.directions()], axis=-1).reshape(-1, 6), dtype=np.float32)
    )
    result: dict[str, Any] = {"open3d": o3d.__version__, "rays": int(rays.shape[0])}
    for n in thread_counts:

        def cast(n: int = n) -> object:
            return raycasting.cast_rays(rays, nthreads=n)

        result[f"raycast_threads_{n}"] = _stats_ms(_time(cast, repeats))
    t_hit = raycasting.cast_rays(rays)["t_hit"].numpy().reshape(image.height, image.width)
    t_hit = np.where(np.isfinite(t_hit) & (t_hit <= image.max_range_m), t_hit, image.max_range_m)
    result["pixels_within_1cm_of_afford"] = float(np.mean(np.abs(t_hit - image.ranges) < 0.01))
    return result


def _bench_scan(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    repeats = args.repeats
    scene = Scene.standard()
    scanner = Scanner()
    pose = (0.0, 0.0, 0.0)
    image = scanner.scan(scene, pose)
    cores = os.cpu_count() or 1
    thread_counts = sorted({1, cores})
    jobs: list[tuple[str, int, Callable[[int], Callable[[], object]]]] = []
    for n in thread_counts:
        jobs.append(("fast_scan", n, lambda n: lambda: scanner.scan(scene, pose, threads=n)))
        jobs.append(("reference_scan", n, lambda n: lambda: scanner.scan(scene, pose, path="reference", threads=n)))
        jobs.append(("features_720x720", n, lambda n: lambda: afford.features.traversability(image, threads=n)))
    results: dict[str, Any] = {
        "scene": "standard_scene.json",
        "rays": image.width * image.height,
        "cores": cores,
        "threads_note": "each measurement runs in a dedicated rayon pool of exactly `threads` threads",
        "timing_note": "wall time of one Python call (GIL released inside), after 2 warm-up calls",
        "versions": _versions(),
        "afford": {},
    }
    for name, n, make in tqdm(jobs, desc="afford bench scan", unit="case", file=sys.stderr):
        results["afford"][f"{name}_threads_{n}"] = _stats_ms(_time(make(n), repeats))
    if args.peers:
        # Open3D's cast_rays takes nthreads directly; 0 means all cores.
        results["peers"] = _bench_peers(scene, image, repeats, thread_counts)

    print(f"afford {afford.__version__} bench scan: standard scene, {results['rays']} rays, {repeats} repeats, {cores} cores")
    print()
    print("| case | threads | median ms | min ms | max ms | IQR ms |")
    print("|---|---|---|---|---|---|")
    rows = [(key.rsplit("_threads_", 1), s) for key, s in results["afford"].items()]
    peers = results.get("peers", {})
    rows += [((f"open3d {key.rsplit('_threads_', 1)[0]}", key.rsplit("_threads_", 1)[1]), s)
             for key, s in peers.items() if key.startswith("raycast_threads_")]
    for (name, n), s in rows:
        print(f"| {name} | {n} | {s['median_ms']:.3f} | {s['min_ms']:.3f} | {s['max_ms']:.3f} | {s['iqr_ms']:.3f} |")
    print()
    print("targets (issue 2, 2 cores): fast_scan <= 3 ms on 1 thread, features_720x720 <= 2 ms")
    print(f"times: {results['timing_note']}")
    if args.peers:
        print()
        if peers.get("open3d") is None:
            print(peers["note"])
        else:
            for n in thread_counts:
                ratio = peers[f"raycast_threads_{n}"]["median_ms"] / results["afford"][f"fast_scan_threads_{n}"]["median_ms"]
                peers[f"ratio_open3d_over_afford_fast_threads_{n}"] = ratio
                print(f"open3d {peers['open3d']} / afford fast scan, {n} thread(s): {ratio:.1f}x")
            print(f"open3d ranges within 1 cm of afford's on {peers['pixels_within_1cm_of_afford']:.1%} of pixels")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
        print(f"\nwrote {args.json}")
    return 0


# ---------------------------------------------------------------------------------------------


def _nonnegative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``afford`` command."""
    parser = argparse.ArgumentParser(prog="afford", description="afford: robots learning affordances.")
    parser.add_argument("--version", action="version", version=f"afford {afford.__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    reproduce = commands.add_parser("reproduce", help="run an experiment end to end")
    experiments = reproduce.add_subparsers(dest="experiment", required=True, metavar="EXPERIMENT")
    scan = experiments.add_parser("scan", help="scan a scene and write range_image.png and report.json")
    scan.add_argument("--out", required=True, help="output directory")
    scan.add_argument("--scene", default=None, help="scene JSON (default: the standard benchmark scene)")
    scan.set_defaults(run=_reproduce_scan)
    trav_exp = experiments.add_parser("traversability", help="seed 000 section 5.1: ReliefF + linear SVM per action")
    trav_exp.add_argument("--out", required=True, help="output directory (its dataset/ is reused)")
    trav_exp.add_argument("--episodes", type=_positive_int, default=3000, help="episodes (default 3000)")
    trav_exp.add_argument("--seed", type=int, default=0, help="root seed (default 0)")
    trav_exp.add_argument("--workers", type=_positive_int, default=None, help="threads (default: all cores)")
    trav_exp.set_defaults(run=_reproduce_traversability)
    wander = experiments.add_parser("wander", help="seed 000 section 5.2: wandering with the learned models")
    wander.add_argument("--model", required=True, help="output directory of `reproduce traversability` (or its model/)")
    wander.add_argument("--out", required=True, help="output directory")
    wander.add_argument("--objects", type=int, default=40, help="objects in the room (default 40)")
    wander.add_argument("--steps", type=_positive_int, default=300, help="controller steps (default 300)")
    wander.add_argument("--seed", type=int, default=0, help="seed of the room and the random actions (default 0)")
    wander.add_argument(
        "--dead-end",
        choices=("relocate", "stay"),
        default="relocate",
        help="after a failed action from a state no action can leave: put the robot down at a random free spot "
        "(relocate, counted in the report) or leave it there (stay) (default relocate)",
    )
    wander.set_defaults(run=_reproduce_wander)
    gen = experiments.add_parser("generalization", help="seed 000 section 5.3, Table 1: novel objects")
    gen.add_argument("--out", required=True, help="output directory")
    gen.add_argument("--per-kind", type=_positive_int, default=400, help="episodes per object kind (default 400)")
    gen.add_argument("--seed", type=int, default=0, help="root seed (default 0)")
    gen.set_defaults(run=_reproduce_generalization)
    ap = experiments.add_parser("apertures", help="seed 000 section 5.4, Figure 8: gaps between two boxes")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--model", default=None, help="output of `reproduce traversability` (default: run it into OUT/traversability)")
    ap.add_argument("--episodes", type=_positive_int, default=3000, help="episodes if the model is trained here (default 3000)")
    ap.add_argument("--seed", type=int, default=0, help="root seed (default 0)")
    ap.set_defaults(run=_reproduce_apertures)

    online = experiments.add_parser("online-traversability", help="seed 003: on-line traversability learning and navigation")
    online.add_argument("--out", required=True, help="output directory")
    online.add_argument("--seeds", type=_positive_int, default=10, help="how many seeds: S..S+N-1 (default 10)")
    online.add_argument("--seed", type=_nonnegative_int, default=0,
                        help="first seed S (default 0); the last 30 %% of the seeds are the held-out ROC seeds")
    online.add_argument("--max-sim-time", type=float, default=240.0, help="simulated seconds per run (default 240)")
    online.set_defaults(run=_reproduce_online_traversability)

    collect = commands.add_parser("collect", help="collect a dataset of episodes (resumable)")
    datasets = collect.add_subparsers(dest="dataset", required=True, metavar="DATASET")
    trav = datasets.add_parser("traversability", help="seed 000 episodes: initial scan features + seven outcomes")
    trav.add_argument("--episodes", type=_positive_int, default=3000, help="episodes (default 3000)")
    trav.add_argument("--seed", type=int, default=0, help="root seed (default 0)")
    trav.add_argument("--out", required=True, help="dataset directory (completed if it exists)")
    trav.add_argument("--workers", type=_positive_int, default=None, help="threads (default: all cores)")
    trav.add_argument("--objects", type=int, default=10, help="objects per episode (default 10)")
    trav.add_argument("--kinds", nargs="+", default=None, help="object kinds (default: all four)")
    trav.add_argument("--shard-size", type=_positive_int, default=100, help="episodes per shard (default 100)")
    trav.set_defaults(run=_collect_traversability)

    bench = commands.add_parser("bench", help="measure kernels")
    kernels = bench.add_subparsers(dest="kernel", required=True, metavar="KERNEL")
    bench_scan = kernels.add_parser("scan", help="scanner and features on the standard scene")
    bench_scan.add_argument("--repeats", type=_positive_int, default=20, help="timed repetitions per case (default 20)")
    bench_scan.add_argument("--peers", action="store_true", help="also time Open3D's RaycastingScene if installed")
    bench_scan.add_argument("--json", default=None, help="also write the results to this JSON file")
    bench_scan.set_defaults(run=_bench_scan)
    bench_episode = kernels.add_parser("episode", help="traversability episodes per second (scan + features + 7 actions)")
    bench_episode.add_argument("--episodes", type=_positive_int, default=300, help="episodes per repetition (default 300)")
    bench_episode.add_argument("--repeats", type=_positive_int, default=3, help="repetitions per thread count (default 3)")
    bench_episode.add_argument("--json", default=None, help="also write the results to this JSON file")
    bench_episode.set_defaults(run=_bench_episode)
    bench_relief = kernels.add_parser("relief", help="ReliefF weights (1,000 x 35,100), optionally against skrebate")
    bench_relief.add_argument("--samples", type=_positive_int, default=1000, help="rows (default 1000)")
    bench_relief.add_argument("--features", type=_positive_int, default=35100, help="columns (default 35100)")
    bench_relief.add_argument("--repeats", type=_positive_int, default=3, help="timed repetitions per case (default 3)")
    bench_relief.add_argument("--peers", action="store_true", help="also time skrebate's ReliefF if installed")
    bench_relief.add_argument(
        "--peer-features", type=_positive_int, default=351,
        help="columns skrebate is timed on (default 351; it needs about 74 s for 3,510 here, linear in the width)",
    )
    bench_relief.add_argument("--json", default=None, help="also write the results to this JSON file")
    bench_relief.set_defaults(run=_bench_relief)
    bench_nav = kernels.add_parser("navigation", help="seed-003 navigation runs: wall time against simulated time")
    bench_nav.add_argument("--seeds", type=_positive_int, default=2, help="seeds 0 .. N-1, each both scenarios x both modes (default 2)")
    bench_nav.add_argument("--max-sim-time", type=float, default=240.0, help="simulated seconds per run at most (default 240)")
    bench_nav.add_argument("--json", default=None, help="also write the results to this JSON file")
    bench_nav.set_defaults(run=_bench_navigation)
    return parser


def _reproduce_traversability(args: argparse.Namespace) -> int:
    from afford.experiments.traversability import main_summary, run_traversability

    report = run_traversability(args.out, episodes=args.episodes, seed=args.seed, workers=args.workers)
    print(main_summary(report))
    print(f"wrote {Path(args.out) / 'report.json'}, report.md, relevant_grids.png, range_image.png, model/")
    return 0


def _reproduce_wander(args: argparse.Namespace) -> int:
    from afford.experiments.wander import run_wander

    r = run_wander(args.model, args.out, objects=args.objects, steps=args.steps, seed=args.seed, dead_end=args.dead_end)
    print(
        f"{r['steps']} steps: {r['actual_success_rate']:.1%} of executed actions succeeded, {r['stalls']} stalls, "
        f"{r['random_actions']} random actions, {r['relocations']} relocations after dead ends, contacts {r['contacts']}"
    )
    print(f"wrote {Path(args.out) / 'wander.json'}, report.md and trajectory.png")
    return 0


def _reproduce_generalization(args: argparse.Namespace) -> int:
    from afford.experiments.generalization import run_generalization

    r = run_generalization(args.out, per_kind=args.per_kind, seed=args.seed)
    print(f"16 cases in {r['timings_s']['total']:.1f} s; wrote {Path(args.out) / 'report.json'} and report.md")
    return 0


def _reproduce_apertures(args: argparse.Namespace) -> int:
    from afford.experiments.apertures import run_apertures

    model = args.model
    if model is None:
        from afford.experiments.traversability import run_traversability

        model = Path(args.out) / "traversability"
        if not (model / "model" / "model.json").exists():
            run_traversability(model, episodes=args.episodes, seed=args.seed)
    r = run_apertures(model, args.out, seed=args.seed)
    for s in r["sweeps"]:
        print(f"boxes {s['distance_m']:.1f} m ahead: predicted flip {s['predicted_flip_width_m']} m, actual {s['actual_flip_width_m']} m")
    print(f"robot width {r['robot_width_m']} m; wrote {Path(args.out) / 'report.json'}, report.md, apertures.png")
    return 0


def _reproduce_online_traversability(args: argparse.Namespace) -> int:
    from afford.experiments.online_traversability import run_online_traversability

    r = run_online_traversability(args.out, seeds=args.seeds, seed=args.seed, max_sim_time_s=args.max_sim_time)
    for scenario, modes in r["summary"].items():
        print(", ".join(f"{scenario} {mode}: reached {m['reached']}/{m['runs']}" for mode, m in modes.items()))
    print(f"TPR at 10 % FPR {r['roc']['tpr_at_fpr_0.10']}, AUC {r['roc']['auc']}")
    print(f"wrote {Path(args.out) / 'report.json'}, report.md, roc.png, trajectories.png, patches.png")
    return 0


def _collect_traversability(args: argparse.Namespace) -> int:
    from afford.collect import TraversabilityCollectConfig, collect_traversability
    from afford.sim import OBJECT_KINDS

    config = TraversabilityCollectConfig(
        episodes=args.episodes,
        seed=args.seed,
        n_objects=args.objects,
        kinds=list(args.kinds) if args.kinds else list(OBJECT_KINDS),
        shard_size=args.shard_size,
    )
    start = time.perf_counter()
    out = collect_traversability(args.out, config, workers=args.workers)
    print(f"{config.episodes} episodes in {out} ({time.perf_counter() - start:.1f} s)")
    return 0


def _bench_episode(args: argparse.Namespace) -> int:
    from afford.collect import bench_episodes

    result = bench_episodes(episodes=args.episodes, repeats=args.repeats)
    for row in result["cases"]:
        print(
            f"{row['threads']} thread(s): {row['episodes_per_s_median']:.1f} episodes/s median "
            f"(min {row['episodes_per_s_min']:.1f}, max {row['episodes_per_s_max']:.1f}); "
            f"3,000 episodes in {row['projected_3000_s']:.1f} s"
        )
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


def relief_bench_data(samples: int, features: int, seed: int = 0) -> tuple[Any, Any]:
    """Random mixed data like the criterion bench's: 40 % continuous columns, 40 % discrete with
    2-8 levels, 20 % constant; balanced binary labels."""
    import numpy as np

    rng = np.random.default_rng(seed)
    kind = rng.choice(3, size=features, p=[0.4, 0.4, 0.2])
    x = rng.normal(size=(samples, features)).astype(np.float32)
    levels = rng.integers(2, 9, size=features)
    discrete = rng.integers(0, 1 << 30, size=(samples, features)) % levels
    x = np.where(kind == 1, discrete.astype(np.float32), x)
    x = np.where(kind == 2, np.float32(1.0), x)
    y = rng.permutation(np.arange(samples) % 2)
    return x, y


def _bench_relief(args: argparse.Namespace) -> int:
    import numpy as np

    from afford.learn import ReliefF

    def timed(fn: Any) -> tuple[list[float], Any]:
        times, out = [], None
        for _ in range(args.repeats):
            start = time.perf_counter()
            out = fn()
            times.append(time.perf_counter() - start)
        return times, out

    def row(name: str, times: list[float]) -> dict[str, Any]:
        return {"case": name, "median_s": float(np.median(times)), "min_s": min(times), "max_s": max(times)}

    cores = os.cpu_count() or 1
    x, y = relief_bench_data(args.samples, args.features)
    rows = []
    for threads in sorted({1, cores}):
        times, _ = timed(lambda: ReliefF(n_neighbors=10, threads=threads).fit(x, y))
        rows.append({**row(f"afford, {args.samples} x {args.features}, {threads} thread(s)", times), "threads": threads})
    result: dict[str, Any] = {"samples": args.samples, "features": args.features, "cores": cores, "repeats": args.repeats, "cases": rows}
    if args.peers:
        try:
            import skrebate  # type: ignore[import-untyped]
        except ImportError as e:
            result["peers"] = {"skrebate": None, "note": f"skrebate is not importable ({e}); the test extra installs it"}
        else:
            import inspect

            k = min(args.peer_features, args.features)
            xs = np.ascontiguousarray(x[:, :k])
            threshold = "categorical_threshold" if "categorical_threshold" in inspect.signature(skrebate.ReliefF).parameters else "discrete_threshold"
            theirs_t, theirs = timed(lambda: skrebate.ReliefF(n_neighbors=10, n_jobs=1, **{threshold: 10}).fit(xs.astype(np.float64), y))
            ours_t, ours = timed(lambda: ReliefF(n_neighbors=10, threads=1).fit(xs, y))
            ours_all_t, _ = timed(lambda: ReliefF(n_neighbors=10, threads=cores).fit(xs, y))
            result["peers"] = {
                "slice_features": k,
                "cases": [row(f"skrebate {skrebate.__version__ if hasattr(skrebate, '__version__') else ''}, {args.samples} x {k}, n_jobs=1", theirs_t),
                          row(f"afford, {args.samples} x {k}, 1 thread", ours_t), row(f"afford, {args.samples} x {k}, {cores} threads", ours_all_t)],
                "speedup_1_thread": float(np.median(theirs_t) / np.median(ours_t)),
                f"speedup_{cores}_threads": float(np.median(theirs_t) / np.median(ours_all_t)),
                "max_abs_weight_difference": float(np.max(np.abs(ours.feature_importances_ - theirs.feature_importances_))),
                "skrebate_full_width_estimate_s": float(np.median(theirs_t) * args.features / k),
                "note": "skrebate is timed on the first slice_features columns (its cost is linear in the width); "
                "the full-width estimate scales its median by features / slice_features",
            }
    print(f"afford {afford.__version__} bench relief: {args.samples} x {args.features}, n_neighbors 10, {args.repeats} repeats, {cores} cores")
    print("| case | median s | min s | max s |\n|---|---|---|---|")
    for r in rows + (result.get("peers", {}).get("cases") or []):
        print(f"| {r['case']} | {r['median_s']:.3f} | {r['min_s']:.3f} | {r['max_s']:.3f} |")
    peers = result.get("peers")
    if peers and "speedup_1_thread" in peers:
        full_1 = peers["skrebate_full_width_estimate_s"] / rows[0]["median_s"]
        print(
            f"on {peers['slice_features']} columns: afford {peers['speedup_1_thread']:.0f}x faster on 1 thread, "
            f"{peers[f'speedup_{cores}_threads']:.0f}x on {cores}; weights equal within {peers['max_abs_weight_difference']:.1e}; "
            f"at full width skrebate would need about {peers['skrebate_full_width_estimate_s']:.0f} s, {full_1:.0f}x afford's 1-thread time"
        )
    elif peers:
        print(peers["note"])
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


def _bench_navigation(args: argparse.Namespace) -> int:
    from afford.experiments.online_traversability import bench_navigation

    result = bench_navigation(seeds=range(args.seeds), max_sim_time_s=args.max_sim_time)
    for row in result["runs"]:
        print(
            f"seed {row['seed']} {row['scenario']:10s} {row['mode']:12s}: {row['sim_time_s']:6.1f} s simulated in "
            f"{row['wall_s']:5.2f} s ({row['speedup']:.1f}x, {row['ms_per_frame']:.1f} ms per frame)"
        )
    print(
        f"median {result['speedup_median']:.1f}x faster than simulated time (min {result['speedup_min']:.1f}, "
        f"max {result['speedup_max']:.1f}; target {result['target_speedup']:.0f}x), {result['cores']} cores"
    )
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except afford.AffordError as e:
        print(f"afford: error: {e}", file=sys.stderr)
        return 2
