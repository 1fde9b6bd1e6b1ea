"""A plug-in policy is the user's code: whatever it raises or returns instead of a batch of
actions ends evaluate.py with one line naming the policy, the episode and step and what was
wrong (exit 2, nothing written); --debug adds the traceback."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import evaluate
from hauq_env.evaluation.rollout import PolicyError, checked_actions

ROOT = Path(__file__).resolve().parents[2]

PLUGIN = textwrap.dedent('''
    import numpy as np

    class Misbehaving:
        """Hovers (the PID's first actions would do as well) until step 3, then does what
        its kind says."""

        def __init__(self, kind):
            self.kind, self.step = kind, 0

        def reset(self):
            if self.kind == "raise_in_reset":
                raise RuntimeError("no reset for you")
            self.step = 0

        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            obs = np.asarray(observation)
            n = obs.shape[0]
            self.step += 1
            a = np.zeros((n, 4), np.float32)
            if self.step < 3:
                return a, state
            k = self.kind
            if k == "nan":
                a[1, 2] = np.nan
            elif k == "inf":
                a[0, 0] = -np.inf
            elif k == "bool":
                return a > 0, state
            elif k == "complex":
                return a.astype(complex), state
            elif k == "str":
                return a.astype(str), state
            elif k == "object":
                return a.astype(object), state
            elif k == "ragged":
                return [[0.0] * 4, [0.0] * 3][:n], state
            elif k == "scalar":
                return 0.5, state
            elif k == "one_row":
                return a[:1], state
            elif k == "transposed":
                return a.T, state
            elif k == "triple":
                return a, state, None
            elif k == "raise_in_predict":
                raise KeyError("lost my gains")
            elif k == "exit_in_predict":
                raise SystemExit(0)
            return a, state

    class NoEpisodeStart:
        def predict(self, observation):
            return np.zeros((len(observation), 4), np.float32), None

    def make(kind):
        return lambda model: Misbehaving(kind)

    for _k in ("nan", "inf", "bool", "complex", "str", "object", "ragged", "scalar",
               "one_row", "transposed", "triple", "raise_in_predict", "raise_in_reset",
               "exit_in_predict"):
        globals()["make_" + _k] = make(_k)

    def make_no_episode_start(model):
        return NoEpisodeStart()
''')

CASES = [
    ("nan", "returned a non-finite action [0.0, 0.0, nan, 0.0] at episode 1, step 3"),
    ("inf", "returned a non-finite action [-inf, 0.0, 0.0, 0.0] at episode 0, step 3"),
    ("bool", "returned actions of dtype bool; expected real numbers at step 3"),
    ("complex", "returned actions of dtype complex128"),
    ("str", "returned actions of dtype <U"),
    ("object", "returned actions of dtype object"),
    ("ragged", "returned actions that are not an array"),
    ("scalar", "returned actions of shape () for a batch of 2 observations; expected (2, 4)"),
    ("one_row", "returned actions of shape (1, 4) for a batch of 2 observations"),
    ("transposed", "returned actions of shape (4, 2) for a batch of 2 observations"),
    ("triple", "returned a 3-tuple from predict, not (actions, state) at step 3"),
    ("raise_in_predict", "raised KeyError in predict: 'lost my gains' at step 3"),
    ("raise_in_reset", "raised RuntimeError in reset: no reset for you at its reset"),
    ("no_episode_start", "raised TypeError in predict"),
    ("exit_in_predict", "called exit(0) in predict at step 3"),
]


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    (tmp_path / "misbehaving_plugin.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


@pytest.mark.parametrize(("kind", "message"), CASES, ids=[c[0] for c in CASES])
def test_a_misbehaving_plugin_is_one_line_naming_it(plugin, capsys, kind, message):
    out = plugin / "out"
    name = f"misbehaving_plugin:make_{kind}"
    rc = evaluate.main(["--policy", name, "--episodes", "2", "--no-plots", "--no-progress",
                        "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2, err
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"evaluate.py: error: policy {name!r} ") and message in last, last
    assert "Traceback" not in err and not out.exists()


def test_the_real_program_gives_the_same_line_and_debug_adds_the_traceback(plugin):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(plugin), str(ROOT)])}
    args = [sys.executable, str(ROOT / "evaluate.py"), "--policy", "misbehaving_plugin:make_nan",
            "--episodes", "2", "--no-plots", "--no-progress", "--out", str(plugin / "o")]
    res = subprocess.run(args, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "at episode 1, step 3" in res.stderr.strip().splitlines()[-1]
    res = subprocess.run([*args, "--debug"], env=env, capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 2 and "at episode 1, step 3" in res.stderr
    res = subprocess.run([*args[:2], "--policy", "misbehaving_plugin:make_raise_in_predict",
                          *args[4:]], env={**env, "HAUQ_DEBUG": "1"},
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 2 and "Traceback" in res.stderr and "KeyError" in res.stderr
    assert not (plugin / "o").exists()


def test_the_rows_of_ended_episodes_are_not_checked():
    actions = np.array([[0.1, 0, 0, 0], [np.nan, 0, 0, 0]])
    with pytest.raises(PolicyError, match="non-finite"):
        checked_actions((actions, None), 2, 5)
    out = checked_actions((actions, None), 2, 5, active=np.array([True, False]))
    np.testing.assert_array_equal(out, [[0.1, 0, 0, 0], [0, 0, 0, 0]])
