"""Hyperparameters: rl-baselines3-zoo YAML files keyed by env id, loaded with
``yaml.safe_load``, with ``key=value`` overrides and no ``eval`` of strings.

Zoo keys (``n_envs``, ``n_timesteps``, ``normalize``, ``policy``) are taken out;
everything else is passed to the stable-baselines3 algorithm. ``policy_kwargs``
and ``normalize`` may be written as the zoo writes them, a string such as
``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``, which is parsed by
:mod:`agents.zoo_syntax` (literals and ``torch.nn`` activations only, never
``eval``), or as a plain YAML mapping.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from agents.algorithms import ALGORITHM_NAMES
from agents.backends import TORCH, Backend
from agents.options import OptionError
from agents.zoo_syntax import parse_kwargs

__all__ = ["ALGOS", "HYPERPARAMS_DIR", "load_hyperparams", "apply_overrides",
           "split_hyperparams", "check_hyperparams", "check_policy", "HYPERPARAM_RANGES",
           "UniqueKeyLoader", "yaml_problem"]


def yaml_problem(exc: yaml.YAMLError) -> str:
    """A YAML error in one line: a repeated key as such, anything else as invalid YAML,
    with the line where the parser stopped."""
    line = getattr(getattr(exc, "problem_mark", None), "line", None)
    at = f" (line {line + 1})" if line is not None else ""
    problem = getattr(exc, "problem", None) or ""
    return f"{problem}{at}" if "repeated key" in problem else f"not valid YAML{at}"


class UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a mapping with a repeated key (plain YAML takes
    the last silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"repeated key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)

HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams"
#: The algorithms with a hyperparameter file (:data:`agents.algorithms.ALGORITHM_NAMES`).
ALGOS = ALGORITHM_NAMES
ZOO_KEYS = ("n_envs", "n_timesteps", "normalize", "policy")
#: Zoo keys that may be left out, with their value when they are: ``frame_stack`` is the
#: zoo's observation history (the env's ``history`` option, :mod:`hauq_env.envs.history`).
ZOO_OPTIONAL: dict[str, Any] = {"frame_stack": 1}
#: Hyperparameters that may be a zoo keyword-argument string.
KWARGS_STRINGS = ("policy_kwargs", "normalize")


def load_hyperparams(algo: str, env_id: str, path: Path | None = None) -> dict[str, Any]:
    """The hyperparameters of ``algo`` for ``env_id`` (a deep copy, plain YAML types).

    Raises:
        ValueError: unknown algorithm, a missing or malformed file, or no entry for
            the env id.
    """
    if algo not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; valid: {', '.join(ALGOS)}")
    file = Path(path) if path is not None else HYPERPARAMS_DIR / f"{algo}.yml"
    if not file.is_file():
        raise ValueError(f"hyperparameter file {file} does not exist")
    try:
        data = yaml.load(file.read_text(), Loader=UniqueKeyLoader)  # a SafeLoader
    except yaml.YAMLError as exc:
        raise ValueError(f"hyperparameter file {file}: {yaml_problem(exc)}") from None
    if not isinstance(data, dict) or env_id not in data:
        keys = ", ".join(map(str, data)) if isinstance(data, dict) else "none"
        raise ValueError(f"{file} has no entry for {env_id!r} (entries: {keys})")
    return copy.deepcopy(data[env_id])


def apply_overrides(params: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply ``key=value`` (``a.b=value`` for nested keys) overrides; values are YAML.

    Raises:
        ValueError: an override without ``=``, or a value that is not valid YAML.
    """
    out = copy.deepcopy(params)
    for item in overrides:
        if "=" not in item:
            raise OptionError("set", "must look like key=value (e.g. learning_rate=1e-4)",
                              value=repr(item))
        key, raw = item.split("=", 1)
        try:
            value = yaml.safe_load(raw)
        except yaml.YAMLError as exc:
            raise OptionError("set", f"value is not valid YAML ({exc})",
                              value=repr(item)) from None
        if isinstance(value, str):  # YAML 1.1 reads "1e-4" as a string
            try:
                value = float(value)
            except ValueError:
                pass
        node = out
        parts = key.strip().split(".")
        for part in parts[:-1]:
            if isinstance(node.get(part), str) and part in KWARGS_STRINGS:
                node[part] = parse_kwargs(node[part], part)  # zoo string -> mapping
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise OptionError("set", f"{part!r} is not a mapping", value=repr(item))
        node[parts[-1]] = value
    return out


