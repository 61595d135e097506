"""``afford reproduce apertures``: seed 000, section 5.4 and Figure 8 (apertures).

Two boxes (0.4 x 0.4 x 0.4 m, heavy enough to stop the robot) stand side by side ahead of the
robot with a gap between them, centred on the robot's path. The gap is swept from clearly too
narrow (0.10 m) to clearly wide enough (1.00 m) at a few distances; at each width the learned
forward model predicts from one scan and the physics says whether forward succeeds. The report
gives, per distance, the narrowest width from which the prediction (and the outcome) stays
"traversable", beside the robot's width (0.33 m). The robot has no notion of width: only the
range-image features and the SVM learned in ``reproduce traversability``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

import afford
from afford import _fs
from afford import _core
from afford.bench import versions
from afford.experiments._common import write_json

__all__ = ["ROBOT_WIDTH_M", "flip_width", "run_apertures"]

ROBOT_WIDTH_M: float = float(_core.TRAVERSABILITY_ROBOT_SIZE_M[1])
BOX_M = 0.4


def flip_width(widths: np.ndarray, afforded: np.ndarray) -> float | None:
    """The narrowest width from which every wider one is afforded.

    Parameters
    ----------
    widths : numpy.ndarray of float, shape (n,)
        Gap widths (m), ascending.
    afforded : numpy.ndarray of bool, shape (n,)
        Whether forward is afforded (predicted or actual) at each width.

    Returns
    -------
    float or None
        That width (m), or None if the widest gap is not afforded.
    """
    afforded = np.asarray(afforded, dtype=bool)
    if not afforded[-1]:
        return None
    blocked = np.flatnonzero(~afforded)
    return float(widths[0] if blocked.size == 0 else widths[blocked[-1] + 1])


def run_apertures(
    model_dir: str | Path,
    out: str | Path,
    *,
    widths: np.ndarray | None = None,
    # Box centres ahead of the robot's centre. Beyond about 1.05 m the boxes' near faces are out
    # of reach of one forward action, so every width would pass.
    distances_m: tuple[float, ...] = (0.6, 0.8, 1.0),
    seed: int = 0,
    progress: bool = True,
) -> dict[str, Any]:
    """Sweeps the gap; writes ``out/report.json``, ``out/report.md`` and ``out/apertures.png``.

    Parameters
    ----------
    model_dir : str or pathlib.Path
        A ``reproduce traversability`` output (or model) directory: its forward model predicts.
    out : str or pathlib.Path
        Output directory, created if missing.
    widths : numpy.ndarray of float, optional
        Gap widths to sweep (m), ascending (default 0.10 to 1.00 m).
    distances_m : tuple of float, default (0.6, 0.8, 1.0)
        Box centres ahead of the robot's centre (m), one sweep each.
    seed : int, default 0
        Seed of the scans' range noise.
    progress : bool, default True
        Show a progress bar.

    Returns
    -------
    dict
        The report written to ``report.json``: per distance the widths, predicted and actual
        outcomes and both flip widths, beside the robot's width.

    Raises
    ------
    afford.InvalidParameterError
        ``model_dir`` holds no model, or a model file is refused (see :func:`afford.learn.load`).
    """
    from tqdm import tqdm

    from afford.learn import load
    from afford.sim import TraversabilityWorld
    from afford.viz import _pyplot

    t0 = time.perf_counter()
    root = Path(out)
    model = load(model_dir)["forward"]  # before creating anything: a bad model dir leaves no output dir
    _fs.ensure_directory(root)
    widths = np.round(np.linspace(0.10, 1.00, 31), 4) if widths is None else np.asarray(widths, dtype=np.float64)
    sweeps = []
    jobs = [(d, w) for d in distances_m for w in widths]
    results: dict[float, dict[str, list[Any]]] = {d: {"predicted": [], "actual": [], "score": []} for d in distances_m}
    for d, w in tqdm(jobs, desc="apertures", unit="width", disable=not progress):
        offset = w / 2 + BOX_M / 2
        world = TraversabilityWorld(
            [afford.Box(size=(BOX_M, BOX_M, BOX_M), x=d, y=offset), afford.Box(size=(BOX_M, BOX_M, BOX_M), x=d, y=-offset)], seed=seed
        )
        features = afford.features.traversability(world.scan())
        results[d]["predicted"].append(bool(model.predict(features)))
        results[d]["actual"].append(bool(world.try_action("forward").success))
        score = model.estimator.decision_function(features[model.selected][None, :])[0] if model.constant is None else float("nan")
        results[d]["score"].append(float(score))
    for d in distances_m:
        r = results[d]
        sweeps.append(
            {
                "distance_m": d,
                "widths_m": widths.tolist(),
                "predicted": r["predicted"],
                "actual": r["actual"],
                "decision_function": r["score"],
                "agreement": float(np.mean(np.asarray(r["predicted"]) == np.asarray(r["actual"]))),
                "predicted_flip_width_m": flip_width(widths, np.asarray(r["predicted"])),
                "actual_flip_width_m": flip_width(widths, np.asarray(r["actual"])),
            }
        )
    plt = _pyplot()
    fig, axes = plt.subplots(len(sweeps), 1, figsize=(8, 2.4 * len(sweeps)), dpi=100, sharex=True, squeeze=False)
    for ax, s in zip(axes[:, 0], sweeps):
        ax.step(s["widths_m"], np.asarray(s["actual"], dtype=float) + 0.02, where="mid", label="actual (physics)", color="black")
        ax.step(s["widths_m"], np.asarray(s["predicted"], dtype=float) - 0.02, where="mid", label="predicted (SVM)", color="tab:blue")
        ax.axvline(ROBOT_WIDTH_M, color="tab:red", ls="--", label=f"robot width {ROBOT_WIDTH_M:.2f} m")
        ax.set_yticks([0, 1], ["blocked", "passes"])
        ax.set_title(f"boxes {s['distance_m']:.1f} m ahead")
        ax.legend(loc="center right", fontsize=7)
    axes[-1, 0].set_xlabel("gap between the boxes (m)")
    fig.tight_layout()
    _fs.save_figure(fig, root / "apertures.png")
    plt.close(fig)
    report: dict[str, Any] = {
        "experiment": "apertures",
        "model": str(model_dir),
        "robot_width_m": ROBOT_WIDTH_M,
        "box_size_m": BOX_M,
        "sweeps": sweeps,
        "agreement": float(np.mean([s["agreement"] for s in sweeps])),
        "timings_s": {"total": time.perf_counter() - t0},
        "seed": seed,
        "versions": versions(),
    }
    write_json(root / "report.json", report)
    lines = [
        "# Seed 000, section 5.4: apertures (Figure 8)",
        "",
        "Two 0.4 m boxes with a gap centred on the robot's path; forward predicted from one scan vs what the physics does.",
        "",
        "| boxes ahead (m) | predicted flip width (m) | actual flip width (m) | robot width (m) | agreement |",
        "|---|---|---|---|---|",
    ]
    fmt = lambda v: "never" if v is None else f"{v:.2f}"  # noqa: E731
    for s in sweeps:
        lines.append(
            f"| {s['distance_m']:.1f} | {fmt(s['predicted_flip_width_m'])} | {fmt(s['actual_flip_width_m'])} | {ROBOT_WIDTH_M:.2f} | {s['agreement']:.1%} |"
        )
    lines += [
        "",
        "Flip width: the narrowest gap from which every wider gap is (predicted) traversable. The paper reports that the "
        "affordance appears and disappears with the width, correctly, on the real robot; it gives no numbers.",
        "",
        "Plot: `apertures.png`.",
        "",
    ]
    _fs.atomic_write_text(root / "report.md", "\n".join(lines))
    return report


def __dir__() -> list[str]:
    # dir() lists the public API (__all__), not the imports and `annotations` the module uses.
    return sorted(__all__)
