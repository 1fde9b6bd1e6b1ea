"""Export a model folder in rl-baselines3-zoo's layout, so that the zoo's ``enjoy`` and
``record_video`` load it with its normalisation.

    python -m agents.zoo_export models/ppo --out zoo-models
    python -m rl_zoo3.enjoy --algo ppo --env HAUQTakeoff-v0 --gym-packages hauq_env \\
        -f zoo-models --exp-id 1 --load-best --no-render

writes the folder the zoo's ``train`` would have written::

    <out>/<algo>/HAUQTakeoff-v0_<id>/
        HAUQTakeoff-v0.zip         the model (the zoo's "final" model)
        best_model.zip             the same model (``--load-best``)
        HAUQTakeoff-v0/
            vecnormalize.pkl       the statistics as a pickled SB3 VecNormalize
            config.yml             the hyperparameters (``normalize`` among them)
            args.yml               env_kwargs: the scenario the model was trained on
                                   (and its observation history, if any)

``<id>`` is the next free experiment id (``--exp-id`` picks one; an existing one is
replaced only with ``--force``). The folder is built under a temporary name and renamed
into place. ``vecnormalize.pkl`` is a pickle, the zoo's format: the project's own model
folders keep the statistics as plain arrays and are the form to share. A JAX model
(``sac_jax`` and the like) flies through the launcher that adds the JAX learners to the
zoo's table: ``python -m agents.zoo enjoy --algo sac_jax ...`` (:mod:`agents.zoo`).
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
from dataclasses import MISSING, dataclass
from pathlib import Path
from typing import Any, ClassVar

import yaml

from agents.algorithms import ALGORITHMS
from agents.bundle import Normalization
from agents.policy import resolve_model

# the zoo's config.yml and args.yml: the names run folders took from it
from agents.run_folder import ARGS, CONFIG, ZOO_BEST_MODEL, ZOO_STATS
from hauq_env import ENV_ID
from hauq_env.fileio import staged_folder
from hauq_env.options import Options, option

__all__ = ["export_zoo", "next_exp_id", "ZooExportArgs", "build_parser", "main"]


def next_exp_id(algo_dir: Path, env_id: str = ENV_ID) -> int:
    """One more than the largest ``<env_id>_<n>`` in ``algo_dir`` (as the zoo counts)."""
    ids = [int(m.group(1)) for p in Path(algo_dir).glob(f"{env_id}_*")
           if (m := re.fullmatch(re.escape(env_id) + r"_(\d+)", p.name)) and p.is_dir()]
    return max(ids, default=0) + 1


def _vecnormalize_pickle(stats: Normalization, env_kwargs: dict[str, Any], path: Path) -> None:
    from agents.vec_env import SB3VecEnvAdapter

    venv = SB3VecEnvAdapter(1, **env_kwargs)
    try:
        stats.to_vecnormalize(venv).save(str(path))  # pickles without the venv
    finally:
        venv.close()


def export_zoo(source: Path | str, out: Path | str, *, exp_id: int | None = None,
               which: str = "best", force: bool = False) -> Path:
    """Write ``source`` (a model folder or a ``train.py`` run folder) in the zoo's layout.

    Returns:
        The experiment folder, ``<out>/<algo>/HAUQTakeoff-v0_<id>``.

    Raises:
        ValueError: ``source`` holds no complete model folder, ``exp_id`` < 1, or the
            experiment folder exists and ``force`` is false.
    """
    files = resolve_model(source, which)
    if not files.manifest:
        raise ValueError(f"{source} is a bare model: export its model folder, which holds "
                         "the normalisation statistics")
    algo, scenario = files.algo, files.scenario or "randomized"
    if not isinstance(algo, str) or algo not in ALGORITHMS:  # the folder's name comes from it
        raise ValueError(f"{source}: its manifest names no algorithm of "
                         f"{', '.join(ALGORITHMS)} (algo={str(algo)[:60]!r})")
    algo_dir = Path(out) / algo
    if exp_id is None:
        exp_id = next_exp_id(algo_dir)
    elif exp_id < 1:
        raise ZooExportArgs.error("exp_id", "must be >= 1 (the zoo numbers runs from 1)",
                                  value=exp_id, owner=ZooExportArgs)
    final = algo_dir / f"{ENV_ID}_{exp_id}"
    if final.exists() and not force:
        raise ZooExportArgs.error("out", f"{final} exists; pass {{force}} to replace it (or "
                                  "another {exp_id})", owner=ZooExportArgs)
    hyper: dict[str, Any] = dict(files.manifest.get("hyperparams") or {})
    hyper["normalize"] = hyper.get("normalize", False) if files.stats else False
    # The history is the env's own option, not the zoo's VecFrameStack: same frames, but
    # the model's space (each frame's bounds) is the native env's (VecFrameStack declares
    # np.repeat-ed bounds, which SB3's load refuses as another space).
    history = int(hyper.pop("frame_stack", files.history or 1))
    env_kwargs = {"scenario": scenario, **({"history": history} if history > 1 else {})}
    with staged_folder(final, replace=force) as stage:
        shutil.copyfile(files.model, stage / f"{ENV_ID}.zip")
        shutil.copyfile(files.model, stage / ZOO_BEST_MODEL)
        params = stage / ENV_ID
        params.mkdir()
        if files.stats is not None:
            _vecnormalize_pickle(Normalization.load(files.stats), env_kwargs,
                                 params / ZOO_STATS)
        (params / CONFIG).write_text(yaml.safe_dump(hyper, sort_keys=True))
        (params / ARGS).write_text(yaml.safe_dump(
            {"algo": algo, "env": ENV_ID, "env_kwargs": env_kwargs,
             "exported_from": str(source), "timesteps": files.manifest.get("timesteps")},
            sort_keys=True))
    return final


@dataclass
class ZooExportArgs(Options):
    """``python -m agents.zoo_export``'s options (:mod:`hauq_env.options`)."""

    prog: ClassVar[str] = "python -m agents.zoo_export"

    model: Path = option("a model folder (models/ppo) or a train.py run folder",
                         default=MISSING, positional=True, type=Path)
    out: Path = option("the zoo log folder (the zoo's -f)", default=MISSING, required=True,
                       type=Path)
    exp_id: int | None = option("experiment id (default: the next free one)", low=1)
    which: str = option("for a run folder: its best (default) or final model",
                        default="best", choices=("best", "final"))
    force: bool = option("replace an existing experiment", default=False)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=ZooExportArgs.prog, description=__doc__.splitlines()[0])
    ZooExportArgs.add_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    """The program: its options checked (one line, exit 2), then :func:`export_zoo`."""
    parser = build_parser()
    try:
        args = ZooExportArgs.from_namespace(parser.parse_args(argv))
        folder = export_zoo(args.model, args.out, exp_id=args.exp_id, which=args.which,
                            force=args.force)
    except ValueError as exc:  # an OptionError among them, with the flags named
        render = getattr(exc, "render", None)
        parser.error(render() if callable(render) else str(exc))
    algo, exp = folder.parent.name, folder.name.rsplit("_", 1)[1]

    # the zoo's own table has no JAX learners: the launcher adds them (agents.zoo)
    enjoy = "rl_zoo3.enjoy" if ALGORITHMS[algo].backend.zoo_native else "agents.zoo enjoy"
    print(f"wrote {folder}/\nfly it: python -m {enjoy} --algo {algo} --env {ENV_ID} "
          f"--gym-packages hauq_env -f {args.out} --exp-id {exp} --load-best")
    return 0


if __name__ == "__main__":
    sys.exit(main())
