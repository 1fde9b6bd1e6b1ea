"""The zoo's keyword-argument strings: parsed like the zoo's ``eval`` would read the
shipped files, and nothing outside the accepted forms is ever evaluated."""

import pytest
import yaml
from torch import nn

from agents.backends import TORCH
from agents.config import ALGOS, HYPERPARAMS_DIR, split_hyperparams
from agents.zoo_syntax import ACTIVATION_NAMES, parse_kwargs
from hauq_env import ENV_ID

activation_class = TORCH.activation


def _resolved(value):
    """Activation strings -> classes, recursively (what the zoo's eval produces)."""
    if isinstance(value, dict):
        return {k: _resolved(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_resolved(v) for v in value)
    if isinstance(value, str) and value.startswith("nn."):
        return activation_class(value)
    return value


@pytest.mark.parametrize("algo", ALGOS)
def test_shipped_files_parse_as_the_zoo_evaluates_them(algo):
    params = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())[ENV_ID]
    text = params["policy_kwargs"]
    assert isinstance(text, str)  # the zoo's form, not a YAML mapping
    expected = eval(text, {"__builtins__": {}, "dict": dict, "nn": nn})  # the zoo's reading
    assert _resolved(parse_kwargs(text, "policy_kwargs")) == expected
    assert split_hyperparams(params)[1]["policy_kwargs"] == expected


@pytest.mark.parametrize("text, expected", [
    ("dict(a=1, b=-2.5, c=[1, 2], d=(3,), e=None, f=True, g='x')",
     {"a": 1, "b": -2.5, "c": [1, 2], "d": (3,), "e": None, "f": True, "g": "x"}),
    ("{'norm_obs': True, 'norm_reward': False}", {"norm_obs": True, "norm_reward": False}),
    ("dict(activation_fn=torch.nn.ELU, net_arch=dict(pi=[8], qf=[8]))",
     {"activation_fn": "nn.ELU", "net_arch": {"pi": [8], "qf": [8]}}),
    ("dict(activation_fn=th.nn.SiLU)", {"activation_fn": "nn.SiLU"}),
])
def test_accepted_forms(text, expected):
    assert parse_kwargs(text, "policy_kwargs") == expected


@pytest.mark.parametrize("text, fragment", [
    ("__import__('os').system('touch /tmp/hauq-pwned')", "the call __import__"),
    ("dict(a=open('/etc/passwd').read())", "the call"),
    ("dict(activation_fn=nn.Linear)", "nn.Linear (not a torch.nn activation)"),
    ("dict(activation_fn=os.path)", "os.path"),
    ("dict(a=x)", "'x'"),
    ("dict(a=1 + 2)", "'1 + 2'"),
    ("dict(a=lambda: 0)", "lambda"),
    ("dict(**{'a': 1})", "dict(**...)"),
    ("dict([('a', 1)])", "only dict(key=value"),
    ("{1: 2}", "keys must be strings"),
    ("[64, 64]", "must denote a mapping"),
    ("dict(a=", "is not a Python expression"),
])
def test_refused_forms_name_the_input(text, fragment, tmp_path):
    with pytest.raises(ValueError) as err:
        parse_kwargs(text, "policy_kwargs")
    msg = str(err.value)
    assert fragment in msg and msg.startswith("policy_kwargs=") and "\n" not in msg


def test_activation_names():
    assert activation_class("tanh") is nn.Tanh and activation_class("nn.ReLU") is nn.ReLU
    assert activation_class(nn.GELU) is nn.GELU and activation_class("LeakyReLU") is nn.LeakyReLU
    for bad in ("swish", "nn.Linear", "nn.MultiheadAttention", 3):
        with pytest.raises(ValueError, match=r"is unknown; valid: nn\.<Name>"):
            activation_class(bad)


def test_nested_override_of_a_zoo_string():
    from agents.config import apply_overrides, load_hyperparams

    params = load_hyperparams("ppo", ENV_ID)
    over = apply_overrides(params, ["policy_kwargs.log_std_init=-1"])
    pk = split_hyperparams(over)[1]["policy_kwargs"]
    assert pk["log_std_init"] == -1 and pk["activation_fn"] is nn.Tanh
    assert pk["net_arch"] == {"pi": [64, 64], "vf": [64, 64]}


def test_the_activation_names_are_torchs():
    from torch.nn.modules import activation

    assert ACTIVATION_NAMES == tuple(n for n in activation.__all__ if n != "MultiheadAttention")
