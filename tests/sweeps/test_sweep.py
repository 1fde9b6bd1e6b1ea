"""sweep.py end to end on a real local Ray instance (loopback only): the smoke suite runs,
a second run does no work, results equal the same jobs run in-process, a suite that
changed a finished trial's meaning is refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.programs import run_cli
from tests.sweeps.conftest import SMOKE
from tests.sweeps.conftest import sweep_cli as _sweep


def test_local_ray_listens_on_loopback_only_and_reports_nothing():
    import psutil
    import ray

    from cluster.instance import LOOPBACK, start_ray, stop_ray

    start_ray(num_cpus=1)
    try:
        assert [n["NodeManagerAddress"] for n in ray.nodes()] == [LOOPBACK]
        me = psutil.Process()
        ours = {p.pid for p in me.children(recursive=True)} | {me.pid}
        listening = [c.laddr.ip for c in psutil.net_connections("tcp")
                     if c.status == psutil.CONN_LISTEN and c.pid in ours]
        assert listening  # GCS, raylet, workers
        assert all(ip in (LOOPBACK, f"::ffff:{LOOPBACK}") for ip in listening), listening
        from ray._common.usage import usage_lib

        assert not usage_lib.usage_stats_enabled()  # nothing reported to Ray's developers
    finally:
        stop_ray()
    assert not ray.is_initialized()


def test_smoke_suite_runs_on_ray_and_a_second_run_does_no_work(smoke):
    out, first = smoke
    assert first.returncode == 0, first.stderr[-2000:]
    assert "5 run, 0 already done, 0 failed" in first.stdout
    status = run_cli("sweep.py", "status", str(out), "--json")
    states = json.loads(status.stdout)
    assert set(states["trials"].values()) == {"done"}
    assert set(states["evaluations"].values()) == {"done"}
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["cpus"] >= 1 and manifest["failed"] == []
    again = run_cli("sweep.py", "run", str(SMOKE), "--out", str(out))
    assert again.returncode == 0, again.stderr[-2000:]
    assert "0 run, 5 already done, 0 failed: nothing to run, Ray not started" in again.stdout


def test_ray_results_equal_the_same_jobs_in_process(smoke, tmp_path):
    """Seeded CPU training with one thread is deterministic: the sweep's evaluation tables
    are reproduced byte for byte by running its jobs again in this process."""
    from sweeps.jobs import run_evaluation, run_trial
    from sweeps.suite import load_suite, resolve

    out, first = smoke
    assert first.returncode == 0
    resolved = resolve(load_suite(SMOKE))
    for t in resolved["trials"].values():
        run_trial(t, tmp_path)
    for e in resolved["evaluations"].values():
        run_evaluation(e, tmp_path)
        name = f"evaluations/{e['id']}/episodes.csv"
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


def test_a_trial_refuses_a_hyperparameter_file_that_changed_after_resolution(tmp_path):
    """The worker trains from agents/hyperparams/<algo>.yml: if that file no longer gives
    the hyperparameters the trial's hash covers (edited after the suite was resolved, or
    another version on a cluster node), the trial refuses before training."""
    from sweeps.jobs import StaleResultError, run_trial
    from sweeps.suite import load_suite, resolve

    trial = next(iter(resolve(load_suite(SMOKE))["trials"].values()))
    resolved_then = {**trial, "hyperparams": {**trial["hyperparams"], "learning_rate": 0.5}}
    with pytest.raises(StaleResultError, match="differs from the hyperparameters"):
        run_trial(resolved_then, tmp_path)
    assert not (tmp_path / "trials" / trial["id"] / "config.yml").exists()


def test_a_changed_suite_is_refused_before_any_work(smoke, tmp_path, capsys):
    import sweep

    out, first = smoke
    assert first.returncode == 0
    changed = tmp_path / "smoke.yml"
    changed.write_text(SMOKE.read_text().replace("timesteps: 4096", "timesteps: 6144"))
    with pytest.raises(SystemExit) as exit_:
        sweep.main(["run", str(changed), "--out", str(out)])
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert exit_.value.code == 2
    assert "was made by a different configuration" in last and "--force" in last


def test_bad_input_exits_2_with_one_line(capsys, tmp_path):
    import sweep

    (tmp_path / "binary.yml").write_bytes(bytes([0x00, 0x01, 0xFF, 0xFE]))
    results = tmp_path / "results"  # an evaluate.py results folder: not the sweep's to write
    results.mkdir()
    for name in ("manifest.json", "report.md", "runs.csv"):
        (results / name).write_text("precious")
    (tmp_path / "afile").write_text("x")
    cases = [
        (("run", str(tmp_path / "binary.yml"), "--out", str(tmp_path / "o")),
         "not a text file"),
        (("run", "suites/smoke.yml", "--out", str(tmp_path / "afile" / "sub")),
         "is not writable: " + str(tmp_path / "afile") + " is a file"),
        (("run", "suites/smoke.yml", "--out", "/proc/hauq-sweep"), "is not writable"),
        (("run", "suites/smoke.yml", "--out", ""), "'' is empty; give a folder"),
        (("run", "suites/smoke.yml", "--out", str(tmp_path / "results")),
         "is a folder with files of its own and no suite.resolved.json"),
        (("run", "suites/missing.yml", "--out", "x"), "No such file"),
        (("run", "suites/smoke.yml", "--out", "x", "--num-cpus", "0"), "--num-cpus=0"),
        (("status", "nowhere"), "holds no sweep"),
        (("report", "nowhere"), "holds no sweep"),
        (("report", "nowhere", "--reps", "5"), "--reps=5 is outside the allowed range"),
        (("report", "nowhere", "--reps", "1000000000000"), "[100, 100000]"),
        # a resolved suite that is JSON but not a suite, or not text (tracebacks before)
        (("status", str(tmp_path / "junk")), "is not a resolved suite"),
        (("report", str(tmp_path / "junk")), "is not a resolved suite"),
        (("status", str(tmp_path / "bin")), "holds no readable sweep"),
        (("report", str(tmp_path / "bin")), "holds no readable sweep"),
        (("run", "suites/smoke.yml", "--out", str(tmp_path / "junk")),
         "trials and evaluations); --force writes it anew"),
    ]
    for name, data in (("junk", b"[1, 2]"), ("bin", b"\xff\x00")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "suite.resolved.json").write_bytes(data)
    for args, words in cases:  # in this process (fast); one real process below
        with pytest.raises(SystemExit) as exit_:
            sweep.main(list(args))
        assert exit_.value.code == 2
        assert words in capsys.readouterr().err.strip().splitlines()[-1], args
    result = _sweep("run", "suites/missing.yml", "--out", "x")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "No such file" in result.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "o").exists() and not Path("/proc/hauq-sweep").exists()
    assert all((results / n).read_text() == "precious"
               for n in ("manifest.json", "report.md", "runs.csv"))


def test_a_sweep_killed_before_its_resolved_suite_is_still_its_own(tmp_path):
    """run writes suite.yml, then suite.resolved.json: a kill between the two leaves a
    folder the same command takes up again; a folder of other files is not a sweep's."""
    from sweeps.folder import is_sweep_folder

    assert is_sweep_folder(tmp_path / "new")
    (tmp_path / ".lock").write_text("")
    assert is_sweep_folder(tmp_path)
    (tmp_path / "suite.yml").write_text("name: smoke\n")
    assert is_sweep_folder(tmp_path, "name: smoke\n")
    # a suite.yml of the user's own, not the one being run: not a sweep's folder
    assert not is_sweep_folder(tmp_path, "name: standard\n")
    assert not is_sweep_folder(tmp_path)
    (tmp_path / "suite.yml").unlink()
    (tmp_path / "report.md").write_text("precious")
    assert not is_sweep_folder(tmp_path)


