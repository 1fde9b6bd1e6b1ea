"""The outer architecture: imports point one way (hauq_env <- baselines <- agents <- sweeps <-
the command-line programs), and a core install without extras runs what it promises."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Package -> the top-level modules it must not import (nor name in an entry point).
FORBIDDEN = {
    "hauq_env": {"baselines", "agents", "sweeps", "tuning", "cluster", "programs", "torch",
                 "stable_baselines3", "sb3_contrib", "sbx", "jax", "flax", "optax", "optuna",
                 "ray", "rliable", "pandas", "evaluate", "train", "sweep", "tune"},
    "baselines": {"agents", "sweeps", "tuning", "cluster", "programs", "torch",
                  "stable_baselines3",
                  "sb3_contrib", "sbx", "jax", "flax", "optax", "optuna", "ray", "evaluate",
                  "train", "sweep", "tune"},
    "agents": {"sweeps", "tuning", "cluster", "programs", "ray", "rliable", "optuna",
               "evaluate", "train", "sweep", "tune"},
    # Ray for both experiment drivers: nothing of the project's above the benchmark
    "cluster": {"baselines", "agents", "sweeps", "tuning", "programs", "torch", "sbx", "jax",
                "optuna", "evaluate", "train", "sweep", "tune"},
    # the two experiment drivers stand side by side: neither imports the other
    "sweeps": {"tuning", "programs", "evaluate", "train", "sweep", "tune"},
    "tuning": {"sweeps", "programs", "rliable", "evaluate", "train", "sweep", "tune"},
    # what the programs share is imported before anything else: the standard library only
    "programs": {"hauq_env", "baselines", "agents", "sweeps", "tuning", "cluster", "numpy",
                 "gymnasium", "rich", "torch", "evaluate", "train", "sweep", "tune"},
}
#: A string that names a module of the project as an entry point ("pkg.mod:attr").
ENTRY_POINT = re.compile(r"^([A-Za-z_]\w*)(\.\w+)*:\w+")


def imported_modules(path: Path) -> set[str]:
    """Top-level names of every module ``path`` imports (also inside functions) or names in
    an entry-point string."""
    tree = ast.parse(path.read_text(), str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            match = ENTRY_POINT.match(node.value)
            if match:
                names.add(match[1])
    return names


def violations(package: str, root: Path = ROOT) -> list[str]:
    """``file: module`` for every forbidden import of ``package``."""
    out = []
    for path in sorted((root / package).rglob("*.py")):
        for name in sorted(imported_modules(path) & FORBIDDEN[package]):
            out.append(f"{path.relative_to(root)}: {name}")
    return out


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_imports_point_one_way(package):
    assert violations(package) == []


def test_the_check_sees_imports_inside_functions_and_entry_points(tmp_path):
    (tmp_path / "baselines").mkdir()
    (tmp_path / "baselines" / "a.py").write_text(textwrap.dedent("""
        def f():
            from agents.policy import LearnedPolicy
        ENTRY = "sweeps.jobs:run_trial"
        TEXT = "agents are people too: see the docs"
    """))
    assert violations("baselines", tmp_path) == ["baselines/a.py: agents",
                                                 "baselines/a.py: sweeps"]


#: Makes the named modules unimportable in the process it is put in front of (as if the
#: extras that bring them were not installed).
BLOCKER = textwrap.dedent("""
    import importlib.abc, os, sys

    class _Blocked(importlib.abc.MetaPathFinder):
        blocked = set(os.environ["HAUQ_TEST_BLOCKED"].split(","))

        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in self.blocked:
                raise ModuleNotFoundError(f"No module named {name!r}", name=name)
            return None

    sys.meta_path.insert(0, _Blocked())
