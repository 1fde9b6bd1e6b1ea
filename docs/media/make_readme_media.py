"""Make the README's picture from an evaluate.py video.

    python docs/media/make_readme_media.py

runs ``evaluate.py --policy dob pid ppo --scenario randomized --episodes 1 --seed 0
--video`` into a temporary folder and writes ``docs/media/takeoff.png``, the frame at
3.3 s of the gust run (the 30 N pulse lasts from 3.0 to 3.5 s). The MP4s are the
thing to watch; a GIF of the take-off came to 1.4 MB, too large to ship.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
from PIL import Image

from hauq_env.fileio import atomic_save

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "results"
        subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--policy", "dob", "pid",
                        "ppo", "--scenario", "randomized", "--episodes", "1", "--seed", "0",
                        "--video", "--no-plots", "--no-progress", "--out", str(out)],
                       check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
        with imageio.get_reader(str(out / "videos" / "episode0_gust.mp4")) as reader:
            frames = [np.asarray(f) for f in reader]
    path = atomic_save(HERE / "takeoff.png",
                       lambda tmp: Image.fromarray(frames[330]).save(tmp, optimize=True))
    print(f"{path}: {path.stat().st_size / 1e3:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