def test_a_damaged_sweep_folder_is_work_to_redo_not_a_crash(smoke, tmp_path):
    """Records that are not JSON objects or truncated, an evaluation whose episodes.csv is
    missing or short: status counts each as not done, the report as unfinished, and run
    redoes exactly those (the redone evaluation gives the same episodes)."""
    import shutil

    from sweeps.report import build_report
    from sweeps.status import sweep_status

    out, first = smoke
    assert first.returncode == 0
    folder = tmp_path / "damaged"
    shutil.copytree(out, folder)
    ev = folder / "evaluations"
    s0, s1 = "ppo-default-randomized-s0--randomized", "ppo-default-randomized-s1--randomized"
    original = (ev / s0 / "episodes.csv").read_bytes()
    record = (ev / "pid--randomized" / "result.json").read_text()
    for text in ("[1, 2]", "null", "3"):
        (ev / "pid--randomized" / "result.json").write_text(text)
        assert sweep_status(folder)["evaluations"]["pid--randomized"] != "done"
        assert build_report(folder, reps=200)["progress"]["evaluations"]["done"] == 2
    (ev / "pid--randomized" / "result.json").write_text(record)
    (folder / "trials" / "ppo-default-randomized-s1" / "trial.json").write_text('{"id": "pp')
    (ev / s0 / "episodes.csv").unlink()
    lines = (ev / s1 / "episodes.csv").read_text().splitlines(keepends=True)
    (ev / s1 / "episodes.csv").write_text("".join(lines[:3]))  # 2 of 4 episodes
    states = sweep_status(folder)
    assert [k for k, v in states["evaluations"].items() if v == "done"] == ["pid--randomized"]
    assert states["trials"]["ppo-default-randomized-s1"] != "done"
    results = build_report(folder, reps=200)
    assert results["progress"]["evaluations"]["done"] == 1
    assert results["progress"]["trials"]["done"] == 1 and not results["progress"]["complete"]
    again = _sweep("run", str(SMOKE), "--out", str(folder))
    assert again.returncode == 0, again.stderr[-2000:]
    assert "3 run, 2 already done, 0 failed" in again.stdout
    assert (ev / s0 / "episodes.csv").read_bytes() == original
    assert set(sweep_status(folder)["evaluations"].values()) == {"done"}


