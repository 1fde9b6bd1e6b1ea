"""The search spaces of the tuning studies and how a point of one becomes the
hyperparameters of a trial (plain YAML data, the zoo's format)."""

from __future__ import annotations

from typing import Any

from agents.algorithms import torch_twin
from agents.zoo_syntax import policy_kwargs_of
from hauq_env import ENV_ID
from hauq_env.options import OptionError

__all__ = ["SPACES", "sample", "trial_hyperparams", "shipped_params", "torch_twin",
           "parse_point"]

# The search space, one entry a parameter: name -> ("categorical", choices) or
# ("log", low, high). The update-to-data ratio ("utd": gradient steps per transition) and
# the widths are mapped onto SB3's arguments by :func:`trial_hyperparams`.
_COMMON: dict[str, tuple] = {
    "n_envs": ("categorical", [4, 8, 16]),
    "utd": ("categorical", [0.25, 0.5, 1.0, 2.0]),
    "batch_size": ("categorical", [128, 256, 512]),
    "learning_rate": ("log", 1e-4, 3e-3),
    "gamma": ("categorical", [0.98, 0.99, 0.995]),
    "learning_starts": ("categorical", [1000, 5000, 10000]),
    "target_entropy": ("categorical", [-2.0, -4.0, -8.0]),  # "auto" is -dim(action) = -4
    "use_sde": ("categorical", [False, True]),
    "n_steps": ("categorical", [1, 3]),  # n-step returns
}
#: Parameters of the space that are policy options (``policy_kwargs``).
POLICY_KEYS = ("batch_norm_momentum", "renorm_warmup_steps", "top_quantiles_to_drop_per_net",
               "layer_norm")
#: Algorithm -> its search space.
SPACES: dict[str, dict[str, tuple]] = {
    # layer_norm in the critics: with a high update-to-data ratio, DroQ's half (sbx's DroQ
    # is SAC with it and dropout)
    "sac_jax": {**_COMMON, "tau": ("log", 0.002, 0.05),
                "width": ("categorical", [64, 128, 256]),
                "layer_norm": ("categorical", [False, True])},
    "tqc_jax": {**_COMMON, "tau": ("log", 0.002, 0.05),
                "width": ("categorical", [64, 128, 256]),
                "layer_norm": ("categorical", [False, True]),
                "top_quantiles_to_drop_per_net": ("categorical", [0, 2, 5])},
    "crossq_jax": {**_COMMON, "width": ("categorical", [64, 128, 256]),
                   "critic_width": ("categorical", [256, 512, 1024]),
                   "batch_norm_momentum": ("categorical", [0.9, 0.99]),
                   "renorm_warmup_steps": ("categorical", [10_000, 100_000]),
                   "policy_delay": ("categorical", [1, 3])},
}


def parse_point(algo: str, items: list[str]) -> dict[str, Any]:
    """A (partial) point of ``algo``'s space from ``name=value`` items (values in YAML), as
    ``--enqueue`` takes them.

    Raises:
        hauq_env.options.OptionError: an item without ``=``, a name the space does not
            have, or a value it does not allow, naming the ``enqueue`` option, the item and
            what is allowed.
    """
    import yaml

    space: dict[str, tuple] = SPACES[algo]
    point: dict[str, Any] = {}
    for item in items:
        name, sep, raw = item.partition("=")
        if not sep:
            raise OptionError("enqueue", "must look like name=value", value=repr(item))
        if name not in space:
            raise OptionError("enqueue", f"{algo}'s space has no {name!r} "
                              f"(it has {', '.join(space)})", value=repr(item))
        try:
            value, spec = yaml.safe_load(raw), space[name]
        except yaml.YAMLError:
            raise OptionError("enqueue", "the value is not valid YAML", value=repr(item)) from None
        if spec[0] == "categorical":  # True == 1 in Python: a flag is no count
            same = [c for c in spec[1]
                    if isinstance(c, bool) == isinstance(value, bool) and c == value]
            if not same:
                raise OptionError("enqueue", f"{name} must be one of "
                                  + ", ".join(map(str, spec[1])), value=repr(item))
            value = same[0]
        else:
            try:
                value = None if isinstance(value, bool) else float(value)
            except (TypeError, ValueError):
                value = None
            if value is None or not spec[1] <= value <= spec[2]:
                raise OptionError("enqueue", f"{name} must be a number in "
                                  f"[{spec[1]}, {spec[2]}]", value=repr(item))
        point[name] = value
    return point


