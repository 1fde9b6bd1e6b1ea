"""Behaviour is pinned: seeded rollouts of every scenario and evaluate.py summaries hash
to the values stored in ``tests/data/golden.json`` for this processor kind (see
:mod:`tests.golden`)."""

from __future__ import annotations

import json

import pytest

import hauq_env
from tests import golden

GOLDEN = golden.stored()
if GOLDEN is None:
    pytest.skip(f"no golden hashes are stored for processor kind {golden.platform_key()} "
                "(python -m tests.golden --write on unchanged code adds them)",
                allow_module_level=True)


def _stored(kind: str, case: str) -> str:
    """The stored hash of a case; a case whose hash this processor kind's set lacks (a
    behaviour changed on purpose where only another kind could write it) is skipped."""
    digest = GOLDEN.get(kind, {}).get(case)
    if digest is None:
        pytest.skip(f"no {kind}/{case} hash stored for processor kind "
                    f"{golden.platform_key()} (python -m tests.golden --write adds it)")
    return digest


@pytest.mark.parametrize("scenario", sorted(hauq_env.SCENARIOS))
def test_single_env_rollout_is_unchanged(scenario):
    assert golden.single_env_hash(scenario) == _stored("single", scenario)


@pytest.mark.parametrize(("scenario", "num_envs", "mode"), golden.vector_cases())
def test_vector_env_rollout_is_unchanged(scenario, num_envs, mode):
    key = f"{scenario}/{num_envs}/{mode}"
    assert golden.vector_env_hash(scenario, num_envs, mode) == _stored("vector", key)


@pytest.mark.parametrize(("name", "args"), golden.EVALUATIONS,
                         ids=[e[0] for e in golden.EVALUATIONS])
def test_evaluation_summary_is_unchanged(name, args):
    assert golden.evaluation_hash(args) == _stored("evaluate", name)


def test_every_case_is_pinned_on_at_least_one_processor_kind():
    sets = json.loads(golden.GOLDEN_FILE.read_text()).values()
    cases = {"single": sorted(hauq_env.SCENARIOS),
             "vector": [f"{s}/{n}/{m}" for s, n, m in golden.vector_cases()],
             "evaluate": [name for name, _ in golden.EVALUATIONS]}
    for kind, names in cases.items():
        assert [c for c in names if not any(c in s.get(kind, {}) for s in sets)] == []
