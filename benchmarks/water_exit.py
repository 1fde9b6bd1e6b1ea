"""Picture of one water exit in the physical mode: hull depth against the wave
surface, water per bay, centre-of-mass shift (the rotor-arm changes), rotor forces.

    python benchmarks/water_exit.py                               # PID, sea state 1, seed 0
    python benchmarks/water_exit.py --policy dob --scenario physical-asymmetric-drainage \\
        --seed 3 --out docs/water_exit_asymmetric.png

Everything plotted is the simulator's true state (read for the figure only; the
policy sees the observation).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import hauq_env
from baselines import NominalModel, make_policy
from hauq_env.fileio import atomic_save
from hauq_env.scenarios.physical import PHYSICAL_SCENARIOS
from hauq_env.sim import physical
from hauq_env.sim.physical import waves
from hauq_env.sim.termination import TERMINATION_REASONS


def record(policy_name: str, scenario: str, seed: int, seconds: float) -> dict[str, np.ndarray]:
    """Run one episode and log the hidden physical state per step."""
    env = gym.make(hauq_env.ENV_ID, scenario=scenario)
    policy = make_policy(policy_name, NominalModel.from_env(env))
    obs, _ = env.reset(seed=seed)
    sim = env.unwrapped.sim
    th = sim.theta
    sl = physical.PARAM_SLICES
    comps = th[0, sl["waves"]].reshape(-1, waves.WAVE_COLUMNS)[:int(th[0, sl["n_waves"]][0])]
    rho = th[0, sl["water_density"]][0]
    log: dict[str, list] = {k: [] for k in ("t", "axis_z", "eta", "bays", "com", "thrust",
                                            "command", "z")}
    start = np.ones(1, dtype=bool)
    for _ in range(round(seconds / sim.timing.control_dt)):
        action, _ = policy.predict(obs[None], episode_start=start)
        start[:] = False
        obs, _, term, trunc, info = env.step(action[0])
        x = sim.state
        mp = physical.mass_properties(x, th)[0]
        log["t"].append(info["time"])
        log["z"].append(x[0, 2])
        # hull axis centre (0, 0, -d_h) in the world, and the surface above it
        r = hauq_env.sim.rotations.quat_to_rotmat(x[:, physical.QUAT])[0]
        centre = x[0, physical.POS] + r @ np.array([0.0, 0.0, -th[0, sl["axis_depth"]][0]])
        log["axis_z"].append(centre[2])
        log["eta"].append(float(waves.wave_elevation(comps, info["time"], centre[0], centre[1]))
                          if len(comps) else 0.0)
        log["bays"].append(rho * x[0, physical.BAYS])
        log["com"].append(mp[1:4])
        log["thrust"].append(x[0, physical.ROTORS])
        log["command"].append(sim.forces_from_action(np.clip(action, -1, 1))[0])
        if term or trunc:
            break
    out = {k: np.asarray(v) for k, v in log.items()}
    out["termination"] = np.array(TERMINATION_REASONS[info["termination"]])
    return out


def plot(log: dict[str, np.ndarray], title: str, out: Path) -> None:
    t = log["t"]
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    ax[0].plot(t, log["axis_z"], label="hull axis height")
    ax[0].plot(t, log["eta"], label="wave surface above it")
    ax[0].plot(t, log["z"], "--", label="dry centre of mass (tracked point)")
    ax[0].set_ylabel("height [m]")
    ax[1].plot(t, log["bays"][:, 0], label="front bay")
    ax[1].plot(t, log["bays"][:, 1], label="rear bay")
    ax[1].set_ylabel("water [kg]")
    ax[2].plot(t, 100 * log["com"][:, 0], label="c_x (= -arm change)")
    ax[2].plot(t, 100 * log["com"][:, 2], label="c_z")
    ax[2].set_ylabel("CoM shift [cm]")
    for i in range(4):
        ax[3].plot(t, log["thrust"][:, i], label=f"rotor {i + 1}")
    ax[3].set_ylabel("rotor force [N]")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8, loc="best")
    ax[0].set_title(title)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_save(out, lambda tmp: fig.savefig(tmp, dpi=110))
    plt.close(fig)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", default="pid")
    p.add_argument("--scenario", default="physical-sea-state-1", choices=sorted(PHYSICAL_SCENARIOS))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--out", type=Path, default=Path("docs/water_exit.png"))
    args = p.parse_args()
    log = record(args.policy, args.scenario, args.seed, args.seconds)
    plot(log, f"{args.policy} on {args.scenario}, seed {args.seed} "
              f"(end: {log['termination']})", args.out)
    i = np.argmax(log["axis_z"] - log["eta"] > hauq_env.HullParams().radius)
    print(f"hull clear of the surface at t = {log['t'][i]:.2f} s; water left at 2 s: "
          f"{log['bays'][np.searchsorted(log['t'], 2.0) - 1].sum():.3f} kg; wrote {args.out}")


if __name__ == "__main__":
    main()
