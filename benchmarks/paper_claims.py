"""The paper's Section 3 claims against what the DOB controller does in this env.

    python benchmarks/paper_claims.py [--episodes 10] [--policy dob]

Runs the ``paper`` scenario as printed and with A_P's off-diagonal velocity
coupling and all noise removed (docs/paper-model.md), and prints a Markdown
table: each claim, then mean [min, max] over the seeded episodes. The scenario is
not tuned to make the claims come true.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import hauq_env
from baselines import POLICIES, NominalModel, make_policy
from hauq_env.evaluation import metrics, run_episodes

WITHOUT = {"velocity_coupling_offdiag_scale": 0.0, "force_noise_std": 0.0,
           "rate_noise_std": 0.0}

CLAIMS = [
    ("settle time (2 % band) [s]", "hover after 0.6 s",
     lambda t, m: m["settle_time_s"]),
    ("max abs x [m]", "< 1e-3", lambda t, m: np.abs(t.position[:, 0]).max()),
    ("max abs y [m]", "< 4e-4", lambda t, m: np.abs(t.position[:, 1]).max()),
    ("max abs vx, vy [m/s]", "< 0.02", lambda t, m: np.abs(t.velocity[:, :2]).max()),
    ("max abs vz [m/s]", "< 8", lambda t, m: np.abs(t.velocity[:, 2]).max()),
    ("max abs body rate [rad/s]", "< 0.05", lambda t, m: np.abs(t.body_rates).max()),
]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--policy", default="dob", choices=list(POLICIES))
    args = p.parse_args()
    if args.episodes < 1:
        p.error(f"--episodes={args.episodes} is outside the allowed range [1, inf)")
    model = NominalModel.from_scenario("paper")
    seeds = list(range(args.episodes))
    columns = {}
    for label, kw in (("as printed", {}), ("without off-diagonal A_P and noise", WITHOUT)):
        trajs = run_episodes(make_policy(args.policy, model),
                             lambda i, kw=kw: gym.make(hauq_env.ENV_ID, scenario="paper", **kw),
                             seeds)
        ms = [metrics.episode_metrics(t) for t in trajs]
        columns[label] = [[f(t, m) for t, m in zip(trajs, ms, strict=True)]
                          for _, _, f in CLAIMS]
    print(f"{args.policy}, paper scenario, {args.episodes} seeded episodes: mean [min, max]\n")
    print("| quantity | paper's claim | " + " | ".join(columns) + " |")
    print("|---|---|" + "---|" * len(columns))
    for k, (name, claim, _) in enumerate(CLAIMS):
        cells = []
        for vals in columns.values():
            v = np.asarray(vals[k], dtype=float)
            cells.append(f"{np.nanmean(v):.3g} [{np.nanmin(v):.3g}, {np.nanmax(v):.3g}]")
        print(f"| {name} | {claim} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
