"""What the programs share at their start (programs/cli.py): a signal during their imports
is one line and 128 + the signal, with nothing written."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("signum", ["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("argv", [
    ["train.py", "--algo", "ppo", "--run-dir", "OUT"],
    ["evaluate.py", "--policy", "pid", "--out", "OUT"],
    ["sweep.py", "run", "suites/smoke.yml", "--out", "OUT"],
])
def test_a_signal_before_the_program_started_is_one_line(tmp_path, argv, signum):
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, *[str(out) if a == "OUT" else a for a in argv]],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.15)
    sig = getattr(signal, signum)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, err
    assert err.strip().splitlines() == [f"{argv[0]}: {signum} before it started; nothing "
                                        "was written"]
    assert not out.exists()


def test_a_main_called_in_process_keeps_the_callers_signal_handling():
    """started() restores nothing it did not put in place (tests call main() in-process)."""
    from programs.cli import started

    before = signal.getsignal(signal.SIGINT)
    started()
    assert signal.getsignal(signal.SIGINT) is before
