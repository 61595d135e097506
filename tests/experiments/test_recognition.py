"""`afford reproduce recognition`: the splits never leak, the rows are what DominanceNN measures,
and a small end-to-end run writes the report and figures."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from afford import cli
from afford.experiments import recognition as R
from afford.learn import DominanceNN


def test_each_split_trains_on_a_tenth_of_every_instances_views_and_tests_on_the_rest() -> None:
    objects = np.repeat(np.array(["a", "b", "c"]), [40, 21, 5])
    splits = [R.split_views(objects, seed=3, split=s) for s in range(4)]
    for train in splits:
        for name, n in (("a", 40), ("b", 21), ("c", 5)):
            assert train[objects == name].sum() == max(1, round(0.1 * n))
    assert not np.array_equal(splits[0], splits[1])
    np.testing.assert_array_equal(R.split_views(objects, seed=3, split=0), splits[0])


def test_the_rows_are_dominance_nn_precision_on_the_held_out_views() -> None:
    rng = np.random.default_rng(0)
    objects = np.repeat(np.array([f"o{i}" for i in range(6)]), 20)
    centres = rng.gamma(2.0, 1.0, size=(6, 564))
    X = centres[np.repeat(np.arange(6), 20)] * rng.uniform(0.5, 1.5, size=(120, 564))
    categories = np.array([name[:1] + str(int(name[1:]) // 2) for name in objects])
    rows, _extra = R._evaluate(X, {"instance": objects, "category": categories}, objects, seed=1, splits=3)
    # Recompute one cell independently: split 2, 2D, normalised, instance level.
    expected = []
    for s in range(3):
        train = R.split_views(objects, 1, s)
        model = DominanceNN(normalize=True).fit(X[train, :256], objects[train])
        expected.append(np.mean(model.predict(X[~train, :256]) == objects[~train]))
    cell = next(r for r in rows["instance"] if r["descriptor"] == "2d" and r["normalized"])
    assert cell["precision_mean"] == pytest.approx(np.mean(expected), abs=1e-12)
    assert cell["precision_std"] == pytest.approx(np.std(expected, ddof=1), abs=1e-12)
    assert [(r["descriptor"], r["normalized"]) for r in rows["category"]] == list(R.ROWS)


def test_the_vfh_diagnostics_equal_brute_force_sums() -> None:
    rng = np.random.default_rng(2)
    Q, T = rng.gamma(1.5, 1.0, size=(37, 9)), rng.gamma(1.5, 1.0, size=(11, 9))
    T[3, 2] = Q[5, 2]  # a tie between a query and a training value
    assert R._pairwise_l1_sum(Q, T) == pytest.approx(np.abs(Q[:, None, :] - T[None, :, :]).sum(), rel=1e-12)
    # On a small set: VFH's share and the own-instance-nearer shares of split 0, recomputed by
    # brute force over the whole test x training matrix.
    objects = np.repeat(np.array([f"c{c}_{i}" for c in range(3) for i in range(2)]), 20)
    categories = np.array([o.split("_")[0] for o in objects])
    X = rng.gamma(2.0, 1.0, size=(120, 564)) + np.repeat(rng.gamma(2.0, 1.0, size=(6, 564)), 20, axis=0)
    d = R._diagnose(X, objects, categories, seed=1, splits=2)
    train = R.split_views(objects, 1, 0)
    model = DominanceNN(normalize=True).fit(X[train], objects[train])
    Q, T = X[~train] * model.scale_, model.train_
    parts = np.abs(Q[:, None, :] - T[None, :, :])
    assert d["split0"]["normalized"]["l1_share_vfh"] == pytest.approx(parts[:, :, 256:].sum() / parts.sum(), rel=1e-12)
    same = objects[~train][:, None] == objects[train][None, :]
    rival = (categories[~train][:, None] == categories[train][None, :]) & ~same
    for name, cols in (("2d", slice(0, 256)), ("vfh", slice(256, None))):
        dist = parts[:, :, cols].sum(axis=2)
        want = np.mean(np.where(same, dist, np.inf).min(axis=1) < np.where(rival, dist, np.inf).min(axis=1))
        assert d["split0"]["normalized"]["own_instance_nearer_than_category_rivals"][name] == pytest.approx(want, abs=1e-12)
    assert d["splits"] == 2 and 0.0 <= d["vfh_alone"]["instance"]["raw"] <= 1.0


def test_a_small_run_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "rec"
    code = cli.main(["reproduce", "recognition", "--out", str(out), "--instances", "1", "--turn-step", "180", "--splits", "2"])
    assert code == cli.EXIT_OK, capsys.readouterr().err
    report = json.loads((out / "report.json").read_text())
    assert report["set"]["views"] == 11 * 3 * 2
    assert [(r["descriptor"], r["normalized"]) for r in report["rows"]] == list(R.ROWS)
    assert all(0.0 <= r["precision_mean"] <= 1.0 for r in report["rows"] + report["category_rows"])
    assert report["localisation"]["found_fraction"] >= 0.9
    assert report["localisation"]["mean_iou_hd"] >= 0.7
    for name in ("report.md", "confusion.png", "misrecognised.png"):
        assert (out / name).stat().st_size > 1000, name
    assert "| 2D+3D | yes |" in (out / "report.md").read_text() and "| 91.55 % |" in (out / "report.md").read_text()
    assert set(report["vfh_diagnostics"]) == {"splits", "vfh_alone", "split0"}
    assert "| VFH alone, instance level |" in (out / "report.md").read_text()
