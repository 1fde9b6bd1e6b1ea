"""A trained model and everything that goes with it, as one folder written as a whole.

A *bundle* folder holds::

    model.zip            the stable-baselines3 model
    vecnormalize.npz     its observation (and return) normalisation statistics, plain arrays
    replay_buffer.pkl    the replay buffer of an off-policy learner (checkpoints only)
    resume_state.pkl     the generators' and the training env's state (checkpoints only;
                         agents.resume_state)
    manifest.json        algorithm, timesteps, scenario, normalisation settings, and the
                         SHA-256 of every other file; written last

It is built under a temporary name and renamed into place (``hauq_env.fileio``), so it is
either complete or absent: a model never travels without its statistics. A *slot* is a
folder of bundles named ``step-<timesteps>`` (the run folder's ``checkpoints/``, ``best/``
and ``final/``); its model is the newest complete bundle (:func:`newest_bundle`).

The statistics are stored without pickle (``numpy.load(..., allow_pickle=False)``), so
loading them runs no code. ``model.zip`` and ``replay_buffer.pkl`` are stable-baselines3's
own formats and, like ``resume_state.pkl``, contain pickles: load only files you trust.
"""

from __future__ import annotations

import json
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hauq_env.fileio import TEMP_MARK, atomic_save, sha256_file, staged_folder

__all__ = ["MANIFEST", "MODEL", "STATS", "REPLAY_BUFFER", "RESUME_STATE", "Normalization",
           "save_bundle", "read_manifest", "verify_bundle", "is_bundle", "newest_bundle",
           "bundle_name", "prune_slot", "bundles"]

MANIFEST = "manifest.json"
MODEL = "model.zip"
STATS = "vecnormalize.npz"
REPLAY_BUFFER = "replay_buffer.pkl"
RESUME_STATE = "resume_state.pkl"
_STEP_NAME = re.compile(r"step-(\d+)")
_FORMAT = 1


@dataclass(frozen=True)
class Normalization:
    """``VecNormalize`` statistics and settings as plain arrays.

    :meth:`normalize_obs` is stable-baselines3's ``VecNormalize.normalize_obs`` formula,
    bit for bit; :meth:`to_vecnormalize` rebuilds a ``VecNormalize`` equal to the one
    ``VecNormalize.load`` would give.
    """

    obs_mean: np.ndarray
    obs_var: np.ndarray
    obs_count: float
    ret_mean: np.ndarray
    ret_var: np.ndarray
    ret_count: float
    clip_obs: float
    clip_reward: float
    gamma: float
    epsilon: float
    norm_obs: bool
    norm_reward: bool

    @classmethod
    def from_vecnormalize(cls, venv: Any) -> Normalization:
        """A frozen copy of a ``VecNormalize``'s statistics."""
        return cls(
            obs_mean=np.array(venv.obs_rms.mean, dtype=np.float64),
            obs_var=np.array(venv.obs_rms.var, dtype=np.float64),
            obs_count=float(venv.obs_rms.count),
            ret_mean=np.array(venv.ret_rms.mean, dtype=np.float64),
            ret_var=np.array(venv.ret_rms.var, dtype=np.float64),
            ret_count=float(venv.ret_rms.count),
            clip_obs=float(venv.clip_obs), clip_reward=float(venv.clip_reward),
            gamma=float(venv.gamma), epsilon=float(venv.epsilon),
            norm_obs=bool(venv.norm_obs), norm_reward=bool(venv.norm_reward))

    def save(self, path: Path | str) -> Path:
        """Write the statistics as ``.npz`` (atomically)."""
        arrays = {k: np.asarray(v) for k, v in self.__dict__.items()}
        return atomic_save(path, lambda tmp: np.savez(tmp, **arrays))

    @classmethod
    def load(cls, path: Path | str) -> Normalization:
        """Read statistics written by :meth:`save`.

        Raises:
            ValueError: a missing, truncated or foreign file (the message names it).
        """
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                fields = {k: data[k] for k in data.files}
        except (OSError, ValueError, EOFError) as exc:
            raise ValueError(f"normalisation statistics {path} cannot be read: {exc}") from None
        names = cls.__dataclass_fields__
        missing = sorted(set(names) - set(fields))
        if missing:
            raise ValueError(f"normalisation statistics {path} lack {', '.join(missing)}")
        kw: dict[str, Any] = {}
        for k in names:
            v = fields[k]
            if k in ("obs_mean", "obs_var", "ret_mean", "ret_var"):
                kw[k] = np.asarray(v, dtype=np.float64)
            elif k in ("norm_obs", "norm_reward"):
                kw[k] = bool(v)
            else:
                kw[k] = float(v)
        stats = cls(**kw)
        if not (np.isfinite(stats.obs_mean).all() and (stats.obs_var >= 0).all()):
            raise ValueError(f"normalisation statistics {path} hold non-finite or negative "
                             "values")
        return stats

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        """Observations as the model saw them in training (float32)."""
        if not self.norm_obs:
            return obs
        return np.clip((obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon),
                       -self.clip_obs, self.clip_obs).astype(np.float32)

    def to_vecnormalize(self, venv: Any, training: bool = True) -> Any:
        """A ``VecNormalize`` around ``venv`` holding these statistics."""
        from stable_baselines3.common.vec_env import VecNormalize

        out = VecNormalize(venv, training=training, norm_obs=self.norm_obs,
                           norm_reward=self.norm_reward, clip_obs=self.clip_obs,
                           clip_reward=self.clip_reward, gamma=self.gamma,
                           epsilon=self.epsilon)
        out.obs_rms.mean, out.obs_rms.var = self.obs_mean.copy(), self.obs_var.copy()
        out.obs_rms.count = self.obs_count
        out.ret_rms.mean, out.ret_rms.var = self.ret_mean.copy(), self.ret_var.copy()
        out.ret_rms.count = self.ret_count
        return out


