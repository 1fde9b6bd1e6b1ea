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
import signal
import sys
import time

if __name__ == "__main__":  # a signal during the imports below (seconds) is one line
    from programs.cli import quiet_start

    quiet_start("sweep.py")

from hauq_env.extras import MissingExtraError, require
from hauq_env.fileio import FolderLock, LockedError, unwritable_reason
from hauq_env.interrupts import is_interrupt
from hauq_env.options import OptionError
from programs.cli import exit_code, fail, started
from sweeps.folder import is_sweep_folder, prepare_run, record_run, summary_refusal
from sweeps.layout import (
    REPORT_HTML,
    RESOLVED,
    RESULTS_JSON,
    StaleResultError,
    done_record,
    read_resolved,
    task_records,
)
from sweeps.options import COMMANDS, ReportArgs, RunArgs, StatusArgs
from sweeps.status import status_lines, sweep_status


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sweep.py", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    for name, (options, help) in COMMANDS.items():
        options.add_arguments(sub.add_parser(name, help=help))  # one flag per field
    return p


def main(argv: list[str] | None = None) -> int:
    started()
    parser = _parser()
    ns = parser.parse_args(argv)
    try:
        args = COMMANDS[ns.command][0].from_namespace(ns)
    except OptionError as exc:
        fail(parser, exc)
    _RECEIVED.clear()
    previous = signal.signal(signal.SIGTERM, _terminated)
    try:
        if ns.command == "status":
            try:
                return _status(parser, args)
            except BrokenPipeError:  # the reader (e.g. head) stopped early: not an error
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
                return 0
        if ns.command == "report":
            return _report(parser, args)
        return _run(parser, args, sys.argv[1:] if argv is None else argv)
    except (KeyboardInterrupt, SystemError) as exc:  # SystemError: Ctrl-C inside numba
        if not is_interrupt(exc):
            raise
        term = _RECEIVED.setdefault("signum", signal.SIGINT) == signal.SIGTERM
        said = {"run": f"finished results are kept in {args.out}; run the same command to "
                       "resume",
                "report": "every file is written whole: each is the old or the new one",
                "status": "nothing was written"}[ns.command]
        print(f"sweep.py: {'SIGTERM' if term else 'interrupted'}; {said}", file=sys.stderr)
        return exit_code(signal.SIGTERM if term else signal.SIGINT)
    finally:
        signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)


#: The signal that stopped the run, remembered by the handler: Ray's blocking calls
#: re-raise a handler's exception as a plain KeyboardInterrupt.
_RECEIVED: dict[str, int] = {}


def _terminated(signum: int, frame: object) -> None:
    """SIGTERM (a scheduler or ``kill`` stopping the run): handled as Ctrl-C is."""
    _RECEIVED["signum"] = signum
    raise KeyboardInterrupt


def _status(parser: argparse.ArgumentParser, args: StatusArgs) -> int:
    from sweeps.cost import measure, newest_cpus, time_left

    try:
        states = sweep_status(args.out)
    except ValueError as exc:
        fail(parser, exc)
    cost = measure(args.out)
    cpus = args.cpus or newest_cpus(cost) or os.cpu_count() or 1
    left = {**time_left(args.out, cost, cpus), "cpus": cpus}
    if args.json:
        print(json.dumps({**states, "time_left": left}, indent=2))
    else:
        print("\n".join(status_lines(states, left, args.all)))
    return 0


def _require(parser: argparse.ArgumentParser, command: str, *extras: str) -> None:
    """Exit 2 with the one-line hint if an extra ``command`` needs is not installed."""
    for extra in extras:
        try:
            require(extra, f"sweep.py {command}")
        except MissingExtraError as exc:
            fail(parser, exc)


def _report(parser: argparse.ArgumentParser, args: ReportArgs) -> int:
    _require(parser, "report", "sweep")
    from sweeps.report import build_report

    try:
        read_resolved(args.out)
    except ValueError as exc:
        fail(parser, exc)
    elsewhere = args.to is not None and args.to.resolve() != args.out.resolve()
    if elsewhere:  # reads only complete records: no lock, so it works while a run goes on
        refusal = summary_refusal(args.to, args.out)
        if refusal:
            parser.error(f"--to={args.to} {refusal}")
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
        fail(parser, exc)
    finally:
        if lock is not None:
            lock.release()
    dest = args.out if args.to is None else args.to
    print(f"report: {dest / REPORT_HTML} ({dest / RESULTS_JSON})")
    return 0


def _run(parser: argparse.ArgumentParser, args: RunArgs, argv: list[str]) -> int:
    _require(parser, "run", "sweep", "train")
    from sweeps.suite import SuiteError, load_suite, resolve

    reason = unwritable_reason(args.out)
    if reason is not None:
        parser.error(f"--out {args.out} is not writable: {reason}")
    try:
        suite = load_suite(args.suite)
    except SuiteError as exc:
        fail(parser, exc)
    if not is_sweep_folder(args.out, args.suite.read_text()):
        parser.error(f"--out {args.out} is a folder with files of its own and no {RESOLVED}: "
                     "not a sweep's; give a new or empty folder")
    resolved = resolve(suite)
    try:
        lock = FolderLock(args.out).acquire()
    except LockedError as exc:
        parser.error(f"--out {args.out}: {exc}")
    except OSError as exc:
        parser.error(f"--out {args.out} is not writable ({exc.strerror or exc})")
    try:
        try:
            prepare_run(args.out, args.suite.read_text(), resolved, args.force)
        except (ValueError, StaleResultError) as exc:
            fail(parser, exc)
        return _run_locked(args, argv, suite, resolved)
    finally:
        lock.release()


def _run_locked(args: RunArgs, argv: list[str], suite, resolved) -> int:
    from rich.console import Console

    from sweeps.runner import run_suite, start_ray, stop_ray, warm_kernels

    console, out = Console(), args.out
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
    failed = record_run(out, argv, suite.name, status, counts["done"], t0, cpus, args.address)
    console.print(f"{counts['done']} run, {counts['skip']} already done, {len(failed)} failed "
                  f"in {time.time() - t0:.1f} s on {cpus} CPUs")
    if any(v == "done" for k, v in status.items() if k in resolved["evaluations"]):
        from sweeps.report import build_report

        build_report(out)
        console.print(f"report: {out / REPORT_HTML}")
    for task_id in failed:
        console.print(f"  failed: {task_id} (python sweep.py status {out})")
    return 1 if failed else 0


if __name__ == "__main__":
    code = main()
    if _RECEIVED:  # a signal stopped the run: exit now, as Ray's own atexit handlers may
        sys.stdout.flush()  # abort the interpreter's shutdown when a signal reached them
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)
