"""Run a benchmark suite (training seeds x algorithms x scenarios, then every model and
controller on the same held-out test episodes) on Ray, and show where it stands.

    python sweep.py run suites/smoke.yml --out results/smoke
    python sweep.py run suites/standard.yml --out results/standard --address auto
    python sweep.py status results/standard   # done / running / failed, and the time left
    python sweep.py report results/standard   # recompute report.md / report.html / results.json
    python sweep.py report results/standard --to docs/results/standard   # a summary copy

``run`` starts a local Ray instance bound to 127.0.0.1 (or joins ``--address``), skips
every trial and evaluation already done, resumes interrupted trials from their newest
checkpoint, retries tasks whose worker died, and records failures without stopping the
others. A suite that changed what a finished result means is refused (``--force``
discards such results). Suite files: ``sweeps/suite.py``; output layout:
``sweeps/jobs.py`` and ``docs/scaling.md``. Bad input exits with status 2 and one
line; Ctrl-C (status 130) or SIGTERM (143) stops the run with one line, finished results
kept, and the same command resumes.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import sys
import time
from pathlib import Path

if __name__ == "__main__":  # a signal during the imports below (seconds) is one line
    from programs.cli import quiet_start

    quiet_start("sweep.py")

from hauq_env.extras import MissingExtraError, require
from hauq_env.fileio import (
    FolderLock,
    LockedError,
    atomic_write_json,
    atomic_write_text,
    unwritable_reason,
)
from hauq_env.interrupts import is_interrupt
from programs.cli import started
from sweeps.layout import (
    MANIFEST,
    RESOLVED,
    SUITE,
    StaleResultError,
    attempts_path,
    done_record,
    read_done,
    read_resolved,
    task_records,
    worker_path,
)
from sweeps.status import STATES, sweep_status


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sweep.py", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run (or resume) a suite")
    run.add_argument("suite", type=Path, help="suite file (YAML), e.g. suites/smoke.yml")
    run.add_argument("--out", type=_folder, required=True,
                     help="output folder: new, empty, or a sweep's own (resumed)")
    run.add_argument("--address", default=None,
                     help="Ray cluster to join ('auto' or host:port); default: a local "
                          "instance on 127.0.0.1, shut down at the end")
    run.add_argument("--num-cpus", type=int, default=None,
                     help="CPUs of the local instance (default: all)")
    run.add_argument("--force", action="store_true",
                     help="discard finished results the suite now means otherwise")
    st = sub.add_parser("status", help="trials and evaluations done / running / failed")
    st.add_argument("out", type=Path, help="output folder of a run")
    st.add_argument("--json", action="store_true", help="print the states as JSON")
    st.add_argument("--all", action="store_true",
                    help="also list the pending tasks (default: counted only)")
    st.add_argument("--cpus", type=int, default=None,
                    help="CPUs to estimate the time left for (default: those of the Ray "
                         "instance the newest finished task ran on)")
    rp = sub.add_parser("report", help="recompute the report from the folder's files")
    rp.add_argument("out", type=Path, help="output folder of a run")
    rp.add_argument("--reps", type=int, default=2000, help="bootstrap replications")
    rp.add_argument("--to", type=Path, default=None, metavar="DEST",
                    help="write a summary copy there instead (report.md, report.html, "
                         "results.json, runs.csv, figures/, suite.yml; no per-episode table, "
                         "no run folders): an empty folder or an earlier summary of the same "
                         "suite")
    return p


def is_sweep_folder(out: Path) -> bool:
    """Whether ``sweep.py run`` may write into ``out``: absent, empty (but its lock), or a
    sweep's own (its suite file or resolved suite, the first files a run writes)."""
    if not out.is_dir():
        return True
    if (out / RESOLVED).is_file() or (out / SUITE).is_file():
        return True
    return all(p.name == ".lock" for p in out.iterdir())


#: Most bootstrap replications of a report (memory: reps x runs x scenarios numbers).
MAX_REPS = 100_000


def _folder(text: str) -> Path:
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} is empty; give a folder")
    return Path(text)


