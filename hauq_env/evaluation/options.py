"""The options of one ``evaluate.py`` run, each defined once: :class:`EvaluateArgs`
(:mod:`hauq_env.options`: the parser's flags, the ranges and the errors come from the
fields)."""

from __future__ import annotations

from dataclasses import MISSING, dataclass
from pathlib import Path
from typing import ClassVar

from hauq_env.evaluation.disturbances import GUST_GRID, GUST_PROTOCOLS
from hauq_env.evaluation.protocol import ENGINES
from hauq_env.evaluation.seeds import MAX_EPISODES
from hauq_env.options import Options, folder_argument, option
from hauq_env.scenarios import SCENARIOS

__all__ = ["EvaluateArgs"]


@dataclass
class EvaluateArgs(Options):
    """Arguments of one ``evaluate.py`` run.

    Raises:
        hauq_env.options.OptionError: a number outside its range.
    """

    prog: ClassVar[str] = "evaluate.py"

    policy: list[str] = option(
        "one or more registered policies (listed below), or a plug-in "
        "'package.module:factory' (factory(nominal_model) -> an object with SB3's predict)",
        default=MISSING, nargs="+", required=True, metavar="NAME")
    scenario: str = option("the scenario (default paper)", default="paper",
                           choices=sorted(SCENARIOS))
    episodes: int = option(f"episodes per policy (1 to {MAX_EPISODES})", default=10, low=1,
                           high=MAX_EPISODES)
    batch_size: int = option("episodes flown at once (memory grows with it; the controllers' "
                             "flights do not depend on it)", default=256, low=1)
    seed: int = option("episode i uses seed + i", default=0, low=0)
    out: Path | None = option("output folder (default results/<timestamp>/); must not exist "
                              "or be empty unless --force", type=folder_argument)
    force: bool = option("replace an existing --out folder (the old one stays until the new "
                         "one is complete)", default=False)
    model: Path | None = option(
        "model folder, run folder (its best model) or .zip of the (one) learned policy "
        "selected; default: the model shipped in models/<algo>/. Model files are pickles: "
        "load only files you trust", type=Path)
    safe_load: bool = option("load learned models without unpickling the entries of their "
                             "zip (rebuilt from the model folder's manifest; SB3's "
                             "custom_objects)", default=False)
    plots: bool = option("write the PNG figures", default=True, flag_help="skip the PNG figures")
    gust: str = option("disturbance-rejection gust protocol ('none' skips the gust runs)",
                       default="standard", choices=list(GUST_PROTOCOLS))
    gust_grid: bool = option("also fly the wind-gust test grid (physical-* scenarios): "
                             f"{len(GUST_GRID.cells())} step-form 1-cosine gusts per episode",
                             default=False)
    engine: str = option("vector: a batch of episodes on one native vector env (default); "
                         "single: one gym.make env per episode, the slower reference with "
                         "the same results", default="vector", choices=ENGINES)
    video: bool = option("also write videos/episode0.mp4 and videos/episode0_gust.mp4: "
                         "episode 0 of every policy side by side (H.264, imageio-ffmpeg)",
                         default=False)
    progress: bool = option("show a progress bar", default=True, flag_help="no progress bar")
    debug: bool = option("on a policy's error, print its full traceback too (also with "
                         "HAUQ_DEBUG=1 in the environment)", default=False)
