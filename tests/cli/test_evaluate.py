"""evaluate.py end to end, and its argument errors (the real program for the one line a
failure prints without a traceback)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.programs import Completed, run_cli

ROOT = Path(__file__).resolve().parents[2]


def _run(*args: str) -> Completed:
    """evaluate.py in this process (:mod:`tests.programs`)."""
    return run_cli("evaluate.py", *args)


def _process(*args: str) -> subprocess.CompletedProcess:
    """evaluate.py as a program of its own."""
    return subprocess.run([sys.executable, str(ROOT / "evaluate.py"), *args], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)


def test_evaluate_writes_summary_episodes_and_figures(tmp_path):
    out = tmp_path / "cmp"
    res = _run("--policy", "dob", "pid", "--scenario", "randomized", "--episodes", "3",
               "--seed", "5", "--out", str(out), "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "settle_time_s" in res.stdout and "dob" in res.stdout and "pid" in res.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["policies"]) == {"dob", "pid"}
    s = summary["policies"]["dob"]["settle_time_s"]
    assert set(s) == {"mean", "std", "ci95", "n", "n_nan"} and s["n"] + s["n_nan"] == 3
    assert summary["policies"]["dob"]["success"]["mean"] == 1.0
    assert "observer_error_rms_x" in summary["policies"]["dob"]
    assert "observer_error_rms_x" not in summary["policies"]["pid"]
    md = (out / "summary.md").read_text()
    assert "| metric | unit | dob | pid |" in md and "| settle_time_s | s |" in md
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert len(rows) == 6
    assert [int(r["seed"]) for r in rows if r["policy"] == "pid"] == [5, 6, 7]
    assert "drain_base" in rows[0] and "gust_peak_deviation_m" in rows[0]
    dob_draws = [r["drain_base"] for r in rows if r["policy"] == "dob"]
    assert dob_draws == [r["drain_base"] for r in rows if r["policy"] == "pid"]  # same episodes
    figures = {p.name for p in (out / "figures").iterdir()}
    assert {"dob_fig2_position.png", "dob_fig3_attitude.png", "dob_fig4_observer.png",
            "dob_fig6_rotors.png", "dob_fig7_trajectory.png", "pid_fig2_position.png",
            "metrics_boxplot.png"} <= figures
    assert "pid_fig4_observer.png" not in figures  # PID estimates no disturbance


def test_evaluate_defaults_to_the_paper_scenario_without_plots(tmp_path):
    res = _run("--policy", "zero", "--episodes", "1", "--gust", "none", "--no-plots",
               "--out", str(tmp_path / "z"), "--no-progress")
    assert res.returncode == 0, res.stderr
    meta = json.loads((tmp_path / "z" / "summary.json").read_text())["meta"]
    assert meta["scenario"] == "paper" and meta["gust"] == "none"
    assert not (tmp_path / "z" / "figures").exists()


def test_evaluate_rejects_bad_arguments(tmp_path, capsys):
    cases = [
        (["--policy", "dqn"], "--policy: unknown policy 'dqn'; registered: dob"),
        (["--policy", "dob", "--scenario", "ocean"], "invalid choice: 'ocean'"),
        (["--policy", "dob", "--episodes", "0"], "--episodes=0 is outside the allowed range"),
        (["--policy", "dob", "--model", "nothing.zip"], "--model applies to learned policies"),
        (["--policy", "ppo", "--model", "nothing.zip"], "--model nothing.zip does not exist"),
        (["--policy", "ppo", "sac", "--model", "evaluate.py"], "--model is for one learned"),
        (["--policy", "dob", "--gust", "tornado"], "invalid choice: 'tornado'"),
        (["--policy", "dob", "dob"], "lists a name twice"),
        (["--policy", "pid", "--gust", "wind-5ms"], "wind gusts are for the physical-*"),
        (["--policy", "pid", "--gust-grid"], "--gust-grid is for the physical-* scenarios"),
    ]
    import evaluate

    for args, msg in cases:  # in this process (fast); real processes below
        with pytest.raises(SystemExit) as exit_:
            evaluate.main([*args, "--out", str(tmp_path / "x")])
        err = capsys.readouterr().err
        assert exit_.value.code == 2 and msg in err, (args, err)
        assert msg in err.strip().splitlines()[-1]  # usage, then one error line
    assert not (tmp_path / "x").exists()
    res = _process("--policy", "dqn", "--out", str(tmp_path / "x"))
    assert res.returncode == 2 and "unknown policy 'dqn'" in res.stderr
    assert "Traceback" not in res.stderr
    blocker = tmp_path / "file"
    blocker.write_text("")
    res = _run("--policy", "dob", "--out", str(blocker / "sub"))
    assert res.returncode == 2 and "is not writable" in res.stderr


def test_evaluate_gust_grid_on_a_physical_scenario(tmp_path):
    out = tmp_path / "grid"
    res = _run("--policy", "pid", "--scenario", "physical-calm", "--episodes", "1",
               "--gust-grid", "--gust", "none", "--out", str(out), "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "wind-gust test grid" in res.stdout
    rows = list(csv.DictReader((out / "gust_grid.csv").open()))
    assert len(rows) == 27 and {r["axis"] for r in rows} == {"x", "y", "z"}
    assert {float(r["speed_m_s"]) for r in rows} == {1.0, 3.0, 5.0}
    assert all(float(r["gust_crashed"]) == 0.0 for r in rows)
    assert (out / "figures" / "gust_grid.png").stat().st_size > 10_000
    assert json.loads((out / "summary.json").read_text())["meta"]["gust_grid"] is True


def test_batches_bound_memory_without_changing_a_controller_result(tmp_path):
    outs = {}
    for batch in ("2", "256"):
        out = tmp_path / f"b{batch}"
        res = _run("--policy", "dob", "pid", "--scenario", "randomized", "--episodes", "5",
                   "--seed", "3", "--batch-size", batch, "--no-plots", "--no-progress",
                   "--out", str(out))
        assert res.returncode == 0, res.stderr
        outs[batch] = list(csv.DictReader((out / "episodes.csv").open()))
    for small, large in zip(outs["2"], outs["256"], strict=True):
        for key, value in small.items():
            if key.startswith("observer_error_rms"):  # a diagnostic: BLAS rounding by batch
                assert float(value) == pytest.approx(float(large[key]), rel=1e-12, abs=1e-15,
                                                     nan_ok=True)
            else:
                assert value == large[key], (key, value, large[key])
    res = _run("--policy", "pid", "--episodes", "100000000", "--out", str(tmp_path / "x"))
    assert res.returncode == 2 and "--episodes=100000000 is outside the allowed range" in res.stderr
    res = _run("--policy", "pid", "--batch-size", "0", "--out", str(tmp_path / "x"))
    assert res.returncode == 2 and "--batch-size=0" in res.stderr


def test_safe_load_flies_the_shipped_models(tmp_path):
    res = _run("--policy", "ppo", "sac", "--safe-load", "--episodes", "1", "--gust", "none",
               "--no-plots", "--no-progress", "--out", str(tmp_path / "s"))
    assert res.returncode == 0, res.stderr


def test_video_shows_every_policy_side_by_side_for_the_base_and_gust_runs(tmp_path):
    import imageio.v2 as imageio

    from hauq_env.envs.rendering import FRAME_SIZE
    from hauq_env.evaluation.video import LABEL_HEIGHT

    out = tmp_path / "v"
    res = _run("--policy", "dob", "zero", "--scenario", "randomized", "--episodes", "2",
               "--seed", "4", "--video", "--no-plots", "--no-progress", "--out", str(out))
    assert res.returncode == 0, res.stderr
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    manifest = json.loads((out / "manifest.json").read_text())
    for name in ("episode0.mp4", "episode0_gust.mp4"):
        assert f"videos/{name}" in manifest["files"]
        with imageio.get_reader(str(out / "videos" / name)) as reader:
            meta = reader.get_meta_data()
            frames = reader.count_frames()
            first = reader.get_data(0)
        assert meta["fps"] == 100.0 and meta["codec"] == "h264"
        assert first.shape == (LABEL_HEIGHT + FRAME_SIZE[1], 2 * FRAME_SIZE[0], 3)
        assert frames == 500  # the longest episode 0 (dob flies the full 5 s)
    zero = next(r for r in rows if r["policy"] == "zero" and r["episode"] == "0")
    assert zero["crashed"] == "1.0"  # the zero policy sinks: its panel holds its last frame


@pytest.mark.parametrize("args", [
    # batches of 3 and 1: ppo's rows do not mix; zero crashes: ended envs restart unrecorded
    # (pid flies the gust runs below)
    ("--policy", "dob", "ppo", "zero", "--scenario", "randomized", "--episodes", "4",
     "--seed", "31", "--batch-size", "3"),
], ids=["randomized"])
def test_the_vector_engine_writes_the_same_results_as_single_envs(args, tmp_path):
    """The batched evaluator (one native vector env per batch) and the reference (one
    gym.make env per episode): the same episodes.csv and gust_grid.csv, byte for byte."""
    import evaluate

    out = {}
    for engine in ("single", "vector"):  # in this process: the CLI's own main()
        out[engine] = tmp_path / engine
        assert evaluate.main([*args, "--engine", engine, "--no-plots", "--no-progress",
                              "--out", str(out[engine])]) == 0
    for name in ("episodes.csv", "gust_grid.csv"):
        a, b = out["single"] / name, out["vector"] / name
        assert a.exists() == b.exists()
        if a.exists():
            assert a.read_bytes() == b.read_bytes(), name
    summaries = [json.loads((out[e] / "summary.json").read_text()) for e in out]
    assert summaries[0]["policies"] == summaries[1]["policies"]
    assert [s["meta"]["engine"] for s in summaries] == ["single", "vector"]


def test_the_vector_engine_flies_the_same_gust_grid_and_wind_gust_runs():
    """The physical mode's wind gusts (drag) and a small gust grid, in this process."""
    import gymnasium as gym

    from baselines import NominalModel, make_policy
    from hauq_env.evaluation import GUST_PROTOCOLS, evaluate_gust_grid, evaluate_policy
    from hauq_env.evaluation.disturbances import GustGrid

    scenario = "physical-calm"
    pid = make_policy("pid", NominalModel.from_env(gym.make("HAUQTakeoff-v0",
                                                            scenario=scenario)))
    grid = GustGrid(speeds=(3.0,), durations=(0.5,), axes=(("x", (1.0, 0.0, 0.0)),
                                                          ("z", (0.0, 0.0, -1.0))),
                    episode_steps=450)
    out = {}
    for engine in ("single", "vector"):
        rows, _ = evaluate_policy(pid, scenario, 2, 5, GUST_PROTOCOLS["wind-5ms"],
                                  engine=engine)
        cells = evaluate_gust_grid(pid, scenario, 2, 5, grid=grid, engine=engine)
        out[engine] = json.dumps([rows, cells], sort_keys=True)
    assert out["single"] == out["vector"]
