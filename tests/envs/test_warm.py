"""Compiling the kernels ahead of the processes that use them (hauq_env.envs.warm)."""

from __future__ import annotations

from hauq_env.envs.warm import warm_in_processes


def test_each_scenario_warms_in_a_process_of_its_own_and_reports_its_exit_code():
    assert warm_in_processes(["paper", "no-such-scenario"]) == [0, 1]
