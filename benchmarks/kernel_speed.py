"""The compiled physics against the paper model's, measured in the same run.

    python benchmarks/kernel_speed.py                  # table + ratios
    python benchmarks/kernel_speed.py --json out.json  # also machine-readable

For ``randomized`` (paper mode, the reference), ``physical`` and ``physical-sea-state-2``
at N = 256: the RK4 integration of one control step (5 sub-steps, 20 derivative
evaluations; serial kernel) from the episodes' start states, hull in the water, and from
the same states 5 m higher, hull in the air; and the env's fused control step (serial
and on numba's thread pool) after 20 steps of constant action. Each figure is the best
of ``--repeats`` timings, in µs per env; ratios are against the paper model's figure of
the same row. Where ``env_throughput.py`` measures what a user sees, this isolates the
compiled code from the Python around it.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import hauq_env  # noqa: F401
from hauq_env.envs.fused import step_kernel
from hauq_env.fileio import atomic_write_json
from hauq_env.sim import paper, physical

SCENARIOS = ("randomized", "physical", "physical-sea-state-2")
N = 256
#: Each model's batched integrator (the kernel its fused step's loop body comes from).
INTEGRATORS = {"paper": paper.integrate, "physical": physical.integrate}


def _best(fn, repeats: int) -> float:
    fn()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best / N * 1e6


def measure(scenario: str, repeats: int) -> dict[str, float]:
    """µs per env of each case for one scenario."""
    envs = gym.make_vec("HAUQTakeoff-v0", num_envs=N, vectorization_mode="vector_entry_point",
                        scenario=scenario)
    envs.reset(seed=0)
    sim = envs.unwrapped.sim
    m = sim.model
    forces = np.full((N, 4), 0.5 * sim.vehicle.max_rotor_force)
    noise = np.zeros((N, m.noise_dim))
    out = {}
    for case, lift in (("integrate, in the water", 0.0), ("integrate, in the air", 5.0)):
        x = sim.state.copy()
        x[:, 2] += lift
        out[case] = _best(lambda x=x: INTEGRATORS[m.name](sim.time, x, forces, sim.theta,
                                                          noise, sim._h, sim._n_sub), repeats)
    action = np.zeros((N, 4), dtype=np.float32)
    for _ in range(20):
        envs.step(action)
    for case, parallel in (("fused step, serial", False), ("fused step, threads", True)):
        kernel = step_kernel(m, parallel)

        def step(kernel=kernel) -> None:
            kernel(sim.time, sim.state, action.astype(np.float64), sim.theta, sim._noise,
                   sim._noise_pos.copy(), sim._h, sim._n_sub, sim.timing.control_dt,
                   sim.vehicle.max_rotor_force, sim.target, sim.prev_action, sim._reward_w,
                   sim._limits, sim._obs_high, True)

        out[case] = _best(step, repeats)
    envs.close()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20, help="timings per case (best kept)")
    parser.add_argument("--json", type=str, default=None, help="write results to this file")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats={args.repeats} must be >= 1")
    results = {s: measure(s, args.repeats) for s in SCENARIOS}
    ref = results["randomized"]
    print(f"{'case':26s}" + "".join(f"{s:>24s}" for s in SCENARIOS))
    for case in ref:
        print(f"{case:26s}" + "".join(
            f"{results[s][case]:>12.2f} us ({results[s][case] / ref[case]:5.1f}x)"
            for s in SCENARIOS))
    print("(us per env; x: against randomized, the paper model, in the same run)")
    if args.json:
        atomic_write_json(args.json, {"n_envs": N, "us_per_env": results})


if __name__ == "__main__":
    main()
