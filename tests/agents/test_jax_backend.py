"""The JAX learners (sbx): each trains a thousand steps through the training code, saves a
model folder and flies through evaluate.py and the sweep's jobs; a model of one backend
given to the other's loader, and safe loading of a JAX model, are one-line refusals."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from agents.algorithms import ALGORITHMS, backend_of
from agents.backends import JAX
from agents.bundle import newest_bundle, verify_bundle
from agents.config import check_hyperparams, load_hyperparams, split_hyperparams
from agents.policy import LearnedPolicy, zip_backend
from agents.training import TrainArgs, train
from hauq_env import ENV_ID

pytestmark = pytest.mark.jax  # JAX in this process: run last (tests/conftest.py)

ROOT = Path(__file__).resolve().parents[2]
JAX_ALGOS = sorted(a for a, row in ALGORITHMS.items() if row.backend is JAX)
# a few thousand steps of each: updates from step 200 on, small networks for CrossQ's critic
TINY = {"n_envs": 2, "learning_starts": 200, "gradient_steps": 2, "batch_size": 64,
        "buffer_size": 5000}
STEPS = 1000
CRITIC = {"crossq_jax": ["policy_kwargs.net_arch.qf=[64, 64]",
                         "policy_kwargs.net_arch.pi=[64, 64]"]}


@pytest.fixture(scope="module", params=JAX_ALGOS)
def jax_run(request, tmp_path_factory) -> tuple[str, Path]:
    algo = request.param
    run = tmp_path_factory.mktemp(algo) / "run"
    sets = [f"{k}={v}" for k, v in TINY.items() if k != "n_envs"] + CRITIC.get(algo, [])
    train(TrainArgs(algo, total_timesteps=STEPS, n_envs=TINY["n_envs"], seed=0,
                    run_dir=str(run), set=sets, progress=False, eval_freq=STEPS // 2,
                    eval_episodes=2, checkpoint_freq=STEPS // 2))
    return algo, run


def test_each_jax_learner_trains_and_saves_a_model_folder(jax_run):
    algo, run = jax_run
    final, _ = newest_bundle(run / "final")
    manifest = verify_bundle(final)
    assert manifest["algo"] == algo and manifest["timesteps"] == STEPS
    assert manifest["normalize"] and zip_backend(final / "model.zip") is JAX
    policy = LearnedPolicy.load(run)
    assert type(policy.model).__module__.startswith("sbx.")
    versions = json.loads((run / "manifest.json").read_text())["versions"]
    for lib in ("sbx", "jax", "flax", "optax"):  # the run's manifest names its learner's
        assert versions[lib] == JAX.versions()[lib] and versions[lib], lib
    # it has trained: hundreds of updates after learning_starts (each learner counts its
    # own way: gradient steps, calls or policy updates)
    assert policy.model._n_updates >= 200
    action, _ = policy.predict(np.zeros((3, 22), np.float32))
    assert action.shape == (3, 4) and np.isfinite(action).all()
    assert np.abs(action).max() <= 1.0
    rows = (run / "evaluations.csv").read_text().splitlines()
    assert len(rows) == 3  # header, half-way and the end


def test_evaluate_cli_flies_a_jax_model(jax_run, tmp_path):
    import evaluate

    algo, run = jax_run
    out = tmp_path / "ev"
    assert evaluate.main(["--policy", algo, "--model", str(run), "--episodes", "2",
                          "--out", str(out), "--no-plots", "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert algo in json.dumps(summary)
    assert (out / "episodes.csv").read_text().count(algo) >= 2


def test_the_sweep_trains_and_evaluates_a_jax_learner(tmp_path):
    """sweeps.jobs' trial and evaluation functions (what a Ray worker runs), in-process."""
    from sweeps.jobs import run_evaluation, run_trial
    from sweeps.suite import parse_suite, resolve

    suite = resolve(parse_suite({
        "name": "jax", "training": {
            "algorithms": ["sac_jax"], "seeds": [0], "scenarios": ["randomized"],
            "timesteps": 1000, "eval_freq": 1000, "eval_episodes": 2,
            "checkpoint_freq": 1000,
            "set": {"sac_jax": [f"{k}={v}" for k, v in TINY.items()]}},
        "test": {"scenarios": ["randomized"], "episodes": 2, "seed": 2000000,
                 "gust": "standard"},
        "controllers": ["pid"]}))
    (trial,) = suite["trials"].values()
    record = run_trial(trial, tmp_path)
    assert record["status"] == "done" and record["timesteps"] == 1000
    (ev,) = [e for e in suite["evaluations"].values() if e["trial"] == trial["id"]]
    result = run_evaluation(ev, tmp_path)
    assert result["status"] == "done" and result["algo"] == "sac_jax"


def test_a_model_of_the_other_backend_is_refused_by_name(jax_run):
    algo, run = jax_run
    twin = algo.removesuffix("_jax")
    final, _ = newest_bundle(run / "final")
    with pytest.raises(ValueError, match=rf"is a JAX \(sbx\) model, not a PyTorch .* {twin} "
                                         rf"model; load it as {algo}$"):
        LearnedPolicy.load(final / "model.zip", algo=twin)  # a bare zip: no manifest to read
    with pytest.raises(ValueError, match=f"holds a {algo} model, not {twin}"):
        LearnedPolicy.load(run, algo=twin)
    with pytest.raises(ValueError, match=f"safe loading does not apply to {algo} models"):
        LearnedPolicy.load(run, safe=True)


def test_a_torch_model_given_to_the_jax_loader_is_refused():
    with pytest.raises(ValueError, match=r"is a PyTorch .* model, not a JAX \(sbx\) sac_jax "
                                         r"model; load it as sac$"):
        LearnedPolicy.load(ROOT / "models" / "sac" / "model.zip", algo="sac_jax")


@pytest.mark.parametrize("algo", JAX_ALGOS)
def test_the_shipped_jax_files_are_checked_like_the_others(algo):
    params = load_hyperparams(algo, ENV_ID)
    check_hyperparams(algo, params)  # builds the sbx policy once
    bad = dict(params, policy_kwargs="dict(net_arch=[64, 0])")
    with pytest.raises(ValueError, match="layer widths must be whole numbers >= 1"):
        check_hyperparams(algo, bad)
    with pytest.raises(ValueError, match="has no JAX \\(flax\\) form"):
        split_hyperparams(dict(params, policy_kwargs="dict(activation_fn=nn.Softmin)"),
                          backend_of(algo))
    pk = split_hyperparams(dict(params, policy_kwargs="dict(activation_fn=nn.Tanh)"),
                           backend_of(algo))[1]["policy_kwargs"]
    import flax.linen

    assert pk["activation_fn"] is flax.linen.tanh


def test_a_policy_without_a_shipped_model_says_so_in_one_line():
    from agents.policy import load_learned

    with pytest.raises(ValueError, match=r"^no no-such-model model ships with hauq \(.*"
                                         r"does not exist\); give a model folder"):
        load_learned(algo="sac_jax", name="no-such-model")
