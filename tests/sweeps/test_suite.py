"""Suite files: every shipped suite parses; every bad field is refused with one line
naming the field, its value and what is allowed."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from hauq_env.fileio import FolderLock
from sweeps.suite import SuiteError, load_suite, parse_suite, resolve

SUITES = Path(__file__).resolve().parents[2] / "suites"
BASE = {
    "name": "t",
    "training": {"algorithms": ["ppo"], "seeds": [0, 1], "scenarios": ["randomized"],
                 "timesteps": 4096, "set": {"ppo": ["n_envs=4"]}},
    "test": {"scenarios": ["randomized"], "episodes": 4, "seed": 2_000_000},
    "controllers": ["pid"],
}


def _with(path: str, value):
    raw = copy.deepcopy(BASE)
    *parents, last = path.split(".")
    node = raw
    for key in parents:
        node = node[key]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value
    return raw


def _uses_jax(suite: Path) -> bool:
    """Whether the suite trains a JAX learner (resolving it checks the learner's arguments,
    which loads JAX: such a case runs last, tests/conftest.py)."""
    return "_jax" in suite.read_text()


@pytest.mark.parametrize("suite", [
    pytest.param(p, marks=pytest.mark.jax) if _uses_jax(p) else p
    for p in sorted(SUITES.glob("*.yml"))], ids=lambda p: p.stem)
def test_shipped_suites_parse(suite):
    resolved = resolve(load_suite(suite))
    assert resolved["evaluations"]


def test_grid_expands_with_stable_ids_and_hashes():
    a, b = resolve(parse_suite(BASE)), resolve(parse_suite(copy.deepcopy(BASE)))
    assert a["name"] == "t"
    assert list(a["trials"]) == ["ppo-default-randomized-s0", "ppo-default-randomized-s1"]
    assert list(a["evaluations"]) == ["ppo-default-randomized-s0--randomized",
                                      "ppo-default-randomized-s1--randomized",
                                      "pid--randomized"]
    assert a == b
    longer = resolve(parse_suite(_with("training.timesteps", 8192)))
    t = "ppo-default-randomized-s0"
    assert longer["trials"][t]["hash"] != a["trials"][t]["hash"]
    # the evaluation of a retrained model means something else too; the controller's not
    assert longer["evaluations"][f"{t}--randomized"]["hash"] != a["evaluations"][
        f"{t}--randomized"]["hash"]
    assert longer["evaluations"]["pid--randomized"] == a["evaluations"]["pid--randomized"]
    # the resolved hyperparameters are part of a trial's meaning
    assert a["trials"][t]["hyperparams"]["n_envs"] == 4


def test_variants_apply_to_their_algorithms():
    raw = _with("training.variants", {"default": {}, "wide": {
        "algorithms": ["ppo"], "set": ["policy_kwargs.net_arch=[128, 128]"]}})
    raw["training"]["algorithms"] = ["ppo", "sac"]
    trials = resolve(parse_suite(raw))["trials"]
    assert sorted({(t["algo"], t["variant"]) for t in trials.values()}) == [
        ("ppo", "default"), ("ppo", "wide"), ("sac", "default")]


@pytest.mark.parametrize("path, value, words", [
    ("name", "", "name=''"),
    ("test.scenarios", ["nope"], "test.scenarios='nope': allowed:"),
    ("test.episodes", 0, "test.episodes=0: expected an integer in [1, 100000]"),
    ("test.seed", 5, "test.seed=5: expected an integer in [100000, inf)"),
    ("test.seed", 999_998, "overlap the training-time held-out seeds"),
    ("test.gust", "hurricane", "test.gust='hurricane': allowed:"),
    ("test.seed", KeyError, "test: missing key 'seed'"),
    ("controllers", ["ppo"], "controllers='ppo': a learned policy is trained by the grid"),
    ("controllers", ["nope"], "controllers='nope': allowed:"),
    ("retries", -1, "retries=-1"),
    ("bogus", 1, "suite: unknown key 'bogus'"),
    ("training.algorithms", ["a2c"], "training.algorithms='a2c': allowed:"),
    ("training.seeds", [0, 0], "training.seeds=[0, 0]: expected a non-empty list of distinct"),
    ("training.timesteps", 0, "training.timesteps=0"),
    ("training.set", {"ppo": ["bogus_key=1"]}, "hyperparameter 'bogus_key' is not a ppo"),
    ("training.set", {"sac": ["n_envs=2"]}, "training.set: unknown key 'sac'"),
    ("training.variants", {"a b": {}}, "training.variants='a b'"),
    # accepted before and failing at run time, or silently meaning something else:
    ("test.gust", "wind-5ms", "gust wind-5ms needs scenario fields wind_gust_speed"),
    ("test.gust", ["standard"], "test.gust=['standard']: allowed:"),
    ("training.set", {"ppo": ["policy_kwargs=dict(junk=1)"]},
     "MlpPolicy refuses it (TypeError: ActorCriticPolicy.__init__() got an unexpected"),
    ("training.set", {"ppo": ["policy_kwargs=dict(net_arch=[-3])"]},
     "layer widths must be whole numbers >= 1, got -3"),
    ("controllers", ["os:system"], "controllers: policy plug-in 'os:system': "
     "os:system(model) raised TypeError"),
    ("training.variants", [], "training.variants=[]: expected a non-empty mapping"),
    ("training.variants", {}, "training.variants={}: expected a non-empty mapping"),
    ("training.seeds", list(range(20_000)),
     "the grid means up to 20000 trials and 20001 evaluations; at most 10000 trials"),
])
def test_bad_fields_are_refused_with_one_line(path, value, words):
    with pytest.raises(SuiteError) as info:
        parse_suite(_with(path, value))
    assert words in str(info.value)
    assert "\n" not in str(info.value)


def test_unreadable_files(tmp_path):
    with pytest.raises(SuiteError, match="No such file"):
        load_suite(tmp_path / "missing.yml")
    bad = tmp_path / "bad.yml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(SuiteError, match=r"not valid YAML \(line"):
        load_suite(bad)
    repeated = tmp_path / "repeated.yml"  # plain YAML would take the last value silently
    repeated.write_text((SUITES / "smoke.yml").read_text() + "retries: 5\n")
    with pytest.raises(SuiteError, match=r"repeated key 'retries' \(line \d+\)"):
        load_suite(repeated)


def test_budgets_per_algorithm_and_scenario_overrides_per_variant():
    raw = _with("training.timesteps", {"ppo": 8192, "sac": 2048})
    raw["training"]["algorithms"] = ["ppo", "sac"]
    raw["training"]["variants"] = {"default": {}, "pulses": {
        "algorithms": ["ppo"], "scenario": {"gust_pulse_amplitude": [0, 40],
                                            "gust_pulse_direction": {"unit_vector": 0.5}}}}
    trials = resolve(parse_suite(raw))["trials"]
    assert {t["algo"]: t["timesteps"] for t in trials.values()} == {"ppo": 8192, "sac": 2048}
    pulses = trials["ppo-pulses-randomized-s0"]
    assert pulses["scenario_set"]["gust_pulse_amplitude"] == [0, 40]
    assert trials["ppo-default-randomized-s0"]["scenario_set"] == {}
    assert pulses["hash"] != trials["ppo-default-randomized-s0"]["hash"]
    for value, words in (({"gust_pulse_amplitude": [40, 0]}, "gust_pulse_amplitude=(40, 0)"),
                         ({"bogus": 1}, "unexpected keyword argument 'bogus'")):
        raw["training"]["variants"]["pulses"]["scenario"] = value
        with pytest.raises(SuiteError, match=r"training\.variants\.pulses\.scenario") as info:
            parse_suite(raw)
        assert words in str(info.value) and "\n" not in str(info.value)
    raw["training"]["variants"]["pulses"]["scenario"] = {}
    raw["training"]["timesteps"] = {"ppo": 8192}
    with pytest.raises(SuiteError, match=r"training\.timesteps: missing key 'sac'"):
        parse_suite(raw)


def test_status_reads_the_folder_alone(tmp_path):
    import json
    import os
    import subprocess
    import sys

    from sweeps.status import sweep_status

    resolved = resolve(parse_suite(BASE))
    (tmp_path / "suite.resolved.json").write_text(json.dumps(resolved))
    t0, t1 = list(resolved["trials"])
    e_pid = "pid--randomized"
    trials, evals = tmp_path / "trials", tmp_path / "evaluations"
    (trials / t0).mkdir(parents=True)
    (trials / t0 / "final" / "step-1").mkdir(parents=True)  # its final model
    (trials / t0 / "final" / "step-1" / "manifest.json").write_text("{}")
    (trials / t0 / "trial.json").write_text(json.dumps(
        {"hash": resolved["trials"][t0]["hash"], "final_model": "final/step-1"}))
    (trials / t1).mkdir()  # started, not finished
    (evals / f".{e_pid}.partial-x").mkdir(parents=True)  # an evaluation being written
    (tmp_path / "failures").mkdir()
    (tmp_path / "failures" / f"{t1}--randomized.txt").write_text("its trial failed\n")
    states = sweep_status(tmp_path)
    assert states["trials"] == {t0: "done", t1: "interrupted"}
    assert states["evaluations"][e_pid] == "interrupted"
    assert states["evaluations"][f"{t1}--randomized"] == "failed"
    assert states["reasons"][f"{t1}--randomized"] == "its trial failed"
    assert states["evaluations"][f"{t0}--randomized"] == "pending"
    (tmp_path / ".lock").write_text(f"{os.getpid()}\n")  # a pid alone holds nothing
    assert sweep_status(tmp_path)["evaluations"][e_pid] == "interrupted"
    lock = FolderLock(tmp_path).acquire()  # a live run holds the folder
    states = sweep_status(tmp_path)  # t1 has no worker: waiting for a CPU, not running
    assert states["trials"][t1] == "interrupted" and states["evaluations"][e_pid] == "running"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    worker = trials / f".{t1}.worker"
    worker.write_text(f"{os.uname().nodename} {dead.pid}\n")
    assert sweep_status(tmp_path)["trials"][t1] == "interrupted"  # its worker is gone
    worker.write_text(f"{os.uname().nodename} {os.getpid()}\n")
    assert sweep_status(tmp_path)["trials"][t1] == "running"
    worker.write_text(f"another-host {dead.pid}\n")  # elsewhere: the live lock decides
    assert sweep_status(tmp_path)["trials"][t1] == "running"
    (trials / t0 / "trial.json").write_text(json.dumps({"hash": "another"}))
    assert sweep_status(tmp_path)["trials"][t0] == "stale"
    lock.release()


def test_status_lists_what_needs_attention_and_counts_the_pending(tmp_path, capsys):
    import json

    import sweep

    resolved = resolve(parse_suite(BASE))
    (tmp_path / "suite.resolved.json").write_text(json.dumps(resolved))
    t0, t1 = list(resolved["trials"])
    (tmp_path / "trials" / t0).mkdir(parents=True)  # started, not finished, no run: interrupted
    assert sweep.main(["status", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "trials: 2 (1 interrupted, 1 pending)"
    assert f"  interrupted {t0}" in lines and not any(t1 in line for line in lines)
    assert lines[-2].startswith(f"evaluations: {len(resolved['evaluations'])} (")
    assert lines[-1] == ("time left: unknown until a task of each kind has finished "
                         "(evaluations of controllers, evaluations of models, ppo)")
    assert sweep.main(["status", str(tmp_path), "--all"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert f"  pending     {t1}" in lines
    assert sum(line.startswith("  pending") for line in lines) == 1 + len(
        resolved["evaluations"])


def test_a_trial_records_the_train_py_command_that_makes_it(tmp_path):
    """command.txt of a sweep trial is a real train.py command: parsed by train.py's own
    parser it gives the trial's settings."""
    import train
    from agents.options import command_line
    from sweeps.jobs import trial_args

    raw = _with("training.variants", {"pulses": {"scenario": {
        "gust_pulse_amplitude": [0, 40], "gust_pulse_direction": {"unit_vector": 0.5}}}})
    trial = resolve(parse_suite(raw))["trials"]["ppo-pulses-randomized-s1"]
    argv = command_line(trial_args(trial, tmp_path / "t"))
    assert argv[0] == "train.py"
    a = train.build_parser().parse_args(argv[1:])
    assert (a.algo, a.seed, a.scenario, a.total_timesteps) == ("ppo", 1, "randomized", 4096)
    assert a.set == ["n_envs=4"] and a.run_dir == str(tmp_path / "t")
    assert a.scenario_set == ["gust_pulse_amplitude=[0, 40]",
                              'gust_pulse_direction={"unit_vector": 0.5}']


