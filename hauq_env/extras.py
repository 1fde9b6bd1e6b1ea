"""The optional parts of the ``hauq`` distribution and the one-line error when one is
missing.

``pip install -e .`` installs the core: the env, the controllers and ``evaluate.py`` on
them. The rest comes with an extra (``pip install -e ".[train]"``, ``".[all]"``):

========  ==========================================================================
extra     what it brings
========  ==========================================================================
train     learners: torch, stable-baselines3, sb3-contrib, TensorBoard, PyYAML
jax       the JAX learners (``sac_jax``, ``tqc_jax``, ``crossq_jax``): sbx with JAX, Flax
          and optax, Optuna for their tuning studies, and everything of ``train``
sweep     ``sweep.py``: Ray, rliable, pandas, PyYAML
video     ``evaluate.py --video``: imageio with its ffmpeg plug-in
all       every extra above
========  ==========================================================================
"""

from __future__ import annotations

import importlib

__all__ = ["EXTRAS", "MissingExtraError", "require"]

#: Extra name -> the modules it provides that the code imports.
EXTRAS: dict[str, tuple[str, ...]] = {
    "train": ("torch", "stable_baselines3", "sb3_contrib", "yaml"),
    "jax": ("torch", "stable_baselines3", "yaml", "jax", "flax", "optax", "sbx"),
    "sweep": ("ray", "rliable", "pandas", "yaml"),
    "video": ("imageio", "imageio_ffmpeg"),
}


class MissingExtraError(ImportError):
    """An optional part of the distribution is not installed (the message is one line
    naming the extra to install)."""


def require(extra: str, purpose: str) -> None:
    """Import the modules of ``extra`` (see the module docstring).

    Args:
        extra: a key of :data:`EXTRAS`.
        purpose: what needs it, for the message (e.g. ``"train.py"``).

    Raises:
        MissingExtraError: one of them does not import, e.g. ``train.py needs the 'train'
            extra: pip install "hauq[train]" (No module named 'torch')``.
        KeyError: an unknown extra.
    """
    for module in EXTRAS[extra]:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise MissingExtraError(
                f"{purpose} needs the {extra!r} extra: pip install \"hauq[{extra}]\" "
                f"({exc})") from None
