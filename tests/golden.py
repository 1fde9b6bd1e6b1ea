"""Golden trajectory and evaluation hashes: the proof that a refactor changed no behaviour.

A hash covers every byte a caller sees: observations, rewards, flags and the whole
``info`` (nested dicts, arrays, strings) of seeded rollouts of every registered
scenario (single env and native vector env), and the per-policy summaries and
``episodes.csv`` of ``evaluate.py`` on fixed seeds.

Compare with the stored hashes, or regenerate them (only after a change that is meant
to alter behaviour, and say so in the commit)::

    python -m tests.golden
    python -m tests.golden --write

The hashes are kept per processor kind (:func:`platform_key`: architecture, vendor and
the SIMD level numpy's dispatched kernels use): the same code and seeds give other bits of
floating-point results with AVX-512 than with AVX2, numpy's float64 ``exp``/``sin``/``cos``
then taking other code paths (measured with the same code on two AMD EPYC machines, one
with AVX-512 and one without: 28 of the 34 hashes differ, the deterministic cases agree;
``NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL"`` on the first gives the second's bits, with
a numba cache compiled under the same setting: kernels cached under the other one keep its
bits, so give such a run its own ``NUMBA_CACHE_DIR``). An Intel Xeon's set and the AVX-512
EPYC's agree on every case but one ``evaluate.py`` run (a trained policy's network among
its inputs), so the vendor stays in the key. Each kind has its own set. ``--write``
writes the set of the processor it runs on and drops the cases whose hash it changed from
the other kinds' sets (only a machine of that kind can compute them again); a case a set
lacks, or a processor kind without a set, is skipped, saying so, until a set is written
there from code whose behaviour is known to be the same (a checkout of the commit that
wrote the others).
"""

from __future__ import annotations

import hashlib
import json
import platform
import struct
import sys
import tempfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import hauq_env

GOLDEN_FILE = Path(__file__).resolve().parent / "data" / "golden.json"
ROOT = Path(__file__).resolve().parents[1]

#: evaluate.py runs whose summaries are kept: (name, arguments).
EVALUATIONS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("paper-mode", ("--policy", "dob", "pid", "ppo", "sac", "--scenario", "randomized",
                    "--episodes", "3", "--seed", "11")),
    ("physical", ("--policy", "dob-physical", "pid", "ppo", "--model", "models/ppo-physical",
                  "--scenario", "physical", "--episodes", "2", "--seed", "7")),
)