def split_hyperparams(params: dict[str, Any], backend: Backend = TORCH
                      ) -> tuple[dict[str, Any], dict[str, Any]]:
    """(zoo settings, algorithm kwargs with ``policy_kwargs`` resolved to objects).

    Args:
        params: the hyperparameters (:func:`load_hyperparams`).
        backend: the learning backend whose activation function ``activation_fn`` names
            (:meth:`agents.backends.Backend.activation`: a ``torch.nn`` class, or a
            ``flax.linen`` function).

    Raises:
        ValueError: for a missing zoo key, a zoo string outside the accepted forms, or
            an unknown activation name.
    """
    missing = [k for k in ZOO_KEYS if k not in params]
    if missing:
        raise ValueError(f"hyperparameters miss {', '.join(missing)}")
    params = {k: parse_kwargs(v, k) if k in KWARGS_STRINGS and isinstance(v, str) else v
              for k, v in params.items()}
    zoo = {k: params[k] for k in ZOO_KEYS}
    zoo.update({k: params.get(k, v) for k, v in ZOO_OPTIONAL.items()})
    kwargs = {k: v for k, v in params.items() if k not in ZOO_KEYS and k not in ZOO_OPTIONAL}
    pk = kwargs.get("policy_kwargs") or {}
    if not isinstance(pk, dict):
        raise ValueError(f"policy_kwargs={pk!r} must be a mapping or a zoo dict(...) string")
    pk = dict(pk)
    if "activation_fn" in pk:
        pk["activation_fn"] = backend.activation(pk["activation_fn"])
    if pk:
        kwargs["policy_kwargs"] = pk
    norm = zoo["normalize"]
    if isinstance(norm, bool):
        zoo["normalize"] = {"norm_obs": norm, "norm_reward": norm} if norm else {}
    elif not isinstance(norm, dict):
        raise ValueError(f"normalize={norm!r} must be a bool or a mapping of VecNormalize args")
    return zoo, kwargs


_INF = float("inf")
#: Range of each numeric hyperparameter: (low, high, low included, high included, integer).
HYPERPARAM_RANGES: dict[str, tuple[float, float, bool, bool, bool]] = {
    "n_envs": (1, _INF, True, True, True),
    "n_timesteps": (1, _INF, True, True, True),
    "frame_stack": (1, _INF, True, True, True),
    "learning_rate": (0, _INF, False, True, False),
    "gamma": (0, 1, False, True, False),
    "gae_lambda": (0, 1, True, True, False),
    "clip_range": (0, _INF, False, True, False),
    "ent_coef": (0, _INF, True, True, False),
    "vf_coef": (0, _INF, True, True, False),
    "max_grad_norm": (0, _INF, False, True, False),
    "n_steps": (1, _INF, True, True, True),
    "batch_size": (1, _INF, True, True, True),
    "n_epochs": (1, _INF, True, True, True),
    "tau": (0, 1, False, True, False),
    "buffer_size": (1, _INF, True, True, True),
    "learning_starts": (0, _INF, True, True, True),
    "train_freq": (1, _INF, True, True, True),
    "gradient_steps": (-1, _INF, True, True, True),
    "target_kl": (0, _INF, False, True, False),
}


