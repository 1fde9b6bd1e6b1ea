"""The two kinds of work of a sweep, as plain functions of a resolved spec and the output
folder: train one trial, evaluate one policy on one test scenario. The Ray runner
(:mod:`sweeps.runner`) calls them inside its workers; they are as happy to run
in-process (the tests do both).

Layout under the output folder::

    trials/<trial id>/            a train.py run folder, plus
        trial.json                written last: id, hash, timesteps, attempts, the wall time
                                  of the last attempt (evaluations.csv has the run's clock)
    trials/.<trial id>.attempts   how many times the trial was started
    trials/.<trial id>.worker     host and process id of its latest attempt
    evaluations/<evaluation id>/  written as a whole (staged, then renamed)
        episodes.csv              one row per test episode: policy, trial, algo, scenario,
                                  then evaluate.py's columns (episode, seed, metrics,
                                  scenario parameters; hauq_env.evaluation.results)
        result.json               id, hash, policy, episodes, wall time, the model flown

Each function returns at once if its result exists with the same hash, resumes a trial
from its newest complete checkpoint, and raises :class:`StaleResultError` for a result
whose hash differs (the suite changed what it means).
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import time
from pathlib import Path
from typing import Any

from agents.run_folder import CHECKPOINTS, FINAL
from hauq_env.fileio import atomic_write_json, atomic_write_text, staged_folder
from sweeps.layout import (
    EPISODES,
    FLIGHT,
    RECORDS,
    StaleResultError,
    attempts_path,
    done_record,
    evaluation_dir,
    trial_dir,
    worker_path,
)

__all__ = ["run_trial", "run_evaluation", "trial_args", "set_threads"]

#: Test episodes flown per batch (memory: one batch of trajectories at a time).
EVAL_BATCH = 100


def set_threads(n: int = 1, algo: str | None = None) -> None:
    """One task = one CPU: numba's threads and, for algorithm ``algo``, its learning
    backend's (set in the worker itself, which Ray may reuse for several tasks; a
    controller's evaluation imports no learning library)."""
    import numba

    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    from agents.algorithms import ALGORITHMS

    if algo in ALGORITHMS:
        ALGORITHMS[algo].backend.set_threads(n)


def run_trial(trial: dict[str, Any], out: Path | str) -> dict[str, Any]:
    """Train one trial (or resume it), write ``trial.json``; return that record."""
    from agents.options import TrainArgs, command_line
    from agents.training import is_run_folder, train

    set_threads(1, trial["algo"])
    code_commit()  # of the code this worker loaded: before a later checkout can move HEAD
    folder = trial_dir(Path(out), trial["id"])
    record_path = folder / RECORDS["trials"]
    done = done_record("trials", trial, Path(out))
    if done is not None:
        return done
    attempts = _bump(attempts_path(Path(out), trial["id"]))
    atomic_write_text(worker_path(Path(out), trial["id"]),
                      f"{os.uname().nodename} {os.getpid()}\n")
    t0 = time.time()
    if folder.exists() and not is_run_folder(folder):
        shutil.rmtree(folder)  # an attempt killed before train.py wrote its run files
    if is_run_folder(folder) and _newest(folder / CHECKPOINTS) is not None:
        final = _newest(folder / FINAL)
        if final is None or final[1] < trial["timesteps"]:
            args = TrainArgs(trial["algo"], total_timesteps=trial["timesteps"],
                             resume=str(folder), progress=False)
            train(args, argv=command_line(args))
    else:
        _check_hyperparams(trial)
        args = trial_args(trial, folder)
        train(args, argv=command_line(args))
    final, timesteps = _newest(folder / FINAL)
    record = {"id": trial["id"], "hash": trial["hash"], "status": "done",
              "timesteps": timesteps, "final_model": str(final.relative_to(folder)),
              "attempts": attempts,
              "wall_time_s": round(time.time() - t0, 1), **_provenance()}
    atomic_write_json(record_path, record)
    return record


def _check_hyperparams(trial: dict[str, Any]) -> None:
    """Raise :class:`StaleResultError` unless the hyperparameter file this worker reads
    (train.py's) still gives the trial's resolved hyperparameters, which its hash covers:
    a file edited after the suite was resolved, or another version of it on a cluster node,
    would otherwise train something the hash does not name."""
    from agents.config import apply_overrides, load_hyperparams
    from hauq_env import ENV_ID

    here = apply_overrides(load_hyperparams(trial["algo"], ENV_ID), list(trial["overrides"]))
    if json.loads(json.dumps(here)) != trial["hyperparams"]:
        raise StaleResultError(
            f"trial {trial['id']}: agents/hyperparams/{trial['algo']}.yml on "
            f"{os.uname().nodename} differs from the hyperparameters the suite was resolved "
            "with; start sweep.py run again (it resolves the suite anew)")


