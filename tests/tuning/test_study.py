"""The hyperparameter studies (tuning/, tune.py): the search space's mapping onto the learners'
arguments, and a real two-trial study under a tiny CPU budget that is stopped, resumed and
recorded."""

from __future__ import annotations

import csv
import json

import optuna
import pytest
import yaml

import tuning
from agents.config import check_hyperparams, load_hyperparams
from agents.zoo_syntax import policy_kwargs_of
from hauq_env import ENV_ID
from tune import main

pytestmark = pytest.mark.jax  # JAX in this process: run last (tests/conftest.py)


@pytest.mark.parametrize("algo", sorted(tuning.SPACES))
def test_the_shipped_settings_are_a_point_of_the_space(algo):
    """Trial 0 of every study is the shipped file: its settings map back onto it."""
    params = tuning.shipped_params(algo)
    assert set(params) == set(tuning.SPACES[algo])
    again = tuning.trial_hyperparams(algo, params)
    shipped = load_hyperparams(algo, ENV_ID)
    for key in ("n_envs", "gradient_steps", "batch_size", "learning_rate", "gamma",
                "learning_starts"):
        assert again[key] == shipped[key], key
    check_hyperparams(algo, again)


@pytest.mark.parametrize("algo", sorted(tuning.SPACES))
def test_a_sampled_point_maps_onto_the_learners_arguments(algo):
    trial = optuna.trial.FixedTrial({**tuning.shipped_params(algo), "n_envs": 16,
                                     "utd": 0.25, "width": 128, "use_sde": True})
    params = tuning.sample(trial, algo)
    hyper = tuning.trial_hyperparams(algo, params)
    assert hyper["n_envs"] == 16 and hyper["train_freq"] == 1
    assert hyper["gradient_steps"] == 4  # 0.25 gradient steps per transition, 16 envs
    assert hyper["use_sde"] is True and hyper["policy_kwargs"]["log_std_init"] == -3
    arch = hyper["policy_kwargs"]["net_arch"]
    if algo == "crossq_jax":
        assert arch == {"pi": [128, 128], "qf": [params["critic_width"]] * 2}
    else:
        assert arch == [128, 128]
    check_hyperparams(algo, hyper)


@pytest.mark.parametrize("algo", sorted(tuning.SPACES))
def test_a_trial_reads_the_same_on_the_pytorch_twin(algo):
    """The settings a study chooses for a JAX learner are valid for its PyTorch twin."""
    trial = optuna.trial.FixedTrial({**tuning.shipped_params(algo), "n_steps": 3})
    hyper = tuning.trial_hyperparams(algo, tuning.sample(trial, algo))
    twin, torch_hyper = tuning.torch_twin(algo, hyper)
    assert twin == algo.removesuffix("_jax") and torch_hyper["n_steps"] == 3
    check_hyperparams(twin, torch_hyper)  # every key an argument of the twin's class
    if algo == "tqc_jax":
        assert "top_quantiles_to_drop_per_net" not in torch_hyper["policy_kwargs"]
        assert torch_hyper["top_quantiles_to_drop_per_net"] == \
            tuning.shipped_params(algo)["top_quantiles_to_drop_per_net"]
    if "layer_norm" in tuning.SPACES[algo]:
        with pytest.raises(ValueError, match=r"layer_norm=True has no .* \(PyTorch\) form"):
            tuning.torch_twin(algo, tuning.trial_hyperparams(algo, tuning.sample(
                optuna.trial.FixedTrial({**tuning.shipped_params(algo), "layer_norm": True}),
                algo)))



@pytest.mark.parametrize("algo", ["sac_jax", "tqc_jax", "crossq_jax"])
def test_the_shipped_pytorch_file_is_the_twin_of_the_shipped_jax_file(algo):
    """sac.yml, tqc.yml and crossq.yml are their studies' result too: the JAX file in
    PyTorch terms."""
    twin, hyper = tuning.torch_twin(algo, load_hyperparams(algo, ENV_ID))
    shipped = load_hyperparams(twin, ENV_ID)
    assert {**shipped, "policy_kwargs": policy_kwargs_of(shipped)} == hyper

