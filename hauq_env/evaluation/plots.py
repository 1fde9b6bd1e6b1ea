"""Figures of an evaluation (PNG, matplotlib's Agg backend: no display needed).

One episode per policy, after the paper's Section 3: Figure 2 (position and
velocity), Figure 3 (attitude against its command), Figures 4-5 (the observer's
disturbance estimate against the true lumped torque), Figure 6 (rotor forces),
Figure 7 (3-D trajectory); box plots of the main metrics across policies; and
heat maps of the wind-gust test grid.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hauq_env.evaluation.metrics import METRIC_UNITS, Trajectory
from hauq_env.fileio import atomic_save

__all__ = ["episode_figures", "metric_boxplots", "gust_grid_heatmaps", "save_figure",
           "BOXPLOT_METRICS"]

BOXPLOT_METRICS = (
    "settle_time_s",
    "overshoot_pct",
    "steady_state_error_m",
    "max_lateral_drift_m",
    "control_effort",
    "gust_peak_deviation_m",
    "disturbance_rejection_ratio",
    "rms_position_error_m",
)


#: Height of the strip a figure's note takes at its foot [inches].
NOTE_HEIGHT = 0.22


def save_figure(fig, path: Path, dpi: int = 110, note: str | None = None) -> Path:
    """Lay out, write atomically (PNG) and close a figure; returns ``path``.

    Args:
        note: a line printed small at the figure's foot, below the axes, and kept in the
            PNG's ``Description`` text field (where and when the figure's data were made).
    """
    if note is None:
        fig.tight_layout()
        metadata = None
    else:
        foot = NOTE_HEIGHT / fig.get_figheight()
        fig.tight_layout(rect=(0.0, foot, 1.0, 1.0))
        fig.text(0.005, foot / 2, note, fontsize=7, color="0.35", ha="left", va="center",
                 parse_math=False)  # a "$" in a name is text
        metadata = {"Description": note}
    atomic_save(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png", metadata=metadata))
    plt.close(fig)
    return path


def episode_figures(traj: Trajectory, policy: str, out_dir: Path) -> list[Path]:
    """Write the per-episode figures of one policy; returns their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    t = traj.time
    paths = []
    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    for k, name in enumerate("xyz"):
        axes[0, k].plot(t, traj.position[:, k], label=name)
        axes[0, k].axhline(traj.target[k], color="k", lw=0.8, ls="--", label="target")
        axes[0, k].set_ylabel(f"{name} [m]")
        axes[1, k].plot(t, traj.velocity[:, k])
        axes[1, k].set_ylabel(f"v{name} [m/s]")
        axes[1, k].set_xlabel("t [s]")
    axes[0, 0].legend()
    fig.suptitle(f"{policy}: position and velocity (paper Fig. 2)")
    paths.append(save_figure(fig, out_dir / f"{policy}_fig2_position.png"))

    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    for k, name in enumerate(("roll", "pitch", "yaw")):
        axes[0, k].plot(t, traj.attitude[:, k], label="attitude")
        if traj.attitude_command is not None:
            axes[0, k].plot(t, traj.attitude_command[:, k], ls="--", label="command")
        axes[0, k].set_ylabel(f"{name} [rad]")
        axes[1, k].plot(t, traj.body_rates[:, k])
        axes[1, k].set_ylabel(f"body rate {'pqr'[k]} [rad/s]")
        axes[1, k].set_xlabel("t [s]")
    axes[0, 0].legend()
    fig.suptitle(f"{policy}: attitude and command, body rates (paper Fig. 3)")
    paths.append(save_figure(fig, out_dir / f"{policy}_fig3_attitude.png"))

    if traj.disturbance_estimate is not None:
        fig, axes = plt.subplots(1, 3, figsize=(12, 3.5), sharex=True)
        for k, name in enumerate("xyz"):
            axes[k].plot(t, traj.disturbance[:, 3 + k], label="true lumped torque")
            axes[k].plot(t, traj.disturbance_estimate[:, k], ls="--", label="estimate")
            axes[k].set_ylabel(f"torque {name} [N m]")
            axes[k].set_xlabel("t [s]")
        axes[0].legend()
        fig.suptitle(f"{policy}: disturbance estimate against the truth (paper Figs. 4-5)")
        paths.append(save_figure(fig, out_dir / f"{policy}_fig4_observer.png"))

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for k in range(4):
        ax.plot(t, traj.rotor_forces[:, k], label=f"F{k + 1}")
    ax.axhline(traj.max_rotor_force, color="k", lw=0.8, ls="--", label="F_max")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("rotor force [N]")
    ax.legend(ncol=5, fontsize=8)
    ax.set_title(f"{policy}: rotor forces (paper Fig. 6)")
    paths.append(save_figure(fig, out_dir / f"{policy}_fig6_rotors.png"))

    fig = plt.figure(figsize=(5.5, 5))
    ax = fig.add_subplot(projection="3d")
    p = np.vstack([traj.start, traj.position])
    ax.plot(p[:, 0], p[:, 1], p[:, 2])
    ax.scatter(*traj.start, color="g", label="start")
    ax.scatter(*traj.target, color="r", label="target")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend()
    ax.set_title(f"{policy}: trajectory (paper Fig. 7)")
    paths.append(save_figure(fig, out_dir / f"{policy}_fig7_trajectory.png"))
    return paths


