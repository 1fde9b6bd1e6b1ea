"""How accurate the physical mode's RK4 sub-step is: open-loop water exits against a
converged reference.

    python benchmarks/integrator_accuracy.py                 # 2 ms and 1 ms, ten profiles
    python benchmarks/integrator_accuracy.py --json out.json

Ten rotor-command profiles of 1.2-6 s on ``physical-calm`` (the hull starts submerged with
full bays, rises through the surface, drains and flies; constant, ramped, stepped,
oscillating, pitching, rolling and yawing commands) are integrated with the env's RK4 at
each sub-step (forces held over each 10 ms control step, as the env holds them) and with
scipy's DOP853 at ``rtol 1e-11, atol 1e-13`` over the same control steps. Printed: per
profile and sub-step the largest position difference over the trajectory [m] and its time,
and the largest over all profiles.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from hauq_env.fileio import atomic_write_json
from hauq_env.scenarios import make_scenario
from hauq_env.scenarios.physical import PHYSICAL_VEHICLE
from hauq_env.sim import physical

CONTROL_DT = 0.01
#: name -> (duration [s], rotor forces [N] (4,) at time t [s]).
PROFILES: dict[str, tuple[float, Callable[[float], np.ndarray]]] = {
    "constant, pitching": (1.2, lambda t: np.array([25.0, 25.5, 24.0, 23.5])),
    "collective 24 N": (3.0, lambda t: np.full(4, 24.0)),
    "collective 26 N": (2.0, lambda t: np.full(4, 26.0)),
    "ramp 20 -> 28 N": (3.0, lambda t: np.full(4, 20.0 + 8.0 * t / 3.0)),
    "step 30 -> 22 N": (3.0, lambda t: np.full(4, 30.0 if t < 0.5 else 22.0)),
    "front heavy": (2.0, lambda t: np.array([26.0, 26.0, 24.0, 24.0])),
    "rolling": (2.0, lambda t: np.array([25.5, 24.5, 24.5, 25.5])),
    "oscillating": (4.0, lambda t: np.full(4, 24.0 + 2.0 * math.sin(2.0 * math.pi * t))),
    "yawing": (3.0, lambda t: np.array([25.5, 24.5, 25.5, 24.5])),
    "slow climb": (6.0, lambda t: np.full(4, 23.5)),
}
SUBSTEPS = (0.002, 0.001)


def _episode() -> tuple[np.ndarray, np.ndarray]:
    draw = make_scenario("physical-calm").sample(PHYSICAL_VEHICLE, [np.random.default_rng(0)])
    return draw.theta, draw.state


def trajectories(duration: float, force: Callable[[float], np.ndarray], h: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(steps + 1, 3)`` of RK4 at sub-step ``h`` and of the reference."""
    theta, x0 = _episode()
    noise = np.zeros((1, physical.NOISE_DIM))
    steps = round(duration / CONTROL_DT)
    n_sub = round(CONTROL_DT / h)
    t, x = np.zeros(1), x0.copy()
    rk4, ref = [x0[0, :3].copy()], [x0[0, :3].copy()]
    y = x0[0].copy()
    for k in range(steps):
        f = force(k * CONTROL_DT)[None, :]
        x = physical.integrate(t, x, f, theta, noise, h, n_sub)
        t = t + CONTROL_DT
        rk4.append(x[0, :3].copy())

        def rhs(tt: float, yy: np.ndarray, f: np.ndarray = f) -> np.ndarray:
            return physical.state_derivative(np.array([tt]), yy[None, :], f, theta, noise)[0]

        sol = solve_ivp(rhs, (k * CONTROL_DT, (k + 1) * CONTROL_DT), y, method="DOP853",
                        rtol=1e-11, atol=1e-13)
        y = sol.y[:, -1]
        y[physical.QUAT] /= np.linalg.norm(y[physical.QUAT])
        ref.append(y[:3].copy())
    return np.array(rk4), np.array(ref)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", default=None, help="also write the figures to this file")
    args = p.parse_args()
    out: dict[str, dict[str, float]] = {}
    t0 = time.perf_counter()
    for name, (duration, force) in PROFILES.items():
        row = {}
        for h in SUBSTEPS:
            rk4, ref = trajectories(duration, force, h)
            err = np.linalg.norm(rk4 - ref, axis=1)
            row[f"{h * 1000:g} ms"] = float(err.max())
            row[f"{h * 1000:g} ms at [s]"] = float(err.argmax() * CONTROL_DT)
        row["end height [m]"] = float(ref[-1, 2])
        out[name] = row
        cells = "  ".join(f"{h * 1000:g} ms {row[f'{h * 1000:g} ms']:.2e} m"
                          for h in SUBSTEPS)
        print(f"{name:<20} {duration:4.1f} s  {cells}  (ends at z = {ref[-1, 2]:+.2f} m)")
    worst = {f"{h * 1000:g} ms": max(r[f"{h * 1000:g} ms"] for r in out.values())
             for h in SUBSTEPS}
    print("largest position difference: " + ", ".join(f"{k} {v:.2e} m"
                                                      for k, v in worst.items())
          + f" ({time.perf_counter() - t0:.0f} s)")
    if args.json:
        atomic_write_json(args.json, {"profiles": out, "worst": worst})


if __name__ == "__main__":
    main()
