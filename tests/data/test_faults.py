"""Fault injection: every fault the store promises to survive, each followed by the recovery a
user would run, ending byte-identical to a clean run (README, "Reliability").

:data:`FAULTS` is the list the README's count is checked against. Small data: 40 episodes of
two objects, 10 per shard (a clean collection takes about a second).
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import multiprocessing
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

import afford
import afford._fs
import afford.exceptions
import afford.data
import afford.experiments.traversability
import afford.learn.protocol
from afford.cli import main as cli_main
from afford.collect import TraversabilityCollectConfig, collect_traversability
from afford.data import store

CONFIG = TraversabilityCollectConfig(episodes=40, seed=11, n_objects=2, shard_size=10)
SIGKILL_RUNS = 20
# The SIGKILL test's collection: the same four shards as CONFIG at half the episodes per shard,
# so its 20 kills, 5 resumes and two timed runs cost half as much (it was the suite's slowest test).
KILL_CONFIG = TraversabilityCollectConfig(episodes=20, seed=11, n_objects=2, shard_size=5)
README = Path(__file__).resolve().parents[2] / "README.md"

FAULTS: tuple[str, ...] = (
    "flipped byte in a shard",
    "truncated shard",
    "deleted shard",
    "torn last manifest line",
    "stray temporary file",
    "concurrent writer",
    "lock left by a killed writer",
    "SIGKILL at a random point of a run",
    "SIGINT (Ctrl-C) mid-collect",
    "SIGINT (Ctrl-C) inside the Rust batch call",
    "full disk (ENOSPC) mid-shard",
    "full disk (ENOSPC) mid-manifest-append",
    "read-only dataset directory",
    "parent directory that cannot be created",
    "file where the directory should be",
)
"""The faults this suite injects; SIGKILL is injected :data:`SIGKILL_RUNS` times."""


def digests(directory: Path) -> dict[str, str]:
    """sha256 of every file a dataset consists of (the lock file aside)."""
    files = [directory / store.CONFIG, directory / store.MANIFEST, *sorted((directory / store.SHARDS).iterdir())]
    return {str(p.relative_to(directory)): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}


@pytest.fixture(scope="module")
def clean(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("clean") / "dataset"
    collect_traversability(root, CONFIG, progress=False)
    return root


@pytest.fixture
def copy(clean: Path, tmp_path: Path) -> Path:
    out = tmp_path / "dataset"
    shutil.copytree(clean, out)
    return out


@pytest.fixture(scope="module")
def clean_kill(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("clean-kill") / "dataset"
    collect_traversability(root, KILL_CONFIG, progress=False)
    return root


def resume(directory: Path, config: TraversabilityCollectConfig = CONFIG) -> list[str]:
    """The user's recovery: the same collect command again. Returns its notes."""
    notes: list[str] = []
    collect_traversability(directory, config, progress=False, note=notes.append)
    return notes


# ---------------------------------------------------------------------------------------------
# damaged shards and manifests