def main(argv: list[str] | None = None) -> int:
    started()
    parser = _parser()
    args = parser.parse_args(argv)
    _RECEIVED.clear()
    previous = signal.signal(signal.SIGTERM, _terminated)
    try:
        if args.command == "status":
            try:
                return _status(parser, args)
            except BrokenPipeError:  # the reader (e.g. head) stopped early: not an error
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
                return 0
        if args.command == "report":
            return _report(parser, args)
        return _run(parser, args, sys.argv[1:] if argv is None else argv)
    except (KeyboardInterrupt, SystemError) as exc:  # SystemError: Ctrl-C inside numba
        if not is_interrupt(exc):
            raise
        term = _RECEIVED.setdefault("signum", signal.SIGINT) == signal.SIGTERM
        said = {"run": f"finished results are kept in {args.out}; run the same command to "
                       "resume",
                "report": "every file is written whole: each is the old or the new one",
                "status": "nothing was written"}[args.command]
        print(f"sweep.py: {'SIGTERM' if term else 'interrupted'}; {said}", file=sys.stderr)
        return 128 + (signal.SIGTERM if term else signal.SIGINT)
    finally:
        signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)


#: The signal that stopped the run, remembered by the handler: Ray's blocking calls
#: re-raise a handler's exception as a plain KeyboardInterrupt.
_RECEIVED: dict[str, int] = {}


def _terminated(signum: int, frame: object) -> None:
    """SIGTERM (a scheduler or ``kill`` stopping the run): handled as Ctrl-C is."""
    _RECEIVED["signum"] = signum
    raise KeyboardInterrupt


def _status(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from sweeps.cost import measure, newest_cpus, time_left

    if args.cpus is not None and args.cpus < 1:
        parser.error(f"--cpus={args.cpus} must be >= 1")
    try:
        states = sweep_status(args.out)
    except ValueError as exc:
        parser.error(str(exc))
    cost = measure(args.out)
    cpus = args.cpus or newest_cpus(cost) or os.cpu_count() or 1
    left = {**time_left(args.out, cost, cpus), "cpus": cpus}
    if args.json:
        print(json.dumps({**states, "time_left": left}, indent=2))
        return 0
    for kind in ("trials", "evaluations"):
        counts = {s: sum(1 for v in states[kind].values() if v == s) for s in STATES}
        line = ", ".join(f"{n} {s}" for s, n in counts.items() if n)
        print(f"{kind}: {len(states[kind])} ({line or 'none'})")
        for task_id, state in states[kind].items():
            if state != "done" and (state != "pending" or args.all):
                reason = states["reasons"].get(task_id)
                print(f"  {state:<11} {task_id}" + (f"  ({reason})" if reason else ""))
    if left["unknown"] and left["cpu_seconds"] == 0:
        print("time left: unknown until a task of each kind has finished "
              f"({', '.join(left['unknown'])})")
    elif left["cpu_seconds"] > 0 or left["unknown"]:
        bound = "at least" if left["unknown"] else "about"
        print(f"time left: {bound} {_hours(left['wall_seconds'])} on {cpus} CPUs "
              f"({_hours(left['cpu_seconds'])} of CPU time, from the finished tasks' "
              "durations" + (f"; without {', '.join(left['unknown'])}: nothing of theirs "
                             "finished to estimate by" if left["unknown"] else "") + ")")
    return 0


def _hours(seconds: float) -> str:
    if seconds >= 3600:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 60:.0f} min" if seconds >= 60 else f"{seconds:.0f} s"


def _require(parser: argparse.ArgumentParser, command: str, *extras: str) -> None:
    """Exit 2 with the one-line hint if an extra ``command`` needs is not installed."""
    for extra in extras:
        try:
            require(extra, f"sweep.py {command}")
        except MissingExtraError as exc:
            parser.error(str(exc))


