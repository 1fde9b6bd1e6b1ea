"""Every Python snippet of docs/integrations.md run as a user runs it: saved to a file and
started with ``python file.py`` in a fresh process, outside the repository (where the
``if __name__ == "__main__":`` guard that process-based vector envs need is not optional,
unlike inside pytest)."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from tests.clients.commands import PAGE, ROOT

SNIPPETS = re.findall(r"```python\n(.*?)```", PAGE.read_text(), flags=re.S)


def test_the_page_has_snippets():
    assert len(SNIPPETS) >= 2


#: The interpreter of a separate environment with RLlib (docs/integrations.md says why it
#: cannot share the test environment); without it the RLlib snippet is skipped.
RLLIB_PYTHON = os.environ.get("HAUQ_RLLIB_PYTHON")


@pytest.mark.parametrize("index", range(len(SNIPPETS)))
def test_a_snippet_runs_as_a_script(index, tmp_path):
    script = tmp_path / f"snippet{index}.py"
    script.write_text(SNIPPETS[index])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}  # the package as installed
    python = sys.executable
    if "ray.rllib" in SNIPPETS[index]:
        if not RLLIB_PYTHON:
            pytest.skip("RLlib needs its own environment (Gymnasium 1.2.2); set "
                        "HAUQ_RLLIB_PYTHON to its interpreter to run this snippet")
        python, env["ITERATIONS"] = RLLIB_PYTHON, "2"
    res = subprocess.run([python, script.name], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "Traceback" not in res.stderr
