"""sweep.py end to end on a real local Ray instance (loopback only): the smoke suite runs,
a second run does no work, results equal the same jobs run in-process, a suite that
changed a finished trial's meaning is refused."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "suites" / "smoke.yml"


def _sweep(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "sweep.py", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


def test_local_ray_listens_on_loopback_only():
    import psutil
    import ray

    from agents.sweep.runner import LOOPBACK, start_ray, stop_ray

    start_ray(num_cpus=1)
    try:
        assert [n["NodeManagerAddress"] for n in ray.nodes()] == [LOOPBACK]
        me = psutil.Process()
        ours = {p.pid for p in me.children(recursive=True)} | {me.pid}
        listening = [c.laddr.ip for c in psutil.net_connections("tcp")
                     if c.status == psutil.CONN_LISTEN and c.pid in ours]
        assert listening  # GCS, raylet, workers
        assert all(ip in (LOOPBACK, f"::ffff:{LOOPBACK}") for ip in listening), listening
    finally:
        stop_ray()
    assert not ray.is_initialized()


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "smoke"
    first = _sweep("run", str(SMOKE), "--out", str(out))
    return out, first


def test_smoke_suite_runs_on_ray_and_a_second_run_does_no_work(smoke):
    out, first = smoke
    assert first.returncode == 0, first.stderr[-2000:]
    assert "5 run, 0 already done, 0 failed" in first.stdout
    status = _sweep("status", str(out), "--json")
    states = json.loads(status.stdout)
    assert set(states["trials"].values()) == {"done"}
    assert set(states["evaluations"].values()) == {"done"}
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["cpus"] >= 1 and manifest["failed"] == []
    again = _sweep("run", str(SMOKE), "--out", str(out))
    assert again.returncode == 0, again.stderr[-2000:]
    assert "0 run, 5 already done, 0 failed" in again.stdout


def test_ray_results_equal_the_same_jobs_in_process(smoke, tmp_path):
    """Seeded CPU training with one thread is deterministic: the sweep's evaluation tables
    are reproduced byte for byte by running its jobs again in this process."""
    from agents.sweep.jobs import run_evaluation, run_trial
    from agents.sweep.suite import load_suite, resolve

    out, first = smoke
    assert first.returncode == 0
    resolved = resolve(load_suite(SMOKE))
    for t in resolved["trials"].values():
        run_trial(t, tmp_path)
    for e in resolved["evaluations"].values():
        run_evaluation(e, tmp_path)
        name = f"evaluations/{e['id']}/episodes.csv"
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


def test_a_changed_suite_is_refused_before_any_work(smoke, tmp_path):
    out, first = smoke
    assert first.returncode == 0
    changed = tmp_path / "smoke.yml"
    changed.write_text(SMOKE.read_text().replace("timesteps: 4096", "timesteps: 6144"))
    result = _sweep("run", str(changed), "--out", str(out))
    assert result.returncode == 2
    last = result.stderr.strip().splitlines()[-1]
    assert "was made by a different configuration" in last and "--force" in last
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("args, words", [
    (("run", "suites/missing.yml", "--out", "x"), "No such file"),
    (("run", "suites/smoke.yml", "--out", "x", "--num-cpus", "0"), "--num-cpus=0"),
    (("status", "nowhere"), "holds no sweep"),
])
def test_bad_input_exits_2_with_one_line(args, words):
    result = _sweep(*args)
    assert result.returncode == 2
    assert words in result.stderr.strip().splitlines()[-1]
    assert "Traceback" not in result.stderr