def _report(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    _require(parser, "report", "sweep")
    from sweeps.report import build_report

    if not 100 <= args.reps <= MAX_REPS:
        parser.error(f"--reps={args.reps} is outside the allowed range [100, {MAX_REPS}]")
    try:
        read_resolved(args.out)
    except ValueError as exc:
        parser.error(str(exc))
    elsewhere = args.to is not None and args.to.resolve() != args.out.resolve()
    if elsewhere:  # reads only complete records: no lock, so it works while a run goes on
        _check_summary_folder(parser, args.to, args.out)
        lock = None
    else:
        try:
            lock = FolderLock(args.out).acquire()
        except LockedError as exc:
            parser.error(f"{args.out}: {exc}; a summary elsewhere (--to DEST) can be "
                         "written meanwhile")
    try:
        build_report(args.out, reps=args.reps, to=args.to)
    except ValueError as exc:
        parser.error(str(exc))
    finally:
        if lock is not None:
            lock.release()
    dest = args.out if args.to is None else args.to
    print(f"report: {dest / 'report.html'} ({dest / 'results.json'})")
    return 0


def _check_summary_folder(parser: argparse.ArgumentParser, dest: Path, out: Path) -> None:
    """``--to`` must be a new or empty folder, or a summary of the same suite (which a
    new summary replaces file by file): nothing else is overwritten."""
    from sweeps.report import SCHEMA

    if dest.exists() and not dest.is_dir():
        parser.error(f"--to={dest} is a file; give a folder")
    if not dest.is_dir() or not any(dest.iterdir()) or dest.resolve() == out.resolve():
        return
    name = read_resolved(out)["name"]
    try:
        previous = json.loads((dest / "results.json").read_text())
    except (OSError, ValueError):
        parser.error(f"--to={dest} is a non-empty folder without a sweep summary; give an "
                     "empty folder")
    if previous.get("schema") != SCHEMA or previous.get("suite") != name:
        parser.error(f"--to={dest} holds the summary of sweep "
                     f"{previous.get('suite')!r}, not {name!r}; give another folder")


def _run(parser: argparse.ArgumentParser, args: argparse.Namespace, argv: list[str]) -> int:
    if args.num_cpus is not None and args.num_cpus < 1:
        parser.error(f"--num-cpus={args.num_cpus} must be >= 1")
    if args.address is not None and args.num_cpus is not None:
        parser.error("--num-cpus applies to the local instance; a cluster has its own CPUs")
    _require(parser, "run", "sweep", "train")
    from sweeps.suite import SuiteError, load_suite, resolve

    reason = unwritable_reason(args.out)
    if reason is not None:
        parser.error(f"--out {args.out} is not writable: {reason}")
    if not is_sweep_folder(args.out):
        parser.error(f"--out {args.out} is a folder with files of its own and no {RESOLVED}: "
                     "not a sweep's; give a new or empty folder")

    try:
        suite = load_suite(args.suite)
    except SuiteError as exc:
        parser.error(str(exc))
    resolved = resolve(suite)
    out: Path = args.out
    try:
        lock = FolderLock(out).acquire()
    except LockedError as exc:
        parser.error(f"--out {out}: {exc}")
    except OSError as exc:
        parser.error(f"--out {out} is not writable ({exc.strerror or exc})")
    try:
        return _run_locked(parser, args, argv, suite, resolved, out)
    finally:
        lock.release()


def _run_locked(parser, args, argv, suite, resolved, out: Path) -> int:
    from rich.console import Console

    from hauq_env.provenance import manifest
    from sweeps.runner import check_fresh, run_suite, start_ray, stop_ray, warm_kernels

    console = Console()
    previous = out / RESOLVED
    if previous.is_file():
        try:
            old = read_resolved(out)
        except ValueError as exc:
            if not args.force:
                parser.error(f"--out: {exc}; --force writes it anew from the suite")
            old = resolved
        if old.get("name") != resolved["name"] and not args.force:
            parser.error(f"--out {out} holds the sweep {old.get('name')!r}, not "
                         f"{resolved['name']!r}; use another --out or --force")
    try:
        check_fresh(resolved, out)
    except StaleResultError as exc:
        if not args.force:
            parser.error(str(exc))
        _discard_stale(resolved, out)
    atomic_write_text(out / SUITE, args.suite.read_text())
    atomic_write_json(out / RESOLVED, resolved)
    total = len(resolved["trials"]) + len(resolved["evaluations"])
    console.print(f"sweep {suite.name!r}: {len(resolved['trials'])} trials, "
                  f"{len(resolved['evaluations'])} evaluations -> {out}/")
    if all(done_record(kind, spec, out) is not None
           for kind, spec, _, _ in task_records(resolved, out)):
        console.print(f"0 run, {total} already done, 0 failed: nothing to run, Ray not started")
        return 0
    warm_kernels({t["scenario"] for t in resolved["trials"].values()}
                 | set(suite.test_scenarios))
    t0 = time.time()
    counts = {"done": 0, "skip": 0, "failed": 0}

    def on_event(kind: str, task_id: str, record) -> None:
        if kind == "start":
            return
        counts["done" if kind == "done" else kind] += 1
        n = sum(counts.values())
        console.print(f"[{n}/{total}] {kind:<6} {task_id}"
                      + (f" ({record['wall_time_s']:.1f} s)" if kind == "done" else ""))

    try:
        try:
            start_ray(args.address, args.num_cpus)
        except SystemExit as exc:  # Ray's own SIGTERM handler while it starts
            if exc.code != signal.SIGTERM:
                raise
            _RECEIVED["signum"] = signal.SIGTERM
            raise KeyboardInterrupt from None
        signal.signal(signal.SIGTERM, _terminated)  # again: Ray's start put its own in place
        import ray

        cpus = int(ray.cluster_resources().get("CPU", 0))
        status = run_suite(resolved, out, suite.retries, on_event)
    finally:
        stop_ray()
    wall = time.time() - t0
    failed = sorted(k for k, v in status.items() if v == "failed")
    this_run = {"command": " ".join(["python", "sweep.py", *argv]),
                "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t0)),
                "address": args.address or "local", "cpus": cpus,
                "wall_time_s": round(wall, 1), "ran": counts["done"],
                "failed": len(failed)}
    atomic_write_json(out / MANIFEST, manifest(
        ["sweep.py", *argv], suite=suite.name, cpus=cpus, wall_time_s=round(wall, 1),
        done=sum(v == "done" for v in status.values()), failed=failed,
        runs=[*_earlier_runs(out), this_run]))
    console.print(f"{counts['done']} run, {counts['skip']} already done, {len(failed)} failed "
                  f"in {wall:.1f} s on {cpus} CPUs")
    if any(v == "done" for k, v in status.items() if k in resolved["evaluations"]):
        from sweeps.report import build_report

        build_report(out)
        console.print(f"report: {out / 'report.html'}")
    for task_id in failed:
        console.print(f"  failed: {task_id} (python sweep.py status {out})")
    return 1 if failed else 0


def _earlier_runs(out: Path) -> list[dict]:
    """The ``runs`` of the folder's manifest: one entry per ``run`` that finished (an
    interrupted one leaves no entry; its tasks' records keep their times)."""
    try:
        return list(json.loads((out / MANIFEST).read_text()).get("runs", []))
    except (OSError, ValueError):
        return []


def _discard_stale(resolved, out: Path) -> None:
    """--force: remove the results whose hash is not the suite's, with a trial's attempt
    count and worker note (its next attempt is the first of a new trial)."""
    for kind, spec, folder, record in task_records(resolved, out):
        try:
            read_done(record, spec["hash"])
        except StaleResultError:
            shutil.rmtree(folder)
            if kind == "trials":
                attempts_path(out, spec["id"]).unlink(missing_ok=True)
                worker_path(out, spec["id"]).unlink(missing_ok=True)


if __name__ == "__main__":
    code = main()
    if _RECEIVED:  # a signal stopped the run: exit now, as Ray's own atexit handlers may
        sys.stdout.flush()  # abort the interpreter's shutdown when a signal reached them
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)