def test_the_score_is_success_with_a_tie_breaker_below_two_episodes():
    score = tuning.evaluation_score
    assert score({"success_rate": 0.0, "crash_rate": 1.0,
                  "steady_state_error_m": float("nan")}) == 0.0
    near = score({"success_rate": 0.0, "crash_rate": 0.0, "steady_state_error_m": 0.05})
    far = score({"success_rate": 0.0, "crash_rate": 0.0, "steady_state_error_m": 0.5})
    crashing = score({"success_rate": 0.0, "crash_rate": 0.5, "steady_state_error_m": 0.05})
    assert 0.0 < far < crashing < near <= tuning.PRECISION_WEIGHT
    one_more = score({"success_rate": 0.05, "crash_rate": 0.0, "steady_state_error_m": 0.5})
    assert near < one_more + tuning.PRECISION_WEIGHT  # never more than two episodes' worth
    assert tuning.PRECISION_WEIGHT <= 2 / 20


def _settings(folder, trials):
    return tuning.StudySettings("sac_jax", folder, trials=trials, budget_s=4.0, every_s=2.0,
                                episodes=2, startup_trials=1)


def _small_space(monkeypatch) -> None:
    """sac_jax's space with learning from step 200 on 4 envs: trials of a few CPU seconds
    learn something (in this process only: Ray workers sample the real space)."""
    monkeypatch.setitem(tuning.SPACES, "sac_jax", {**tuning.SPACES["sac_jax"],
                                                   "learning_starts": ("categorical", [200]),
                                                   "n_envs": ("categorical", [4])})


def test_a_study_records_every_trial_and_resumes(tmp_path, monkeypatch):
    _small_space(monkeypatch)
    folder = tmp_path / "study"
    study = tuning.run_study(_settings(folder, 1), ["test"], log=lambda _: None)
    (first,) = study.trials
    shipped = load_hyperparams("sac_jax", ENV_ID)
    assert first.params["learning_rate"] == pytest.approx(shipped["learning_rate"])  # first
    assert first.state == optuna.trial.TrialState.COMPLETE
    curve = first.user_attrs["curve"]
    assert [r["cpu_s"] for r in curve] == [2.0, 4.0]
    assert all(0.0 <= r["success"] <= 1.0 and r["timesteps"] > 0 for r in curve)
    assert first.value == pytest.approx(sum(r["score"] for r in curve) / 2)
    assert all(r["score"] == tuning.evaluation_score(
        {"success_rate": r["success"], "crash_rate": r["crash_rate"],
         "steady_state_error_m": r["steady_state_error_m"]}) for r in curve)
    # a trial left running by a killed process is failed and its parameters run again
    left = study.ask()
    left_params = tuning.sample(left, "sac_jax")
    lines: list[str] = []
    study = tuning.run_study(_settings(folder, 2), ["test"], log=lines.append)
    assert any(f"trial {left.number} was left running" in line for line in lines)
    states = [t.state for t in study.trials]
    assert states == [optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL,
                      optuna.trial.TrialState.COMPLETE]
    assert study.trials[2].params == left_params
    # stopped twice before its queue ran (queued by the interrupt, then left running):
    # the point runs once, not twice
    left = study.ask()
    left_params = tuning.sample(left, "sac_jax")
    study.enqueue_trial(left_params, skip_if_exists=False)
    lines = []
    study = tuning.run_study(_settings(folder, 3), ["test"], log=lines.append)
    assert f"trial {left.number} was left running: failed, its parameters are already " \
        "queued" in lines
    assert [t.state for t in study.trials][3:] == [optuna.trial.TrialState.FAIL,
                                                   optuna.trial.TrialState.COMPLETE]
    assert study.trials[4].params == left_params
    rows = list(csv.DictReader((folder / tuning.TRIALS_CSV).open()))
    assert [r["state"] for r in rows] == ["COMPLETE", "FAIL", "COMPLETE", "FAIL", "COMPLETE"]
    assert rows[0]["evaluations"] == "2" and float(rows[0]["value"]) == pytest.approx(
        first.value, abs=1e-4)
    best = yaml.safe_load((folder / tuning.BEST).read_text())[ENV_ID]
    check_hyperparams("sac_jax", best)
    described = json.loads((folder / tuning.STUDY).read_text())
    assert described["budget_s"] == 4.0 and "learning_rate" in described["space"]
    # each resume that moved the target to reach is recorded, the first start's kept
    assert described["trials"] == 3 and described["manifest"]["command"] == "python test"
    assert [r["trials"] for r in described["retargeted"]] == [2, 3]
    assert (folder / "trials" / "trial-0000" / "evaluations.csv").is_file()
    # the report: trials.csv again and the figure, from the journal alone
    (folder / tuning.TRIALS_CSV).unlink()
    assert main(["--algo", "sac_jax", "--out", str(folder), "--report"]) == 0
    assert (folder / tuning.TRIALS_CSV).read_text().count("\n") == 6
    png = (folder / tuning.FIGURE).read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
    from tuning.records import figure_title as _title  # counts the trials that finished
    from tuning.study import finished
    assert _title("sac_jax", folder, finished(study)).startswith(
        "sac_jax tuning study: 3 trials of 4 CPU s on randomized")
    # the same folder with other settings is refused, before any work
    with pytest.raises(ValueError, match=r"holds a study with budget_s=4\.0"):
        tuning.run_study(tuning.StudySettings("sac_jax", folder, budget_s=5.0, every_s=2.0,
                                              episodes=2), ["test"])


