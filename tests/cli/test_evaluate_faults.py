"""evaluate.py under faults: a results folder is complete (with its manifest) or absent,
whenever the process is killed; an existing folder is never overwritten without --force;
a second writer of the same folder is refused."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from hauq_env.fileio import FolderLock, sha256_file

ROOT = Path(__file__).resolve().parents[2]
ARGS = ("--policy", "pid", "dob", "--episodes", "3", "--no-progress")


def _cmd(out: Path, *extra: str) -> list[str]:
    return [sys.executable, str(ROOT / "evaluate.py"), *ARGS, "--out", str(out), *extra]


def _complete(out: Path) -> bool:
    manifest = json.loads((out / "manifest.json").read_text())
    return all(sha256_file(out / f) == h for f, h in manifest["files"].items())


def test_a_kill_at_any_moment_leaves_the_folder_complete_or_absent(tmp_path):
    outcomes = []
    for k, delay in enumerate((0.5, 1.5, 2.5, 3.5, 4.5, 6.0, 8.0)):
        out = tmp_path / f"run{k}"
        proc = subprocess.Popen(_cmd(out), cwd=ROOT, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if out.exists():
            assert _complete(out), f"{out} is incomplete after a kill at {delay} s"
            outcomes.append("complete")
        else:
            outcomes.append("absent")
        leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(f".run{k}")]
        if out.exists():
            assert leftovers == []
    assert "absent" in outcomes  # some kills landed before the end
    # A rerun into a killed run's folder cleans what the kill left and completes.
    out = tmp_path / "run0"
    res = subprocess.run(_cmd(out, "--no-plots"), cwd=ROOT, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stderr
    assert _complete(out)
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".run0")] == []


def test_an_existing_folder_needs_force_and_force_leaves_nothing_stale(tmp_path):
    out = tmp_path / "cmp"
    out.mkdir()
    (out / "summary.json").write_text('{"policies": {"earlier": {}}}')
    (out / "figures").mkdir()
    (out / "figures" / "stale_fig2_position.png").write_bytes(b"old")
    res = subprocess.run(_cmd(out, "--no-plots"), cwd=ROOT, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 2 and "exists and is not empty; pass --force" in res.stderr
    assert "Traceback" not in res.stderr
    assert json.loads((out / "summary.json").read_text()) == {"policies": {"earlier": {}}}
    res = subprocess.run(_cmd(out, "--no-plots", "--force"), cwd=ROOT, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert not (out / "figures").exists()  # nothing of the old run is left
    assert set(json.loads((out / "summary.json").read_text())["policies"]) == {"pid", "dob"}
    assert _complete(out)


def test_a_second_writer_of_the_same_folder_is_refused(tmp_path):
    out = tmp_path / "busy"
    with FolderLock(out.parent, name=f".{out.name}.lock"):
        res = subprocess.run(_cmd(out), cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 2
    assert f"being written by process {os.getpid()}" in res.stderr
    assert not out.exists()


def test_bad_out_folders_are_refused_before_any_work(tmp_path):
    (tmp_path / "afile").write_text("")
    for out, msg in [("", "is empty; give a folder"), (str(tmp_path / "afile"), "is a file"),
                     (str(tmp_path / "afile" / "sub"), "is not writable")]:
        res = subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--policy", "pid",
                              "--out", out], cwd=ROOT, capture_output=True, text=True,
                             timeout=300)
        assert res.returncode == 2 and msg in res.stderr, (out, res.stderr)
        assert "Traceback" not in res.stderr


_KILL_BETWEEN_FILES = r"""
import os, signal, sys
sys.argv = sys.argv[1:]
sys.path.insert(0, os.path.dirname(sys.argv[0]))
import evaluate
from hauq_env.evaluation import results

def dying_csv(*args, **kwargs):  # summary.json is written already, episodes.csv is next
    os.kill(os.getpid(), signal.SIGKILL)

results.write_episodes_csv = dying_csv
sys.exit(evaluate.main())
"""


def test_a_kill_between_result_files_leaves_the_old_results_whole(tmp_path):
    out = tmp_path / "cmp"
    res = subprocess.run(_cmd(out, "--no-plots"), cwd=ROOT, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stderr
    before = json.loads((out / "summary.json").read_text())
    res = subprocess.run([sys.executable, "-c", _KILL_BETWEEN_FILES, str(ROOT / "evaluate.py"),
                          "--policy", "zero", "--episodes", "1", "--no-plots", "--no-progress",
                          "--out", str(out), "--force"], cwd=ROOT, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == -signal.SIGKILL
    assert json.loads((out / "summary.json").read_text()) == before  # no mix of two runs
    assert _complete(out)


def test_force_replaces_only_a_results_folder(tmp_path):
    precious = tmp_path / "data"
    precious.mkdir()
    (precious / "measurements.csv").write_text("1,2,3")
    res = subprocess.run(_cmd(precious, "--force"), cwd=ROOT, capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 2 and "is not a results folder of evaluate.py" in res.stderr
    assert (precious / "measurements.csv").read_text() == "1,2,3"


def test_ctrl_c_ends_with_one_line_and_nothing_written(tmp_path):
    out = tmp_path / "cmp"
    proc = subprocess.Popen([sys.executable, str(ROOT / "evaluate.py"), "--policy", "pid",
                             "--episodes", "400", "--no-progress", "--out", str(out)],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.time() + 120
    while not (tmp_path / ".cmp.lock").exists() and time.time() < deadline:
        time.sleep(0.05)  # the lock is taken once every policy is built: then it flies
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=120)[1]
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted; nothing was written" in err
    assert not out.exists()
