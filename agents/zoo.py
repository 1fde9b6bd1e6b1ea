"""Run an rl-baselines3-zoo script with ``HAUQTakeoff-v0`` registered in the process.

    python -m agents.zoo record_video --algo ppo --env HAUQTakeoff-v0 -f zoo-models \\
        --exp-id 1 --load-best -n 500 -o videos

The zoo's ``train`` and ``enjoy`` take ``--gym-packages hauq_env`` and need no launcher;
``record_video`` and ``record_training`` have no such option and look the env id up in
Gymnasium's registry before they make the env, so they must run in a process that has
imported ``hauq_env``: this one. Every argument after the script's name is the zoo's.

The launcher also adds the JAX learners (``sac_jax``, ``tqc_jax``, ``crossq_jax``: sbx's
classes) to the zoo's algorithm table when the ``jax`` extra is installed, as the zoo's own
``train_sbx.py`` does, so that its scripts train, fly and record them:

    python -m agents.zoo train --algo sac_jax --env HAUQTakeoff-v0 \
        -conf agents/hyperparams/sac_jax.yml --gym-packages hauq_env
"""

from __future__ import annotations

import runpy
import sys

import hauq_env  # noqa: F401  (registers HAUQTakeoff-v0)

__all__ = ["SCRIPTS", "main", "add_jax_algorithms"]

#: The zoo scripts this launcher runs (modules of ``rl_zoo3``).
SCRIPTS = ("train", "enjoy", "record_video", "record_training")


def add_jax_algorithms() -> list[str]:
    """Put the learners of :data:`agents.algorithms.ALGORITHMS` that rl_zoo3's own table
    lacks (the JAX ones: ``Backend.zoo_native``) into its ``ALGOS``, which its scripts'
    ``--algo`` choices are made from; returns their names (none without their extra)."""
    from rl_zoo3.utils import ALGOS

    from agents.algorithms import ALGORITHMS, algorithm_class
    from hauq_env.extras import MissingExtraError

    added = []
    for name, row in ALGORITHMS.items():
        if not row.backend.zoo_native:
            try:
                ALGOS[name] = algorithm_class(name)
            except MissingExtraError:
                return added
            added.append(name)
    return added


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0] not in SCRIPTS:
        given = argv[0] if argv else "nothing"
        print(f"usage: python -m agents.zoo {{{','.join(SCRIPTS)}}} [zoo arguments]\n"
              f"python -m agents.zoo: error: script {given!r} is not one of "
              f"{', '.join(SCRIPTS)}", file=sys.stderr)
        return 2
    add_jax_algorithms()
    sys.argv = [f"rl_zoo3.{argv[0]}", *argv[1:]]
    runpy.run_module(f"rl_zoo3.{argv[0]}", run_name="__main__", alter_sys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
