"""The commands of ``docs/integrations.md`` that the client tests run, word for word (the
tests check that each is on the page, then run it, adding only a smaller budget)."""

from __future__ import annotations

import shlex
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "integrations.md"

ZOO_TRAIN_PPO = ("python -m rl_zoo3.train --algo ppo --env HAUQTakeoff-v0 --gym-packages hauq_env "
                 "--conf-file agents/hyperparams/ppo.yml")
ZOO_TRAIN_SAC = ("python -m rl_zoo3.train --algo sac --env HAUQTakeoff-v0 --gym-packages hauq_env "
                 "--conf-file agents/hyperparams/sac.yml")
ZOO_OPTIMIZE = (ZOO_TRAIN_PPO + " -optimize --n-trials 2 --n-timesteps 20000 --hyperparams "
                "n_envs:4 --sampler random --pruner none --n-evaluations 1 --eval-episodes 2")
EXPORT = "python -m agents.zoo_export models/ppo --out zoo-models"
ENJOY = ("python -m rl_zoo3.enjoy --algo ppo --env HAUQTakeoff-v0 --gym-packages hauq_env "
         "-f zoo-models --exp-id 1 --load-best --no-render")
ZOO_TRAIN_JAX = ("python -m agents.zoo train --algo sac_jax --env HAUQTakeoff-v0 --gym-packages "
                 "hauq_env --conf-file agents/hyperparams/sac_jax.yml")
ENJOY_JAX = ("python -m agents.zoo enjoy --algo sac_jax --env HAUQTakeoff-v0 --gym-packages "
             "hauq_env -f zoo-models --exp-id 1 --load-best --no-render")
RECORD = ("python -m agents.zoo record_video --algo ppo --env HAUQTakeoff-v0 -f zoo-models "
          "--exp-id 1 --load-best -o videos")


def argv(command: str, *extra: str) -> list[str]:
    """``command`` as an argument list (``python`` is the caller's), plus ``extra``."""
    import sys

    words = shlex.split(command)
    assert words[0] == "python"
    return [sys.executable, *words[1:], *extra]


def on_page(command: str) -> bool:
    """Whether the docs page shows ``command`` (line continuations joined)."""
    text = PAGE.read_text().replace("\\\n", " ")
    return " ".join(command.split()) in " ".join(text.split())
