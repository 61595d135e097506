"""The Markdown report of ``afford reproduce online-traversability`` (seed 003, Kim et al.):
results beside the paper's and the targets, and each missed target with its reason."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["PAPER", "TARGETS", "render_markdown"]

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
    # The reach-fraction targets, read from TARGETS ("<mode>_min/max_reached_fraction").
    checks = [
        (scenario, key.split("_")[0], ">=" if "_min_" in key else "<=", bound)
        for scenario, entry in TARGETS.items() if isinstance(entry, dict)
        for key, bound in entry.items()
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