def test_the_cli_refuses_bad_input_in_one_line(tmp_path, capsys):
    for argv, fragment in [(["--trials", "0"], "--trials=0 is outside the allowed range [1,"),
                           (["--every-s", "900"], "--every-s=900.0 must be at most --budget-s"),
                           (["--budget-s", "nan"], "--budget-s=nan is outside the allowed"),
                           (["--budget-s", "inf"], "--budget-s=inf is outside the allowed"),
                           (["--scenario", "moon"], "invalid choice: 'moon'"),
                           (["--workers", "0"], "--workers=0 is outside the allowed range"),
                           (["--enqueue-best-of", str(tmp_path / "nowhere")],
                            "--enqueue-best-of " + str(tmp_path / "nowhere") + ": holds no"),
                           (["--enqueue", "width=100"],
                            "--enqueue 'width=100': width must be one of 64, 128, 256"),
                           (["--enqueue", "learning_rate=1"],
                            "--enqueue 'learning_rate=1': learning_rate must be a number in"),
                           (["--enqueue", "critic_width=256"],
                            "sac_jax's space has no 'critic_width'"),
                           (["--enqueue", "use_sde=1"], "use_sde must be one of False, True"),
                           (["--enqueue", "width"], "must look like name=value")]:
        with pytest.raises(SystemExit) as exit_:
            main(["--algo", "sac_jax", "--out", str(tmp_path / "s"), *argv])
        err = capsys.readouterr().err
        assert exit_.value.code == 2 and fragment in err and "Traceback" not in err
    assert not (tmp_path / "s").exists()


def test_the_study_records_the_command_as_typed(tmp_path, monkeypatch):
    """study.json's manifest names the command a user typed, once ``python``."""
    import tune as cli
    import tuning.study
    from hauq_env.provenance import manifest

    seen: list[list[str]] = []
    monkeypatch.setattr(tuning.study, "run_study", lambda settings, argv, **kw: seen.append(argv))
    args = ["--algo", "sac_jax", "--out", str(tmp_path / "s"), "--trials", "2"]
    assert cli.main(args) == 0
    assert manifest(seen[0])["command"] == "python tune.py " + " ".join(args)



