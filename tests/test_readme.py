"""The README's results are the shipped sweeps': every table line between the README's
result markers of a sweep is a line of that sweep's docs/results/<suite>/report.md, the
figures it shows are that report's, and the report is of a complete sweep of that suite;
every relative link of the README and of docs/ resolves."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUITES = ("standard", "robust")
END = "<!-- /results -->"


def _block(suite: str) -> str:
    text = (ROOT / "README.md").read_text()
    begin = f"<!-- results: {suite} sweep -->"
    assert text.count(begin) == 1, f"README needs one results block of the {suite} sweep"
    return text.split(begin, 1)[1].split(END, 1)[0]


@pytest.mark.parametrize("suite", SUITES)
def test_the_readme_tables_are_the_shipped_reports(suite):
    report = set((ROOT / "docs" / "results" / suite / "report.md").read_text().splitlines())
    rows = [line for line in _block(suite).splitlines() if line.startswith("|")]
    assert len(rows) >= 6, "the block holds the report's tables"
    missing = [line for line in rows if line not in report]
    assert missing == [], f"README rows not in report.md (re-copy them): {missing[:3]}"


@pytest.mark.parametrize("suite", SUITES)
def test_the_readme_figure_is_the_reports_and_the_sweep_is_complete(suite):
    figures = re.findall(rf"\]\((docs/results/{suite}/figures/[^)]+)\)", _block(suite))
    assert figures and all((ROOT / f).is_file() for f in figures), figures
    results = json.loads((ROOT / "docs" / "results" / suite / "results.json").read_text())
    assert results["progress"]["complete"], "the README shows a complete sweep only"
    assert results["suite"] == suite
    shipped = (ROOT / "docs" / "results" / suite / "suite.yml").read_text()
    assert shipped == (ROOT / "suites" / f"{suite}.yml").read_text(), \
        f"docs/results/{suite} was published from another suites/{suite}.yml: run it again"


def test_every_relative_link_of_the_readme_and_docs_exists():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    broken, checked = [], 0
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            path = target.split("#", 1)[0]
            if not path or re.match(r"[a-z]+:", path):
                continue  # an anchor on the same page, or a URL
            checked += 1
            if not (page.parent / path).exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert checked > 40 and broken == [], broken
