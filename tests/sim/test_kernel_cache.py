"""Compiled kernels cannot go stale: the cache is keyed to the content of every module
compiled code depends on, so editing a helper module recompiles without any manual step."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import hauq_env
from hauq_env.sim import jit

PACKAGE = Path(hauq_env.__file__).resolve().parent

_PROBE = r"""
import json
import numpy as np
import hauq_env
from hauq_env.sim import paper
from tests.conftest import draw_theta
theta, x, _ = draw_theta("paper", force_noise_std=0.0, rate_noise_std=0.0)
x[:, paper.RATE] = (0.3, -0.2, 0.1)
dx = paper.state_derivative(np.zeros(1), x, np.full((1, 4), 20.0), theta,
                               np.zeros((1, paper.NOISE_DIM)))
stats = paper.state_derivative.stats
print(json.dumps({"file": hauq_env.__file__, "dx": dx[0].tolist(),
                  "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""


def _probe(root: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CACHE")}
    env["PYTHONPATH"] = os.pathsep.join([str(root), str(PACKAGE.parent)])
    res = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         env=env, cwd=root, timeout=300)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_editing_a_helper_module_recompiles_the_kernels(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "hauq_env",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(PACKAGE.parent / "tests", tmp_path / "tests",
                    ignore=shutil.ignore_patterns("__pycache__", "data"))
    first = _probe(tmp_path)
    assert Path(first["file"]).resolve().parent == tmp_path / "hauq_env"  # the copy runs
    assert first["misses"] >= 1 and first["hits"] == 0
    again = _probe(tmp_path)
    assert again["hits"] >= 1 and again["misses"] == 0  # cached, and the cache is used
    assert again["dx"] == first["dx"]

    mixer = tmp_path / "hauq_env" / "sim" / "mixer.py"  # inlined into the dynamics' kernels
    text = mixer.read_text()
    assert "out[0] = f1 + f2 + f3 + f4" in text
    mixer.write_text(text.replace("out[0] = f1 + f2 + f3 + f4",
                                  "out[0] = 2.0 * (f1 + f2 + f3 + f4)"))
    edited = _probe(tmp_path)
    assert edited["misses"] >= 1 and edited["hits"] == 0
    vel_z = 5  # state derivative column of the vertical acceleration
    assert edited["dx"][vel_z] != first["dx"][vel_z]
    caches = list((tmp_path / "hauq_env" / "__pycache__").glob("numba-*"))
    assert len(caches) == 1  # the old source version's cache is gone


def test_kernel_sources_cover_the_helpers_and_nothing_without_compiled_code():
    names = {p.relative_to(PACKAGE).as_posix() for p in jit.kernel_sources()}
    assert {"sim/paper.py", "sim/mixer.py", "sim/rotations.py", "sim/integrator.py",
            "sim/state.py", "sim/layout.py", "sim/physical/dynamics.py", "sim/physical/waves.py",
            "sim/physical/hull.py", "sim/physical/gusts.py", "envs/task.py"} <= names
    assert not any(n.startswith("evaluation/") for n in names)