def test_a_mixture_trains_in_a_suite_and_warms_its_scenarios_kernels(monkeypatch):
    """A training scenario may be a mixture; the runner's warm-up builds its scenarios."""
    from sweeps.runner import warm_kernels

    raw = _with("training.scenarios", ["both-models"])
    raw["training"]["set"] = {"ppo": ["frame_stack=3"]}
    (trial,) = {t.id: t for t in parse_suite(raw).trials if t.seed == 0}.values()
    assert trial.scenario == "both-models" and trial.hyperparams["frame_stack"] == 3
    built: list[str] = []
    import gymnasium as gym

    real = gym.make_vec
    monkeypatch.setattr(gym, "make_vec", lambda *a, **k: built.append(k["scenario"])
                        or real(*a, **k))
    warm_kernels({"both-models"})
    assert sorted(set(built)) == ["physical", "randomized"]


def test_a_variant_trains_on_its_own_scenarios_with_its_own_budget():
    raw = _with("training.variants", {
        "default": {},
        "generalist": {"scenarios": ["all-scenarios"], "timesteps": 9000,
                       "set": ["frame_stack=4"]}})
    trials = {t.id: t for t in parse_suite(raw).trials}
    assert sorted(trials) == ["ppo-default-randomized-s0", "ppo-default-randomized-s1",
                              "ppo-generalist-all-scenarios-s0",
                              "ppo-generalist-all-scenarios-s1"]
    g, d = trials["ppo-generalist-all-scenarios-s0"], trials["ppo-default-randomized-s0"]
    assert (g.timesteps, g.scenario, g.hyperparams["frame_stack"]) == (9000, "all-scenarios", 4)
    assert d.timesteps == 4096 and "frame_stack" not in d.hyperparams
    # the default variant's trials mean what they meant before (a resumed sweep keeps them)
    assert d.hash == {t.id: t for t in parse_suite(BASE).trials}[d.id].hash
    bad = copy.deepcopy(raw)
    bad["training"]["variants"]["generalist"]["scenarios"] = ["nowhere"]
    with pytest.raises(SuiteError, match=r"training\.variants\.generalist\.scenarios"):
        parse_suite(bad)
    bad["training"]["variants"]["generalist"] = {"timesteps": 0}
    with pytest.raises(SuiteError, match=r"training\.variants\.generalist\.timesteps"):
        parse_suite(bad)