def test_report_statistics_match_the_tables_and_recompute_identically(smoke):
    import csv

    import numpy as np

    out, first = smoke
    assert first.returncode == 0

    def no_constant(name):
        raise AssertionError(f"results.json holds {name}: not JSON")

    results = json.loads((out / "results.json").read_text(), parse_constant=no_constant)
    assert results["schema"] == "hauq-sweep-results/1"
    pid = results["groups"]["pid"]
    ppo = results["groups"]["ppo-default-randomized"]
    assert (pid["kind"], ppo["kind"], ppo["runs"]) == ("controller", "learned", 2)

    def column(ev_id, metric):
        with (out / "evaluations" / ev_id / "episodes.csv").open() as fh:
            return np.array([float(r[metric]) for r in csv.DictReader(fh)])

    s = pid["scenarios"]["randomized"]["rms_position_error_m"]
    assert s["interval"] == "episodes" and s["n"] == 4
    assert s["mean"] == pytest.approx(column("pid--randomized", "rms_position_error_m").mean())
    s = ppo["scenarios"]["randomized"]["rms_position_error_m"]
    run_means = [column(f"ppo-default-randomized-s{i}--randomized",
                        "rms_position_error_m").mean() for i in (0, 1)]
    assert s["interval"] == "runs" and s["n"] == 2
    assert s["mean"] == pytest.approx(np.mean(run_means))
    assert s["median"] == pytest.approx(np.median(run_means))
    lo, hi = s["mean_ci"]
    tol = 1e-9 * max(run_means)  # results.json keeps 10 significant digits
    assert min(run_means) - tol <= lo <= s["mean"] <= hi <= max(run_means) + tol
    pi = results["probability_of_improvement"]["success"]["randomized"]
    for x, y in (("pid", "ppo-default-randomized"), ("ppo-default-randomized", "pid")):
        assert pi[x][y]["p"] + pi[y][x]["p"] == pytest.approx(1.0)
    # one test scenario: the pooled matrix is that scenario's
    assert results["probability_of_improvement_all_scenarios"]["success"] == pi
    # PPO never survives the gust run after 4096 steps: no value, null rather than NaN
    ppo_gust = ppo["scenarios"]["randomized"]["gust_peak_deviation_m"]
    assert (ppo_gust["n"], ppo_gust["iqm"], ppo_gust["iqm_ci"]) == (0, None, [None, None])
    assert "ppo-default-randomized" in results["sample_efficiency"]
    before = (out / "results.json").read_bytes()
    again = run_cli("sweep.py", "report", str(out))
    assert again.returncode == 0, again.stderr[-2000:]
    assert (out / "results.json").read_bytes() == before


