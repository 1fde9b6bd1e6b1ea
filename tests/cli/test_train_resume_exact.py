"""A run killed at any moment and resumed ends where the uninterrupted run ends, bit for
bit: the same final parameters, optimiser state and normalisation statistics, and the same
held-out curve (wall times aside), for PPO and the off-policy learners SAC (PyTorch) and
SAC on JAX (sbx), both exploring with gSDE, killed by SIGINT (which checkpoints at the next
rollout start) and by SIGKILL (which leaves the last periodic checkpoint)."""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from agents.bundle import bundles, newest_bundle

ROOT = Path(__file__).resolve().parents[2]
COMMON = ["--eval-freq", "256", "--eval-episodes", "2", "--checkpoint-freq", "256",
          "--no-progress", "--seed", "3"]
LEARNERS = {
    "ppo": ["--algo", "ppo", "--n-envs", "4", "--set", "n_steps=64", "batch_size=64",
            "n_epochs=2", "--total-timesteps", "1024"],
    # both off-policy learners explore with gSDE (its noise is drawn at each rollout start,
    # before the checkpoint: agents.resume_state), sac_jax as its shipped file says
    "sac": ["--algo", "sac", "--n-envs", "2", "--set", "learning_starts=100",
            "batch_size=32", "buffer_size=4000", "use_sde=True", "--total-timesteps", "768"],
    "sac_jax": ["--algo", "sac_jax", "--n-envs", "2", "--set", "learning_starts=100",
                "batch_size=32", "buffer_size=4000", "gradient_steps=2",
                "--total-timesteps", "768"],
}
HOW = {"ppo": "sigkill", "sac": "sigint", "sac_jax": "sigint"}


def _cmd(*args: str) -> list[str]:
    return [sys.executable, str(ROOT / "train.py"), *args]


def _wait_for(check, timeout: float = 300.0) -> None:
    end = time.time() + timeout
    while not check():
        if time.time() > end:
            raise AssertionError("timed out")
        time.sleep(0.05)


def _final(run: Path) -> Path:
    folder, _ = newest_bundle(run / "final")
    return folder


def _curve(run: Path) -> list[dict[str, str]]:
    rows = list(csv.DictReader((run / "evaluations.csv").open()))
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def _params(bundle: Path) -> dict[str, np.ndarray]:
    """Every tensor of the final model file: the policy's and the optimisers' state."""
    import zipfile

    from agents.bundle import read_manifest

    out: dict[str, np.ndarray] = {}
    algo = read_manifest(bundle)["algo"]
    if algo.endswith("_jax"):  # sbx: the networks' and optimisers' states are in the policy
        import jax

        from agents.algorithms import algorithm_class

        model = algorithm_class(algo).load(bundle / "model.zip")
        states = {"actor": model.policy.actor_state, "qf": model.policy.qf_state,
                  "ent_coef": model.ent_coef_state, "key": model.key,
                  "policy_key": model.policy.key, "noise_key": model.policy.noise_key}
        for path, leaf in jax.tree_util.tree_leaves_with_path(states):
            out[jax.tree_util.keystr(path)] = np.asarray(leaf)
    with zipfile.ZipFile(bundle / "model.zip") as zf:
        for name in zf.namelist():
            if name.endswith(".pth"):
                with zf.open(name) as fh:
                    state = torch.load(fh, map_location="cpu", weights_only=False)
                for key, value in _flatten(name, state):
                    out[key] = value
    with np.load(bundle / "vecnormalize.npz") as stats:
        out.update({f"stats.{k}": stats[k] for k in stats.files})
    return out


def _flatten(prefix: str, value):
    if isinstance(value, torch.Tensor):
        yield prefix, value.detach().numpy()
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _flatten(f"{prefix}.{k}", v)
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            yield from _flatten(f"{prefix}.{i}", v)
    else:
        yield prefix, np.asarray(value)


@pytest.fixture(scope="module", params=[
    # the comparison loads the JAX model in this process: run last (tests/conftest.py)
    pytest.param(a, marks=pytest.mark.jax) if a.endswith("_jax") else a
    for a in sorted(LEARNERS)])
def uninterrupted(request, tmp_path_factory):
    algo = request.param
    run = tmp_path_factory.mktemp(algo) / "run"
    res = subprocess.run(_cmd(*LEARNERS[algo], *COMMON, "--run-dir", str(run)), cwd=ROOT,
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr
    return algo, run


def _assert_same_run(resumed: Path, reference: Path) -> None:
    assert bundles(resumed / "final")[-1][0] == bundles(reference / "final")[-1][0]
    assert _curve(resumed) == _curve(reference)
    got, want = _params(_final(resumed)), _params(_final(reference))
    assert sorted(got) == sorted(want)
    differ = [k for k in want if not np.array_equal(got[k], want[k])]
    assert not differ, f"{len(differ)} of {len(want)} arrays differ, e.g. {differ[:3]}"


def test_a_killed_and_resumed_run_equals_the_uninterrupted_one(uninterrupted, tmp_path):
    """PPO is killed with SIGKILL (the last periodic checkpoint is resumed from), SAC and
    SAC on JAX with SIGINT (it checkpoints at the next rollout start and exits 130)."""
    algo, reference = uninterrupted
    how = HOW[algo]
    run = tmp_path / "run"
    proc = subprocess.Popen(_cmd(*LEARNERS[algo], *COMMON, "--run-dir", str(run)), cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(lambda: len(bundles(run / "checkpoints")) >= 1 or proc.poll() is not None)
        assert proc.poll() is None, "the run ended before its first checkpoint"
        proc.send_signal(signal.SIGINT if how == "sigint" else signal.SIGKILL)
        _, err = proc.communicate(timeout=300)
    finally:
        proc.kill()
    if how == "sigint":
        assert proc.returncode == 130, err
        assert "checkpoint saved" in err
    assert not (run / "final").exists() or not bundles(run / "final")
    stopped_at = newest_bundle(run / "checkpoints")[0].name
    res = subprocess.run(_cmd("--algo", algo, "--resume", str(run), "--no-progress"),
                         cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr
    said = "".join((res.stdout + res.stderr).split())  # the console wraps long lines
    assert f"resumingfrom{run / 'checkpoints' / stopped_at}" in said
    _assert_same_run(run, reference)