def test_a_resumed_study_draws_new_points(tmp_path, monkeypatch):
    """A seeded sampler started again would replay its first start's random draws: each
    start is seeded after the trials the journal holds."""
    import tuning.study as study_module

    def objective(settings):
        return lambda trial: float(tuning.sample(trial, settings.algo)["learning_rate"])

    monkeypatch.setattr(study_module, "objective", objective)
    settings = tuning.StudySettings("sac_jax", tmp_path / "s", trials=3, budget_s=4.0,
                                    every_s=2.0, episodes=2, startup_trials=8)
    tuning.run_study(settings, ["test"], log=lambda _: None)
    more = tuning.StudySettings("sac_jax", tmp_path / "s", trials=5, budget_s=4.0,
                                every_s=2.0, episodes=2, startup_trials=8)
    study = tuning.run_study(more, ["test"], log=lambda _: None)
    drawn = [t.params for t in study.trials[1:]]  # trial 0: the shipped file
    assert len(drawn) == 4
    assert all(a != b for i, a in enumerate(drawn) for b in drawn[i + 1:]), drawn

def _finished_study(folder, algo: str, params: dict, value: float | None) -> None:
    """A study folder of ``algo`` holding one trial (no training): complete with ``value``,
    or, without one, pruned."""
    from tuning.study import _journal

    folder.mkdir(parents=True)
    (folder / tuning.STUDY).write_text(json.dumps({"algo": algo}))
    study = optuna.create_study(study_name=algo, storage=_journal(folder / tuning.JOURNAL),
                                direction="maximize")
    dists = {k: optuna.distributions.CategoricalDistribution(spec[1])
             if spec[0] == "categorical" else
             optuna.distributions.FloatDistribution(spec[1], spec[2], log=True)
             for k, spec in tuning.SPACES[algo].items()}
    state = optuna.trial.TrialState.PRUNED if value is None else optuna.trial.TrialState.COMPLETE
    study.add_trial(optuna.trial.create_trial(params=params, distributions=dists, value=value,
                                              state=state))


def _record_trials(monkeypatch) -> list[tuple[dict, dict]]:
    """Trials train nothing: each appends (its parameters, its user attributes) to the list
    returned and scores 0."""
    import tuning.study as study_module

    ran: list[tuple[dict, dict]] = []

    def objective(settings):
        def run(trial):
            ran.append((tuning.sample(trial, settings.algo), dict(trial.user_attrs)))
            return 0.0
        return run

    monkeypatch.setattr(study_module, "objective", objective)
    return ran


def test_a_study_runs_the_best_of_another_next(tmp_path, monkeypatch):
    """--enqueue-best-of: the other study's best, in this space's terms, runs next; the
    record says where it came from; a folder without a complete trial is refused."""
    tqc = {**tuning.shipped_params("tqc_jax"), "learning_rate": 2.5e-3, "width": 128,
           "top_quantiles_to_drop_per_net": 5, "layer_norm": True, "use_sde": True}
    _finished_study(tmp_path / "tqc", "tqc_jax", tqc, 0.4)
    point, source = tuning.best_point_of(tmp_path / "tqc", "sac_jax")
    assert "top_quantiles_to_drop_per_net" not in point  # not SAC's
    assert point == {k: v for k, v in tqc.items() if k in tuning.SPACES["sac_jax"]}
    assert source.startswith("tqc_jax trial 0 (0.400")
    ran = _record_trials(monkeypatch)
    lines: list[str] = []
    tuning.run_study(_settings(tmp_path / "sac", 2), ["test"], log=lines.append,
                     enqueue_best_of=tmp_path / "tqc")
    assert ran[0][0] == tuning.shipped_params("sac_jax")  # trial 0: the shipped file
    # each line names the trial that ran, not the queued one after it
    assert [line.split(" (")[0] for line in lines] == [
        f"queued next: the best of {source.split(' (')[0]}", "trial 0: complete 0.000",
        "trial 1: complete 0.000"]
    assert ran[1] == ({**point}, {"enqueued_from": source})
    # the same command again, to resume: the point it queued before is not queued again
    lines = []
    tuning.run_study(_settings(tmp_path / "sac", 3), ["test"], log=lines.append,
                     enqueue_best_of=tmp_path / "tqc")
    assert lines[0] == f"the best of {source} was queued before: not again"
    assert len(ran) == 3 and "enqueued_from" not in ran[2][1]
    empty = tmp_path / "empty"
    _finished_study(empty, "tqc_jax", tqc, None)
    with pytest.raises(ValueError, match="no trial is complete"):
        tuning.best_point_of(empty, "sac_jax")
    with pytest.raises(ValueError, match="holds no study"):
        tuning.best_point_of(tmp_path / "nowhere", "sac_jax")


