"""A study's records for people and programs: ``trials.csv`` (one row a trial) and the
figure of value against trial."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

from hauq_env.fileio import atomic_save, atomic_write_text

__all__ = ["CSV_COLUMNS", "write_trials_csv", "plot_study", "figure_title", "report_study"]

#: trials.csv's columns before the parameters.
CSV_COLUMNS = ("number", "state", "value", "success_auc", "cpu_s_to_90", "timesteps_to_90",
               "final_success", "evaluations", "started", "duration_s")


def write_trials_csv(study: Any, path: Path) -> None:
    """Every trial of ``study``: :data:`CSV_COLUMNS`, then one column a parameter."""
    names = sorted({k for t in study.trials for k in t.params})
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow([*CSV_COLUMNS, *names])
    for t in study.trials:
        curve = t.user_attrs.get("curve") or []
        duration = (t.datetime_complete - t.datetime_start).total_seconds() if (
            t.datetime_complete and t.datetime_start) else ""
        auc = sum(r["success"] for r in curve) / len(curve) if curve else ""
        w.writerow([t.number, t.state.name, "" if t.value is None else f"{t.value:.4f}",
                    f"{auc:.4f}" if curve else "", _blank(t.user_attrs.get("cpu_s_to_90")),
                    _blank(t.user_attrs.get("timesteps_to_90")),
                    curve[-1]["success"] if curve else "", len(curve),
                    t.datetime_start.isoformat(timespec="seconds") if t.datetime_start else "",
                    f"{duration:.0f}" if duration != "" else "",
                    *[_blank(t.params.get(k)) for k in names]])
    atomic_write_text(path, buf.getvalue())


def _blank(value: Any) -> Any:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return value


def plot_study(study: Any, path: Path | str, title: str = "") -> Path:
    """Draw the study (atomically): each trial's value against its number (pruned trials
    at their last running score, the shipped file's trial 0 marked, the best so far as a
    line), and the held-out success curves of the shipped settings and the best five
    trials against CPU time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import optuna

    complete = optuna.trial.TrialState.COMPLETE
    pruned = optuna.trial.TrialState.PRUNED
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4))
    best, xs, ys = -math.inf, [], []
    for t in study.trials:
        if t.state == complete:
            ax.plot(t.number, t.value, "o", color="C0", ms=5)
            best = max(best, t.value)
        elif t.state == pruned and t.intermediate_values:
            last = t.intermediate_values[max(t.intermediate_values)]
            ax.plot(t.number, last, "x", color="C3", ms=5)
        if best > -math.inf:
            xs.append(t.number)
            ys.append(best)
    ax.step(xs, ys, where="post", color="k", lw=1, label="best so far")
    first = study.trials[0] if study.trials else None
    if first is not None and first.state == complete:
        ax.plot(first.number, first.value, "s", mfc="none", color="C2", ms=9,
                label="trial 0: the file it started from")
    ax.plot([], [], "o", color="C0", label="complete")
    ax.plot([], [], "x", color="C3", label="pruned (last running score)")
    ax.set_xlabel("trial")
    ax.set_ylabel("score (area under held-out success, + tie-breaker)")
    ax.legend(fontsize=8)
    done = sorted((t for t in study.trials if t.state == complete),
                  key=lambda t: t.value, reverse=True)
    shown = ([first] if first is not None and first.state == complete else []) + [
        t for t in done[:5] if first is None or t.number != first.number]
    for t in shown:
        curve = t.user_attrs.get("curve") or []
        bx.plot([r["cpu_s"] for r in curve], [r["success"] for r in curve], marker=".",
                label=f"trial {t.number} ({t.value:.2f})")
    bx.axhline(0.9, color="k", ls="--", lw=0.8)
    bx.set_xlabel("training CPU time [s]")
    bx.set_ylabel("held-out take-off success")
    bx.set_ylim(-0.02, 1.02)
    if shown:  # no complete trial yet: no curve to name
        bx.legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    atomic_save(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)
    return Path(path)


def figure_title(algo: str, folder: Path, n_finished: int) -> str:
    """The figure's title: the learner, the ``n_finished`` trials and the study's budget
    (from ``study.json``; the folder's name where that is missing)."""
    import json

    from tuning.layout import STUDY

    try:
        s = json.loads((folder / STUDY).read_text())
        return (f"{algo} tuning study: {n_finished} trials of {s['budget_s']:.0f} CPU s "
                f"on {s['scenario']}, held-out success every {s['every_s']:.0f} CPU s")
    except (OSError, ValueError, KeyError, TypeError):
        return f"{algo}: {folder.name}"


def report_study(algo: str, folder: Path) -> list[str]:
    """Write ``trials.csv`` and the figure of the study in ``folder`` from its journal;
    returns lines for people: the trials by state, then the best five complete ones."""
    import optuna

    from tuning.layout import FIGURE, TRIALS_CSV
    from tuning.study import finished, load_study

    study = load_study(folder, algo)
    write_trials_csv(study, folder / TRIALS_CSV)
    plot_study(study, folder / FIGURE, title=figure_title(algo, folder, finished(study)))
    states = [t.state for t in study.trials]
    counts = ", ".join(f"{states.count(s)} {s.name.lower()}" for s in optuna.trial.TrialState
                       if states.count(s))
    lines = [f"{folder}: {len(states)} trials ({counts}); wrote {TRIALS_CSV} and {FIGURE}"]
    done = sorted((t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE),
                  key=lambda t: t.value, reverse=True)
    for t in done[:5]:
        cpu = t.user_attrs.get("cpu_s_to_90")
        lines.append(f"trial {t.number}: {t.value:.3f}; 90 % at "
                     f"{'-' if cpu is None else f'{cpu:.0f} CPU s'}; {t.params}")
    return lines
