"""``benchmarks/train_speed.py --time-to-success --json``: the record is written after
every seed, an interrupted measurement resumes with the seeds it has not measured, and a
record of other settings is refused, not overwritten. The training itself is replaced by a
stand-in that writes the run folder's ``evaluations.csv``, so no learner runs here."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.scripts import load_script

_REAL_RUN = subprocess.run
ROOT = Path(__file__).resolve().parents[2]


def _train_speed():
    return load_script("benchmarks/train_speed.py")


class FakeTrain:
    """Stands in for ``subprocess.run(train.py ...)``: seed s reaches 90 % at
    (s + 1) × 1000 timesteps and 10 × (s + 1) s; ``stop_at`` seed raises KeyboardInterrupt."""

    def __init__(self, stop_at: int | None = None):
        self.seeds: list[int] = []
        self.stop_at = stop_at

    def __call__(self, cmd, **kwargs):
        if not str(cmd[1]).endswith("train.py"):  # the manifest asks git for the commit
            return _REAL_RUN(cmd, **kwargs)
        seed = int(cmd[cmd.index("--seed") + 1])
        if seed == self.stop_at:
            raise KeyboardInterrupt
        self.seeds.append(seed)
        run = Path(cmd[cmd.index("--run-dir") + 1])
        run.mkdir(parents=True, exist_ok=True)
        (run / "evaluations.csv").write_text(
            "timesteps,wall_time_s,success_rate\n"
            f"500,{5 * (seed + 1)},0.5\n{1000 * (seed + 1)},{10 * (seed + 1)},0.95\n")
        return subprocess.CompletedProcess(cmd, 0)


def _run(monkeypatch, module, fake, *argv):
    monkeypatch.setattr(subprocess, "run", fake)
    monkeypatch.setattr(sys, "argv", ["train_speed.py", "--time-to-success", *argv])
    with pytest.raises(SystemExit) as exit_:
        module.main()
    return exit_.value.code


def test_an_interrupted_measurement_resumes_with_the_seeds_left(monkeypatch, tmp_path, capsys):
    module = _train_speed()
    record = tmp_path / "tts.json"
    args = ("--algo", "ppo", "--seeds", "0", "1", "2", "--json", str(record))

    with pytest.raises(KeyboardInterrupt):
        _run(monkeypatch, module, FakeTrain(stop_at=2), *args)
    partial = json.loads(record.read_text())
    assert partial["complete"] is False
    assert [r["seed"] for r in partial["seeds"]] == [0, 1]

    again = FakeTrain()
    assert _run(monkeypatch, module, again, *args) == 0
    assert again.seeds == [2]  # seeds 0 and 1 were not trained again
    full = json.loads(record.read_text())
    assert full["complete"] is True
    assert [(r["seed"], r["timesteps"], r["wall_s"]) for r in full["seeds"]] == [
        (0, 1000.0, 10.0), (1, 2000.0, 20.0), (2, 3000.0, 30.0)]
    assert full["median_s"] == 20.0 and full["worst_s"] == 30.0

    # complete: reported, not measured or written again
    before = record.read_bytes()
    idle = FakeTrain()
    assert _run(monkeypatch, module, idle, *args) == 0
    assert idle.seeds == [] and record.read_bytes() == before
    assert "median 20 s, worst 30 s" in capsys.readouterr().out


def test_a_record_of_other_settings_is_refused_unless_forced(monkeypatch, tmp_path, capsys):
    module = _train_speed()
    record = tmp_path / "tts.json"
    assert _run(monkeypatch, module, FakeTrain(), "--seeds", "0", "--json", str(record)) == 0
    before = record.read_bytes()
    # without --hyperparams the record names the shipped file and its content
    hp = json.loads(before)["settings"]["hyperparams"]
    assert hp["path"] == "agents/hyperparams/ppo.yml"
    assert hp["sha256"] == hashlib.sha256((ROOT / hp["path"]).read_bytes()).hexdigest()

    other = FakeTrain()
    code = _run(monkeypatch, module, other, "--seeds", "0", "--eval-freq", "5000",
                "--json", str(record))
    assert code == 2 and other.seeds == [] and record.read_bytes() == before
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--json" in err[0] and "--force" in err[0]

    forced = FakeTrain()
    assert _run(monkeypatch, module, forced, "--seeds", "0", "--eval-freq", "5000",
                "--json", str(record), "--force") == 0
    assert forced.seeds == [0]
    assert json.loads(record.read_text())["settings"]["eval_freq"] == 5000