@pytest.mark.jax
@pytest.mark.parametrize("momentum", [0.9, 0.99])
def test_the_pytorch_twin_keeps_crossqs_running_average(momentum):
    """sbx and sb3-contrib write CrossQ's batch-renormalisation momentum by opposite rules;
    the twin's value moves sb3-contrib's running mean exactly as sbx's moves."""
    import jax
    import numpy as np
    import torch
    from sb3_contrib.common.torch_layers import BatchRenorm1d
    from sbx.common.jax_layers import BatchRenorm

    hyper = {"n_envs": 8, "policy_kwargs": {"net_arch": {"pi": [64, 64], "qf": [256, 256]},
                                            "batch_norm_momentum": momentum}}
    _, twin = tuning.torch_twin("crossq_jax", hyper)
    x = np.random.default_rng(0).normal(3.0, 2.0, size=(256, 5)).astype(np.float32)
    layer = BatchRenorm(use_running_average=False, momentum=momentum)
    variables = layer.init(jax.random.PRNGKey(0), x)
    _, state = layer.apply(variables, x, mutable=["batch_stats"])
    torch_layer = BatchRenorm1d(5, momentum=twin["policy_kwargs"]["batch_norm_momentum"])
    torch_layer.train()
    torch_layer(torch.from_numpy(x))
    np.testing.assert_allclose(torch_layer.ra_mean.numpy(),
                               np.asarray(state["batch_stats"]["mean"]), rtol=1e-5)
    assert not np.allclose(torch_layer.ra_mean.numpy(), 0.0)


def test_a_point_given_on_the_command_line_runs_next(tmp_path, monkeypatch):
    """--enqueue: the point runs next (with --enqueue-best-of, over that trial's values), the
    sampler draws what it lacks, the record says where it came from, and a resume does not
    queue it again."""
    point = tuning.parse_point("crossq_jax", ["critic_width=256", "policy_delay=1",
                                              "learning_rate=2e-3", "use_sde=true"])
    assert point == {"critic_width": 256, "policy_delay": 1, "learning_rate": 2e-3,
                     "use_sde": True}
    sac = {**tuning.shipped_params("sac_jax"), "learning_rate": 1e-3}
    _finished_study(tmp_path / "sac", "sac_jax", sac, 0.5)
    ran = _record_trials(monkeypatch)
    settings = tuning.StudySettings("crossq_jax", tmp_path / "x", trials=2, budget_s=4.0,
                                    every_s=2.0, episodes=2, startup_trials=1)
    lines: list[str] = []
    tuning.run_study(settings, ["test"], log=lines.append, enqueue_best_of=tmp_path / "sac",
                     enqueue=point)
    params, attrs = ran[1]
    shared = {k: v for k, v in sac.items() if k in tuning.SPACES["crossq_jax"]}
    assert params == {**params, **shared, **point}  # the command line wins over the best
    assert set(params) == set(tuning.SPACES["crossq_jax"])  # the rest drawn
    assert attrs["enqueued_from"].startswith("sac_jax trial 0 (0.500")
    assert attrs["enqueued_from"].endswith("with critic_width=256 policy_delay=1 "
                                           "learning_rate=0.002 use_sde=True")
    assert lines[0].startswith("queued next: the best of sac_jax trial 0")
    more = tuning.StudySettings("crossq_jax", tmp_path / "x", trials=3, budget_s=4.0,
                                every_s=2.0, episodes=2, startup_trials=1)
    lines = []
    tuning.run_study(more, ["test"], log=lines.append, enqueue_best_of=tmp_path / "sac",
                     enqueue=point)
    assert lines[0].endswith("was queued before: not again")
    assert len(ran) == 3 and "enqueued_from" not in ran[2][1]
    # alone, the point is all there is
    alone = tmp_path / "y"
    tuning.run_study(tuning.StudySettings("crossq_jax", alone, trials=2, budget_s=4.0,
                                          every_s=2.0, episodes=2, startup_trials=1),
                     ["test"], log=lambda _: None, enqueue={"critic_width": 512})
    assert ran[-1][0]["critic_width"] == 512
    assert ran[-1][1]["enqueued_from"] == "the command line: critic_width=512"