def test_flipped_byte_is_named_on_open_and_by_verify_and_repaired(copy: Path, clean: Path, capsys: pytest.CaptureFixture[str]) -> None:
    shard = copy / "shards" / "000001.parquet"
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0x40
    shard.write_bytes(bytes(data))
    expected = store.committed_shards(copy)[1].sha256
    found = hashlib.sha256(bytes(data)).hexdigest()
    with pytest.raises(afford.exceptions.CorruptShardError) as info:
        afford.data.open(copy)
    message = str(info.value)
    assert "000001.parquet" in message and expected in message and found in message
    assert "hash mismatch" in message and "afford collect traversability --out" in message and "--seed 11" in message
    # afford data verify: one line for the bad shard, a non-zero exit status.
    assert cli_main(["data", "verify", str(copy)]) == 5  # the CLI's dataset-error code
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{shard}: hash mismatch; expected sha256 {expected}, found {found}")
    assert captured.err.startswith("1 bad of 4 committed shard(s); repair with: afford collect traversability")
    notes = resume(copy)
    assert notes == [f"repaired: shard 000001 was hash mismatch at {shard}; regenerated"]
    assert digests(copy) == digests(clean)
    assert cli_main(["data", "verify", str(copy)]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and "4 shard(s), 40 rows, all match the manifest" in captured.err


def test_truncated_shard_is_named_and_repaired(copy: Path, clean: Path) -> None:
    shard = copy / "shards" / "000002.parquet"
    size = shard.stat().st_size
    with shard.open("r+b") as f:
        f.truncate(size // 3)
    with pytest.raises(afford.exceptions.CorruptShardError, match=rf"000002.parquet: truncated; {size // 3} of {size} bytes"):
        afford.data.open(copy)
    # Without the hash check the reader still names the shard rather than pyarrow's error.
    with pytest.raises(afford.exceptions.CorruptShardError, match=r"000002.parquet: unreadable; not Parquet"):
        afford.data.open(copy, verify=False)
    problems = afford.data.verify(copy)
    assert [(p.shard_id, p.reason) for p in problems] == [(2, "truncated")]
    assert resume(copy)[0].startswith("repaired: shard 000002 was truncated")
    assert digests(copy) == digests(clean)


def test_deleted_shard_is_named_and_regenerated(copy: Path, clean: Path) -> None:
    (copy / "shards" / "000000.parquet").unlink()
    with pytest.raises(afford.exceptions.CorruptShardError, match=r"000000.parquet: missing"):
        afford.data.open(copy)
    assert resume(copy)[0].startswith("repaired: shard 000000 was missing")
    assert digests(copy) == digests(clean)


def test_torn_manifest_line_is_ignored_by_readers_and_dropped_by_the_writer(copy: Path, clean: Path) -> None:
    manifest = copy / "manifest.jsonl"
    lines = manifest.read_text().splitlines(keepends=True)
    torn = "".join(lines[:3]) + lines[3][:37]  # the last append cut short by a power cut
    manifest.write_text(torn)
    assert sorted(afford.data.committed_shards(copy)) == [0, 1, 2]
    assert len(afford.data.open(copy)) == 30  # readers see the committed shards only
    assert manifest.read_text() == torn  # and never write
    assert [p.reason for p in afford.data.verify(copy)] == ["torn manifest line"]
    assert resume(copy) == [f"repaired: manifest was torn manifest line at {manifest}; regenerated"]
    assert digests(copy) == digests(clean)


def test_stray_temporary_files_are_removed(copy: Path, clean: Path) -> None:
    (copy / "shards" / "000002.parquet.tmp").write_bytes(b"PAR1 half a shard")
    (copy / f"manifest.jsonl.{os.getpid() + 1}.tmp").write_text('{"shard_id"')
    notes = resume(copy)
    assert len(notes) == 1 and notes[0].startswith("removed 2 temporary file(s)")
    assert digests(copy) == digests(clean)
    assert not list(copy.rglob("*.tmp"))


# ---------------------------------------------------------------------------------------------
# writers: the lock, kills, Ctrl-C


_HOLD_LOCK = """
import sys
from afford.collect import TraversabilityCollectConfig
from afford.data import store
config = TraversabilityCollectConfig(episodes={episodes}, seed={seed}, n_objects={n_objects}, shard_size={shard_size})
with store.DatasetWriter(sys.argv[1], config.to_toml()):
    print("ready", flush=True)
    sys.stdin.readline()
"""


def test_a_second_writer_fails_at_once_naming_the_directory_and_the_pid(copy: Path, clean: Path) -> None:
    code = _HOLD_LOCK.format(episodes=CONFIG.episodes, seed=CONFIG.seed, n_objects=CONFIG.n_objects, shard_size=CONFIG.shard_size)
    holder = subprocess.Popen([sys.executable, "-c", code, str(copy)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "ready"
        start = time.monotonic()
        with pytest.raises(afford.exceptions.DatasetLockedError) as info:
            collect_traversability(copy, CONFIG, progress=False)
        assert time.monotonic() - start < 5  # at once, not after waiting
        assert str(copy) in str(info.value) and f"pid {holder.pid}" in str(info.value)
        # Readers are never blocked.
        assert len(afford.data.open(copy)) == 40
    finally:
        holder.communicate("\n", timeout=60)
    assert digests(copy) == digests(clean)


def test_two_writers_started_at_once_on_a_new_directory(tmp_path: Path, clean: Path) -> None:
    out = tmp_path / "new"
    command = [sys.executable, "-m", "afford", "collect", "traversability", "--out", str(out), *_flags()]
    runs = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = [(p.communicate(timeout=120)[1], p.returncode) for p in runs]
    results = [(code, err) for err, code in results]
    codes = sorted(code for code, _ in results)
    assert codes[0] == 0 and codes[1] != 0, results
    loser = next(err for code, err in results if code != 0)
    assert "being written by pid" in loser and "Traceback" not in loser
    assert digests(out) == digests(clean)


def _flags() -> list[str]:
    return ["--episodes", str(CONFIG.episodes), "--seed", str(CONFIG.seed), "--objects", str(CONFIG.n_objects), "--shard-size", str(CONFIG.shard_size), "--workers", "1"]


def test_a_lock_left_by_a_killed_writer_does_not_block(copy: Path, clean: Path) -> None:
    (copy / "shards" / "000001.parquet").unlink()
    code = _HOLD_LOCK.format(episodes=CONFIG.episodes, seed=CONFIG.seed, n_objects=CONFIG.n_objects, shard_size=CONFIG.shard_size)
    holder = subprocess.Popen([sys.executable, "-c", code, str(copy)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert holder.stdout is not None and holder.stdout.readline().strip() == "ready"
    holder.kill()  # SIGKILL while it holds the lock
    holder.communicate()
    assert (copy / store.LOCK).read_text().strip() == str(holder.pid)  # the stale pid stays
    resume(copy)
    assert digests(copy) == digests(clean)


def test_sigkill_at_random_points_then_rerun_is_byte_identical(tmp_path: Path, clean_kill: Path) -> None:
    """:data:`SIGKILL_RUNS` SIGKILLs of a collection at seeded random times over a whole run
    (directory creation, lock, config, shards, manifest appends); after each, or after
    several, the same collection completes byte-identically."""
    # Writers forked from a server that has imported afford start in milliseconds, so that
    # the kill times spread over the run itself rather than over Python's start-up.
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["afford.collect"])
    rng = random.Random(17)

    def uninterrupted_run_s(directory: Path) -> float:
        writer = context.Process(target=collect_traversability, args=(directory, KILL_CONFIG), kwargs={"workers": 1, "progress": False})
        started = time.perf_counter()
        writer.start()
        writer.join()
        assert writer.exitcode == 0
        return time.perf_counter() - started

    # The kill times span one whole run as measured here and now (the first run also starts
    # the fork server), so they land across the run on a fast machine and a loaded one alike.
    uninterrupted_run_s(tmp_path / "warm-up")
    run_s = uninterrupted_run_s(tmp_path / "timed")
    out = tmp_path / "killed"
    stages = []
    for i in range(SIGKILL_RUNS):
        if i % 4 == 0 and out.exists():
            # Every fourth kill starts from nothing again, so that kills also land in the
            # first moments of a dataset's life; the others resume the killed one.
            shutil.rmtree(out)
        writer = context.Process(target=collect_traversability, args=(out, KILL_CONFIG), kwargs={"workers": 1, "progress": False})
        writer.start()
        time.sleep(rng.uniform(0.0, run_s))
        writer.kill()
        writer.join()
        stages.append(len(store.committed_shards(out)) if (out / store.CONFIG).exists() else -1)
        if i % 4 == 3:
            resume(out, KILL_CONFIG)
            assert digests(out) == digests(clean_kill), f"kill {i}: {stages}"
    # The kills landed at different stages of a run, not all before the first or after the last shard.
    assert len(set(stages)) >= 3, stages


_INTERRUPTIBLE = """
import sys, time
from afford import _core
print("start", flush=True)
try:
    _core.collect_traversability(list(range(400)), root_seed=1, n_objects=2, threads=1)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(130)
"""


def test_ctrl_c_inside_the_rust_batch_call_is_keyboard_interrupt_at_once() -> None:
    # 400 episodes on one thread take about 15 s: the interrupt must not wait for them.
    process = subprocess.Popen([sys.executable, "-c", _INTERRUPTIBLE], stdout=subprocess.PIPE, text=True)
    assert process.stdout is not None and process.stdout.readline().strip() == "start"
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    start = time.monotonic()
    output, _ = process.communicate(timeout=60)
    assert process.returncode == 130 and "KeyboardInterrupt" in output
    assert time.monotonic() - start < 2.0  # the episode in flight, not the whole batch


def test_ctrl_c_mid_collect_leaves_resumable_state(tmp_path: Path, clean: Path) -> None:
    out = tmp_path / "interrupted"
    command = [sys.executable, "-m", "afford", "collect", "traversability", "--out", str(out), *_flags()]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (out / store.MANIFEST).exists() and time.monotonic() < deadline:
        time.sleep(0.01)
    process.send_signal(signal.SIGINT)  # after the first shard, during the second
    _, err = process.communicate(timeout=60)
    # KeyboardInterrupt semantics: killed by SIGINT (-2), or the CLI's documented 130.
    assert process.returncode in (-signal.SIGINT, 130), err
    committed = store.committed_shards(out)
    assert 1 <= len(committed) < 4 and afford.data.verify(out) == []
    assert not list(out.rglob("*.tmp"))
    subprocess.run(command, check=True, capture_output=True)  # the same command resumes
    assert digests(out) == digests(clean)


# ---------------------------------------------------------------------------------------------
# filesystem faults


def _enospc_after(limit: int) -> Callable[[int, memoryview], int]:
    """A write seam that accepts ``limit`` bytes in all, then fails like a full disk."""
    state = {"left": limit}

    def write(fd: int, data: memoryview) -> int:
        if state["left"] <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        n = os.write(fd, data[: state["left"]])
        state["left"] -= n
        return n

    return write


def test_full_disk_mid_shard_commits_nothing_torn(tmp_path: Path, clean: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "full"
    # Room for the config and a bit more than one shard: the second shard's write fails.
    first = (clean / "shards" / "000000.parquet").stat().st_size
    monkeypatch.setattr(afford._fs, "_write_chunk", _enospc_after(first + 3000))
    with pytest.raises(afford.exceptions.StorageError) as info:
        collect_traversability(out, CONFIG, progress=False)
    assert info.value.errno == errno.ENOSPC and "disk is full" in str(info.value)
    assert "000001.parquet" in str(info.value)
    assert sorted(store.committed_shards(out)) == [0]
    assert not list(out.rglob("*.tmp"))  # the partial shard was removed
    assert afford.data.verify(out) == []
    monkeypatch.undo()  # the user frees space and reruns
    resume(out)
    assert digests(out) == digests(clean)


def test_full_disk_mid_manifest_append_leaves_a_torn_line_that_is_repaired(tmp_path: Path, clean: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "full"
    config_bytes = (clean / "config.toml").stat().st_size
    shard_bytes = (clean / "shards" / "000000.parquet").stat().st_size
    monkeypatch.setattr(afford._fs, "_write_chunk", _enospc_after(config_bytes + shard_bytes + 50))
    with pytest.raises(afford.exceptions.StorageError, match="manifest.jsonl"):
        collect_traversability(out, CONFIG, progress=False)
    assert not (out / "manifest.jsonl").read_text().endswith("\n")
    assert store.committed_shards(out) == {}
    monkeypatch.undo()
    assert resume(out)[0].startswith("repaired: manifest was torn manifest line")
    assert digests(out) == digests(clean)


def test_full_disk_on_a_real_small_tmpfs(tmp_path: Path, clean: Path) -> None:
    mount = tmp_path / "tiny"
    mount.mkdir()
    size_kb = (clean / "shards" / "000000.parquet").stat().st_size // 1024 + 60
    if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_kb}k", "tmpfs", str(mount)], capture_output=True).returncode:
        pytest.skip("cannot mount a tmpfs here (not root?); the injected ENOSPC tests cover this")
    try:
        out = mount / "dataset"
        with pytest.raises(afford.exceptions.StorageError) as info:
            collect_traversability(out, CONFIG, progress=False)
        assert info.value.errno == errno.ENOSPC
        assert afford.data.verify(out) == [] and not list(out.rglob("*.tmp"))
        committed = sorted(store.committed_shards(out))
        assert committed and committed == list(range(len(committed)))
        # The user moves the dataset somewhere with room and reruns.
        moved = tmp_path / "moved"
        shutil.copytree(out, moved)
        resume(moved)
        assert digests(moved) == digests(clean)
    finally:
        subprocess.run(["umount", str(mount)], check=True)


@contextlib.contextmanager
def _read_only(path: Path) -> Iterator[str]:
    """Makes ``path`` read-only for root too: ``chattr +i`` (immutable) if the filesystem
    supports it, else yields nothing and the caller injects EROFS."""
    if subprocess.run(["chattr", "+i", str(path)], capture_output=True).returncode == 0:
        try:
            yield "chattr"
        finally:
            subprocess.run(["chattr", "-i", str(path)], check=True)
    else:
        yield "injected"


def test_read_only_directory_is_a_storage_error_then_recovers(copy: Path, clean: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (copy / "shards" / "000003.parquet").unlink()  # something to repair, so the writer must write
    with _read_only(copy / "shards") as how:
        if how == "injected":
            real_open = os.open

            def refusing_open(path: str | os.PathLike[str], flags: int, *args: int) -> int:
                if str(path).startswith(str(copy / "shards")) and flags & (os.O_WRONLY | os.O_RDWR):
                    raise OSError(errno.EROFS, os.strerror(errno.EROFS))
                return real_open(path, flags, *args)

            monkeypatch.setattr(afford._fs.os, "open", refusing_open)
        with pytest.raises(afford.exceptions.StorageError) as info:
            collect_traversability(copy, CONFIG, progress=False)
        assert "000003.parquet" in str(info.value)
        assert info.value.errno in (errno.EPERM, errno.EACCES, errno.EROFS)
        monkeypatch.undo()
    # Once the directory is writable again, the same command repairs it.
    resume(copy)
    assert digests(copy) == digests(clean)


def test_parent_that_cannot_be_created_and_a_file_in_the_way(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    afile = tmp_path / "afile"
    afile.write_text("not a directory")
    with pytest.raises(afford.exceptions.StorageError) as info:
        collect_traversability(afile / "sub" / "dataset", CONFIG, progress=False)
    assert info.value.errno == errno.ENOTDIR and str(afile / "sub" / "dataset") in str(info.value)
    with pytest.raises(afford.exceptions.StorageError) as info:
        collect_traversability(afile, CONFIG, progress=False)
    assert info.value.errno == errno.EEXIST and "exists and is not a directory" in str(info.value)
    assert afile.read_text() == "not a directory"
    # Reports and models: the same error for their output directories.
    from afford.experiments._common import write_json

    with pytest.raises(afford.exceptions.StorageError, match="report.json"):
        write_json(afile / "report.json", {"a": 1})
    model = afford.learn.protocol.TraversabilityModel({}, np.zeros((0, afford.features.N_FEATURES)))
    with pytest.raises(afford.exceptions.StorageError, match=re.escape(str(afile / "model"))):
        model.save(afile / "model")
    with pytest.raises(afford.exceptions.StorageError, match="out ="):
        afford.experiments.traversability.run_traversability(afile / "run", episodes=10, progress=False)
    # The CLI: one line, no traceback.
    assert cli_main(["collect", "traversability", "--out", str(afile), "--episodes", "1"]) != 0
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and str(afile) in err


# ---------------------------------------------------------------------------------------------
# the README's count


def test_readme_counts_the_faults_of_this_suite() -> None:
    text = " ".join(README.read_text().split())
    match = re.search(r"tries (\d+) kinds of fault \((\d+) injections\) and survives all of them", text)
    assert match, "README's Reliability section must state the fault count"
    assert int(match.group(1)) == len(FAULTS)
    assert int(match.group(2)) == len(FAULTS) - 1 + SIGKILL_RUNS
    for fault in FAULTS:
        assert fault in text, f"README's Reliability section does not list {fault!r}"
