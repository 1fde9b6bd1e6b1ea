"""The learners register one learned policy per algorithm in the policy registry."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from agents.algorithms import ALGORITHM_NAMES
from agents.policy import LearnedPolicy
from baselines import POLICIES, NominalModel, make_policy

ROOT = Path(__file__).resolve().parents[2]


def test_importing_agents_registers_one_learned_policy_per_algorithm():
    assert [n for n, s in POLICIES.items() if s.learned] == list(ALGORITHM_NAMES)
    model = NominalModel.from_scenario("paper")
    assert isinstance(make_policy("ppo", model), LearnedPolicy)  # the shipped model


def test_the_registration_imports_no_torch_and_the_controllers_need_no_learner():
    code = ("import sys, agents, baselines; "
            "assert 'ppo' in baselines.POLICIES; "
            "assert not any(m in sys.modules for m in ('torch', 'stable_baselines3'))")
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)
    code = ("import baselines; "
            "assert 'ppo' not in baselines.POLICIES and 'pid' in baselines.POLICIES")
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)
