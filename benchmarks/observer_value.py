"""Where the disturbance observer matters: DOB with and without its observer on the
``uneven-drainage`` scenario, with the default attitude gains and with a softer
attitude loop (as a slower actuator would force).

    python benchmarks/observer_value.py [--episodes 100]

Prints a Markdown table of mean [95 % CI] per variant (evaluation protocol of
``hauq_env/evaluation/``, the same seeds for every variant).
"""

from __future__ import annotations

import argparse

from baselines import DOBController, DOBGains, NominalModel
from hauq_env.evaluation import evaluate_policy, summarize

METRICS = ("success", "max_lateral_drift_m", "steady_state_error_m", "gust_peak_deviation_m",
           "max_tilt_rad", "observer_error_rms_x", "observer_error_rms_y")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--scenario", default="uneven-drainage")
    args = p.parse_args()
    if args.episodes < 1:
        p.error(f"--episodes={args.episodes} is outside the allowed range [1, inf)")
    model = NominalModel.from_scenario(args.scenario)
    variants = {
        "a1 = a2 = 20 (default)": {},
        "a1 = a2 = 20, no observer": {"use_observer": False},
        "a1 = a2 = 6": {"a1": 6.0, "a2": 6.0},
        "a1 = a2 = 6, no observer": {"a1": 6.0, "a2": 6.0, "use_observer": False},
    }
    rows = {}
    for name, kw in variants.items():
        r, _ = evaluate_policy(DOBController(model, DOBGains(**kw)), args.scenario,
                               args.episodes, 0)
        rows[name] = summarize(r)
    print(f"DOB on {args.scenario!r}, {args.episodes} episodes: mean [95 % CI]\n")
    print("| variant | " + " | ".join(METRICS) + " |")
    print("|---|" + "---|" * len(METRICS))
    for name, s in rows.items():
        cells = [f"{s[m]['mean']:.3g} [{s[m]['ci95'][0]:.3g}, {s[m]['ci95'][1]:.3g}]"
                 for m in METRICS]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
