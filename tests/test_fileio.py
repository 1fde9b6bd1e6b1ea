"""Atomic writes, staged folders and writer locks (hauq_env.fileio)."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from hauq_env.fileio import (
    TEMP_MARK,
    FolderLock,
    LockedError,
    atomic_save,
    atomic_write_json,
    atomic_write_text,
    lock_holder,
    remove_partials,
    sha256_file,
    staged_folder,
)


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "summary.json"
    atomic_write_json(path, {"a": 1})

    def broken(tmp):
        tmp.write_text('{"a": 2, "trunc')
        raise RuntimeError("killed mid-write")

    with pytest.raises(RuntimeError, match="killed"):
        atomic_save(path, broken)
    assert path.read_text() == '{\n  "a": 1\n}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_the_writer_sees_a_temporary_name_with_the_final_suffix(tmp_path):
    seen = []
    atomic_save(tmp_path / "model.zip", lambda tmp: (seen.append(tmp), tmp.write_bytes(b"z")))
    assert seen[0].suffix == ".zip" and seen[0].parent == tmp_path
    assert TEMP_MARK in seen[0].name and not seen[0].exists()
    assert (tmp_path / "model.zip").read_bytes() == b"z"
    assert oct((tmp_path / "model.zip").stat().st_mode & 0o777) != "0o600"


def test_a_staged_folder_appears_whole_or_not_at_all(tmp_path):
    final = tmp_path / "results"
    with pytest.raises(RuntimeError), staged_folder(final) as stage:
        (stage / "summary.json").write_text("{}")
        raise RuntimeError("interrupted")
    assert not final.exists() and list(tmp_path.iterdir()) == []
    with staged_folder(final) as stage:
        (stage / "a.txt").write_text("new")
        assert not final.exists()
    assert (final / "a.txt").read_text() == "new"
    with pytest.raises(FileExistsError):
        with staged_folder(final):
            pass
    with staged_folder(final, replace=True) as stage:
        (stage / "b.txt").write_text("newer")
        assert (final / "a.txt").exists()  # the old folder stays until the new one is whole
    assert sorted(p.name for p in final.iterdir()) == ["b.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


def test_partials_of_an_interrupted_write_are_removed(tmp_path):
    final = tmp_path / "out"
    stage = tmp_path / f".out{TEMP_MARK}abc"
    stage.mkdir()
    (tmp_path / f".out.json{TEMP_MARK}x").write_text("")
    (tmp_path / "other").mkdir()
    assert len(remove_partials(final)) == 2
    assert [p.name for p in tmp_path.iterdir()] == ["other"]


def test_a_live_lock_refuses_a_second_writer_and_a_stale_one_is_taken_over(tmp_path):
    with FolderLock(tmp_path):
        with pytest.raises(LockedError, match=f"being written by process {os.getpid()}"):
            FolderLock(tmp_path).acquire()
    assert not (tmp_path / ".lock").exists()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    (tmp_path / ".lock").write_text(dead + "\n")
    with FolderLock(tmp_path) as lock:
        assert lock.path.read_text().strip() == str(os.getpid())


def test_sha256_of_a_file(tmp_path):
    atomic_write_text(tmp_path / "x", "abc")
    assert sha256_file(tmp_path / "x") == (
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad")


_RACER = """
import os, sys, time
from hauq_env.fileio import FolderLock, LockedError
folder, marker, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
while not os.path.exists(os.path.join(folder, "go")):
    time.sleep(0.001)
held = clashes = 0
for _ in range(rounds):
    try:
        lock = FolderLock(folder)
        lock.TRIES = 1
        lock.acquire()
    except LockedError:
        continue
    held += 1
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)  # only the holder
        os.close(fd)
        time.sleep(0.0005)
        os.unlink(marker)
    except FileExistsError:
        clashes += 1
    lock.release()
print(held, clashes)
"""


def test_two_processes_never_hold_the_lock_at_once(tmp_path):
    """300 rounds each of two processes racing for one folder's lock (a stale lock file of
    a dead process at the start): the holder alone may create the marker file."""
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    (tmp_path / ".lock").write_text(dead + "\n")
    procs = [subprocess.Popen([sys.executable, "-c", _RACER, str(tmp_path),
                               str(tmp_path / "marker"), "300"], stdout=subprocess.PIPE,
                              text=True) for _ in range(2)]
    time.sleep(1.0)
    (tmp_path / "go").write_text("")
    results = [tuple(map(int, p.communicate(timeout=120)[0].split())) for p in procs]
    assert all(clashes == 0 for _, clashes in results), results
    assert all(held > 0 for held, _ in results), results  # both took it, in turn


def test_a_lock_file_naming_a_live_unrelated_process_blocks_nothing(tmp_path):
    """The pid in a lock file left by a killed writer may be reused by another process
    (here: pid 1); only an OS lock held by a live writer blocks."""
    (tmp_path / ".lock").write_text("1\n")
    with FolderLock(tmp_path) as lock:
        assert lock.path.read_text().strip() == str(os.getpid())
        assert lock_holder(lock.path) == os.getpid()
    assert lock_holder(tmp_path / ".lock") is None
    killed = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from hauq_env.fileio import FolderLock; "
        f"FolderLock({str(tmp_path)!r}).acquire(); print('held', flush=True); time.sleep(60)")],
        stdout=subprocess.PIPE, text=True)
    assert killed.stdout.readline().strip() == "held"
    with pytest.raises(LockedError, match=f"process {killed.pid}"):
        FolderLock(tmp_path).acquire()
    killed.kill()
    killed.wait()
    with FolderLock(tmp_path):  # what SIGKILL left behind blocks nothing
        pass
