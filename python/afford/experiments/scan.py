"""``afford reproduce scan``: scan a scene from the origin; write ``range_image.png`` and
``report.json`` (hit fraction, pixels per object, fast vs reference path, timings)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

import afford
from afford import _fs
from afford.bench import time_calls, versions
from afford.experiments._common import write_json
from afford.scanner import RangeImage, Scanner
from afford.scene import Scene

__all__ = ["run_scan", "summary"]

STANDARD_SCENE_NAME = "standard_scene.json (shipped with afford)"


def run_scan(out: str | os.PathLike[str], scene: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """Scans ``scene`` (a scene file; default the standard benchmark scene) from a robot at the
    origin facing +x, writes ``out/range_image.png`` and ``out/report.json`` and returns the report.

    Parameters
    ----------
    out : path
        Output directory, created if needed.
    scene : path, optional
        A scene file (README, "Scene files"); default :meth:`afford.Scene.standard`.

    Returns
    -------
    dict
        The report written to ``report.json``: the scene, hit fraction, pixels per object, the
        fast path against the reference path, timings and versions.

    Raises
    ------
    afford.ParseError, afford.InvalidParameterError, afford.SceneError
        The scene file is not a valid scene.
    FileNotFoundError
        The scene file does not exist.
    """
    from afford.viz import save_range_image_png

    # Read the input before creating anything, so a bad scene leaves no empty directory.
    if scene is None:
        loaded, scene_name = Scene.standard(), STANDARD_SCENE_NAME
    else:
        loaded, scene_name = Scene.load(scene), str(scene)
    root = _fs.ensure_directory(out)
    scanner = Scanner()
    pose = (0.0, 0.0, 0.0)

    image = scanner.scan(loaded, pose)
    reference = scanner.scan(loaded, pose, path="reference")
    features = afford.features.traversability(image)
    # Medians of a few calls after the ones above (the first call also starts rayon's pool).
    fast_s = float(np.median(time_calls(lambda: scanner.scan(loaded, pose), 5)))
    reference_s = float(np.median(time_calls(lambda: scanner.scan(loaded, pose, path="reference"), 3)))
    features_s = float(np.median(time_calls(lambda: afford.features.traversability(image), 5)))

    index = image.object_index
    per_object = [
        {"index": i, "kind": obj._native.kind, "pixels": int(np.count_nonzero(index == i))}
        for i, obj in enumerate(loaded.objects)
    ]
    report: dict[str, Any] = {
        "experiment": "scan",
        "scene": scene_name,
        "n_objects": len(loaded.objects),
        "robot_pose": list(pose),
        "scanner": scanner.config,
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
        "versions": versions(),
    }
    save_range_image_png(image, root / "range_image.png", title=f"range image, {Path(scene_name).name.split()[0]}")
    write_json(root / "report.json", report)
    return report


def summary(report: dict[str, Any], out: str | os.PathLike[str]) -> str:
    """The lines ``afford reproduce scan`` prints.

    Parameters
    ----------
    report : dict
        What :func:`run_scan` returns.
    out : path
        The directory it wrote to.

    Returns
    -------
    str
        The files written, the hit fraction and the fast, reference and feature timings.
    """
    t = report["timing_s"]
    return (
        f"wrote {Path(out) / 'range_image.png'} and {Path(out) / 'report.json'}\n"
        f"hit fraction {report['hit_fraction']:.3f}, fast scan {t['fast_scan'] * 1e3:.2f} ms, "
        f"reference scan {t['reference_scan'] * 1e3:.2f} ms, features {t['features'] * 1e3:.2f} ms"
    )


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
