"""Run seeded take-offs with a constant rotor command and print how each ended.

    python -m hauq_env.demo                       # paper scenario, hover command, 3 episodes
    python -m hauq_env.demo --scenario randomized --episodes 5 --action 0.1

A smoke check of the env from the command line until the controllers and the
evaluation CLI exist; it uses only the public env API.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from rich.console import Console
from rich.table import Table

import hauq_env
from hauq_env.scenarios import SCENARIOS


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m hauq_env.demo", description=__doc__.splitlines()[0])
    p.add_argument("--scenario", choices=sorted(SCENARIOS), default="paper")
    p.add_argument("--episodes", type=int, default=3, help="number of episodes (>= 1)")
    p.add_argument("--seed", type=int, default=0, help="episode i uses seed + i")
    p.add_argument("--action", type=float, default=0.0,
                   help="constant command of all four rotors, in [-1, 1] (0 = hover with water)")
    return p


def main(argv: list[str] | None = None) -> None:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes={args.episodes} is outside the allowed range [1, inf)")
    if not -1.0 <= args.action <= 1.0:
        parser.error(f"--action={args.action} is outside the allowed range [-1, 1]")
    env = gym.make(hauq_env.ENV_ID, scenario=args.scenario)
    table = Table(title=f"{hauq_env.ENV_ID}, scenario {args.scenario!r}, action {args.action:g}")
    for col in ("seed", "steps", "return", "end", "final z [m]", "max |xy| [m]", "water [kg]"):
        table.add_column(col, justify="right")
    action = np.full(4, args.action, dtype=np.float32)
    for i in range(args.episodes):
        obs, info = env.reset(seed=args.seed + i)
        total, steps, max_xy = 0.0, 0, 0.0
        while True:
            obs, reward, terminated, truncated, info = env.step(action)
            total += reward
            steps += 1
            max_xy = max(max_xy, float(np.hypot(*info["position"][:2])))
            if terminated or truncated:
                break
        end = info["termination"] if terminated else "time limit"
        table.add_row(str(args.seed + i), str(steps), f"{total:.1f}", end,
                      f"{info['position'][2]:.3f}", f"{max_xy:.3f}", f"{info['water_mass']:.4f}")
    Console().print(table)


if __name__ == "__main__":
    main()
