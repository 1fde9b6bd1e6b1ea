"""Suite files: the training grid, the test suite and the reference controllers of a
benchmark sweep (``sweep.py``), read and checked before any work starts.

A suite (YAML) looks like ``suites/smoke.yml``::

    name: smoke
    training:
      algorithms: [ppo]             # agents.algorithms.ALGORITHMS
      seeds: [0, 1]                 # training seeds
      scenarios: [randomized]       # registered scenarios
      timesteps: 4096               # budget per trial, or per algorithm: {ppo: 2000000, ...}
      eval_freq: 2048               # held-out evaluations while training [timesteps]
      eval_episodes: 4
      checkpoint_freq: 2048
      set: {ppo: [n_envs=4, n_steps=256]}   # train.py --set, per algorithm
      variants:                     # named hyperparameter variants (default: one, "default")
        default: {}
        wide: {algorithms: [ppo], set: ["policy_kwargs.net_arch=[128, 128]"]}
        pulses:                     # scenario overrides drawn into training (plain data:
          algorithms: [ppo]         # [low, high] uniform, {unit_vector: max elevation})
          scenario: {gust_pulse_amplitude: [0, 30], gust_pulse_start: [0.5, 4.0],
                     gust_pulse_direction: {unit_vector: 0.5}}
        generalist:                 # a variant may train on its own scenarios (a mixture
          algorithms: [ppo]         # among them) with its own budget
          scenarios: [all-scenarios]
          timesteps: 8000000
          set: [frame_stack=4]
        studied:                    # a variant may train from its own hyperparameter file
          algorithms: [crossq_jax]  # (per algorithm, relative to the suite file), e.g. a
          hyperparams: {crossq_jax: ../benchmarks/studies/crossq_jax/best.yml}  # study's best
    test:
      scenarios: [randomized]
      episodes: 4
      seed: 2000000                 # test episode i of a scenario uses seed + i
      gust: standard                # evaluate.py --gust
    controllers: [pid]              # any registered non-learned policy (plug-ins too)
    retries: 2                      # attempts after a worker dies, per task

:func:`load_suite` checks every field (one-line ``SuiteError`` naming the field, its value
and what is allowed; a repeated key too, a gust the test scenarios lack, hyperparameters
whose policy network does not build, a plug-in controller that cannot be built, and a grid
above :data:`MAX_TRIALS` trials or :data:`MAX_EVALUATIONS` evaluations) and
:func:`resolve` expands it into :class:`Trial` and :class:`Evaluation` specs, each with a
stable id and a hash of everything that gives its result a meaning (for trials: the
resolved hyperparameters too).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from agents.algorithms import ALGORITHMS
from agents.config import (
    UniqueKeyLoader,
    apply_overrides,
    check_hyperparams,
    load_hyperparams,
    yaml_problem,
)
from hauq_env import ENV_ID
from hauq_env.evaluation.seeds import EVAL_SEED_END, EVAL_SEED_OFFSET, MAX_EPISODES, TEST_SEED_MIN
from hauq_env.provenance import config_hash
from hauq_env.scenarios import (
    SCENARIO_MIXES,
    make_scenario,
    make_scenarios,
    overrides_from_data,
)

__all__ = ["SuiteError", "Suite", "Trial", "Evaluation", "load_suite", "parse_suite",
           "resolve", "config_hash", "TEST_SEED_MIN", "MAX_TRIALS", "MAX_EVALUATIONS"]

#: The largest grid a suite may mean (the standard sweep: 45 trials, 500 evaluations).
MAX_TRIALS = 10_000
MAX_EVALUATIONS = 100_000


class SuiteError(ValueError):
    """A suite file that cannot be run (the message is one line)."""


@dataclass(frozen=True)
class Trial:
    """One training run of the grid.

    Attributes:
        id: ``<algo>-<variant>-<scenario>-s<seed>`` (a folder name).
        algo, variant, scenario, seed: the grid cell.
        timesteps: training budget.
        eval_freq, eval_episodes, checkpoint_freq: train.py's settings.
        overrides: ``--set`` overrides (suite-wide for the algorithm, then the variant's).
        hyperparams_file: the variant's own hyperparameter file (``train.py
            --hyperparams``), or ``None`` for the shipped one; its content is in
            ``hyperparams``, so the path is not part of the hash.
        scenario_set: the variant's scenario field overrides (plain data,
            ``train.py --scenario-set``), e.g. random force pulses in training.
        hyperparams: the resolved hyperparameters (file + overrides), for the hash.
    """

    id: str
    algo: str
    variant: str
    scenario: str
    seed: int
    timesteps: int
    eval_freq: int
    eval_episodes: int
    checkpoint_freq: int
    overrides: tuple[str, ...]
    scenario_set: dict[str, Any]
    hyperparams: dict[str, Any] = field(compare=False)
    hyperparams_file: str | None = None

    @property
    def hash(self) -> str:
        spec = asdict(self)
        del spec["hyperparams_file"]  # what it holds is in spec["hyperparams"]
        return config_hash(spec)


@dataclass(frozen=True)
class Evaluation:
    """One policy flown on one test scenario.

    Attributes:
        id: ``<policy>--<scenario>`` (``policy`` a trial id or a controller name).
        policy: the trial id or controller name. trial: the trial (learned) or ``None``.
        algo: the policy registry name (the algorithm, or the controller).
        scenario, episodes, seed, gust: the test protocol.
        trial_hash: the trained trial's hash ("" for controllers).
    """

    id: str
    policy: str
    trial: str | None
    algo: str
    scenario: str
    episodes: int
    seed: int
    gust: str
    trial_hash: str = ""

    @property
    def hash(self) -> str:
        return config_hash(asdict(self))


@dataclass(frozen=True)
class Suite:
    """A checked suite file (see the module docstring)."""

    name: str
    trials: tuple[Trial, ...]
    evaluations: tuple[Evaluation, ...]
    controllers: tuple[str, ...]
    test_scenarios: tuple[str, ...]
    retries: int
    source: dict[str, Any]


def _fail(where: str, value: Any, allowed: str) -> SuiteError:
    return SuiteError(f"{where}={value!r}: {allowed}")


def _mapping(raw: Any, where: str, keys: set[str], required: set[str] = frozenset()
             ) -> dict[str, Any]:
    if not isinstance(raw, dict):
        raise _fail(where, raw, "expected a mapping")
    unknown = sorted(set(raw) - keys)
    if unknown:
        raise SuiteError(f"{where}: unknown key {unknown[0]!r}; allowed: "
                         f"{', '.join(sorted(keys))}")
    missing = sorted(required - set(raw))
    if missing:
        raise SuiteError(f"{where}: missing key {missing[0]!r}")
    return raw


def _names(raw: Any, where: str, allowed: list[str] | None) -> tuple[str, ...]:
    if not isinstance(raw, list) or not raw or not all(isinstance(v, str) for v in raw):
        raise _fail(where, raw, "expected a non-empty list of names")
    if len(set(raw)) != len(raw):
        raise _fail(where, raw, "names must not repeat")
    for v in raw:
        if allowed is not None and v not in allowed:
            raise _fail(where, v, f"allowed: {', '.join(allowed)}")
    return tuple(raw)


def _int(raw: Any, where: str, low: int, high: int | None = None) -> int:
    if isinstance(raw, bool) or not isinstance(raw, int) or raw < low or (
            high is not None and raw > high):
        bound = f"[{low}, {high}]" if high is not None else f"[{low}, inf)"
        raise _fail(where, raw, f"expected an integer in {bound}")
    return raw


def _overrides(raw: Any, where: str) -> tuple[str, ...]:
    if raw is None:
        return ()
    if not isinstance(raw, list) or not all(isinstance(v, str) and "=" in v for v in raw):
        raise _fail(where, raw, "expected a list of key=value hyperparameter overrides")
    return tuple(raw)


def load_suite(path: Path | str) -> Suite:
    """Read and check a suite file.

    Raises:
        SuiteError: the file is missing, not YAML, or a field is not allowed.
    """
    path = Path(path)
    try:
        raw = yaml.load(path.read_text(encoding="utf-8"), Loader=UniqueKeyLoader)
    except OSError as exc:
        raise SuiteError(f"suite file {str(path)!r}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise SuiteError(f"suite file {str(path)!r}: not a text file (UTF-8 YAML expected)"
                         ) from None
    except yaml.YAMLError as exc:
        raise SuiteError(f"suite file {str(path)!r}: {yaml_problem(exc)}") from None
    return parse_suite(raw, path.parent)


def parse_suite(raw: Any, base: Path | str = ".") -> Suite:
    """Check a suite's parsed YAML and resolve it (:func:`load_suite` without the file;
    ``base``: the folder the suite's relative paths start from)."""
    from hauq_env.evaluation.disturbances import GUST_PROTOCOLS, gust_refusal
    from hauq_env.scenarios import SCENARIOS

    top = _mapping(raw, "suite", {"name", "training", "test", "controllers", "retries"},
                   {"name", "test"})
    name = top["name"]
    if not isinstance(name, str) or not name or "/" in name:
        raise _fail("name", name, "expected a non-empty name without '/'")
    scenarios = sorted(SCENARIOS)
    test = _mapping(top["test"], "test", {"scenarios", "episodes", "seed", "gust"},
                    {"scenarios", "episodes", "seed"})
    test_scenarios = _names(test["scenarios"], "test.scenarios", scenarios)
    episodes = _int(test["episodes"], "test.episodes", 1, MAX_EPISODES)
    seed = _int(test["seed"], "test.seed", TEST_SEED_MIN)
    gust = test.get("gust", "standard")
    gusts = sorted(k for k in GUST_PROTOCOLS)
    if not isinstance(gust, str) or gust not in GUST_PROTOCOLS:
        raise _fail("test.gust", gust, f"allowed: {', '.join(gusts)}")
    for scenario in test_scenarios:
        refusal = gust_refusal(gust, scenario, make_scenario(scenario).field_names())
        if refusal:
            raise _fail("test.gust", gust, refusal)
    if seed < EVAL_SEED_OFFSET < seed + episodes or EVAL_SEED_OFFSET <= seed < EVAL_SEED_END:
        raise _fail("test.seed", seed, f"test seeds [{seed}, {seed + episodes}) overlap the "
                    f"training-time held-out seeds from {EVAL_SEED_OFFSET}; choose a seed "
                    f"in [{TEST_SEED_MIN}, {EVAL_SEED_OFFSET - episodes}] or >= "
                    f"{EVAL_SEED_END}")
    controllers = (_controllers(top["controllers"], test_scenarios[0], seed)
                   if top.get("controllers") is not None else ())
    retries = _int(top.get("retries", 2), "retries", 0, 10)
    trials = (_trials(top["training"], scenarios, len(controllers), len(test_scenarios),
                      Path(base))
              if top.get("training") is not None else ())
    if not trials and not controllers:
        raise SuiteError("suite: nothing to run (no training grid and no controllers)")
    evaluations = [Evaluation(f"{t.id}--{s}", t.id, t.id, t.algo, s, episodes, seed, gust,
                              t.hash) for t in trials for s in test_scenarios]
    evaluations += [Evaluation(f"{c}--{s}", c, None, c, s, episodes, seed, gust)
                    for c in controllers for s in test_scenarios]
    return Suite(name, tuple(trials), tuple(evaluations), controllers, test_scenarios,
                 retries, raw)


