"""`afford bench perception`: the command on a small frame, and the harness on stand-in kernels
(threads passed where a kernel takes them, vfh timed alone, a failing case failing the bench,
targets read)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import afford
import afford.bench
from afford.bench import PERCEPTION_CASES, bench_perception, render


def _afford(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "afford", *args], capture_output=True, text=True, check=False)


def test_bench_perception_runs_on_a_small_frame(tmp_path: Path) -> None:
    path = tmp_path / "perception.json"
    result = _afford("bench", "perception", "--repeats", "1", "--width", "160", "--height", "120", "--json", str(path))
    assert result.returncode == 0, result.stderr
    r = json.loads(path.read_text())
    assert r["bench"] == "perception" and (r["width"], r["height"]) == (160, 120)
    timed = {key.rsplit("_threads_", 1)[0] for key in r["afford"]}
    assert timed == set(PERCEPTION_CASES)  # every case runs: the kernels all exist
    for s in r["afford"].values():
        assert s["repeats"] == 1 and s["median_ms"] > 0
    inputs = r["inputs"]
    assert 0 < inputs["largest_object_points"] <= inputs["off_plane_points"] < inputs["frame_points"] <= 160 * 120
    assert 0 < inputs["voxel_points"] <= inputs["frame_points"] and inputs["crop_px"] == 120
    assert f"frame points {inputs['frame_points']}, off plane points {inputs['off_plane_points']}" in result.stdout
    assert f"largest object points {inputs['largest_object_points']}" in result.stdout
    assert all(t["measured"] is None for t in r["targets"])  # targets are for 640 x 480 only
    assert [t["target"] for t in r["targets"]] == [t.describe() for t in afford.bench.TARGETS if t.bench == "perception"]
    assert "peers: --peers compares with Open3D" in result.stdout
    assert "bench perception: standard tabletop, 160 x 120 Kinect frame" in result.stdout


# --- the harness on stand-ins ----------------------------------------------------------------


class _Frame:
    def __init__(self, width: int, height: int) -> None:
        v, u = np.mgrid[0:height, 0:width]
        z = np.where(v < height // 2, 2.0, 1.0)  # two "planes" by depth; a block in the middle
        z[height // 2 - 5 : height // 2 + 5, width // 2 - 5 : width // 2 + 5] = 0.8
        self.depth = z.astype(np.float32)
        self.rgb = np.zeros((height, width, 3), dtype=np.uint8)
        self._points = np.stack([(u - width / 2) * z / 500, (v - height / 2) * z / 500, z], axis=-1).reshape(-1, 3)

    def points(self) -> np.ndarray:
        return self._points


class _Kinect:
    def __init__(self, *, intrinsics: tuple[int, int, float, float, float, float] | None = None) -> None:
        self.size = (640, 480) if intrinsics is None else (intrinsics[0], intrinsics[1])

    def render(self, scene: object, *, position: object, rotation: object, threads: int | None = None) -> _Frame:
        _CALLS.append(("render", threads))
        return _Frame(*self.size)


class _Rig:
    def __init__(self, kinect: object, color: object) -> None:
        pass

    def project_box(self, u0: int, v0: int, u1: int, v1: int, depth_m: float) -> tuple[int, int, int, int]:
        return (2 * u0, 2 * v0, 2 * u1, 2 * v1)


_CALLS: list[tuple[str, int | None]] = []


def _segment_planes(points: np.ndarray, *, distance_m: float, seed: int, threads: int | None = None) -> list[Any]:
    _CALLS.append(("segment_planes", threads))
    z = points[:, 2]
    return [(np.array([0.0, 0.0, 1.0, -d]), np.flatnonzero(z == d)) for d in (2.0, 1.0)]


def _euclidean_clusters(points: np.ndarray, *, tolerance_m: float, min_size: int, max_size: int,
                        threads: int | None = None) -> list[np.ndarray]:
    _CALLS.append(("euclidean_clusters", threads))
    return [np.arange(points.shape[0])]


def _normals(points: np.ndarray, k: int | None = None, radius_m: float | None = None,
             organised: tuple[int, int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    # an organised call's rows must be the frame's pixels, one per row
    assert organised is None or organised[0] * organised[1] == points.shape[0]
    _CALLS.append(("normals", None))  # no `threads`
    return np.tile([0.0, 0.0, -1.0], (points.shape[0], 1)), np.zeros(points.shape[0])


def _voxel_downsample(points: np.ndarray, voxel_m: float) -> np.ndarray:
    return np.unique(np.floor(points / voxel_m), axis=0) * voxel_m


def _fpfh(points: np.ndarray, normals: np.ndarray, *, radius_m: float, threads: int | None = None) -> np.ndarray:
    assert normals.shape == points.shape
    _CALLS.append(("fpfh", threads))
    return np.zeros((points.shape[0], 33))


def _vfh(points: np.ndarray, normals: np.ndarray, *, viewpoint: object) -> np.ndarray:
    assert normals.shape == points.shape
    _CALLS.append(("vfh", None))
    return np.zeros(308)


def _descriptor(crop: np.ndarray) -> np.ndarray:
    side = min(200, crop.shape[0])  # the centre crop: 200 x 200, or the frame's height if smaller
    assert crop.shape == (side, side, 3) and crop.dtype == np.uint8
    return np.zeros(256)


def _localise(kinect_frame: _Frame, rig: _Rig, *, threads: int | None = None) -> list[Any]:
    assert isinstance(kinect_frame, _Frame) and isinstance(rig, _Rig)  # the bench's frame and rig
    _CALLS.append(("localise", threads))
    return []


def _stand_ins(monkeypatch: pytest.MonkeyPatch) -> None:
    import afford.tabletop

    monkeypatch.setattr(afford.tabletop, "localise", _localise)
    for name, value in [("KinectCamera", _Kinect), ("ColorCamera", lambda: None), ("CameraRig", _Rig),
                        ("look_at", lambda eye, target: (eye, np.eye(3)))]:
        monkeypatch.setattr(afford, name, value, raising=False)
    monkeypatch.setattr(afford.Scene, "standard_tabletop", classmethod(lambda cls: cls(objects=[])), raising=False)
    for name, value in [("segment_planes", _segment_planes), ("euclidean_clusters", _euclidean_clusters),
                        ("normals", _normals), ("voxel_downsample", _voxel_downsample), ("fpfh", _fpfh), ("vfh", _vfh)]:
        monkeypatch.setattr(afford.cloud, name, value, raising=False)
    monkeypatch.setattr(afford.image, "descriptor_2d", _descriptor, raising=False)


def test_the_harness_times_every_case_and_passes_threads(monkeypatch: pytest.MonkeyPatch) -> None:
    _stand_ins(monkeypatch)
    _CALLS.clear()
    r = bench_perception(repeats=2, progress=False)
    cores = r["cores"]
    counts = sorted({1, cores})
    for case in ("frame", "ransac", "clusters", "fpfh", "localisation"):
        assert [k for k in r["afford"] if k.startswith(case + "_threads_")] == [f"{case}_threads_{n}" for n in counts]
    for case in ("normals", "vfh", "descriptor_2d"):  # no `threads`: timed once, as they are
        assert [k for k in r["afford"] if k.startswith(case + "_threads_")] == [f"{case}_threads_default"]
    assert ("segment_planes", 1) in _CALLS and ("fpfh", cores) in _CALLS and ("euclidean_clusters", cores) in _CALLS
    # The localisation case is the user's call on the bench's one frame: no render of its own
    # (the frame is rendered once for the inputs, then in the frame case: 1 warm-up + 2 repeats
    # per thread count).
    assert _CALLS.count(("localise", 1)) == 3 and _CALLS.count(("localise", cores)) == 3
    assert sum(1 for name, _ in _CALLS if name == "render") == 1 + 3 * len(counts)
    # vfh is timed alone: normals run twice while the inputs are made (the object's, the
    # voxels'), then only in the normals case (1 warm-up + 2 repeats), never per vfh call.
    assert _CALLS.count(("normals", None)) == 2 + 3 and _CALLS.count(("vfh", None)) == 3
    assert r["inputs"] == {"frame_points": 640 * 480, "off_plane_points": 100, "planes": 2, "clusters": 1,
                           "largest_object_points": 100, "voxel_points": r["inputs"]["voxel_points"], "crop_px": 200}
    by_metric = {t["metric"]: t for t in r["targets"]}
    assert by_metric["frame_threads_1"]["measured"] == r["afford"]["frame_threads_1"]["median_ms"]
    assert by_metric["normals_all_cores"]["measured"] == r["afford"]["normals_threads_default"]["median_ms"]
    assert by_metric["speedup_ransac"]["measured"] is None  # no --peers
    text = render(r)
    assert "| localisation | 1 |" in text and "target: VFH of one object, all cores <= 1 ms: met" in text
    assert "inputs: frame points 307200, off plane points 100, planes 2, clusters 1, largest object points 100" in text
    assert f"vfh: {PERCEPTION_CASES['vfh']}" in text


def test_open3d_runs_on_the_same_points(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("open3d", exc_type=ImportError)
    _stand_ins(monkeypatch)
    r = bench_perception(repeats=1, width=64, height=48, peers=True, progress=False)
    peers = r["peers"]
    for case in ("ransac", "clusters", "normals", "fpfh"):
        assert peers[case]["median_ms"] > 0 and peers[f"speedup_{case}"] > 0
    assert "open3d" in render(r)


def test_a_failing_case_fails_the_bench(monkeypatch: pytest.MonkeyPatch) -> None:
    _stand_ins(monkeypatch)

    def broken(points: np.ndarray, normals: np.ndarray, *, viewpoint: object) -> np.ndarray:
        raise ValueError("points: too few")

    monkeypatch.setattr(afford.cloud, "vfh", broken)
    with pytest.raises(RuntimeError, match=r"case 'vfh' failed \(threads=None\): ValueError: points: too few"):
        bench_perception(repeats=1, progress=False)


def test_a_frame_without_objects_stops_the_bench_naming_why(monkeypatch: pytest.MonkeyPatch) -> None:
    _stand_ins(monkeypatch)
    monkeypatch.setattr(afford.cloud, "euclidean_clusters", lambda points, **kwargs: [])
    with pytest.raises(RuntimeError, match="no off-plane cluster"):
        bench_perception(repeats=1, progress=False)
