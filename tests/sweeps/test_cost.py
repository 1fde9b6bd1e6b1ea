"""The cost model of a sweep (sweeps/cost.py, benchmarks/sweep_cost.py, the time
left in ``sweep.py status``): the projection replays the runner's order on N workers, the
totals are the measured durations of a real sweep folder, and what is left counts what a
started trial has still to train."""

from __future__ import annotations

import json
import re

import pytest

from tests.scripts import load_script


def _cost_module():
    return load_script("benchmarks/sweep_cost.py")


def test_makespan_replays_the_runner_order():
    from sweeps.cost import makespan

    cost = {"trials": {"a": {"seconds": 10.0}, "b": {"seconds": 10.0}},
            "evaluations": {"pid": {"trial": None, "seconds": 1.0},
                            "a-e": {"trial": "a", "seconds": 1.0},
                            "b-e": {"trial": "b", "seconds": 1.0}}}
    assert makespan(cost, 1) == 23.0  # everything one after another
    # 2 workers: pid 0-1 and b 1-11 on one, a 0-10 and its evaluation 10-11 on the other,
    # b's evaluation when b ends: 11-12
    assert makespan(cost, 2) == 12.0
    assert makespan(cost, 8) == 11.0  # a trial and its evaluation, one after the other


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


def test_time_left_counts_the_unfinished_part_of_a_started_trial(smoke, tmp_path):
    import csv
    import shutil

    from sweeps.cost import measure, time_left

    out, run = smoke
    assert run.returncode == 0, run.stderr[-2000:]
    assert time_left(out, measure(out), 2) == {"cpu_seconds": 0.0, "wall_seconds": 0.0,
                                               "unknown": []}
    folder = tmp_path / "started"
    shutil.copytree(out, folder)
    s1 = folder / "trials" / "ppo-default-randomized-s1"
    (s1 / "trial.json").unlink()  # s1 interrupted after its first evaluation (2048 of 4096)
    rows = list(csv.DictReader((s1 / "evaluations.csv").open()))
    assert [float(r["timesteps"]) for r in rows] == [2048.0, 4096.0]
    with (s1 / "evaluations.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerow(rows[0])
    shutil.rmtree(folder / "evaluations" / "ppo-default-randomized-s1--randomized")
    cost = measure(folder)
    t0 = cost["trials"]["ppo-default-randomized-s0"]["seconds"]  # s1 is estimated by s0
    e0 = cost["evaluations"]["ppo-default-randomized-s0--randomized"]["seconds"]
    left = time_left(folder, cost, 2)
    assert left["cpu_seconds"] == pytest.approx(0.5 * t0 + e0)
    assert left["wall_seconds"] == pytest.approx(0.5 * t0 + e0)  # the evaluation waits
    assert left["unknown"] == []
    (folder / "trials" / "ppo-default-randomized-s0" / "trial.json").unlink()
    left = time_left(folder, measure(folder), 2)  # no finished PPO trial: a lower bound,
    assert left["unknown"] == ["ppo"]  # the trials counted 0, s1's evaluation still e0
    assert left["cpu_seconds"] == pytest.approx(e0)


def test_a_record_of_another_configuration_counts_as_not_done(smoke, tmp_path):
    """As ``status`` and ``report`` count them: a stale record is redone, so it is left."""
    import shutil

    from sweeps.cost import measure, time_left

    out, run = smoke
    assert run.returncode == 0, run.stderr[-2000:]
    folder = tmp_path / "stale"
    shutil.copytree(out, folder)
    for path in (folder / "trials" / "ppo-default-randomized-s1" / "trial.json",
                 folder / "evaluations" / "ppo-default-randomized-s1--randomized"
                 / "result.json"):
        record = json.loads(path.read_text())
        path.write_text(json.dumps({**record, "hash": "0" * 64}))
    cost = measure(folder)
    trial = cost["trials"]["ppo-default-randomized-s1"]
    assert not trial["done"] and trial["estimated"] == "ppo-default-randomized"
    assert cost["evaluations"]["ppo-default-randomized-s1--randomized"]["estimated"]
    assert cost["trials"]["ppo-default-randomized-s0"]["done"]
    assert time_left(folder, cost, 2)["cpu_seconds"] > 0


def test_a_trial_of_another_budget_is_costed_by_its_timesteps(smoke, tmp_path):
    """A group with no finished trial is costed at its algorithm's timesteps per second
    times its own budget, not at another group's trial time (a generalist of 4x the
    timesteps is not as quick as the default)."""
    import shutil

    from sweeps.cost import measure

    out, run = smoke
    assert run.returncode == 0, run.stderr[-2000:]
    folder = tmp_path / "longer"
    shutil.copytree(out, folder)
    resolved = json.loads((folder / "suite.resolved.json").read_text())
    spec = resolved["trials"]["ppo-default-randomized-s1"]
    spec.update(variant="longer", timesteps=4 * spec["timesteps"], hash="0" * 64)
    (folder / "suite.resolved.json").write_text(json.dumps(resolved))
    cost = measure(folder)
    s0, s1 = (cost["trials"][f"ppo-default-randomized-s{i}"] for i in (0, 1))
    assert s0["done"] and not s1["done"] and s1["estimated"] == "ppo's timesteps/s"
    assert s1["seconds"] == pytest.approx(spec["timesteps"] / s0["timesteps"] * s0["seconds"])
    assert s1["seconds"] == pytest.approx(4 * s0["seconds"])  # s0 trained its whole budget


def test_status_gives_the_time_left(smoke, tmp_path):
    import json
    import shutil

    from tests.programs import run_cli

    out, run = smoke
    assert run.returncode == 0, run.stderr[-2000:]
    done = run_cli("sweep.py", "status", str(out))
    assert done.returncode == 0 and "time left" not in done.stdout
    folder = tmp_path / "started"
    shutil.copytree(out, folder)
    shutil.rmtree(folder / "evaluations" / "ppo-default-randomized-s1--randomized")
    result = run_cli("sweep.py", "status", str(folder), "--cpus", "4")
    assert result.returncode == 0, result.stderr
    line = result.stdout.strip().splitlines()[-1]
    assert line.startswith("time left: about ") and "on 4 CPUs" in line, line
    data = json.loads(run_cli("sweep.py", "status", str(folder), "--json").stdout)
    s0 = out / "evaluations" / "ppo-default-randomized-s0--randomized" / "result.json"
    assert data["time_left"]["cpu_seconds"] == pytest.approx(  # estimated by s0's
        json.loads(s0.read_text())["wall_time_s"])
    cpus = json.loads(s0.read_text())["cluster_cpus"]
    assert data["time_left"]["cpus"] == cpus  # default: the CPUs the finished tasks ran on
    bad = run_cli("sweep.py", "status", str(folder), "--cpus", "0")
    assert bad.returncode == 2
    assert "--cpus=0 is outside the allowed range [1, inf)" in bad.stderr.strip().splitlines()[-1]