def _controllers(raw: Any, scenario: str, seed: int) -> tuple[str, ...]:
    """Registered non-learned policies or plug-ins ``package.module:factory`` (each
    plug-in built once, on ``scenario``, so one that cannot be is refused now)."""
    import gymnasium as gym

    from baselines import NominalModel
    from baselines.registry import POLICIES, policy_spec
    from hauq_env import ENV_ID as TAKEOFF

    names = _names(raw, "controllers", None)
    allowed = ", ".join(k for k, s in POLICIES.items() if not s.learned)
    for name in names:
        try:
            spec = policy_spec(name)
        except ValueError:
            raise _fail("controllers", name, f"allowed: {allowed}, or a plug-in "
                        "'package.module:factory'") from None
        if spec.learned:
            raise _fail("controllers", name, "a learned policy is trained by the grid "
                        f"(training.algorithms); controllers: {allowed}")
        if name not in POLICIES:
            env = gym.make(TAKEOFF, scenario=scenario)
            try:
                spec(NominalModel.from_env(env), seed=seed)
            except ValueError as exc:
                raise SuiteError(f"controllers: {exc}".splitlines()[0]) from None
            finally:
                env.close()
    return names


def _trials(raw: Any, scenarios: list[str], n_controllers: int, n_test: int,
            base: Path = Path(".")) -> tuple[Trial, ...]:
    keys = {"algorithms", "seeds", "scenarios", "timesteps", "eval_freq", "eval_episodes",
            "checkpoint_freq", "set", "variants"}
    tr = _mapping(raw, "training", keys, {"algorithms", "seeds", "scenarios", "timesteps"})
    algos = _names(tr["algorithms"], "training.algorithms", sorted(ALGORITHMS))
    seeds = tr["seeds"]
    if not isinstance(seeds, list) or not seeds or len(set(map(str, seeds))) != len(seeds):
        raise _fail("training.seeds", seeds, "expected a non-empty list of distinct integers")
    seeds = [_int(s, "training.seeds", 0, TEST_SEED_MIN // 2) for s in seeds]
    # a training scenario may be a mixture (hauq_env.scenarios.mixtures)
    train_scenarios = _names(tr["scenarios"], "training.scenarios",
                             scenarios + sorted(SCENARIO_MIXES))
    raw_steps = tr["timesteps"]
    if isinstance(raw_steps, dict):  # a budget per algorithm
        _mapping(raw_steps, "training.timesteps", set(algos), set(algos))
        budgets = {a: _int(raw_steps[a], f"training.timesteps.{a}", 1) for a in algos}
    else:
        budgets = dict.fromkeys(algos, _int(raw_steps, "training.timesteps", 1))
    eval_freq = _int(tr.get("eval_freq", max(1, min(budgets.values()) // 10)),
                     "training.eval_freq", 1)
    eval_episodes = _int(tr.get("eval_episodes", 20), "training.eval_episodes", 1,
                         MAX_EPISODES)
    checkpoint_freq = _int(tr.get("checkpoint_freq", eval_freq), "training.checkpoint_freq",
                           1)
    per_algo = tr.get("set") or {}
    _mapping(per_algo, "training.set", set(algos))
    variants = tr.get("variants", {"default": {}})
    if not isinstance(variants, dict) or not variants:
        raise _fail("training.variants", variants, "expected a non-empty mapping of variant "
                    "names (omit it for the default variant)")
    n_trials = len(algos) * len(variants) * len(train_scenarios) * len(seeds)
    n_evaluations = (n_trials + n_controllers) * n_test
    if n_trials > MAX_TRIALS or n_evaluations > MAX_EVALUATIONS:
        raise SuiteError(f"training: the grid means up to {n_trials} trials and "
                         f"{n_evaluations} evaluations; at most {MAX_TRIALS} trials and "
                         f"{MAX_EVALUATIONS} evaluations a suite (split it)")
    out = []
    for vname, vraw in variants.items():
        where = f"training.variants.{vname}"
        if not isinstance(vname, str) or not vname.replace("_", "").isalnum():
            raise _fail("training.variants", vname, "variant names are letters, digits, _")
        v = _mapping(vraw or {}, where, {"algorithms", "set", "scenario", "scenarios",
                                         "timesteps", "hyperparams"})
        v_algos = _names(v["algorithms"], f"{where}.algorithms", list(algos)) \
            if "algorithms" in v else algos
        files = _hyperparams_files(v.get("hyperparams"), f"{where}.hyperparams", v_algos,
                                   base)
        v_set = _overrides(v.get("set"), f"{where}.set")
        scenario_set = v.get("scenario") or {}
        v_scenarios = (_names(v["scenarios"], f"{where}.scenarios",
                              scenarios + sorted(SCENARIO_MIXES))
                       if "scenarios" in v else train_scenarios)
        v_budgets = dict(budgets)
        if "timesteps" in v:
            if isinstance(v["timesteps"], dict):
                _mapping(v["timesteps"], f"{where}.timesteps", set(v_algos), set(v_algos))
                v_budgets.update({a: _int(v["timesteps"][a], f"{where}.timesteps.{a}", 1)
                                  for a in v_algos})
            else:
                v_budgets.update(dict.fromkeys(
                    v_algos, _int(v["timesteps"], f"{where}.timesteps", 1)))
        for scenario in v_scenarios:
            try:
                make_scenarios(scenario, **overrides_from_data(scenario_set))
            except (TypeError, ValueError) as exc:
                raise SuiteError(f"{where}.scenario (on {scenario}): {exc}".splitlines()[0]
                                 ) from None
        for algo in v_algos:
            overrides = _overrides(per_algo.get(algo), f"training.set.{algo}") + v_set
            try:
                params = apply_overrides(load_hyperparams(algo, ENV_ID, files.get(algo)),
                                         list(overrides))
                check_hyperparams(algo, params)
            except ValueError as exc:
                raise SuiteError(f"{where} ({algo}): {exc}") from None
            for scenario in v_scenarios:
                for seed in seeds:
                    out.append(Trial(f"{algo}-{vname}-{scenario}-s{seed}", algo, vname,
                                     scenario, seed, v_budgets[algo], eval_freq,
                                     eval_episodes, checkpoint_freq, overrides,
                                     dict(scenario_set), params,
                                     None if algo not in files else str(files[algo])))
        n_evaluations = (len(out) + n_controllers) * n_test  # variants' own scenarios
        if len(out) > MAX_TRIALS or n_evaluations > MAX_EVALUATIONS:
            raise SuiteError(f"training: the grid means {len(out)} trials or more and "
                             f"{n_evaluations} evaluations; at most {MAX_TRIALS} trials and "
                             f"{MAX_EVALUATIONS} evaluations a suite (split it)")
    return tuple(out)


def _hyperparams_files(raw: Any, where: str, algos: tuple[str, ...], base: Path
                       ) -> dict[str, Path]:
    """A variant's own hyperparameter files: algorithm -> the file (absolute), each an
    existing file."""
    if raw is None:
        return {}
    _mapping(raw, where, set(algos))
    out = {}
    for algo, value in raw.items():
        if not isinstance(value, str) or not value.strip():
            raise _fail(f"{where}.{algo}", value, "expected the path of a hyperparameter "
                        "file (relative to the suite file)")
        path = (base / value).resolve()
        if not path.is_file():
            raise _fail(f"{where}.{algo}", value, f"no such file ({path})")
        out[algo] = path
    return out


def resolve(suite: Suite) -> dict[str, Any]:
    """The suite as written to ``suite.resolved.json``: every trial and evaluation with
    its hash."""
    return {
        "name": suite.name,
        "trials": {t.id: {**asdict(t), "hash": t.hash} for t in suite.trials},
        "evaluations": {e.id: {**asdict(e), "hash": e.hash} for e in suite.evaluations},
    }