def check_hyperparams(algo: str, params: dict[str, Any]) -> None:
    """Check the hyperparameters before any work: every key is a zoo key or an argument
    of the algorithm, every numeric value is finite and in its range, and the policy
    network builds from ``policy_kwargs`` (:func:`check_policy`).

    Raises:
        ValueError: naming the key, its value and what is allowed.
    """
    import inspect

    from agents.algorithms import algorithm_class

    if not isinstance(params, dict):
        raise ValueError(f"hyperparameters must be a mapping, got {params!r}")
    accepted = set(inspect.signature(algorithm_class(algo).__init__).parameters) - {"self"}
    zoo_keys = set(ZOO_KEYS) | set(ZOO_OPTIONAL)
    for key, value in params.items():
        if key not in zoo_keys and key not in accepted:
            raise ValueError(f"hyperparameter {key!r} is not a {algo} argument or a zoo key; "
                             f"valid: {', '.join(sorted(zoo_keys | accepted))}")
        if key not in HYPERPARAM_RANGES or (key == "ent_coef" and isinstance(value, str)
                                            and value.startswith("auto")):
            continue
        lo, hi, lo_in, hi_in, integer = HYPERPARAM_RANGES[key]
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok and integer:
            ok = float(value).is_integer()
        if ok:
            v = float(value)
            ok = (v == v and v not in (_INF, -_INF) and (v > lo or (lo_in and v == lo))
                  and (v < hi or (hi_in and v == hi)))
        if not ok:
            kind = "a whole number" if integer else "a finite number"
            raise ValueError(f"hyperparameter {key}={value!r} must be {kind} in "
                             f"{'[' if lo_in else '('}{lo:g}, {hi:g}{']' if hi_in else ')'}")
    check_policy(algo, params)


def check_policy(algo: str, params: dict[str, Any]) -> None:
    """Build the policy network ``params`` describe (``policy``, ``policy_kwargs``) for
    the env's spaces once, so a key or value the policy class refuses is an error before
    any work (a small network: milliseconds).

    Raises:
        ValueError: naming ``policy_kwargs`` and what the policy class said.
    """
    import gymnasium as gym

    from agents.algorithms import algorithm_class, backend_of
    from hauq_env import ENV_ID

    backend = backend_of(algo)
    zoo, kwargs = split_hyperparams(params, backend)
    cls = algorithm_class(algo)
    policy = zoo["policy"]
    policy_cls = cls.policy_aliases.get(policy) if isinstance(policy, str) else None
    if policy_cls is None:
        raise ValueError(f"policy={policy!r} is not a {algo} policy; valid: "
                         f"{', '.join(cls.policy_aliases)}")
    widths = _layer_widths(kwargs.get("policy_kwargs", {}).get("net_arch"))
    bad = [w for w in widths if isinstance(w, bool) or not isinstance(w, int) or w < 1]
    if bad:
        raise ValueError(f"policy_kwargs={params.get('policy_kwargs')!r}: layer widths must be "
                         f"whole numbers >= 1, got {bad[0]!r}")
    env = gym.make(ENV_ID, history=int(zoo["frame_stack"]))
    try:
        built = policy_cls(env.observation_space, env.action_space, lambda _: 1e-3,
                            **kwargs.get("policy_kwargs", {}))
        backend.build_policy(built)  # an sbx policy makes its networks in build()
    except Exception as exc:  # whatever the policy class raises on these arguments
        raise ValueError(f"policy_kwargs={params.get('policy_kwargs')!r}: {policy} "
                         f"refuses it ({type(exc).__name__}: {exc})".splitlines()[0]) from None
    finally:
        env.close()


def _layer_widths(net_arch: Any) -> list[Any]:
    """Every layer width of a ``net_arch`` (a list, or a mapping of lists per network)."""
    if isinstance(net_arch, dict):
        return [w for v in net_arch.values() for w in _layer_widths(v)]
    if isinstance(net_arch, list | tuple):
        return [w for v in net_arch for w in (_layer_widths(v) if isinstance(v, list | tuple | dict)
                                              else [v])]
    return []