def metric_boxplots(rows: dict[str, list[dict[str, float]]], path: Path) -> Path:
    """Box plots of :data:`BOXPLOT_METRICS` across policies (NaNs dropped)."""
    names = list(rows)
    fig, axes = plt.subplots(2, 4, figsize=(15, 7))
    for ax, metric in zip(axes.ravel(), BOXPLOT_METRICS, strict=True):
        data = []
        for n in names:
            v = np.array([r.get(metric, np.nan) for r in rows[n]], dtype=float)
            data.append(v[~np.isnan(v)])
        ax.boxplot(data, tick_labels=names)
        ax.set_title(f"{metric} [{METRIC_UNITS[metric]}]", fontsize=9)
        ax.tick_params(axis="x", labelrotation=30, labelsize=8)
    fig.suptitle("metrics across policies (NaN episodes dropped)")
    return save_figure(fig, path)


def gust_grid_heatmaps(rows: dict[str, list[dict]], path: Path) -> Path:
    """Mean peak deviation [mm] of every wind-gust grid cell (rise time x peak speed),
    one row of panels per policy, one panel per axis; cells where a run crashed are
    marked with the crash share.

    Args:
        rows: policy -> rows of :func:`hauq_env.evaluation.evaluate_gust_grid`.
    """
    names = list(rows)
    axes_labels = list(dict.fromkeys(r["axis"] for r in rows[names[0]]))
    speeds = sorted({r["speed_m_s"] for r in rows[names[0]]})
    durations = sorted({r["duration_s"] for r in rows[names[0]]})
    peak = np.full((len(names), len(axes_labels), len(speeds), len(durations)), np.nan)
    crash = np.zeros_like(peak)
    for p, n in enumerate(names):
        for r in rows[n]:
            idx = (p, axes_labels.index(r["axis"]), speeds.index(r["speed_m_s"]),
                   durations.index(r["duration_s"]))
            peak[idx] = 1000.0 * r["gust_peak_deviation_m"]
            crash[idx] = r["gust_crashed"]
    vmax = np.nanmax(peak) if np.isfinite(peak).any() else 1.0
    fig, axs = plt.subplots(len(names), len(axes_labels), squeeze=False, layout="constrained",
                            figsize=(3.6 * len(axes_labels), 2.9 * len(names)))
    for p, n in enumerate(names):
        for a, label in enumerate(axes_labels):
            ax = axs[p, a]
            im = ax.imshow(peak[p, a], origin="lower", cmap="viridis", vmin=0.0, vmax=vmax,
                           aspect="auto")
            for i in range(len(speeds)):
                for j in range(len(durations)):
                    txt = f"{peak[p, a, i, j]:.1f}"
                    if crash[p, a, i, j] > 0:
                        txt += f"\ncrash {crash[p, a, i, j]:.0%}"
                    ax.text(j, i, txt, ha="center", va="center", fontsize=7, color="w")
            ax.set_xticks(range(len(durations)), [f"{d:g}" for d in durations])
            ax.set_yticks(range(len(speeds)), [f"{v:g}" for v in speeds])
            ax.set_xlabel("rise time T_g [s]", fontsize=8)
            ax.set_ylabel("V_m [m/s]", fontsize=8)
            ax.set_title(f"{n}: gust along {label}", fontsize=9)
    fig.colorbar(im, ax=axs, shrink=0.8, label="mean peak deviation [mm]")
    fig.suptitle("1-cosine wind gusts (step form)")
    atomic_save(path, lambda tmp: fig.savefig(tmp, dpi=110))
    plt.close(fig)
    return path
