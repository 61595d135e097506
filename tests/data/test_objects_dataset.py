"""The object-views dataset (`afford collect objects`): schema, localisation, determinism, resume."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from afford import cli
from afford.collect import ObjectsCollectConfig, collect_objects, observe_view
from afford.data import objects as objects_data
from afford.data import store
from afford.exceptions import InvalidParameterError

# One view per instance (one elevation, one turntable angle): 11 views, a shard each.
TINY = ObjectsCollectConfig(seed=3, instances=1, turn_step_deg=360.0, elevations_deg=(45.0,))
README = Path(__file__).resolve().parents[2] / "README.md"


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("objects") / "views"
    collect_objects(root, TINY, progress=False)
    return root


def _digests(root: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((root / "shards").glob("*.parquet"))}


def test_every_category_is_found_and_its_hd_box_overlaps_the_truth(dataset: Path) -> None:
    views = objects_data.open(dataset)
    assert len(views) == 11 and views.descriptors.shape == (11, objects_data.DESCRIPTOR_WIDTH)
    assert np.isfinite(views.descriptors).all()
    table = views.table
    assert table.column("found").to_pylist() == [True] * 11
    ious = np.array(table.column("iou_hd").to_pylist())
    assert (ious >= 0.6).all(), ious
    # The 2D part of each descriptor is frequencies (HSV histograms sum to 1 each), the VFH part
    # PCL's percentages: the two halves are where the schema says.
    hue = views.descriptors[:, :64]
    np.testing.assert_allclose(hue.sum(axis=1), 1.0, atol=1e-9)
    assert len(set(views.objects)) == 11


def test_the_schema_is_the_documented_one(dataset: Path) -> None:
    schema = pq.read_schema(dataset / "shards" / "000000.parquet")
    assert schema.names == [c.name for c in objects_data.COLUMNS]
    assert schema.metadata[b"afford.dataset_kind"] == b"objects"
    section = README.read_text()
    section = section[section.index("**objects**"):section.index("#### Reliability")]
    for column in objects_data.COLUMNS:
        row = re.search(rf"^\| `{re.escape(column.name)}` \| `([^|`]+)` \| ([^|]*?) ?\|", section, re.M)
        assert row, f"README does not document {column.name}"
        assert row.group(1) == column.dtype and row.group(2) == column.unit, column.name


def test_a_view_is_the_same_on_one_or_two_threads() -> None:
    view = TINY.views()[4]
    one = observe_view(view, TINY, threads=1)
    two = observe_view(view, TINY, threads=2)
    assert one["descriptor"].tobytes() == two["descriptor"].tobytes()
    assert (one["kinect_box"], one["hd_box"], one["n_points"]) == (two["kinect_box"], two["hd_box"], two["n_points"])


def test_a_candidate_wholly_off_the_hd_image_is_passed_over(monkeypatch: pytest.MonkeyPatch) -> None:
    # The Kinect sees wider than the HD camera: a candidate whose HD box misses the HD image has
    # no crop, so the view takes the next nearest candidate, or is "not found" with none left
    # (it used to raise from hd_window).
    from dataclasses import replace

    from afford import tabletop

    view = TINY.views()[4]
    real = tabletop.localise
    want = observe_view(view, TINY, threads=1)
    off = (5000.0, 5000.0, 5100.0, 5100.0)

    def with_an_off_image_twin(*args, **kwargs):
        found = real(*args, **kwargs)
        # A copy of the object nearer the turntable axis than it, but off the HD image.
        return [replace(found[0], hd_box=off)] + found

    monkeypatch.setattr(tabletop, "localise", with_an_off_image_twin)
    got = observe_view(view, TINY, threads=1)
    assert got["candidates"] == want["candidates"] + 1
    assert got["descriptor"].tobytes() == want["descriptor"].tobytes() and got["hd_box"] == want["hd_box"]
    monkeypatch.setattr(tabletop, "localise", lambda *a, **k: [replace(o, hd_box=off) for o in real(*a, **k)])
    none = observe_view(view, TINY, threads=1)
    assert none["found"] is False and none["descriptor"] is None and none["candidates"] == want["candidates"]


def test_a_deleted_shard_is_regenerated_byte_for_byte(dataset: Path, tmp_path: Path) -> None:
    import shutil

    copy = tmp_path / "views"
    shutil.copytree(dataset, copy)
    before = _digests(copy)
    (copy / "shards" / "000003.parquet").unlink()
    notes: list[str] = []
    collect_objects(copy, TINY, progress=False, note=notes.append)
    assert _digests(copy) == before
    assert any("000003" in n for n in notes)
    assert store.verify(copy) == []


def test_another_config_in_the_same_directory_is_refused(dataset: Path) -> None:
    from afford.exceptions import DatasetError

    with pytest.raises(DatasetError, match="seed"):
        collect_objects(dataset, ObjectsCollectConfig(seed=4, instances=1, turn_step_deg=360.0, elevations_deg=(45.0,)), progress=False)


@pytest.mark.parametrize(
    ("config", "name"),
    [
        (ObjectsCollectConfig(turn_step_deg=7.0), "turn_step_deg"),
        (ObjectsCollectConfig(instances=0), "instances"),
        (ObjectsCollectConfig(elevations_deg=(90.0,)), "elevations_deg"),
        (ObjectsCollectConfig(seed=-1), "seed"),
    ],
)
def test_bad_configs_name_the_field(config: ObjectsCollectConfig, name: str) -> None:
    with pytest.raises(InvalidParameterError, match=name):
        config.validate()


def test_the_cli_refuses_a_bad_turn_step_and_creates_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "views"
    assert cli.main(["collect", "objects", "--out", str(out), "--turn-step", "7"]) == cli.EXIT_INPUT
    assert "turn_step_deg = 7.0" in capsys.readouterr().err
    assert not out.exists()
