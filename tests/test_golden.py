"""Behaviour is pinned: seeded rollouts of every scenario and evaluate.py summaries hash
to the values stored in ``tests/data/golden.json`` for this processor kind (see
:mod:`tests.golden`)."""

from __future__ import annotations

import pytest

from tests import golden

GOLDEN = golden.stored()
if GOLDEN is None:
    pytest.skip(f"no golden hashes are stored for processor kind {golden.platform_key()} "
                "(python -m tests.golden --write on unchanged code adds them)",
                allow_module_level=True)


@pytest.mark.parametrize("scenario", sorted(GOLDEN["single"]))
def test_single_env_rollout_is_unchanged(scenario):
    assert golden.single_env_hash(scenario) == GOLDEN["single"][scenario]


@pytest.mark.parametrize(("scenario", "num_envs", "mode"), golden.vector_cases())
def test_vector_env_rollout_is_unchanged(scenario, num_envs, mode):
    key = f"{scenario}/{num_envs}/{mode}"
    assert golden.vector_env_hash(scenario, num_envs, mode) == GOLDEN["vector"][key]


@pytest.mark.parametrize(("name", "args"), golden.EVALUATIONS,
                         ids=[e[0] for e in golden.EVALUATIONS])
def test_evaluation_summary_is_unchanged(name, args):
    assert golden.evaluation_hash(args) == GOLDEN["evaluate"][name]


def test_every_registered_scenario_is_pinned():
    import hauq_env

    assert sorted(GOLDEN["single"]) == sorted(hauq_env.SCENARIOS)
