"""Integration error of the RK4 sub-step in closed loop: the largest position
difference [m] between take-offs integrated at ``physics_dt`` and at a 1 ms
reference, same seeds, same policy.

    python benchmarks/substep_error.py                     # DOB and the shipped PPO
    python benchmarks/substep_error.py --policy dob --scenario paper --episodes 20
    python benchmarks/substep_error.py --policy dob-physical pid \
        --scenario physical-sea-state-2 --waves          # + linearised vs full waves

This is what the default ``physics_dt`` (``SimParams``) was chosen from. With
``--waves`` (physical sea states) it also prints the largest position difference
between the default linearised waves (``HullParams.linearized_waves``) and the full
evaluation at every RK4 stage, at the default ``physics_dt``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import hauq_env
from baselines import NominalModel, make_policy
from hauq_env.evaluation import run_episodes
from hauq_env.sim.physical.params import HullParams

REFERENCE_DT = 0.001


def _policy(name: str, scenario: str):
    if name in ("ppo", "sac"):
        from agents.policy import LearnedPolicy

        return LearnedPolicy.load(f"models/{name}", name)
    return make_policy(name, NominalModel.from_scenario(scenario))


def _worst_difference(policy_name: str, scenario: str, episodes: int, reference: dict,
                      other: dict) -> float:
    """Largest position difference [m] between the same episodes flown in envs made with
    the keyword arguments ``reference`` and ``other``."""
    runs = []
    for kwargs in (reference, other):
        policy = _policy(policy_name, scenario)
        runs.append(run_episodes(
            policy, lambda i, kw=kwargs: gym.make(hauq_env.ENV_ID, scenario=scenario, **kw),
            list(range(episodes))))
    worst = 0.0
    for a, b in zip(*runs, strict=True):
        n = min(len(a.position), len(b.position))
        worst = max(worst, float(np.abs(a.position[:n] - b.position[:n]).max()))
    return worst


def max_position_difference(policy_name: str, scenario: str, episodes: int,
                            dt: float) -> float:
    """Largest |p_dt - p_1ms| over all episodes and steps [m]."""
    return _worst_difference(policy_name, scenario, episodes, {"physics_dt": REFERENCE_DT},
                             {"physics_dt": dt})


def max_wave_linearization_difference(policy_name: str, scenario: str, episodes: int
                                      ) -> float:
    """Largest |p_linearised - p_full| over all episodes and steps [m] (physical mode)."""
    return _worst_difference(policy_name, scenario, episodes,
                             {"hull": HullParams(linearized_waves=False)},
                             {"hull": HullParams(linearized_waves=True)})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", nargs="+", default=["dob", "ppo"])
    parser.add_argument("--scenario", default="randomized")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--dt", type=float, nargs="+", default=[0.002, 0.005])
    parser.add_argument("--waves", action="store_true",
                        help="also linearised vs full waves (physical sea states)")
    args = parser.parse_args()
    print(f"max |position - position at {REFERENCE_DT * 1e3:g} ms| [m], "
          f"{args.episodes} {args.scenario} episodes")
    for name in args.policy:
        for dt in args.dt:
            err = max_position_difference(name, args.scenario, args.episodes, dt)
            print(f"  {name:5s} physics_dt={dt * 1e3:g} ms: {err:.2e}")
    if args.waves:
        print("max |position (linearised waves) - position (full waves)| [m], default physics_dt")
        for name in args.policy:
            err = max_wave_linearization_difference(name, args.scenario, args.episodes)
            print(f"  {name:5s} {err:.2e}")


if __name__ == "__main__":
    main()
