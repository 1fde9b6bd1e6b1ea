"""Why the DOB controller (tuned on the paper scenarios) fails in the physical mode,
and what its redesign ``dob-physical`` needs: survival (and success) of seeded
take-offs for controller ablations, for the physical effects switched off one at a
time, and for ``dob-physical`` with each of its changes undone.

    python benchmarks/physical_dob.py                      # 20 episodes of "physical"
    python benchmarks/physical_dob.py --episodes 50 --scenario physical-asymmetric-drainage
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import gymnasium as gym

import hauq_env
from baselines import NominalModel
from baselines.dob import PHYSICAL_DOB_GAINS, DOBController, DOBGains
from baselines.pid import PIDController
from hauq_env.evaluation import metrics, run_episodes

NOISE_OFF = {"position_noise_std": 0.0, "velocity_noise_std": 0.0, "attitude_noise_std": 0.0,
             "rate_noise_std": 0.0}
FAST_MOTORS = {"motor_time_constant_up": 0.005, "motor_time_constant_down": 0.005}

#: label -> (DOB gains, scenario overrides)
CASES: dict[str, tuple[dict, dict]] = {
    "DOB as shipped": ({}, {}),
    "no attitude adaptation": ({"gamma_attitude": 0.0}, {}),
    "no adaptation at all": ({"use_adaptation": False}, {}),
    "no observer, no adaptation": ({"use_adaptation": False, "use_observer": False}, {}),
    "softer (a1=10, a2=15, w_o=15), no attitude adaptation": (
        {"gamma_attitude": 0.0, "a1": 10.0, "a2": 15.0, "observer_bandwidth": 15.0}, {}),
    "max tilt 0.2 rad": ({"max_tilt": 0.2}, {}),
    "observer predicts a 35 ms rotor lag": ({"actuator_time_constant": 0.035}, {}),
    "lag-aware, no attitude adaptation": ({"actuator_time_constant": 0.035,
                                           "gamma_attitude": 0.0}, {}),
    "lag-aware, softer, no attitude adaptation": (
        {"actuator_time_constant": 0.035, "gamma_attitude": 0.0, "a1": 10.0, "a2": 15.0,
         "observer_bandwidth": 15.0}, {}),
    "env: sensor noise off": ({}, NOISE_OFF),
    "env: 5 ms motors": ({}, FAST_MOTORS),
    "env: 20 ms motors, noise off": ({}, {**NOISE_OFF, "motor_time_constant_up": 0.02,
                                          "motor_time_constant_down": 0.02}),
    "env: sensor noise off and 5 ms motors": ({}, {**NOISE_OFF, **FAST_MOTORS}),
}


#: label -> the DOBGains fields of dob-physical put back to the paper tuning (or, for
#: the attitude adaptation it keeps, switched off).
UNDONE: dict[str, dict] = {
    "dob-physical": {},
    "  observer without the rotor lag": {"actuator_time_constant": 0.0},
    "  attitude adaptation off": {"gamma_attitude": 0.0},
    "  paper attitude/observer gains (a1=a2=20, w_o=30)": {"a1": 20.0, "a2": 20.0,
                                                          "observer_bandwidth": 30.0},
    "  paper position gains (K1=6, K2=12)": {"k1": 6.0, "k2": 12.0},
    "  paper leak k3 = 1e-3": {"k3": DOBGains().k3},
}


def survival(policy, scenario: str, episodes: int, overrides: dict) -> tuple[int, int]:
    """(survived, succeeded) of seeded episodes 0 .. episodes - 1."""
    trajectories = run_episodes(
        policy, lambda i: gym.make(hauq_env.ENV_ID, scenario=scenario, **overrides),
        list(range(episodes)))
    ok = sum(not t.terminated for t in trajectories)
    return ok, sum(int(metrics.episode_metrics(t)["success"]) for t in trajectories)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="physical")
    p.add_argument("--episodes", type=int, default=20)
    args = p.parse_args()
    model = NominalModel.from_scenario(args.scenario)
    print(f"survived, succeeded / {args.episodes} seeded episodes of {args.scenario!r}")
    ok, won = survival(PIDController(model), args.scenario, args.episodes, {})
    print(f"  {'PID (reference)':58s} {ok:3d} {won:3d}")
    for label, (gains, overrides) in CASES.items():
        ok, won = survival(DOBController(model, DOBGains(**gains)), args.scenario,
                           args.episodes, overrides)
        print(f"  {label:58s} {ok:3d} {won:3d}", flush=True)
    for label, back in UNDONE.items():
        gains = replace(PHYSICAL_DOB_GAINS, **back)
        ok, won = survival(DOBController(model, gains), args.scenario, args.episodes, {})
        print(f"  {label:58s} {ok:3d} {won:3d}", flush=True)


if __name__ == "__main__":
    main()