def test_report_summary_copy_holds_the_report_without_the_bulky_parts(smoke, tmp_path,
                                                                      capsys):
    import re
    import shutil

    import sweep

    out, first = smoke
    assert first.returncode == 0
    dest = tmp_path / "summary"
    result = run_cli("sweep.py", "report", str(out), "--to", str(dest))
    assert result.returncode == 0, result.stderr[-2000:]
    assert sorted(p.name for p in dest.iterdir()) == [
        "figures", "report.html", "report.md", "results.json", "runs.csv", "suite.yml"]
    assert (dest / "results.json").read_bytes() == (out / "results.json").read_bytes()
    assert (dest / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()
    links = re.findall(r'href="([^#"][^"]*)"', (dest / "report.html").read_text())
    assert links and all((dest / href).exists() for href in links), links
    assert "trials/" not in (dest / "report.html").read_text()

    def in_process(*args: str) -> tuple[int, str]:  # the CLI without a new interpreter
        try:
            code = sweep.main(list(args))
        except SystemExit as exc:
            code = exc.code
        return code, capsys.readouterr().err.strip()

    assert in_process("report", str(out), "--to", str(dest))[0] == 0  # its own summary
    busy = tmp_path / "busy"  # a sweep a live run holds: a summary elsewhere still works
    shutil.copytree(out, busy)
    from hauq_env.fileio import FolderLock

    with FolderLock(busy):
        assert in_process("report", str(busy), "--to", str(tmp_path / "meanwhile"))[0] == 0
        assert (tmp_path / "meanwhile" / "results.json").read_bytes() == (
            out / "results.json").read_bytes()
        code, err = in_process("report", str(busy))
    assert code == 2 and "--to DEST" in err.splitlines()[-1]
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    code, err = in_process("report", str(out), "--to", str(tmp_path / "other"))
    assert code == 2 and "non-empty folder" in err.splitlines()[-1]
    assert (tmp_path / "other" / "notes.txt").read_text() == "mine"


def test_the_episode_table_holds_every_column_any_evaluation_has(smoke, tmp_path):
    """A DOB's evaluation has observer columns the others lack: the report's table has
    them all, empty where a policy has none."""
    import csv
    import shutil

    from sweeps.report import build_report

    out, first = smoke
    assert first.returncode == 0
    folder = tmp_path / "columns"
    shutil.copytree(out, folder)
    path = folder / "evaluations" / "pid--randomized" / "episodes.csv"
    rows = list(csv.DictReader(path.open(newline="")))
    with path.open("w", newline="") as fh:  # as a DOB's evaluation writes it
        w = csv.DictWriter(fh, fieldnames=[*rows[0], "observer_error_rms_x"])
        w.writeheader()
        w.writerows({**r, "observer_error_rms_x": "0.25"} for r in rows)
    build_report(folder)
    table = list(csv.DictReader((folder / "episodes.csv").open(newline="")))
    assert {r["observer_error_rms_x"] for r in table if r["group"] == "pid"} == {"0.25"}
    assert {r["observer_error_rms_x"] for r in table if r["group"] != "pid"} == {""}
    assert len(table) == sum(1 for p in out.glob("evaluations/*/episodes.csv")
                             for _ in csv.DictReader(p.open(newline="")))


def test_a_partial_sweep_reports_the_finished_runs_and_says_what_is_missing(smoke, tmp_path):
    """A sweep still running (or with failures) is reported on what is finished, and the
    report says so: runs short of the plan, groups absent, a run missing on one test
    scenario, another configuration's record left out."""
    import csv
    import re
    import shutil

    from sweeps.report import build_report

    out, first = smoke
    assert first.returncode == 0
    folder = tmp_path / "partial"
    shutil.copytree(out, folder)
    # s0 and pid are also flown on a second test scenario ("nominal", their randomized
    # episodes relabelled), s1 is not: a run missing on one scenario.
    resolved = json.loads((folder / "suite.resolved.json").read_text())
    for source in ("ppo-default-randomized-s0--randomized", "pid--randomized"):
        target = source.replace("--randomized", "--nominal")
        resolved["evaluations"][target] = {**resolved["evaluations"][source],
                                           "id": target, "scenario": "nominal"}
        shutil.copytree(folder / "evaluations" / source, folder / "evaluations" / target)
        rows = list(csv.DictReader((folder / "evaluations" / target / "episodes.csv").open()))
        with (folder / "evaluations" / target / "episodes.csv").open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows({**r, "scenario": "nominal"} for r in rows)
    (folder / "suite.resolved.json").write_text(json.dumps(resolved))
    results = build_report(folder, reps=200)
    ppo = results["groups"]["ppo-default-randomized"]
    assert (ppo["runs"], ppo["runs_planned"]) == (2, 2)
    assert ppo["runs_per_scenario"] == {"nominal": 1, "randomized": 2}
    assert results["progress"]["complete"] is True
    # the profile is over the runs flown on every scenario: s0 alone, a step function
    assert all(v in (0.0, 0.5, 1.0) for v in results["success_profiles"][
        "ppo-default-randomized"]["profile"])

    # s1's training unfinished, pid's records made by another configuration
    shutil.rmtree(folder / "evaluations" / "ppo-default-randomized-s1--randomized")
    (folder / "trials" / "ppo-default-randomized-s1" / "trial.json").unlink()
    for ev_id in ("pid--randomized", "pid--nominal"):
        path = folder / "evaluations" / ev_id / "result.json"
        path.write_text(json.dumps({**json.loads(path.read_text()), "hash": "0" * 64}))
    results = build_report(folder, reps=200)
    assert results["progress"] == {
        "trials": {"done": 1, "planned": 2, "stale": 0},
        "evaluations": {"done": 2, "planned": 5, "stale": 2},
        "complete": False, "absent_groups": ["pid"]}
    assert results["provenance"]["tasks"] == 3  # s0's trial and two evaluations
    assert sorted(results["groups"]) == ["ppo-default-randomized"]
    ppo = results["groups"]["ppo-default-randomized"]
    assert (ppo["runs"], ppo["runs_planned"]) == (1, 2)
    with (out / "evaluations" / "ppo-default-randomized-s0--randomized" / "episodes.csv"
          ).open() as fh:
        s0 = [float(r["rms_position_error_m"]) for r in csv.DictReader(fh)]
    stats = ppo["scenarios"]["randomized"]["rms_position_error_m"]
    assert stats["n"] == 1 and stats["mean"] == pytest.approx(sum(s0) / len(s0))
    md = (folder / "report.md").read_text()
    assert ("Partial report: 1 of 2 trials and 2 of 5 evaluations are finished (2 made by "
            "another configuration are left out); short of their runs: "
            "ppo-default-randomized (1 of 2 runs); absent (no finished evaluation): pid.") in md
    assert "| ppo-default-randomized | learned | 1 of 2 |" in md
    links = re.findall(r'href="(trials/[^"]+)"', (folder / "report.html").read_text())
    assert links == ["trials/ppo-default-randomized-s0/"]
    complete = (out / "report.md").read_text()
    assert "Partial report" not in complete
    assert "| ppo-default-randomized | learned | 2 |" in complete


def test_report_html_renders_in_a_real_browser(smoke, tmp_path):
    """Headless Chromium (Debian's chromium + chromium-driver) at 1280 px: no console
    errors, every figure loads with a size, every link of the contents reaches its
    section and every other link a file, the cells are coloured, and the page does not
    scroll sideways (wide tables scroll in their own box)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    out, first = smoke
    assert first.returncode == 0
    options = Options()
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync",
                 "--window-size=1280,900", f"--user-data-dir={tmp_path / 'profile'}"):
        options.add_argument(flag)
    options.binary_location = "/usr/bin/chromium"
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    try:
        driver.get((out / "report.html").resolve().as_uri())
        images = driver.execute_script(
            "return Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth])")
        links = driver.execute_script(
            "return Array.from(document.links).map(a => a.getAttribute('href'))")
        contents = driver.execute_script(
            "return Array.from(document.querySelectorAll('nav a')).map(a => "
            "[a.getAttribute('href'), !!document.getElementById(a.hash.slice(1))])")
        headings = driver.execute_script(
            "return Array.from(document.querySelectorAll('h2[id], h3[id]')).map(h => h.id)")
        coloured = driver.execute_script(
            "return Array.from(document.querySelectorAll('td[data-scale]')).map(td => "
            "[td.dataset.scale, getComputedStyle(td).backgroundColor])")
        widths = driver.execute_script(
            "return [document.documentElement.scrollWidth, window.innerWidth]")
        errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "WARNING")]
        title = driver.title
    finally:
        driver.quit()
    assert title == "Sweep smoke"
    alts = sorted(alt for alt, _, _ in images)
    assert alts == sorted(p.stem for p in (out / "figures").glob("*.png"))
    assert {"aggregate_success", "improvement_success", "sample_efficiency",
            "success_profile"} <= set(alts)
    assert all(done and width > 0 for _, done, width in images), images
    assert errors == []
    assert [h for h, _ in contents] == [f"#{h}" for h in headings if h != "contents"]
    assert all(found for _, found in contents), contents
    assert contents[0][0] == "#control-comparison-on-randomized"  # the comparison first
    files = [h for h in links if not h.startswith("#")]
    assert files and all((out / href).exists() for href in files), files
    scales = {scale for scale, _ in coloured}
    assert {"success", "probability", "rms_position_error_m"} <= scales, scales
    assert all(bg not in ("", "rgba(0, 0, 0, 0)") for _, bg in coloured)
    assert widths[0] <= widths[1], widths


def test_sigterm_stops_the_run_with_one_line_and_what_it_left_resumes(smoke, tmp_path):
    """... and what it resumes ends as the uninterrupted smoke sweep did: every
    evaluation's per-episode table byte for byte (the trials resumed exactly)."""
    import signal
    import subprocess
    import sys
    import time

    import psutil

    from tests.sweeps.conftest import ROOT

    out = tmp_path / "smoke"
    cmd = [sys.executable, "sweep.py", "run", str(SMOKE), "--out", str(out), "--num-cpus", "1"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.time() + 120
    while not list(out.glob("trials/*/checkpoints/*")) and time.time() < deadline:
        time.sleep(0.1)  # until a trial has made progress worth keeping
    children = psutil.Process(proc.pid).children(recursive=True)  # Ray's processes
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and "Traceback" not in err
    assert "SIGTERM; finished results are kept" in err.strip().splitlines()[-1]
    time.sleep(2)
    assert not [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]
    states = json.loads(run_cli("sweep.py", "status", str(out), "--json").stdout)
    trial_states = set(states["trials"].values())
    assert trial_states <= {"done", "interrupted", "pending"} and trial_states != {"done"}
    # what the same command would do (a second CLI run is tested with the smoke suite):
    # every task resumes or runs from what the interrupted run left
    from sweeps.jobs import run_evaluation, run_trial
    from sweeps.status import sweep_status

    resolved = json.loads((out / "suite.resolved.json").read_text())
    for trial in resolved["trials"].values():
        run_trial(trial, out)
    for evaluation in resolved["evaluations"].values():
        run_evaluation(evaluation, out)
    states = sweep_status(out)
    assert set(states["trials"].values()) == set(states["evaluations"].values()) == {"done"}
    uninterrupted, _ = smoke
    for ev_id in resolved["evaluations"]:
        table = Path("evaluations") / ev_id / "episodes.csv"
        assert (out / table).read_bytes() == (uninterrupted / table).read_bytes(), ev_id


def test_force_discards_only_the_results_the_suite_now_means_otherwise(smoke, tmp_path):
    import shutil

    from sweeps.folder import discard_stale
    from sweeps.suite import load_suite, resolve

    out, first = smoke
    assert first.returncode == 0
    copy = tmp_path / "smoke"
    shutil.copytree(out, copy)
    changed = tmp_path / "smoke.yml"
    changed.write_text(SMOKE.read_text().replace("timesteps: 4096", "timesteps: 6144"))
    discard_stale(resolve(load_suite(changed)), copy)
    trials = copy / "trials"
    assert not list(trials.iterdir())  # both trials, their attempt counts and worker notes
    assert sorted(p.name for p in (copy / "evaluations").iterdir()) == ["pid--randomized"]
    assert (copy / "evaluations" / "pid--randomized" / "episodes.csv").read_bytes() == (
        out / "evaluations" / "pid--randomized" / "episodes.csv").read_bytes()


def test_sigterm_while_ray_starts_is_the_same_one_line(tmp_path, monkeypatch, capsys):
    """Ray's start puts in its own SIGTERM handler (``sys.exit(15)``: status 15, nothing
    said); while it starts, SIGTERM ends the run as at any other moment."""
    import signal

    import sweep
    import sweeps.runner

    def start_then_sigterm(*args, **kwargs):
        raise SystemExit(signal.SIGTERM)  # what Ray's handler does with the signal

    monkeypatch.setattr(sweeps.runner, "start_ray", start_then_sigterm)
    out = tmp_path / "out"
    assert sweep.main(["run", str(SMOKE), "--out", str(out)]) == 143
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith("sweep.py: SIGTERM; finished results are kept in")
