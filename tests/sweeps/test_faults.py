"""A sweep on Ray's own multi-node test cluster (two nodes on this machine, loopback only):
killing the worker of a running trial still completes the sweep with every result (the
trial is retried and resumes from its checkpoint), and a second run does no work."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from sweeps.jobs import worker_path
from sweeps.suite import parse_suite, resolve

SUITE = {
    "name": "faults",
    "training": {"algorithms": ["ppo"], "seeds": [0, 1], "scenarios": ["randomized"],
                 "timesteps": 8192, "eval_freq": 4096, "eval_episodes": 2,
                 "checkpoint_freq": 2048,
                 "set": {"ppo": ["n_envs=4", "n_steps=256", "batch_size=256", "n_epochs=2"]}},
    "test": {"scenarios": ["randomized"], "episodes": 2, "seed": 2_000_000},
    "controllers": ["pid"],
    "retries": 2,
}


@pytest.fixture(scope="module")
def cluster():
    import ray
    from ray.cluster_utils import Cluster

    from cluster.instance import LOOPBACK, WORKER_ENV, _loopback_only

    _loopback_only()
    c = Cluster(initialize_head=True, head_node_args={"num_cpus": 1,
                                                      "include_dashboard": False})
    c.add_node(num_cpus=1)
    ray.init(address=c.address, runtime_env={"env_vars": dict(WORKER_ENV)},
             log_to_driver=False)
    try:
        c.wait_for_nodes()
        assert {n["NodeManagerAddress"] for n in ray.nodes()} == {LOOPBACK}
        assert len(ray.nodes()) == 2
        yield c
    finally:
        ray.shutdown()
        c.shutdown()


def test_a_killed_worker_is_retried_and_the_sweep_completes(cluster, tmp_path):
    from sweeps.runner import run_suite, warm_kernels

    resolved = resolve(parse_suite(SUITE))
    warm_kernels({"randomized"})
    victim = "ppo-default-randomized-s0"
    killed: dict[str, int] = {}

    def kill_mid_trial() -> None:
        checkpoints = tmp_path / "trials" / victim / "checkpoints"
        deadline = time.time() + 240
        while time.time() < deadline:
            if checkpoints.is_dir() and any(checkpoints.iterdir()):
                _, pid = worker_path(tmp_path, victim).read_text().split()
                os.kill(int(pid), signal.SIGKILL)
                killed["pid"] = int(pid)
                return
            time.sleep(0.05)

    killer = threading.Thread(target=kill_mid_trial)
    killer.start()
    status = run_suite(resolved, tmp_path, retries=2)
    killer.join()
    assert killed, "the trial ended before it could be killed"
    assert set(status.values()) == {"done"}, status
    assert (tmp_path / "trials" / f".{victim}.attempts").read_text().strip() == "2"
    for trial_id in resolved["trials"]:
        assert (tmp_path / "trials" / trial_id / "trial.json").is_file()
    for ev_id in resolved["evaluations"]:
        assert (tmp_path / "evaluations" / ev_id / "episodes.csv").is_file()
    events: list[str] = []
    again = run_suite(resolved, tmp_path, retries=2,
                      on_event=lambda kind, task_id, record: events.append(kind))
    assert set(again.values()) == {"done"} and set(events) == {"skip"}


def test_the_same_command_on_a_cluster_gives_the_same_tables(cluster, smoke, tmp_path):
    """``sweep.py run --address`` joins a running two-node cluster, leaves it running, and
    gives the per-episode tables of the local smoke sweep byte for byte."""
    import json

    import ray

    from tests.sweeps.conftest import SMOKE, sweep_cli

    local, first = smoke
    assert first.returncode == 0, first.stderr[-2000:]
    out = tmp_path / "on-cluster"
    run = sweep_cli("run", str(SMOKE), "--out", str(out), "--address", cluster.address)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "on 2 CPUs" in run.stdout  # the cluster's two one-CPU nodes
    assert len(ray.nodes()) == 2 and all(n["Alive"] for n in ray.nodes())  # still up
    evaluations = sorted(p.relative_to(local) for p in local.glob("evaluations/*/episodes.csv"))
    assert len(evaluations) == 3
    for rel in evaluations:
        assert (out / rel).read_bytes() == (local / rel).read_bytes(), rel
    assert json.loads((out / "manifest.json").read_text())["runs"][-1]["address"] \
        == cluster.address