def test_a_study_another_process_runs_is_refused_and_a_dead_ones_lock_is_free(tmp_path):
    """One lock (hauq_env.fileio.FolderLock, as the sweep's): a live holder refuses a second
    start in one line, before any trial; a lock file left by a killed process holds
    nothing."""
    import subprocess
    import sys

    from tuning.layout import LOCK

    folder = tmp_path / "s"
    folder.mkdir()
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from hauq_env.fileio import FolderLock; "
         f"FolderLock({str(folder)!r}, name={LOCK!r}).acquire(); print('held', flush=True); "
         "time.sleep(60)"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(ValueError, match="is being written by process"):
            tuning.run_study(_settings(folder, 1), ["test"], log=lambda _: None)
    finally:
        holder.kill()
        holder.wait()
    assert (folder / LOCK).exists()  # left behind by the killed holder: no longer held
    from hauq_env.fileio import FolderLock

    FolderLock(folder, name=LOCK).acquire().release()


def test_a_trials_recorded_command_trains_it_again_to_the_same_curve(tmp_path, monkeypatch):
    """The trial's train.py command (its hyperparameter file, seed, settings and the
    timesteps its CPU-time budget evaluated at) re-runs to the same validation curve."""
    import shlex

    from tests.programs import run_cli

    _small_space(monkeypatch)
    folder = tmp_path / "study"
    study = tuning.run_study(_settings(folder, 1), ["test"], log=lambda _: None)
    (trial,) = study.trials
    command = trial.user_attrs["command"]
    assert (folder / "trials" / "trial-0000.command.txt").read_text().strip() == command
    argv = shlex.split(command)
    assert argv[:2] == ["python", "train.py"] and "--eval-at" in argv
    monkeypatch.chdir(tmp_path)  # the replay's run folder: runs/ here
    res = run_cli("train.py", *argv[2:], "--run-dir", str(tmp_path / "replay"))
    assert res.returncode == 0, res.stderr
    rows = list(csv.DictReader((tmp_path / "replay" / "evaluations.csv").open()))
    curve = trial.user_attrs["curve"]
    assert [int(float(r["timesteps"])) for r in rows] == [r["timesteps"] for r in curve]
    assert [float(r["success_rate"]) for r in rows] == [r["success"] for r in curve]
    assert [float(r["steady_state_error_m"]) for r in rows] == pytest.approx(
        [r["steady_state_error_m"] for r in curve], rel=0, abs=0, nan_ok=True)