def test_a_variant_trains_from_its_own_hyperparameter_file(tmp_path):
    """A study's result enters a sweep without overwriting the shipped file: the variant
    names the file (relative to the suite file), the trial trains from it (train.py
    --hyperparams), and the hash stands on the file's content, not its path."""
    import yaml

    from agents.config import load_hyperparams
    from agents.options import command_line
    from hauq_env import ENV_ID
    from sweeps.jobs import trial_args

    shipped = load_hyperparams("ppo", ENV_ID)
    (tmp_path / "files").mkdir()
    for name, lr in (("a.yml", 1e-4), ("same.yml", shipped["learning_rate"])):
        (tmp_path / "files" / name).write_text(yaml.safe_dump(
            {ENV_ID: {**shipped, "learning_rate": lr}}))
    suite = tmp_path / "suite.yml"

    def trials(file) -> dict:
        variant = {"hyperparams": {"ppo": file}} if file is not None else {}
        suite.write_text(yaml.safe_dump(_with("training.variants", {"v": variant})))
        return resolve(load_suite(suite))["trials"]

    studied = trials("files/a.yml")["ppo-v-randomized-s0"]
    assert studied["hyperparams"]["learning_rate"] == 1e-4
    assert studied["hyperparams_file"] == str(tmp_path / "files" / "a.yml")
    argv = command_line(trial_args(studied, tmp_path / "t"))
    assert argv[argv.index("--hyperparams") + 1] == str(tmp_path / "files" / "a.yml")
    # the same content as the shipped file: the same trial, whatever the path
    assert trials("files/same.yml")["ppo-v-randomized-s0"]["hash"] == \
        trials(None)["ppo-v-randomized-s0"]["hash"] != studied["hash"]
    for value, words in (("files/none.yml", "no such file"), ("", "expected the path"),
                         (3, "expected the path")):
        with pytest.raises(SuiteError, match=words):
            trials(value)
    with pytest.raises(SuiteError, match="unknown key 'sac'"):
        parse_suite(_with("training.variants", {"v": {"hyperparams": {"sac": "x.yml"}}}))