def sample(trial: Any, algo: str) -> dict[str, Any]:
    """The trial's parameters from :data:`SPACES` (Optuna's ``suggest_*``)."""
    out: dict[str, Any] = {}
    for name, spec in SPACES[algo].items():
        if spec[0] == "categorical":
            out[name] = trial.suggest_categorical(name, spec[1])
        else:
            out[name] = trial.suggest_float(name, spec[1], spec[2], log=True)
    return out


def trial_hyperparams(algo: str, params: dict[str, Any],
                      base: dict[str, Any] | None = None) -> dict[str, Any]:
    """The full hyperparameters of a trial: ``base`` (default the shipped file) with the
    sampled ``params`` put in, as plain YAML data.

    ``utd`` becomes ``train_freq: 1`` and ``gradient_steps = max(1, round(utd * n_envs))``
    (SB3 counts both in vector steps); ``width`` the two hidden layers of the actor (and
    the critics, but for CrossQ's ``critic_width``); gSDE takes the zoo's
    ``log_std_init: -3``.
    """
    import copy

    from agents.config import load_hyperparams

    out = copy.deepcopy(load_hyperparams(algo, ENV_ID) if base is None else base)
    p = dict(params)
    n_envs = int(p.pop("n_envs"))
    out.update(n_envs=n_envs, train_freq=1,
               gradient_steps=max(1, round(float(p.pop("utd")) * n_envs)))
    pk = policy_kwargs_of(out)  # a zoo dict(...) string as a mapping
    width, critic = p.pop("width", None), p.pop("critic_width", None)
    if critic is not None:
        pk["net_arch"] = {"pi": [width, width], "qf": [critic, critic]}
    elif width is not None:
        pk["net_arch"] = [width, width]
    for key in POLICY_KEYS:
        if key in p:
            pk[key] = p.pop(key)
    if p.pop("use_sde", False):
        out["use_sde"] = True
        pk["log_std_init"] = -3
    out.update(p)
    if pk or "policy_kwargs" in out:
        out["policy_kwargs"] = pk
    return out


def shipped_params(algo: str) -> dict[str, Any]:
    """The shipped file's settings in the search space's terms (those inside the space;
    the sampler draws the others)."""
    from agents.config import load_hyperparams

    h = load_hyperparams(algo, ENV_ID)
    pk = policy_kwargs_of(h)
    arch = pk.get("net_arch", [256, 256])
    pi = arch["pi"] if isinstance(arch, dict) else arch
    n_envs = int(h["n_envs"])
    out = {"n_envs": n_envs, "utd": h.get("gradient_steps", 1) / h.get("train_freq", 1) / n_envs,
           "batch_size": h["batch_size"], "learning_rate": float(h["learning_rate"]),
           "gamma": h["gamma"], "learning_starts": h["learning_starts"],
           "target_entropy": -4.0, "use_sde": bool(h.get("use_sde", False)),
           "tau": float(h.get("tau", 0.005)), "width": pi[0]}
    if isinstance(arch, dict):
        out["critic_width"] = arch["qf"][0]
    for key in POLICY_KEYS:
        if key in pk:
            out[key] = pk[key]
    if "layer_norm" in SPACES[algo]:
        out.setdefault("layer_norm", False)  # sbx's default
    if "policy_delay" in h:
        out["policy_delay"] = h["policy_delay"]
    out["n_steps"] = int(h.get("n_steps", 1))
    space = SPACES[algo]
    return {k: v for k, v in out.items() if k in space
            and (v in space[k][1] if space[k][0] == "categorical"
                 else space[k][1] <= v <= space[k][2])}
