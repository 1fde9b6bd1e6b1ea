"""A trained stable-baselines3 model and its normalisation statistics behind the same
``predict`` protocol as the reference controllers.

What can be loaded (:func:`resolve_model`):

- a model folder (:mod:`agents.bundle`: ``model.zip``, ``vecnormalize.npz``,
  ``manifest.json``), such as ``models/ppo/`` or a run folder's ``best/step-...``;
- a run folder of ``train.py``: the newest complete bundle of its ``best/`` slot
  (``which="best"``, the default) or of its ``final/`` slot (``which="final"``);
- a bare ``.zip``: the model alone, without normalisation (only what the user names is
  loaded; nothing beside it is picked up).

``model.zip`` is stable-baselines3's format, which holds pickled objects: loading a model
runs code from the file, so load only models you trust. ``safe=True`` replaces every
pickled entry of the zip by a known value first (``custom_objects``), so that no pickle in
it is loaded; the policy weights are read with ``torch.load(weights_only=True)``. A JAX
(sbx) model keeps its weights inside the pickled policy, so safe loading does not apply to
it and is refused. A model of one backend given to the other's loader is refused by name
(:func:`zip_backend`).
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm

from agents.algorithms import ALGORITHM_NAMES, ALGORITHMS, algorithm_class, load_model, twin_on
from agents.backends import BACKENDS, Backend
from agents.bundle import MANIFEST, MODEL, STATS, Normalization, newest_bundle, verify_bundle
from agents.run_folder import ZOO_BEST_MODEL, ZOO_STATS
from hauq_env.envs import task
from hauq_env.envs.history import FrameHistory

__all__ = ["LearnedPolicy", "ModelFiles", "resolve_model", "SHIPPED_MODELS", "load_learned",
           "check_shipped", "zip_backend"]

#: The models shipped with the repository, one folder per policy name.
SHIPPED_MODELS = Path(__file__).resolve().parents[1] / "models"
#: ``sha256sum``-format list of every shipped file (checked before a shipped model loads).
SHIPPED_SUMS = SHIPPED_MODELS / "SHA256SUMS"


@dataclass(frozen=True)
class ModelFiles:
    """What :func:`resolve_model` found.

    Attributes:
        model: the ``model.zip``.
        stats: its normalisation statistics, or ``None`` (trained without, or a bare zip).
        manifest: the bundle's manifest (empty for a bare zip).
        warnings: lines for the user (e.g. a bare zip without statistics).
    """

    model: Path
    stats: Path | None
    manifest: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    @property
    def algo(self) -> str | None:
        return self.manifest.get("algo")

    @property
    def scenario(self) -> str | None:
        """The scenario the model was trained on (``None`` if unknown)."""
        return self.manifest.get("scenario")

    @property
    def history(self) -> int | None:
        """The observation frames the model was trained on (``None`` if unknown)."""
        value = self.manifest.get("history")
        return None if value is None else int(value)


def resolve_model(path: Path | str, which: str = "best") -> ModelFiles:
    """The model (and statistics) a path names; see the module docstring.

    Raises:
        ValueError: the path does not exist, holds no complete model, or a model folder
            whose manifest lists statistics that are missing or altered.
    """
    path = Path(path)
    if which not in ("best", "final"):
        raise ValueError(f"which={which!r} must be 'best' or 'final'")
    if not path.exists():
        raise ValueError(f"model path {path} does not exist")
    if path.is_file():
        if path.suffix != ".zip":
            raise ValueError(f"model path {path} is not a .zip model or a model folder")
        return ModelFiles(path, None, {}, (
            f"{path} is a bare model: flown without normalisation statistics (give its "
            "model folder to use them)",))
    if (path / MODEL).is_file():  # a model folder
        if not (path / MANIFEST).is_file():
            raise ValueError(f"{path} holds {MODEL} without its manifest.json: not a "
                             "complete model folder (give the .zip itself to fly it without "
                             "statistics)")
        return _bundle_files(path)
    if (path / which).is_dir():  # a run folder
        folder, _ = newest_bundle(path / which)
        return _bundle_files(folder)
    if (path / ZOO_BEST_MODEL).exists() or (path / ZOO_STATS).exists():
        raise ValueError(f"{path} is a run folder of an older layout (pickled statistics); "
                         "retrain it, or load its .zip alone")
    raise ValueError(f"{path} holds no model (no {MODEL} with its manifest.json, no {which}/ "
                     "slot)")


def zip_backend(path: Path | str) -> Backend | None:
    """Which backend wrote an SB3-format ``model.zip``, read without unpickling anything
    (:meth:`agents.backends.Backend.owns_zip`), or ``None`` when the file shows none (not a
    model zip)."""
    try:
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
            data = json.loads(zf.read("data")) if "data" in names else {}
    except (OSError, zipfile.BadZipFile, ValueError):
        return None
    data = data if isinstance(data, dict) else {}
    return next((b for b in BACKENDS.values() if b.owns_zip(names, data)), None)


def _check_backend(files: ModelFiles, algo: str) -> None:
    """Refuse a model zip written by the other backend than ``algo``'s, naming the
    algorithm to load it as."""
    found, wanted = zip_backend(files.model), ALGORITHMS[algo].backend
    if found is not None and found is not wanted:
        twin = twin_on(algo, found)
        hint = f"; load it as {twin}" if twin else ""
        raise ValueError(f"{files.model} is a {found.label} model, not a "
                         f"{wanted.label} {algo} model{hint}")


def _bundle_files(folder: Path) -> ModelFiles:
    """A model folder's files; refused where its manifest says it has no statistics but
    the hyperparameters it records say it was trained normalised (flown raw, such a model
    would see observations it never saw in training)."""
    manifest = verify_bundle(folder)
    stats = folder / STATS if manifest.get("normalize") else None
    hyper = manifest.get("hyperparams")
    trained = hyper.get("normalize") if isinstance(hyper, dict) else None
    if stats is None and _normalised_observations(trained):
        raise ValueError(f"{folder}: its hyperparameters say it was trained with normalised "
                         f"observations (normalize: {str(trained)[:60]!r}) but its manifest "
                         f"lists no {STATS}: the folder is damaged")
    return ModelFiles(folder / MODEL, stats, manifest)


def _normalised_observations(normalize: Any) -> bool:
    """Whether a hyperparameter file's ``normalize`` (a bool, a mapping of
    ``VecNormalize``'s arguments, or the zoo's string of one) normalises observations."""
    from agents.zoo_syntax import parse_kwargs

    if isinstance(normalize, str):
        try:
            normalize = parse_kwargs(normalize, "normalize")
        except ValueError:
            return normalize.strip().lower() == "true"
    if isinstance(normalize, dict):
        return bool(normalize) and bool(normalize.get("norm_obs", True))
    return normalize is True


def check_shipped(folder: Path | str) -> None:
    """Check a shipped model folder's files against ``models/SHA256SUMS``.

    Raises:
        ValueError: a listed file is missing or differs, or the folder is not listed.
    """
    from hauq_env.fileio import sha256_file

    folder = Path(folder).resolve()
    if not folder.exists():
        raise ValueError(f"no {folder.name} model ships with hauq ({folder} does not exist); "
                         "give a model folder or run folder")
    entries = [line.split(maxsplit=1) for line in SHIPPED_SUMS.read_text().splitlines()
               if line.strip()]
    mine = [(h, SHIPPED_MODELS / name.strip().lstrip("*")) for h, name in entries
            if (SHIPPED_MODELS / name.strip().lstrip("*")).resolve().parent == folder]
    if not mine:
        raise ValueError(f"{folder} is not listed in {SHIPPED_SUMS}")
    for digest, path in mine:
        if not path.is_file() or sha256_file(path) != digest:
            raise ValueError(f"{path} does not match {SHIPPED_SUMS}: the shipped model was "
                             "changed or damaged")


def _safe_custom_objects(files: ModelFiles, algo: str) -> dict[str, Any]:
    """``custom_objects`` that replace every pickled entry of an SB3 zip's ``data`` with
    values rebuilt from the bundle's manifest (its plain hyperparameters) and the env.

    Raises:
        ValueError: a bare zip, a manifest without hyperparameters, or a pickled entry
            this function does not know.
    """
    from agents.config import split_hyperparams
    from hauq_env.envs.spaces import env_spaces
    from hauq_env.params import TerminationParams

    if "hyperparams" not in files.manifest:
        raise ValueError(f"safe loading of {files.model} needs a model folder whose "
                         "manifest records its hyperparameters")
    _, kwargs = split_hyperparams(files.manifest["hyperparams"])
    with zipfile.ZipFile(files.model) as zf:
        data = json.loads(zf.read("data"))
    act, obs = env_spaces(TerminationParams(), files.history or 1)
    cls = algorithm_class(algo)
    known: dict[str, Any] = {
        "observation_space": obs, "action_space": act,
        "policy_class": cls.policy_aliases["MlpPolicy"],
        "policy_kwargs": kwargs.get("policy_kwargs", {}),
        "lr_schedule": _constant(0.0), "clip_range": _constant(0.2),
        "train_freq": kwargs.get("train_freq", 1),
        "rollout_buffer_class": None, "replay_buffer_class": None,
        "_last_obs": None, "_last_episode_starts": None, "_last_original_obs": None,
        "ep_info_buffer": None, "ep_success_buffer": None,
        # TQC keeps its automatic entropy target as a numpy scalar: -dim(action)
        "target_entropy": _target_entropy(kwargs.get("target_entropy", "auto"), act),
    }
    pickled = [k for k, v in data.items() if isinstance(v, dict) and ":serialized:" in v]
    unknown = [k for k in pickled if k not in known]
    if unknown:
        raise ValueError(f"{files.model}: safe loading does not know the pickled entries "
                         f"{', '.join(unknown)}; load it without safe=True if you trust it")
    return {k: known[k] for k in pickled}


def _target_entropy(value: Any, action_space: Any) -> Any:
    """The entropy target SB3 and sb3-contrib compute from ``target_entropy``."""
    if value == "auto":
        return np.float32(-np.prod(action_space.shape))
    return float(value)


def _constant(value: float) -> Any:
    from stable_baselines3.common.utils import ConstantSchedule

    return ConstantSchedule(value)


class LearnedPolicy:
    """SB3's ``predict`` protocol for a trained model.

    Observations are normalised with the training statistics (stable-baselines3's
    ``VecNormalize`` formula) before the model sees them. A model trained with
    observation history (``frame_stack: k``, :mod:`hauq_env.envs.history`) takes either
    the stacked observations of an env made with ``history=k`` or the one-frame
    observations of the plain env, which it stacks itself (one stack per batch row,
    started anew where ``episode_start`` is true, as ``VecFrameStack`` does on a reset),
    so controllers and learned policies fly the same env.

    Args:
        model: the trained algorithm.
        normalization: its statistics, or ``None`` if it was trained without.
        files: where it came from (``None`` for a model built in memory).

    Raises:
        ValueError: a model whose observations are not whole frames, or whose frames
            contradict the ``history`` its manifest records.
    """

    def __init__(self, model: BaseAlgorithm, normalization: Normalization | None = None,
                 files: ModelFiles | None = None) -> None:
        self.model = model
        self.normalization = normalization
        self.files = files
        shape = tuple(model.observation_space.shape or ())
        where = files.model if files is not None else "the model"
        if len(shape) != 1 or shape[0] % task.OBS_DIM or not shape[0]:
            raise ValueError(
                f"{where} was trained on observations {shape}; HAUQTakeoff-v0 has "
                f"({task.OBS_DIM} k,) for a history of k frames")
        #: Observation frames the model reads (1: the plain observation).
        self.history = shape[0] // task.OBS_DIM
        recorded = files.history if files is not None else None
        if recorded is not None and recorded != self.history:
            raise ValueError(f"{where} reads {self.history} observation frames but its "
                             f"manifest records history={recorded}: the folder is damaged")
        self._frames: FrameHistory | None = None

    @classmethod
    def load(cls, path: Path | str, algo: str | None = None, which: str = "best",
             device: str = "cpu", safe: bool = False) -> LearnedPolicy:
        """Load a model folder, a run folder or a bare ``.zip``.

        Raises:
            ValueError: missing or altered files, an algorithm that does not match the
                folder's, or a model whose spaces do not fit ``HAUQTakeoff-v0``.
        """
        files = resolve_model(path, which)
        if algo is not None and files.algo is not None and algo != files.algo:
            raise ValueError(f"{path} holds a {files.algo} model, not {algo}")
        name = algo or files.algo
        if name not in ALGORITHM_NAMES:
            raise ValueError(f"cannot tell the algorithm of {files.model}; pass one of "
                             f"{', '.join(ALGORITHM_NAMES)}")
        _check_backend(files, name)
        if safe and not ALGORITHMS[name].backend.safe_loading:
            raise ValueError(f"safe loading does not apply to {name} models: a "
                             f"{ALGORITHMS[name].backend.label} model keeps its weights in a "
                             f"pickle inside {files.model.name}; load it without safe loading "
                             "only if you trust it")
        try:
            custom = _safe_custom_objects(files, name) if safe else None
        except (OSError, KeyError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
            raise ValueError(f"{files.model} is not a loadable {name} model: {exc}") from None
        try:
            model = load_model(name, files.model, device=device,
                               custom_objects=custom)
        except Exception as exc:  # a corrupt or foreign zip
            raise ValueError(f"{files.model} is not a loadable {name} model: {exc}") from None
        stats = Normalization.load(files.stats) if files.stats is not None else None
        policy = cls(model, stats, files)  # checks the observations
        if model.action_space.shape != (4,):
            raise ValueError(f"{files.model} was trained on actions {model.action_space.shape}"
                             "; HAUQTakeoff-v0 has (4,)")
        return policy

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Observations as the model saw them in training."""
        if self.normalization is None:
            return obs
        return self.normalization.normalize_obs(np.asarray(obs, dtype=np.float32))

    def reset(self) -> None:
        """Forget the stacked frames (a new rollout)."""
        self._frames = None

    def stacked(self, frames: np.ndarray, episode_start: np.ndarray | None) -> np.ndarray:
        """The model's input for one-frame observations ``(n, OBS_DIM)``: each row's last
        ``history`` frames (:mod:`hauq_env.envs.history`).

        Raises:
            ValueError: a batch whose rows' earlier frames are unknown (a first call, or
                another batch size) without ``episode_start`` true on every row.
        """
        n = frames.shape[0]
        start = (np.zeros(n, dtype=bool) if episode_start is None
                 else np.asarray(episode_start, dtype=bool).reshape(n))
        if self._frames is None or self._frames.frames.shape[0] != n:
            if episode_start is not None and not start.all():
                raise ValueError(f"a batch of {n} observations whose earlier frames are "
                                 "unknown: give episode_start true on every row when their "
                                 "episodes begin")
            self._frames = FrameHistory(n, self.history, task.OBS_DIM)
            return self._frames.reset(frames)
        out = self._frames.push(frames)
        return self._frames.reset(frames, start) if start.any() else out

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float32)
        dims = sorted({task.OBS_DIM, task.OBS_DIM * self.history})
        if obs.shape[-1:] not in [(d,) for d in dims] or obs.ndim not in (1, 2):
            allowed = " or ".join(f"({d},) or (n, {d})" for d in dims)
            raise ValueError(f"observation has shape {obs.shape}; expected {allowed}")
        single = obs.ndim == 1
        batch = obs.reshape(1, -1) if single else obs
        if batch.shape[1] != task.OBS_DIM * self.history:  # one frame: stack it here
            batch = self.stacked(batch, episode_start)
        action, state = self.model.predict(self.normalize(batch), state=state,
                                           episode_start=episode_start,
                                           deterministic=deterministic)
        action = np.asarray(action, dtype=np.float32)  # SB3 already bounds it
        return (action[0] if single else action), state


def load_learned(model: Any = None, *, algo: str, path: Path | str | None = None,
                 name: str | None = None, safe: bool = False, **_: Any) -> LearnedPolicy:
    """The policy registry's factory of learned policies.

    Args:
        model: the nominal model (unused: a trained policy brings its own knowledge).
        algo: the algorithm (``ALGORITHM_NAMES``).
        path: a model folder, a run folder or a ``.zip``; default the model shipped in
            ``models/<name>/`` (checked against ``models/SHA256SUMS`` first).
        name: the registry name (the shipped folder's name).
        safe: load without unpickling the zip's entries (see :meth:`LearnedPolicy.load`).

    Raises:
        ValueError: as :meth:`LearnedPolicy.load`, or a shipped model that is missing,
            damaged or not listed in ``models/SHA256SUMS``.
    """
    if path is not None:
        shipped = Path(path).resolve()
        if shipped.parent == SHIPPED_MODELS.resolve() and shipped.is_dir():
            check_shipped(shipped)  # a shipped folder given by path: checked as well
        return LearnedPolicy.load(path, algo=algo, safe=safe)
    folder = SHIPPED_MODELS / (name or algo)
    check_shipped(folder)
    return LearnedPolicy.load(folder, algo=algo, safe=safe)
