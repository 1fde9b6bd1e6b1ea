"""The smoke sweep, run once per test session through the real CLI on a local Ray
instance, for the tests that read its folder."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "suites" / "smoke.yml"


def sweep_cli(*args: str) -> subprocess.CompletedProcess:
    """``python sweep.py ARGS`` in the repository, output captured."""
    return subprocess.run([sys.executable, "sweep.py", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


@pytest.fixture(scope="session")
def smoke(tmp_path_factory):
    """``(folder, completed process)`` of ``sweep.py run suites/smoke.yml``."""
    out = tmp_path_factory.mktemp("sweep") / "smoke"
    return out, sweep_cli("run", str(SMOKE), "--out", str(out))