""")


def _run_without(blocked: str, tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    site = tmp_path / "site"
    site.mkdir(exist_ok=True)
    (site / "sitecustomize.py").write_text(BLOCKER)
    env = {**os.environ, "HAUQ_TEST_BLOCKED": blocked,
           "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    return subprocess.run([sys.executable, *args], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)


LEARNERS = "torch,stable_baselines3,sb3_contrib,tensorboard,yaml"
JAX = "sbx,jax,flax,optax"
SWEEP = "ray,rliable,pandas"
VIDEO = "imageio,imageio_ffmpeg"


def test_the_core_runs_without_any_extra(tmp_path):
    blocked = ",".join([LEARNERS, SWEEP, VIDEO])
    code = ("import gymnasium as gym, hauq_env, baselines, agents; "
            "env = gym.make('HAUQTakeoff-v0'); env.reset(seed=0); "
            "assert 'ppo' in baselines.POLICIES")
    res = _run_without(blocked, tmp_path, "-c", code)
    assert res.returncode == 0, res.stderr
    res = _run_without(blocked, tmp_path, str(ROOT / "evaluate.py"), "--policy", "dob", "pid",
                       "--episodes", "2", "--gust", "none", "--out", str(tmp_path / "out"),
                       "--no-progress")
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "out" / "summary.json").is_file()
    for script in ("evaluate.py", "train.py", "sweep.py", "tune.py"):
        res = _run_without(blocked, tmp_path, str(ROOT / script), "--help")
        assert res.returncode == 0, (script, res.stderr)


@pytest.mark.parametrize(("args", "extra"), [
    (("train.py", "--algo", "ppo"), "train"),
    (("evaluate.py", "--policy", "ppo"), "train"),
    (("evaluate.py", "--policy", "dob", "--video"), "video"),
    (("sweep.py", "run", "suites/smoke.yml", "--out", "OUT"), "sweep"),
    (("sweep.py", "report", "OUT"), "sweep"),
])
def test_a_missing_extra_is_one_line_naming_it(tmp_path, args, extra):
    args = [a.replace("OUT", str(tmp_path / "out")) for a in args]
    res = _run_without(",".join([LEARNERS, JAX, SWEEP, VIDEO]), tmp_path, str(ROOT / args[0]),
                       *[str(ROOT / a) if a.startswith("suites/") else a for a in args[1:]])
    assert res.returncode == 2, res.stderr
    last = res.stderr.strip().splitlines()[-1]
    assert f'pip install "hauq[{extra}]"' in last and "Traceback" not in res.stderr, res.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args", [
    ("train.py", "--algo", "sac_jax", "--total-timesteps", "10"),
    ("evaluate.py", "--policy", "pid", "crossq_jax", "--episodes", "1"),
])
def test_the_jax_learners_without_the_jax_extra_are_one_line(tmp_path, args):
    """With the train extra but not the jax one: the JAX learners name their extra."""
    res = _run_without(JAX, tmp_path, str(ROOT / args[0]), *args[1:], "--no-progress")
    assert res.returncode == 2, res.stderr
    last = res.stderr.strip().splitlines()[-1]
    assert 'pip install "hauq[jax]"' in last and "Traceback" not in res.stderr, res.stderr


#: The learning libraries only :mod:`agents.backends` may import inside ``agents``.
BACKEND_LIBRARIES = {"jax", "jaxlib", "sbx", "flax", "optax"}


def test_only_the_backend_module_imports_the_jax_libraries():
    found = [f"{p.relative_to(ROOT)}: {name}" for p in sorted((ROOT / "agents").rglob("*.py"))
             if p.name != "backends.py"
             for name in sorted(imported_modules(p) & BACKEND_LIBRARIES)]
    assert found == []


#: Writes the top-level names of the modules a process loaded to $HAUQ_TEST_MODULES at exit.
MODULE_LOG = textwrap.dedent("""
    import atexit, os, sys

    def _log():
        names = sorted({m.split(".")[0] for m in sys.modules})
        with open(os.environ["HAUQ_TEST_MODULES"], "w") as fh:
            fh.write("\\n".join(names))

    atexit.register(_log)