def simd_level() -> str:
    """The widest SIMD level of numpy's dispatched kernels here: ``avx512``, ``avx2`` or
    ``baseline`` (any other architecture, or an x86 without AVX2); features turned off with
    ``NPY_DISABLE_CPU_FEATURES`` count as absent."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as features
    if features.get("AVX512_SKX"):
        return "avx512"
    return "avx2" if features.get("AVX2") else "baseline"


def platform_key() -> str:
    """``<machine>-<processor vendor>-<numpy SIMD level>``, e.g.
    ``x86_64-AuthenticAMD-avx2``: which stored set of hashes applies here."""
    vendor = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("vendor_id"):
                    vendor = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{platform.machine()}-{vendor}-{simd_level()}"


def stored() -> dict[str, dict[str, str]] | None:
    """The stored hashes of this processor kind (``None``: none stored)."""
    return json.loads(GOLDEN_FILE.read_text()).get(platform_key())


def _feed(h: Any, value: Any) -> None:
    """Canonical bytes of ``value`` into the hash ``h`` (type-tagged, keys sorted)."""
    if isinstance(value, dict):
        h.update(b"{")
        for k in sorted(value):
            h.update(repr(k).encode())
            _feed(h, value[k])
        h.update(b"}")
    elif isinstance(value, (list, tuple)):
        h.update(b"[")
        for v in value:
            _feed(h, v)
        h.update(b"]")
    elif isinstance(value, np.ndarray):
        if value.dtype == object:
            h.update(b"O" + repr(value.shape).encode())
            _feed(h, value.tolist())
        else:
            h.update(value.dtype.str.encode() + repr(value.shape).encode())
            h.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, (bool, np.bool_)):
        h.update(b"b1" if value else b"b0")
    elif isinstance(value, (int, np.integer)):
        h.update(b"i" + str(int(value)).encode())
    elif isinstance(value, (float, np.floating)):
        h.update(b"f" + struct.pack("<d", float(value)))
    elif value is None or isinstance(value, str):
        h.update(b"s" + repr(value).encode())
    else:
        raise TypeError(f"cannot hash {type(value).__name__}: {value!r}")


def _actions(rng: np.random.Generator, n: int, shape: tuple[int, ...]) -> np.ndarray:
    """Near-hover open-loop commands with noise: enough to fly, tilt and crash."""
    return np.clip(0.05 + 0.15 * rng.standard_normal((n, *shape)), -1, 1).astype(np.float32)


def single_env_hash(scenario: str, steps: int = 300, seed: int = 3) -> str:
    """Hash of a seeded single-env rollout (resets with new seeds after each end)."""
    h = hashlib.sha256()
    env = gym.make(hauq_env.ENV_ID, scenario=scenario)
    actions = _actions(np.random.default_rng(1234), steps, (4,))
    obs, info = env.reset(seed=seed)
    _feed(h, [obs, info])
    episode = 0
    for a in actions:
        out = env.step(a)
        _feed(h, list(out))
        if out[2] or out[3]:
            episode += 1
            _feed(h, list(env.reset(seed=seed + 100 * episode)))
    env.close()
    return h.hexdigest()


def vector_env_hash(scenario: str, num_envs: int, autoreset: str, steps: int = 120,
                    seed: int = 5) -> str:
    """Hash of a seeded native vector-env rollout with autoresets."""
    h = hashlib.sha256()
    envs = gym.make_vec(hauq_env.ENV_ID, num_envs=num_envs,
                        vectorization_mode="vector_entry_point", scenario=scenario,
                        autoreset_mode=autoreset, max_episode_steps=50)
    actions = _actions(np.random.default_rng(99), steps, (num_envs, 4))
    _feed(h, list(envs.reset(seed=seed)))
    for a in actions:
        _feed(h, list(envs.step(a)))
    envs.close()
    return h.hexdigest()


def evaluation_hash(args: tuple[str, ...]) -> str:
    """Hash of ``evaluate.py``'s per-policy summary and ``episodes.csv`` for ``args``."""
    sys.path.insert(0, str(ROOT))
    import evaluate

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        resolved = [str(ROOT / a) if a.startswith("models/") else a for a in args]
        rc = evaluate.main([*resolved, "--out", str(out), "--no-plots", "--no-progress"])
        if rc != 0:
            raise RuntimeError(f"evaluate.py {' '.join(args)} exited {rc}")
        summary = json.loads((out / "summary.json").read_text())["policies"]
        h = hashlib.sha256()
        h.update(json.dumps(summary, sort_keys=True).encode())
        h.update((out / "episodes.csv").read_bytes())
        return h.hexdigest()


def vector_cases() -> list[tuple[str, int, str]]:
    """(scenario, num_envs, autoreset mode) of the vector-env hashes: every scenario in
    both modes at a serial batch size, two at a batch size that runs threaded."""
    cases = [(s, 3, m) for s in sorted(hauq_env.SCENARIOS) for m in ("NextStep", "SameStep")]
    return [*cases, ("randomized", 40, "NextStep"), ("physical", 40, "SameStep")]


def compute_all() -> dict[str, dict[str, str]]:
    return {
        "single": {s: single_env_hash(s) for s in sorted(hauq_env.SCENARIOS)},
        "vector": {f"{s}/{n}/{m}": vector_env_hash(s, n, m) for s, n, m in vector_cases()},
        "evaluate": {name: evaluation_hash(args) for name, args in EVALUATIONS},
    }


def main(argv: list[str]) -> int:
    hashes = compute_all()
    key = platform_key()
    if "--write" in argv:
        everything = json.loads(GOLDEN_FILE.read_text()) if GOLDEN_FILE.is_file() else {}
        old = everything.get(key, {})
        changed = [(kind, case) for kind, cases in hashes.items() for case, digest in
                   cases.items() if kind in old and old[kind].get(case) not in (None, digest)]
        for other, cases in everything.items():  # only a machine of that kind can redo them
            if other != key:
                for kind, case in changed:
                    cases.get(kind, {}).pop(case, None)
        everything[key] = hashes
        GOLDEN_FILE.parent.mkdir(parents=True, exist_ok=True)
        tmp = GOLDEN_FILE.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(everything, indent=2, sort_keys=True) + "\n")
        tmp.replace(GOLDEN_FILE)
        print(f"wrote the {key} hashes of {GOLDEN_FILE}"
              + (f"; dropped {len(changed)} changed cases from the other processor kinds' sets"
                 if changed else ""))
        return 0
    golden = stored()
    if golden is None:
        print(f"golden hashes: none stored for {key}")
        return 1
    changed = [f"{kind}/{case}" for kind, cases in hashes.items() for case, digest in
               cases.items() if golden.get(kind, {}).get(case) != digest]
    print("golden hashes: " + ("all equal" if not changed else "changed: " + ", ".join(changed)))
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
