"""The Python-expression strings of rl-baselines3-zoo hyperparameter files, read
without ``eval``.

The zoo writes ``policy_kwargs`` (and sometimes ``normalize``) as a string such as
``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"`` and ``eval``-s it. Here the
string is parsed with :mod:`ast` and only these forms are accepted: literals
(numbers, strings, ``True``/``False``/``None``), lists, tuples, ``{...}`` with
string keys, ``dict(key=value, ...)`` and a ``torch.nn`` activation class written
``nn.<Name>`` or ``torch.nn.<Name>`` (:data:`ACTIVATION_NAMES`). Anything else (a
call of another function, a name, an operator) is refused.

Activations stay strings (``"nn.Tanh"``) in the parsed value, so it remains plain
YAML; the learning backend turns one into its function when the policy is built
(:meth:`agents.backends.Backend.activation`).
"""

from __future__ import annotations

import ast
from typing import Any

__all__ = ["ACTIVATION_NAMES", "LEGACY_ACTIVATIONS", "JAX_ACTIVATIONS", "parse_kwargs",
           "policy_kwargs_of"]

#: The ``torch.nn`` activation modules a hyperparameter file may name (those of
#: ``torch.nn.modules.activation.__all__`` but ``MultiheadAttention``; listed here so that
#: reading a file needs no torch, checked against torch by the tests).
ACTIVATION_NAMES: tuple[str, ...] = (
    "Threshold", "ReLU", "RReLU", "Hardtanh", "ReLU6", "Sigmoid", "Hardsigmoid", "Tanh",
    "SiLU", "Mish", "Hardswish", "ELU", "CELU", "SELU", "GLU", "GELU", "Hardshrink",
    "LeakyReLU", "LogSigmoid", "Softplus", "Softshrink", "PReLU", "Softsign", "Tanhshrink",
    "Softmin", "Softmax", "Softmax2d", "LogSoftmax")
#: Short lower-case names accepted for ``activation_fn`` in plain YAML mappings.
LEGACY_ACTIVATIONS: dict[str, str] = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU",
                                      "leaky_relu": "LeakyReLU"}
#: The activations a JAX (sbx) policy takes: ``torch.nn`` name -> ``flax.linen`` function.
JAX_ACTIVATIONS: dict[str, str] = {
    "ReLU": "relu", "Tanh": "tanh", "ELU": "elu", "GELU": "gelu", "SiLU": "silu",
    "LeakyReLU": "leaky_relu", "Sigmoid": "sigmoid", "Softplus": "softplus", "SELU": "selu",
    "CELU": "celu", "Hardtanh": "hard_tanh", "LogSigmoid": "log_sigmoid", "ReLU6": "relu6"}
_ALLOWED = ("literals, lists, tuples, {...}, dict(key=value, ...) and torch.nn activations "
            "(nn.Tanh, nn.ReLU, ...)")


class _Refused(Exception):
    """An expression form outside the accepted subset."""


def _value(node: ast.AST) -> Any:
    if isinstance(node, ast.Constant) and (node.value is None
                                           or isinstance(node.value, (bool, int, float, str))):
        return node.value
    if (isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd))
            and isinstance(node.operand, ast.Constant)
            and isinstance(node.operand.value, (int, float))
            and not isinstance(node.operand.value, bool)):
        v = node.operand.value
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.List):
        return [_value(e) for e in node.elts]
    if isinstance(node, ast.Tuple):
        return tuple(_value(e) for e in node.elts)
    if isinstance(node, ast.Dict):
        out = {}
        for k, v in zip(node.keys, node.values, strict=True):
            if not (isinstance(k, ast.Constant) and isinstance(k.value, str)):
                raise _Refused("dictionary keys must be strings")
            out[k.value] = _value(v)
        return out
    if isinstance(node, ast.Call):
        if not (isinstance(node.func, ast.Name) and node.func.id == "dict") or node.args:
            raise _Refused(f"the call {ast.unparse(node.func)}(...) (only dict(key=value, ...))")
        if any(kw.arg is None for kw in node.keywords):
            raise _Refused("dict(**...)")
        return {kw.arg: _value(kw.value) for kw in node.keywords}
    if isinstance(node, ast.Attribute):
        path = ast.unparse(node)
        for prefix in ("nn.", "torch.nn.", "th.nn."):
            if path.startswith(prefix) and path[len(prefix):] in ACTIVATION_NAMES:
                return f"nn.{path[len(prefix):]}"
        raise _Refused(f"{path} (not a torch.nn activation)")
    raise _Refused(f"{ast.unparse(node)!r}")


def parse_kwargs(text: str, key: str) -> dict[str, Any]:
    """The mapping a zoo keyword-argument string denotes.

    Args:
        text: e.g. ``"dict(net_arch=dict(pi=[64], vf=[64]), activation_fn=nn.Tanh)"``.
        key: the hyperparameter's name, for the error message.

    Returns:
        Plain values; activations as ``"nn.<Name>"`` strings.

    Raises:
        ValueError: not an expression of the accepted forms, or not a mapping.
    """
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"{key}={text!r} is not a Python expression ({exc.msg})") from None
    try:
        value = _value(tree.body)
    except _Refused as exc:
        raise ValueError(f"{key}={text!r} uses {exc}; allowed: {_ALLOWED}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{key}={text!r} must denote a mapping, e.g. dict(net_arch=[64, 64])")
    return value


def policy_kwargs_of(params: dict[str, Any]) -> dict[str, Any]:
    """A copy of the ``policy_kwargs`` of hyperparameters ``params`` as a mapping (a zoo
    string parsed by :func:`parse_kwargs`; none is ``{}``)."""
    pk = params.get("policy_kwargs") or {}
    return dict(parse_kwargs(pk, "policy_kwargs") if isinstance(pk, str) else pk)
