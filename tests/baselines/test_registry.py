"""The one policy registry: controllers, floors, learned policies and user plug-ins."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from baselines import POLICIES, NominalModel, make_policy, policy_spec, register_policy
from baselines.dob import PHYSICAL_DOB_GAINS, DOBController

ROOT = Path(__file__).resolve().parents[2]
MODEL = NominalModel.from_scenario("paper")

PLUGIN = textwrap.dedent('''
    import numpy as np

    class Hover:
        """Every rotor at the nominal model's hover force (full of water)."""

        def __init__(self, model):
            f = model.full_mass * model.gravity / 4.0
            self.action = np.full(4, 2.0 * f / model.max_rotor_force - 1.0, np.float32)

        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            obs = np.asarray(observation)
            n = 1 if obs.ndim == 1 else obs.shape[0]
            a = np.tile(self.action, (n, 1))
            return (a[0] if obs.ndim == 1 else a), state

    def make_policy(model):
        return Hover(model)

    NOT_CALLABLE = 3
''')


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    (tmp_path / "my_hover_plugin.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


def test_registry_holds_controllers_and_floors():
    assert {"dob", "dob-physical", "pid", "zero", "random"} <= set(POLICIES)
    dob = make_policy("dob-physical", MODEL)
    assert isinstance(dob, DOBController) and dob.gains == PHYSICAL_DOB_GAINS
    assert make_policy("dob-no-observer", MODEL).gains.use_observer is False


def test_a_plugin_factory_is_built_like_a_registered_policy(plugin):
    policy = make_policy("my_hover_plugin:make_policy", MODEL)
    action, _ = policy.predict(np.zeros(22, np.float32))
    assert action.shape == (4,) and -1.0 < action[0] < 1.0
    assert policy_spec("my_hover_plugin:Hover").learned is False


@pytest.mark.parametrize(("name", "match"), [
    ("dqn", "unknown policy 'dqn'; registered: dob"),
    ("no_such_module_xyz:make", "cannot import 'no_such_module_xyz'"),
    ("my_hover_plugin:missing", "has no attribute 'missing'"),
    ("my_hover_plugin:NOT_CALLABLE", "is not callable"),
    ("my_hover_plugin:", "neither registered nor a plug-in"),
])
def test_bad_policy_names_are_one_clear_error(plugin, name, match):
    with pytest.raises(ValueError, match=match):
        policy_spec(name)


def test_register_refuses_a_taken_name_and_a_model_path_for_a_controller():
    with pytest.raises(ValueError, match="registered already"):
        register_policy("pid", "baselines.pid:PIDController")
    with pytest.raises(ValueError, match="loads no trained model"):
        make_policy("pid", MODEL, path="models/ppo")


def test_evaluate_flies_a_plugin_beside_a_registered_policy(plugin):
    out = plugin / "out"
    res = subprocess.run(
        [sys.executable, str(ROOT / "evaluate.py"), "--policy", "pid",
         "my_hover_plugin:make_policy", "--episodes", "2", "--gust", "none", "--no-plots",
         "--no-progress", "--out", str(out)],
        capture_output=True, text=True, timeout=600, cwd=ROOT,
        env={**__import__("os").environ, "PYTHONPATH": str(plugin)})
    assert res.returncode == 0, res.stderr
    summary = json.loads((out / "summary.json").read_text())["policies"]
    assert set(summary) == {"pid", "my_hover_plugin:make_policy"}
    assert summary["pid"]["success"]["mean"] == 1.0
    assert summary["my_hover_plugin:make_policy"]["success"]["mean"] == 0.0  # open loop


def test_evaluate_rejects_a_bad_plugin_before_any_work(plugin):
    res = subprocess.run(
        [sys.executable, str(ROOT / "evaluate.py"), "--policy", "my_hover_plugin:missing",
         "--out", str(plugin / "x")], capture_output=True, text=True, timeout=300, cwd=ROOT,
        env={**__import__("os").environ, "PYTHONPATH": str(plugin)})
    assert res.returncode == 2 and "has no attribute 'missing'" in res.stderr
    assert "Traceback" not in res.stderr and not (plugin / "x").exists()


def test_a_plugin_that_raises_a_long_message_is_one_line():
    """``builtins:exit`` as a factory raises SystemExit with the model's repr, many lines:
    the error keeps the first (found by the fuzz round of 2026-12-18)."""
    with pytest.raises(ValueError) as info:
        make_policy("builtins:exit", MODEL)
    assert "builtins:exit(model) raised SystemExit: NominalModel(" in str(info.value)
    assert "\n" not in str(info.value)