def bundle_name(timesteps: int) -> str:
    """The folder name of a bundle in a slot: ``step-<timesteps, 12 digits>``."""
    return f"step-{int(timesteps):012d}"


def save_bundle(folder: Path | str, model: Any, normalization: Normalization | None, *,
                algo: str, scenario: str, replay_buffer: bool = False,
                resume_state: bytes | None = None,
                extra: dict[str, Any] | None = None) -> Path:
    """Write ``model`` (and its statistics, and optionally its replay buffer and the
    state a resume needs, :mod:`agents.resume_state`) as the bundle ``folder``, complete
    or not at all.

    Raises:
        FileExistsError: ``folder`` exists.
    """
    folder = Path(folder)
    with staged_folder(folder) as stage:
        model.save(stage / MODEL)
        files = [MODEL]
        if normalization is not None:
            normalization.save(stage / STATS)
            files.append(STATS)
        if replay_buffer:
            model.save_replay_buffer(stage / REPLAY_BUFFER)
            files.append(REPLAY_BUFFER)
        if resume_state is not None:
            (stage / RESUME_STATE).write_bytes(resume_state)
            files.append(RESUME_STATE)
        manifest = {
            "format": _FORMAT, "algo": algo, "scenario": scenario,
            "timesteps": int(model.num_timesteps), "normalize": normalization is not None,
            "files": {f: {"sha256": sha256_file(stage / f),
                          "bytes": (stage / f).stat().st_size} for f in files},
            **(extra or {}),
        }
        (stage / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
    return folder


def read_manifest(folder: Path | str) -> dict[str, Any]:
    """A bundle's manifest.

    Raises:
        ValueError: no manifest, or one that is not a bundle manifest.
    """
    path = Path(folder) / MANIFEST
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{folder} is not a model folder (no {MANIFEST})") from None
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path} cannot be read: {exc}") from None
    if not isinstance(data, dict) or "files" not in data or MODEL not in data["files"]:
        raise ValueError(f"{path} is not a model manifest (no {MODEL} entry)")
    return data


def verify_bundle(folder: Path | str, *, hashes: bool = True) -> dict[str, Any]:
    """Check that every file the manifest names is there, with its size (and SHA-256);
    returns the manifest.

    Raises:
        ValueError: naming the first missing or altered file.
    """
    folder = Path(folder)
    manifest = read_manifest(folder)
    listed = STATS in manifest["files"]
    if manifest.get("normalize") and not listed:
        raise ValueError(f"{folder}: trained with normalisation but {STATS} is not listed")
    if not listed and (folder / STATS).exists():
        raise ValueError(f"{folder} holds {STATS}, which its manifest does not list "
                         f"(normalize: {manifest.get('normalize')!r}): the manifest was "
                         "altered or belongs to another model; refused rather than flown "
                         "without its statistics")
    if listed and manifest.get("normalize") is not True:
        raise ValueError(f"{folder}: its manifest lists {STATS} but says normalize: "
                         f"{manifest.get('normalize')!r}; refused")
    for name, entry in manifest["files"].items():
        path = folder / name
        if not path.is_file():
            raise ValueError(f"{path} is missing (listed in {folder / MANIFEST})")
        if path.stat().st_size != entry["bytes"]:
            raise ValueError(f"{path} has {path.stat().st_size} bytes, the manifest says "
                             f"{entry['bytes']}: truncated or replaced")
        if hashes and sha256_file(path) != entry["sha256"]:
            raise ValueError(f"{path} does not match the SHA-256 in {folder / MANIFEST}")
    return manifest


def is_bundle(folder: Path | str, *, hashes: bool = False) -> bool:
    """Whether ``folder`` is a complete bundle."""
    try:
        verify_bundle(folder, hashes=hashes)
    except ValueError:
        return False
    return True


def bundles(slot: Path | str) -> list[tuple[int, Path]]:
    """``(timesteps, folder)`` of every step-named folder in a slot, oldest first
    (complete or not; temporary folders excluded)."""
    slot = Path(slot)
    found = []
    if slot.is_dir():
        for p in slot.iterdir():
            m = _STEP_NAME.fullmatch(p.name)
            if m and p.is_dir() and TEMP_MARK not in p.name:
                found.append((int(m.group(1)), p))
    return sorted(found)


def newest_bundle(slot: Path | str, *, hashes: bool = True) -> tuple[Path, list[Path]]:
    """The newest complete bundle of a slot, and the newer incomplete ones passed over.

    Raises:
        ValueError: the slot holds no complete bundle.
    """
    skipped: list[Path] = []
    for _, folder in reversed(bundles(slot)):
        if is_bundle(folder, hashes=hashes):
            return folder, skipped
        skipped.append(folder)
    raise ValueError(f"{slot} holds no complete model (a step-* folder with its "
                     f"{MANIFEST})" + (f"; incomplete: {', '.join(p.name for p in skipped)}"
                                       if skipped else ""))


def prune_slot(slot: Path | str, keep: Path) -> None:
    """Remove every bundle of a slot but ``keep`` (call after ``keep`` is in place)."""
    for _, folder in bundles(slot):
        if folder != Path(keep):
            shutil.rmtree(folder, ignore_errors=True)