""")
LEARNING_LIBRARIES = {"torch", "stable_baselines3", "sb3_contrib", *BACKEND_LIBRARIES}


def _loaded_by(tmp_path: Path, *args: str) -> set[str]:
    """The top-level modules ``python *args`` loads (it must exit 0)."""
    site = tmp_path / "site"
    site.mkdir(exist_ok=True)
    (site / "sitecustomize.py").write_text(MODULE_LOG)
    log = tmp_path / "modules.txt"
    env = {**os.environ, "HAUQ_TEST_MODULES": str(log),
           "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    res = subprocess.run([sys.executable, *args], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    return set(log.read_text().split())


def test_a_controller_evaluation_loads_no_learning_library(tmp_path):
    """evaluate.py on controllers, and a sweep's evaluation of a controller, with every
    extra installed: neither torch nor JAX is imported (nor is the module-log a dud: a
    learned policy's evaluation loads torch)."""
    loaded = _loaded_by(tmp_path, str(ROOT / "evaluate.py"), "--policy", "pid", "dob",
                        "--episodes", "1", "--gust", "none", "--no-plots", "--no-progress",
                        "--out", str(tmp_path / "eval"))
    assert loaded & LEARNING_LIBRARIES == set()
    ev = {"id": "pid__randomized", "hash": "h", "policy": "pid", "algo": "pid",
          "trial": None, "scenario": "randomized", "episodes": 2, "seed": 2_000_000,
          "gust": "standard"}
    code = (f"from sweeps.jobs import run_evaluation; "
            f"r = run_evaluation({ev!r}, {str(tmp_path / 'sweep')!r}); "
            "assert r['status'] == 'done', r")
    assert _loaded_by(tmp_path, "-c", code) & LEARNING_LIBRARIES == set()
    learned = _loaded_by(tmp_path, str(ROOT / "evaluate.py"), "--policy", "ppo",
                         "--episodes", "1", "--gust", "none", "--no-plots", "--no-progress",
                         "--out", str(tmp_path / "eval-ppo"))
    assert "torch" in learned and not learned & BACKEND_LIBRARIES


#: The tools that fly an env: they read what it publishes (its spaces, ``metadata``,
#: ``info``), never its simulator.
TOOLS = ("agents", "baselines", "sweeps", "hauq_env/evaluation", "evaluate.py", "train.py",
         "sweep.py")


def test_no_tool_reads_the_simulator():
    found = []
    for tool in TOOLS:
        paths = [ROOT / tool] if tool.endswith(".py") else sorted((ROOT / tool).rglob("*.py"))
        for path in paths:
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Attribute) and node.attr == "sim":
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert found == []


#: The modules that name a folder's files, one home per folder kind.
NAME_HOMES = ("agents/run_folder.py", "agents/bundle.py", "sweeps/layout.py",
              "hauq_env/evaluation/results.py", "tuning/layout.py", "hauq_env/fileio.py")


def test_file_names_are_typed_only_in_their_homes():
    """A run folder's, a bundle's, a sweep folder's, a results folder's and a study
    folder's file names are constants of their home module; code elsewhere uses them."""
    import importlib

    names = set()
    for home in NAME_HOMES:
        module = importlib.import_module(home.removesuffix(".py").replace("/", "."))
        names |= {v for k in module.__all__ if isinstance(v := getattr(module, k, None), str)
                  and "." in v}
    found = []
    for package in ("agents", "baselines", "sweeps", "tuning", "hauq_env"):
        for path in sorted((ROOT / package).rglob("*.py")):
            if str(path.relative_to(ROOT)) in NAME_HOMES:
                continue
            tree = ast.parse(path.read_text(), str(path))
            docstrings = {id(n.body[0].value) for n in ast.walk(tree)
                          if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef))
                          and n.body and isinstance(n.body[0], ast.Expr)}
            for node in ast.walk(tree):
                if (isinstance(node, ast.Constant) and node.value in names
                        and id(node) not in docstrings):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {node.value}")
    assert found == []
