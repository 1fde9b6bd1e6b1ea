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


@pytest.mark.parametrize("index", range(len(SNIPPETS)))
def test_a_snippet_runs_as_a_script(index, tmp_path):
    script = tmp_path / f"snippet{index}.py"
    script.write_text(SNIPPETS[index])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}  # the package as installed
    res = subprocess.run([sys.executable, script.name], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "Traceback" not in res.stderr
