"""A trained stable-baselines3 model and its normalisation statistics behind the same
``predict`` protocol as the reference controllers."""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecNormalize

from agents.algorithms import ALGORITHM_NAMES, algorithm_class
from hauq_env.envs import task

__all__ = ["LearnedPolicy", "resolve_model_files", "SHIPPED_MODELS", "load_learned"]

#: The models shipped with the repository, one folder per policy name.
SHIPPED_MODELS = Path(__file__).resolve().parents[1] / "models"


def resolve_model_files(path: Path, which: str = "best") -> tuple[Path, Path | None, str | None]:
    """``(model.zip, vecnormalize.pkl or None, algo or None)`` of a run folder or a zip.

    A folder is a run folder (``train.py``) or a shipped model folder: ``which="best"``
    takes ``best_model.zip`` (with ``best_vecnormalize.pkl``) when it exists, else
    ``model.zip`` (with ``vecnormalize.pkl``). The algorithm is read from the folder's
    ``config.yml`` when present.

    Raises:
        ValueError: the path does not exist or holds no model.
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"model path {path} does not exist")
    if path.is_file():
        if path.suffix != ".zip":
            raise ValueError(f"model path {path} is not a .zip model or a run folder")
        stem = "best_" if path.name.startswith("best_") else ""
        norm = path.parent / f"{stem}vecnormalize.pkl"
        return path, (norm if norm.exists() else None), _algo_of(path.parent)
    candidates = (["best_model.zip", "model.zip"] if which == "best" else ["model.zip"])
    for name in candidates:
        zip_path = path / name
        if zip_path.exists():
            stem = "best_" if name.startswith("best_") else ""
            norm = path / f"{stem}vecnormalize.pkl"
            return zip_path, (norm if norm.exists() else None), _algo_of(path)
    raise ValueError(f"{path} holds no model ({' or '.join(candidates)} missing)")


def _algo_of(folder: Path) -> str | None:
    cfg = folder / "config.yml"
    if not cfg.exists():
        return None
    data = yaml.safe_load(cfg.read_text()) or {}
    return data.get("algo")


class LearnedPolicy:
    """SB3's ``predict`` protocol for a trained model.

    Observations are normalised with the training statistics (a ``VecNormalize``
    loaded with ``training=False, norm_reward=False``) before the model sees them.

    Args:
        model: the trained algorithm.
        normalizer: its ``VecNormalize`` statistics, or ``None`` if it used none.
    """

    def __init__(self, model: BaseAlgorithm, normalizer: VecNormalize | None = None) -> None:
        self.model = model
        self.normalizer = normalizer
        if normalizer is not None:
            normalizer.training = False
            normalizer.norm_reward = False

    @classmethod
    def load(cls, path: Path | str, algo: str | None = None, which: str = "best",
             device: str = "cpu") -> LearnedPolicy:
        """Load a run folder, a shipped model folder or a ``.zip``.

        Raises:
            ValueError: missing files, an algorithm that does not match the folder's,
                or a model whose spaces do not fit ``HAUQTakeoff-v0``.
        """
        zip_path, norm_path, folder_algo = resolve_model_files(Path(path), which)
        if algo is not None and folder_algo is not None and algo != folder_algo:
            raise ValueError(f"{path} holds a {folder_algo} model, not {algo}")
        name = algo or folder_algo
        if name not in ALGORITHM_NAMES:
            raise ValueError(f"cannot tell the algorithm of {zip_path}; pass one of "
                             f"{', '.join(ALGORITHM_NAMES)}")
        try:
            model = algorithm_class(name).load(zip_path, device=device)
        except Exception as exc:  # a corrupt or foreign zip
            raise ValueError(f"{zip_path} is not a loadable {name} model: {exc}") from None
        if model.observation_space.shape != (task.OBS_DIM,) or model.action_space.shape != (4,):
            raise ValueError(
                f"{zip_path} was trained on observations {model.observation_space.shape} and "
                f"actions {model.action_space.shape}; HAUQTakeoff-v0 has ({task.OBS_DIM},), (4,)")
        normalizer = None
        if norm_path is not None:
            with open(norm_path, "rb") as fh:
                normalizer = pickle.load(fh)
            if not isinstance(normalizer, VecNormalize):
                raise ValueError(f"{norm_path} does not hold VecNormalize statistics")
        return cls(model, normalizer)

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Observations as the model saw them in training."""
        if self.normalizer is None:
            return obs
        return self.normalizer.normalize_obs(np.asarray(obs, dtype=np.float32))

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float32)
        if obs.shape[-1:] != (task.OBS_DIM,) or obs.ndim not in (1, 2):
            raise ValueError(f"observation has shape {obs.shape}; expected ({task.OBS_DIM},) "
                             f"or (n, {task.OBS_DIM})")
        action, state = self.model.predict(self.normalize(obs), state=state,
                                           episode_start=episode_start,
                                           deterministic=deterministic)
        return np.asarray(action, dtype=np.float32), state  # SB3 already bounds it


def load_learned(model: Any = None, *, algo: str, path: Path | str | None = None,
                 name: str | None = None, **_: Any) -> LearnedPolicy:
    """The policy registry's factory of learned policies.

    Args:
        model: the nominal model (unused: a trained policy brings its own knowledge).
        algo: the algorithm (``ALGORITHM_NAMES``).
        path: a run folder, a model folder or a ``.zip``; default the model shipped in
            ``models/<name>/``.
        name: the registry name (the shipped folder's name).

    Raises:
        ValueError: as :meth:`LearnedPolicy.load`; a missing shipped model names the
            ``train.py`` command that makes one.
    """
    if path is not None:
        return LearnedPolicy.load(path, algo=algo)
    folder = SHIPPED_MODELS / (name or algo)
    try:
        return LearnedPolicy.load(folder, algo=algo)
    except ValueError as exc:
        raise ValueError(f"{exc} (train one with: python train.py --algo {algo})") from None