def test_a_study_runs_its_trials_on_ray_two_at_a_time(tmp_path):
    """--workers 2: two trials at once, each a one-CPU Ray task sharing the journal (a
    real local instance); the record is the one a study in one process writes, and the
    two tasks' samplers drew different points (the workers sample the real space: a
    monkeypatch here would not reach them)."""
    folder = tmp_path / "study"
    lines: list[str] = []
    study = tuning.run_study(_settings(folder, 3), ["test"], log=lines.append, workers=2)
    states = [t.state for t in study.trials]
    assert states.count(optuna.trial.TrialState.COMPLETE) + states.count(
        optuna.trial.TrialState.PRUNED) == 3, states
    assert len(study.trials) == 3 and len(lines) == 3
    assert study.trials[0].params["learning_rate"] == pytest.approx(
        load_hyperparams("sac_jax", ENV_ID)["learning_rate"])  # the shipped file first
    drawn = [t.params for t in study.trials[1:]]
    assert drawn[0] != drawn[1]
    starts = sorted(t.datetime_start for t in study.trials)
    ends = sorted(t.datetime_complete for t in study.trials)
    assert starts[1] < ends[0]  # two ran at once
    rows = list(csv.DictReader((folder / tuning.TRIALS_CSV).open()))
    assert len(rows) == 3 and (folder / tuning.BEST).is_file()
    for t in study.trials:
        assert (folder / "trials" / f"trial-{t.number:04d}.command.txt").is_file()


def test_tune_refuses_a_folder_that_is_not_a_studys_and_damaged_records(tmp_path, capsys):
    """What the sweep refuses, the studies refuse, in one line and before anything is
    written: a folder of someone else's files, an empty --out, a study.json or journal
    that is not a study's."""
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "trials.csv").write_text("precious")
    (mine / "best.yml").write_text("precious")
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    (damaged / tuning.STUDY).write_text("{not json")
    listed = tmp_path / "listed"
    listed.mkdir()
    (listed / tuning.STUDY).write_text("[1, 2]")
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / tuning.JOURNAL).write_text("1 2 3\n")
    for out, fragment in [(mine, "files of its own and no study.json"),
                          ("", "is empty; give a folder"),
                          (damaged, "study.json cannot be read"),
                          (listed, "study.json is not a study's record"),
                          (foreign, "is not an Optuna journal (line 1")]:
        with pytest.raises(SystemExit) as exit_:
            main(["--algo", "sac_jax", "--out", str(out), "--trials", "1"])
        err = capsys.readouterr().err.strip().splitlines()
        assert exit_.value.code == 2 and fragment in err[-1] and len(err[-1]) < 400, err
    assert sorted(p.name for p in mine.iterdir()) == ["best.yml", "trials.csv"]
    assert (mine / "trials.csv").read_text() == "precious"
    with pytest.raises(SystemExit):
        main(["--algo", "sac_jax", "--out", str(foreign), "--report"])
    assert "not an Optuna journal" in capsys.readouterr().err


def test_a_torn_journal_record_is_dropped_before_anything_is_appended(tmp_path, monkeypatch):
    """A kill in the middle of a journal write leaves a last line without its end: the
    next start drops it (saying so) and the study reads whole after more trials; a lock
    file with any content blocks nothing once its process is gone."""
    _record_trials(monkeypatch)
    folder = tmp_path / "s"
    settings = tuning.StudySettings("sac_jax", folder, trials=1, budget_s=4.0, every_s=2.0,
                                    episodes=2, startup_trials=8)
    tuning.run_study(settings, ["test"], log=lambda _: None)
    with (folder / tuning.JOURNAL).open("ab") as fh:
        fh.write(b'{"op_code": 5, "worker_id": "x", "trial_id": 0, "st')  # cut by a kill
    from tuning.layout import LOCK

    (folder / LOCK).write_text("0")  # a lock file a killed process left, any content
    lines: list[str] = []
    more = tuning.StudySettings("sac_jax", folder, trials=3, budget_s=4.0, every_s=2.0,
                                episodes=2, startup_trials=8)
    tuning.run_study(more, ["test"], log=lines.append)
    assert any("cut short" in line for line in lines), lines
    study = tuning.load_study(folder, "sac_jax")
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.COMPLETE] * 3
    assert (folder / tuning.JOURNAL).read_bytes().endswith(b"\n")