def _provenance() -> dict[str, Any]:
    """Where and when a task ran: host, processor, the Ray cluster's CPUs, the git commit
    of the code, the UTC time it finished."""
    from cluster.instance import cluster_cpus
    from hauq_env.provenance import machine

    here = machine()
    return {"host": here["host"], "processor": here["processor"],
            "cluster_cpus": cluster_cpus(), "git_commit": code_commit(),
            "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}


@functools.cache
def code_commit() -> str | None:
    """The git commit checked out when this process first ran a task (Ray reuses worker
    processes, which keep the modules they imported then), ``+dirty`` if files differed."""
    from hauq_env.provenance import git_commit

    return git_commit()


def trial_args(trial: dict[str, Any], folder: Path) -> Any:
    """The :class:`agents.options.TrainArgs` that train ``trial`` into ``folder`` (one
    torch thread, no progress bar, the folder started anew)."""
    from agents.options import TrainArgs

    return TrainArgs(trial["algo"], total_timesteps=trial["timesteps"], seed=trial["seed"],
                     scenario=trial["scenario"], run_dir=str(folder),
                     hyperparams=trial.get("hyperparams_file"),
                     set=list(trial["overrides"]), scenario_set=dict(trial["scenario_set"]),
                     eval_freq=trial["eval_freq"], eval_episodes=trial["eval_episodes"],
                     checkpoint_freq=trial["checkpoint_freq"], progress=False, force=True)


def _bump(path: Path) -> int:
    """Count one more attempt in ``path`` (a small text file) and return the count."""
    try:
        n = int(path.read_text().strip())
    except (OSError, ValueError):
        n = 0
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, f"{n + 1}\n")
    return n + 1


def _newest(slot: Path) -> tuple[Path, int] | None:
    """The newest complete bundle of a slot and its timesteps (``None``: none)."""
    from agents.bundle import newest_bundle, read_manifest

    try:
        folder, _ = newest_bundle(slot)
    except ValueError:
        return None
    return folder, int(read_manifest(folder)["timesteps"])


def run_evaluation(ev: dict[str, Any], out: Path | str) -> dict[str, Any]:
    """Fly one policy on one test scenario (the evaluate.py protocol), write its folder;
    return ``result.json``'s record."""

    import agents  # noqa: F401  (registers the learned policies)
    from agents.bundle import newest_bundle
    from baselines import NominalModel
    from baselines.registry import policy_spec
    from hauq_env.evaluation.disturbances import GUST_PROTOCOLS
    from hauq_env.evaluation.results import flight_csv_text, fly_episodes, write_episodes_csv
    from hauq_env.fileio import remove_partials
    from hauq_env.scenarios import make_scenario

    set_threads(1, ev["algo"])
    code_commit()  # of the code this worker loaded: before a later checkout can move HEAD
    out = Path(out)
    folder = evaluation_dir(out, ev["id"])
    done = done_record("evaluations", ev, out)
    if done is not None:
        return done
    remove_partials(folder)
    scenario = make_scenario(ev["scenario"])
    model = NominalModel.from_scenario(scenario)
    spec = policy_spec(ev["algo"])
    flown = None
    if ev["trial"] is not None:
        final, _ = newest_bundle(trial_dir(out, ev["trial"]) / FINAL)
        flown = str(final.relative_to(out))
        policy = spec(model, seed=ev["seed"], path=final)
    else:
        policy = spec(model, seed=ev["seed"])
    t0 = time.time()
    results = fly_episodes(policy, scenario, ev["episodes"], ev["seed"],
                           GUST_PROTOCOLS[ev["gust"]], batch_size=EVAL_BATCH, keep_runs=True)
    wall = time.time() - t0
    keys = {"trial": ev["trial"] or "", "algo": ev["algo"], "scenario": ev["scenario"]}
    record = {"id": ev["id"], "hash": ev["hash"], "status": "done", "policy": ev["policy"],
              "trial": ev["trial"], "algo": ev["algo"], "scenario": ev["scenario"],
              "episodes": ev["episodes"], "seed": ev["seed"], "gust": ev["gust"],
              "model": flown, "wall_time_s": round(wall, 2), **_provenance()}
    with staged_folder(folder, replace=True) as stage:
        write_episodes_csv(stage / EPISODES, {ev["policy"]: results}, {ev["policy"]: keys})
        # the first test episode, without and with the gust: the report's flight pictures
        atomic_write_text(stage / FLIGHT, flight_csv_text(
            {r: results.runs[r] for r in ("base", "gust") if r in results.runs}))
        atomic_write_json(stage / RECORDS["evaluations"], record)
    return record
