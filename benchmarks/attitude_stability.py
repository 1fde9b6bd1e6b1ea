"""Is the attitude loop stable under the physical mode's rotor lag and inertia range?

Decay rate [1/s] of a small pitch perturbation (``baselines.loop_analysis``: the real
controller against a rigid pitch plant with first-order rotor lag), for true/nominal
pitch inertia 1-5 (the dry vehicle is 1, the submerged hull with full bays ~3.7) and
the mode's rotor lags. Negative = stable.

    python benchmarks/attitude_stability.py
"""

from __future__ import annotations

import argparse

from baselines import POLICIES, NominalModel
from baselines.loop_analysis import pitch_decay_rate

RATIOS = (1.0, 2.0, 3.0, 4.0, 5.0)
LAGS = (0.02, 0.035, 0.05)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", nargs="+", default=["dob", "dob-physical", "pid"],
                   choices=[k for k in POLICIES if k not in ("zero", "random")])
    p.add_argument("--scenario", default="physical", help="whose nominal model to use")
    args = p.parse_args()
    model = NominalModel.from_scenario(args.scenario)
    j = float(model.inertia[1, 1])
    print(f"pitch decay rate [1/s] ({args.scenario!r} nominal model, J_nom = {j} kg m^2)")
    print(f"{'policy':14s} {'lag [ms]':>8s} " + " ".join(f"J x{r:<4g}" for r in RATIOS))
    for name in args.policy:
        factory = POLICIES[name]
        for lag in LAGS:
            rates = [pitch_decay_rate(factory, model, r * j, lag) for r in RATIOS]
            print(f"{name:14s} {1000 * lag:8.0f} " + " ".join(f"{v:+6.2f}" for v in rates),
                  flush=True)


if __name__ == "__main__":
    main()
