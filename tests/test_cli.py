"""Subprocess smoke tests of the command-line entry points."""

from __future__ import annotations

import subprocess
import sys


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hauq_env.demo", *args], capture_output=True,
                          text=True, timeout=300)


def test_demo_runs_and_reports_how_episodes_ended():
    out = _run("--scenario", "nominal", "--episodes", "2", "--action", "-0.2")
    assert out.returncode == 0, out.stderr
    assert "scenario 'nominal'" in out.stdout
    assert out.stdout.count("out_of_bounds") + out.stdout.count("too_deep") + out.stdout.count(
        "time limit") == 2


def test_demo_rejects_bad_arguments():
    out = _run("--scenario", "ocean")
    assert out.returncode == 2 and "invalid choice: 'ocean'" in out.stderr
    out = _run("--action", "2")
    assert out.returncode == 2 and "--action=2.0 is outside the allowed range [-1, 1]" in out.stderr
    out = _run("--episodes", "0")
    assert out.returncode == 2 and "--episodes=0" in out.stderr
