"""The task kernel reads reward weights and limits by name: reordering the fields of
``RewardParams`` or ``TerminationParams`` cannot change a reward or a termination."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import hauq_env
from hauq_env.envs import task
from hauq_env.params import RewardParams, TerminationParams

PACKAGE = Path(hauq_env.__file__).resolve().parent

_PROBE = r"""
import json
import numpy as np
import hauq_env
from hauq_env.envs import task
from hauq_env.params import RewardParams, TerminationParams
from hauq_env.sim.rotations import quat_from_euler
rng = np.random.default_rng(0)
n = 64
x = np.zeros((n, 13))
x[:, 0:3] = rng.uniform(-3.5, 4.5, (n, 3))
x[:, 3:6] = rng.normal(0.0, 12.0, (n, 3))
x[:, 6:10] = quat_from_euler(rng.uniform(-1.2, 1.2, (n, 3)))
x[:, 10:13] = rng.normal(0.0, 20.0, (n, 3))
reward = RewardParams(position=1.3, position_scale=2.1, precision=0.7, precision_scale=15.0,
                      alive=0.3, tilt=0.2, rate=0.15, rate_scale=4.0, action_change=0.05,
                      crash=7.0)
term = TerminationParams(max_tilt=0.8, xy_bound=2.5, z_max=3.5, z_min=-1.5, max_speed=18.0,
                         max_body_rate=25.0)
out = task.evaluate(x, np.zeros((n, 3)), rng.uniform(-1, 1, (n, 4)),
                    rng.uniform(-1, 1, (n, 4)), task.reward_vector(reward),
                    task.limit_vector(term), task.observation_high(term),
                    np.zeros(n, np.int64), np.zeros(n, np.int64))
fields = [f.name for f in __import__("dataclasses").fields(RewardParams)]
print(json.dumps({"fields": fields, "reward": out[1].tolist(), "code": out[3].tolist(),
                  "file": hauq_env.__file__}))
"""


def _probe(root: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(root)}
    res = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         env=env, cwd=root, timeout=300)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def _reverse_fields(source: str, cls: str) -> str:
    """``source`` with the ``name: float = value`` fields of class ``cls`` reversed."""
    start = source.index(f"class {cls}:")
    end = source.index("\n    def ", start)
    body = source[start:end]
    fields = re.findall(r"^    \w+: float = .+$", body, flags=re.M)
    assert len(fields) >= 6
    block = "\n".join(fields)
    assert block in body
    return source[:start] + body.replace(block, "\n".join(reversed(fields))) + source[end:]


def test_reordering_dataclass_fields_cannot_change_a_reward(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "hauq_env", ignore=shutil.ignore_patterns("__pycache__"))
    original = _probe(tmp_path)
    params = tmp_path / "hauq_env" / "params.py"
    text = _reverse_fields(_reverse_fields(params.read_text(), "RewardParams"),
                           "TerminationParams")
    params.write_text(text)
    reordered = _probe(tmp_path)
    assert Path(reordered["file"]).resolve().parent == tmp_path / "hauq_env"
    assert reordered["fields"] == list(reversed(original["fields"]))  # really reordered
    assert reordered["reward"] == original["reward"]
    assert reordered["code"] == original["code"]
    assert len(set(original["code"])) >= 3  # the batch exercises several reasons


def test_weight_and_limit_vectors_are_laid_out_by_name():
    reward = RewardParams(position=2.0, crash=5.0)
    w = task.reward_vector(reward)
    assert w[task.REWARD_WEIGHTS.offset("position")] == 2.0
    assert w[task.REWARD_WEIGHTS.offset("crash")] == 5.0
    assert set(task.REWARD_WEIGHTS) == set(RewardParams.__dataclass_fields__)
    lim = task.limit_vector(TerminationParams(z_min=-1.0))
    assert lim[task.LIMITS.offset("z_min")] == -1.0
    assert set(task.LIMITS) == set(TerminationParams.__dataclass_fields__)
