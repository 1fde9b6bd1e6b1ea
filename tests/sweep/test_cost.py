"""benchmarks/sweep_cost.py: the projection replays the runner's order on N workers, and
the totals are the measured durations of a real sweep folder."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cost_module():
    spec = importlib.util.spec_from_file_location("sweep_cost",
                                                  ROOT / "benchmarks" / "sweep_cost.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_makespan_replays_the_runner_order():
    cost = {"trials": {"a": {"seconds": 10.0}, "b": {"seconds": 10.0}},
            "evaluations": {"pid": {"trial": None, "seconds": 1.0},
                            "a-e": {"trial": "a", "seconds": 1.0},
                            "b-e": {"trial": "b", "seconds": 1.0}}}
    m = _cost_module()
    assert m.makespan(cost, 1) == 23.0  # everything one after another
    # 2 workers: pid 0-1 and b 1-11 on one, a 0-10 and its evaluation 10-11 on the other,
    # b's evaluation when b ends: 11-12
    assert m.makespan(cost, 2) == 12.0
    assert m.makespan(cost, 8) == 11.0  # a trial and its evaluation, one after the other


def test_cost_of_a_real_sweep_folder(smoke, tmp_path):
    out, run = smoke
    assert run.returncode == 0, run.stderr[-2000:]
    m = _cost_module()
    assert m.main([str(out), "--cpus", "1", "2", "--json", str(tmp_path / "cost.json")]) == 0
    cost = json.loads((tmp_path / "cost.json").read_text())
    trials = [json.loads(p.read_text()) for p in out.glob("trials/*/trial.json")]
    evals = [json.loads(p.read_text()) for p in out.glob("evaluations/*/result.json")]
    cpus = json.loads((out / "manifest.json").read_text())["cpus"]
    assert [t["cluster_cpus"] for t in trials] == [cpus, cpus]  # recorded by the task
    for record in trials + evals:  # where, when and with which code each task ran
        assert re.fullmatch(r"[0-9a-f]{40}(\+dirty)?", record["git_commit"]), record
        assert record["host"] and record["processor"] and record["finished_utc"]
    provenance = json.loads((out / "results.json").read_text())["provenance"]
    assert provenance["tasks"] == len(trials) + len(evals) == 5
    assert sum(provenance["git_commits"].values()) == 5
    assert cost["evaluation_cpu_seconds"] == pytest.approx(sum(e["wall_time_s"] for e in evals))
    assert cost["estimated_cpu_seconds"] == 0.0
    total = cost["trial_cpu_seconds"] + cost["evaluation_cpu_seconds"]
    assert cost["makespan_s"]["1"] == pytest.approx(total)
    assert cost["longest_trial_s"] <= cost["makespan_s"]["2"] < total
